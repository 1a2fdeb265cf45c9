#!/usr/bin/env python3
"""Dynamics of a URDF robot from Pinocchio, the independent reference for `eomgen import urdf`.

    python3 -m venv venv && venv/bin/pip install pin numpy
    venv/bin/python benches/pinocchio_urdf.py [ROBOT.urdf] [--write OUT.json] [--drop] [--time]

Loads the URDF (default tests/data/ur5_robot.urdf) with Pinocchio (no meshes), draws
20 random states (seed 17, q and v uniform in [-pi, pi]), and computes at each
M(q) = crba(q) and h(q, v) = rnea(q, v, 0), which is eomgen's h of M q'' + h = Q
(Coriolis, centrifugal and gravity terms).

Mimic joints: Pinocchio loads them here as joints of their own (mimic=False), and this
script reduces its equations to the independent coordinates by hand: with
q_full = S q + c (a mimic joint's q is multiplier * q_master + offset), M = S^T M_full S
and h = S^T rnea(q_full, S v, 0). That is a route independent of both eomgen's and
Pinocchio's own mimic handling.

--write stores the states, M and h as JSON (tests/urdf.rs compares eomgen's M and h
with them at 1e-10, so `cargo test` needs neither Python nor network). --drop adds a
1 s gravity drop from rest at q = 0 (RK4 with h = 1 ms on aba, zero torques), which
tests/urdf.rs compares with the README tutorial's program on the generated `rhs`.
--time times Pinocchio's ABA, CRBA and RNEA per call through the Python binding (each
call includes the binding's overhead; benches/rhs.sh also times ABA in C++).

--floating FRAME,FRAME,...: the robot with a free-flyer root (`eomgen import urdf
--floating-base`). eomgen's coordinates are the root's position p (inertial), its z-y-x
angles (yaw psi, pitch theta, roll phi; R = Rz Ry Rx) and the joints; Pinocchio's are p,
a quaternion and the joints, with the root's velocity v = (R^T p', E(theta, phi) (psi',
theta', phi')) in the root's own frame. Per state (yaw, roll and joints uniform in
[-pi, pi], pitch in [-1.2, 1.2], p in [-1, 1], rates in [-pi, pi]) it stores eomgen's q
and q', Pinocchio's q and v, M = crba and nle = rnea(q, v, 0) (in Pinocchio's velocity
coordinates; tests/urdf.rs maps them), and for each FRAME its position, rotation,
getFrameJacobian LOCAL and WORLD, getFrameClassicalAcceleration LOCAL and
LOCAL_WORLD_ALIGNED at a = 0, and for the first FRAME a random wrench w (force at the
frame's origin, moment; world components) with the change aba(q, v, 0, fext) - aba(q,
v, 0) it makes.
"""
import argparse
import json
import pathlib
import sys
import timeit
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
UR5 = ROOT / "tests" / "data" / "ur5_robot.urdf"


def reduction(urdf, model):
    """S, c and the independent joint names: q_full = S q + c."""
    mimic = {}
    for j in ET.parse(urdf).getroot().iter("joint"):
        m = j.find("mimic")
        if m is not None:
            mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
    full = [model.names[i] for i in range(1, model.njoints)]
    assert all(model.joints[i].nv == 1 for i in range(1, model.njoints)), "one velocity per joint"
    free = [n for n in full if n not in mimic]
    s = np.zeros((len(full), len(free)))
    c = np.zeros(len(full))
    for i, n in enumerate(full):
        if n in mimic:
            master, mult, off = mimic[n]
            s[i, free.index(master)] = mult
            c[i] = off
        else:
            s[i, free.index(n)] = 1.0
    return s, c, free


def configuration(model, angles):
    """Pinocchio's q from one angle (or displacement) per joint: a continuous joint's q is
    (cos, sin) of its angle."""
    q = np.zeros(model.nq)
    for i in range(1, model.njoints):
        j = model.joints[i]
        a = angles[j.idx_v]
        if j.nq == 1:
            q[j.idx_q] = a
        else:
            assert j.nq == 2, j
            q[j.idx_q : j.idx_q + 2] = [np.cos(a), np.sin(a)]
    return q


def zyx(yaw, pitch, roll):
    """R = Rz(yaw) Ry(pitch) Rx(roll) and E with omega_body = E (yaw', pitch', roll')."""
    cz, sz, cy, sy, cx, sx = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    e = np.array([[-sy, 0, 1], [cy * sx, cx, 0], [cy * cx, -sx, 0]])
    return rz @ ry @ rx, e


