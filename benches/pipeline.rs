//! Benchmarks of the pipeline stages on the planar n-link pendulum
//! (`eomgen::generators::planar_pendulum`): derive (kinematics, energies, Lagrange),
//! linearize (with the numeric analysis), and emit (JSON, Rust, LaTeX).
//!
//! `cargo bench --bench pipeline`; BENCHMARKS.md has the table. Divan runs every
//! sample on the main thread, as Symbolica's restricted instance requires.

use divan::Bencher;
use eomgen::{emit, energy, kinematics, lagrange, linearize, model, state_space};

const N: &[usize] = &[2, 5, 10, 20, 40, 60];

fn main() {
    divan::main();
}

fn pendulum(n: usize) -> model::Model {
    model::from_str(&eomgen::generators::planar_pendulum(n)).unwrap()
}

#[divan::bench(args = N, sample_count = 3, sample_size = 1)]
fn derive(b: Bencher, n: usize) {
    let m = pendulum(n);
    b.bench(|| {
        let k = kinematics::derive(&m);
        let e = energy::derive(&m, &k);
        lagrange::derive(&m, &k, &e)
    });
}

#[divan::bench(args = N, sample_count = 3, sample_size = 1)]
fn linearize(b: Bencher, n: usize) {
    let m = pendulum(n);
    let k = kinematics::derive(&m);
    let e = energy::derive(&m, &k);
    let eom = lagrange::derive(&m, &k, &e);
    let lin = m.linearize.clone().unwrap();
    b.bench(|| {
        let l = linearize::derive(&m, &k, &eom, &lin);
        state_space::derive(&m, &l, None)
    });
}

fn derivation(n: usize) -> eomgen::Derivation {
    eomgen::derive(pendulum(n), &eomgen::Options::default()).unwrap()
}

#[divan::bench(args = N, sample_count = 3, sample_size = 1)]
fn emit_json(b: Bencher, n: usize) {
    let d = derivation(n);
    b.bench(|| emit::json::to_string(&d));
}

#[divan::bench(args = N, sample_count = 3, sample_size = 1)]
fn emit_rust(b: Bencher, n: usize) {
    let d = derivation(n);
    b.bench(|| emit::rust::module(&emit::ir::doc(&d), "bench"));
}

#[divan::bench(args = N, sample_count = 3, sample_size = 1)]
fn emit_latex(b: Bencher, n: usize) {
    let d = derivation(n);
    b.bench(|| emit::latex::latex(&emit::ir::doc(&d), &emit::latex::LatexOptions::default()));
}

#[divan::bench(args = N, sample_count = 1, sample_size = 1)]
fn whole_pipeline_to_rust(b: Bencher, n: usize) {
    let text = eomgen::generators::planar_pendulum(n);
    b.bench(|| {
        let d = eomgen::derive(model::from_str(&text).unwrap(), &eomgen::Options::default()).unwrap();
        emit::rust::module(&emit::ir::doc(&d), "bench")
    });
}
