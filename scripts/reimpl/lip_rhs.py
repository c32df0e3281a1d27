"""Task 1: the compliant lip's right-hand side, re-implemented from MODEL.md's text alone.
M q'' = R + G N + T f;  delta = -gap, delta_dot = -gap_dot.
Kelvin-Voigt: N = k delta + c delta_dot, c = 2 zeta sqrt(k / w_NN), w_NN = G M^-1 G^T (no clip)
Hunt-Crossley: N = k delta^n (1 + d delta_dot) (no clip)
slip: f = -mu_d N, mu_d = dir (A exp(-B dir v3d) + E)      (D13)
stick: f = (b - T M^-1 (R + G N)) / (T M^-1 T^T), b = -v3_acc_rest - beta1 v3d - beta2 (v3 - alpha)
release guard: KV: N itself; HC: k delta_ref^(n-1) delta (1 + d delta_dot),
   delta_ref guessed = (N_ref / k)^(1/n), N_ref = k0 h_d = 0.196 N (Table 1 preload) -- not defined in MODEL.md
"""
import json, sys
import numpy as np
from collections import defaultdict

N_REF = 39.2 * 0.005  # Table 1 preload k0 h_d = 39.2 N/m * 5 mm = 0.196 N (the brief said 40 N/m; Table 1 says 3.92e1)

def rel(a, b):
    a = np.atleast_1d(np.asarray(a, float)); b = np.atleast_1d(np.asarray(b, float))
    scale = np.maximum(np.abs(b), 1e-300)
    return float(np.max(np.abs(a - b) / scale))

def rel_vec(a, b):
    """relative to the vector's largest entry (entries can be ~0)"""
    a = np.asarray(a, float); b = np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))

def solve(d):
    r = d['rows']
    M = np.array(r['M']); R = np.array(r['R']); G = np.array(r['G']); T = np.array(r['T'])
    Minv_G = np.linalg.solve(M, G); Minv_T = np.linalg.solve(M, T); Minv_R = np.linalg.solve(M, R)
    w_nn = G @ Minv_G
    w_tt = T @ Minv_T
    delta = -r['gap']; ddelta = -r['gap_dot']
    k = d['k']
    if d['law'] == 'kelvin_voigt':
        c = 2 * d['zeta'] * np.sqrt(k / w_nn)
        N = k * delta + c * ddelta
        release = N
    else:
        n = d['n_exp']; dd = d['d']
        N = k * delta ** n * (1 + dd * ddelta)
        delta_ref = (N_REF / k) ** (1 / n)
        release = k * delta_ref ** (n - 1) * delta * (1 + dd * ddelta)
    tip = d['tip']
    if 'slip' in tip:
        s = tip['slip']
        mu_d = s * (d['A'] * np.exp(-d['B'] * s * r['v3d']) + d['E'])
        f = -mu_d * N
    else:
        alpha = tip['stick']
        b = -r['v3_acc_rest'] - d['beta1_si'] * r['v3d'] - d['beta2_si'] * (r['v3'] - alpha)
        f = (b - T @ (Minv_R + Minv_G * N)) / w_tt
    qdd = Minv_R + Minv_G * N + Minv_T * f
    z = d['z']
    zdot = np.array([z[1], qdd[0], z[3], qdd[1], z[5], qdd[2]])
    return dict(zdot=zdot, N=N, f=f, release=release, w_nn=w_nn)

def main():
    L = [json.loads(l) for l in open(sys.argv[1] if len(sys.argv) > 1 else 'lip_states.jsonl')]
    lip = [d for d in L if d['kind'] == 'lip']
    worst = defaultdict(lambda: (0.0, None))
    bad = []
    for i, d in enumerate(lip):
        mine = solve(d)
        grp = (d['law'], 'slip' if 'slip' in d['tip'] else 'stick')
        errs = {
            'N': rel(mine['N'], d['N']),
            'f': rel(mine['f'], d['f']),
            'release': rel(mine['release'], d['release']),
            'w_nn': rel(mine['w_nn'], d['w_nn']),
            'zdot(vec)': rel_vec(mine['zdot'], d['zdot']),
            'theta_ddot': rel(mine['zdot'][1], d['zdot'][1]),
            'phi_ddot': rel(mine['zdot'][3], d['zdot'][3]),
            'r_ddot': rel(mine['zdot'][5], d['zdot'][5]),
            'rates(copy)': rel_vec(mine['zdot'][[0, 2, 4]], np.array(d['zdot'])[[0, 2, 4]]),
        }
        for q, e in errs.items():
            if e > worst[(grp, q)][0] or worst[(grp, q)][1] is None:
                worst[(grp, q)] = (max(e, worst[(grp, q)][0]), i)
            if e > 1e-9:
                bad.append((i, grp, q, e, d['t']))
        # sign/zero checks for the HC release guard
        if d['law'] == 'hunt_crossley':
            assert np.sign(mine['release']) == np.sign(d['release'])
    groups = sorted(set(g for g, _ in worst))
    for g in groups:
        print(g)
        for (gg, q), (e, i) in sorted(worst.items()):
            if gg == g:
                print(f"   {q:12s} max rel diff {e:.3e}  (line {i})")
    print(f"{len(bad)} (state, quantity) pairs beyond 1e-9 relative")
    for b in bad[:60]:
        print('  ', b)
    return lip, bad

if __name__ == '__main__':
    bad = main()[1] if 'lip_rhs.py' == 'lip_rhs.py' else [r for r in main() if any(v > 1e-9 for q, v in r[3].items() if q != 'after(positions)')]
    sys.exit(1 if bad else 0)
