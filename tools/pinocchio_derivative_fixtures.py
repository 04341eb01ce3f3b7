#!/usr/bin/env python3
"""Write tests/fixtures/derivatives/NAME.json from Pinocchio's analytical derivatives for every
robots/NAME/robot.urdf.

Usage (from the repo root):  python3 tools/pinocchio_derivative_fixtures.py [NAME ...]

At K random states (q, v, a), in OUR joint order (joints matched by name, as in
pinocchio_fixtures.py):
  computeRNEADerivatives(q, v, a)          -> dtau_dq, dtau_dv   (rigid bodies only: Pinocchio's
                                              rnea has no friction or rotor inertia)
  computeGeneralizedGravityDerivatives(q)  -> dg_dq
  computeABADerivatives(q, v, tau)         -> ddq_dq, ddq_dv, ddq_dtau (= M^-1, both triangles),
                                              at tau = rnea(q, v, a), so that aba(q, v, tau) = a
Matrices are arrays of rows; column j is the derivative with respect to our joint j.
"""

import json
import sys
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_fixtures import GRAVITY, GRAVITY_DEFAULT, ROOT, rows, sample, to_pin_q, urdf_tree  # noqa: E402

K = 4  # points per robot
# Robots whose spec adds a body Pinocchio cannot be given (derivatives of the difference are not
# available to take it off, unlike the dynamics in pinocchio_fixtures.py).
SKIP = {"awkward": "its spec adds a payload whose inertia stays when its mass is zero"}


def symmetric(upper):
    return np.triu(upper) + np.triu(upper, 1).T


def fixture(name):
    urdf = ROOT / "robots" / name / "robot.urdf"
    joints, _ = urdf_tree(urdf)
    model = pin.buildModelFromUrdf(str(urdf))
    gravity = GRAVITY.get(name, GRAVITY_DEFAULT)
    model.gravity.linear = np.array(gravity)
    data = model.createData()
    n = len(joints)
    if model.nv != n or model.njoints != n + 1:
        raise ValueError(f"{name}: Pinocchio has nv={model.nv}, URDF has {n} moving joints")
    jids = [model.getJointId(j["name"]) for j in joints]
    perm = [model.idx_vs[jid] for jid in jids]  # our index -> Pinocchio velocity index
    ours = np.ix_(perm, perm)

    # A seed of its own, so that these points differ from the other fixture's.
    rng = np.random.default_rng(zlib.crc32(("derivatives " + name).encode()))
    points = []
    worst = 0.0
    for _ in range(K):
        q, v, a = sample(rng, joints)
        qp = to_pin_q(model, joints, jids, q)
        vp, ap = np.zeros(n), np.zeros(n)
        vp[perm], ap[perm] = v, a

        tau = pin.rnea(model, data, qp, vp, ap).copy()
        dtau_dq, dtau_dv, _ = (x.copy() for x in pin.computeRNEADerivatives(model, data, qp, vp, ap))
        dg_dq = pin.computeGeneralizedGravityDerivatives(model, data, qp).copy()
        ddq_dq, ddq_dv, ddq_dtau = (x.copy() for x in pin.computeABADerivatives(model, data, qp, vp, tau))
        ddq_dtau = symmetric(ddq_dtau)
        # Self-check: the ABA derivatives are -M^-1 times the RNEA ones, and M^-1 inverts crba.
        m = symmetric(pin.crba(model, data, qp).copy())
        worst = max(
            worst,
            float(np.max(np.abs(m @ ddq_dq + dtau_dq))),
            float(np.max(np.abs(m @ ddq_dv + dtau_dv))),
            float(np.max(np.abs(m @ ddq_dtau - np.eye(n)))),
        )
        points.append(
            {
                "q": rows(q),
                "v": rows(v),
                "a": rows(a),
                "tau": rows(tau[perm]),
                "dtau_dq": rows(dtau_dq[ours]),
                "dtau_dv": rows(dtau_dv[ours]),
                "dg_dq": rows(dg_dq[ours]),
                "ddq_dq": rows(ddq_dq[ours]),
                "ddq_dv": rows(ddq_dv[ours]),
                "ddq_dtau": rows(ddq_dtau[ours]),
            }
        )
    if worst > 1e-8:
        raise AssertionError(f"{name}: M times the ABA derivatives misses the RNEA ones by {worst:.3e}")

    out = {
        "robot": name,
        "urdf": f"robots/{name}/robot.urdf",
        "generator": f"pinocchio {pin.__version__}",
        "gravity": gravity,
        "joint_names": [j["name"] for j in joints],
        "points": points,
    }
    dest = ROOT / "tests" / "fixtures" / "derivatives" / f"{name}.json"
    dest.parent.mkdir(parents=True, exist_ok=True)
    with open(dest, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"{name}: {n} DoF, K={K}, |M ddq/dx + dtau/dx| <= {worst:.1e} -> {dest.relative_to(ROOT)}")


def main():
    names = sys.argv[1:] or sorted(
        p.parent.name for p in (ROOT / "robots").glob("*/robot.urdf") if p.parent.name not in SKIP
    )
    for name, why in SKIP.items():
        print(f"{name}: skipped, {why}")
    for name in names:
        fixture(name)


if __name__ == "__main__":
    main()
