//! The DAG evaluated directly against the numeric oracle, for every robot spec in robots/.

use super::{Derived, FunctionId, Inputs, derive};
use crate::numeric::{JointExtras as OracleExtras, Robot};
use crate::spec::Spec;
use nalgebra::{DMatrix, DVector};
use std::path::PathBuf;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

pub(crate) fn robot_specs() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut specs: Vec<PathBuf> = std::fs::read_dir(&root)
        .expect("robots/ exists")
        .filter_map(|e| e.ok().map(|e| e.path().join("robot.toml")))
        .filter(|p| p.is_file())
        .collect();
    specs.sort();
    // More specs to check, e.g. arms kept outside the repository: a `:`-separated list of
    // robot.toml files (`DYNREG_EXTRA_SPECS=a/robot.toml:b/robot.toml cargo test -p dynreg-codegen`).
    if let Some(extra) = std::env::var_os("DYNREG_EXTRA_SPECS") {
        specs.extend(std::env::split_paths(&extra).filter(|p| !p.as_os_str().is_empty()));
    }
    specs
}

fn close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-9 * scale,
            "{what}[{i}]: generated {x} vs oracle {y} (scale {scale})"
        );
    }
}

fn col_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.as_slice().to_vec()
}

fn matvec(m: &[f64], rows: usize, v: &[f64]) -> Vec<f64> {
    (0..rows)
        .map(|r| v.iter().enumerate().map(|(c, x)| m[c * rows + r] * x).sum())
        .collect()
}

/// A joint origin angle whose sine and cosine are the named symbols.
struct AngleSymbols {
    joint: &'static str,
    /// 0, 1, 2 for roll, pitch, yaw.
    axis: usize,
    sin: &'static str,
    cos: &'static str,
}

fn check_robot(path: &std::path::Path) {
    let (spec, _) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
    if spec.floating_base {
        check_floating_robot(path);
    } else {
        check_robot_with_angles(path, &[]);
    }
}

/// q = [position; unit quaternion (x, y, z, w); joints] at a random orientation.
fn floating_configuration(rng: &mut Rng, n: usize) -> Vec<f64> {
    let axis = nalgebra::Vector3::new(rng.next(), rng.next(), rng.next() + 0.5);
    let r = nalgebra::UnitQuaternion::from_scaled_axis(axis.normalize() * 3.0 * rng.next());
    let c = r.quaternion().coords;
    let mut q = vec![rng.next(), rng.next(), 1.0 + rng.next(), c.x, c.y, c.z, c.w];
    q.extend(rng.vec(n, 2.0));
    q
}

