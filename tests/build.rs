//! Generates the models that the tests compile from their own inputs (not from robots/): the
//! hostile-names spec, whose generated code must compile and carry every name as a string literal.

fn main() {
    if let Err(error) = dynreg_codegen::Builder::new()
        .spec("specs/hostile/robot.toml")
        .generate()
    {
        eprintln!("error: {error}");
        std::process::exit(1);
    }
}
