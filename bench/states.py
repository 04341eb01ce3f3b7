#!/usr/bin/env python3
"""Write the benchmark states and the Pinocchio model of each robot.

Usage (from the repo root):  python3 bench/states.py [NAME ...]

bench/states/NAME.txt (committed, read by every column of the benchmark):
    robot NAME
    n N
    gravity gx gy gz
    joints NAME_1 ... NAME_N          our order (depth-first, siblings in file order)
    params p_1 ... p_10N              Pinocchio's standard parameters, our body order
    k K
    state q_1..q_N qd_1..qd_N qdd_1..qdd_N tau_1..tau_N     (K lines; tau from pin.rnea)
    ref M_11..M_NN g_1..g_N c_1..c_N qdd_1..qdd_N    (after each state: Pinocchio's crba (row-major),
                                                      gravity, Coriolis vector and aba(q, q̇, τ))
bench/out/NAME.pin.txt: the Pinocchio model (gravity set) in Pinocchio's text serialization, so
the C++ harness needs no URDF parser.
"""

import math
import sys
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
from pinocchio_fixtures import GRAVITY, GRAVITY_DEFAULT, to_pin_q, urdf_tree  # noqa: E402

K = 64
DEFAULT_ROBOTS = ["planar2", "ur5", "panda"]


def fmt(xs):
    return " ".join(repr(float(x)) for x in xs)


def sample(rng, joints):
    # Inside the joint limits, revolute angles clipped to one turn around zero.
    q = []
    for j in joints:
        lo, hi = j["lower"], j["upper"]
        if j["type"] != "prismatic":
            lo, hi = max(lo, -math.pi), min(hi, math.pi)
            if j["type"] == "continuous" or hi <= lo:
                lo, hi = -math.pi, math.pi
        q.append(rng.uniform(lo, hi))
    n = len(joints)
    return np.array(q), rng.uniform(-2.0, 2.0, n), rng.uniform(-3.0, 3.0, n)


def write(name):
    urdf = ROOT / "robots" / name / "robot.urdf"
    joints, _ = urdf_tree(urdf)
    model = pin.buildModelFromUrdf(str(urdf))
    gravity = GRAVITY.get(name, GRAVITY_DEFAULT)
    model.gravity.linear = np.array(gravity)
    data = model.createData()
    n = len(joints)
    jids = [model.getJointId(j["name"]) for j in joints]
    perm = [model.idx_vs[jid] for jid in jids]
    params = np.concatenate([model.inertias[jid].toDynamicParameters() for jid in jids])

    rng = np.random.default_rng(zlib.crc32(("bench/" + name).encode()))
    lines = [
        f"robot {name}",
        f"n {n}",
        f"gravity {fmt(gravity)}",
        "joints " + " ".join(j["name"] for j in joints),
        f"params {fmt(params)}",
        f"k {K}",
    ]
    for _ in range(K):
        q, v, a = sample(rng, joints)
        vp, ap = np.zeros(n), np.zeros(n)
        vp[perm], ap[perm] = v, a
        pq = to_pin_q(model, joints, jids, q)
        tau = pin.rnea(model, data, pq, vp, ap)[perm]
        lines.append("state " + fmt(np.concatenate([q, v, a, tau])))
        mass = pin.crba(model, data, pq)
        mass = np.triu(mass) + np.triu(mass, 1).T
        mass = mass[np.ix_(perm, perm)]
        grav = pin.computeGeneralizedGravity(model, data, pq)[perm]
        cor = (pin.rnea(model, data, pq, vp, np.zeros(n)) - pin.computeGeneralizedGravity(model, data, pq))[perm]
        taup = np.zeros(n)
        taup[perm] = tau
        ddq = pin.aba(model, data, pq, vp, taup)[perm]
        lines.append("ref " + fmt(np.concatenate([mass.reshape(-1), grav, cor, ddq])))
    dest = ROOT / "bench" / "states" / f"{name}.txt"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_text("\n".join(lines) + "\n")
    out = ROOT / "bench" / "out"
    out.mkdir(parents=True, exist_ok=True)
    model.saveToText(str(out / f"{name}.pin.txt"))
    print(f"{name}: {n} DoF, {K} states -> {dest.relative_to(ROOT)}")


def main():
    for name in sys.argv[1:] or DEFAULT_ROBOTS:
        write(name)


if __name__ == "__main__":
    main()
