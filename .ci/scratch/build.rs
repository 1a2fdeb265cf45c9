//! The build script of the crate docs: the pendulum's Rust module and its LaTeX.
use std::path::{Path, PathBuf};

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let model = Path::new("pendulum.json");
    println!("cargo:rerun-if-changed={}", model.display());
    let g = eomgen::Generator::new(model).form(eomgen::Form::Expanded);
    for result in [g.emit_rust(&out), g.emit_latex(&out)] {
        if let Err(e) = result {
            panic!("eomgen: {e}");
        }
    }
}
