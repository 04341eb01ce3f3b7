#!/usr/bin/env python3
"""The base-parameter check on URDFs that are not in robots/: Pinocchio's numerical rank of the
stacked regressor (as tools/base_rank_fixtures.py computes it) for each file, written as a JSON
list that `codegen/tests/base_parameters.rs` reads from DYNREG_EXTRA_RANKS.

Usage (from the repo root):
    python3 tools/base_rank_sweep.py -o out/ranks.json ROBOT.urdf [ROBOT.urdf ...]
    python3 tools/base_rank_sweep.py -o out/ranks.json --example-robot-data
    DYNREG_EXTRA_RANKS=out/ranks.json cargo test --release -p dynreg-codegen --test base_parameters hidden

The test generates each URDF with the 10 standard parameters of every body and checks that the
number of base parameters equals the rank here and that the base model reproduces the full one
(τ, D, C, g, every regressor) to 1e-12. A file Pinocchio cannot load or that has no moving joint
is listed on stderr and left out; the gravity is (0, 0, -9.81).
"""

import argparse
import json
import site
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from base_rank_fixtures import RELATIVE, STATES, rank_of  # noqa: E402
from pinocchio_fixtures import GRAVITY_DEFAULT, urdf_tree  # noqa: E402


def example_robot_data():
    for root in site.getsitepackages():
        robots = Path(root) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if robots.is_dir():
            return sorted(robots.rglob("*.urdf"))
    sys.exit("example-robot-data not found: python3 -m pip install example-robot-data==6.0.0")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("urdfs", nargs="*", type=Path)
    parser.add_argument("--example-robot-data", action="store_true",
                        help="every URDF of the installed example-robot-data")
    parser.add_argument("-o", "--output", type=Path, required=True)
    args = parser.parse_args()
    urdfs = list(args.urdfs) + (example_robot_data() if args.example_robot_data else [])
    entries = []
    for urdf in urdfs:
        try:
            bodies, links = urdf_tree(urdf)
            if not bodies:
                raise ValueError("no moving joint")
            r = rank_of(urdf, GRAVITY_DEFAULT, urdf.name)
        except Exception as e:  # noqa: BLE001 — every reason a file is left out is reported
            print(f"{urdf}: left out: {e}", file=sys.stderr)
            continue
        # Any link serves as the tip: the base parameters do not depend on it.
        entries.append({"urdf": str(urdf.resolve()), "tip": links[-1],
                        "gravity": GRAVITY_DEFAULT, **r})
        print(f"{urdf.name}: rank {r['rank']} of {r['parameters']} "
              f"(kept {r['smallest_kept']:.1e}, dropped {r['largest_dropped']:.1e})")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"states": STATES, "relative_tolerance": RELATIVE,
                                       "robots": entries}, indent=1) + "\n")
    print(f"{len(entries)} of {len(urdfs)} URDFs written to {args.output}")


if __name__ == "__main__":
    main()
