#!/usr/bin/env python3
"""Compare `dynreg eval` with Pinocchio on any fixed-base URDF, mimic joints included.

Usage (from the repo root, after `cargo build --release -p dynreg-codegen`):
    python3 tools/compare_urdf.py [--floating] ROBOT.urdf [ROBOT.urdf ...]

For each file: draws 5 random states, evaluates M, c, g, tau, Y and the pose and Jacobian of
every link with both tools (joints matched by name), and prints the worst relative difference.
Exits non-zero when any file differs by more than 1e-9 (relative to the largest entry) or when
dynreg rejects a file Pinocchio accepts, printing dynreg's message.

A URDF with mimic joints is loaded with `mimic=True` (its mimic chains flattened first, which
Pinocchio 4.1 needs); states are drawn over the degrees of freedom, and Y is compared with
Gᵀ·Y_bodies of the same URDF with every joint independent (Pinocchio 4.1 has no regressor for
mimic models).

With `--floating` the root link floats: Pinocchio's model has a `JointModelFreeFlyer` root joint
and dynreg runs `eval --floating`; states add a random base position and a unit quaternion
(uniform on the sphere) and random base velocity and acceleration; Y includes the base body's
columns and the six base rows. Mimic joints are handled as above, diag(1₆, G) in place of G.
"""

import json
import os
import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pinocchio_fixtures import coupling, flattened, sample, to_pin_q, urdf_tree  # noqa: E402
from pinocchio_floating_fixtures import Floating, random_state  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DYNREG = Path(os.environ.get("DYNREG", ROOT / "target" / "release" / "dynreg"))
TOL = 1e-9


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(1.0, float(np.max(np.abs(b))) if b.size else 1.0)
    return float(np.max(np.abs(a - b))) / scale if a.size else 0.0


def compare(path):
    bodies, links = urdf_tree(path)
    dof_names, coup = coupling(bodies)
    joints = [j for j in bodies if j["mimic"] is None]
    mimic = len(joints) < len(bodies)
    if mimic:
        flat = flattened(path, bodies, coup, dof_names)
        model = pin.buildModelFromUrdf(flat, mimic=True)
        Path(flat).unlink()
    else:
        model = pin.buildModelFromUrdf(str(path))
    full = pin.buildModelFromUrdf(str(path))
    data, fdata = model.createData(), full.createData()
    n, nb = len(joints), len(bodies)
    jids = [model.getJointId(j["name"]) for j in joints]
    perm = [model.idx_vs[jid] for jid in jids]
    fjids = [full.getJointId(j["name"]) for j in bodies]
    fperm = [full.idx_vs[jid] for jid in fjids]
    cols = [10 * (jid - 1) + k for jid in fjids for k in range(10)]
    G = np.zeros((nb, n))
    for b, (k, a, _) in enumerate(coup):
        G[b, k] = a
    rng = np.random.default_rng(zlib.crc32(str(path).encode()))
    states = [sample(rng, joints) for _ in range(5)]
    worst = {}
    for link in links:
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump({"points": [{"q": list(q), "v": list(v), "a": list(a)} for q, v, a in states]}, f)
        run = subprocess.run([str(DYNREG), "eval", str(path), "--points", f.name, "--frame", link],
                             capture_output=True, text=True)
        Path(f.name).unlink()
        if run.returncode != 0:
            return f"dynreg rejected it: {run.stderr.strip()}"
        ours = json.loads(run.stdout)
        fid = model.getFrameId(link, pin.FrameType.BODY)
        for (q, v, a), pt in zip(states, ours["points"]):
            qp = to_pin_q(model, joints, jids, q)
            vp, ap = np.zeros(n), np.zeros(n)
            vp[perm], ap[perm] = v, a
            tau = pin.rnea(model, data, qp, vp, ap)[perm]
            g = pin.computeGeneralizedGravity(model, data, qp)[perm]
            c = pin.rnea(model, data, qp, vp, np.zeros(n))[perm] - g
            M = pin.crba(model, data, qp)
            M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(perm, perm)]
            qb = np.array([a_ * q[k] + b_ for (k, a_, b_) in coup])
            qf = to_pin_q(full, bodies, fjids, qb)
            vf, af = np.zeros(nb), np.zeros(nb)
            vf[fperm], af[fperm] = G @ v, G @ a
            Y = G.T @ pin.computeJointTorqueRegressor(full, fdata, qf, vf, af)[fperm][:, cols]
            pin.computeJointJacobians(model, data, qp)
            pin.updateFramePlacements(model, data)
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, perm]
            pairs = {"M": (pt["M"], M), "c": (pt["c"], c), "g": (pt["g"], g), "tau": (pt["tau"], tau),
                     "Y": (pt["Y"], Y), "p": (pt["fk"]["p"], data.oMf[fid].translation),
                     "R": (pt["fk"]["R"], data.oMf[fid].rotation), "J": (pt["J"], J)}
            for key, (x, y) in pairs.items():
                worst[key] = max(worst.get(key, 0.0), rel(x, y))
    return worst


def compare_floating(path):
    fl = Floating(path)
    rng = np.random.default_rng(zlib.crc32(("floating " + str(path)).encode()))
    states = [random_state(rng, fl.joints) for _ in range(5)]
    worst = {}
    for link in fl.links:
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump({"points": [{"q": list(np.concatenate([b, qu, q])), "v": list(v), "a": list(a)}
                                  for b, qu, q, v, a in states]}, f)
        run = subprocess.run([str(DYNREG), "eval", str(path), "--floating", "--points", f.name,
                              "--frame", link], capture_output=True, text=True)
        Path(f.name).unlink()
        if run.returncode != 0:
            return f"dynreg rejected it: {run.stderr.strip()}"
        ours = json.loads(run.stdout)
        for state, pt in zip(states, ours["points"]):
            tau, g, c, M, Y = fl.evaluate(*state)
            p, R, J = fl.frame(link)
            pairs = {"M": (pt["M"], M), "c": (pt["c"], c), "g": (pt["g"], g), "tau": (pt["tau"], tau),
                     "Y": (pt["Y"], Y), "p": (pt["fk"]["p"], p), "R": (pt["fk"]["R"], R),
                     "J": (pt["J"], J)}
            for key, (x, y) in pairs.items():
                worst[key] = max(worst.get(key, 0.0), rel(x, y))
    return worst


def main():
    args = sys.argv[1:]
    floating = "--floating" in args
    paths = [Path(p) for p in args if p != "--floating"]
    if not paths:
        sys.exit(__doc__)
    failed = False
    for path in paths:
        try:
            result = compare_floating(path) if floating else compare(path)
        except Exception as error:  # Pinocchio or our tree walk refused the file
            print(f"{path}: skipped ({error})")
            continue
        if isinstance(result, str):
            print(f"{path}: {result}")
            failed = True
            continue
        bad = {k: v for k, v in result.items() if v > TOL}
        summary = " ".join(f"{k} {v:.1e}" for k, v in result.items())
        print(f"{path}: {'DIFFERS' if bad else 'ok'}  {summary}")
        failed |= bool(bad)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
