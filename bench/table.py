#!/usr/bin/env python3
"""Collect the timings of bench/run.sh and print the table.

    python3 bench/table.py collect RUN          criterion's medians -> bench/out/dynreg.RUN.txt
    python3 bench/table.py print ROBOT...       the table, from bench/out/{cpp,dynreg}.*.txt

Every timing line is `time ROBOT FUNCTION IMPL NS` (ns per call); with several runs the table shows
the median over runs.
"""

import json
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "bench" / "out"

FUNCTIONS = [
    ("sincos", "sin/cos floor", "every joint angle: dynreg::math::sincos_array / glibc sincos"),
    ("sincos_libm", "sin/cos, Rust libm", "every joint angle, libm::sincos one at a time"),
    ("id", "inverse dynamics", "rnea"),
    ("mass", "mass matrix", "crba"),
    ("gravity", "gravity", "computeGeneralizedGravity"),
    ("coriolis", "Coriolis vector", "rnea, g = 0, q̈ = 0"),
    ("regressor", "regressor", "computeJointTorqueRegressor"),
    ("fd", "forward dynamics", "aba"),
    ("id_derivs", "∂τ/∂(q, q̇)", "computeRNEADerivatives"),
    ("fd_derivs", "∂q̈/∂(q, q̇, τ)", "computeABADerivatives"),
    ("gravity_derivs", "∂g/∂q", "computeGeneralizedGravityDerivatives"),
    ("id_full", "inverse dynamics, all standard λ", "rnea"),
    ("id_base", "inverse dynamics, base λ", "rnea"),
    ("regressor_full", "regressor, all standard λ", "computeJointTorqueRegressor"),
    ("regressor_base", "regressor, base λ", "computeJointTorqueRegressor"),
]
# The Pinocchio (and SymPy) timing a base-parameter row is compared with.
SAME_AS = {"id_full": "id", "id_base": "id", "regressor_full": "regressor", "regressor_base": "regressor"}
# Required speed-up of dynreg over Pinocchio.
TARGET = {"id": 5, "mass": 5, "gravity": 5, "regressor": 5, "id_derivs": 5, "fd_derivs": 5}
TARGET_SMALL = {"planar2": 10}
CONTROLLER_TARGET_NS = 10_000


def criterion_home():
    home = os.environ.get("CRITERION_HOME")
    if home:
        return Path(home)
    target = os.environ.get("CARGO_TARGET_DIR") or str(ROOT / "target")
    return Path(target) / "criterion"


def collect(run):
    """Criterion's median per iteration divided by the states per iteration (K)."""
    meta = {}
    log = OUT / f"dynreg.log.{run}"
    lines = []
    for line in log.read_text().splitlines() if log.exists() else []:
        if line.startswith("meta "):
            w = line.split()
            meta[w[1]] = dict(kv.split("=") for kv in w[3:]) | {"name": w[2]}
            lines.append(line)
        elif line.startswith(("check ", "time ", "f32 ", "note ")):
            lines.append(line)
        elif line.startswith("base "):
            w = line.split()
            meta.setdefault(w[1], {})["base"] = w[2]
    home = criterion_home()
    for robot, m in meta.items():
        k = int(m["K"])
        for f in sorted(p.name for p in (home / robot).glob("*") if p.is_dir()):
            sample = home / robot / f / "new" / "sample.json"
            if sample.exists():
                # Median over samples of the time per iteration, as the C++ column computes it.
                d = json.loads(sample.read_text())
                ns = statistics.median(t / n for t, n in zip(d["times"], d["iters"])) / k
                lines.append(f"time {robot} {f} dynreg {ns:.2f}")
    for robot, m in meta.items():
        for f, n_mul, n_add in generated_ops(m["name"]):
            lines.append(f"ops {robot} {f} {n_mul} {n_add}")
        if "base" in m:
            for f, n_mul, n_add in generated_ops(m["base"]):
                if f in ("id", "regressor"):
                    lines.append(f"ops {robot} {f}_base {n_mul} {n_add}")
    (OUT / f"dynreg.{run}.txt").write_text("\n".join(lines) + "\n")


GENERATED_NAMES = {"inverse_dynamics": "id", "mass_matrix": "mass", "gravity": "gravity",
                   "coriolis": "coriolis", "regressor": "regressor",
                   # ∂τ/∂(q, q̇) is two generated functions; their counts are summed.
                   "inverse_dynamics_dq": "id_derivs", "inverse_dynamics_dqd": "id_derivs",
                   "gravity_dq": "gravity_derivs"}


def generated_ops(model):
    """Operation counts from the header of the newest generated MODEL.rs of the build."""
    target = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target")
    files = sorted(target.glob(f"release/build/dynreg-*/out/{model}.rs"), key=lambda p: p.stat().st_mtime)
    if not files:
        return []
    out = {}
    for line in files[-1].read_text().splitlines()[:60]:
        if not line.startswith("//"):
            continue
        w = line[2:].replace("/", " ").split()
        if len(w) >= 3 and w[0] in GENERATED_NAMES and w[1].isdigit():
            mul, add = out.get(GENERATED_NAMES[w[0]], (0, 0))
            out[GENERATED_NAMES[w[0]]] = (mul + int(w[1]), add + int(w[2]))
    return [(f, mul, add) for f, (mul, add) in out.items()]


