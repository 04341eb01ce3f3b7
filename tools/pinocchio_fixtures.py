#!/usr/bin/env python3
"""Write tests/fixtures/NAME.json from Pinocchio for every robots/NAME/robot.urdf.

Usage (from the repo root):  python3 tools/pinocchio_fixtures.py [NAME ...]

Every vector and matrix is in OUR joint order (depth-first over the URDF tree, siblings in file
order). Pinocchio orders sibling branches by joint name, so joints are matched by name.
"""

import json
import math
import sys
import tempfile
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
                mimic = j.find("mimic")
                order_joints.append(
                    {
                        "name": j.get("name"),
                        "type": j.get("type"),
                        "lower": float(lim.get("lower", "0")) if lim is not None else 0.0,
                        "upper": float(lim.get("upper", "0")) if lim is not None else 0.0,
                        # (leader, multiplier, offset) as written, or None.
                        "mimic": None
                        if mimic is None
                        else (
                            mimic.get("joint"),
                            float(mimic.get("multiplier", "1")),
                            float(mimic.get("offset", "0")),
                        ),
                    }
                )
            elif j.get("type") != "fixed":
                raise ValueError(f"{path}: unsupported joint type {j.get('type')}")
            visit(j.find("child").get("link"))

    visit(roots[0])
    return order_joints, order_links


def coupling(joints):
    """Each moving joint's position as a·q[dof] + b over the joints without <mimic> (our degrees
    of freedom), mimic chains composed: returns (dof names, [(dof index, a, b)] per joint)."""
    dofs = [j["name"] for j in joints if j["mimic"] is None]
    index = {name: k for k, name in enumerate(dofs)}
    by_name = {j["name"]: j for j in joints}
    out = []
    for j in joints:
        a, b, cur, seen = 1.0, 0.0, j, set()
        while cur["mimic"] is not None:
            if cur["name"] in seen:
                raise ValueError(f"mimic cycle through {cur['name']}")
            seen.add(cur["name"])
            leader, m, o = cur["mimic"]
            a, b = a * m, a * o + b
            cur = by_name[leader]
        out.append((index[cur["name"]], a, b))
    return dofs, out


def flattened(path, joints, coup, dofs):
    """The URDF with every <mimic> naming its degree of freedom directly (Pinocchio 4.1 refuses a
    mimic of a mimic), as a temporary file."""
    tree = ET.parse(path)
    pos = {j["name"]: i for i, j in enumerate(joints)}
    for j in tree.getroot().findall("joint"):
        m = j.find("mimic")
        if m is None or j.get("name") not in pos:
            continue
        k, a, b = coup[pos[j.get("name")]]
        m.set("joint", dofs[k])
        m.set("multiplier", repr(a))
        m.set("offset", repr(b))
    f = tempfile.NamedTemporaryFile("wb", suffix=".urdf", delete=False)
    tree.write(f)
    f.close()
    return f.name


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


def destination(rel, name):
    """robots/NAME/robot.urdf -> tests/fixtures/NAME.json; tests/mimic/NAME.urdf (URDFs with no
    generated model) -> tests/fixtures/mimic/NAME.json."""
    folder = ROOT / "tests" / "fixtures"
    return (folder / "mimic" if rel.startswith("tests/mimic/") else folder) / f"{name}.json"


def fixture(name, urdf=None, rel=None):
    rel = rel or f"robots/{name}/robot.urdf"
    urdf = urdf or ROOT / rel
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
        "urdf": rel,
        "generator": f"pinocchio {pin.__version__}",
        "gravity": gravity,
        "joint_names": [j["name"] for j in joints],
        "params": rows(params),
        "points": points,
    }
    dest = destination(rel, name)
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