/// A floating-base spec: every function against `FloatingRobot` at the nominal symbols and at
/// three perturbed sets, at random states with random unit quaternions; M symmetric positive
/// definite, τ = M·v̇ + c + g and Y·λ + known = τ (base rows included); the tip's pose and
/// Jacobian against the oracle and J̇·v against a central difference of J·v along the motion.
fn check_floating_robot(path: &std::path::Path) {
    use crate::numeric::FloatingRobot;
    let (spec, model) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
    let derived: Derived = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let n = derived.n();
    let (nq, nv) = (derived.nq(), derived.nv());
    assert_eq!((nq, nv), (7 + n, 6 + n));
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    for trial in 0..4 {
        let symbols: Vec<f64> = if trial == 0 {
            spec.nominal_symbols()
        } else {
            spec.symbols
                .iter()
                .map(|s| s.nominal * (1.0 + 0.2 * rng.next()))
                .collect()
        };
        let lambda = derived
            .eval(
                FunctionId::LambdaFromSymbols,
                &Inputs {
                    symbols: &symbols,
                    ..Default::default()
                },
            )
            .unwrap();
        let (applied, extras) = spec.apply(&model, &symbols).unwrap();
        let oracle_extras: Vec<OracleExtras> = (0..n)
            .map(|i| OracleExtras {
                armature: extras.armature[i],
                viscous: extras.viscous[i],
                coulomb: extras.coulomb[i],
            })
            .collect();
        // Perturbed standard parameters need not be physical, which `FloatingRobot::new` checks
        // of the base: the robot is built at the URDF's values and takes the perturbed ones.
        let mut params = applied.root_params().to_array().to_vec();
        params.extend(Robot::new(&applied, spec.gravity).unwrap().params().iter());
        let robot = FloatingRobot::new(&model, spec.gravity)
            .unwrap()
            .with_params(&params)
            .unwrap()
            .with_extras(&oracle_extras)
            .unwrap();
        let q = floating_configuration(&mut rng, n);
        let v = rng.vec(nv, 1.5);
        let a = rng.vec(nv, 1.0);
        let inputs = Inputs {
            q: &q,
            qd: &v,
            u: &a,
            lambda: &lambda,
            ..Default::default()
        };
        let ev = |id: FunctionId| derived.eval(id, &inputs).unwrap();
        let name = format!("{} (trial {trial})", path.display());
        let tau = robot.inverse_dynamics(&q, &v, &a);
        let generated_tau = ev(FunctionId::InverseDynamics);
        close(
            &generated_tau,
            tau.as_slice(),
            &format!("{name} inverse_dynamics"),
        );
        let mm = ev(FunctionId::MassMatrix);
        close(
            &mm,
            &col_major(&robot.mass_matrix(&q)),
            &format!("{name} mass_matrix"),
        );
        let c = ev(FunctionId::CoriolisAndFriction);
        close(
            &c,
            robot.coriolis_and_friction(&q, &v).as_slice(),
            &format!("{name} coriolis"),
        );
        let g = ev(FunctionId::Gravity);
        close(
            &g,
            robot.gravity_torque(&q).as_slice(),
            &format!("{name} gravity"),
        );
        let m = DMatrix::from_column_slice(nv, nv, &mm);
        assert_eq!(m, m.transpose(), "{name}: M is exactly symmetric");
        assert!(
            m.clone().cholesky().is_some(),
            "{name}: M is positive definite"
        );
        let ma = matvec(&mm, nv, &a);
        let sum: Vec<f64> = (0..nv).map(|i| ma[i] + c[i] + g[i]).collect();
        close(&sum, &generated_tau, &format!("{name} M·v̇ + c + g"));
        let y = ev(FunctionId::Regressor);
        let known = ev(FunctionId::Known);
        let y_l: Vec<f64> = matvec(&y, nv, &lambda)
            .iter()
            .zip(&known)
            .map(|(x, k)| x + k)
            .collect();
        close(&y_l, tau.as_slice(), &format!("{name} regressor·λ + known"));
        if trial != 0 {
            continue;
        }
        let tip_name = &model.links[spec.tip].name;
        let pose = robot.frame_pose(&q, tip_name).unwrap();
        let mut want: Vec<f64> = pose
            .rotation
            .to_rotation_matrix()
            .matrix()
            .as_slice()
            .to_vec();
        want.extend(pose.translation.vector.iter());
        close(&ev(FunctionId::TipPose), &want, &format!("{name} tip_pose"));
        let j = robot.frame_jacobian(&q, tip_name).unwrap();
        close(
            &ev(FunctionId::TipJacobian),
            &col_major(&j),
            &format!("{name} tip_jacobian"),
        );
        // J̇·v: d/dt (J(q(t))·v) along the motion with v constant (v̇ = 0): the base pose moves
        // as pose·exp(t·v_base), the joints as q + t·v.
        let jv_at = |t: f64| {
            let qt = floating_motion(&q, &v, t);
            let jt = derived
                .eval(
                    FunctionId::TipJacobian,
                    &Inputs {
                        q: &qt,
                        ..Default::default()
                    },
                )
                .unwrap();
            matvec(&jt, 6, &v)
        };
        let h = 1e-4;
        let (plus, minus) = (jv_at(h), jv_at(-h));
        let fd: Vec<f64> = (0..6).map(|i| (plus[i] - minus[i]) / (2.0 * h)).collect();
        let jd = ev(FunctionId::TipJacobianDotQd);
        let scale = fd.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for i in 0..6 {
            assert!(
                (jd[i] - fd[i]).abs() <= 1e-6 * scale,
                "{name} tip_jacobian_dot_v[{i}]: generated {} vs central difference {}",
                jd[i],
                fd[i]
            );
        }
    }
}

