//! Generates one module per robot folder that holds a `robot.toml`, and the `for_each_robot!`
//! macro that lists them, into OUT_DIR.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let mut specs: Vec<PathBuf> = std::fs::read_dir(".")
        .expect("robots/ is readable")
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.path().join("robot.toml"))
        .filter(|spec| spec.is_file())
        .map(|spec| spec.strip_prefix(".").map(PathBuf::from).unwrap_or(spec))
        .collect();
    // Sorted so the generated index is the same on every file system.
    specs.sort();
    println!("cargo:rerun-if-changed=.");
    let generated = match dynreg_codegen::Builder::new().specs(&specs).generate() {
        Ok(generated) => generated,
        Err(error) => {
            eprintln!("error: {error}");
            std::process::exit(1);
        }
    };
    let mut index = String::new();
    let mut entries = String::new();
    for model in &generated {
        let (name, ty) = (&model.name, &model.type_name);
        writeln!(
            index,
            "#[doc = \"Generated from `robots/{}`: {} joints, {} parameters.\"]\npub mod {name} {{ \
             include!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\")); }}",
            model.spec.display(),
            model.dof,
            model.params,
        )
        .unwrap();
        writeln!(
            entries,
            "        {name}, {ty}, {}, {};",
            model.dof, model.params
        )
        .unwrap();
    }
    write!(
        index,
        "/// Calls `$callback!(module, Type, N, P);` once per generated robot, in name order.\n\
         #[macro_export]\nmacro_rules! for_each_robot {{\n    ($callback:ident) => {{\n{}\n    }};\n}}\n",
        entries
            .lines()
            .map(|line| format!("        $callback!({});", line.trim().trim_end_matches(';')))
            .collect::<Vec<_>>()
            .join("\n")
    )
    .unwrap();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR is set by cargo"));
    dynreg_codegen::builder::write_atomically(&out.join("robots_index.rs"), &index).unwrap_or_else(
        |error| {
            eprintln!("error: {error}");
            std::process::exit(1);
        },
    );
}
