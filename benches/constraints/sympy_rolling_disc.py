#!/usr/bin/env python3
"""SymPy's rolling disc against eomgen's reduced equations (issue 15).

The disc of examples/constrained/rolling_disc.json, built a second time with SymPy's
KanesMethod (sympy.physics.mechanics; cf. SymPy's test_kane.py test_rolling_disc):
a thin uniform disc (mass m, radius r) rolling without slipping on the horizontal
plane under gravity g. Coordinates x, y (contact point), yaw q1, lean q2, spin q3;
frames Y = N.z(q1), L = Y.x(q2), R = L.y(q3); centre r*L.z above the contact point.
The generalized speeds are the coordinate rates, u = q_dot (kinematic differential
equations q_dot - u = 0), so that KanesMethod's independent u_dot (u1, u2, u3) are
directly eomgen's q1_ddot, q2_ddot, q3_ddot. u_x, u_y are dependent through the
velocity constraints, which SymPy derives here on its own: the horizontal components of
the velocity of the disc's material point at the contact (v_S + omega x (-r L.z)).

At random consistent states (random angles with the lean away from 0 and +-pi/2, random
angle rates, random positive m, r, g; u_x, u_y from the constraints) it compares
eomgen's q_ddot_i = M_r^-1 (Q_r - h_r), parsed from `eomgen derive`'s JSON, with
SymPy's u_dot = M^-1 F (KanesMethod.mass_matrix and .forcing, which with velocity
constraints cover all five u_dot). Both sides are evaluated with mpmath at 30 digits, so
the difference measures the equations, not the rounding. Prints the maximum relative
difference and the two derivation times (the fastest of --runs, default 3; eomgen's
measured inside the lock, the whole CLI run: start, derivation, JSON); exits 1 above
1e-10.

Usage (from anywhere):
    benches/constraints/sympy_rolling_disc.py [--states N] [--seed S] [--runs K] [--write-fixture]
--write-fixture writes tests/data/sympy_rolling_disc.json (states, parameters, SymPy's
u_dot), the reference of tests/sympy_rolling_disc.rs, which needs no SymPy.

eomgen: the command in $EOMGEN (e.g. EOMGEN=/tmp/eomgen-main); by default the release
binary, built first with `cargo build --release --quiet --bin eomgen` in the repository
(as `cargo run --release --quiet --`, but the build is not timed). The script takes the
machine-wide Symbolica lock itself around the eomgen run:
    flock /tmp/eomgen-symbolica.lock <eomgen> derive MODEL -o OUT
(the lock file from $EOMGEN_LOCK; EOMGEN_LOCK= runs without it). So do NOT run this
script itself under `flock /tmp/eomgen-symbolica.lock` (it would wait for itself).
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
from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations
from sympy.physics import mechanics as me

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "examples/constrained/rolling_disc.json"
FIXTURE = ROOT / "tests/data/sympy_rolling_disc.json"
TOL = 1e-10
DPS = 30


def sympy_disc():
    """KanesMethod's rolling disc; returns (seconds, symbols, M, F, speeds)."""
    t0 = time.perf_counter()
    x, y, q1, q2, q3 = me.dynamicsymbols("x y q1 q2 q3")
    ux, uy, u1, u2, u3 = me.dynamicsymbols("ux uy u1 u2 u3")
    m, r, g = sp.symbols("m r g", positive=True)
    N = me.ReferenceFrame("N")
    Y = N.orientnew("Y", "Axis", [q1, N.z])
    Y.set_ang_vel(N, u1 * N.z)
    L = Y.orientnew("L", "Axis", [q2, Y.x])
    L.set_ang_vel(Y, u2 * Y.x)
    R = L.orientnew("R", "Axis", [q3, L.y])
    R.set_ang_vel(L, u3 * L.y)
    O = me.Point("O")
    O.set_vel(N, 0)
    C = O.locatenew("C", x * N.x + y * N.y)  # the contact point, a point of the plane
    C.set_vel(N, ux * N.x + uy * N.y)
    S = C.locatenew("S", r * L.z)  # the centre
    S.v2pt_theory(C, N, L)
    P = S.locatenew("P", -r * L.z)  # the disc's material point at the contact
    P.v2pt_theory(S, N, R)
    vc = [sp.trigsimp(P.vel(N).dot(N.x)), sp.trigsimp(P.vel(N).dot(N.y))]
    disc = me.RigidBody("disc", S, R, m, (me.inertia(L, m * r**2 / 4, m * r**2 / 2, m * r**2 / 4), S))
    q = [x, y, q1, q2, q3]
    u = [ux, uy, u1, u2, u3]
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    kane = me.KanesMethod(
        N, q_ind=q, u_ind=[u1, u2, u3], kd_eqs=kd, u_dependent=[ux, uy], velocity_constraints=vc
    )
    kane.kanes_equations([disc], [(S, -m * g * N.z)])
    mm, f = kane.mass_matrix, kane.forcing
    secs = time.perf_counter() - t0
    return secs, dict(q=q, u=u, params=[m, r, g], vc=vc), mm, f, list(kane.u)