/// The configuration at time t along the motion with constant v: the base pose composed with
/// the exponential of the body twist t·(v_linear, ω) (closed form), the joints moved by t·v.
fn floating_motion(q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
    let r0 = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    let (lin, omega) = (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    );
    let w = omega.norm();
    let k = omega.cross_matrix();
    let th = w * t;
    // ∫₀ᵗ exp(s[ω]×) ds.
    let integral = Matrix3::identity() * t
        + k * ((1.0 - th.cos()) / (w * w))
        + k * k * ((th - th.sin()) / (w * w * w));
    let p = Vector3::new(q[0], q[1], q[2]) + r0 * (integral * lin);
    let r = r0 * UnitQuaternion::from_scaled_axis(omega * t);
    let c = r.quaternion().coords;
    let mut out = vec![p.x, p.y, p.z, c.x, c.y, c.z, c.w];
    out.extend(q[7..].iter().zip(&v[6..]).map(|(qi, vi)| qi + t * vi));
    out
}

/// Checks every generated function against the oracle at the nominal symbols and at three
/// perturbed sets. A (sin, cos) pair of `angles` is perturbed as an angle, so that it stays on
/// the unit circle, and the oracle gets that angle written into the URDF joint's origin.
fn check_robot_with_angles(path: &std::path::Path, angles: &[AngleSymbols]) {
    let (spec, model) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
    let derived: Derived = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let n = derived.n();
    let p = derived.p();
    let symbol_index = |name: &str| {
        spec.symbols
            .iter()
            .position(|s| s.name == name)
            .unwrap_or_else(|| panic!("{}: no symbol {name:?}", path.display()))
    };
    let joint_index = |name: &str| {
        model
            .joints
            .iter()
            .position(|j| j.name == name)
            .unwrap_or_else(|| panic!("{}: no joint {name:?}", path.display()))
    };
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for trial in 0..4 {
        let mut symbols: Vec<f64> = if trial == 0 {
            spec.nominal_symbols()
        } else {
            spec.symbols
                .iter()
                .map(|s| s.nominal * (1.0 + 0.2 * rng.next()))
                .collect()
        };
        // The URDF's angle, moved by up to 0.6 rad off nominal.
        let angle_values: Vec<f64> = angles
            .iter()
            .map(|a| {
                let nominal = model.joints[joint_index(a.joint)].origin.rpy[a.axis];
                let theta = if trial == 0 {
                    nominal
                } else {
                    nominal + 0.6 * rng.next()
                };
                let (si, ci) = (symbol_index(a.sin), symbol_index(a.cos));
                if trial == 0 {
                    assert!(
                        (symbols[si] - theta.sin()).abs() < 1e-12
                            && (symbols[ci] - theta.cos()).abs() < 1e-12,
                        "{}: nominal {} and {} are not the URDF angle",
                        path.display(),
                        a.sin,
                        a.cos
                    );
                }
                (symbols[si], symbols[ci]) = theta.sin_cos();
                theta
            })
            .collect();
        let lambda = derived
            .eval(
                FunctionId::LambdaFromSymbols,
                &Inputs {
                    symbols: &symbols,
                    ..Default::default()
                },
            )
            .unwrap();
        let (mut applied, extras) = spec.apply(&model, &symbols).unwrap();
        for (a, &theta) in angles.iter().zip(&angle_values) {
            let rpy = &mut applied.joints[joint_index(a.joint)].origin.rpy[a.axis];
            assert!(
                (*rpy - theta).abs() < 1e-12,
                "apply: {} {rpy} vs {theta}",
                a.joint
            );
            *rpy = theta;
        }
        let base_rot = {
            let r0 = Robot::new(&applied, [0.0; 3]).unwrap();
            r0.frame_pose(&vec![0.0; n], &model.links[spec.base].name)
                .unwrap()
        };
        let g_root = base_rot.rotation * nalgebra::Vector3::from(spec.gravity);
        let oracle_extras: Vec<OracleExtras> = (0..n)
            .map(|i| OracleExtras {
                armature: extras.armature[i],
                viscous: extras.viscous[i],
                coulomb: extras.coulomb[i],
            })
            .collect();
        let robot = Robot::new(&applied, g_root.into())
            .unwrap()
            .with_extras(&oracle_extras)
            .unwrap();
        let q = rng.vec(n, 2.0);
        let qd = rng.vec(n, 1.5);
        let u = rng.vec(n, 1.0);
        let qd_r = rng.vec(n, 1.0);
        let qdd_r = rng.vec(n, 1.0);
        let inputs = Inputs {
            q: &q,
            qd: &qd,
            u: &u,
            qd_r: &qd_r,
            qdd_r: &qdd_r,
            lambda: &lambda,
            symbols: &symbols,
        };
        let ev = |id: FunctionId| derived.eval(id, &inputs).unwrap();
        let name = format!("{} (trial {trial})", path.display());
        let tau = robot.inverse_dynamics(&q, &qd, &u);
        close(
            &ev(FunctionId::InverseDynamics),
            tau.as_slice(),
            &format!("{name} inverse_dynamics"),
        );
        let d = robot.mass_matrix(&q);
        close(
            &ev(FunctionId::MassMatrix),
            &col_major(&d),
            &format!("{name} mass_matrix"),
        );
        close(
            &ev(FunctionId::CoriolisAndFriction),
            robot.coriolis_and_friction(&q, &qd).as_slice(),
            &format!("{name} coriolis"),
        );
        close(
            &ev(FunctionId::Gravity),
            robot.gravity_torque(&q).as_slice(),
            &format!("{name} gravity"),
        );
        let y = ev(FunctionId::Regressor);
        let known = ev(FunctionId::Known);
        let y_l: Vec<f64> = matvec(&y, n, &lambda)
            .iter()
            .zip(&known)
            .map(|(a, b)| a + b)
            .collect();
        close(&y_l, tau.as_slice(), &format!("{name} regressor·λ + known"));
        // The parts.
        let parts: Vec<f64> = [
            FunctionId::RegressorMassTimes,
            FunctionId::RegressorCoriolisAndFriction,
            FunctionId::RegressorGravity,
        ]
        .into_iter()
        .map(ev)
        .fold(vec![0.0; n * p], |acc, m| {
            acc.iter().zip(&m).map(|(a, b)| a + b).collect()
        });
        close(&parts, &y, &format!("{name} parts sum to the regressor"));
        // Christoffel: C q̇ = Coriolis part; Slotine–Li identity.
        let cm = ev(FunctionId::CoriolisMatrix);
        let friction = ev(FunctionId::Friction);
        let cqd: Vec<f64> = matvec(&cm, n, &qd)
            .iter()
            .zip(&friction)
            .map(|(a, b)| a + b)
            .collect();
        close(
            &cqd,
            robot.coriolis_and_friction(&q, &qd).as_slice(),
            &format!("{name} coriolis_matrix·q̇ + friction"),
        );
        let ysl = ev(FunctionId::RegressorSlotineLi);
        let ksl = ev(FunctionId::KnownSlotineLi);
        let lhs: Vec<f64> = matvec(&ysl, n, &lambda)
            .iter()
            .zip(&ksl)
            .map(|(a, b)| a + b)
            .collect();
        let dq = d.clone() * DVector::from_column_slice(&qdd_r);
        let cq = matvec(&cm, n, &qd_r);
        let g = robot.gravity_torque(&q);
        // The friction of the Slotine–Li functions is at the reference velocity.
        let friction_r = robot.friction(&qd_r);
        let rhs: Vec<f64> = (0..n)
            .map(|i| dq[i] + cq[i] + friction_r[i] + g[i])
            .collect();
        close(&lhs, &rhs, &format!("{name} Slotine–Li"));
        // Kinematics at nominal geometry (trial 0 only: the oracle model then has nominal geometry).
        if trial == 0 {
            let tip_name = &model.links[spec.tip].name;
            let pose = base_rot.inverse() * robot.frame_pose(&q, tip_name).unwrap();
            let r = pose.rotation.to_rotation_matrix();
            let mut want: Vec<f64> = r.matrix().as_slice().to_vec();
            want.extend(pose.translation.vector.iter());
            close(&ev(FunctionId::TipPose), &want, &format!("{name} tip_pose"));
            let j = robot.frame_jacobian(&q, tip_name).unwrap();
            let rb = base_rot.rotation.to_rotation_matrix().matrix().transpose();
            let mut jb = j.clone();
            for c in 0..n {
                let lin = rb * j.fixed_view::<3, 1>(0, c);
                let ang = rb * j.fixed_view::<3, 1>(3, c);
                jb.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
                jb.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
            }
            close(
                &ev(FunctionId::TipJacobian),
                &col_major(&jb),
                &format!("{name} tip_jacobian"),
            );
            let acc = robot
                .frame_acceleration(&q, &qd, &vec![0.0; n], tip_name)
                .unwrap();
            let lin = rb * acc.fixed_rows::<3>(0);
            let ang = rb * acc.fixed_rows::<3>(3);
            let want: Vec<f64> = lin.iter().chain(ang.iter()).copied().collect();
            close(
                &ev(FunctionId::TipJacobianDotQd),
                &want,
                &format!("{name} tip_jacobian_dot_qd"),
            );
        }
    }
}

