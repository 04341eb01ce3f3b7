//! `dynreg inspect ROBOT.urdf`: what the model layer made of a URDF. Prints the tree, the joint
//! order, the bodies after merging fixed joints, the standard-parameter table, every link frame
//! and the warnings. A URDF that does not validate is an error (non-zero exit).

use crate::derive::{base_parameters, derive, derive_model, nominal_op_counts};
use crate::emit::op_counts;
use crate::model::validate::kind_name;
use crate::model::{Model, load_urdf, printable};
use crate::spec::Spec;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The URDF file to read.
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,
    /// A robot spec for this URDF: also print the operation counts of every function generated
    /// from it (λ given at run time).
    #[arg(long, value_name = "robot.toml")]
    pub spec: Option<PathBuf>,
    /// Also show the model on a floating base (the root link on a free-flyer joint), as
    /// `dynreg eval --floating` evaluates it; implied by a spec with `base = "floating"`.
    #[arg(long)]
    pub floating: bool,
}

pub fn run(args: Args) -> Result<ExitCode, String> {
    let model = load_urdf(&args.urdf).map_err(|e| e.to_string())?;
    print!("{}", report(&model));
    if args.floating {
        print!("{}", floating_report(&model)?);
    }
    print!("{}", op_count_report(&args, &model)?);
    Ok(ExitCode::SUCCESS)
}

/// The floating base: sizes, the layout of q and v, and the base body. An error when the model
/// cannot float (its base body has no positive definite inertia).
pub fn floating_report(model: &Model) -> Result<String, String> {
    crate::model::validate::check_floating_base(model).map_err(|e| format!("--floating: {e}"))?;
    let n = model.dofs.len();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "
floating base (free-flyer root, Pinocchio's convention): nq = 7 + {n} = {}, \
         nv = 6 + {n} = {}",
        7 + n,
        6 + n
    );
    let _ = writeln!(
        out,
        "  q = [x y z (base origin in the world); qx qy qz qw (unit quaternion); the {n} joints]"
    );
    let _ = writeln!(
        out,
        "  v = [base linear, base angular velocity (base frame); the {n} joints]; \
         τ = [base force, moment (base frame); joint torques]"
    );
    let members: Vec<std::borrow::Cow<'_, str>> = model
        .links
        .iter()
        .filter(|l| l.body.is_none())
        .map(|l| printable(&l.name))
        .collect();
    let p = model.root_params();
    let _ = writeln!(
        out,
        "  base body (frame {}): links {}",
        printable(model.links.first().map_or("?", |l| l.name.as_str())),
        members.join(", ")
    );
    let _ = writeln!(
        out,
        "    mass {}  com {}",
        p.mass,
        vec3(&(p.first_moment / p.mass).into())
    );
    let cells: Vec<String> = p.to_array().iter().map(|v| format!("{v:>13.6e}")).collect();
    let _ = writeln!(out, "    standard parameters {}", cells.join(" "));
    Ok(out)
}