def read_runs():
    times, checks, meta = {}, {}, {}
    for path in sorted(OUT.glob("cpp.*.txt")) + sorted(OUT.glob("dynreg.*.txt")):
        for line in path.read_text().splitlines():
            w = line.split()
            if not w:
                continue
            if w[0] == "time":
                times.setdefault((w[1], w[2], w[3]), []).append(float(w[4]))
            elif w[0] == "check":
                checks[(w[1], w[2], w[3])] = max(checks.get((w[1], w[2], w[3]), 0.0), float(w[4]))
            elif w[0] == "meta":
                meta[w[1]] = " ".join(w[2:])
            elif w[0] == "f32":
                prev = F32.get((w[1], w[2]), (0.0, 0.0))
                F32[(w[1], w[2])] = (max(prev[0], float(w[3])), max(prev[1], float(w[4])))
            elif w[0] == "note":
                NOTES.add(" ".join(w[1:]))
            elif w[0] == "ops":
                OPS[(w[1], w[2])] = f"{w[3]}/{w[4]}"
    return {k: statistics.median(v) for k, v in times.items()}, {k: len(v) for k, v in times.items()}, checks, meta


OPS = {}
F32 = {}
NOTES = set()


def read_ops():
    ops = {}
    path = OUT / "sympy_ops.txt"
    for line in path.read_text().splitlines() if path.exists() else []:
        w = line.split()
        ops[(w[0], w[1])] = f"{w[3]}/{w[5]}"
    return ops


def total_ops(mul_add):
    return sum(int(x) for x in mul_add.split("/"))


def fmt_ns(x):
    return "—" if x is None else (f"{x:.0f}" if x >= 100 else f"{x:.1f}")


def fmt_ratio(a, b):
    return "—" if a is None or b is None or b == 0 else f"{a / b:.1f}"


