#!/usr/bin/env python3
"""Write tests/fixtures/floating/NAME.json from Pinocchio's free-flyer model of a URDF.

Usage (from the repo root):  python3 tools/pinocchio_floating_fixtures.py [NAME ...]

The URDF is loaded with `pin.JointModelFreeFlyer()` as its root joint. Our convention is
Pinocchio's: q = [base position (3); base quaternion x, y, z, w (4); joints], v and a = [base
linear velocity (3) and angular velocity (3), both in the base frame; joints], tau = [base
wrench: force (3), moment (3), in the base frame; joint torques]. The joint parts are in OUR
joint order (depth-first, siblings in file order), matched to Pinocchio's by name; a continuous
joint is one angle here and (cos, sin) in Pinocchio's q. Y has 10 columns per body, the base
(the root link with the links fixed to it) first.
"""

import json
import sys
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_fixtures import rows, sample, urdf_tree  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
GRAVITY = [0.0, 0.0, -9.81]
# name -> (URDF relative to the repo root, points)
ROBOTS = {
    "ur5": ("robots/ur5/robot.urdf", 8),
    "solo12": ("tests/floating/solo12.urdf", 8),
    "anymal_kinova": ("tests/floating/anymal_kinova.urdf", 6),
    "tiago_no_hand": ("tests/floating/tiago_no_hand.urdf", 6),
    "talos_reduced": ("tests/floating/talos_reduced.urdf", 3),
}


def random_base(rng):
    """A base position in [-1, 1]³ and a unit quaternion (x, y, z, w), uniform on the sphere."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    return rng.uniform(-1.0, 1.0, 3), quat


def pin_q(model, joints, jids, base, quat, q):
    qp = np.zeros(model.nq)
    qp[:3], qp[3:7] = base, quat
    for j, jid, x in zip(joints, jids, q):
        iq = model.idx_qs[jid]
        if j["type"] == "continuous":
            qp[iq], qp[iq + 1] = np.cos(x), np.sin(x)
        else:
            qp[iq] = x
    return qp


def floating_fixture(name, rel, k_points):
    urdf = ROOT / rel
    joints, links = urdf_tree(urdf)
    if any(j["mimic"] is not None for j in joints):
        raise ValueError(f"{name}: mimic joints on a floating base are not supported here")
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    model.gravity.linear = np.array(GRAVITY)
    data = model.createData()
    n = len(joints)
    if model.nv != 6 + n or model.nq != 7 + n + sum(j["type"] == "continuous" for j in joints):
        raise ValueError(f"{name}: Pinocchio has nq={model.nq}, nv={model.nv}; {n} joints")
    jids = [model.getJointId(j["name"]) for j in joints]
    # Our velocity index -> Pinocchio's: the base first, then the joints by name.
    perm = list(range(6)) + [model.idx_vs[jid] for jid in jids]
    cols = list(range(10)) + [10 * (jid - 1) + k for jid in jids for k in range(10)]
    fids = [model.getFrameId(link, pin.FrameType.BODY) for link in links]
    if any(f >= model.nframes for f in fids):
        raise ValueError(f"{name}: a link has no frame")
    params = np.concatenate(
        [model.inertias[1].toDynamicParameters()]
        + [model.inertias[jid].toDynamicParameters() for jid in jids]
    )

    rng = np.random.default_rng(zlib.crc32(("floating " + name).encode()))
    points, worst = [], 0.0
    nv = 6 + n
    for _ in range(k_points):
        base, quat = random_base(rng)
        q, vj, aj = sample(rng, joints)
        v = np.concatenate([rng.uniform(-2.0, 2.0, 6), vj])
        a = np.concatenate([rng.uniform(-3.0, 3.0, 6), aj])
        qp = pin_q(model, joints, jids, base, quat, q)
        vp, ap = np.zeros(nv), np.zeros(nv)
        vp[perm], ap[perm] = v, a
        tau = pin.rnea(model, data, qp, vp, ap).copy()[perm]
        g = pin.computeGeneralizedGravity(model, data, qp).copy()[perm]
        c = pin.rnea(model, data, qp, vp, np.zeros(nv)).copy()[perm] - g
        M = pin.crba(model, data, qp).copy()
        M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(perm, perm)]
        Y = pin.computeJointTorqueRegressor(model, data, qp, vp, ap).copy()[perm][:, cols]
        worst = max(worst, float(np.max(np.abs(Y @ params - tau))))
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        frames = []
        for link, fid in zip(links, fids):
            oMf = data.oMf[fid]
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            frames.append(
                {"frame": link, "p": rows(oMf.translation), "R": rows(oMf.rotation),
                 "J": rows(J[:, perm])}
            )
        points.append(
            {"q": rows(np.concatenate([base, quat, q])), "v": rows(v), "a": rows(a),
             "M": rows(M), "c": rows(c), "g": rows(g), "tau": rows(tau), "Y": rows(Y),
             "frames": frames}
        )
    if worst > 1e-9 * max(1.0, float(np.max(np.abs(params)))):
        raise AssertionError(f"{name}: Y*params differs from tau by {worst:.3e}")
    out = {
        "robot": name,
        "urdf": rel,
        "generator": f"pinocchio {pin.__version__} (JointModelFreeFlyer root)",
        "base": "floating",
        "gravity": GRAVITY,
        "joint_names": [j["name"] for j in joints],
        "params": rows(params),
        "points": points,
    }
    dest = ROOT / "tests" / "fixtures" / "floating" / f"{name}.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(
        f"{name}: floating, {n} joints (nq {model.nq} in Pinocchio, {7 + n} here), "
        f"{len(links)} frames, K={k_points}, |Y*params - tau| <= {worst:.1e} "
        f"-> {dest.relative_to(ROOT)}"
    )


def main():
    for name in sys.argv[1:] or ROBOTS:
        rel, k_points = ROBOTS[name]
        floating_fixture(name, rel, k_points)


if __name__ == "__main__":
    main()
