//! Generates the benchmark-only models of bench/specs into OUT_DIR.

fn main() {
    let specs = [
        "../specs/planar2_rigid/robot.toml",
        "../specs/panda_rigid/robot.toml",
    ];
    if let Err(error) = dynreg_codegen::Builder::new().specs(specs).generate() {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
