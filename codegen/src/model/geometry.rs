//! Numeric geometry of the model: URDF origins as isometries, and standard inertial parameters of
//! links and of the moving bodies they are merged into.

use super::{Inertial, Model, Origin};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// R = Rz(yaw)·Ry(pitch)·Rx(roll): URDF's fixed-axis X-Y-Z convention, in closed form (the
/// generator and the numeric layer share this one function).
pub fn rotation_rpy(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// [`rotation_rpy`] as rows.
pub fn rotation_rpy_rows(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let r = rotation_rpy(rpy);
    std::array::from_fn(|a| std::array::from_fn(|b| r[(a, b)]))
}

/// The pose an origin describes: child frame in the parent frame.
pub fn origin_isometry(origin: &Origin) -> Isometry3<f64> {
    let rotation = Rotation3::from_matrix_unchecked(rotation_rpy(origin.rpy));
    Isometry3::from_parts(
        Translation3::from(Vector3::from(origin.xyz)),
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

/// Skew-symmetric matrix [v]× with [v]×·w = v × w.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The 10 standard inertial parameters of a rigid body about a frame's origin, in that frame:
/// [m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (Pinocchio's `toDynamicParameters` order).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StandardParams {
    /// Mass m.
    pub mass: f64,
    /// First moment m·c.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin.
    pub inertia: Matrix3<f64>,
}

impl StandardParams {
    /// Parameters of a URDF `<inertial>` about its link's frame origin: the inertia about the COM
    /// is rotated into the link frame as R·I·Rᵀ, then moved by the parallel-axis theorem.
    pub fn from_inertial(inertial: &Inertial) -> Self {
        let i = inertial;
        let inertia_com = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let rotation = rotation_rpy(i.origin.rpy);
        let com = Vector3::from(i.origin.xyz);
        let mass = i.mass;
        let rotated = rotation * inertia_com * rotation.transpose();
        let s = skew(&com);
        StandardParams {
            mass,
            first_moment: com * mass,
            inertia: rotated - s * s * mass,
        }
    }

    /// The same body's parameters expressed in a parent frame, given this frame's pose in it.
    /// Linear in the parameters (valid for massless bodies too).
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        let p = pose.translation.vector;
        let h = r * self.first_moment;
        let sp = skew(&p);
        let sh = skew(&h);
        StandardParams {
            mass: self.mass,
            first_moment: h + p * self.mass,
            inertia: r * self.inertia * r.transpose() - sh * sp - sp * sh - sp * sp * self.mass,
        }
    }

    /// The parameters of the two bodies together (both about the same frame).
    pub fn add(&self, other: &Self) -> Self {
        StandardParams {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            inertia: self.inertia + other.inertia,
        }
    }

    /// [m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz].
    pub fn to_array(&self) -> [f64; 10] {
        let h = &self.first_moment;
        let i = &self.inertia;
        [
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    }

    /// The inverse of [`StandardParams::to_array`].
    pub fn from_array(a: [f64; 10]) -> Self {
        StandardParams {
            mass: a[0],
            first_moment: Vector3::new(a[1], a[2], a[3]),
            inertia: Matrix3::new(a[4], a[5], a[7], a[5], a[6], a[8], a[7], a[8], a[9]),
        }
    }
}

impl Model {
    /// Index into `links` of the link whose frame is the frame of moving body `body` (the child
    /// of the moving joint).
    pub fn body_link(&self, body: usize) -> usize {
        self.joints[self.bodies[body]].child
    }

    /// Pose of every link's frame in the frame of the body it is rigidly part of (or in the root
    /// link's frame for links fixed to the base): the product of the fixed-joint origins between,
    /// composed parent first. One pass in the depth-first order, so a long fixed chain costs
    /// linear time.
    pub fn link_poses_in_body(&self) -> Vec<Isometry3<f64>> {
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for (index, link) in self.links.iter().enumerate() {
            let Some(joint) = link.parent_joint.and_then(|j| self.joints.get(j)) else {
                continue;
            };
            // The parent precedes its children in the depth-first order.
            if !joint.kind.is_moving() && joint.parent < index {
                poses[index] = poses[joint.parent] * origin_isometry(&joint.origin);
            }
        }
        poses
    }

    /// Standard parameters of each moving body about its frame origin, in its frame: every link
    /// rigidly attached to it (fixed children) merged by the parallel-axis theorem.
    pub fn body_params(&self) -> Vec<StandardParams> {
        let mut bodies = vec![StandardParams::default(); self.bodies.len()];
        let poses = self.link_poses_in_body();
        for (index, link) in self.links.iter().enumerate() {
            if let (Some(body), Some(inertial)) = (link.body, link.inertial.as_ref()) {
                let params = StandardParams::from_inertial(inertial).transformed(&poses[index]);
                bodies[body] = bodies[body].add(&params);
            }
        }
        bodies
    }

    /// Standard parameters of the links fixed to the root, merged, about the root frame origin in
    /// the root frame: the base body of a floating model (zero for a fixed base's dynamics).
    pub fn root_params(&self) -> StandardParams {
        let poses = self.link_poses_in_body();
        self.links
            .iter()
            .zip(&poses)
            .filter(|(link, _)| link.body.is_none())
            .filter_map(|(link, pose)| {
                let inertial = link.inertial.as_ref()?;
                Some(StandardParams::from_inertial(inertial).transformed(pose))
            })
            .fold(StandardParams::default(), |sum, p| sum.add(&p))
    }

    /// Index into `links` of the link with this name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index into `joints` of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rpy_is_fixed_axis_xyz() {
        let (r, p, y): (f64, f64, f64) = (0.3, -0.7, 1.1);
        let expected = Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0)
            * Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos())
            * Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
        assert_relative_eq!(rotation_rpy([r, p, y]), expected, epsilon = 1e-15);
    }

    #[test]
    fn inertial_rotation_is_r_i_rt_and_parallel_axis() {
        // A box with distinct principal moments, rotated 90° about z and offset along x.
        let inertial = Inertial {
            origin: Origin {
                xyz: [2.0, 0.0, 0.0],
                rpy: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            },
            mass: 3.0,
            ixx: 1.0,
            ixy: 0.0,
            ixz: 0.0,
            iyy: 2.0,
            iyz: 0.0,
            izz: 2.5,
        };
        let p = StandardParams::from_inertial(&inertial);
        // Rotation swaps Ixx and Iyy; the offset adds m·d² = 12 to Iyy and Izz.
        assert_relative_eq!(p.inertia[(0, 0)], 2.0, epsilon = 1e-12);
        assert_relative_eq!(p.inertia[(1, 1)], 1.0 + 12.0, epsilon = 1e-12);
        assert_relative_eq!(p.inertia[(2, 2)], 2.5 + 12.0, epsilon = 1e-12);
        assert_relative_eq!(p.first_moment, Vector3::new(6.0, 0.0, 0.0), epsilon = 1e-12);
    }

    #[test]
    fn transform_matches_recomputing_from_com() {
        let inertial = Inertial {
            origin: Origin {
                xyz: [0.1, -0.2, 0.3],
                rpy: [0.4, 0.5, -0.6],
            },
            mass: 1.7,
            ixx: 0.3,
            ixy: 0.01,
            ixz: -0.02,
            iyy: 0.25,
            iyz: 0.03,
            izz: 0.2,
        };
        let pose = origin_isometry(&Origin {
            xyz: [0.5, 0.6, -0.7],
            rpy: [-0.2, 0.9, 0.3],
        });
        let moved = StandardParams::from_inertial(&inertial).transformed(&pose);
        // Same body described directly in the parent frame: compose the inertial origin.
        let composed = pose * origin_isometry(&inertial.origin);
        let rot = composed.rotation.to_rotation_matrix().into_inner();
        let com = composed.translation.vector;
        let i_com = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2);
        let expected = rot * i_com * rot.transpose() - skew(&com) * skew(&com) * 1.7;
        assert_relative_eq!(moved.inertia, expected, epsilon = 1e-12);
        assert_relative_eq!(moved.first_moment, com * 1.7, epsilon = 1e-12);
    }
}
