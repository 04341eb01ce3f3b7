//! Every generated C function of planar2 and of the UR5 returns, bit for bit, what the Rust API
//! returns at random states, in the layout the header states (column-major, a pose as its 4×4
//! homogeneous matrix); a null pointer in any position returns `DYNREG_NULL_POINTER` and writes
//! nothing.

use dynreg::{Derivatives, Manipulator, PhysicalParameters, Vector};
use dynreg_capi::status;
use std::fmt::Debug;

/// Deterministic values in [-scale, scale].
struct Rng(u64);

impl Rng {
    fn array<const N: usize>(&mut self, scale: f64) -> [f64; N] {
        core::array::from_fn(|_| {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
        })
    }
}

/// Bit-exact comparison through `Debug` (which prints −0 and every f64 distinctly).
fn same<T: Debug>(a: &T, b: &T) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

type In<const A: usize> = Option<&'static [f64; A]>;

fn leak<const A: usize>(a: [f64; A]) -> &'static [f64; A] {
    Box::leak(Box::new(a))
}

/// Checks a C function of one input.
fn check1<const A: usize, O: Copy + Debug>(
    name: &str,
    f: extern "C" fn(In<A>, Option<&mut O>) -> i32,
    a: [f64; A],
    blank: O,
    expected: O,
) {
    let a = leak(a);
    let mut out = blank;
    assert_eq!(f(Some(a), Some(&mut out)), status::OK, "{name}");
    assert!(same(&out, &expected), "{name}: {out:?} != {expected:?}");
    let mut out = blank;
    assert_eq!(f(None, Some(&mut out)), status::NULL_POINTER, "{name}");
    assert!(same(&out, &blank), "{name} wrote through a null input");
    assert_eq!(f(Some(a), None), status::NULL_POINTER, "{name}");
}

fn check2<const A: usize, const B: usize, O: Copy + Debug>(
    name: &str,
    f: extern "C" fn(In<A>, In<B>, Option<&mut O>) -> i32,
    (a, b): ([f64; A], [f64; B]),
    blank: O,
    expected: O,
) {
    let (a, b) = (leak(a), leak(b));
    let mut out = blank;
    assert_eq!(f(Some(a), Some(b), Some(&mut out)), status::OK, "{name}");
    assert!(same(&out, &expected), "{name}: {out:?} != {expected:?}");
    for (x, y) in [(None, Some(b)), (Some(a), None)] {
        let mut out = blank;
        assert_eq!(f(x, y, Some(&mut out)), status::NULL_POINTER, "{name}");
        assert!(same(&out, &blank), "{name} wrote through a null input");
    }
    assert_eq!(f(Some(a), Some(b), None), status::NULL_POINTER, "{name}");
}

fn check3<const A: usize, const B: usize, const C: usize, O: Copy + Debug>(
    name: &str,
    f: extern "C" fn(In<A>, In<B>, In<C>, Option<&mut O>) -> i32,
    (a, b, c): ([f64; A], [f64; B], [f64; C]),
    blank: O,
    expected: O,
) {
    let (a, b, c) = (leak(a), leak(b), leak(c));
    let mut out = blank;
    assert_eq!(
        f(Some(a), Some(b), Some(c), Some(&mut out)),
        status::OK,
        "{name}"
    );
    assert!(same(&out, &expected), "{name}: {out:?} != {expected:?}");
    for (x, y, z) in [
        (None, Some(b), Some(c)),
        (Some(a), None, Some(c)),
        (Some(a), Some(b), None),
    ] {
        let mut out = blank;
        assert_eq!(f(x, y, z, Some(&mut out)), status::NULL_POINTER, "{name}");
        assert!(same(&out, &blank), "{name} wrote through a null input");
    }
    assert_eq!(
        f(Some(a), Some(b), Some(c), None),
        status::NULL_POINTER,
        "{name}"
    );
}

type F4<const A: usize, const B: usize, const C: usize, const D: usize, O> =
    extern "C" fn(In<A>, In<B>, In<C>, In<D>, Option<&mut O>) -> i32;

