//! The C program examples/c/planar2_loop.c and the C++ ros2_control-shaped controller
//! examples/c/adaptive_controller.hpp (hosted by controller_host.cpp) compile with
//! `-Wall -Wextra -Werror -pedantic` against capi/include/, link against the static library
//! libdynreg_capi.a, and run a 1 kHz loop on planar2 with each law; every torque they print
//! equals, bit for bit, the Rust API's on the same measurements and references (the same
//! machine code computes both, and no floating-point operation depends on the caller), and so
//! do the final λ̂ and, from the C++ host, a UR5 gravity torque.
//!
//! The system compiler is used (`CC`, `CXX`, default `cc`, `c++`).

use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::{
    Controller, Gains, Manipulator, Matrix, Nam, NamConfig, SampledController, SlotineLi,
    SlotineLiConfig, Vector,
};
use dynreg_robots::planar2::Planar2;
use std::path::{Path, PathBuf};
use std::process::Command;
use tempfile::TempDir;

const STEPS: usize = 3000;
const PERIOD: f64 = 1e-3;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("the repository root exists")
}

/// The libdynreg_capi.a this test was built with. `cargo test` leaves it in `deps/` under the
/// same hash as the rlib the test links (only `cargo build` copies it to the profile folder):
/// the newest one written before this test binary was linked.
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let linked = std::fs::metadata(&exe)
        .and_then(|m| m.modified())
        .expect("the test binary's time");
    let deps = exe.parent().expect("target/PROFILE/deps");
    let newest = std::fs::read_dir(deps)
        .expect("deps/ is readable")
        .filter_map(|e| {
            let e = e.ok()?;
            let name = e.file_name().into_string().ok()?;
            let built = e.metadata().and_then(|m| m.modified()).ok()?;
            (name.starts_with("libdynreg_capi-") && name.ends_with(".a") && built <= linked)
                .then(|| (built, e.path()))
        })
        .max();
    newest
        .map(|(_, path)| path)
        .unwrap_or_else(|| panic!("no libdynreg_capi-*.a in {}", deps.display()))
}

/// Compiles and links one example into a temporary folder (removed when the returned guard
/// drops, pass or fail); returns the folder and the executable.
fn build(source: &str, compiler_var: &str, default: &str, std: &str) -> (TempDir, PathBuf) {
    let compiler = std::env::var(compiler_var).unwrap_or_else(|_| default.to_string());
    let out_dir = tempfile::tempdir().expect("a temporary folder");
    let exe = out_dir
        .path()
        .join(Path::new(source).file_stem().expect("a file name"));
    let root = repo();
    let output = Command::new(&compiler)
        .arg(format!("-std={std}"))
        .args(["-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"])
        .arg("-I")
        .arg(root.join("capi/include"))
        .arg(root.join("examples/c").join(source))
        .arg(static_library())
        // What a Rust static library needs from the system on Linux (as
        // `rustc --print native-static-libs` lists them).
        .args(["-lpthread", "-ldl", "-lm"])
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        output.status.success(),
        "{compiler} {source} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    (out_dir, exe)
}

/// One printed step.
struct Step {
    t: f64,
    q: Vector<2>,
    qd: Vector<2>,
    reference: JointSample<2>,
    tau: [u64; 2],
    flags: u32,
}

struct Run {
    steps: Vec<Step>,
    lambda_hat: Vec<u64>,
    ur5_gravity: Option<Vec<u64>>,
}

fn run(exe: &Path, law: &str) -> Run {
    let output = Command::new(exe)
        .args([law, &STEPS.to_string()])
        .output()
        .expect("the example runs");
    assert!(
        output.status.success(),
        "{} {law}: {}",
        exe.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8(output.stdout).expect("ASCII output");
    let hex = |s: &str| u64::from_str_radix(s, 16).expect("16 hex digits");
    let mut run = Run {
        steps: Vec::new(),
        lambda_hat: Vec::new(),
        ur5_gravity: None,
    };
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("step") => {
                let w: Vec<&str> = words.collect();
                assert_eq!(w.len(), 14, "{line}");
                let x: Vec<f64> = w[..13].iter().map(|s| f64::from_bits(hex(s))).collect();
                let v = |i: usize| Vector::<2>::new(x[i], x[i + 1]);
                run.steps.push(Step {
                    t: x[0],
                    q: v(1),
                    qd: v(3),
                    reference: JointSample {
                        q: v(5),
                        qd: v(7),
                        qdd: v(9),
                    },
                    tau: [hex(w[11]), hex(w[12])],
                    flags: w[13].parse().expect("flags"),
                });
            }
            Some("lambda_hat") => run.lambda_hat = words.map(hex).collect(),
            Some("ur5_gravity") => run.ur5_gravity = Some(words.map(hex).collect()),
            _ => {}
        }
    }
    assert_eq!(run.steps.len(), STEPS);
    run
}

fn nominal() -> Vector<2> {
    Vector::from(<Planar2 as Manipulator<2, 2>>::NOMINAL)
}

/// The configuration the examples use, through the Rust API, following the recorded reference.
fn rust_controller(
    law: &str,
    recorded: Vec<(f64, JointSample<2>)>,
) -> Box<dyn SampledController<2, 2>> {
    let reference = JointTrajectory(move |t: f64| {
        recorded
            .iter()
            .find(|(at, _)| *at == t)
            .map(|(_, s)| *s)
            .expect("a recorded sample at every step time")
    });
    match law {
        "nam" => {
            let gains = Gains::new(Matrix::identity() * -100.0, Matrix::identity() * -20.0)
                .expect("Hurwitz");
            let nam = Nam::new(Planar2, NamConfig::new(gains, 50.0, nominal())).expect("valid");
            Box::new(
                Controller::new(nam, reference)
                    .sampled(PERIOD)
                    .expect("stable"),
            )
        }
        _ => {
            let mut config = SlotineLiConfig::new(5.0, 1.0, 1.0, nominal());
            config.kd = Matrix::from_diagonal(&Vector::<2>::new(100.0, 20.0));
            config.gamma = Vector::<2>::new(1.0, 10.0);
            let law = SlotineLi::new(Planar2, config).expect("valid");
            Box::new(
                Controller::new(law, reference)
                    .sampled(PERIOD)
                    .expect("stable"),
            )
        }
    }
}

