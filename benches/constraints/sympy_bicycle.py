#!/usr/bin/env python3
"""SymPy's KanesMethod on the Whipple bicycle of examples/constrained/bicycle.json (issue 24).

The mechanism of the example built a second time, with SymPy's own kinematics and
rolling conditions: axes x forward, y right, z down; frames L = N.z(psi) then x(phi),
B = L.y(theta), the rear wheel R = B.y(thR), the fork F = B.y(lam) then z(delta), the
front wheel W = F.y(thF), H = F.y(-lam) (the axes of the benchmark's fork inertia).
The rear hub is rR above the rear contact (x, y) along -L.z; the steering head and the
front hub are placed as in the example; every body's mass centre and inertia as the
benchmark's Table 1 (the fork's inertia about H's axes, written with sympy's inertia()).
The front contact point is the hub plus rF times the unit vector of N.z perpendicular
to the wheel's axle, and its height is the holonomic constraint; the no-slip
conditions are the N.x and N.y components of the velocity of each wheel's material
point at its contact (v_hub + omega x r_contact), derived by SymPy here. Speeds u = q_dot;
independent u: phi, thR, delta; dependent: theta, x, y, psi, thF through the time
derivative of the contact condition and the four no-slip rows. Inputs: a roll torque
T_phi on the rear frame about L.x (the ground reaction), a steer torque T_delta between
fork and frame about F.z.

At random consistent states (random angles and parameters within 20 % of the
benchmark's; theta from the contact condition by Newton at 30 digits; the independent
rates random, the dependent ones from the velocity constraints) it evaluates SymPy's
u_dot = M^-1 F (KanesMethod's mass_matrix and forcing with velocity constraints cover
all eight u_dot) at 30 digits. --write-fixture writes tests/data/sympy_bicycle.json, the
reference of tests/bicycle.rs (eomgen's reduced accelerations at the same states; that
test needs no SymPy). Prints the time of SymPy's derivation beside eomgen's whole CLI
run (derive + linearize about steady running + emit Rust; fastest of --runs).

Usage: benches/constraints/sympy_bicycle.py [--states N] [--seed S] [--runs K] [--write-fixture]
eomgen: $EOMGEN or the release binary (built first, not timed); the Symbolica lock
$EOMGEN_LOCK (default /tmp/eomgen-symbolica.lock) is taken around the eomgen runs, so
do not run this script itself under that lock.
"""
import argparse
import json
import os
import random
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mpmath
import sympy as sp
from sympy.physics import mechanics as me

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "examples/constrained/bicycle.json"
FIXTURE = ROOT / "tests/data/sympy_bicycle.json"
DPS = 30

BENCHMARK = dict(
    w=1.02, c=0.08, lam=mpmath.pi / 10, g=9.81, rR=0.3, mR=2.0, IRxx=0.0603, IRyy=0.12,
    xB=0.3, zB=-0.9, mB=85.0, IBxx=9.2, IByy=11.0, IBzz=2.8, IBxz=2.4,
    xH=0.9, zH=-0.7, mH=4.0, IHxx=0.05892, IHyy=0.06, IHzz=0.00708, IHxz=-0.00756,
    rF=0.35, mF=3.0, IFxx=0.1405, IFyy=0.28,
)
COORDS = ["x", "y", "psi", "phi", "theta", "thR", "delta", "thF"]
INDEPENDENT = ["phi", "thR", "delta"]
DEPENDENT = ["theta", "x", "y", "psi", "thF"]


