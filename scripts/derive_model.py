#!/usr/bin/env python3
"""Derive the wiper-blade equations of motion from the free-body diagram and check the print.

Derives Eqs. (2)-(4) from Appendix A (A1-A6, A8-A9 with the geometry A10-A20),
eliminating the holder force F0 and the internal joint forces, and compares every
printed coefficient with the derivation. It also checks A7, Eq. (5), Eq. (48)/(A38),
Eq. (7), Eq. (57) and the continuity of Eq. (1). Exits non-zero if a check that
MODEL.md relies on fails. Dependencies: sympy.

Usage: python3 scripts/derive_model.py
"""
import argparse
import sys

import sympy as sp

t = sp.symbols("t", real=True)
m0, m1, m2, I1, I2 = sp.symbols("m0 m1 m2 I1 I2", positive=True)
l0, l1, l2, lg1, lg2 = sp.symbols("l0 l1 l2 l_g1 l_g2", positive=True)
k0, k2, c0, c1, c2, a, w, hd = sp.symbols("k0 k2 c0 c1 c2 a omega h_d", positive=True)
th0 = sp.symbols("theta0", real=True)
N, f, F0, Mk1 = sp.symbols("N f F0 M_k1", real=True)
th = sp.Function("theta")(t)
ph = sp.Function("phi")(t)

failures = []


def check(name, expr, expect_zero=True):
    ok = sp.simplify(expr) == 0
    status = "ok" if ok == expect_zero else "FAIL"
    print(f"[{status}] {name}" + ("" if ok else f"  (difference: {sp.simplify(expr)})"))
    if ok != expect_zero:
        failures.append(name)
    return ok


# Geometry, A10-A20
C = (l0 + l1 + l2 - hd) * sp.cos(th0)  # A10
y = a * (1 - sp.cos(w * t))  # A14
u = C - l1 * sp.cos(th) - l2 * sp.cos(ph)  # A15
v = y - (C - l1 * sp.cos(th) - l2 * sp.cos(ph)) * sp.tan(th0)  # A16
u1 = u + lg1 * sp.cos(th)  # A17
v1 = v + lg1 * sp.sin(th)  # A18
u2 = C - l2 * sp.cos(ph) + lg2 * sp.cos(ph)  # A19
v2 = v + l1 * sp.sin(th) + lg2 * sp.sin(ph)  # A20
dl = l1 * (1 - sp.cos(th) / sp.cos(th0)) + l2 * (1 - sp.cos(ph) / sp.cos(th0)) - hd  # A11
Fs = k0 * dl  # A12
Fd = c0 * sp.diff(dl, t)  # A13
check("A13 is the time derivative of A11 times c0",
      Fd - c0 * (sp.diff(th, t) * l1 * sp.sin(th) / sp.cos(th0)
                 + sp.diff(ph, t) * l2 * sp.sin(ph) / sp.cos(th0)))
check("A19 equals u + l1 cos(theta) + l_g2 cos(phi)", u2 - (u + l1 * sp.cos(th) + lg2 * sp.cos(ph)))

# Head free direction: A14-A16 put the head on the line v = y - u tan(theta0), i.e. it moves along
# e = (cos th0, -sin th0) (global vertical); F0 acts along (sin th0, cos th0), orthogonal to e.
D = sp.diff
Fu2 = -N - m2 * D(u2, t, 2)  # A5
Fv2 = f - m2 * D(v2, t, 2)  # A6
Fu1 = Fu2 - m1 * D(u1, t, 2)  # A3
Fv1 = Fv2 - m1 * D(v1, t, 2)  # A4
A1 = m0 * D(u, t, 2) - (Fu1 - (Fs + Fd) * sp.cos(th0) + F0 * sp.sin(th0))
A2 = m0 * D(v, t, 2) - (Fv1 + (Fs + Fd) * sp.sin(th0) + F0 * sp.cos(th0))
head = sp.expand(A1 * sp.cos(th0) - A2 * sp.sin(th0))  # projection that eliminates F0
check("projection of A1, A2 on the head's free direction eliminates F0", sp.diff(head, F0))

M = m0 + m1 + m2
sumu = m0 * D(u, t, 2) + m1 * D(u1, t, 2) + m2 * D(u2, t, 2)
sumv = m0 * D(v, t, 2) + m1 * D(v1, t, 2) + m2 * D(v2, t, 2)
A7_derived = sumu * sp.cos(th0) - sumv * sp.sin(th0) + N * sp.cos(th0) + f * sp.sin(th0) + Fs + Fd
check("A7 corrected: (sum m u'')cos - (sum m v'')sin + N cos + f sin = -(Fs+Fd)", head - A7_derived)
A7_print = sumu * sp.cos(th0) + sumv * sp.sin(th0) + N * sp.cos(th0) + f * sp.sin(th0) - (Fs + Fd)
ok = sp.simplify(head - A7_print) == 0
print(f"[{'FAIL' if ok else 'ok'}] A7 as printed is NOT the F0-free head equation (typo confirmed)")
if ok:
    failures.append("A7 print unexpectedly correct")