fn check4<const A: usize, const B: usize, const C: usize, const D: usize, O: Copy + Debug>(
    name: &str,
    f: F4<A, B, C, D, O>,
    (a, b, c, d): ([f64; A], [f64; B], [f64; C], [f64; D]),
    blank: O,
    expected: O,
) {
    let (a, b, c, d) = (leak(a), leak(b), leak(c), leak(d));
    let mut out = blank;
    assert_eq!(
        f(Some(a), Some(b), Some(c), Some(d), Some(&mut out)),
        status::OK,
        "{name}"
    );
    assert!(same(&out, &expected), "{name}: {out:?} != {expected:?}");
    for (w, x, y, z) in [
        (None, Some(b), Some(c), Some(d)),
        (Some(a), None, Some(c), Some(d)),
        (Some(a), Some(b), None, Some(d)),
        (Some(a), Some(b), Some(c), None),
    ] {
        let mut out = blank;
        assert_eq!(
            f(w, x, y, z, Some(&mut out)),
            status::NULL_POINTER,
            "{name}"
        );
        assert!(same(&out, &blank), "{name} wrote through a null input");
    }
    assert_eq!(
        f(Some(a), Some(b), Some(c), Some(d), None),
        status::NULL_POINTER,
        "{name}"
    );
}

/// Every C function of one model at a few random states; the C functions are named in the order
/// of the header.
macro_rules! every_function {
    ($module:ident, $ty:ident, $n:literal, $p:literal, $s:literal;
     $id:ident, $mm:ident, $cor:ident, $corm:ident, $grav:ident, $fric:ident, $rm:ident,
     $rc:ident, $rg:ident, $reg:ident, $known:ident, $rsl:ident, $ksl:ident, $iddq:ident,
     $iddqd:ident, $gdq:ident, $pose:ident, $jac:ident, $jdqd:ident, $lfs:ident) => {{
        use dynreg_capi::$module::model::*;
        use dynreg_robots::$module::$ty as M;
        let m = M;
        let mut rng = Rng(0x5eed + $n);
        for _ in 0..3 {
            let q: [f64; $n] = rng.array(3.0);
            let qd: [f64; $n] = rng.array(2.0);
            let u: [f64; $n] = rng.array(2.0);
            let qd_r: [f64; $n] = rng.array(2.0);
            let qdd_r: [f64; $n] = rng.array(2.0);
            let lambda: [f64; $p] = <M as Manipulator<$n, $p>>::NOMINAL.map(|x| x * 1.1);
            let symbols: [f64; $s] = <M as PhysicalParameters<$s, $p>>::SYMBOL_NOMINAL;
            let v = |x: [f64; $n]| Vector::<$n>::from(x);
            let (vq, vqd, vu, vl) = (v(q), v(qd), v(u), Vector::<$p>::from(lambda));
            let (vqdr, vqddr) = (v(qd_r), v(qdd_r));
            let n0 = [f64::NAN; $n];
            let nn0 = [[f64::NAN; $n]; $n];
            let np0 = [[f64::NAN; $n]; $p];
            let col = |x: Vector<$n>| x.data.0[0];
            let n = |f: &str| format!("{}_{f}", stringify!($module));
            check4(
                &n("inverse_dynamics"),
                $id,
                (q, qd, u, lambda),
                n0,
                col(m.inverse_dynamics(&vq, &vqd, &vu, &vl)),
            );
            check2(
                &n("mass_matrix"),
                $mm,
                (q, lambda),
                nn0,
                m.mass_matrix(&vq, &vl).data.0,
            );
            check3(
                &n("coriolis_and_friction"),
                $cor,
                (q, qd, lambda),
                n0,
                col(m.coriolis_and_friction(&vq, &vqd, &vl)),
            );
            check3(
                &n("coriolis_matrix"),
                $corm,
                (q, qd, lambda),
                nn0,
                m.coriolis_matrix(&vq, &vqd, &vl).data.0,
            );
            check2(
                &n("gravity"),
                $grav,
                (q, lambda),
                n0,
                col(m.gravity(&vq, &vl)),
            );
            check2(
                &n("friction"),
                $fric,
                (qd, lambda),
                n0,
                col(m.friction(&vqd, &vl)),
            );
            check2(
                &n("regressor_mass_times"),
                $rm,
                (q, u),
                np0,
                m.regressor_mass_times(&vq, &vu).data.0,
            );
            check2(
                &n("regressor_coriolis_and_friction"),
                $rc,
                (q, qd),
                np0,
                m.regressor_coriolis_and_friction(&vq, &vqd).data.0,
            );
            check1(
                &n("regressor_gravity"),
                $rg,
                q,
                np0,
                m.regressor_gravity(&vq).data.0,
            );
            check3(
                &n("regressor"),
                $reg,
                (q, qd, u),
                np0,
                m.regressor(&vq, &vqd, &vu).data.0,
            );
            check3(
                &n("known"),
                $known,
                (q, qd, u),
                n0,
                col(m.known(&vq, &vqd, &vu)),
            );
            check4(
                &n("regressor_slotine_li"),
                $rsl,
                (q, qd, qd_r, qdd_r),
                np0,
                m.regressor_slotine_li(&vq, &vqd, &vqdr, &vqddr).data.0,
            );
            check4(
                &n("known_slotine_li"),
                $ksl,
                (q, qd, qd_r, qdd_r),
                n0,
                col(m.known_slotine_li(&vq, &vqd, &vqdr, &vqddr)),
            );
            check4(
                &n("inverse_dynamics_dq"),
                $iddq,
                (q, qd, u, lambda),
                nn0,
                m.inverse_dynamics_dq(&vq, &vqd, &vu, &vl).data.0,
            );
            check3(
                &n("inverse_dynamics_dqd"),
                $iddqd,
                (q, qd, lambda),
                nn0,
                m.inverse_dynamics_dqd(&vq, &vqd, &vl).data.0,
            );
            check2(
                &n("gravity_dq"),
                $gdq,
                (q, lambda),
                nn0,
                m.gravity_dq(&vq, &vl).data.0,
            );
            check1(
                &n("tip_pose"),
                $pose,
                q,
                [[f64::NAN; 4]; 4],
                m.tip_pose(&vq).to_homogeneous().data.0,
            );
            check1(
                &n("tip_jacobian"),
                $jac,
                q,
                [[f64::NAN; 6]; $n],
                m.tip_jacobian(&vq).data.0,
            );
            check2(
                &n("tip_jacobian_dot_qd"),
                $jdqd,
                (q, qd),
                [f64::NAN; 6],
                m.tip_jacobian_dot_qd(&vq, &vqd).data.0[0],
            );
            check1(
                &n("lambda_from_symbols"),
                $lfs,
                symbols,
                [f64::NAN; $p],
                m.lambda_from_symbols(&Vector::<$s>::from(symbols)).data.0[0],
            );
        }
    }};
}

