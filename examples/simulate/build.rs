//! Generates Rust code with eomgen at build time: the double pendulum (for the
//! simulation in main.rs) and the planar n-link pendulums n = 5, 10, 20 (for the rhs
//! benchmark).
use std::path::{Path, PathBuf};

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let model = Path::new("../models/double_pendulum.json");
    generate(model, &out);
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