# Rotations A8, A9 with k2(phi - theta) (the print's +theta0 there is a typo, see Eqs. 3, 4).
A8 = (I1 * D(th, t, 2) - (-Fu1 * lg1 * sp.sin(th) + Fv1 * lg1 * sp.cos(th)
                          - Fu2 * (l1 - lg1) * sp.sin(th) + Fv2 * (l1 - lg1) * sp.cos(th)
                          + Mk1 - c1 * D(th, t) + k2 * (ph - th) + c2 * (D(ph, t) - D(th, t))))
A9 = (I2 * D(ph, t, 2) - (-Fu2 * lg2 * sp.sin(ph) + Fv2 * lg2 * sp.cos(ph)
                          + N * (l2 - lg2) * sp.sin(ph) + f * (l2 - lg2) * sp.cos(ph)
                          - k2 * (ph - th) - c2 * (D(ph, t) - D(th, t))))

# Replace derivatives by plain symbols.
T, P, Td, Pd, Tdd, Pdd = sp.symbols("theta phi thetad phid thetadd phidd", real=True)
subs = [(D(th, t, 2), Tdd), (D(ph, t, 2), Pdd), (D(th, t), Td), (D(ph, t), Pd), (th, T), (ph, P)]


def plain(e):
    return sp.expand(e.subs(subs))


E1, E2, E3 = plain(head), plain(A8), plain(A9)

# Printed Eqs. (2)-(4), each written as LHS - RHS = 0.
st, ct, sp_, cp = sp.sin(T), sp.cos(T), sp.sin(P), sp.cos(P)
s0, c0_ = sp.sin(th0), sp.cos(th0)
dl_p = l1 * (1 - ct / c0_) + l2 * (1 - cp / c0_) - hd
eq2 = (Tdd * (-(m0 + m1) * l1 * st / c0_ + m1 * lg1 * sp.sin(T + th0) + m2 * l1 * sp.tan(th0) * sp.cos(T + th0))
       + Pdd * (-M * l2 * sp_ / c0_ + m2 * lg2 * sp.sin(P + th0))
       - (Td**2 * ((m0 + m1) * l1 * ct / c0_ - m1 * lg1 * sp.cos(T + th0) + m2 * l1 * sp.tan(th0) * sp.sin(T + th0))
          + Pd**2 * (M * l2 * cp / c0_ - m2 * lg2 * sp.cos(P + th0))
          + k0 * dl_p + c0 * (Td * l1 * st / c0_ + Pd * l2 * sp_ / c0_)
          + N * c0_ + f * s0 - M * a * w**2 * s0 * sp.cos(w * t)))
me = m1 * lg1 + m2 * l1
eq3_print_B2 = m2 * l1 * lg1 * sp.cos(P - T) - me * l2 * sp_ * sp.sin(T + th0) / c0_


def eq3(B2):
    return (Tdd * (-m1 * l1 * lg1 * st / c0_ * sp.sin(T + th0) + m2 * l1**2 * ct / c0_ * sp.cos(T + th0)
                   + m1 * lg1**2 + I1)
            + Pdd * B2
            - (Td**2 * (me * l1 * ct * sp.sin(T + th0) / c0_)
               + Pd**2 * (me * l2 * cp * sp.sin(T + th0) / c0_ + m2 * l1 * lg2 * sp.sin(P - T))
               + Mk1 - c1 * Td + k2 * (P - T) + c2 * (Pd - Td)
               + N * l1 * st + f * l1 * ct - me * a * w**2 * ct * sp.cos(w * t)))


eq4 = (Tdd * (m2 * l1 * lg2 * cp / c0_ * sp.cos(T + th0))
       + Pdd * (-m2 * l2 * lg2 * sp_ / c0_ * sp.sin(P + th0) + m2 * lg2**2 + I2)
       - (Td**2 * (m2 * l1 * lg2 * cp * sp.sin(T + th0) / c0_)
          + Pd**2 * (m2 * l2 * lg2 * cp * sp.sin(P + th0) / c0_)
          - k2 * (P - T) - c2 * (Pd - Td) + N * l2 * sp_ + f * l2 * cp - m2 * lg2 * a * w**2 * cp * sp.cos(w * t)))