#[test]
fn every_robot_spec_matches_the_oracle() {
    let specs = match std::env::var("DYNREG_SPEC") {
        Ok(one) => vec![PathBuf::from(one)],
        Err(_) => robot_specs(),
    };
    assert!(!specs.is_empty());
    for path in &specs {
        check_robot(path);
    }
}

fn tilted_spec() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/tilted/robot.toml")
}

/// Joint origin angles declared through their sine and cosine (docs/robot-toml.md): the elbow's pitch,
/// below a tilted fixed joint, and the yaw of a joint whose roll is a quarter turn.
#[test]
fn uncertain_joint_origin_angles_match_the_oracle() {
    check_robot_with_angles(
        &tilted_spec(),
        &[
            AngleSymbols {
                joint: "elbow",
                axis: 1,
                sin: "s_p",
                cos: "c_p",
            },
            AngleSymbols {
                joint: "tilt",
                axis: 2,
                sin: "s_y",
                cos: "c_y",
            },
        ],
    );
    // The first joint's rotation relative to a base frame behind a tilted fixed joint.
    check_robot_with_angles(
        &tilted_spec().with_file_name("mounted.toml"),
        &[
            AngleSymbols {
                joint: "j1",
                axis: 1,
                sin: "s1",
                cos: "c1",
            },
            AngleSymbols {
                joint: "j2",
                axis: 1,
                sin: "s2",
                cos: "c2",
            },
        ],
    );
    // The angles reach the dynamics through λ, not only through nominal constants.
    let (spec, model) = Spec::load(&tilted_spec()).unwrap_or_else(|e| panic!("{e}"));
    let derived = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    assert!(!derived.direct);
    for name in ["s_p", "c_p", "s_y", "c_y"] {
        assert!(
            derived.param_names.iter().any(|p| p.contains(name)),
            "{name} is in no entry of λ"
        );
    }
}

