//! The UR5 from URDF to Rust (issue 17): the generated module of the imported UR5
//! passes clippy and rustc with `-D warnings` and is a rustfmt fixed point, and the
//! README robot tutorial's program, taken verbatim from README.md, compiles against it
//! and runs: its 1 s gravity drop (RK4 on the generated `rhs`) ends where Pinocchio's
//! (RK4 on `aba`, stored in tests/data/ur5_pinocchio.json by benches/pinocchio_urdf.py)
//! does. Built in a scratch cargo project, nalgebra only, offline.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn project_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("ur5-check")
}

/// Shared with tests/rust_codegen.rs, so nalgebra is built once.
fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("generated-check-target")
}

/// Writes `text` to `path` unless it holds it already (keeps cargo's cache warm).
fn write_if_changed(path: &Path, text: &str) {
    eomgen::write::if_changed(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

/// The Rust block of the README's robot tutorial, step 3, de-indented.
fn readme_program() -> String {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let tutorial = &readme[readme.find("## Tutorial: a robot from URDF").expect("the robot tutorial")..];
    let start = tutorial.find("```rust\n").expect("a Rust block in the robot tutorial") + "```rust\n".len();
    let block = &tutorial[start..];
    let end = block.find("```").unwrap();
    let block = &block[..end];
    let indent = block.len() - block.trim_start_matches(' ').len();
    block.lines().map(|l| format!("{}\n", l.get(indent..).unwrap_or(l.trim_start()))).collect()
}

/// Writes the project (the module as the CLI emits it) once.
fn project() -> &'static PathBuf {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_robot.urdf");
        let imported = eomgen::import::urdf::import_file(&urdf).unwrap_or_else(|e| panic!("{e}"));
        let m = eomgen::model::from_str(&imported.json).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
        let code = eomgen::emit::rust::module(&eomgen::emit::ir::doc(&d), env!("CARGO_PKG_VERSION"));
        let src = project_dir().join("src");
        std::fs::create_dir_all(&src).unwrap();
        write_if_changed(
            &project_dir().join("Cargo.toml"),
            "[package]\nname = \"ur5_check\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nnalgebra = \"0.33\"\n\n[workspace]\n",
        );
        // rustfmt's defaults for the generated code, not this crate's rustfmt.toml above it.
        write_if_changed(&project_dir().join("rustfmt.toml"), "# defaults\n");
        write_if_changed(&src.join("ur5.rs"), &code);
        write_if_changed(
            &src.join("lib.rs"),
            "//! The generated module.\n#![deny(missing_docs)]\n/// The UR5.\npub mod ur5 {\n    include!(\"ur5.rs\");\n}\n",
        );
        write_if_changed(&src.join("main.rs"), &readme_program());
        std::fs::create_dir_all(src.join("bin")).unwrap();
        write_if_changed(&src.join("bin/frames.rs"), FRAMES_PROGRAM);
        project_dir()
    })
}

