"""Task 2: the stiff-limit impact map, re-implemented from MODEL.md ("What the stiff limit decides").
Fast time s = t sqrt(k); state y = [dhat, u, v, P_N, P_T]:
  Nhat = dhat + chat u, chat = 2 zeta / sqrt(w_NN)
  dhat' = u, u' = -(w_NN + r w_NT) Nhat, v' = (w_NT + r w_TT) Nhat, P_N' = Nhat, P_T' = r Nhat
  slide in sigma: r = -sigma mu_d(v), mu_d(v) = A exp(-B |v|) + E (magnitude; text: "-sigma mu_d(v)")
  stick: r = -w_NT / w_TT if |w_NT/w_TT| <= mu_max, else slide the way the impulse drives it
  start: dhat = 0, u = -gap_dot, v = v3d; end at Nhat = 0 (falling)
  after: M dq' = G P_N + T P_T
"""
import json, sys
import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12

def impact(d, rtol=RTOL, method='DOP853', dhat0=0.0):
    r = d['rows']
    M = np.array(r['M']); G = np.array(r['G']); T = np.array(r['T'])
    Minv_G = np.linalg.solve(M, G); Minv_T = np.linalg.solve(M, T)
    wnn, wnt, wtt = G @ Minv_G, G @ Minv_T, T @ Minv_T
    A, B, E, mu_max = d['A'], d['B'], d['E'], d['mu_max']
    chat = 2 * d['zeta'] / np.sqrt(wnn)
    u0 = -r['gap_dot']; v0 = r['v3d']
    y = np.array([dhat0, u0, v0, 0.0, 0.0])
    s = 0.0
    # scales for atol
    Ns = chat * u0 + 1e-300
    s_scale = np.pi / np.sqrt(wnn)            # order of the contact time in fast time
    P_scale = u0 / wnn
    atol = rtol * np.array([u0 * s_scale, u0, max(abs(v0), u0), P_scale, P_scale]) * 1e-2
    ratio_stick = -wnt / wtt
    phases = []
    if v0 == 0.0:
        mode = 'test_stick'
    else:
        mode = ('slide', np.sign(v0))
    for _ in range(20):
        if mode == 'test_stick':
            if abs(wnt / wtt) <= mu_max:
                mode = ('stick', 0)
            else:
                sig = np.sign(wnt)  # with r=0 the impulse drives v as w_NT
                mode = ('slide', sig)
                # consistency: v' = (w_NT - sig mu_max w_TT) Nhat must have sign sig
                assert sig * (wnt - sig * mu_max * wtt) > 0
        kind, sig = mode
        if kind == 'stick':
            rr = lambda yy: ratio_stick
        else:
            rr = lambda yy, sig=sig: -sig * (A * np.exp(-B * abs(yy[2])) + E)
        def rhs(_s, yy):
            Nh = yy[0] + chat * yy[1]
            rv = rr(yy)
            return [yy[1], -(wnn + rv * wnt) * Nh, (wnt + rv * wtt) * Nh, Nh, rv * Nh]
        def ev_N(_s, yy):
            return yy[0] + chat * yy[1]
        ev_N.terminal = True; ev_N.direction = -1
        events = [ev_N]
        if kind == 'slide':
            def ev_v(_s, yy, sig=sig):
                return sig * yy[2]
            ev_v.terminal = True; ev_v.direction = -1
            events.append(ev_v)
        # start: Nhat>0 (if chat u0 >0) so the N event at s=0 is not triggered as falling
        sol = solve_ivp(rhs, (s, s + 1e3 * s_scale), y, method=method, rtol=rtol, atol=atol,
                        events=events, dense_output=False)
        if sol.status != 1:
            raise RuntimeError('no event: ' + sol.message)
        if len(sol.t_events[0]):
            s = sol.t_events[0][0]; y = sol.y_events[0][0]
            phases.append((kind, sig, s))
            break
        s = sol.t_events[1][0]; y = sol.y_events[1][0].copy()
        y[2] = 0.0
        phases.append((kind, sig, s))
        mode = 'test_stick'
    else:
        raise RuntimeError('too many phases')
    P_N, P_T = y[3], y[4]
    dq = Minv_G * P_N + Minv_T * P_T
    z = np.array(d['z'])
    after = z.copy(); after[1] += dq[0]; after[3] += dq[1]; after[5] += dq[2]
    gd_after = r['gap_dot'] + wnn * P_N + wnt * P_T
    v_after = r['v3d'] + wnt * P_N + wtt * P_T
    sticks = phases[-1][0] == 'stick'
    if sticks:
        v_after_int = 0.0
    return dict(P_N=P_N, P_T=P_T, after=after, gap_dot_after=gd_after, v3d_after=v_after,
                u_end=y[1], v_end=y[2], sticks=sticks, phases=phases,
                W=(wnn, wnt, wtt), D=[wnn - sg * (A * np.exp(-B * abs(v0)) + E) * wnt for sg in [np.sign(v0)]][0])

