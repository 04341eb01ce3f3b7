#!/usr/bin/env python3
"""SymPy baseline: derive τ, D, g, C and the regressor of each robot symbolically and print C.

Usage (from the repo root):  python3 bench/sympy/derive.py [--force] NAME ...

Writes bench/out/sympy_NAME.c per robot, bench/out/sympy_ops.txt (operation counts) and
bench/out/sympy_registry.c (the table the C++ harness reads). A robot's file is kept when it is
newer than its URDF and this script, unless --force.

Numbers (joint placements, axes) come from Pinocchio's model of robots/NAME/robot.urdf, so fixed
joints are merged the same way as in the Pinocchio column. The derivation is the textbook
recursive Newton–Euler in body frames with 3-vectors; sin qᵢ and cos qᵢ are atoms. The 10 standard
parameters per body, in Pinocchio's `toDynamicParameters` order, are runtime inputs, as in
Pinocchio. No simplification or expansion is applied; `sympy.cse` removes the shared subterms.
"""

import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import sympy as sp
from sympy.core.parameters import distribute
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "bench" / "out"
sys.path.insert(0, str(ROOT / "tools"))
from pinocchio_fixtures import GRAVITY, GRAVITY_DEFAULT, urdf_tree  # noqa: E402

EPS = 1e-9  # geometry entries this close to 0 or ±1 are taken as exact


def num(x):
    x = float(x)
    for exact in (0, 1, -1):
        if abs(x - exact) < EPS:
            return sp.Integer(exact)
    return sp.Float(x)


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def scale(s, a):
    return [s * x for x in a]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def mv(R, v):
    return [R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2] for i in range(3)]


def mtv(R, v):
    return [R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2] for i in range(3)]


def mm(A, B):
    return [[A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j] for j in range(3)] for i in range(3)]


def axis_rotation(k, c, s):
    """R = c·I + s·[k]× + (1 − c)·k·kᵀ, written out for the coordinate axes."""
    for i in range(3):
        if k[i] in (1, -1) and all(k[j] == 0 for j in range(3) if j != i):
            sgn = k[i]
            a, b = (i + 1) % 3, (i + 2) % 3
            R = [[sp.Integer(0)] * 3 for _ in range(3)]
            R[i][i] = sp.Integer(1)
            R[a][a], R[b][b] = c, c
            R[b][a], R[a][b] = sgn * s, -sgn * s
            return R
    kx = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
    return [
        [(c if i == j else 0) + s * kx[i][j] + (1 - c) * k[i] * k[j] for j in range(3)] for i in range(3)
    ]


