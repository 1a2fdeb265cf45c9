//! Generates Rust code with eomgen at build time: the double pendulum (for the
//! simulation in main.rs) and the planar n-link pendulums n = 5, 10, 20 (for the rhs
//! benchmark). It also writes eomgen's own adaptive simulation of the double pendulum
//! (`eomgen::simulate`), which tests/agree.rs compares with a fixed-step RK4 of the
//! generated `rhs`.
use std::path::{Path, PathBuf};

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let model = Path::new("../models/double_pendulum.json");
    generate(model, &out);
    reference_trajectory(model, &out.join("double_pendulum_traj.csv"));
    println!("cargo:rerun-if-changed={}", model.display());
    for n in [5, 10, 20] {
        let file = out.join(format!("pendulum_{n}.json"));
        std::fs::write(&file, eomgen::generators::planar_pendulum(n)).expect("OUT_DIR is writable");
        generate(&file, &out);
    }
}

fn generate(model: &Path, out: &Path) {
    if let Err(e) = eomgen::generate_rust(model, out) {
        panic!("eomgen: {e}");
    }
}

/// 5 s of the double pendulum from φ1 = 1, φ2 = −0.5 at rest, every 0.05 s, with tight tolerances.
fn reference_trajectory(model: &Path, csv: &Path) {
    let m = eomgen::model::load(model).unwrap_or_else(|e| panic!("eomgen: {e}"));
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("eomgen: {e}"));
    let o = eomgen::simulate::Options {
        t_end: 5.0,
        dt_out: 0.05,
        rtol: 1e-13,
        atol: 1e-13,
        initial: vec![1.0, -0.5, 0.0, 0.0],
        inputs: vec![],
    };
    let traj = eomgen::simulate::run(&d, &o, &mut |_| {}).unwrap_or_else(|e| panic!("eomgen simulate: {e}"));
    std::fs::write(csv, traj.csv()).expect("OUT_DIR is writable");
}
