#!/usr/bin/env python3
"""A URDF robot's free motion under gravity by Pinocchio's ABA, integrated by SciPy's
DOP853: the peer of `eomgen simulate` in benches/simulate/run.sh.

    python3 benches/simulate/pinocchio_dop853.py ROBOT.urdf --t-end 10 --rtol 1e-8 --atol 1e-10 \
        --initial '{"shoulder_lift_joint": -1.0}' [--compare eomgen.csv] [--runs 3]

Zero joint torques; the initial angles are named by joint (the rest 0, velocities 0).
Prints the whole integration's time (best of --runs), the number of right-hand-side
evaluations and the time per evaluation (the Python binding's call included), and with
--compare the largest difference from eomgen's CSV at its output times up to 1 s (both
integrators at the same tolerances: the difference is the integration error, not a
model difference; later the motion is chaotic).
"""
import argparse
import json
import sys
import time

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent.parent))
from pinocchio_urdf import configuration  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("urdf")
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--atol", type=float, default=1e-10)
    ap.add_argument("--initial", default="{}")
    ap.add_argument("--compare")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    model = pin.buildModelFromUrdf(args.urdf)
    data = model.createData()
    names = [model.names[i] for i in range(1, model.njoints)]
    n = model.nv
    z0 = np.zeros(2 * n)
    for k, v in json.loads(args.initial).items():
        z0[names.index(k)] = v
    tau = np.zeros(n)

    def f(_t, z):
        return np.concatenate([z[n:], pin.aba(model, data, configuration(model, z[:n]), z[n:], tau)])

    best, sol = float("inf"), None
    for _ in range(args.runs):
        t0 = time.perf_counter()
        sol = solve_ivp(f, (0.0, args.t_end), z0, method="DOP853", rtol=args.rtol, atol=args.atol, dense_output=True)
        best = min(best, time.perf_counter() - t0)
    assert sol.success, sol.message
    print(f"pinocchio aba + scipy DOP853, {args.t_end} s: {best:.3f} s (best of {args.runs}), "
          f"{sol.nfev} rhs evaluations, {1e6 * best / sol.nfev:.2f} us per evaluation")
    if args.compare:
        rows = np.loadtxt(args.compare, delimiter=",", skiprows=1)
        rows = rows[rows[:, 0] <= 1.0 + 1e-12]
        ours = rows[:, 1 : 1 + 2 * n]
        theirs = sol.sol(rows[:, 0]).T
        print(f"largest difference from eomgen over the first second: {np.abs(ours - theirs).max():.1e}")


if __name__ == "__main__":
    main()
