//! Hand-built models for the numeric tests, so they do not depend on the URDF reader.
#![allow(dead_code)]

use dynreg_codegen::model::{Coupling, Inertial, Joint, JointKind, Link, Model, Origin};

pub fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Origin {
    Origin { xyz, rpy }
}

pub fn inertial(mass: f64, com: Origin, i: [f64; 6]) -> Inertial {
    // i = [ixx, ixy, ixz, iyy, iyz, izz] about the COM, in the inertial frame.
    Inertial {
        origin: com,
        mass,
        ixx: i[0],
        ixy: i[1],
        ixz: i[2],
        iyy: i[3],
        iyz: i[4],
        izz: i[5],
    }
}

/// Builds a model; links and joints must be added in depth-first order (siblings in the order
/// they should appear), which is how the IR stores them.
pub struct Builder {
    model: Model,
}

impl Builder {
    pub fn new(name: &str, root: &str) -> Self {
        Builder {
            model: Model {
                name: name.to_string(),
                source: format!("{name} (built in a test)"),
                links: vec![Link {
                    name: root.to_string(),
                    inertial: None,
                    parent_joint: None,
                    child_joints: vec![],
                    body: None,
                }],
                joints: vec![],
                dofs: vec![],
                bodies: vec![],
                coupling: vec![],
                warnings: vec![],
            },
        }
    }

    /// Adds joint `name` of `kind` from link `parent` to a new link `child`.
    pub fn joint(
        mut self,
        name: &str,
        kind: JointKind,
        (parent, child): (&str, &str),
        origin: Origin,
        axis: [f64; 3],
        child_inertial: Option<Inertial>,
    ) -> Self {
        let m = &mut self.model;
        let parent_index = m.link_index(parent).expect("parent link added first");
        let joint_index = m.joints.len();
        let child_index = m.links.len();
        let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let axis = if kind.is_moving() {
            [axis[0] / norm, axis[1] / norm, axis[2] / norm]
        } else {
            [1.0, 0.0, 0.0]
        };
        let dof = kind.is_moving().then_some(m.dofs.len());
        let body = match dof {
            Some(d) => Some(d),
            None => m.links[parent_index].body,
        };
        m.joints.push(Joint {
            name: name.to_string(),
            kind,
            parent: parent_index,
            child: child_index,
            origin,
            axis,
            limit: None,
            damping: 0.0,
            friction: 0.0,
            dof,
            body: dof,
            mimic: None,
        });
        if let Some(d) = dof {
            m.dofs.push(joint_index);
            m.bodies.push(joint_index);
            m.coupling.push(Coupling {
                dof: d,
                multiplier: 1.0,
                offset: 0.0,
            });
        }
        m.links[parent_index].child_joints.push(joint_index);
        m.links.push(Link {
            name: child.to_string(),
            inertial: child_inertial,
            parent_joint: Some(joint_index),
            child_joints: vec![],
            body,
        });
        self
    }

    pub fn build(self) -> Model {
        self.model
    }
}

/// The paper's two-link planar arm (docs/paper.md §6): l1 = l2 = 0.5, m1 = 50, I1 = 5, m2 = 30, I2 = 3,
/// COMs at mid-link, both joints about z, and a fixed `tip` frame at the end of link 2.
pub fn planar2() -> Model {
    let z = [0.0, 0.0, 0.0];
    let link = |m: f64, i: f64| {
        Some(inertial(
            m,
            origin([0.25, 0.0, 0.0], z),
            [1.0, 0.0, 0.0, 1.0, 0.0, i],
        ))
    };
    Builder::new("planar2", "base_link")
        .joint(
            "joint1",
            JointKind::Revolute,
            ("base_link", "link1"),
            origin(z, z),
            [0.0, 0.0, 1.0],
            link(50.0, 5.0),
        )
        .joint(
            "joint2",
            JointKind::Revolute,
            ("link1", "link2"),
            origin([0.5, 0.0, 0.0], z),
            [0.0, 0.0, 1.0],
            link(30.0, 3.0),
        )
        .joint(
            "tip_joint",
            JointKind::Fixed,
            ("link2", "tip"),
            origin([0.5, 0.0, 0.0], z),
            [1.0, 0.0, 0.0],
            None,
        )
        .build()
}