def sympy_bicycle():
    """KanesMethod's Whipple bicycle; returns (seconds, q, u, params, inputs, holonomic, vc, M, F, speeds)."""
    t0 = time.perf_counter()
    q = me.dynamicsymbols(" ".join(COORDS))
    x, y, psi, phi, theta, thR, delta, thF = q
    u = me.dynamicsymbols(" ".join("u_" + n for n in COORDS))
    qd = {qi.diff(me.dynamicsymbols._t): ui for qi, ui in zip(q, u)}
    p = {k: sp.Symbol(k) for k in BENCHMARK}
    T_phi, T_delta = sp.symbols("T_phi T_delta")
    lam, rR, rF, c, w = p["lam"], p["rR"], p["rF"], p["c"], p["w"]

    N = me.ReferenceFrame("N")
    Y = N.orientnew("Y", "Axis", [psi, N.z])
    L = Y.orientnew("L", "Axis", [phi, Y.x])
    B = L.orientnew("B", "Axis", [theta, L.y])
    R = B.orientnew("R", "Axis", [thR, B.y])
    F0 = B.orientnew("F0", "Axis", [lam, B.y])
    F = F0.orientnew("F", "Axis", [delta, F0.z])
    W = F.orientnew("W", "Axis", [thF, F.y])
    H = F.orientnew("H", "Axis", [-lam, F.y])
    for fr in (Y, L, B, R, F0, F, W, H):
        fr.set_ang_vel(N, fr.ang_vel_in(N).subs(qd))

    O = me.Point("O")
    O.set_vel(N, 0)
    cR = O.locatenew("cR", x * N.x + y * N.y)
    hubR = cR.locatenew("hubR", -rR * L.z)
    k = c * sp.sin(lam) + rF * sp.cos(lam)
    head = hubR.locatenew("head", (w + c - k * sp.sin(lam)) * B.x + (rR - k * sp.cos(lam)) * B.z)
    hubF = head.locatenew("hubF", (rF * sp.sin(lam) - c * sp.cos(lam)) * F.x)
    sB = hubR.locatenew("sB", p["xB"] * B.x + (p["zB"] + rR) * B.z)
    sH = head.locatenew("sH", (p["xH"] - (w + c - k * sp.sin(lam))) * H.x + (p["zH"] + k * sp.cos(lam)) * H.z)
    for pt in (cR, hubR, head, hubF, sB, sH):
        pt.set_vel(N, pt.pos_from(O).dt(N).subs(qd))

    # The front contact: rF along the downward direction in the wheel's plane.
    a = W.y
    down = N.z - N.z.dot(a) * a
    dF = down / sp.sqrt(1 - N.z.dot(a) ** 2)
    cF = hubF.locatenew("cF", rF * dF)
    holonomic = cF.pos_from(O).dot(N.z)
    # The material points of the wheels at their contacts.
    PR = hubR.locatenew("PR", rR * L.z)
    PR.v2pt_theory(hubR, N, R)
    PF = hubF.locatenew("PF", rF * dF)
    PF.v2pt_theory(hubF, N, W)
    vc = [sp.diff(holonomic, me.dynamicsymbols._t).subs(qd)]
    vc += [PR.vel(N).dot(N.x), PR.vel(N).dot(N.y), PF.vel(N).dot(N.x), PF.vel(N).dot(N.y)]

    bodies = [
        me.RigidBody("rear_wheel", hubR, R, p["mR"], (me.inertia(R, p["IRxx"], p["IRyy"], p["IRxx"]), hubR)),
        me.RigidBody("frame", sB, B, p["mB"], (me.inertia(B, p["IBxx"], p["IByy"], p["IBzz"], izx=p["IBxz"]), sB)),
        me.RigidBody("fork", sH, F, p["mH"], (me.inertia(H, p["IHxx"], p["IHyy"], p["IHzz"], izx=p["IHxz"]), sH)),
        me.RigidBody("front_wheel", hubF, W, p["mF"], (me.inertia(W, p["IFxx"], p["IFyy"], p["IFxx"]), hubF)),
    ]
    g = p["g"]
    loads = [(b.masscenter, b.mass * g * N.z) for b in bodies]
    loads += [(B, T_phi * Y.x - T_delta * F.z), (F, T_delta * F.z)]
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    ind = [u[COORDS.index(n)] for n in INDEPENDENT]
    dep = [u[COORDS.index(n)] for n in DEPENDENT]
    kane = me.KanesMethod(N, q_ind=q, u_ind=ind, kd_eqs=kd, u_dependent=dep, velocity_constraints=vc)
    kane.kanes_equations(bodies, loads)
    mm, f = kane.mass_matrix, kane.forcing
    secs = time.perf_counter() - t0
    return secs, q, u, p, [T_phi, T_delta], holonomic, vc, mm, f, list(kane.u)


TIMER = (
    "import subprocess, sys, time\n"
    "t0 = time.perf_counter()\n"
    "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
    "print(time.perf_counter() - t0)\n"
)