def coeffs(e):
    """Coefficients of e in (thetadd, phidd, N, f) and the remainder."""
    e = sp.expand(e)
    out = [e.coeff(x) for x in (Tdd, Pdd, N, f)]
    rest = sp.expand(e - sum(c * x for c, x in zip(out, (Tdd, Pdd, N, f))))
    return out + [rest]


def compare(label, derived, printed, sign):
    names = ["theta''", "phi''", "N", "f", "rest"]
    bad = []
    for n, d, p in zip(names, coeffs(derived), coeffs(printed)):
        if sp.simplify(sp.expand_trig(d - sign * p)) != 0:
            bad.append(n)
    return bad


# The derived head equation is "inertia + N cos + f sin + Fs + Fd = 0"; Eq. 2 is its negative.
for label, derived, printed, sign, expect in [
    ("Eq. (2) vs derived head equation", E1, eq2, -1, []),
    ("Eq. (3) with printed B2 = m2 l1 l_g1 cos(phi-theta) ...", E2, eq3(eq3_print_B2), 1, ["phi''"]),
    ("Eq. (3) with B2 = m2 l1 l_g2 cos(phi-theta) ...", E2,
     eq3(m2 * l1 * lg2 * sp.cos(P - T) - me * l2 * sp_ * sp.sin(T + th0) / c0_), 1, None),
    ("Eq. (4) vs derived rotation of link 2", E3, eq4, 1, []),
]:
    bad = compare(label, derived, printed, sign)
    if expect is None:
        expect = []
    status = "ok" if bad == expect else "FAIL"
    if status == "FAIL":
        failures.append(label)
    print(f"[{status}] {label}: mismatching coefficients {bad or 'none'}"
          + (" (print typo)" if bad else ""))

# Eq. (5): theta0 = 0 solved for N. Static check: theta=phi=0 at rest must give N = k0 h_d > 0.
Nsol = sp.solve(E1.subs(th0, 0), N)[0]
static = sp.simplify(Nsol.subs({T: 0, P: 0, Td: 0, Pd: 0, Tdd: 0, Pdd: 0, f: 0}))
check("at rest, theta=phi=0, theta0=0: N = k0 h_d (so Eq. 5's +k0[...] and +c0(...) signs are typos)",
      static - k0 * hd)

# Tip kinematics: Eq. (6), (7), (56)-(57), and the Baumgarte row (47)-(48)/(A38).
v3 = a * (1 - sp.cos(w * t)) - (C - l1 * sp.cos(th) - l2 * sp.cos(ph)) * sp.tan(th0) + l1 * sp.sin(th) + l2 * sp.sin(ph)
check("Eq. (6) equals v + l1 sin(theta) + l2 sin(phi)", v3 - (v + l1 * sp.sin(th) + l2 * sp.sin(ph)))
v3d = a * w * sp.sin(w * t) + D(th, t) * l1 * sp.cos(th + th0) / sp.cos(th0) + D(ph, t) * l2 * sp.cos(ph + th0) / sp.cos(th0)
check("Eq. (7) is dv3/dt", sp.expand_trig(D(v3, t) - v3d))
v3dd = (a * w**2 * sp.cos(w * t) + l1 * D(th, t, 2) * sp.cos(th + th0) / sp.cos(th0)
        + l2 * D(ph, t, 2) * sp.cos(ph + th0) / sp.cos(th0)
        - l1 * D(th, t)**2 * sp.sin(th + th0) / sp.cos(th0) - l2 * D(ph, t)**2 * sp.sin(ph + th0) / sp.cos(th0))
check("Eq. (57) is d2v3/dt2", sp.expand_trig(D(v3, t, 2) - v3dd))
b1, b2, Phi, Phid = sp.symbols("beta1 beta2 Phi Phid", real=True)
row4_print_Q = (Td * l1 * sp.sin(T + th0) / c0_ + Pd * l2 * sp.sin(P + th0) / c0_ - b1 * Phid - b2 * Phi
                - a * w**2 * sp.cos(w * t))
row4_true_Q = (Td**2 * l1 * sp.sin(T + th0) / c0_ + Pd**2 * l2 * sp.sin(P + th0) / c0_ - b1 * Phid - b2 * Phi
               - a * w**2 * sp.cos(w * t))
baum = plain(v3dd) + b1 * Phid + b2 * Phi  # Phi'' + b1 Phi' + b2 Phi = 0, Phi = v3 - alpha
b41, b42 = baum.coeff(Tdd), baum.coeff(Pdd)
check("A33/A34 are the theta'', phi'' coefficients of Phi''", sp.simplify(b41 - l1 * sp.cos(T + th0) / c0_)
      + sp.simplify(b42 - l2 * sp.cos(P + th0) / c0_))