def print_table(robots):
    times, runs, checks, meta = read_runs()
    ops = read_ops()
    head = [
        "robot", "function", "dynreg", "Pinocchio", "SymPy-C", "Pin/dyn", "SymPy/dyn",
        "dyn/floor", "Pin/floor", "SymPy/floor", "dynreg mul/add", "SymPy mul/add", "target",
    ]
    rows = []
    slow = []
    for robot in robots:
        floor_rs = times.get((robot, "sincos", "dynreg"))
        floor_c = times.get((robot, "sincos", "c"))
        for f, label, _ in FUNCTIONS:
            d = times.get((robot, f, "dynreg"))
            if d is None and f in SAME_AS:
                continue
            p = floor_c if f == "sincos" else times.get((robot, SAME_AS.get(f, f), "pinocchio"))
            s = floor_c if f == "sincos" else times.get((robot, SAME_AS.get(f, f), "sympy-c"))
            verdict = ""
            if f not in ("sincos", "sincos_libm") and d is not None:
                need = TARGET_SMALL.get(robot, 5) if f in ("id", "mass", "gravity") else TARGET.get(f)
                bad = []
                if f in SAME_AS:
                    # Base-parameter rows: the base function must not be slower than the full one.
                    full = times.get((robot, f.replace("_base", "_full"), "dynreg"))
                    if f.endswith("_base") and full is not None and d > full:
                        bad.append("base slower than full")
                else:
                    if need and p is not None and p / d < need:
                        bad.append(f"<{need}x Pin")
                    if s is not None and s <= d:
                        bad.append("not < SymPy")
                    ours, theirs = OPS.get((robot, f)), ops.get((robot, {"id": "tau"}.get(f, f)))
                    if ours and theirs and total_ops(ours) >= total_ops(theirs):
                        bad.append("ops >= SymPy")
                verdict = "missed: " + ", ".join(bad) if bad else "ok"
                if bad:
                    slow.append(f"{robot} {label}: " + ", ".join(bad))
            if f == "sincos":
                row = [robot, label, fmt_ns(floor_rs), fmt_ns(floor_c), fmt_ns(floor_c), "", "", "1.0", "1.0", "1.0", "", "", ""]
            elif f == "sincos_libm":
                if d is None:
                    continue
                row = [robot, label, fmt_ns(d), "", "", "", "", fmt_ratio(d, floor_rs), "", "", "", "", ""]
            else:
                row = [
                    robot, label, fmt_ns(d), fmt_ns(p), fmt_ns(s), fmt_ratio(p, d), fmt_ratio(s, d),
                    fmt_ratio(d, floor_rs), fmt_ratio(p, floor_c), fmt_ratio(s, floor_c),
                    OPS.get((robot, f), ""), ops.get((robot, {"id": "tau"}.get(f, f)), "") if f != "fd" else "", verdict,
                ]
            rows.append(row)
        for (r, f, impl), d in sorted(times.items()):
            if r != f"{robot}_nam" or impl != "dynreg" or not f.startswith("nam_step"):
                continue
            ok = d < CONTROLLER_TARGET_NS
            if not ok:
                slow.append(f"{robot} {f}: {d:.0f} ns >= {CONTROLLER_TARGET_NS} ns")
            verdict = "ok" if ok else f"missed: >= {CONTROLLER_TARGET_NS / 1000:.0f} us"
            rows.append([robot, f.replace("nam_step_", "Nam step, "), fmt_ns(d), "", "", "", "", fmt_ratio(d, floor_rs), "", "", "", "", verdict])
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]

    def line(r):
        cells = (str(x).ljust(w) if i < 2 else str(x).rjust(w) for i, (x, w) in enumerate(zip(r, widths)))
        return "| " + " | ".join(cells) + " |"

    print("ns per call, median" + (f" of {max(runs.values())} runs" if runs and max(runs.values()) > 1 else ""))
    print()
    print(line(head))
    print("|" + "|".join(("-" * (w + 1) + ":") if i >= 2 else ("-" * (w + 2)) for i, w in enumerate(widths)) + "|")
    for r in rows:
        print(line(r))
    print()
    for robot in robots:
        for key in (robot, f"{robot}_nam"):
            if key in meta:
                print(f"dynreg model {key}: {meta[key]}")
    if F32:
        print()
        print("f32 variant against f64 (max |f32 - f64| over the states; relative: divided by max |f64|)")
        print()
        print("| robot | function | max abs error | relative | f32 ns/call | f64 ns/call |")
        print("|---|---|---:|---:|---:|---:|")
        for robot in robots:
            for f, label, _ in FUNCTIONS:
                if (robot, f) in F32:
                    a, r = F32[(robot, f)]
                    t32 = times.get((robot, f + "_f32", "dynreg"))
                    t64 = times.get((robot, f, "dynreg"))
                    print(f"| {robot} | {label} | {a:.2e} | {r:.2e} | {fmt_ns(t32) if t32 else ''} | {fmt_ns(t64) if t32 else ''} |")
        print()
    print_whole_calls()
    for note in sorted(NOTES):
        print("note: " + note)
    dofs = sorted({int(m.split("N=")[1].split()[0]) for m in meta.values() if "N=" in m})
    print("Featherstone's recursive Newton-Euler, mul/add (130n-68 / 101n-56): "
          + ", ".join(f"n={n} {130 * n - 68}/{101 * n - 56}" for n in dofs))
    bad_checks = [f"{k[0]} {k[1]} {k[2]}: {v:.1e}" for k, v in sorted(checks.items()) if v > 1e-6]
    print("checks against Pinocchio: " + ("all within 1e-6" if checks and not bad_checks else "; ".join(bad_checks) or "none"))
    if slow:
        print("targets missed: " + "; ".join(slow))
    elif any(k[2] == "dynreg" for k in times):
        print("targets missed: none")
    else:
        print("dynreg column missing (generated crate not built; see bench/out/dynreg.log.*)")



# Criterion groups timed as whole calls (one iteration = what the label says), last run only.
WHOLE_CALLS = [
    ("panda_slotine_li", "slotine_li_step_euler", 64, "Panda, Slotine–Li step, Euler"),
    ("panda_slotine_li", "slotine_li_step_normalized", 64, "Panda, Slotine–Li step, normalized"),
    ("panda_composite_computed_torque", "composite_step_least_squares", 64, "Panda, composite step, least squares"),
    ("panda_composite_computed_torque", "computed_torque_step", 64, "Panda, computed-torque step"),
    ("ident", "panda_stacked_base_regressor_10000", 1, "Panda, stacked base regressor, 10,000 samples (70,000 × 43)"),
    ("ident", "panda_stacked_full_regressor_10000", 1, "Panda, stacked full regressor, 10,000 samples (70,000 × 70)"),
]


def print_whole_calls():
    """Controller steps besides Nam's and the identification benches: criterion's median time per
    call (per iteration divided by the calls in it), from the last run."""
    home = criterion_home()
    rows = []
    for group, bench, calls, label in WHOLE_CALLS:
        sample = home / group / bench / "new" / "sample.json"
        if sample.exists():
            d = json.loads(sample.read_text())
            ns = statistics.median(t / n for t, n in zip(d["times"], d["iters"])) / calls
            unit = f"{ns:.0f} ns" if ns < 1e3 else f"{ns / 1e3:.2f} µs" if ns < 1e6 else f"{ns / 1e6:.1f} ms"
            rows.append((label, unit))
    if rows:
        print("Whole calls (criterion median per call, last run):")
        print()
        print("| what | time |")
        print("|---|---:|")
        for label, t in rows:
            print(f"| {label} | {t} |")
        print()


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "collect":
        collect(sys.argv[2])
    elif len(sys.argv) >= 2 and sys.argv[1] == "print":
        print_table(sys.argv[2:] or ["planar2", "ur5", "panda"])
    else:
        print(__doc__)
        sys.exit(2)


if __name__ == "__main__":
    main()