def eomgen_time(runs):
    """The fastest of `runs` whole CLI runs: derive + linearize + emit Rust."""
    cmd = os.environ.get("EOMGEN")
    if cmd:
        cmd = shlex.split(cmd)
    else:
        subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "eomgen"], cwd=ROOT, check=True)
        target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        cmd = [str(target / "release/eomgen")]
    lock = os.environ.get("EOMGEN_LOCK", "/tmp/eomgen-symbolica.lock")
    wrap = ["flock", lock] if lock and shutil.which("flock") else []
    with tempfile.TemporaryDirectory() as tmp:
        argv = wrap + [sys.executable, "-c", TIMER] + cmd
        argv += ["derive", str(MODEL), "--emit", "rust", "-o", str(Path(tmp) / "bicycle.rs")]
        return min(float(subprocess.run(argv, check=True, capture_output=True, text=True).stdout) for _ in range(runs))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", type=int, default=12)
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--write-fixture", action="store_true")
    ap.add_argument("--no-eomgen", action="store_true", help="skip timing eomgen")
    args = ap.parse_args()
    mpmath.mp.dps = DPS

    secs, q, u, p, inputs, holonomic, vc, mm, f, speeds = sympy_bicycle()
    print(f"SymPy {sp.__version__} KanesMethod (frames, points, constraints, kanes_equations): {secs:.1f} s")
    # Everything as functions of plain symbols.
    qs = sp.symbols(" ".join(COORDS))
    us = sp.symbols(" ".join(n + "_dot" for n in COORDS))
    plain = dict(zip(q, qs)) | dict(zip(u, us))
    names = list(BENCHMARK)
    args_ = list(qs) + list(us) + [p[n] for n in names] + inputs
    t1 = time.perf_counter()
    f_hol = sp.lambdify(args_, holonomic.xreplace(plain), modules="mpmath")
    f_vc = sp.lambdify(args_, sp.Matrix(vc).xreplace(plain), modules="mpmath")
    f_m = sp.lambdify(args_, mm.xreplace(plain), modules="mpmath")
    f_f = sp.lambdify(args_, f.xreplace(plain), modules="mpmath")
    print(f"  lambdify: {time.perf_counter() - t1:.1f} s")
    order = [str(s.func) if hasattr(s, "func") else str(s) for s in speeds]
    order = [n[2:] for n in order]  # u_phi -> phi

    rng = random.Random(args.seed)
    states = []
    worst_phi = 0
    for _ in range(args.states):
        par = {n: mpmath.mpf(v) * (1 + mpmath.mpf(rng.uniform(-0.2, 0.2))) for n, v in BENCHMARK.items()}
        par["T_phi"], par["T_delta"] = mpmath.mpf(rng.uniform(-5, 5)), mpmath.mpf(rng.uniform(-2, 2))
        qv = {
            "x": rng.uniform(-2, 2), "y": rng.uniform(-2, 2), "psi": rng.uniform(-3.1, 3.1),
            "phi": rng.uniform(-0.6, 0.6), "theta": 0.0, "thR": rng.uniform(-3.1, 3.1),
            "delta": rng.uniform(-0.8, 0.8), "thF": rng.uniform(-3.1, 3.1),
        }
        qv = {k: mpmath.mpf(v) for k, v in qv.items()}
        pv = [par[n] for n in names] + [par["T_phi"], par["T_delta"]]

        def call(fn, qd):
            return fn(*[qv[n] for n in COORDS], *[qd[n] for n in COORDS], *pv)

        zero = {n: mpmath.mpf(0) for n in COORDS}

        def hol(th):
            qv["theta"] = th
            return call(f_hol, zero)

        qv["theta"] = mpmath.findroot(hol, mpmath.mpf(0))
        worst_phi = max(worst_phi, abs(call(f_hol, zero)))
        # Dependent rates from the velocity constraints (linear in the rates).
        qd = {n: mpmath.mpf(rng.uniform(-3, 3)) for n in INDEPENDENT}
        qd["thR"] = mpmath.mpf(rng.uniform(-20, 0))  # rolling forward
        base = dict(zero) | qd
        r0 = call(f_vc, base)
        cols = []
        for n in DEPENDENT:
            e = dict(base)
            e[n] = mpmath.mpf(1)
            r1 = call(f_vc, e)
            cols.append([r1[i] - r0[i] for i in range(5)])
        a = mpmath.matrix([[cols[j][i] for j in range(5)] for i in range(5)])
        sol = mpmath.lu_solve(a, -mpmath.matrix([r0[i] for i in range(5)]))
        for j, n in enumerate(DEPENDENT):
            qd[n] = sol[j]
        full = dict(zero) | qd
        res = call(f_vc, full)
        assert max(abs(res[i]) for i in range(5)) < mpmath.mpf(10) ** -20, res
        ud = mpmath.lu_solve(call(f_m, full), call(f_f, full))
        acc = {order[i]: ud[i] for i in range(len(order))}
        values = {n: float(qv[n]) for n in COORDS} | {n + "_dot": float(full[n]) for n in COORDS}
        values |= {n: float(par[n]) for n in names} | {"T_phi": float(par["T_phi"]), "T_delta": float(par["T_delta"])}
        states.append({"values": values, "accelerations": [float(acc[n]) for n in INDEPENDENT]})
    print(f"  {args.states} random consistent states (max |Phi| {float(worst_phi):.1e}); u_dot at {DPS} digits")
    if not args.no_eomgen:
        print(f"  eomgen derive + linearize + emit Rust (whole CLI): {eomgen_time(args.runs):.2f} s (fastest of {args.runs})")
    if args.write_fixture:
        fixture = {
            "description": (
                "SymPy's KanesMethod on the Whipple bicycle of examples/constrained/bicycle.json, written by "
                "benches/constraints/sympy_bicycle.py --write-fixture: at each state (all coordinates on the "
                "contact condition, all rates on the velocity constraints, parameters within 20 % of the "
                "benchmark's, the inputs T_phi, T_delta) the independent accelerations [phi_ddot, thR_ddot, "
                "delta_ddot] = SymPy's u_dot (u = q_dot), from M^-1 F at 30 digits."
            ),
            "sympy": sp.__version__,
            "seed": args.seed,
            "accelerations": [n + "_ddot" for n in INDEPENDENT],
            "states": states,
        }
        FIXTURE.write_text(json.dumps(fixture, indent=1) + "\n")
        print(f"  wrote {FIXTURE.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