def main():
    L = [json.loads(l) for l in open(sys.argv[1] if len(sys.argv) > 1 else 'lip_states.jsonl')]
    lim = [(i, d) for i, d in enumerate(L) if d['kind'] == 'limit']
    worst = {}
    bad = []
    rows = []
    for i, d in lim:
        m = impact(d)
        r = d['rows']
        u0 = -r['gap_dot']
        e = {}
        e['P_N'] = abs(m['P_N'] - d['P_N']) / abs(d['P_N'])
        e['P_T'] = abs(m['P_T'] - d['P_T']) / max(abs(d['P_T']), 1e-300)
        e['P_T/P_N'] = abs(m['P_T'] - d['P_T']) / abs(d['P_N'])
        e['gap_dot_after'] = abs(m['gap_dot_after'] - d['gap_dot_after']) / abs(d['gap_dot_after'])
        e['gap_dot_after/u0'] = abs(m['gap_dot_after'] - d['gap_dot_after']) / u0
        # v3d_after: engine gives 0 for a stick; relative to the approach speed
        e['v3d_after/u0'] = abs(m['v3d_after'] - d['v3d_after']) / u0
        if d['v3d_after'] != 0:
            e['v3d_after'] = abs(m['v3d_after'] - d['v3d_after']) / abs(d['v3d_after'])
        aft = np.array(d['after'])
        e['after(rates, rel to max)'] = np.max(np.abs(m['after'] - aft)) / np.max(np.abs(aft))
        e['after(positions)'] = np.max(np.abs(m['after'][[0, 2, 4]] - aft[[0, 2, 4]]))
        dqe = (aft - np.array(d['z']))[[1, 3, 5]]; dqm = (m['after'] - np.array(d['z']))[[1, 3, 5]]
        e['jump dq (componentwise rel)'] = np.max(np.abs(dqm - dqe) / np.abs(dqe))
        e['sticks mismatch'] = float(m['sticks'] != d['sticks'])
        for q, v in e.items():
            if q not in worst or v > worst[q][0]:
                worst[q] = (v, i)
        flag = any(v > 1e-9 for q, v in e.items() if q not in ('after(positions)',))
        rows.append((i, d, m, e))
        if flag:
            bad.append((i, e, m['phases'], d['sticks'], d['zeta']))
    print('max differences over', len(lim), 'limit states')
    for q, (v, i) in worst.items():
        print(f'   {q:28s} {v:.3e}  (line {i})')
    print(len(bad), 'states beyond 1e-9')
    for b in bad:
        i, e, ph, st, z = b
        print(f'  line {i}: zeta={z:.4g} engine sticks={st} mine phases={[(k, int(sg), round(s_, 9)) for k, sg, s_ in ph]}')
        print('     ', {q: f'{v:.2e}' for q, v in e.items() if v > 1e-9})
    return rows

if __name__ == '__main__':
    bad = main()[1] if 'stiff_limit.py' == 'lip_rhs.py' else [r for r in main() if any(v > 1e-9 for q, v in r[3].items() if q != 'after(positions)')]
    sys.exit(1 if bad else 0)