# Times the eomgen run inside the lock, so that waiting for another user of Symbolica
# is not counted.
TIMER = (
    "import subprocess, sys, time\n"
    "t0 = time.perf_counter()\n"
    "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
    "print(time.perf_counter() - t0)\n"
)


def eomgen_derive(model, out, runs):
    """Runs `eomgen derive` on the model `runs` times; returns (fastest seconds, JSON)."""
    cmd = os.environ.get("EOMGEN")
    if cmd:
        cmd = shlex.split(cmd)
    else:
        subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "eomgen"], cwd=ROOT, check=True)
        target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        cmd = [str(target / "release/eomgen")]
    lock = os.environ.get("EOMGEN_LOCK", "/tmp/eomgen-symbolica.lock")
    wrap = ["flock", lock] if lock and shutil.which("flock") else []
    # Symbolica prints a banner to stdout, eomgen its progress to stderr: both dropped.
    argv = wrap + [sys.executable, "-c", TIMER] + cmd + ["derive", str(model), "-o", str(out)]
    secs = min(
        float(subprocess.run(argv, cwd=ROOT, check=True, capture_output=True, text=True).stdout)
        for _ in range(runs)
    )
    return secs, json.loads(Path(out).read_text())


def eomgen_reduced(doc):
    """The reduced equations of eomgen's JSON as SymPy expressions."""
    names = doc["coordinates"] + doc["velocities"] + list(doc["parameters"]) + doc["inputs"] + [doc["time"]]
    local = {n: sp.Symbol(n) for n in names}
    tr = standard_transformations + (convert_xor,)

    def p(s):
        return parse_expr(s, local_dict=local, transformations=tr)

    red = doc["constraints"]["reduced"]
    mr = sp.Matrix([[p(e) for e in row] for row in red["mass_matrix"]])
    h = sp.Matrix([p(e) for e in red["h"]])
    qr = sp.Matrix([p(e) for e in red["generalized_forces"]])
    return local, mr, h, qr, doc["constraints"]["independent_velocities"]


def mp_solve(a, b):
    return mpmath.lu_solve(mpmath.matrix(a.tolist()), mpmath.matrix(b.tolist()))


