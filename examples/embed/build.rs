//! Generates the arm's model into OUT_DIR at build time.

fn main() {
    if let Err(error) = dynreg_codegen::Builder::new()
        .spec("arm/robot.toml")
        .generate()
    {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
