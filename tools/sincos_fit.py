#!/usr/bin/env python3
"""Coefficients of the sin/cos kernel in runtime/src/math.rs.

sin r = r + r·z·S(z) and cos r = 1 − z/2 + z²·C(z) with z = r², |r| ≤ π/4·(1 + 1e-6) (slightly
beyond π/4: rounding of x·2/π may pick either quadrant at the boundary). S and C are Chebyshev
fits (mpmath.chebyfit) of degree 4, 5 and 6; the script prints each fit's coefficients rounded to
f64 and the largest weighted error (r³·|ΔS|, r⁴·|ΔC|) in units of 2^-53. The kernel uses degree 5,
the lowest below an ulp for both.

Needs mpmath (it comes with sympy).
"""
import mpmath as mp

mp.mp.prec = 200
R = mp.pi / 4 * (1 + mp.mpf("1e-6"))
Z = R * R


def sin_part(z):
    if z == 0:
        return mp.mpf(-1) / 6
    r = mp.sqrt(z)
    return (mp.sin(r) - r) / (r * z)


def cos_part(z):
    if z == 0:
        return mp.mpf(1) / 24
    r = mp.sqrt(z)
    return (mp.cos(r) - 1 + z / 2) / (z * z)


for name, f, weight in (
    ("SIN_COEFFS", sin_part, lambda z: mp.sqrt(z) ** 3),
    ("COS_COEFFS", cos_part, lambda z: z * z),
):
    for terms in (5, 6, 7):
        poly = mp.chebyfit(f, [0, Z], terms)
        coeffs = [float(c) for c in poly[::-1]]  # ascending powers of z
        worst = max(
            abs(sum(mp.mpf(c) * z**k for k, c in enumerate(coeffs)) - f(z)) * weight(z)
            for z in (Z * i / 2000 for i in range(2001))
        )
        print(f"{name} degree {terms - 1}: error {mp.nstr(worst / mp.mpf(2) ** -53, 3)} ulp")
        print("   ", ", ".join(repr(c) for c in coeffs))
