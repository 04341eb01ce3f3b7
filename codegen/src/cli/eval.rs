//! `dynreg eval ROBOT.urdf --points POINTS.json [--gravity GX GY GZ] [--frame LINK] [--floating]`:
//! the numeric dynamics at given states, as JSON on stdout.
//!
//! Input: `{"points": [{"q": [..], "v": [..], "a": [..]}, ..]}`, each of length n in joint order
//! (other keys are ignored, so a Pinocchio fixture can be fed back). Output:
//! `{"joint_names", "gravity", "params", "points": [{"M", "c", "g", "tau", "Y", "fk": {"frame",
//! "p", "R"}, "J"}]}` with matrices as arrays of rows; `c` is Coriolis and centrifugal without
//! gravity, `tau` = M·a + c + g, `J` is 6×n at the frame origin, world-aligned, linear rows first.
//!
//! With `--floating` the root link floats (Pinocchio's free-flyer convention, see
//! [`crate::numeric::floating`]): q has nq = 7 + n entries (base position, base quaternion
//! x, y, z, w, joints), v and a have nv = 6 + n (base linear and angular velocity in the base
//! frame, joints), every result has nv rows, the base first, and `params` the base body's 10
//! first. A base quaternion whose norm is not 1 within 1e-10 is refused, not normalized: the
//! generated functions read its entries as they are. The output adds `"base": "floating"`,
//! `"nq"` and `"nv"`.

use crate::model::{Model, load_urdf};
use crate::numeric::{FloatingRobot, NumericError, Robot};
use nalgebra::{DMatrix, DVector, Isometry3};
use serde_json::{Value, json};
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The URDF file to read.
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,
    /// JSON file with the states: {"points":[{"q":[..],"v":[..],"a":[..]}]}.
    #[arg(long, value_name = "POINTS.json")]
    pub points: PathBuf,
    /// World gravity in m/s² [default: 0 0 -9.81].
    #[arg(long, num_args = 3, value_names = ["GX", "GY", "GZ"], allow_negative_numbers = true)]
    pub gravity: Option<Vec<f64>>,
    /// Link whose pose and Jacobian to report [default: the last link of the first chain].
    #[arg(long, value_name = "LINK")]
    pub frame: Option<String>,
    /// Float the root link on a free-flyer joint: q = [position; quaternion x y z w; joints],
    /// v and a = [base linear; base angular (base frame); joints].
    #[arg(long)]
    pub floating: bool,
}

/// The oracle `eval` runs: on a fixed or on a floating base.
enum Oracle {
    Fixed(Robot),
    Floating(FloatingRobot),
}

/// Calls the method of whichever robot the oracle holds.
macro_rules! either {
    ($self:ident, $r:ident => $e:expr) => {
        match $self {
            Oracle::Fixed($r) => $e,
            Oracle::Floating($r) => $e,
        }
    };
}

impl Oracle {
    fn nq(&self) -> usize {
        match self {
            Oracle::Fixed(r) => r.dof(),
            Oracle::Floating(r) => r.nq(),
        }
    }
    fn nv(&self) -> usize {
        match self {
            Oracle::Fixed(r) => r.dof(),
            Oracle::Floating(r) => r.nv(),
        }
    }
    /// Bodies with parameters (the base included when it floats).
    fn body_count(&self) -> usize {
        either!(self, r => r.body_count())
    }
    fn joint_names(&self) -> &[String] {
        either!(self, r => r.joint_names())
    }
    fn gravity(&self) -> [f64; 3] {
        either!(self, r => r.gravity())
    }
    fn params(&self) -> DVector<f64> {
        either!(self, r => r.params())
    }
    fn link_index(&self, name: &str) -> Result<usize, NumericError> {
        either!(self, r => r.link_index(name))
    }
    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        either!(self, r => r.mass_matrix(q))
    }
    fn coriolis_and_friction(&self, q: &[f64], v: &[f64]) -> DVector<f64> {
        either!(self, r => r.coriolis_and_friction(q, v))
    }
    fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
        either!(self, r => r.gravity_torque(q))
    }
    fn regressor(&self, q: &[f64], v: &[f64], a: &[f64]) -> DMatrix<f64> {
        either!(self, r => r.regressor(q, v, a))
    }
    fn frame_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, NumericError> {
        either!(self, r => r.frame_pose(q, link))
    }
    fn frame_jacobian(&self, q: &[f64], link: &str) -> Result<DMatrix<f64>, NumericError> {
        either!(self, r => r.frame_jacobian(q, link))
    }
    /// What a q of the wrong length should have had.
    fn q_expected(&self) -> String {
        match self {
            Oracle::Fixed(r) => format!("the robot has {} joints", r.dof()),
            Oracle::Floating(r) => format!(
                "a floating robot with {} joints has nq = 7 + {} = {}",
                r.joint_dof(),
                r.joint_dof(),
                r.nq()
            ),
        }
    }
    /// What a v or a of the wrong length should have had.
    fn v_expected(&self) -> String {
        match self {
            Oracle::Fixed(r) => format!("the robot has {} joints", r.dof()),
            Oracle::Floating(r) => format!(
                "a floating robot with {} joints has nv = 6 + {} = {}",
                r.joint_dof(),
                r.joint_dof(),
                r.nv()
            ),
        }
    }
}

