//! The build-script entry point: `Builder` writes one file per spec into the output folder,
//! reports every input it read (what it prints as `cargo:rerun-if-changed`), rejects two
//! specs that would write the same module, writes the index of `include_file` and honours `f32`.

use dynreg_codegen::Builder;
use std::path::{Path, PathBuf};

const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots");

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("generate_builder_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

#[test]
fn writes_every_spec_and_names_its_inputs() {
    let out = scratch("out");
    let planar2 = Path::new(ROBOTS).join("planar2/robot.toml");
    let length = Path::new(ROBOTS).join("planar2_length/robot.toml");
    let generated = Builder::new()
        .spec(&planar2)
        .specs([&length])
        .out_dir(&out)
        .quiet()
        .generate()
        .expect("generates");
    let names: Vec<&str> = generated.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["planar2", "planar2_length"]);
    assert_eq!(generated[1].type_name, "Planar2Length");
    assert_eq!((generated[0].dof, generated[0].params), (2, 2));
    let urdf = Path::new(ROBOTS).join("planar2_length/../planar2/robot.urdf");
    assert_eq!(generated[1].inputs, [length.clone(), urdf]);
    for g in &generated {
        let written = std::fs::read_to_string(out.join(format!("{}.rs", g.name))).expect("written");
        assert_eq!(written, g.source);
        assert_eq!(
            written,
            dynreg_codegen::generate_to_string(&g.spec).expect("generates")
        );
        assert!(g.inputs.iter().all(|p| p.is_file()), "{:?}", g.inputs);
    }
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        ["planar2.rs", "planar2_length.rs"],
        "only the models, no temporary files"
    );
}

#[test]
fn two_specs_of_one_module_are_an_error() {
    let out = scratch("twice");
    let planar2 = Path::new(ROBOTS).join("planar2/robot.toml");
    let error = Builder::new()
        .specs([&planar2, &planar2])
        .out_dir(&out)
        .quiet()
        .generate()
        .expect_err("the second spec collides");
    assert!(
        error
            .to_string()
            .contains("a second spec generates module \"planar2\""),
        "{error}"
    );
}

#[test]
fn a_bad_spec_is_an_error_naming_it() {
    let out = scratch("bad");
    let spec = out.join("robot.toml");
    std::fs::write(&spec, "urdf = \"../nowhere.urdf\"\ntip = \"tip\"\n").expect("spec");
    let error = Builder::new()
        .spec(&spec)
        .out_dir(&out)
        .quiet()
        .generate()
        .expect_err("fails");
    assert!(error.to_string().contains("nowhere.urdf"), "{error}");
    assert!(!out.join("bad.rs").exists());
}

#[test]
fn the_include_file_lists_every_model_and_the_macro() {
    let out = scratch("index");
    let planar2 = Path::new(ROBOTS).join("planar2/robot.toml");
    let length = Path::new(ROBOTS).join("planar2_length/robot.toml");
    Builder::new()
        .specs([&planar2, &length])
        .include_file("robots.rs")
        .out_dir(&out)
        .quiet()
        .generate()
        .expect("generates");
    let index = std::fs::read_to_string(out.join("robots.rs")).expect("written");
    for module in ["planar2", "planar2_length"] {
        assert!(
            index.contains(&format!(
                "pub mod {module} {{\n    include!(\"{module}.rs\");\n}}"
            )),
            "{index}"
        );
    }
    assert!(
        index.contains("        $callback!(planar2, Planar2, 2, 2);\n        $callback!(planar2_length, Planar2Length, 2, 2);\n"),
        "{index}"
    );
    assert!(index.contains("macro_rules! for_each_robot"), "{index}");
    let again = scratch("index_again");
    Builder::new()
        .specs([&planar2, &length])
        .include_file("robots.rs")
        .out_dir(&again)
        .quiet()
        .generate()
        .expect("generates");
    assert_eq!(
        std::fs::read_to_string(again.join("robots.rs")).expect("written"),
        index,
        "deterministic"
    );
}

#[test]
fn f32_can_be_switched_off() {
    let planar2 = Path::new(ROBOTS).join("planar2/robot.toml");
    let generate = |f32: bool| {
        let out = scratch(&format!("f32_{f32}"));
        let generated = Builder::new()
            .spec(&planar2)
            .f32(f32)
            .out_dir(&out)
            .quiet()
            .generate()
            .expect("generates");
        generated[0].source.clone()
    };
    let (with, without) = (generate(true), generate(false));
    assert!(with.contains("pub fn inverse_dynamics_f32("));
    assert!(!without.contains("_f32("), "{without}");
    // The f64 part is the same, so the file without the twins is a prefix of the one with them.
    let trait_end = without.rfind("\n}\n").expect("a final item");
    assert_eq!(with[..trait_end], without[..trait_end]);
}
