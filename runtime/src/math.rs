//! Scalar functions for generated code and controllers, `no_std`.
//!
//! sin/cos of joint angles are the floor of every generated function, so `sincos` has its own
//! branch-free kernel for the arguments joints have (|x| < 2^20·π/2): one Cody–Waite reduction by
//! π/2 and polynomials on |r| ≤ π/4, through `mul_add` (fused where the build has FMA), within
//! an ulp of libm either way (tested in CI both ways). Being
//! straight-line it inlines, and `sincos_array` lets the compiler evaluate several angles in SIMD
//! lanes. Larger, infinite or NaN arguments go to libm.

use core::f64::consts::FRAC_2_PI;

/// π/2 split in three: the first two have 33 significant bits, so k·part is exact for |k| < 2^20
/// and x − k·π/2 loses nothing to cancellation; their sum differs from π/2 by 1e-37.
const HALF_PI_HI: f64 = 1.570_796_326_734_125_6;
const HALF_PI_MID: f64 = 6.077_100_506_303_966e-11;
const HALF_PI_LO: f64 = 2.022_266_248_795_950_6e-21;
/// Adding 1.5·2^52 rounds to an integer (|v| < 2^51) and leaves it in the low mantissa bits.
const ROUND_TO_INTEGER: f64 = 6_755_399_441_055_744.0;
/// Below this |k| < 2^20, where the split of π/2 above is exact.
const KERNEL_LIMIT: f64 = 1.0e6;

// sin r = r + r·z·S(z) and cos r = 1 − z/2 + z²·C(z), z = r², on |r| ≤ π/4·(1 + 1e-6): degree-5
// Chebyshev fits of S and C (tools/sincos_fit.py); rounded to f64 they are within 0.13 and 0.01 ulp.
const SIN_COEFFS: [f64; 6] = [
    -0.166_666_666_666_666_66,
    0.008_333_333_333_330_948,
    -0.000_198_412_698_367_585_38,
    2.755_731_610_253_375e-6,
    -2.505_113_184_110_844_4e-8,
    1.591_812_901_423_433_8e-10,
];
const COS_COEFFS: [f64; 6] = [
    0.041_666_666_666_666_664,
    -0.001_388_888_888_888_739_8,
    2.480_158_729_876_566_5e-5,
    -2.755_731_727_171_81e-7,
    2.087_614_626_596_642_4e-9,
    -1.138_263_224_996_062_3e-11,
];

/// The arithmetic the kernel needs, on one angle (`f64`) or on SIMD lanes of angles: one kernel
/// for all widths, so the lanes are bit-identical to the scalar form by construction.
trait Lanes: Copy {
    fn splat(v: f64) -> Self;
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    /// self·b + c, fused where `mul_add` is.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// c − self·b, fused where `mul_add` is.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// (s, c) swapped where the integer in the low bits of `shifted` is odd, then the sign bits
    /// flipped by its bit 1 (sin) and that of its successor (cos).
    fn to_quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self);
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self + b
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self - b
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self * b
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        mul_add(self, b, c)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        mul_add(-self, b, c)
    }
    #[inline(always)]
    fn to_quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
        let quadrant = shifted.to_bits();
        let (s, c) = if quadrant & 1 == 0 { (s, c) } else { (c, s) };
        let sin_sign = (quadrant & 2) << 62;
        let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
        (
            f64::from_bits(s.to_bits() ^ sin_sign),
            f64::from_bits(c.to_bits() ^ cos_sign),
        )
    }
}

/// a0 + a1·z + … + a5·z⁵ by Estrin's scheme: three independent pairs, so the latency is about
/// half of Horner's.
#[inline(always)]
fn estrin5<L: Lanes>(a: &[f64; 6], z: L, z2: L) -> L {
    let c = L::splat;
    let z4 = z2.mul(z2);
    let low = c(a[1]).mul_add(z, c(a[0]));
    let mid = c(a[3]).mul_add(z, c(a[2]));
    let high = c(a[5]).mul_add(z, c(a[4]));
    z4.mul_add(high, z2.mul_add(mid, low))
}