def random_state(rng):
    sign = rng.choice([-1.0, 1.0])
    st = {
        "x": rng.uniform(-2, 2),
        "y": rng.uniform(-2, 2),
        "q1": rng.uniform(-3.1, 3.1),
        "q2": sign * rng.uniform(0.15, 1.4),  # lean away from 0 and +-pi/2
        "q3": rng.uniform(-3.1, 3.1),
        "q1_dot": rng.uniform(-3, 3),
        "q2_dot": rng.uniform(-3, 3),
        "q3_dot": rng.uniform(-6, 6),
        "m": rng.uniform(0.5, 3.0),
        "r": rng.uniform(0.2, 1.5),
        "g": rng.uniform(5.0, 15.0),
    }
    # The dependent rates from the rolling constraints (reported in the fixture).
    st["x_dot"] = st["r"] * st["q3_dot"] * mpmath.cos(st["q1"])
    st["y_dot"] = st["r"] * st["q3_dot"] * mpmath.sin(st["q1"])
    st["x_dot"], st["y_dot"] = float(st["x_dot"]), float(st["y_dot"])
    return st


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", type=int, default=20)
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--runs", type=int, default=3, help="timed runs of each side (the fastest is shown)")
    ap.add_argument("--model", type=Path, default=MODEL, help="the eomgen model (default: the example)")
    ap.add_argument("--write-fixture", action="store_true")
    args = ap.parse_args()
    mpmath.mp.dps = DPS

    sympy_secs, sym, mm, f, speeds = min((sympy_disc() for _ in range(args.runs)), key=lambda x: x[0])
    with tempfile.TemporaryDirectory() as tmp:
        eomgen_secs, doc = eomgen_derive(args.model, Path(tmp) / "rolling_disc.json", args.runs)
    local, mr, h, qr, indep = eomgen_reduced(doc)
    assert indep == ["q1_dot", "q2_dot", "q3_dot"], indep

    q, u = sym["q"], sym["u"]
    m, r, g = sym["params"]
    # SymPy: u_dot = M^-1 F over (u1, u2, u3, ux, uy) in KanesMethod's order.
    sargs = q + u + [m, r, g]
    k_m = sp.lambdify(sargs, mm, modules="mpmath")
    k_f = sp.lambdify(sargs, f, modules="mpmath")
    k_vc = sp.lambdify(sargs, sp.Matrix(sym["vc"]), modules="mpmath")
    pick = [speeds.index(s) for s in u[2:]]
    # eomgen: q_ddot_i = M_r^-1 (Q_r - h_r).
    enames = ["x", "y", "q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot", "m", "r", "g"]
    eargs = [local[n] for n in enames]
    e_m = sp.lambdify(eargs, mr, modules="mpmath")
    e_rhs = sp.lambdify(eargs, qr - h, modules="mpmath")

    rng = random.Random(args.seed)
    worst, states = 0.0, []
    for _ in range(args.states):
        st = random_state(rng)
        v = {k: mpmath.mpf(val) for k, val in st.items()}
        qv = [v[n] for n in ["x", "y", "q1", "q2", "q3"]]
        uv = [v["x_dot"], v["y_dot"], v["q1_dot"], v["q2_dot"], v["q3_dot"]]
        # u_x, u_y exact to 30 digits on the constraint (the rounded fixture values are
        # within 1e-16; the independent accelerations do not depend on u_x, u_y anyway
        # once the constraints hold).
        uv[0] = v["r"] * v["q3_dot"] * mpmath.cos(v["q1"])
        uv[1] = v["r"] * v["q3_dot"] * mpmath.sin(v["q1"])
        pv = [v["m"], v["r"], v["g"]]
        res = k_vc(*qv, *uv, *pv)
        assert max(abs(res[i]) for i in range(2)) < mpmath.mpf(10) ** (-25), res
        ud = mp_solve(k_m(*qv, *uv, *pv), k_f(*qv, *uv, *pv))
        ref = [ud[i] for i in pick]
        ours = mp_solve(e_m(*[v[n] for n in enames]), e_rhs(*[v[n] for n in enames]))
        for a, b in zip(ours, ref):
            rel = abs(a - b) / max(abs(a), abs(b))
            worst = max(worst, float(rel))
        states.append({"values": st, "accelerations": [float(a) for a in ref]})

    print(f"rolling disc: {args.states} random consistent states, eomgen's q_ddot_i vs SymPy's u_dot_i")
    print(f"  max relative difference: {worst:.3e} (tolerance {TOL:g}; both evaluated at {DPS} digits)")
    print(f"  SymPy {sp.__version__} KanesMethod (build + kanes_equations): {sympy_secs:.3f} s (fastest of {args.runs})")
    print(f"  eomgen derive (the whole CLI run, JSON output):       {eomgen_secs:.3f} s (fastest of {args.runs})")
    if args.write_fixture:
        fixture = {
            "description": (
                "SymPy's KanesMethod on examples/constrained/rolling_disc.json, written by "
                "benches/constraints/sympy_rolling_disc.py --write-fixture: at each state "
                "(coordinates, angle rates, the dependent rates x_dot, y_dot on the rolling "
                "constraints, parameters m, r, g) the independent accelerations "
                "[q1_ddot, q2_ddot, q3_ddot] = SymPy's [u1_dot, u2_dot, u3_dot] (u = q_dot), "
                "from M^-1 F evaluated at 30 digits."
            ),
            "sympy": sp.__version__,
            "seed": args.seed,
            "accelerations": ["q1_ddot", "q2_ddot", "q3_ddot"],
            "states": states,
        }
        FIXTURE.write_text(json.dumps(fixture, indent=1) + "\n")
        print(f"  wrote {FIXTURE.relative_to(ROOT)}")
    if not worst <= TOL:
        print("FAIL: the reduced equations disagree", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