check("Q4 with squared rates equals the rest of Phi''", sp.expand_trig(-(baum - b41 * Tdd - b42 * Pdd) - row4_true_Q))
ok = sp.simplify(sp.expand_trig(-(baum - b41 * Tdd - b42 * Pdd) - row4_print_Q)) == 0
print(f"[{'FAIL' if ok else 'ok'}] Eq. (48)/(A38) as printed (rates not squared) is NOT Phi'' (typo confirmed)")

# Eq. (1) is continuous at both contact angles; Eq. (60) must therefore switch on theta+theta0 = +-theta_c.
k11, k12, thc, x = sp.symbols("k11 k12 theta_c x", positive=True)
lo = -k12 * x - (k12 - k11) * thc
mid = -k11 * x
hi = -k12 * x + (k12 - k11) * thc
check("Eq. (1) continuous at theta+theta0 = +theta_c", (hi - mid).subs(x, thc))
check("Eq. (1) continuous at theta+theta0 = -theta_c", (lo - mid).subs(x, -thc))

# Beyond the paper: an attack angle that varies along the stroke, theta0 = q(t) (MODEL.md, "An
# attack angle along the stroke"). The glass stays fixed (the inertial frame, u = C0 at the glass);
# the blade assembly turns about the point P where the head's free axis meets the glass, so the
# holder stays at L = l0 + l1 + l2 - h_d from P along that axis (the preload along the axis is
# h_d for every q) and at y(t) along the glass. The head then lies on v = y - L sin q + S tan q,
# S = l1 cos(theta) + l2 cos(phi): Eq. (6)'s C becomes L cos q(t). The head turns with q: Eq. (1)
# acts on theta + q and the damping c1 on the relative rate theta' + q'.
q = sp.Function("q")(t)
C0 = sp.symbols("C0", positive=True)
L = l0 + l1 + l2 - hd
S_ = l1 * sp.cos(th) + l2 * sp.cos(ph)
um = C0 - S_
vm = y - L * sp.sin(q) + S_ * sp.tan(q)
check("moving glass: the head line is Eq. (6)'s v with C = L cos q", sp.expand_trig(vm - (y - (L * sp.cos(q) - S_) * sp.tan(q))))
u1m, v1m = um + lg1 * sp.cos(th), vm + lg1 * sp.sin(th)
u2m, v2m = C0 - l2 * sp.cos(ph) + lg2 * sp.cos(ph), vm + l1 * sp.sin(th) + lg2 * sp.sin(ph)
dlm = L - l0 - S_ / sp.cos(q)
Fsm, Fdm = k0 * dlm, c0 * D(dlm, t)
Fu2m, Fv2m = -N - m2 * D(u2m, t, 2), f - m2 * D(v2m, t, 2)
Fu1m, Fv1m = Fu2m - m1 * D(u1m, t, 2), Fv2m - m1 * D(v1m, t, 2)
A1m = m0 * D(um, t, 2) - (Fu1m - (Fsm + Fdm) * sp.cos(q) + F0 * sp.sin(q))
A2m = m0 * D(vm, t, 2) - (Fv1m + (Fsm + Fdm) * sp.sin(q) + F0 * sp.cos(q))
headm = sp.expand(A1m * sp.cos(q) - A2m * sp.sin(q))
check("moving glass: the projection on the turning head axis eliminates F0", sp.diff(headm, F0))
A8m = (I1 * D(th, t, 2) - (-Fu1m * lg1 * sp.sin(th) + Fv1m * lg1 * sp.cos(th)
                           - Fu2m * (l1 - lg1) * sp.sin(th) + Fv2m * (l1 - lg1) * sp.cos(th)
                           + Mk1 - c1 * (D(th, t) + D(q, t)) + k2 * (ph - th) + c2 * (D(ph, t) - D(th, t))))
A9m = (I2 * D(ph, t, 2) - (-Fu2m * lg2 * sp.sin(ph) + Fv2m * lg2 * sp.cos(ph)
                           + N * (l2 - lg2) * sp.sin(ph) + f * (l2 - lg2) * sp.cos(ph)
                           - k2 * (ph - th) - c2 * (D(ph, t) - D(th, t))))
Q, Qd, Qdd = sp.symbols("q qd qdd", real=True)
subs_m = [(D(q, t, 2), Qdd), (D(q, t), Qd), (q, Q)]


def plain_m(e):
    return sp.expand(e.subs(subs_m).subs(subs))


