//! Evaluating a spec at symbol values: a plain numeric model for the oracle.

use super::{Error, InertialPoly, LinkInertia, Mat3, Spec, standard_of_inertial};
use crate::model::geometry::rotation_rpy_rows;
use crate::model::{Inertial, Joint, JointKind, Link, Model, Origin};

/// Per-degree-of-freedom terms that are not part of a URDF model, at given symbol values.
#[derive(Clone, Debug, PartialEq)]
pub struct JointExtras {
    /// Rotor inertia, added to D's diagonal.
    pub armature: Vec<f64>,
    /// Viscous friction coefficient: τ += b·q̇.
    pub viscous: Vec<f64>,
    /// Coulomb friction: τ += fc·sign(q̇), sign(0) = 0.
    pub coulomb: Vec<f64>,
}

fn eval_inertial(i: &InertialPoly, values: &[f64]) -> Inertial {
    Inertial {
        origin: Origin {
            xyz: i.com.each_ref().map(|p| p.eval(values)),
            rpy: i.rpy,
        },
        mass: i.mass.eval(values),
        ixx: i.inertia[0].eval(values),
        ixy: i.inertia[1].eval(values),
        ixz: i.inertia[2].eval(values),
        iyy: i.inertia[3].eval(values),
        iyz: i.inertia[4].eval(values),
        izz: i.inertia[5].eval(values),
    }
}

/// The URDF inertial (COM frame aligned with the link) with the given standard parameters.
/// A zero mass keeps the inertia as given and drops the first moment, which then has no COM.
pub fn inertial_of_standard(p: [f64; 10]) -> Inertial {
    let m = p[0];
    let c = if m == 0.0 {
        [0.0; 3]
    } else {
        [p[1] / m, p[2] / m, p[3] / m]
    };
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let shift = |a: usize, b: usize| m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
    Inertial {
        origin: Origin {
            xyz: c,
            rpy: [0.0; 3],
        },
        mass: m,
        ixx: p[4] - shift(0, 0),
        ixy: p[5] - shift(0, 1),
        iyy: p[6] - shift(1, 1),
        ixz: p[7] - shift(0, 2),
        iyz: p[8] - shift(1, 2),
        izz: p[9] - shift(2, 2),
    }
}

fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn mat_vec(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// Standard parameters moved from a frame to a frame in which it sits at rotation `r`, origin `p`.
pub fn transform_standard(s: [f64; 10], r: &Mat3, p: [f64; 3]) -> [f64; 10] {
    let m = s[0];
    let io = [[s[4], s[5], s[7]], [s[5], s[6], s[8]], [s[7], s[8], s[9]]];
    let y = mat_vec(r, [s[1], s[2], s[3]]);
    let h = [0, 1, 2].map(|i| y[i] + m * p[i]);
    let pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    let py = p[0] * y[0] + p[1] * y[1] + p[2] * y[2];
    let mut i_new = [[0.0; 3]; 3];
    for (a, row) in i_new.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            let rotated: f64 = (0..3)
                .map(|k| (0..3).map(|l| r[a][k] * io[k][l] * r[b][l]).sum::<f64>())
                .sum();
            let delta = if a == b { 1.0 } else { 0.0 };
            *v = rotated + m * (delta * pp - p[a] * p[b]) + 2.0 * py * delta
                - y[a] * p[b]
                - p[a] * y[b];
        }
    }
    [
        m,
        h[0],
        h[1],
        h[2],
        i_new[0][0],
        i_new[0][1],
        i_new[1][1],
        i_new[0][2],
        i_new[1][2],
        i_new[2][2],
    ]
}