fn spec_named(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{name}/robot.toml"))
}

fn at_nominal(path: &std::path::Path) -> (Derived, Vec<f64>) {
    let (spec, model) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
    let derived = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let symbols = spec.nominal_symbols();
    let lambda = derived
        .eval(
            FunctionId::LambdaFromSymbols,
            &Inputs {
                symbols: &symbols,
                ..Default::default()
            },
        )
        .unwrap();
    (derived, lambda)
}

/// The Christoffel C is the one matrix with Ḋ = C + Cᵀ and C(q, x)y = C(q, y)x; Ḋ here is the
/// exact derivative of the generated D along x (symbolic differentiation of its DAG).
#[test]
fn coriolis_matrix_is_the_christoffel_one() {
    let named = ["planar2", "planar2_length", "ur5", "panda", "awkward"].map(spec_named);
    for path in named.iter().chain([&tilted_spec()]) {
        let name = path.display();
        let (mut derived, lambda) = at_nominal(path);
        let n = derived.n();
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        let q = rng.vec(n, 2.0);
        let x = rng.vec(n, 1.5);
        let y = rng.vec(n, 1.5);
        let c_at = |derived: &Derived, v: &[f64]| {
            derived
                .eval(
                    FunctionId::CoriolisMatrix,
                    &Inputs {
                        q: &q,
                        qd: v,
                        lambda: &lambda,
                        ..Default::default()
                    },
                )
                .unwrap()
        };
        let cx = c_at(&derived, &x);
        let cy = c_at(&derived, &y);
        close(
            &matvec(&cx, n, &y),
            &matvec(&cy, n, &x),
            &format!("{name}: C(q, x)y = C(q, y)x"),
        );
        let d_nodes = derived
            .function(FunctionId::MassMatrix)
            .unwrap()
            .outputs
            .clone();
        let mut d_dot = vec![0.0; n * n];
        for (k, x_k) in x.iter().enumerate() {
            let mut memo = std::collections::HashMap::new();
            let dof = u16::try_from(k).unwrap();
            let partial: Vec<_> = d_nodes
                .iter()
                .map(|&node| derived.graph.diff(node, dof, &mut memo))
                .collect();
            let values = derived.graph.eval(&partial, &|v| match v {
                crate::expr::Var::Sin(i) => q[usize::from(i)].sin(),
                crate::expr::Var::Cos(i) => q[usize::from(i)].cos(),
                crate::expr::Var::Q(i) => q[usize::from(i)],
                crate::expr::Var::Lambda(i) => lambda[usize::from(i)],
                _ => 0.0,
            });
            for (acc, v) in d_dot.iter_mut().zip(values) {
                *acc += v * x_k;
            }
        }
        let c_plus_ct: Vec<f64> = (0..n * n)
            .map(|idx| {
                let (col, row) = (idx / n, idx % n);
                cx[col * n + row] + cx[row * n + col]
            })
            .collect();
        close(&c_plus_ct, &d_dot, &format!("{name}: C + Cᵀ = Ḋ"));
    }
}