Sp = l1 * sp.cos(T) + l2 * sp.cos(P)
Spd = -(l1 * Td * sp.sin(T) + l2 * Pd * sp.sin(P))
# The extra tangential acceleration of the head (and so of both links) that the turning axis adds.
Vx = -L * (Qdd * sp.cos(Q) - Qd**2 * sp.sin(Q)) + 2 * Spd * Qd / sp.cos(Q)**2 + Sp * (Qdd + 2 * Qd**2 * sp.tan(Q)) / sp.cos(Q)**2
me = m1 * lg1 + m2 * l1
for label, derived, fixed, extra in [
    ("head equation", headm, E1, -M * sp.sin(Q) * Vx - c0 * Sp * Qd * sp.sin(Q) / sp.cos(Q)**2),
    ("rotation of link 1 (A8)", A8m, E2, me * sp.cos(T) * Vx + c1 * Qd),
    ("rotation of link 2 (A9)", A9m, E3, m2 * lg2 * sp.cos(P) * Vx),
]:
    e = plain_m(derived)
    check(f"moving glass: {label} with q' = q'' = 0 is the fixed-angle one at theta0 = q",
          e.subs({Qd: 0, Qdd: 0}) - fixed.subs(th0, Q))
    check(f"moving glass: {label} adds only the terms of model.rs (head acceleration Vx, damping)",
          sp.expand_trig(e - e.subs({Qd: 0, Qdd: 0}) - extra))
v3m = vm + l1 * sp.sin(th) + l2 * sp.sin(ph)
v3dm, v3ddm = plain_m(D(v3m, t)), plain_m(D(v3m, t, 2))
check("moving glass: v3' adds q' (S / cos^2 q - L cos q) to Eq. (7)",
      sp.expand_trig(v3dm - v3dm.subs({Qd: 0}) - Qd * (Sp / sp.cos(Q)**2 - L * sp.cos(Q))))
rest_m = sp.expand(v3ddm - v3ddm.coeff(Tdd) * Tdd - v3ddm.coeff(Pdd) * Pdd)
check("moving glass: v3'' adds Vx to Eq. (57), and b41, b42 are those of A33, A34 at q",
      sp.expand_trig(rest_m - rest_m.subs({Qd: 0, Qdd: 0}) - Vx)
      + sp.simplify(v3ddm.coeff(Tdd) - l1 * sp.cos(T + Q) / sp.cos(Q))
      + sp.simplify(v3ddm.coeff(Pdd) - l2 * sp.cos(P + Q) / sp.cos(Q)))

# Beyond the paper: free flight (MODEL.md, "After the lift-off"). Off the glass the tip constraint
# A15 is released: the head's position r along its (turning) axis from the holder, the spring's
# length, is a third coordinate, with the same kinematics as above: holder at H = (C0 - L cos q, y),
# axis e = (cos q, -sin q), head at H + r e. The free-body equations A1-A9 are the same, with N and
# f kept (they vanish in flight) to show that with the gap held at zero they are the contact ones.
r = sp.Function("r")(t)
uf = C0 - L * sp.cos(q) + r * sp.cos(q)
vf = y - r * sp.sin(q)
u1f, v1f = uf + lg1 * sp.cos(th), vf + lg1 * sp.sin(th)
u2f, v2f = uf + l1 * sp.cos(th) + lg2 * sp.cos(ph), vf + l1 * sp.sin(th) + lg2 * sp.sin(ph)
gapf = C0 - (uf + l1 * sp.cos(th) + l2 * sp.cos(ph))
check("free flight: the gap is (L - r) cos q - l1 cos(theta) - l2 cos(phi)", sp.expand(gapf - ((L - r) * sp.cos(q) - S_)))
Fsf, Fdf = k0 * (r - l0), c0 * D(r, t)
check("free flight: the spring's change A11 is r - l0 on the glass (r = L - S/cos q)",
      sp.simplify((r - l0).subs(r, L - S_ / sp.cos(q)) - dlm))
Fu2f, Fv2f = -N - m2 * D(u2f, t, 2), f - m2 * D(v2f, t, 2)
Fu1f, Fv1f = Fu2f - m1 * D(u1f, t, 2), Fv2f - m1 * D(v1f, t, 2)
A1f = m0 * D(uf, t, 2) - (Fu1f - (Fsf + Fdf) * sp.cos(q) + F0 * sp.sin(q))
A2f = m0 * D(vf, t, 2) - (Fv1f + (Fsf + Fdf) * sp.sin(q) + F0 * sp.cos(q))
headf = sp.expand(A1f * sp.cos(q) - A2f * sp.sin(q))
check("free flight: the projection on the head's axis eliminates F0", sp.diff(headf, F0))
A8f = (I1 * D(th, t, 2) - (-Fu1f * lg1 * sp.sin(th) + Fv1f * lg1 * sp.cos(th)
                           - Fu2f * (l1 - lg1) * sp.sin(th) + Fv2f * (l1 - lg1) * sp.cos(th)
                           + Mk1 - c1 * (D(th, t) + D(q, t)) + k2 * (ph - th) + c2 * (D(ph, t) - D(th, t))))
