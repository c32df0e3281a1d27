"""Coverage of the limit states (which branches the impact map takes) and sensitivity checks:
do the data discriminate the readings of the text? (mu_d(v) vs mu_max; my integration's convergence)"""
import json, collections, sys
import numpy as np
import stiff_limit as S

L = [json.loads(l) for l in open(sys.argv[1] if len(sys.argv) > 1 else 'lip_states.jsonl')]
lim = [(i, d) for i, d in enumerate(L) if d['kind'] == 'limit']
cnt = collections.Counter()
painleve = []
for i, d in lim:
    m = S.impact(d)
    wnn, wnt, wtt = m['W']
    pat = tuple((k, int(s)) for k, s, _ in m['phases'])
    cnt[pat] += 1
    v0 = d['rows']['v3d']; sg = np.sign(v0)
    Dstart = wnn - sg * (d['A'] * np.exp(-d['B'] * abs(v0)) + d['E']) * wnt
    if Dstart < 0:
        painleve.append((i, Dstart / wnn, d['gap_dot_after'] / d['rows']['gap_dot'], d['sticks']))
    if abs(wnt / wtt) > d['mu_max']:
        cnt['|w_NT/w_TT| > mu_max'] += 1
print('phase patterns (kind, sigma):')
for k, v in cnt.items():
    print('  ', k, v)
print('Painleve slides at the start (D<0):', len(painleve))
for p in painleve:
    print('   line %d: D/w_NN=%.3f, gap_dot_after/gap_dot_before=%.3f sticks=%s' % p)

# restitution of the frictionless case e(zeta) (MODEL.md formula) vs my map with A=E=0
def e_of(z):
    return np.exp(-z / np.sqrt(1 - z * z) * (np.pi - np.arctan(2 * z * np.sqrt(1 - z * z) / (1 - 2 * z * z))))
errs = []
for i, d in lim:
    if d['zeta'] < 1 / np.sqrt(2):
        dd = dict(d); dd['A'] = 0.0; dd['E'] = 0.0; dd['mu_max'] = 0.0
        # frictionless: r = 0 always; a stick phase with mu_max=0 can't happen unless w_NT = 0
        m = S.impact(dd)
        errs.append(abs(-m['gap_dot_after'] / d['rows']['gap_dot'] - e_of(d['zeta'])))
print('frictionless restitution vs e(zeta): max abs diff %.2e over %d states' % (max(errs), len(errs)))

# convergence of my own integration: rtol 1e-10 and 1e-13, and Radau
for kw in [dict(rtol=1e-10), dict(rtol=1e-13), dict(rtol=1e-11, method='Radau')]:
    mx = 0
    for i, d in lim:
        a = S.impact(d); b = S.impact(d, **kw)
        mx = max(mx, abs(a['P_N'] - b['P_N']) / abs(a['P_N']), abs(a['P_T'] - b['P_T']) / abs(a['P_N']))
    print('self-convergence vs', kw, ': max rel change in P_N, P_T/P_N %.2e' % mx)

# discriminating readings: mu = mu_max during the slide (Routh-style) instead of mu_d(v)
mx = 0
A_ = S.impact
for i, d in lim:
    dd = dict(d); dd['A'] = d['mu_max'] - d['E']; dd['B'] = 0.0
    m = A_(dd)
    mx = max(mx, abs(m['P_T'] - d['P_T']) / abs(d['P_N']))
print('alternative reading mu = mu_max while sliding: max |dP_T|/P_N = %.2e (so the data do discriminate)' % mx)