/// The f32 variant evaluates the same DAG in single precision; its normwise relative error
/// against f64 (measured about 1e-6) stays within ~170 f32 epsilons on planar2 and the 6- and
/// 7-DoF arms.
#[test]
fn single_precision_stays_close_to_double() {
    const BOUND: f64 = 2e-5;
    for name in ["planar2", "ur5", "panda"] {
        let (derived, lambda) = at_nominal(&spec_named(name));
        let n = derived.n();
        let mut rng = Rng(0xD1B5_4A32_D192_ED03);
        for _ in 0..8 {
            let q = rng.vec(n, 3.0);
            let qd = rng.vec(n, 1.5);
            let u = rng.vec(n, 1.0);
            let inputs = Inputs {
                q: &q,
                qd: &qd,
                u: &u,
                qd_r: &qd,
                qdd_r: &u,
                lambda: &lambda,
                ..Default::default()
            };
            for function in [
                FunctionId::InverseDynamics,
                FunctionId::MassMatrix,
                FunctionId::CoriolisAndFriction,
                FunctionId::CoriolisMatrix,
                FunctionId::Gravity,
                FunctionId::Regressor,
                FunctionId::RegressorSlotineLi,
                FunctionId::TipPose,
                FunctionId::TipJacobian,
            ] {
                let double = derived.eval(function, &inputs).unwrap();
                let single = derived.eval_f32(function, &inputs).unwrap();
                let scale = double.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let error = double
                    .iter()
                    .zip(&single)
                    .fold(0.0f64, |m, (d, s)| m.max((d - f64::from(*s)).abs()));
                assert!(
                    error <= BOUND * scale.max(1e-12),
                    "{name} {function:?}: f32 error {error:e} against scale {scale:e}"
                );
            }
        }
    }
}