A9f = (I2 * D(ph, t, 2) - (-Fu2f * lg2 * sp.sin(ph) + Fv2f * lg2 * sp.cos(ph)
                           + N * (l2 - lg2) * sp.sin(ph) + f * (l2 - lg2) * sp.cos(ph)
                           - k2 * (ph - th) - c2 * (D(ph, t) - D(th, t))))
Rr, Rd, Rdd, Ydd = sp.symbols("r rd rdd ydd", real=True)
subs_f = [(D(r, t, 2), Rdd), (D(r, t), Rd), (r, Rr)]


def plain_f(e):
    return sp.expand(plain_m(e.subs(subs_f)).subs(sp.cos(w * t), Ydd / (a * w**2)))


# The compact form that flight.rs implements: M (theta'', phi'', r'') = R + G N + T f.
Lf = l0 + l1 + l2 - hd
st_, ct_, sp2, cp2, sq, cq = sp.sin(T), sp.cos(T), sp.sin(P), sp.cos(P), sp.sin(Q), sp.cos(Q)
s_t, c_t, s_p, c_p = sp.sin(T + Q), sp.cos(T + Q), sp.sin(P + Q), sp.cos(P + Q)
s_pt, c_pt = sp.sin(P - T), sp.cos(P - T)
me = m1 * lg1 + m2 * l1
Mm = sp.Matrix([[m1 * lg1**2 + m2 * l1**2 + I1, m2 * l1 * lg2 * c_pt, -me * s_t],
                [m2 * l1 * lg2 * c_pt, m2 * lg2**2 + I2, -m2 * lg2 * s_p],
                [-me * s_t, -m2 * lg2 * s_p, M]])
kh = Lf * (Qdd * sq + Qd**2 * cq)
pe, wq = 2 * Rd * Qd + Rr * Qdd, Rr * Qd**2
a0_e = kh * cq - Ydd * sq - wq
a0_n1 = -kh * st_ + Ydd * ct_ - pe * c_t + wq * s_t
a0_n2 = -kh * sp2 + Ydd * cp2 - pe * c_p + wq * s_p
m_theta = Mk1 - c1 * (Td + Qd) + k2 * (P - T) + c2 * (Pd - Td)
m_phi = -k2 * (P - T) - c2 * (Pd - Td)
Rvec = sp.Matrix([m_theta - me * a0_n1 + m2 * l1 * lg2 * Pd**2 * s_pt,
                  m_phi - m2 * lg2 * a0_n2 - m2 * l1 * lg2 * Td**2 * s_pt,
                  -k0 * (Rr - l0) - c0 * Rd - M * a0_e + me * Td**2 * c_t + m2 * lg2 * Pd**2 * c_p])
Gvec = sp.Matrix([l1 * st_, l2 * sp2, -cq])
Tvec = sp.Matrix([l1 * ct_, l2 * cp2, -sq])
acc = sp.Matrix([Tdd, Pdd, Rdd])
compact = Mm * acc - Rvec - Gvec * N - Tvec * f
for label, derived, row in [("rotation of link 1 (A8)", A8f, 0), ("rotation of link 2 (A9)", A9f, 1),
                            ("head along its axis (A1, A2)", headf, 2)]:
    check(f"free flight: {label} is row {row} of M q'' = R + G N + T f (flight.rs)",
          sp.expand_trig(plain_f(derived) - compact[row]))
# G and T are the gap's and the tip's gradients: the generalized forces of N and f.
gap_p = plain_f(gapf)
v3f = plain_f(vf + l1 * sp.sin(th) + l2 * sp.sin(ph))
check("free flight: G = d gap / d(theta, phi, r)",
      sum((sp.diff(gap_p, v) - Gvec[i])**2 for i, v in enumerate((T, P, Rr))))
check("free flight: T = d v3 / d(theta, phi, r)",
      sum((sp.diff(v3f, v) - Tvec[i])**2 for i, v in enumerate((T, P, Rr))))
# With the gap held at zero (r = L - S/cos q and its derivatives) they are the contact equations.
r_c = L - S_ / sp.cos(q)
for label, derived, contact in [("head", headf, headm), ("link 1", A8f, A8m), ("link 2", A9f, A9m)]:
    check(f"free flight: the {label} equation with the gap held at zero is the contact one",
          sp.expand_trig(plain_m(derived.subs(r, r_c).doit()) - plain_m(contact)))
