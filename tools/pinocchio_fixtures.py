#!/usr/bin/env python3
"""Write tests/fixtures/NAME.json from Pinocchio for every robots/NAME/robot.urdf.

Usage (from the repo root):  python3 tools/pinocchio_fixtures.py [NAME ...]

Every vector and matrix is in OUR joint order (depth-first over the URDF tree, siblings in file
order). Pinocchio orders sibling branches by joint name, so joints are matched by name.
"""

import json
import math
import sys
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

K = 8  # points per robot
GRAVITY_DEFAULT = [0.0, 0.0, -9.81]
# The paper's arm lives in a vertical x-y plane.
GRAVITY = {"planar2": [0.0, -9.81, 0.0]}
MOVING = ("revolute", "continuous", "prismatic")

ROOT = Path(__file__).resolve().parent.parent


def urdf_tree(path):
    """Our order: moving joints and links, depth-first, siblings in file order."""
    robot = ET.parse(path).getroot()
    links = [l.get("name") for l in robot.findall("link")]
    joints = robot.findall("joint")
    children = {name: [] for name in links}
    child_links = set()
    for j in joints:
        parent = j.find("parent").get("link")
        child = j.find("child").get("link")
        children[parent].append(j)
        child_links.add(child)
    roots = [name for name in links if name not in child_links]
    if len(roots) != 1:
        raise ValueError(f"{path}: expected one root link, found {roots}")
    order_joints, order_links = [], []

    def visit(link):
        order_links.append(link)
        for j in children[link]:
            if j.get("type") in MOVING:
                lim = j.find("limit")
                order_joints.append(
                    {
                        "name": j.get("name"),
                        "type": j.get("type"),
                        "lower": float(lim.get("lower", "0")) if lim is not None else 0.0,
                        "upper": float(lim.get("upper", "0")) if lim is not None else 0.0,
                    }
                )
            elif j.get("type") != "fixed":
                raise ValueError(f"{path}: unsupported joint type {j.get('type')}")
            visit(j.find("child").get("link"))

    visit(roots[0])
    return order_joints, order_links


def sample(rng, joints):
    q = []
    for j in joints:
        if j["type"] == "prismatic":
            q.append(rng.uniform(j["lower"], j["upper"]))
        else:
            q.append(rng.uniform(-math.pi, math.pi))
    n = len(joints)
    return np.array(q), rng.uniform(-2.0, 2.0, n), rng.uniform(-3.0, 3.0, n)


def to_pin_q(model, joints, jids, q):
    qp = np.zeros(model.nq)
    for j, jid, x in zip(joints, jids, q):
        iq = model.idx_qs[jid]
        if j["type"] == "continuous":
            assert model.nqs[jid] == 2
            qp[iq], qp[iq + 1] = math.cos(x), math.sin(x)
        else:
            assert model.nqs[jid] == 1
            qp[iq] = x
    return qp


def rows(a):
    return np.asarray(a, dtype=float).tolist()


def fixture(name):
    urdf = ROOT / "robots" / name / "robot.urdf"
    joints, links = urdf_tree(urdf)
    model = pin.buildModelFromUrdf(str(urdf))
    gravity = GRAVITY.get(name, GRAVITY_DEFAULT)
    model.gravity.linear = np.array(gravity)
    data = model.createData()
    n = len(joints)
    if model.nv != n or model.njoints != n + 1:
        raise ValueError(f"{name}: Pinocchio has nv={model.nv}, URDF has {n} moving joints")

    jids = [model.getJointId(j["name"]) for j in joints]
    perm = [model.idx_vs[jid] for jid in jids]  # our index -> Pinocchio velocity index
    # Our column block i is Pinocchio's block of joint jids[i].
    cols = [10 * (jid - 1) + k for jid in jids for k in range(10)]
    fids = []
    for link in links:
        fid = model.getFrameId(link, pin.FrameType.BODY)
        if fid >= model.nframes:
            raise ValueError(f"{name}: no frame for link {link}")
        fids.append(fid)

    params = np.concatenate([model.inertias[jid].toDynamicParameters() for jid in jids])

    rng = np.random.default_rng(zlib.crc32(name.encode()))
    points = []
    worst = 0.0
    for _ in range(K):
        q, v, a = sample(rng, joints)
        qp = to_pin_q(model, joints, jids, q)
        vp, ap = np.zeros(n), np.zeros(n)
        vp[perm], ap[perm] = v, a

        tau = pin.rnea(model, data, qp, vp, ap).copy()
        g = pin.computeGeneralizedGravity(model, data, qp).copy()
        c = pin.rnea(model, data, qp, vp, np.zeros(n)).copy() - g
        M = pin.crba(model, data, qp).copy()
        M = np.triu(M) + np.triu(M, 1).T
        Y = pin.computeJointTorqueRegressor(model, data, qp, vp, ap).copy()

        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        frames = []
        for link, fid in zip(links, fids):
            oMf = data.oMf[fid]
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            frames.append(
                {"frame": link, "p": rows(oMf.translation), "R": rows(oMf.rotation), "J": rows(J[:, perm])}
            )

        tau_o, Y_o = tau[perm], Y[perm][:, cols]
        worst = max(worst, float(np.max(np.abs(Y_o @ params - tau_o))))
        points.append(
            {
                "q": rows(q),
                "v": rows(v),
                "a": rows(a),
                "M": rows(M[np.ix_(perm, perm)]),
                "c": rows(c[perm]),
                "g": rows(g[perm]),
                "tau": rows(tau_o),
                "Y": rows(Y_o),
                "frames": frames,
            }
        )

    if worst > 1e-9 * max(1.0, float(np.max(np.abs(params)))):
        raise AssertionError(f"{name}: Y*params differs from tau by {worst:.3e}")

    out = {
        "robot": name,
        "urdf": f"robots/{name}/robot.urdf",
        "generator": f"pinocchio {pin.__version__}",
        "gravity": gravity,
        "joint_names": [j["name"] for j in joints],
        "params": rows(params),
        "points": points,
    }
    dest = ROOT / "tests" / "fixtures" / f"{name}.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    pin_order = [model.names[i] for i in range(1, model.njoints)]
    note = "" if pin_order == out["joint_names"] else " (Pinocchio order differs)"
    types = sorted({j["type"] for j in joints})
    print(
        f"{name}: {n} DoF {'/'.join(types)}, {len(links)} frames, K={K}, "
        f"|Y*params - tau| <= {worst:.1e}{note} -> {dest.relative_to(ROOT)}"
    )


def main():
    names = sys.argv[1:] or sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.urdf"))
    for name in names:
        fixture(name)


if __name__ == "__main__":
    main()