def mimic_fixture(name, urdf, rel):
    """A fixture for a URDF with mimic joints: M, c, g, tau, FK and J from Pinocchio's mimic model
    (mimic=True, over the degrees of freedom); Y = Gᵀ·Y_bodies with Y_bodies the regressor of the
    same URDF with every joint independent (Pinocchio 4.1 has no regressor for mimic models) at
    q_bodies = a·q + b, checked against the mimic model's tau."""
    bodies, links = urdf_tree(urdf)
    dof_names, coup = coupling(bodies)
    dofs = [j for j in bodies if j["mimic"] is None]
    flat = flattened(urdf, bodies, coup, dof_names)
    model = pin.buildModelFromUrdf(flat, mimic=True)
    Path(flat).unlink()
    full = pin.buildModelFromUrdf(str(urdf))
    gravity = GRAVITY.get(name, GRAVITY_DEFAULT)
    model.gravity.linear = np.array(gravity)
    full.gravity.linear = np.array(gravity)
    data, fdata = model.createData(), full.createData()
    n, nb = len(dofs), len(bodies)
    if model.nv != n or full.nv != nb:
        raise ValueError(f"{name}: Pinocchio nv={model.nv}/{full.nv}, URDF {n} DoF/{nb} bodies")
    jids = [model.getJointId(j["name"]) for j in dofs]
    perm = [model.idx_vs[jid] for jid in jids]
    fjids = [full.getJointId(j["name"]) for j in bodies]
    fperm = [full.idx_vs[jid] for jid in fjids]
    cols = [10 * (jid - 1) + k for jid in fjids for k in range(10)]
    G = np.zeros((nb, n))
    for b, (k, a, _) in enumerate(coup):
        G[b, k] = a
    fids = [model.getFrameId(link, pin.FrameType.BODY) for link in links]
    params = np.concatenate([full.inertias[jid].toDynamicParameters() for jid in fjids])

    rng = np.random.default_rng(zlib.crc32(name.encode()))
    points, worst = [], 0.0
    for _ in range(K):
        q, v, a = sample(rng, dofs)
        qp = to_pin_q(model, dofs, jids, q)
        vp, ap = np.zeros(n), np.zeros(n)
        vp[perm], ap[perm] = v, a
        tau = pin.rnea(model, data, qp, vp, ap).copy()[perm]
        g = pin.computeGeneralizedGravity(model, data, qp).copy()[perm]
        c = pin.rnea(model, data, qp, vp, np.zeros(n)).copy()[perm] - g
        M = pin.crba(model, data, qp).copy()
        M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(perm, perm)]
        qb = np.array([a_ * q[k] + b_ for (k, a_, b_) in coup])
        qf = to_pin_q(full, bodies, fjids, qb)
        vf, af = np.zeros(nb), np.zeros(nb)
        vf[fperm], af[fperm] = G @ v, G @ a
        Y = G.T @ pin.computeJointTorqueRegressor(full, fdata, qf, vf, af).copy()[fperm][:, cols]
        worst = max(worst, float(np.max(np.abs(Y @ params - tau))))
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        frames = []
        for link, fid in zip(links, fids):
            oMf = data.oMf[fid]
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            frames.append(
                {"frame": link, "p": rows(oMf.translation), "R": rows(oMf.rotation), "J": rows(J[:, perm])}
            )
        points.append(
            {"q": rows(q), "v": rows(v), "a": rows(a), "M": rows(M), "c": rows(c), "g": rows(g),
             "tau": rows(tau), "Y": rows(Y), "frames": frames}
        )
    if worst > 1e-9 * max(1.0, float(np.max(np.abs(params)))):
        raise AssertionError(f"{name}: Gᵀ·Y_bodies·params differs from the mimic tau by {worst:.3e}")
    out = {
        "robot": name,
        "urdf": rel,
        "generator": f"pinocchio {pin.__version__} (mimic=True)",
        "gravity": gravity,
        "joint_names": dof_names,
        "body_joint_names": [j["name"] for j in bodies],
        "coupling": [[dof_names[k], a, b] for (k, a, b) in coup],
        "params": rows(params),
        "points": points,
    }
    dest = destination(rel, name)
    dest.parent.mkdir(parents=True, exist_ok=True)
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(
        f"{name}: {n} DoF, {nb} bodies ({nb - n} mimic), {len(links)} frames, K={K}, "
        f"|Gᵀ·Y·params - tau| <= {worst:.1e} -> {dest.relative_to(ROOT)}"
    )


def has_mimic(urdf):
    return any(j.find("mimic") is not None and j.get("type") in MOVING
               for j in ET.parse(urdf).getroot().findall("joint"))


def main():
    args = sys.argv[1:]
    robots = sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.urdf"))
    extra = sorted(p.stem for p in (ROOT / "tests" / "mimic").glob("*.urdf"))
    for name in args or robots + extra:
        if name in robots:
            urdf, rel = ROOT / "robots" / name / "robot.urdf", f"robots/{name}/robot.urdf"
        else:
            urdf, rel = ROOT / "tests" / "mimic" / f"{name}.urdf", f"tests/mimic/{name}.urdf"
        if has_mimic(urdf):
            mimic_fixture(name, urdf, rel)
        else:
            fixture(name, urdf, rel)


if __name__ == "__main__":
    main()