# Energy: with the holder at rest (y and q constant), no damping and no tip force, the rates times
# the equations are the time derivative of T + V; so flight conserves energy.
fixed = {Qd: 0, Qdd: 0, Ydd: 0, c0: 0, c1: 0, c2: 0, N: 0, f: 0, Mk1: -k11 * (T + Q)}
Tk = sp.Rational(1, 2) * (sp.Matrix([Td, Pd, Rd]).T * Mm * sp.Matrix([Td, Pd, Rd]))[0]
V = sp.Rational(1, 2) * k0 * (Rr - l0)**2 + sp.Rational(1, 2) * k11 * (T + Q)**2 + sp.Rational(1, 2) * k2 * (P - T)**2
Edot = sum(sp.diff(Tk + V, v) * dv for v, dv in [(T, Td), (P, Pd), (Rr, Rd), (Td, Tdd), (Pd, Pdd), (Rd, Rdd)])
power = Td * compact[0] + Pd * compact[1] + Rd * compact[2]
check("free flight: with the holder at rest and no damping, rates x equations = d(T + V)/dt",
      sp.expand_trig(sp.expand((Edot - power).subs(fixed))))


# Beyond the paper: a compliant lip (MODEL.md, "A compliant lip"). The tip is no longer held on the
# glass: the flight coordinates (theta, phi, r) stay the coordinates through the whole run, and the
# glass pushes back on the tip's penetration delta = -gap with a force law N(delta, delta'):
# Kelvin-Voigt N = max(0, k delta + c delta'), Hunt-Crossley N = max(0, k delta^n (1 + d delta')).
# The equations are the flight ones above, M q'' = R + G N + T f, with that N; friction acts on it by
# the paper's rules (slip: f = -mu_d N, Eq. 11; stick: the tip held along the glass, f its reaction
# up to mu_max N, Eqs. 12-13). What contact/compliant.rs and model/flight.rs compute from them:
qdot = sp.Matrix([Td, Pd, Rd])
gap_rate = sp.expand(plain_f(D(gapf, t)))
check("compliant lip: the gap's rate is G q' - (L - r) q' sin q (flight.rs gap_dot)",
      sp.expand_trig(gap_rate - ((Gvec.T * qdot)[0] - (Lf - Rr) * Qd * sq)))
gap_acc = sp.expand(plain_f(D(gapf, t, 2)))
gap_acc_rest = l1 * Td**2 * ct_ + l2 * Pd**2 * cp2 + 2 * Rd * Qd * sq - (Lf - Rr) * (Qdd * sq + Qd**2 * cq)
check("compliant lip: g'' = G q'' + the rest of flight.rs (gap_acc_rest)",
      sp.expand_trig(gap_acc - ((Gvec.T * acc)[0] + gap_acc_rest)))
v3_acc = sp.expand(plain_f(D(vf + l1 * sp.sin(th) + l2 * sp.sin(ph), t, 2)))
Yd = sp.symbols("yd", real=True)
v3_acc_rest = Ydd - 2 * Rd * Qd * cq - Rr * (Qdd * cq - Qd**2 * sq) - l1 * Td**2 * st_ - l2 * Pd**2 * sp2
check("compliant lip: v3'' = T q'' + the rest of flight.rs (v3_acc_rest)",
      sp.expand_trig(v3_acc - ((Tvec.T * acc)[0] + v3_acc_rest)))
# Energy: with the holder at rest, no damping in the blade and the lip's damping off, the lip's
# spring stores V_c = k delta^(n+1)/(n+1), and T + V + V_c changes only by the work of friction,
# f v3' (never positive in slip, f = -mu_d N against v3'); each law's damping takes away its
# dissipation (Kelvin-Voigt c delta'^2, Hunt-Crossley k d delta^n delta'^2).
kc, cc, dc, nc = sp.symbols("k_c c_c d_c n_c", positive=True)
delta = -gap_p
delta_dot = -(Gvec.T * qdot)[0]  # the holder at rest: q' = 0
Vk = sp.Rational(1, 2) * kc * delta**2
fixed_c = {k: v for k, v in fixed.items() if k not in (N, f)}  # N is the law's, f is kept
Vh = kc * delta**(nc + 1) / (nc + 1)
for label, law, Vc, loss in [
    ("Kelvin-Voigt", kc * delta + cc * delta_dot, Vk, cc * delta_dot**2),
    ("Hunt-Crossley", kc * delta**nc * (1 + dc * delta_dot), Vh, kc * dc * delta**nc * delta_dot**2),
]:
    total = Tk + V + Vc
    Edot_c = sum(sp.diff(total, v) * dv for v, dv in [(T, Td), (P, Pd), (Rr, Rd), (Td, Tdd), (Pd, Pdd), (Rd, Rdd)])
    # On a solution M q'' - R - G N - T f = 0, so the rates times it vanish: subtract them.
    residual = (qdot.T * compact)[0].subs(N, law)
    v3_rate = (Tvec.T * qdot)[0]
    check(f"compliant lip ({label}): d(T + V + V_c)/dt = -(the law's dissipation) + f v3' on a solution",
          sp.simplify(sp.expand_trig(sp.expand((Edot_c - residual + loss - f * v3_rate).subs(fixed_c)))))