def floating(args):
    model = pin.buildModelFromUrdf(str(args.urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    frames = args.floating.split(",")
    joints = [model.names[i] for i in range(2, model.njoints)]
    assert all(model.joints[i].nq == 1 for i in range(2, model.njoints)), "one coordinate per joint"
    n = model.nv
    rng = np.random.default_rng(17)
    states = []
    for _ in range(args.states):
        p = rng.uniform(-1, 1, 3)
        yaw, roll = rng.uniform(-np.pi, np.pi, 2)
        pitch = rng.uniform(-1.2, 1.2)
        qj = rng.uniform(-np.pi, np.pi, n - 6)
        qd = rng.uniform(-np.pi, np.pi, n)
        r, e = zyx(yaw, pitch, roll)
        quat = pin.Quaternion(r)
        q = np.concatenate([p, [quat.x, quat.y, quat.z, quat.w], qj])
        v = np.concatenate([r.T @ qd[:3], e @ qd[3:6], qd[6:]])
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        nle = pin.rnea(model, data, q, v, np.zeros(n)).copy()
        s = {"q": list(p) + [yaw, pitch, roll] + list(qj), "v": qd.tolist(), "pin_q": q.tolist(),
             "pin_v": v.tolist(), "M": m.tolist(), "nle": nle.tolist(), "frames": {}}
        pin.forwardKinematics(model, data, q, v, np.zeros(n))
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        for name in frames:
            f = model.getFrameId(name)
            o = data.oMf[f]
            s["frames"][name] = {
                "position": o.translation.tolist(),
                "rotation": o.rotation.tolist(),
                "jacobian_local": pin.getFrameJacobian(model, data, f, pin.LOCAL).tolist(),
                "jacobian_world": pin.getFrameJacobian(model, data, f, pin.WORLD).tolist(),
                "acceleration_local": pin.getFrameClassicalAcceleration(model, data, f, pin.LOCAL).vector.tolist(),
                "acceleration_world_aligned": pin.getFrameClassicalAcceleration(
                    model, data, f, pin.LOCAL_WORLD_ALIGNED).vector.tolist(),
            }
        f = model.getFrameId(frames[0])
        w = rng.uniform(-10, 10, 6)
        pos = data.oMf[f].translation
        # The wrench at the frame's origin, world components, as a spatial force at the
        # world origin, then in its joint's frame.
        at_origin = pin.Force(w[:3], w[3:] + np.cross(pos, w[:3]))
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[model.frames[f].parentJoint] = data.oMi[model.frames[f].parentJoint].actInv(at_origin)
        tau = np.zeros(n)
        a0 = pin.aba(model, data, q, v, tau).copy()
        a1 = pin.aba(model, data, q, v, tau, fext).copy()
        s["wrench"] = {"frame": frames[0], "w": w.tolist(), "delta_a": (a1 - a0).tolist()}
        states.append(s)
    out = {
        "source": "Pinocchio %s, benches/pinocchio_urdf.py %s --floating %s, seed 17"
        % (pin.__version__, args.urdf.name, args.floating),
        "joints": joints,
        "gravity": model.gravity.linear.tolist(),
        "states": states,
    }
    if args.write:
        args.write.write_text(json.dumps(out) + "\n")
        print("wrote", args.write, file=sys.stderr)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("urdf", nargs="?", type=pathlib.Path, default=UR5)
    ap.add_argument("--write", type=pathlib.Path, help="write states, M and h as JSON")
    ap.add_argument("--states", type=int, default=20)
    ap.add_argument("--drop", action="store_true", help="add a 1 s gravity drop (RK4 on aba)")
    ap.add_argument("--time", action="store_true", help="time aba, crba and rnea per call")
    ap.add_argument("--floating", metavar="FRAMES", help="free-flyer root; frames to compare, comma-separated")
    args = ap.parse_args()
    if args.floating:
        return floating(args)
    model = pin.buildModelFromUrdf(str(args.urdf))
    data = model.createData()
    s, c, names = reduction(args.urdf, model)
    n = len(names)
    rng = np.random.default_rng(17)
    states = []
    for _ in range(args.states):
        q = rng.uniform(-np.pi, np.pi, n)
        v = rng.uniform(-np.pi, np.pi, n)
        qf, vf = configuration(model, s @ q + c), s @ v
        m = pin.crba(model, data, qf).copy()
        m = np.triu(m) + np.triu(m, 1).T
        h = pin.rnea(model, data, qf, vf, np.zeros(model.nv)).copy()
        states.append({"q": q.tolist(), "v": v.tolist(), "M": (s.T @ m @ s).tolist(), "h": (s.T @ h).tolist()})
    out = {
        "source": "Pinocchio %s, benches/pinocchio_urdf.py %s, seed 17" % (pin.__version__, args.urdf.name),
        "joints": names,
        "gravity": model.gravity.linear.tolist(),
        "states": states,
    }
    if args.drop:
        assert not c.any() and (s == np.eye(n)).all(), "the drop is for robots without mimic joints"
        dt, steps = 1e-3, 1000
        tau = np.zeros(model.nv)

        def f(z):
            return np.concatenate([z[n:], pin.aba(model, data, configuration(model, z[:n]), z[n:], tau)])

        z = np.zeros(2 * n)
        for _ in range(steps):
            k1 = f(z)
            k2 = f(z + k1 * (dt / 2))
            k3 = f(z + k2 * (dt / 2))
            k4 = f(z + k3 * dt)
            z = z + (k1 + 2 * k2 + 2 * k3 + k4) * (dt / 6)
        out["drop"] = {"dt": dt, "steps": steps, "q": z[:n].tolist(), "v": z[n:].tolist()}
        print("gravity drop, after 1 s (aba, RK4): q =", np.array2string(z[:n], precision=4), file=sys.stderr)
    if args.write:
        args.write.write_text(json.dumps(out, indent=1) + "\n")
        print("wrote", args.write, file=sys.stderr)
    if args.time:
        assert not c.any() and (s == np.eye(n)).all(), "timing is for robots without mimic joints"
        q = configuration(model, [0.3 * np.sin(i + 1.0) for i in range(n)])
        v = np.array([0.3 * np.sin(n + i + 1.0) for i in range(n)])
        tau = np.zeros(model.nv)
        for name, f in [
            ("aba", lambda: pin.aba(model, data, q, v, tau)),
            ("crba", lambda: pin.crba(model, data, q)),
            ("rnea", lambda: pin.rnea(model, data, q, v, tau)),
        ]:
            k = 200000
            best = min(timeit.repeat(f, number=k, repeat=7)) / k
            print(f"pinocchio {pin.__version__} {name} (Python binding): {best * 1e6:.3f} us per call (best of 7 x {k})")


if __name__ == "__main__":
    main()