/// The layout the header states, on one entry: out[i + R·j] is entry (i, j).
#[test]
fn matrices_are_column_major() {
    use dynreg_capi::planar2::model::planar2_tip_jacobian;
    use dynreg_robots::planar2::Planar2;
    let q = [0.3, -0.7];
    let mut flat = [[0.0; 6]; 2];
    assert_eq!(planar2_tip_jacobian(Some(&q), Some(&mut flat)), status::OK);
    let flat: Vec<f64> = flat.iter().flatten().copied().collect();
    let j = Planar2.tip_jacobian(&Vector::from(q));
    for (i, jj) in [(0, 1), (1, 0), (5, 1)] {
        assert_eq!(
            flat[i + 6 * jj].to_bits(),
            j[(i, jj)].to_bits(),
            "({i}, {jj})"
        );
    }
    // The two entries differ, so a transposed layout would be caught.
    assert_ne!(j[(0, 1)], j[(1, 0)]);
}

#[test]
fn every_planar2_function_is_the_rust_api() {
    every_function!(planar2, Planar2, 2, 2, 2;
        planar2_inverse_dynamics, planar2_mass_matrix, planar2_coriolis_and_friction, planar2_coriolis_matrix,
        planar2_gravity, planar2_friction, planar2_regressor_mass_times, planar2_regressor_coriolis_and_friction,
        planar2_regressor_gravity, planar2_regressor, planar2_known, planar2_regressor_slotine_li,
        planar2_known_slotine_li, planar2_inverse_dynamics_dq, planar2_inverse_dynamics_dqd,
        planar2_gravity_dq, planar2_tip_pose, planar2_tip_jacobian, planar2_tip_jacobian_dot_qd,
        planar2_lambda_from_symbols);
}

#[test]
fn every_ur5_function_is_the_rust_api() {
    every_function!(ur5, Ur5, 6, 8, 8;
        ur5_inverse_dynamics, ur5_mass_matrix, ur5_coriolis_and_friction, ur5_coriolis_matrix, ur5_gravity,
        ur5_friction, ur5_regressor_mass_times, ur5_regressor_coriolis_and_friction, ur5_regressor_gravity,
        ur5_regressor, ur5_known, ur5_regressor_slotine_li, ur5_known_slotine_li,
        ur5_inverse_dynamics_dq, ur5_inverse_dynamics_dqd, ur5_gravity_dq, ur5_tip_pose,
        ur5_tip_jacobian, ur5_tip_jacobian_dot_qd, ur5_lambda_from_symbols);
}