/// Largest accepted points file (bytes), enforced while reading.
pub const MAX_POINTS_BYTES: u64 = 16 * 1024 * 1024;
/// Most degrees of freedom `eval` evaluates (its regressor is n × 10n per point).
pub const MAX_EVAL_DOFS: usize = 512;
/// Most numbers one `eval` run may print (M, c, g, τ, Y, J of every point): about 11·n² per point.
pub const MAX_EVAL_OUTPUT_NUMBERS: usize = 1 << 23;

/// A state to evaluate, each vector of length n.
struct Point {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

pub fn run(args: Args) -> Result<ExitCode, String> {
    let model = load_urdf(&args.urdf).map_err(|e| e.to_string())?;
    let gravity = match args.gravity.as_deref() {
        None => [0.0, 0.0, -9.81],
        Some(&[x, y, z]) => [x, y, z],
        Some(other) => return Err(format!("--gravity takes 3 numbers, got {}", other.len())),
    };
    let n = model.dofs.len() + if args.floating { 6 } else { 0 };
    if n > MAX_EVAL_DOFS {
        return Err(format!(
            "{}: {n} degrees of freedom; eval handles at most {MAX_EVAL_DOFS} (its regressor \
             is n × 10n per point)",
            args.urdf.display()
        ));
    }
    let fixed = Robot::new(&model, gravity).map_err(|e| format!("--gravity: {e}"))?;
    let robot = if args.floating {
        Oracle::Floating(
            FloatingRobot::new(&model, gravity).map_err(|e| format!("--floating: {e}"))?,
        )
    } else {
        Oracle::Fixed(fixed)
    };
    let frame = match args.frame {
        Some(name) => {
            robot
                .link_index(&name)
                .map_err(|e| format!("--frame: {e}"))?;
            name
        }
        None => default_frame(&model),
    };
    let shown = args.points.display();
    let text = crate::read::read_to_string_capped(&args.points, MAX_POINTS_BYTES, "points file")
        .map_err(|e| format!("{shown}: {e}"))?;
    let points = parse_points(&text, &robot).map_err(|e| format!("{shown}: {e}"))?;
    let numbers = points
        .len()
        .saturating_mul(output_numbers(n, robot.body_count()));
    if numbers > MAX_EVAL_OUTPUT_NUMBERS {
        return Err(format!(
            "{shown}: {} points of {n} joints would print {numbers} numbers, beyond the limit of \
             {MAX_EVAL_OUTPUT_NUMBERS}; evaluate fewer points at a time",
            points.len()
        ));
    }
    let output = evaluate(&robot, &frame, &points).map_err(|e| format!("{shown}: {e}"))?;
    let rendered = serde_json::to_string_pretty(&output).map_err(|e| e.to_string())?;
    // A closed pipe is an error to report, not a panic.
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{rendered}").map_err(|e| format!("cannot write the output: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

/// Numbers printed per point: M (n²), Y (n × 10 per body), c, g, τ and J (9n), the pose (12).
fn output_numbers(n: usize, bodies: usize) -> usize {
    n * n + 10 * n * bodies + 9 * n + 12
}

/// The last link of the first chain: from the root, follow each link's first child joint.
pub fn default_frame(model: &Model) -> String {
    let mut link = 0;
    // A tree has fewer joints than links, so this bound is never the reason to stop.
    for _ in 0..model.links.len() {
        match model.links[link].child_joints.first() {
            Some(&j) => link = model.joints[j].child,
            None => break,
        }
    }
    model.links[link].name.clone()
}

fn parse_points(text: &str, robot: &Oracle) -> Result<Vec<Point>, String> {
    let doc: Value = serde_json::from_str(text).map_err(|e| format!("invalid JSON: {e}"))?;
    let list = doc
        .get("points")
        .ok_or("missing field `points`")?
        .as_array()
        .ok_or("`points` is not an array")?;
    if list.is_empty() {
        return Err("`points` is empty".to_string());
    }
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let field = |key: &str, n: usize, expected: String| {
                vector(p, key, n, &expected).map_err(|e| format!("points[{i}].{key}: {e}"))
            };
            if !p.is_object() {
                return Err(format!("points[{i}] is not an object"));
            }
            let point = Point {
                q: field("q", robot.nq(), robot.q_expected())?,
                v: field("v", robot.nv(), robot.v_expected())?,
                a: field("a", robot.nv(), robot.v_expected())?,
            };
            if let Oracle::Floating(r) = robot {
                r.check_quaternion(&point.q)
                    .map_err(|e| format!("points[{i}].q: {e}"))?;
            }
            Ok(point)
        })
        .collect()
}