/// sin and cos of |x| < `KERNEL_LIMIT` (each lane), without branches.
#[inline(always)]
fn sincos_lanes<L: Lanes>(x: L) -> (L, L) {
    let c = L::splat;
    let shifted = x.mul_add(c(FRAC_2_PI), c(ROUND_TO_INTEGER));
    // k mod 4, also for negative k, is in the low bits of 1.5·2^52 + k.
    let k = shifted.sub(c(ROUND_TO_INTEGER));
    let r = k.neg_mul_add(c(HALF_PI_HI), x);
    let r = k.neg_mul_add(c(HALF_PI_MID), r);
    let r = k.neg_mul_add(c(HALF_PI_LO), r);
    let z = r.mul(r);
    let z2 = z.mul(z);
    let sin_r = r.mul(z).mul_add(estrin5(&SIN_COEFFS, z, z2), r);
    let cos_tail = z2.mul(estrin5(&COS_COEFFS, z, z2));
    // 1 − z/2 with its rounding error carried into the tail, so cos stays within an ulp.
    let half_z = c(0.5).mul(z);
    let one_minus = c(1.0).sub(half_z);
    let cos_r = one_minus.add(c(1.0).sub(one_minus).sub(half_z).add(cos_tail));
    // x = k·π/2 + r: odd quadrants swap sin and cos, the sign bits follow the quadrant.
    L::to_quadrant(shifted, sin_r, cos_r)
}

/// sin and cos of |x| < `KERNEL_LIMIT`, without branches.
#[inline(always)]
fn sincos_kernel(x: f64) -> (f64, f64) {
    sincos_lanes(x)
}

/// sin and cos of one angle, computed together.
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    // NaN fails the comparison and goes to libm too.
    if x.abs() < KERNEL_LIMIT {
        sincos_kernel(x)
    } else {
        libm::sincos(x)
    }
}

/// sin and cos of several angles: one branch for all of them, then the kernel four lanes at a
/// time where the build has AVX2 and FMA (bit-identical to the scalar kernel), else lane by lane.
#[inline]
pub fn sincos_array<const K: usize>(x: [f64; K]) -> [(f64, f64); K] {
    if x.iter().all(|v| v.abs() < KERNEL_LIMIT) {
        #[cfg(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        ))]
        {
            simd::sincos_many(x)
        }
        #[cfg(not(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        )))]
        {
            x.map(sincos_kernel)
        }
    } else {
        x.map(sincos)
    }
}

/// sin and cos of several angles in single precision.
#[inline]
pub fn sincosf_array<const K: usize>(x: [f32; K]) -> [(f32, f32); K] {
    x.map(sincosf)
}

/// sin and cos of one angle in single precision.
#[inline]
pub fn sincosf(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// a·b + c: one fused instruction (a single rounding) where the build enables FMA on x86_64
/// (e.g. `-C target-cpu=native`), else a multiply and an add. Generated code writes its
/// products-plus-sums through this, since Rust never contracts `a * b + c` by itself.
#[inline(always)]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        fused::mul_add(a, b, c)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
    {
        a * b + c
    }
}

/// `mul_add` in single precision.
#[inline(always)]
pub fn mul_addf(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        fused::mul_addf(a, b, c)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "fma")))]
    {
        a * b + c
    }
}

/// Whether `mul_add` is fused in this build.
pub const FUSED_MUL_ADD: bool = cfg!(all(target_arch = "x86_64", target_feature = "fma"));

#[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
#[allow(unsafe_code)]
mod fused {
    use core::arch::x86_64::{
        _mm_cvtsd_f64, _mm_cvtss_f32, _mm_fmadd_sd, _mm_fmadd_ss, _mm_set_sd, _mm_set_ss,
    };

