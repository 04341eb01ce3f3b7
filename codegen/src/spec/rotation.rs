//! Rotations whose angles may be uncertain through their sine and cosine, declared as symbols.
//!
//! An angle enters the dynamics only through sin and cos, which are not polynomial in the angle;
//! they are polynomial in the pair (s, c) = (sin θ, cos θ) once both are symbols of their own. The
//! rotation of an inertial frame (and of a payload frame) is then folded into the polynomial COM
//! and inertia, so the rest of the generator sees an axis-aligned inertial.

use super::InertialPoly;
use crate::expr::NumPoly;

/// One of roll, pitch, yaw: a number, or (sin, cos) as polynomials in the symbols.
#[derive(Clone, Debug, PartialEq)]
pub enum Angle {
    /// A number (rad).
    Numeric(f64),
    /// Sine and cosine as polynomials in the symbols.
    SinCos(NumPoly, NumPoly),
}

impl Angle {
    fn sin_cos(&self) -> (NumPoly, NumPoly) {
        match self {
            Angle::Numeric(a) => (NumPoly::constant(a.sin()), NumPoly::constant(a.cos())),
            Angle::SinCos(s, c) => (s.clone(), c.clone()),
        }
    }
}

pub type PolyMat3 = [[NumPoly; 3]; 3];

fn mul(a: &PolyMat3, b: &PolyMat3) -> PolyMat3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..3).fold(NumPoly::default(), |acc, k| acc.add(&a[i][k].mul(&b[k][j])))
        })
    })
}

fn c(v: f64) -> NumPoly {
    NumPoly::constant(v)
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), the URDF convention, with polynomial entries.
pub fn rpy_poly(rpy: &[Angle; 3]) -> PolyMat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let rx = [
        [c(1.0), c(0.0), c(0.0)],
        [c(0.0), cr.clone(), sr.scale(-1.0)],
        [c(0.0), sr, cr],
    ];
    let ry = [
        [cp.clone(), c(0.0), sp.clone()],
        [c(0.0), c(1.0), c(0.0)],
        [sp.scale(-1.0), c(0.0), cp],
    ];
    let rz = [
        [cy.clone(), sy.scale(-1.0), c(0.0)],
        [sy, cy, c(0.0)],
        [c(0.0), c(0.0), c(1.0)],
    ];
    mul(&rz, &mul(&ry, &rx))
}

/// R·v.
pub fn rotate(r: &PolyMat3, v: &[NumPoly; 3]) -> [NumPoly; 3] {
    std::array::from_fn(|i| (0..3).fold(NumPoly::default(), |acc, k| acc.add(&r[i][k].mul(&v[k]))))
}

/// [ixx, ixy, ixz, iyy, iyz, izz] → R·I·Rᵀ in the same order.
pub fn rotate_inertia(r: &PolyMat3, i: &[NumPoly; 6]) -> [NumPoly; 6] {
    let full = [
        [i[0].clone(), i[1].clone(), i[2].clone()],
        [i[1].clone(), i[3].clone(), i[4].clone()],
        [i[2].clone(), i[4].clone(), i[5].clone()],
    ];
    let rt: PolyMat3 = std::array::from_fn(|a| std::array::from_fn(|b| r[b][a].clone()));
    let out = mul(&mul(r, &full), &rt);
    [
        out[0][0].clone(),
        out[0][1].clone(),
        out[0][2].clone(),
        out[1][1].clone(),
        out[1][2].clone(),
        out[2][2].clone(),
    ]
}

/// The inertial with its rotation folded into the inertia (COM unchanged: it is given in the
/// link frame), and its `rpy` zero.
pub fn fold_inertial_rotation(inertial: &InertialPoly, rpy: &[Angle; 3]) -> InertialPoly {
    let r = rpy_poly(rpy);
    InertialPoly {
        mass: inertial.mass.clone(),
        com: inertial.com.clone(),
        rpy: [0.0; 3],
        inertia: rotate_inertia(&r, &inertial.inertia),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numeric_angles_give_the_numeric_rotation() {
        let rpy = [0.3, -0.7, 1.1];
        let r = rpy_poly(&rpy.map(Angle::Numeric));
        let want = crate::model::geometry::rotation_rpy_rows(rpy);
        for i in 0..3 {
            for j in 0..3 {
                let got = r[i][j].as_constant().expect("numeric");
                assert!((got - want[i][j]).abs() < 1e-15, "R[{i}][{j}]");
            }
        }
    }

    #[test]
    fn symbolic_yaw_evaluates_like_the_numeric_one() {
        let yaw = 0.4f64;
        let rpy = [
            Angle::Numeric(0.2),
            Angle::Numeric(0.1),
            Angle::SinCos(NumPoly::symbol(0), NumPoly::symbol(1)),
        ];
        let inertia = [1.0, 0.1, 0.2, 2.0, 0.3, 3.0].map(NumPoly::constant);
        let symbolic = rotate_inertia(&rpy_poly(&rpy), &inertia);
        let numeric = rotate_inertia(&rpy_poly(&[0.2, 0.1, yaw].map(Angle::Numeric)), &inertia);
        for k in 0..6 {
            let got = symbolic[k].eval(&[yaw.sin(), yaw.cos()]);
            let want = numeric[k].as_constant().expect("numeric");
            assert!((got - want).abs() < 1e-14, "entry {k}: {got} vs {want}");
        }
        // Polynomial of degree two in (s, c): s², s·c, c² appear.
        assert!(symbolic[0].terms.keys().any(|m| m == &vec![(0, 2)]));
    }
}
