//! Nothing to build. The script exists so that the `[build-dependencies]` in Cargo.toml
//! take part in feature resolution: they give the host side of this package's build the
//! same features as the build script of `examples/simulate`, so the two share one
//! compiled Symbolica.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
}
