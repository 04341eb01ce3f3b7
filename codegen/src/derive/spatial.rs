//! The 3-vector algebra of the symbolic recursions, generic over the scalar algebra: vectors,
//! rotations, poses and the products between them.

use super::M3;
use super::alg::Alg;

pub const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub type V3<S> = [S; 3];
pub type R3<S> = [[S; 3]; 3];
/// A rotation and an origin.
pub type Pose<S> = (R3<S>, V3<S>);
/// Two 3-vectors: (linear, angular) of a motion, or (force, moment) of a wrench.
pub type Pair<S> = (V3<S>, V3<S>);

pub fn dof_u16(i: usize) -> u16 {
    u16::try_from(i).unwrap_or(u16::MAX)
}

pub fn vadd<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| a.add(&x[i], &y[i]))
}

pub fn cross<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = a.mul(&x[j], &y[k]);
        let q = a.mul(&x[k], &y[j]);
        a.sub(&p, &q)
    })
}

pub fn dot<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> A::S {
    let mut acc = a.zero();
    for i in 0..3 {
        let p = a.mul(&x[i], &y[i]);
        acc = a.add(&acc, &p);
    }
    acc
}

pub fn scale<A: Alg>(a: &mut A, k: &A::S, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| a.mul(k, &x[i]))
}

pub fn mat_vec<A: Alg>(a: &mut A, m: &R3<A::S>, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let mut acc = a.zero();
        for k in 0..3 {
            let p = a.mul(&m[i][k], &x[k]);
            acc = a.add(&acc, &p);
        }
        acc
    })
}

pub fn mat_t_vec<A: Alg>(a: &mut A, m: &R3<A::S>, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let mut acc = a.zero();
        for k in 0..3 {
            let p = a.mul(&m[k][i], &x[k]);
            acc = a.add(&acc, &p);
        }
        acc
    })
}

pub fn mat_mul<A: Alg>(a: &mut A, x: &R3<A::S>, y: &R3<A::S>) -> R3<A::S> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut acc = a.zero();
            for k in 0..3 {
                let p = a.mul(&x[i][k], &y[k][j]);
                acc = a.add(&acc, &p);
            }
            acc
        })
    })
}

pub fn numeric<A: Alg>(a: &mut A, m: &M3) -> R3<A::S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a.constant(m[i][j])))
}

pub fn numeric_v<A: Alg>(a: &mut A, v: [f64; 3]) -> V3<A::S> {
    std::array::from_fn(|i| a.constant(v[i]))
}