/// The bits of a step's flags, as the C API sets them (checked against `status::flags`'s own
/// test in tests/controllers.rs).
fn flags(status: &dynreg::Status) -> u32 {
    dynreg_capi::status::flags(status)
}

fn assert_matches_rust(name: &str, law: &str, run: &Run) {
    let recorded = run.steps.iter().map(|s| (s.t, s.reference)).collect();
    let mut rust = rust_controller(law, recorded);
    for (k, step) in run.steps.iter().enumerate() {
        assert_eq!(step.t, k as f64 * PERIOD, "{name} {law}: step {k}'s time");
        let out = rust.step(step.t, &step.q, &step.qd);
        let tau = [out.torque[0].to_bits(), out.torque[1].to_bits()];
        assert_eq!(
            tau, step.tau,
            "{name} {law}: the torque of step {k} differs from the Rust API's ({:?})",
            out.torque
        );
        assert_eq!(
            step.flags,
            flags(&out.status),
            "{name} {law}: flags of step {k}"
        );
    }
    let estimate: Vec<u64> = rust.estimate().iter().map(|x| x.to_bits()).collect();
    assert_eq!(
        run.lambda_hat, estimate,
        "{name} {law}: the final lambda_hat"
    );
    // The loop is closed and tracks (the initial error is 0.1 rad; the reference swings 0.5 and
    // 0.8 rad): a wrong torque layout or joint order would not.
    let worst = run.steps[STEPS / 2..]
        .iter()
        .map(|s| (s.q - s.reference.q).amax())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.03,
        "{name} {law}: tracking error {worst:e} rad over the second half"
    );
}

#[test]
fn the_c_loop_computes_the_torques_of_the_rust_api() {
    let (_scratch, exe) = build("planar2_loop.c", "CC", "cc", "c11");
    for law in ["nam", "slotine_li"] {
        assert_matches_rust("planar2_loop.c", law, &run(&exe, law));
    }
}

#[test]
fn the_cpp_controller_computes_the_torques_of_the_rust_api() {
    let (_scratch, exe) = build("controller_host.cpp", "CXX", "c++", "c++17");
    for law in ["nam", "slotine_li"] {
        let run = run(&exe, law);
        assert_matches_rust("controller_host.cpp", law, &run);
        let q = Vector::<6>::from([0.1, -0.5, 0.7, 0.2, -0.3, 0.4]);
        let lambda = Vector::from(<dynreg_robots::ur5::Ur5 as Manipulator<6, 8>>::NOMINAL);
        let g = dynreg_robots::ur5::Ur5.gravity(&q, &lambda);
        let bits: Vec<u64> = g.iter().map(|x| x.to_bits()).collect();
        assert_eq!(
            run.ur5_gravity,
            Some(bits),
            "the UR5 gravity torque from C++"
        );
    }
}

/// The header of the hostile-names spec (quotes, comment terminators, newlines, non-ASCII in its
/// URDF names) compiles warning-free, and C reads every name as the same bytes Rust holds.
#[test]
fn hostile_names_reach_c_as_the_same_bytes() {
    let spec = repo().join("tests/specs/hostile/robot.toml");
    let scratch = tempfile::tempdir().expect("a temporary folder");
    let out_dir = scratch.path();
    dynreg_codegen::Builder::new()
        .spec(&spec)
        .c_abi(true)
        .f32(false)
        .out_dir(out_dir)
        .quiet()
        .generate()
        .unwrap_or_else(|e| panic!("{e}"));
    let program = out_dir.join("names.c");
    std::fs::write(
        &program,
        "#include <stdio.h>\n#include <string.h>\n#include \"hostile.h\"\n\
         static void put(const char *s) { fwrite(s, 1, strlen(s) + 1, stdout); }\n\
         int main(void) {\n\
             for (int i = 0; i < HOSTILE_DOF; ++i) put(HOSTILE_JOINT_NAMES[i]);\n\
             for (int i = 0; i < HOSTILE_NUM_PARAMS; ++i) put(HOSTILE_PARAM_NAMES[i]);\n\
             return 0;\n}\n",
    )
    .expect("written");
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let exe = out_dir.join("names");
    let output = Command::new(&compiler)
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg("-I")
        .arg(out_dir)
        .arg(&program)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(
        output.status.success(),
        "{compiler}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed = Command::new(&exe).output().expect("runs").stdout;
    let (parsed, model) = dynreg_codegen::Spec::load(&spec).unwrap_or_else(|e| panic!("{e}"));
    let derived = dynreg_codegen::derive_model(&model, &parsed).unwrap_or_else(|e| panic!("{e}"));
    let mut expected = Vec::new();
    let joints = model.dofs.iter().map(|&j| model.joints[j].name.as_str());
    for name in joints.chain(derived.param_names().iter().map(String::as_str)) {
        expected.extend_from_slice(name.as_bytes());
        expected.push(0);
    }
    assert_eq!(
        String::from_utf8_lossy(&printed),
        String::from_utf8_lossy(&expected)
    );
}