/// Standard parameters of each moving body (all links rigidly attached, about the body frame) at
/// the URDF's values.
pub(crate) fn nominal_body_standard(model: &Model) -> Vec<[f64; 10]> {
    let identity: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut frame: Vec<(Mat3, [f64; 3])> = vec![(identity, [0.0; 3]); model.links.len()];
    let mut bodies = vec![[0.0; 10]; model.bodies.len()];
    for joint in &model.joints {
        if joint.kind == JointKind::Fixed {
            let (r, p) = frame[joint.parent];
            let rj = rotation_rpy_rows(joint.origin.rpy);
            let pj = mat_vec(&r, joint.origin.xyz);
            frame[joint.child] = (mat_mul(&r, &rj), [p[0] + pj[0], p[1] + pj[1], p[2] + pj[2]]);
        }
    }
    for (li, link) in model.links.iter().enumerate() {
        if let Some(body) = link.body {
            let (r, p) = frame[li];
            let s = transform_standard(standard_of_inertial(link.inertial.as_ref()), &r, p);
            for k in 0..10 {
                bodies[body][k] += s[k];
            }
        }
    }
    bodies
}

impl Spec {
    /// The numeric model at the given symbol values (in `symbols` order), payloads added as fixed
    /// child links named after the payload (joint `<payload>_joint`), and the per-joint extras.
    /// A joint origin angle bound through its sine and cosine becomes atan2(sin, cos), the angle
    /// the generated functions describe when the values are consistent (sin² + cos² = 1).
    pub fn apply(&self, model: &Model, symbols: &[f64]) -> Result<(Model, JointExtras), Error> {
        if symbols.len() != self.symbols.len() {
            return Err(Error::new(format!(
                "{}: {} symbol values given, the spec declares {}",
                self.spec_path.display(),
                symbols.len(),
                self.symbols.len()
            )));
        }
        let mut out = model.clone();
        for (link, inertia) in out.links.iter_mut().zip(&self.links) {
            link.inertial = match inertia {
                LinkInertia::Massless => None,
                LinkInertia::Urdf(i) => Some(eval_inertial(i, symbols)),
                LinkInertia::Standard(p) => {
                    Some(inertial_of_standard(p.each_ref().map(|x| x.eval(symbols))))
                }
            };
        }
        for (joint, values) in out.joints.iter_mut().zip(&self.joints) {
            joint.origin = Origin {
                xyz: values.xyz.each_ref().map(|p| p.eval(symbols)),
                rpy: std::array::from_fn(|k| match &values.rpy_sin_cos[k] {
                    Some((s, c)) => s.eval(symbols).atan2(c.eval(symbols)),
                    None => values.rpy[k],
                }),
            };
            joint.damping = values.viscous.eval(symbols);
            joint.friction = values.coulomb.eval(symbols);
        }
        for payload in &self.payloads {
            let link_index = out.links.len();
            let joint_index = out.joints.len();
            out.joints.push(Joint {
                name: format!("{}_joint", payload.name),
                kind: JointKind::Fixed,
                parent: payload.link,
                child: link_index,
                origin: Origin {
                    xyz: payload.xyz.each_ref().map(|p| p.eval(symbols)),
                    rpy: payload.rpy,
                },
                axis: [1.0, 0.0, 0.0],
                limit: None,
                damping: 0.0,
                friction: 0.0,
                dof: None,
                body: None,
                mimic: None,
            });
            out.links[payload.link].child_joints.push(joint_index);
            out.links.push(Link {
                name: payload.name.clone(),
                inertial: Some(eval_inertial(&payload.inertial, symbols)),
                parent_joint: Some(joint_index),
                child_joints: Vec::new(),
                body: out.links[payload.link].body,
            });
        }
        let per_dof = |f: &dyn Fn(&super::JointValues) -> f64| {
            model
                .dofs
                .iter()
                .map(|&j| f(&self.joints[j]))
                .collect::<Vec<_>>()
        };
        let extras = JointExtras {
            armature: per_dof(&|v| v.armature.eval(symbols)),
            viscous: per_dof(&|v| v.viscous.eval(symbols)),
            coulomb: per_dof(&|v| v.coulomb.eval(symbols)),
        };
        Ok((out, extras))
    }
}