class Robot:
    def __init__(self, name):
        urdf = ROOT / "robots" / name / "robot.urdf"
        self.name = name
        joints, _ = urdf_tree(urdf)
        xml = {j.get("name"): j for j in ET.parse(urdf).getroot().findall("joint")}
        model = pin.buildModelFromUrdf(str(urdf))
        self.n = n = len(joints)
        self.gravity = [num(x) for x in GRAVITY.get(name, GRAVITY_DEFAULT)]
        jids = [model.getJointId(j["name"]) for j in joints]
        ours = {jid: i for i, jid in enumerate(jids)}
        self.parent = [ours.get(model.parents[jid], -1) for jid in jids]
        assert all(p < i for i, p in enumerate(self.parent)), "parents must come first"
        self.prismatic = [j["type"] == "prismatic" for j in joints]
        self.Rpl, self.ppl, self.axis = [], [], []
        for j, jid in zip(joints, jids):
            M = model.jointPlacements[jid]
            self.Rpl.append([[num(M.rotation[r, c]) for c in range(3)] for r in range(3)])
            self.ppl.append([num(x) for x in M.translation])
            ax = xml[j["name"]].find("axis")
            k = np.array([float(x) for x in ax.get("xyz").split()]) if ax is not None else np.array([1.0, 0, 0])
            self.axis.append([num(x) for x in k / np.linalg.norm(k)])
        self.s = sp.symbols(f"s0:{n}")
        self.c = sp.symbols(f"c0:{n}")
        self.q = sp.symbols(f"q0:{n}")  # prismatic joints only
        self.qd = sp.symbols(f"qd0:{n}")
        self.qdd = sp.symbols(f"qdd0:{n}")
        self.p = sp.symbols(f"p0:{10 * n}")
        self.frames = []
        for i in range(n):
            if self.prismatic[i]:
                R = self.Rpl[i]
                pos = add(self.ppl[i], scale(self.q[i], mv(R, self.axis[i])))
            else:
                R = mm(self.Rpl[i], axis_rotation(self.axis[i], self.c[i], self.s[i]))
                pos = self.ppl[i]
            self.frames.append((R, pos))

    def kinematics(self, qd, qdd, gravity):
        """Body angular velocity, angular acceleration and origin acceleration, in body frames."""
        zero = [sp.Integer(0)] * 3
        out = []
        for i in range(self.n):
            R, pos = self.frames[i]
            k = self.axis[i]
            if self.parent[i] < 0:
                w_p, dw_p, a_p = zero, zero, [-g for g in gravity]
            else:
                w_p, dw_p, a_p = out[self.parent[i]]
            a = mtv(R, add(a_p, add(cross(dw_p, pos), cross(w_p, cross(w_p, pos)))))
            w = mtv(R, w_p)
            dw = mtv(R, dw_p)
            if self.prismatic[i]:
                a = add(a, add(scale(qdd[i], k), scale(2 * qd[i], cross(w, k))))
            else:
                kq = scale(qd[i], k)
                w = add(w, kq)
                dw = add(dw, add(scale(qdd[i], k), cross(w, kq)))
            out.append((w, dw, a))
        return out

    @staticmethod
    def wrench(kin, pi):
        """Force and moment about the body origin for standard parameters pi."""
        w, dw, a = kin
        m, h = pi[0], pi[1:4]
        ixx, ixy, iyy, ixz, iyz, izz = pi[4:10]
        inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
        f = add(scale(m, a), add(cross(dw, h), cross(w, cross(w, h))))
        n = add(mv(inertia, dw), add(cross(w, mv(inertia, w)), cross(h, a)))
        return f, n

    def backward(self, wrenches, rows):
        """Joint torques of rows from body wrenches (bodies not given carry none)."""
        f = [w[0] if w else None for w in wrenches]
        nm = [w[1] if w else None for w in wrenches]
        tau = {}
        for i in reversed(range(self.n)):
            if f[i] is None:
                continue
            if i in rows:
                tau[i] = dot(self.axis[i], f[i] if self.prismatic[i] else nm[i])
            p = self.parent[i]
            if p >= 0 and any(r <= p for r in rows):
                R, pos = self.frames[i]
                fr = mv(R, f[i])
                np_ = add(mv(R, nm[i]), cross(pos, fr))
                if f[p] is None:
                    f[p], nm[p] = fr, np_
                else:
                    f[p], nm[p] = add(f[p], fr), add(nm[p], np_)
        return [tau.get(r, sp.Integer(0)) for r in sorted(rows)]

    def rnea(self, qd, qdd, gravity):
        kin = self.kinematics(qd, qdd, gravity)
        ws = [self.wrench(kin[i], self.p[10 * i : 10 * i + 10]) for i in range(self.n)]
        return self.backward(ws, set(range(self.n)))

    def tau(self):
        return self.rnea(self.qd, self.qdd, self.gravity)

    def gravity_torque(self):
        z = [0] * self.n
        return self.rnea(z, z, self.gravity)

    def coriolis(self):
        return self.rnea(self.qd, [0] * self.n, [0, 0, 0])

    def mass_lower(self):
        """Entries D[i][j], i ≥ j, row by row: column j is the RNEA at q̈ = e_j, q̇ = 0, g = 0."""
        n = self.n
        cols = []
        for j in range(n):
            e = [1 if i == j else 0 for i in range(n)]
            kin = self.kinematics([0] * n, e, [0, 0, 0])
            ws = [self.wrench(kin[i], self.p[10 * i : 10 * i + 10]) if i >= j else None for i in range(n)]
            cols.append(self.backward(ws, set(range(j, n))))
        return [cols[j][i - j] for i in range(n) for j in range(i + 1)]

    def regressor(self):
        """Row-major N×10N: column 10b+k is τ for body b's k-th unit parameter."""
        n = self.n
        kin = self.kinematics(self.qd, self.qdd, self.gravity)
        Y = [[sp.Integer(0)] * (10 * n) for _ in range(n)]
        for b in range(n):
            for k in range(10):
                unit = [1 if kk == k else 0 for kk in range(10)]
                ws = [self.wrench(kin[b], unit) if i == b else None for i in range(n)]
                rows = set(range(b + 1))
                for r, t in zip(sorted(rows), self.backward(ws, rows)):
                    Y[r][10 * b + k] = t
        return [y for row in Y for y in row]


class Printer(C99CodePrinter):
    def _print_Pow(self, e):
        if e.exp == 2:
            b = self.parenthesize(e.base, PRECEDENCE["Mul"])
            return f"({b}*{b})"
        if e.exp == -1:
            return f"(1.0/{self.parenthesize(e.base, PRECEDENCE['Mul'])})"
        return super()._print_Pow(e)


def count_ops(replacements, reduced):
    """Multiplications, additions/subtractions and other operations of the CSE'd code."""
    counts = {"mul": 0, "add": 0, "other": 0}

    def walk(e):
        if e.is_Atom:
            return
        if e.is_Add:
            counts["add"] += len(e.args) - 1
        elif e.is_Mul:
            factors = [a for a in e.args if a not in (sp.Integer(-1),)]
            neg = len(factors) < len(e.args)
            counts["mul"] += len(factors) - 1
            if neg and len(factors) == 1:
                counts["other"] += 1  # a lone negation
        elif e.is_Pow and e.exp == 2:
            counts["mul"] += 1
        else:
            counts["other"] += 1
        for a in e.args:
            walk(a)

    for _, e in replacements:
        walk(e)
    for e in reduced:
        walk(e)
    return counts


