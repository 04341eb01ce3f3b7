//! Every robot shipped in robots/*/robot.urdf parses and validates (warnings allowed).

use dynreg_codegen::model::load_urdf;
use std::path::PathBuf;

fn robot_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path().join("robot.urdf"))
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn every_robot_parses_and_validates() {
    let files = robot_files();
    assert!(!files.is_empty(), "no robots/*/robot.urdf found");
    for file in &files {
        let model = load_urdf(file).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            !model.dofs.is_empty(),
            "{}: no degree of freedom",
            file.display()
        );
        assert_eq!(model.links[0].parent_joint, None);
        for w in &model.warnings {
            println!("{}: warning: {}", file.display(), w.message);
        }
        println!(
            "{}: {} links, {} joints, {} dofs",
            file.display(),
            model.links.len(),
            model.joints.len(),
            model.dofs.len()
        );
    }
}

#[test]
fn awkward_orders_siblings_by_file_and_merges_bracket() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/awkward/robot.urdf");
    let Ok(model) = load_urdf(&path) else {
        panic!("awkward robot must load");
    };
    let order: Vec<&str> = model
        .dofs
        .iter()
        .map(|&j| model.joints[j].name.as_str())
        .collect();
    assert_eq!(
        order,
        [
            "yaw",
            "tilt",
            "slide",
            "elbow",
            "z_joint",
            "wrist_joint",
            "a_joint"
        ]
    );
    let bracket = model.link_index("bracket").unwrap();
    let l3 = model.link_index("l3").unwrap();
    assert_eq!(model.links[bracket].body, model.links[l3].body);
    assert!(
        model.links[model.link_index("l2").unwrap()]
            .inertial
            .is_none()
    );
}