    // The intrinsics sit in `#[target_feature]` functions so that rustc inlines them before LLVM
    // sees them: inlined by LLVM instead, every call leaves stack slots for its vector
    // temporaries, and promoting thousands of them in one block (a Coriolis matrix) took LLVM
    // seconds. The machine code is the same.
    #[inline]
    #[target_feature(enable = "fma")]
    fn fused_f64(a: f64, b: f64, c: f64) -> f64 {
        _mm_cvtsd_f64(_mm_fmadd_sd(_mm_set_sd(a), _mm_set_sd(b), _mm_set_sd(c)))
    }

    #[inline]
    #[target_feature(enable = "fma")]
    fn fused_f32(a: f32, b: f32, c: f32) -> f32 {
        _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c)))
    }

    #[inline(always)]
    pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        // SAFETY: this module exists only when the whole build enables the fma feature.
        unsafe { fused_f64(a, b, c) }
    }

    #[inline(always)]
    pub fn mul_addf(a: f32, b: f32, c: f32) -> f32 {
        // SAFETY: as above.
        unsafe { fused_f32(a, b, c) }
    }
}

/// The kernel on four SIMD lanes (AVX2 and FMA), so an arm's angles take one or two passes
/// instead of one scalar kernel each.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[allow(unsafe_code)]
mod simd {
    use super::{Lanes, sincos_kernel, sincos_lanes};
    #[allow(clippy::wildcard_imports)]
    use core::arch::x86_64::*;

    // SAFETY (every `unsafe` block here): the module exists only when the whole build enables
    // AVX2 and FMA; values come in through registers and go out to local four-lane arrays.

    #[derive(Clone, Copy)]
    pub struct X4(__m256d);

    impl Lanes for X4 {
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(unsafe { _mm256_set1_pd(v) })
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            Self(unsafe { _mm256_add_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            Self(unsafe { _mm256_sub_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            Self(unsafe { _mm256_mul_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm256_fnmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn to_quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self) {
            unsafe {
                let quadrant = _mm256_castpd_si256(shifted.0);
                let one = _mm256_set1_epi64x(1);
                let two = _mm256_set1_epi64x(2);
                let odd =
                    _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(quadrant, one), one));
                let sin = _mm256_blendv_pd(s.0, c.0, odd);
                let cos = _mm256_blendv_pd(c.0, s.0, odd);
                let sin_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(quadrant, two));
                let cos_sign =
                    _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(quadrant, one), two));
                (
                    Self(_mm256_xor_pd(sin, _mm256_castsi256_pd(sin_sign))),
                    Self(_mm256_xor_pd(cos, _mm256_castsi256_pd(cos_sign))),
                )
            }
        }
    }

    /// Four angles from registers (a vector load of scalar stores stalls on store forwarding).
    #[inline(always)]
    fn pass4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
        let (s, c) = sincos_lanes(X4(unsafe { _mm256_setr_pd(x[0], x[1], x[2], x[3]) }));
        let (mut sines, mut cosines) = ([0.0; 4], [0.0; 4]);
        unsafe {
            _mm256_storeu_pd(sines.as_mut_ptr(), s.0);
            _mm256_storeu_pd(cosines.as_mut_ptr(), c.0);
        }
        (sines, cosines)
    }

    /// All K angles (each |x| < `KERNEL_LIMIT`) in passes of four lanes, a last single angle
    /// through the scalar kernel. (Eight AVX-512 lanes measured slower in the generated
    /// functions than two passes of four.)
    #[inline(always)]
    pub fn sincos_many<const K: usize>(x: [f64; K]) -> [(f64, f64); K] {
        let mut out = [(0.0, 0.0); K];
        let mut start = 0;
        while start < K {
            let left = K - start;
            if left == 1 {
                out[start] = sincos_kernel(x[start]);
                break;
            }
            let (sines, cosines) = pass4(core::array::from_fn(|i| {
                if i < left { x[start + i] } else { 0.0 }
            }));
            for i in 0..left.min(4) {
                out[start + i] = (sines[i], cosines[i]);
            }
            start += 4;
        }
        out
    }
}

/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// sin alone, for generated code that never reads the cosine of an angle.
#[inline]
pub fn sin(x: f64) -> f64 {
    sincos(x).0
}

