#!/usr/bin/env python3
"""SymPy's KanesMethod on eomgen's Gough-Stewart platform (generators::stewart).

The same mechanism, symbols for every parameter as in eomgen: the plate (frame P, body
rotations x(alpha), y(beta), z(gamma); centre of mass at (x, y, z)), six legs, each a
frame L_i = z(psi_i), y(theta_i) (constant), then x(a_i), y(b_i) at the base point
(bx_i, by_i, 0), a cylinder (mass mc, a rod of length lc from the base point) and a
piston (mass mp, a rod of length lp ending at the tip, s_i from the base point), the
actuator force u_i between them along the leg; gravity -g along z. The tips coincide
with the plate points (px_i, py_i, 0) in P: 18 configuration constraints, their time
derivatives the 18 velocity constraints; the plate's pose and speeds independent, the
legs' dependent, u = q_dot.

Usage: sympy_stewart.py [--linearize]  -> prints the seconds of each stage; KanesMethod's
kanes_equations (Fr + Fr* in the independent speeds, the dependent ones eliminated by
an unsimplified LU solve, as SymPy returns them) and, with --linearize, the linear
model about the home pose (KanesMethod.linearize, A and B): run it under `timeout`.
"""
import sys
import time

import sympy as sp
from sympy.physics import mechanics as me


def stewart():
    t0 = time.perf_counter()
    plate_q = me.dynamicsymbols("x y z alpha beta gamma")
    plate_u = me.dynamicsymbols("ux uy uz ualpha ubeta ugamma")
    g, mP, JPx, JPy, JPz, mc, lc, mp, lp = sp.symbols("g mP JPx JPy JPz mc lc mp lp")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    P = N.orientnew("P", "Body", plate_q[3:], "XYZ")
    C = O.locatenew("C", plate_q[0] * N.x + plate_q[1] * N.y + plate_q[2] * N.z)
    qd_to_u = dict(zip([q.diff() for q in plate_q], plate_u))
    bodies = [me.RigidBody("plate", C, P, mP, (me.inertia(P, JPx, JPy, JPz), C))]
    loads = [(C, -mP * g * N.z)]
    leg_q, leg_u, constraints = [], [], []
    for i in range(1, 7):
        a, b, s = me.dynamicsymbols(f"a{i} b{i} s{i}")
        ua, ub, us = me.dynamicsymbols(f"ua{i} ub{i} us{i}")
        leg_q += [a, b, s]
        leg_u += [ua, ub, us]
        qd_to_u.update({a.diff(): ua, b.diff(): ub, s.diff(): us})
        bx, by, px, py, psi, theta, force = sp.symbols(f"bx{i} by{i} px{i} py{i} psi{i} theta{i} u{i}")
        L0 = N.orientnew(f"L0{i}", "Body", [psi, theta, 0], "ZYX")
        L = L0.orientnew(f"L{i}", "Body", [a, b, 0], "XYZ")
        base = O.locatenew(f"base{i}", bx * N.x + by * N.y)
        tip = base.locatenew(f"tip{i}", s * L.z)
        plate_point = C.locatenew(f"plate{i}", px * P.x + py * P.y)
        cyl = base.locatenew(f"cyl{i}", lc / 2 * L.z)
        piston = tip.locatenew(f"piston{i}", -lp / 2 * L.z)
        gap = tip.pos_from(O) - plate_point.pos_from(O)
        constraints += [gap.dot(N.x), gap.dot(N.y), gap.dot(N.z)]
        for point, mass, length in [(cyl, mc, lc), (piston, mp, lp)]:
            rod = mass * length**2 / 12
            bodies.append(me.RigidBody(f"{point.name}", point, L, mass, (me.inertia(L, rod, rod, 0), point)))
            loads.append((point, -mass * g * N.z))
        loads += [(piston, force * L.z), (cyl, -force * L.z)]
    q = list(plate_q) + leg_q
    u = list(plate_u) + leg_u
    for body in bodies:
        body.masscenter.set_vel(N, body.masscenter.pos_from(O).dt(N).subs(qd_to_u))
        body.frame.set_ang_vel(N, body.frame.ang_vel_in(N).subs(qd_to_u))
    velocity = [sp.diff(c, me.dynamicsymbols._t).subs(qd_to_u) for c in constraints]
    kd = [qi.diff() - ui for qi, ui in zip(q, u)]
    t1 = time.perf_counter()
    print(f"model and constraints: {t1 - t0:.2f} s", flush=True)
    kane = me.KanesMethod(
        N,
        q_ind=list(plate_q),
        u_ind=list(plate_u),
        kd_eqs=kd,
        q_dependent=leg_q,
        configuration_constraints=constraints,
        u_dependent=leg_u,
        velocity_constraints=velocity,
    )
    t2 = time.perf_counter()
    print(f"KanesMethod (velocity constraints solved for the dependent speeds): {t2 - t1:.2f} s", flush=True)
    fr, frstar = kane.kanes_equations(bodies, loads)
    t3 = time.perf_counter()
    print(f"kanes_equations: {t3 - t2:.2f} s", flush=True)
    print(f"total: {t3 - t0:.2f} s, mass matrix {kane.mass_matrix.shape}", flush=True)
    if "--linearize" in sys.argv:
        # About the home pose (a_i = b_i = 0, s_i = L0_i, the plate level at h0, at rest,
        # every symbol kept), A and B as KanesMethod.linearize gives them.
        h0 = sp.Symbol("h0")
        point = {qi: 0 for qi in q}
        point.update({ui: 0 for ui in u})
        point[plate_q[2]] = h0
        for i in range(1, 7):
            point[leg_q[3 * i - 1]] = sp.Symbol(f"L0{i}")
        a, b, _ = kane.linearize(A_and_B=True, op_point=point)
        t4 = time.perf_counter()
        print(f"linearize: {t4 - t3:.2f} s, A {a.shape}, B {b.shape}", flush=True)


if __name__ == "__main__":
    sys.setrecursionlimit(100000)
    stewart()
