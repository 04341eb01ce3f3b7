//! Spatial (6-D) vectors in Plücker coordinates, each split into its angular and linear 3-vector
//! so no ordering convention can be mixed up: motions (velocities, accelerations) and forces
//! (wrenches), their cross products, their change of frame, and a body's spatial inertia.
//!
//! All quantities are expressed in some frame F and refer to F's origin: a motion is (ω, v) with
//! v the velocity of the body point at F's origin; a force is (n, f) with n the moment about F's
//! origin.

use crate::model::StandardParams;
use nalgebra::{Isometry3, Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A spatial motion vector (ω, v): angular velocity and the velocity of the point at the origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part ω.
    pub angular: Vector3<f64>,
    /// Linear part v.
    pub linear: Vector3<f64>,
}

/// A spatial force vector (n, f): moment about the origin and force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Torque part n.
    pub angular: Vector3<f64>,
    /// Force part f.
    pub linear: Vector3<f64>,
}

impl Motion {
    /// From its angular and linear parts.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Motion { angular, linear }
    }

    /// The zero vector.
    pub fn zero() -> Self {
        Self::default()
    }

    /// The motion cross product self × m (the derivative of m moving with velocity self):
    /// (ω × ω₂, ω × v₂ + v × ω₂).
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }

    /// The force cross product self ×* f: (ω × n + v × f, ω × f).
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }

    /// The power pairing m · f = ω · n + v · f.
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
}

impl Force {
    /// From its torque and force parts.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Force { angular, linear }
    }

    /// The zero vector.
    pub fn zero() -> Self {
        Self::default()
    }
}

macro_rules! vector_ops {
    ($t:ident) => {
        impl Add for $t {
            type Output = $t;
            fn add(self, o: $t) -> $t {
                $t {
                    angular: self.angular + o.angular,
                    linear: self.linear + o.linear,
                }
            }
        }
        impl AddAssign for $t {
            fn add_assign(&mut self, o: $t) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }
        impl Sub for $t {
            type Output = $t;
            fn sub(self, o: $t) -> $t {
                $t {
                    angular: self.angular - o.angular,
                    linear: self.linear - o.linear,
                }
            }
        }
        impl Neg for $t {
            type Output = $t;
            fn neg(self) -> $t {
                $t {
                    angular: -self.angular,
                    linear: -self.linear,
                }
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            fn mul(self, s: f64) -> $t {
                $t {
                    angular: self.angular * s,
                    linear: self.linear * s,
                }
            }
        }
    };
}
vector_ops!(Motion);
vector_ops!(Force);

/// A motion given in a child frame C, expressed in the parent frame P, where `pose` is C's pose in
/// P (x_P = R·x_C + p): ω_P = R·ω_C, v_P = R·v_C + p × ω_P.
pub fn motion_to_parent(pose: &Isometry3<f64>, m: &Motion) -> Motion {
    let r = pose.rotation;
    let p = pose.translation.vector;
    let angular = r * m.angular;
    Motion {
        angular,
        linear: r * m.linear + p.cross(&angular),
    }
}

/// The inverse of [`motion_to_parent`]: a motion given in P, expressed in C.
pub fn motion_from_parent(pose: &Isometry3<f64>, m: &Motion) -> Motion {
    let r_inv = pose.rotation.inverse();
    let p = pose.translation.vector;
    Motion {
        angular: r_inv * m.angular,
        linear: r_inv * (m.linear - p.cross(&m.angular)),
    }
}

/// A force given in a child frame C, expressed in the parent frame P (`pose` is C's pose in P):
/// f_P = R·f_C, n_P = R·n_C + p × f_P.
pub fn force_to_parent(pose: &Isometry3<f64>, f: &Force) -> Force {
    let r = pose.rotation;
    let p = pose.translation.vector;
    let linear = r * f.linear;
    Force {
        angular: r * f.angular + p.cross(&linear),
        linear,
    }
}

/// The momentum of a rigid body with standard parameters `body` (mass m, first moment h = m·c and
/// inertia I about the frame origin, all in the frame) moving with spatial velocity `m`:
/// (I·ω + h × v, m·v − h × ω). Linear in the parameters.
pub fn inertia_times(body: &StandardParams, m: &Motion) -> Force {
    let h = body.first_moment;
    Force {
        angular: body.inertia * m.angular + h.cross(&m.linear),
        linear: m.linear * body.mass - h.cross(&m.angular),
    }
}

/// The 6×6 spatial inertia matrix of `body`, angular rows and columns first:
/// [[I, [h]×], [[h]×ᵀ, m·1]].
pub fn inertia_matrix(body: &StandardParams) -> nalgebra::Matrix6<f64> {
    let s = crate::model::geometry::skew(&body.first_moment);
    let mut out = nalgebra::Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&body.inertia);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&s);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&s.transpose());
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * body.mass));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Translation3, UnitQuaternion, Vector6};

    fn pose() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.3, -1.2, 0.7),
            UnitQuaternion::from_euler_angles(0.4, -0.9, 1.3),
        )
    }

    fn body() -> StandardParams {
        StandardParams::from_array([2.0, 0.3, -0.2, 0.5, 1.1, 0.05, 0.9, -0.03, 0.02, 0.7])
    }

    fn as6(angular: Vector3<f64>, linear: Vector3<f64>) -> Vector6<f64> {
        Vector6::new(
            angular.x, angular.y, angular.z, linear.x, linear.y, linear.z,
        )
    }

    #[test]
    fn power_is_invariant_under_change_of_frame() {
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.7, 0.4, 0.9), Vector3::new(0.2, 0.3, -1.1));
        let x = pose();
        let power = motion_to_parent(&x, &m).dot(&force_to_parent(&x, &f));
        assert_relative_eq!(power, m.dot(&f), epsilon = 1e-12);
        let back = motion_from_parent(&x, &motion_to_parent(&x, &m));
        assert_relative_eq!(back.angular, m.angular, epsilon = 1e-12);
        assert_relative_eq!(back.linear, m.linear, epsilon = 1e-12);
    }

    #[test]
    fn inertia_matches_matrix_and_is_covariant() {
        let b = body();
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = inertia_times(&b, &m);
        let expected = inertia_matrix(&b) * as6(m.angular, m.linear);
        assert_relative_eq!(as6(f.angular, f.linear), expected, epsilon = 1e-12);
        // The same body described in a parent frame has the parent-frame momentum.
        let x = pose();
        let moved = b.transformed(&x);
        let f_parent = inertia_times(&moved, &motion_to_parent(&x, &m));
        let f_expected = force_to_parent(&x, &f);
        assert_relative_eq!(f_parent.angular, f_expected.angular, epsilon = 1e-12);
        assert_relative_eq!(f_parent.linear, f_expected.linear, epsilon = 1e-12);
    }

    #[test]
    fn cross_products_are_dual() {
        // (m × m2) · f = −m2 · (m ×* f)
        let m = Motion::new(Vector3::new(0.3, -0.1, 0.8), Vector3::new(0.2, 0.5, -0.4));
        let m2 = Motion::new(Vector3::new(-1.0, 0.6, 0.1), Vector3::new(0.7, 0.0, 1.5));
        let f = Force::new(Vector3::new(0.4, 0.4, -0.2), Vector3::new(-0.6, 1.2, 0.3));
        assert_relative_eq!(
            m.cross(&m2).dot(&f),
            -m2.dot(&m.cross_force(&f)),
            epsilon = 1e-12
        );
    }
}