/// A 3-D tree exercising every feature: joint rpy, skewed and negative axes, rotated inertial
/// frames with products of inertia, a prismatic and a continuous joint, a massive link on a fixed
/// joint mid-chain, a massless link, a link fixed to the base, and a branch.
pub fn spatial_tree() -> Model {
    let full = |m: f64, xyz: [f64; 3], rpy: [f64; 3]| {
        Some(inertial(
            m,
            origin(xyz, rpy),
            [0.31, 0.012, -0.021, 0.27, 0.017, 0.19],
        ))
    };
    Builder::new("spatial", "world")
        .joint(
            "mount",
            JointKind::Fixed,
            ("world", "pedestal"),
            origin([0.0, 0.0, 0.3], [0.0, 0.0, 0.4]),
            [1.0, 0.0, 0.0],
            full(4.0, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]),
        )
        .joint(
            "j1",
            JointKind::Revolute,
            ("pedestal", "l1"),
            origin([0.05, 0.0, 0.2], [0.1, -0.2, 0.3]),
            [0.0, 0.0, 1.0],
            full(3.2, [0.02, 0.01, 0.15], [0.3, 0.1, -0.5]),
        )
        .joint(
            "j2",
            JointKind::Revolute,
            ("l1", "l2"),
            origin([0.0, 0.1, 0.3], [1.2, 0.0, -0.4]),
            [0.3, -1.0, 0.2],
            full(2.5, [0.2, -0.03, 0.04], [-0.7, 0.2, 0.9]),
        )
        .joint(
            "j3",
            JointKind::Prismatic,
            ("l2", "l3"),
            origin([0.4, 0.0, 0.0], [0.0, 0.5, 0.0]),
            [1.0, 0.2, -0.1],
            full(1.4, [0.1, 0.05, -0.02], [0.4, 0.4, 0.4]),
        )
        .joint(
            "weld",
            JointKind::Fixed,
            ("l3", "l3_block"),
            origin([0.1, -0.05, 0.02], [0.3, 0.6, -0.9]),
            [1.0, 0.0, 0.0],
            full(0.9, [0.03, 0.0, 0.05], [1.0, -0.5, 0.2]),
        )
        .joint(
            "j4",
            JointKind::Continuous,
            ("l3_block", "l4"),
            origin([0.0, 0.0, 0.12], [-0.4, 0.0, 0.7]),
            [0.0, 0.0, -1.0],
            None,
        )
        .joint(
            "j5",
            JointKind::Revolute,
            ("l4", "l5"),
            origin([0.08, 0.02, 0.0], [0.0, -1.5, 0.0]),
            [0.0, 1.0, 1.0],
            full(0.6, [0.0, 0.02, 0.06], [0.1, 0.2, 0.3]),
        )
        .joint(
            "tool",
            JointKind::Fixed,
            ("l5", "tool0"),
            origin([0.0, 0.0, 0.1], [0.0, 0.0, 1.0]),
            [1.0, 0.0, 0.0],
            None,
        )
        .joint(
            "j6",
            JointKind::Revolute,
            ("l2", "branch"),
            origin([0.0, -0.2, 0.1], [0.5, 0.5, 0.5]),
            [-1.0, 0.0, 0.0],
            full(0.8, [0.0, -0.1, 0.0], [0.2, -0.3, 0.1]),
        )
        .joint(
            "side",
            JointKind::Fixed,
            ("world", "camera"),
            origin([1.0, 0.0, 0.5], [0.0, 0.3, 0.0]),
            [1.0, 0.0, 0.0],
            full(0.3, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        )
        .build()
}

/// Panics unless |a − b| ≤ tol·max(1, |b|) elementwise; names the first entry that differs.
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(
        a.len(),
        b.len(),
        "{what}: lengths {} and {}",
        a.len(),
        b.len()
    );
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let bound = tol * y.abs().max(1.0);
        assert!(
            (x - y).abs() <= bound,
            "{what}[{i}]: {x} vs {y} (difference {:e}, allowed {bound:e})",
            (x - y).abs()
        );
    }
}

/// [`assert_close`] on matrices, compared entry by entry (column-major).
pub fn assert_close_m(
    what: &str,
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    tol: f64,
) {
    assert_eq!(a.shape(), b.shape(), "{what}: shapes differ");
    assert_close(what, a.as_slice(), b.as_slice(), tol);
}
