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

A URDF with mimic joints is loaded with `mimic=True` (chains composed first, as in
pinocchio_fixtures.py); Y is diag(1₆, G)ᵀ·Y_bodies from the same URDF with every joint
independent (Pinocchio 4.1 has no regressor for mimic models), checked against the mimic model's
tau.
"""

import json
import sys
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_fixtures import coupling, flattened, rows, sample, urdf_tree  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
GRAVITY = [0.0, 0.0, -9.81]
# name -> (URDF relative to the repo root, points)
ROBOTS = {
    "ur5": ("robots/ur5/robot.urdf", 8),
    "solo12": ("tests/floating/solo12.urdf", 8),
    "anymal_kinova": ("tests/floating/anymal_kinova.urdf", 6),
    "tiago_no_hand": ("tests/floating/tiago_no_hand.urdf", 6),
    "talos_reduced": ("tests/floating/talos_reduced.urdf", 3),
    "panda_fingers": ("tests/mimic/panda_fingers.urdf", 6),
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


class Floating:
    """Pinocchio's free-flyer model of a URDF in our order: the mimic model when it has mimic
    joints, and the model with every joint independent for the regressor."""

    def __init__(self, urdf):
        bodies, self.links = urdf_tree(urdf)
        dof_names, coup = coupling(bodies)
        self.joints = [j for j in bodies if j["mimic"] is None]
        self.mimic = len(self.joints) < len(bodies)
        root = pin.JointModelFreeFlyer()
        if self.mimic:
            flat = flattened(urdf, bodies, coup, dof_names)
            self.model = pin.buildModelFromUrdf(flat, root, mimic=True)
            Path(flat).unlink()
        else:
            self.model = pin.buildModelFromUrdf(str(urdf), root)
        self.full = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        for m in (self.model, self.full):
            m.gravity.linear = np.array(GRAVITY)
        self.data, self.fdata = self.model.createData(), self.full.createData()
        self.n, nb = len(self.joints), len(bodies)
        if self.model.nv != 6 + self.n or self.full.nv != 6 + nb:
            raise ValueError(f"{urdf}: Pinocchio nv={self.model.nv}/{self.full.nv}; {self.n} DoF")
        self.bodies, self.coup = bodies, coup
        self.jids = [self.model.getJointId(j["name"]) for j in self.joints]
        # Our velocity index -> Pinocchio's: the base first, then the joints by name.
        self.perm = list(range(6)) + [self.model.idx_vs[jid] for jid in self.jids]
        self.fjids = [self.full.getJointId(j["name"]) for j in bodies]
        self.fperm = list(range(6)) + [self.full.idx_vs[jid] for jid in self.fjids]
        self.cols = list(range(10)) + [10 * (jid - 1) + k for jid in self.fjids for k in range(10)]
        self.G = np.zeros((6 + nb, 6 + self.n))
        self.G[:6, :6] = np.eye(6)
        for b, (k, a, _) in enumerate(coup):
            self.G[6 + b, 6 + k] = a
        self.params = np.concatenate(
            [self.full.inertias[1].toDynamicParameters()]
            + [self.full.inertias[jid].toDynamicParameters() for jid in self.fjids]
        )

    def evaluate(self, base, quat, q, v, a):
        """tau, g, c, M and Y at one state, in our order."""
        model, data, perm, nv = self.model, self.data, self.perm, 6 + self.n
        qp = pin_q(model, self.joints, self.jids, base, quat, q)
        vp, ap = np.zeros(nv), np.zeros(nv)
        vp[perm], ap[perm] = v, a
        tau = pin.rnea(model, data, qp, vp, ap).copy()[perm]
        g = pin.computeGeneralizedGravity(model, data, qp).copy()[perm]
        c = pin.rnea(model, data, qp, vp, np.zeros(nv)).copy()[perm] - g
        M = pin.crba(model, data, qp).copy()
        M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(perm, perm)]
        qb = np.array([a_ * q[k] + b_ for (k, a_, b_) in self.coup])
        qf = pin_q(self.full, self.bodies, self.fjids, base, quat, qb)
        nf = self.full.nv
        vf, af = np.zeros(nf), np.zeros(nf)
        vf[self.fperm], af[self.fperm] = self.G @ v, self.G @ a
        Y = pin.computeJointTorqueRegressor(self.full, self.fdata, qf, vf, af).copy()
        Y = Y[self.fperm][:, self.cols]
        if self.mimic:
            Y = self.G.T @ Y
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        return tau, g, c, M, Y

    def frame(self, link):
        """Pose and Jacobian (our columns) of a link after `evaluate`."""
        fid = self.model.getFrameId(link, pin.FrameType.BODY)
        if fid >= self.model.nframes:
            raise ValueError(f"no frame for link {link}")
        oMf = self.data.oMf[fid]
        J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return oMf.translation, oMf.rotation, J[:, self.perm]


def random_state(rng, joints):
    base, quat = random_base(rng)
    q, vj, aj = sample(rng, joints)
    v = np.concatenate([rng.uniform(-2.0, 2.0, 6), vj])
    a = np.concatenate([rng.uniform(-3.0, 3.0, 6), aj])
    return base, quat, q, v, a


def floating_fixture(name, rel, k_points):
    fl = Floating(ROOT / rel)
    joints, links, params = fl.joints, fl.links, fl.params
    rng = np.random.default_rng(zlib.crc32(("floating " + name).encode()))
    points, worst = [], 0.0
    for _ in range(k_points):
        base, quat, q, v, a = random_state(rng, joints)
        tau, g, c, M, Y = fl.evaluate(base, quat, q, v, a)
        worst = max(worst, float(np.max(np.abs(Y @ params - tau))))
        frames = []
        for link in links:
            p, R, J = fl.frame(link)
            frames.append({"frame": link, "p": rows(p), "R": rows(R), "J": rows(J)})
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
        "generator": f"pinocchio {pin.__version__} (JointModelFreeFlyer root"
        + (", mimic=True)" if fl.mimic else ")"),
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
    n = fl.n
    print(
        f"{name}: floating, {n} joints (nq {fl.model.nq} in Pinocchio, {7 + n} here), "
        f"{len(links)} frames, K={k_points}, |Y*params - tau| <= {worst:.1e} "
        f"-> {dest.relative_to(ROOT)}"
    )


def main():
    for name in sys.argv[1:] or ROBOTS:
        rel, k_points = ROBOTS[name]
        floating_fixture(name, rel, k_points)


if __name__ == "__main__":
    main()