# A wrong dissipation (half of Kelvin-Voigt's) leaves a residue: the balance above is no identity.
law_kv = kc * delta + cc * delta_dot
Edot_kv = sum(sp.diff(Tk + V + Vk, v) * dv for v, dv in [(T, Td), (P, Pd), (Rr, Rd), (Td, Tdd), (Pd, Pdd), (Rd, Rdd)])
wrong = (Edot_kv - (qdot.T * compact)[0].subs(N, law_kv) + sp.Rational(1, 2) * cc * delta_dot**2 - f * v3_rate)
check("compliant lip: with half the Kelvin-Voigt dissipation the energy balance is NOT an identity",
      0 if sp.simplify(sp.expand_trig(sp.expand(wrong.subs(fixed_c)))) != 0 else 1)
# Kelvin-Voigt's c = 2 zeta sqrt(k / w_NN) depends on the configuration: any c(q) >= 0 dissipates
# c(q) delta'^2 (it multiplies delta' only, and stores nothing).
cq_ = sp.Function("c_q")(T, P, Rr)
law_cq = kc * delta + cq_ * delta_dot
check("compliant lip (Kelvin-Voigt, c = c(q)): d(T + V + V_c)/dt = -c(q) delta'^2 + f v3' on a solution",
      sp.simplify(sp.expand_trig(sp.expand((Edot_kv - (qdot.T * compact)[0].subs(N, law_cq)
                                            + cq_ * delta_dot**2 - f * v3_rate).subs(fixed_c)))))
Mi = sp.MatrixSymbol("Minv", 3, 3)
Rs, Gs, Ts = sp.MatrixSymbol("Rv", 3, 1), sp.MatrixSymbol("Gv", 3, 1), sp.MatrixSymbol("Tv", 3, 1)
# The rigid limit. Along the normal, with q'' = M^-1 (R + G N + T f) and f = -mu N in slip,
# g'' = G q'' + gap_acc_rest = a + D N with a the free tip's g'' (N = 0) and D = w_NN - mu w_NT
# (w_NN = G M^-1 G^T, w_NT = G M^-1 T^T): checked here with M^-1 a symbolic matrix. So the rigid N
# (g'' = 0) is -a/D; on a Kelvin-Voigt lip (slow forces frozen) delta = -g obeys
# delta'' + D c delta' + D k delta = -a, whose rest point carries N = k delta = -a/D for every k and
# is stable iff D > 0 (both coefficients positive), its transient decaying in ~1/(zeta sqrt(k w_NN)):
# where rigid contact is unique the lip tends to it, and the rigid rows are the flight equations with
# the gap held at zero (the free-flight checks above); where D < 0 (Painleve) the penetration grows:
# no limit, the case the stiff limit's impacts take up (contact/limit.rs).
mu_s, rest_s = sp.symbols("mu g_rest", real=True)
qdd_slip = Mi * (Rs + Gs * N - Ts * mu_s * N)
g_acc = (Gs.T * qdd_slip)[0, 0] + rest_s
a_free = (Gs.T * Mi * Rs)[0, 0] + rest_s
D_slip = (Gs.T * Mi * Gs)[0, 0] - mu_s * (Gs.T * Mi * Ts)[0, 0]
check("compliant lip: along the normal in slip, g'' = a + D N with D = w_NN - mu w_NT",
      sp.simplify(sp.expand(g_acc - a_free - D_slip * N)))
# In stick the tip is held along the glass by the Baumgarte row (Eq. 47 on Phi = v3 - alpha):
# T q'' = b with b = -v3_acc_rest - beta1 v3' - beta2 Phi, f its unknown reaction. With
# q'' = M^-1 (R + G N + T f) that gives f = (b - T M^-1 (R + G N)) / (T M^-1 T^T) (contact/compliant.rs).
bsym = sp.symbols("b", real=True)
f_stick = (bsym - (Ts.T * Mi * (Rs + Gs * N))[0, 0]) / (Ts.T * Mi * Ts)[0, 0]
qdd_stick = Mi * (Rs + Gs * N + Ts * f_stick)
check("compliant lip: the stick reaction f holds T q'' = b",
      sp.simplify((Ts.T * qdd_stick)[0, 0].expand() - bsym))

if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    print(f"\n{len(failures)} failed check(s)" + (": " + ", ".join(failures) if failures else ""))
    sys.exit(1 if failures else 0)