def c_function(robot, fname, args, exprs, out_len, printer, mirror=False):
    t0 = time.time()
    replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="none")
    ops = count_ops(replacements, reduced)
    used = set()
    for _, e in replacements:
        used |= e.free_symbols
    for e in reduced:
        used |= e.free_symbols
    n = robot.n
    lines = [f"void {robot.name}_{fname}({', '.join('const double *' + a for a in args)}, double *out)", "{"]
    trig = [i for i in range(n) if robot.s[i] in used or robot.c[i] in used]
    for i in trig:
        lines.append(f"    double s{i}, c{i}; sincos(q[{i}], &s{i}, &c{i});")
    for i in range(n):
        if robot.q[i] in used:
            lines.append(f"    const double q{i} = q[{i}];")
        for vec, sym in (("qd", robot.qd), ("qdd", robot.qdd)):
            if sym[i] in used:
                lines.append(f"    const double {vec}{i} = {vec}[{i}];")
    for k in range(10 * n):
        if robot.p[k] in used:
            lines.append(f"    const double p{k} = p[{k}];")
    for x, e in replacements:
        lines.append(f"    const double {x} = {printer.doprint(e)};")
    if mirror:
        k = 0
        for i in range(n):
            for j in range(i + 1):
                v = printer.doprint(reduced[k])
                lines.append(f"    out[{i * n + j}] = {v};")
                if i != j:
                    lines.append(f"    out[{j * n + i}] = out[{i * n + j}];")
                k += 1
    else:
        assert len(reduced) == out_len
        for k, e in enumerate(reduced):
            lines.append(f"    out[{k}] = {printer.doprint(e)};")
    lines.append("}")
    ops["sincos"] = len(trig)
    print(f"  {robot.name}_{fname}: {ops}  (cse {time.time() - t0:.1f}s)", flush=True)
    return "\n".join(lines) + "\n", ops


FUNCTIONS = ["tau", "mass", "gravity", "coriolis", "regressor"]


def derive(name):
    t0 = time.time()
    robot = Robot(name)
    n = robot.n
    printer = Printer()
    with distribute(False):
        exprs = {
            "tau": (["q", "qd", "qdd", "p"], robot.tau(), n, False),
            "mass": (["q", "p"], robot.mass_lower(), n * n, True),
            "gravity": (["q", "p"], robot.gravity_torque(), n, False),
            "coriolis": (["q", "qd", "p"], robot.coriolis(), n, False),
            "regressor": (["q", "qd", "qdd"], robot.regressor(), 10 * n * n, False),
        }
    print(f"{name}: derived in {time.time() - t0:.1f}s", flush=True)
    src = [
        f"/* @generated by bench/sympy/derive.py from robots/{name}/robot.urdf (SymPy {sp.__version__}). */",
        "#define _GNU_SOURCE",
        "#include <math.h>",
        "",
    ]
    ops_lines = []
    for f in FUNCTIONS:
        args, e, out_len, mirror = exprs[f]
        code, ops = c_function(robot, f, args, e, out_len, printer, mirror)
        src.append(code)
        ops_lines.append(f"{name} {f} mul {ops['mul']} add {ops['add']} other {ops['other']} sincos {ops['sincos']}")
    (OUT / f"sympy_{name}.c").write_text("\n".join(src))
    (OUT / f"sympy_{name}.ops").write_text("\n".join(ops_lines) + "\n")
    print(f"{name}: done in {time.time() - t0:.1f}s", flush=True)


def registry(names):
    src = ["/* @generated by bench/sympy/derive.py: the SymPy-C functions of every robot. */", "#include <stddef.h>", ""]
    src.append("typedef void (*fn)(void);")
    src.append("struct symc_robot { const char *name; int n; fn f[%d]; };" % len(FUNCTIONS))
    for name in names:
        for f in FUNCTIONS:
            src.append(f"void {name}_{f}(void);")
    src.append("const struct symc_robot symc_robots[] = {")
    for name in names:
        n = len(urdf_tree(ROOT / "robots" / name / "robot.urdf")[0])
        src.append(f'    {{"{name}", {n}, {{{", ".join(f"{name}_{f}" for f in FUNCTIONS)}}}}},')
    src.append("    {NULL, 0, {NULL}},")
    src.append("};")
    (OUT / "sympy_registry.c").write_text("\n".join(src) + "\n")
    (OUT / "sympy_ops.txt").write_text("".join((OUT / f"sympy_{n}.ops").read_text() for n in names))


def main():
    args = sys.argv[1:]
    force = "--force" in args
    names = [a for a in args if not a.startswith("--")] or ["planar2", "ur5", "panda"]
    OUT.mkdir(parents=True, exist_ok=True)
    me = Path(__file__).stat().st_mtime
    for name in names:
        dest = OUT / f"sympy_{name}.c"
        urdf = ROOT / "robots" / name / "robot.urdf"
        fresh = dest.exists() and (OUT / f"sympy_{name}.ops").exists()
        if fresh and not force and dest.stat().st_mtime > max(me, urdf.stat().st_mtime):
            print(f"{name}: {dest.relative_to(ROOT)} is up to date")
            continue
        derive(name)
    registry(names)


if __name__ == "__main__":
    main()
