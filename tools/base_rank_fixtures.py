#!/usr/bin/env python3
"""Write tests/fixtures/rank/base_rank.json: for every robots/NAME/robot.urdf, the numerical rank of
Pinocchio's joint-torque regressor (the 10 standard parameters of every body) stacked over random
states: the number of base parameters.

Usage (from the repo root):  python3 tools/base_rank_fixtures.py

Each column is scaled to unit norm (zero columns dropped) before the singular values are taken;
the rank counts the singular values above 1e-8 of the largest, and the file records the gap
(smallest kept and largest dropped, relative), so a reader can see the rank is not a close call.
Deterministic: states from numpy.random.default_rng(zlib.crc32(NAME)).
"""

import json
import zlib

import numpy as np
import pinocchio as pin

from pinocchio_fixtures import GRAVITY, GRAVITY_DEFAULT, ROOT, coupling, sample, to_pin_q, urdf_tree

STATES = 64
RELATIVE = 1e-8


def rank(name):
    gravity = GRAVITY.get(name, GRAVITY_DEFAULT)
    return {"urdf": f"robots/{name}/robot.urdf", "gravity": gravity,
            **rank_of(ROOT / "robots" / name / "robot.urdf", gravity, name)}


def rank_of(urdf, gravity, seed_name):
    """The numerical rank of the stacked regressor of the URDF at `urdf` (see the module doc);
    states drawn from default_rng(crc32(seed_name))."""
    bodies, _ = urdf_tree(urdf)
    _, coup = coupling(bodies)
    # Over the degrees of freedom; with mimic joints, Y = Gᵀ·Y_bodies at q_bodies = a·q + b.
    joints = [j for j in bodies if j["mimic"] is None]
    mimic = len(joints) < len(bodies)
    model = pin.buildModelFromUrdf(str(urdf))
    model.gravity.linear = np.array(gravity)
    data = model.createData()
    jids = [model.getJointId(j["name"]) for j in bodies]
    G = np.zeros((model.nv, len(joints)))
    for jid, (k, m, _) in zip(jids, coup):
        G[model.idx_vs[jid], k] = m
    rng = np.random.default_rng(zlib.crc32(seed_name.encode()))
    blocks = []
    for _ in range(STATES):
        q, v, a = sample(rng, joints)
        if mimic:
            q = [m * q[k] + b for (k, m, b) in coup]
            v, a = G @ v, G @ a
            v, a = [v[model.idx_vs[jid]] for jid in jids], [a[model.idx_vs[jid]] for jid in jids]
        qp = to_pin_q(model, bodies, jids, q)
        vp, ap = np.zeros(model.nv), np.zeros(model.nv)
        for j, jid, x, y in zip(bodies, jids, v, a):
            vp[model.idx_vs[jid]], ap[model.idx_vs[jid]] = x, y
        y_bodies = np.array(pin.computeJointTorqueRegressor(model, data, qp, vp, ap))
        blocks.append(G.T @ y_bodies if mimic else y_bodies)
    y = np.vstack(blocks)
    norms = np.linalg.norm(y, axis=0)
    scale = np.abs(y).max()
    kept = norms > 1e-12 * scale
    s = np.linalg.svd(y[:, kept] / norms[kept], compute_uv=False)
    r = int((s > RELATIVE * s[0]).sum())
    return {
        "parameters": int(y.shape[1]),
        "zero_columns": int((~kept).sum()),
        "rank": r,
        "smallest_kept": float(s[r - 1] / s[0]),
        "largest_dropped": float(s[r] / s[0]) if r < len(s) else 0.0,
    }


def main():
    names = sorted(p.parent.name for p in (ROOT / "robots").glob("*/robot.urdf"))
    out = {
        "generator": f"pinocchio {pin.__version__}",
        "states": STATES,
        "relative_tolerance": RELATIVE,
        "robots": {name: rank(name) for name in names},
    }
    path = ROOT / "tests" / "fixtures" / "rank" / "base_rank.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    for name, r in out["robots"].items():
        print(f"{name}: rank {r['rank']} of {r['parameters']} "
              f"(kept {r['smallest_kept']:.1e}, dropped {r['largest_dropped']:.1e})")


if __name__ == "__main__":
    main()