/// Operation counts: of the nominal all-numeric model (every inertial value a constant, tip at
/// the last link in file order unless a spec names it), and with `--spec` of every generated
/// function.
fn op_count_report(args: &Args, model: &Model) -> Result<String, String> {
    let mut out = String::new();
    let (spec, spec_model) = match &args.spec {
        Some(path) => {
            let (spec, spec_model) = Spec::load(path).map_err(|e| e.to_string())?;
            if !crate::write::is_same_file(&spec.urdf_path, &args.urdf) {
                return Err(format!(
                    "--spec {}: the spec describes {}, not {}; give the URDF it names",
                    path.display(),
                    spec.urdf_path.display(),
                    args.urdf.display()
                ));
            }
            if spec.floating_base {
                if !args.floating {
                    out.push_str(&floating_report(&spec_model)?);
                }
                let derived = derive_model(&spec_model, &spec).map_err(|e| e.to_string())?;
                let _ = writeln!(
                    out,
                    "\noperations of the generated floating-base functions (dynreg::FloatingBase, \
                     nq = {}, nv = {}), λ at run time ({} parameters):",
                    derived.nq(),
                    derived.nv(),
                    derived.p()
                );
                for (id, c) in op_counts(&derived) {
                    let _ = writeln!(
                        out,
                        "  {:<22} {:>6} / {:>6} / {:>5}",
                        crate::emit::function_name(&derived, id),
                        c.mul,
                        c.add,
                        c.neg
                    );
                }
                return Ok(out);
            }
            (spec, spec_model)
        }
        None => {
            let file = args
                .urdf
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            let tip = model
                .links
                .last()
                .map(|l| l.name.clone())
                .unwrap_or_default();
            let text = format!(
                "urdf = {}\ntip = {}\n",
                toml_string(&file),
                toml_string(&tip)
            );
            match Spec::parse(&text, &args.urdf.with_file_name("robot.toml"), model) {
                Ok(spec) => (spec, model.clone()),
                // The model report stands on its own; say why the counts are missing.
                Err(e) => {
                    let _ = writeln!(out, "\noperation counts unavailable: {e}");
                    return Ok(out);
                }
            }
        }
    };
    let n = spec_model.dofs.len();
    let _ = writeln!(
        out,
        "\noperations of the all-numeric model (multiplications / additions / negations):"
    );
    let nominal = nominal_op_counts(&spec_model, &spec).map_err(|e| e.to_string())?;
    for (id, c) in &nominal {
        let _ = writeln!(
            out,
            "  {:<22} {:>6} / {:>6} / {:>5}",
            id.name(),
            c.mul,
            c.add,
            c.neg
        );
    }
    let _ = write!(out, "{}", derivative_op_counts(&spec_model, &spec)?);
    let (fm, fa) = featherstone_rnea(n);
    let _ = writeln!(
        out,
        "  (Featherstone's recursive Newton–Euler for n = {n}: {fm} / {fa})"
    );
    if args.spec.is_some() {
        let derived = derive_model(&spec_model, &spec).map_err(|e| e.to_string())?;
        let _ = writeln!(
            out,
            "\noperations of the generated functions, λ at run time ({} parameters):",
            derived.p()
        );
        for (id, c) in op_counts(&derived) {
            let _ = writeln!(
                out,
                "  {:<22} {:>6} / {:>6} / {:>5}",
                id.name(),
                c.mul,
                c.add,
                c.neg
            );
        }
        out.push_str(&base_parameter_report(&spec_model, &spec)?);
    }
    Ok(out)
}

/// The base parameters of the spec's full λ: rank, each base parameter as its combination, the
/// parameters that never enter, and how clearly the rank and the regroupings are determined.
fn base_parameter_report(model: &Model, spec: &Spec) -> Result<String, String> {
    let mut full = derive(model, spec).map_err(|e| e.to_string())?;
    let bp = base_parameters(&mut full).map_err(|e| e.to_string())?;
    let r = &bp.report;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\nbase parameters: rank B = {} of P = {} (stacked regressor at {} random states)",
        bp.b(),
        bp.p_full(),
        r.samples
    );
    for (i, name) in bp.names.iter().enumerate() {
        let _ = writeln!(out, "  {i:>3}  {name}");
    }
    let names = |list: &[usize]| {
        list.iter()
            .map(|&k| bp.full_names[k].as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let regrouped: Vec<usize> = bp
        .dependent
        .iter()
        .copied()
        .filter(|k| !bp.unidentifiable.contains(k))
        .collect();
    let _ = writeln!(
        out,
        "  regrouped into the base parameters ({}): {}",
        regrouped.len(),
        names(&regrouped)
    );
    let _ = writeln!(
        out,
        "  unidentifiable, never enter ({}; {} structurally zero): {}",
        bp.unidentifiable.len(),
        r.structural_zero_columns,
        names(&bp.unidentifiable)
    );
    let _ = writeln!(
        out,
        "  rank gap: dependent columns within {:.1e} of the base span, base columns at least {:.1e} away (unit columns)",
        r.max_dependent_residual, r.min_base_residual
    );
    let _ = writeln!(
        out,
        "  condition number of the scaled base regressor: {:.3e}",
        r.condition
    );
    let _ = writeln!(
        out,
        "  regroupings: {} fold to zero in the expression graph; all hold to {:.1e} (relative) at {} fresh random states",
        r.structural, r.max_identity_error, r.verification_samples
    );
    for &(k, error) in &r.approximate {
        let _ = writeln!(
            out,
            "  approximate: {} regroups only to {error:.1e} (geometry within a hair of a degenerate one, e.g. 1.5708 for π/2)",
            bp.full_names[k]
        );
    }
    Ok(out)
}

/// The derivative functions' lines of the all-numeric model's table.
fn derivative_op_counts(model: &Model, spec: &Spec) -> Result<String, String> {
    let mut out = String::new();
    let counts =
        crate::derive::derivatives::nominal_op_counts(model, spec).map_err(|e| e.to_string())?;
    for (name, c) in &counts {
        let _ = writeln!(
            out,
            "  {name:<22} {:>6} / {:>6} / {:>5}",
            c.mul, c.add, c.neg
        );
    }
    Ok(out)
}

/// Multiplications and additions of Featherstone's recursive Newton–Euler, 130n − 68 and
/// 101n − 56 (the usual yardstick for inverse dynamics).
pub fn featherstone_rnea(n: usize) -> (i64, i64) {
    let n = i64::try_from(n).unwrap_or(i64::MAX / 200);
    (130 * n - 68, 101 * n - 56)
}

fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for ch in text.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The whole report as text.
pub fn report(model: &Model) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_report(model, &mut out);
    out
}