/// cos alone, for generated code that never reads the sine of an angle.
#[inline]
pub fn cos(x: f64) -> f64 {
    sincos(x).1
}

/// sin alone in single precision.
#[inline]
pub fn sinf(x: f32) -> f32 {
    libm::sinf(x)
}

/// cos alone in single precision.
#[inline]
pub fn cosf(x: f32) -> f32 {
    libm::cosf(x)
}

/// The matrix with these columns (a vector is one column): how generated functions return their
/// outputs, column-major as nalgebra stores them, without a copy.
#[inline(always)]
pub const fn columns<T, const R: usize, const C: usize>(
    columns: [[T; R]; C],
) -> nalgebra::SMatrix<T, R, C> {
    nalgebra::SMatrix::from_array_storage(nalgebra::ArrayStorage(columns))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of the reference, at least one ulp of the smallest
    /// normal so that results near zero compare by absolute size.
    fn ulps(value: f64, reference: f64) -> f64 {
        let scale = reference.abs().max(f64::MIN_POSITIVE);
        let ulp = f64::EPSILON * scale;
        (value - reference).abs() / ulp
    }

    /// The kernel against libm on `x`: within 1 ulp of the larger of |sin|, |cos| (the error of
    /// the reduced argument is absolute) and within 2 ulps of each result itself.
    fn check(x: f64, worst: &mut f64) {
        let (s, c) = sincos(x);
        let (ls, lc) = libm::sincos(x);
        let absolute = (s - ls).abs().max((c - lc).abs()) / f64::EPSILON;
        assert!(
            absolute <= 1.0,
            "sincos({x:e}) = ({s:e}, {c:e}), libm ({ls:e}, {lc:e})"
        );
        let own = ulps(s, ls).max(ulps(c, lc));
        // Near a zero of sin or cos the relative error is that of the reduced argument.
        let near_zero = ls.abs().min(lc.abs()) < 1e-3;
        assert!(near_zero || own <= 2.0, "sincos({x:e}): {own} ulps");
        *worst = worst.max(absolute);
    }

    #[test]
    fn kernel_matches_libm_on_joint_range() {
        let mut worst = 0.0_f64;
        // An irrational step, so every residue class of π/2 is visited.
        let mut x = -60.0;
        while x < 60.0 {
            check(x, &mut worst);
            x += 0.000_731_287_1;
        }
        // xorshift: uniform over wide ranges, a fixed seed keeps the test reproducible.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            check((unit - 0.5) * 2.0e6, &mut worst);
            check((unit - 0.5) * 20.0, &mut worst);
        }
        assert!(worst <= 1.0, "{worst}");
    }

    #[test]
    fn kernel_near_multiples_of_half_pi() {
        // The doubles nearest k·π/2 and their neighbours: the reduced argument is tiny, and its
        // absolute error must stay at the level of the libm result.
        let mut worst = 0.0_f64;
        for k in (-2000..=2000).chain([65_535, 300_000, 636_000]) {
            let center = f64::from(k) * core::f64::consts::FRAC_PI_2;
            let mut x = center;
            for _ in 0..4 {
                x = next_down(x);
            }
            for _ in 0..9 {
                check(x, &mut worst);
                x = next_up(x);
            }
        }
        // Quadrant boundaries, where rounding of x·2/π may pick either neighbouring k.
        for k in -400..=400 {
            let x = (f64::from(k) + 0.5) * core::f64::consts::FRAC_PI_2;
            check(x, &mut worst);
            check(next_up(x), &mut worst);
            check(next_down(x), &mut worst);
        }
        assert!(worst <= 1.0, "{worst}");
    }

    fn next_up(x: f64) -> f64 {
        if x >= 0.0 {
            f64::from_bits(x.to_bits() + u64::from(x != 0.0 || x.is_sign_positive()))
        } else {
            f64::from_bits(x.to_bits() - 1)
        }
    }

    fn next_down(x: f64) -> f64 {
        -next_up(-x)
    }

    #[test]
    fn large_and_special_arguments_go_to_libm() {
        for x in [
            1.0e6,
            -1.0e6,
            3.0e9,
            1.0e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ls.to_bits(), lc.to_bits()),
                "{x:e}"
            );
        }
        let (s, c) = sincos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert_eq!(sincos(0.0), (0.0, 1.0));
    }

    #[test]
    fn array_form_equals_scalar_form() {
        let angles = [
            0.3,
            -2.0,
            7.5,
            1.0e7,
            -0.0,
            core::f64::consts::FRAC_PI_2,
            100.0,
        ];
        let all = sincos_array(angles);
        for (x, (s, c)) in angles.iter().zip(all) {
            assert_eq!((s.to_bits(), c.to_bits()), {
                let (a, b) = sincos(*x);
                (a.to_bits(), b.to_bits())
            });
        }
        let small = sincos_array([0.25, -1.0]);
        assert_eq!(small, [sincos(0.25), sincos(-1.0)]);
        let single = sincosf_array([0.5_f32, 2.0]);
        assert_eq!(single, [sincosf(0.5), sincosf(2.0)]);
    }

    /// Every array length takes its own mix of SIMD passes (8, 4 lanes) and scalar leftovers;
    /// each must be bit-identical to the scalar kernel, in every quadrant and at the boundaries.
    fn lanes_equal_scalar<const K: usize>(seed: u64) {
        let mut state = seed;
        for round in 0..2000 {
            let angles: [f64; K] = core::array::from_fn(|i| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
                match (round + i) % 4 {
                    0 => (unit - 0.5) * 20.0,
                    1 => (unit - 0.5) * 1.9e6,
                    2 => f64::from((state % 4001) as i32 - 2000) * core::f64::consts::FRAC_PI_2,
                    _ => {
                        (f64::from((state % 801) as i32 - 400) + 0.5) * core::f64::consts::FRAC_PI_2
                    }
                }
            });
            let all = sincos_array(angles);
            for (x, (s, c)) in angles.iter().zip(all) {
                let (es, ec) = sincos(*x);
                assert_eq!(
                    (s.to_bits(), c.to_bits()),
                    (es.to_bits(), ec.to_bits()),
                    "K = {K}, x = {x:e}"
                );
            }
        }
    }

    #[test]
    fn every_array_length_equals_the_scalar_kernel() {
        lanes_equal_scalar::<1>(1);
        lanes_equal_scalar::<2>(2);
        lanes_equal_scalar::<3>(3);
        lanes_equal_scalar::<4>(4);
        lanes_equal_scalar::<5>(5);
        lanes_equal_scalar::<6>(6);
        lanes_equal_scalar::<7>(7);
        lanes_equal_scalar::<8>(8);
        lanes_equal_scalar::<9>(9);
        lanes_equal_scalar::<12>(12);
        lanes_equal_scalar::<13>(13);
        lanes_equal_scalar::<17>(17);
    }

    #[test]
    fn mul_add_is_a_product_plus_a_sum() {
        // 0.1·10 − 1 is 0 unfused and the representation error of 0.1 (5.55e-17) fused.
        let r = mul_add(0.1, 10.0, -1.0);
        if FUSED_MUL_ADD {
            assert_eq!(r, 5.551_115_123_125_783e-17);
        } else {
            assert_eq!(r, 0.1 * 10.0 - 1.0);
        }
        assert_eq!(mul_add(3.0, -2.0, 0.5), -5.5);
        assert_eq!(mul_addf(3.0, -2.0, 0.5), -5.5);
        let rf = mul_addf(0.1, 10.0, -1.0);
        assert!(rf.abs() <= 2.0 * f32::EPSILON, "{rf}");
    }

    #[test]
    fn single_functions_match_sincos() {
        for k in -20..=20 {
            let x = f64::from(k) * 0.37;
            let (s, c) = sincos(x);
            assert_eq!((sin(x), cos(x)), (s, c));
            let (sf, cf) = sincosf(x as f32);
            assert!((sinf(x as f32) - sf).abs() <= f32::EPSILON);
            assert!((cosf(x as f32) - cf).abs() <= f32::EPSILON);
        }
    }
}