fn cargo(args: &[&str]) -> std::process::Output {
    let out = Command::new("cargo")
        .args(args)
        .env("CARGO_TARGET_DIR", target_dir())
        .env_remove("RUSTFLAGS")
        .current_dir(project())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cargo {args:?}:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn ur5_module_passes_clippy_and_rustc_with_warnings_denied() {
    cargo(&["clippy", "--offline", "--quiet", "--lib", "--", "-D", "warnings"]);
    cargo(&["rustc", "--offline", "--quiet", "--lib", "--", "-D", "warnings"]);
}

#[test]
fn ur5_module_is_a_rustfmt_fixed_point() {
    let file = project().join("src/ur5.rs");
    let out = Command::new("rustfmt").args(["--edition", "2021", "--check"]).arg(&file).output().unwrap();
    assert!(out.status.success(), "rustfmt --check ur5.rs:\n{}", String::from_utf8_lossy(&out.stdout));
}

/// The README's program: compiles without warnings, runs, and its q after 1 s (printed
/// to 4 decimals) is Pinocchio's to the last printed digit.
#[test]
fn readme_gravity_drop_matches_pinocchio() {
    let out = cargo(&["run", "--offline", "--quiet", "--bin", "ur5_check"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("warning"), "the tutorial's program compiles with warnings:\n{stderr}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let after = &stdout[stdout.find("after 1 s: q =").unwrap_or_else(|| panic!("no `after 1 s` in\n{stdout}"))..];
    let q: Vec<f64> = after
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .filter(|w| w.chars().any(|c| c.is_ascii_digit()))
        .map(|w| w.parse().unwrap())
        .skip(1) // the "1" of "after 1 s"
        .collect();
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_pinocchio.json")).unwrap(),
    )
    .unwrap();
    let drop = &reference["drop"];
    assert_eq!((drop["dt"].as_f64(), drop["steps"].as_u64()), (Some(1e-3), Some(1000)));
    let q_ref: Vec<f64> = drop["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(q.len(), 6, "{stdout}");
    for (i, (a, b)) in q.iter().zip(&q_ref).enumerate() {
        assert!(
            (a - b).abs() <= 0.5e-4 + 1e-9,
            "q[{i}] after 1 s: {a} (README program) against {b} (Pinocchio)\n{stdout}"
        );
    }
    // It moved: the arm falls.
    assert!(q_ref.iter().any(|x| x.abs() > 1.0));
}

/// Prints the generated frame functions of `tool0` and the limits at one state.
const FRAMES_PROGRAM: &str = r#"use nalgebra::SVector;
use ur5_check::ur5;

fn main() {
    let q = SVector::<f64, 6>::from_fn(|i, _| 0.3 * (i as f64 + 1.0).sin());
    let qd = SVector::<f64, 6>::from_fn(|i, _| 0.7 * (i as f64 + 2.0).cos());
    let p = ur5::Params::default();
    let (r, a) = ur5::frame_pose_tool0(0.0, &q, &p);
    let (j, jb) = ur5::frame_jacobian_tool0(0.0, &q, &p);
    let (b, bb) = ur5::frame_bias_tool0(0.0, &q, &qd, &p);
    let all: Vec<f64> = r.iter().chain(a.transpose().iter()).chain(j.transpose().iter()).chain(jb.transpose().iter())
        .chain(b.iter()).chain(bb.iter()).chain(ur5::LOWER_LIMITS.iter()).chain(ur5::VELOCITY_LIMITS.iter()).copied().collect();
    for x in all {
        println!("{x:e}");
    }
}
"#;

/// The generated `frame_pose_tool0`, `frame_jacobian_tool0`, `frame_bias_tool0` and the
/// limit constants against the derivation evaluated in the model's symbols (1e-12).
#[test]
fn generated_frame_functions_and_limits_match_the_derivation() {
    let out = cargo(&["run", "--offline", "--quiet", "--bin", "frames"]);
    let got: Vec<f64> = String::from_utf8(out.stdout).unwrap().lines().filter_map(|l| l.trim().parse().ok()).collect();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_robot.urdf");
    let m = eomgen::model::from_str(&eomgen::import::urdf::import_file(&urdf).unwrap().json).unwrap();
    let d = eomgen::derive(m.clone(), &eomgen::Options::default()).unwrap();
    let mut env = eomgen::eval::Env::defaults(&m);
    for (i, q) in m.coordinates.iter().enumerate() {
        env.set(q, 0.3 * (i as f64 + 1.0).sin());
        env.set(&format!("{q}_dot"), 0.7 * (i as f64 + 2.0).cos());
    }
    for (name, a) in &d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    let f = d.kinematics.frames_of_interest.iter().find(|f| f.name == "tool0").expect("tool0 is a frame of interest");
    let mut expected: Vec<f64> = f.position.iter().map(|a| env.num(a)).collect();
    expected.extend(f.rotation.iter().flatten().map(|a| env.num(a)));
    expected.extend(f.jacobian.iter().flatten().map(|a| env.num(a)));
    expected.extend(f.jacobian_body.iter().flatten().map(|a| env.num(a)));
    expected.extend(f.bias.iter().chain(&f.bias_body).map(|a| env.num(a)));
    let tau = 2.0 * std::f64::consts::PI;
    expected.extend([-tau, -tau, -tau / 2.0, -tau, -tau, -tau]);
    expected.extend([3.15, 3.15, 3.15, 3.2, 3.2, 3.2]);
    assert_eq!(got.len(), expected.len());
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "value {k}: generated {a}, derivation {b}");
    }
}
