//! Scalar functions for generated code and controllers, `no_std` through libm.

/// sin and cos of one angle, computed together.
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// sin and cos of one angle in single precision.
#[inline]
pub fn sincosf(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// sin alone, for generated code that never reads the cosine of an angle.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos alone, for generated code that never reads the sine of an angle.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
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

#[cfg(test)]
mod tests {
    use super::*;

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