fn write_report(model: &Model, out: &mut String) -> std::fmt::Result {
    writeln!(
        out,
        "robot `{}` ({})",
        printable(&model.name),
        printable(&model.source)
    )?;
    writeln!(
        out,
        "{} links, {} joints, {} degrees of freedom",
        model.links.len(),
        model.joints.len(),
        model.dofs.len()
    )?;

    writeln!(out, "\ntree:")?;
    // Links are in pre-order, so a parent's depth is known before its children's.
    let mut depth = vec![0usize; model.links.len()];
    for (index, link) in model.links.iter().enumerate() {
        let joint = link.parent_joint.and_then(|j| model.joints.get(j));
        let d = joint.and_then(|j| depth.get(j.parent)).map_or(0, |d| d + 1);
        if let Some(slot) = depth.get_mut(index) {
            *slot = d;
        }
        let indent = "  ".repeat(d.min(40) + 1);
        match joint {
            None => writeln!(out, "{indent}{} (root)", printable(&link.name))?,
            Some(j) => {
                let dof = match (j.dof, j.mimic) {
                    (Some(d), _) => format!(", dof {d}"),
                    (None, Some(m)) => format!(
                        ", mimics {}",
                        printable(model.joints.get(m.joint).map_or("?", |l| l.name.as_str()))
                    ),
                    (None, None) => String::new(),
                };
                writeln!(
                    out,
                    "{indent}{} --[{} {}{dof}]",
                    printable(&link.name),
                    kind_name(j.kind),
                    printable(&j.name)
                )?;
            }
        }
    }

    writeln!(out, "\njoint order ({} DoF):", model.dofs.len())?;
    for (dof, &j) in model.dofs.iter().enumerate() {
        let Some(joint) = model.joints.get(j) else {
            continue;
        };
        let limit = joint.limit.map_or("no limit".to_string(), |l| {
            format!(
                "limit [{}, {}] effort {} velocity {}",
                l.lower, l.upper, l.effort, l.velocity
            )
        });
        writeln!(
            out,
            "  {dof:>3}  {:<20} {:<10} axis {}  damping {} friction {}  {limit}",
            printable(&joint.name),
            kind_name(joint.kind),
            vec3(&joint.axis),
            joint.damping,
            joint.friction
        )?;
    }

    if model.bodies.len() > model.dofs.len() {
        writeln!(
            out,
            "\nmimic coupling ({} bodies on {} DoF; q_joint = multiplier·q_dof + offset):",
            model.bodies.len(),
            model.dofs.len()
        )?;
        for (b, c) in model.coupling.iter().enumerate() {
            let joint = model.bodies.get(b).and_then(|&j| model.joints.get(j));
            let Some(joint) = joint.filter(|j| j.mimic.is_some()) else {
                continue;
            };
            let leader = model
                .dofs
                .get(c.dof)
                .and_then(|&j| model.joints.get(j))
                .map_or("?", |j| j.name.as_str());
            let sign = if c.offset < 0.0 { '-' } else { '+' };
            writeln!(
                out,
                "  {:<20} = {} · {} (dof {}) {sign} {}",
                printable(&joint.name),
                c.multiplier,
                printable(leader),
                c.dof,
                c.offset.abs()
            )?;
        }
    }

    writeln!(
        out,
        "\nbodies (fixed joints merged; inertia about the body origin, in the body frame):"
    )?;
    let params = model.body_params();
    for (dof, p) in params.iter().enumerate() {
        let joint = model.bodies.get(dof).and_then(|&j| model.joints.get(j));
        let joint_name = printable(joint.map_or("?", |j| j.name.as_str()));
        let frame = printable(
            joint
                .and_then(|j| model.links.get(j.child))
                .map_or("?", |l| l.name.as_str()),
        );
        let members: Vec<std::borrow::Cow<'_, str>> = model
            .links
            .iter()
            .filter(|l| l.body == Some(dof))
            .map(|l| printable(&l.name))
            .collect();
        writeln!(
            out,
            "  body {dof} (joint {joint_name}, frame {frame}): links {}",
            members.join(", ")
        )?;
        let com = if p.mass > 0.0 {
            vec3(&(p.first_moment / p.mass).into())
        } else {
            "undefined (massless)".to_string()
        };
        writeln!(out, "    mass {}  com {com}", p.mass)?;
        for r in 0..3 {
            writeln!(
                out,
                "    inertia [{:>13.6e} {:>13.6e} {:>13.6e}]",
                p.inertia[(r, 0)],
                p.inertia[(r, 1)],
                p.inertia[(r, 2)]
            )?;
        }
    }
    let on_base: Vec<&str> = model
        .links
        .iter()
        .filter(|l| l.body.is_none())
        .map(|l| l.name.as_str())
        .collect();
    writeln!(out, "  fixed to the base: {}", on_base.join(", "))?;

    writeln!(
        out,
        "\nstandard parameters (per body, about the body origin, in the body frame):"
    )?;
    let header: Vec<String> = [
        "m", "m·cx", "m·cy", "m·cz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
    ]
    .iter()
    .map(|h| format!("{h:>13}"))
    .collect();
    writeln!(out, "  dof {}", header.join(" "))?;
    for (dof, p) in params.iter().enumerate() {
        let cells: Vec<String> = p.to_array().iter().map(|v| format!("{v:>13.6e}")).collect();
        writeln!(out, "  {dof:>3} {}", cells.join(" "))?;
    }

    writeln!(
        out,
        "\nframes (link pose in its body frame at q = 0: xyz, rpy):"
    )?;
    let poses = model.link_poses_in_body();
    for (index, link) in model.links.iter().enumerate() {
        let body = match link.body {
            Some(d) => format!("body {d}"),
            None => "base".to_string(),
        };
        let pose = poses[index];
        let (roll, pitch, yaw) = pose.rotation.euler_angles();
        let xyz = pose.translation.vector;
        writeln!(
            out,
            "  {:<24} {:<8} xyz {}  rpy {}",
            printable(&link.name),
            body,
            vec3(&[xyz.x, xyz.y, xyz.z]),
            vec3(&[roll, pitch, yaw])
        )?;
    }

    writeln!(out, "\nwarnings: {}", model.warnings.len())?;
    for w in &model.warnings {
        writeln!(out, "  warning: {}", w.message)?;
    }
    Ok(())
}

fn vec3(v: &[f64; 3]) -> String {
    // Round away float noise (e.g. 1e-17 from rotations) so the output reads cleanly.
    let clean = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
    format!(
        "({}, {}, {})",
        fmt_num(clean(v[0])),
        fmt_num(clean(v[1])),
        fmt_num(clean(v[2]))
    )
}

fn fmt_num(x: f64) -> String {
    let s = format!("{x:.6}");
    let trimmed = s.trim_end_matches('0').trim_end_matches('.');
    if trimmed == "-0" {
        "0".to_string()
    } else {
        trimmed.to_string()
    }
}