fn vector(point: &Value, key: &str, n: usize, expected: &str) -> Result<Vec<f64>, String> {
    let items = point
        .get(key)
        .ok_or("missing")?
        .as_array()
        .ok_or("not an array of numbers")?;
    if items.len() != n {
        return Err(format!("has {} entries, {expected}", items.len()));
    }
    items
        .iter()
        .enumerate()
        .map(|(k, x)| match x.as_f64() {
            Some(f) if f.is_finite() => Ok(f),
            _ => Err(format!("entry {k} is {x}, not a finite number")),
        })
        .collect()
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn evaluate(robot: &Oracle, frame: &str, points: &[Point]) -> Result<Value, String> {
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let m = robot.mass_matrix(&p.q);
        let c = robot.coriolis_and_friction(&p.q, &p.v);
        let g = robot.gravity_torque(&p.q);
        let tau = &m * nalgebra::DVector::from_column_slice(&p.a) + &c + &g;
        let y = robot.regressor(&p.q, &p.v, &p.a);
        let pose = robot.frame_pose(&p.q, frame).map_err(|e| e.to_string())?;
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let jac = robot
            .frame_jacobian(&p.q, frame)
            .map_err(|e| e.to_string())?;
        let finite = m
            .iter()
            .chain(&c)
            .chain(&g)
            .chain(&tau)
            .chain(&y)
            .chain(&jac);
        if !finite.chain(rot.iter()).all(|x| x.is_finite()) {
            return Err(format!(
                "points[{i}]: the result is not finite (the state or the robot's values are too \
                 large)"
            ));
        }
        out.push(json!({
            "M": rows(&m),
            "c": c.as_slice(),
            "g": g.as_slice(),
            "tau": tau.as_slice(),
            "Y": rows(&y),
            "fk": {
                "frame": frame,
                "p": pose.translation.vector.as_slice(),
                "R": (0..3).map(|r| (0..3).map(|k| rot[(r, k)]).collect::<Vec<f64>>()).collect::<Vec<_>>(),
            },
            "J": rows(&jac),
        }));
    }
    let mut doc = json!({
        "joint_names": robot.joint_names(),
        "gravity": robot.gravity(),
        "params": robot.params().as_slice(),
        "points": out,
    });
    if let Oracle::Floating(_) = robot {
        doc["base"] = json!("floating");
        doc["nq"] = json!(robot.nq());
        doc["nv"] = json!(robot.nv());
    }
    Ok(doc)
}
