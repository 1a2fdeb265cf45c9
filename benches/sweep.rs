//! Benchmark of issue 25: a sweep of 1,000 values of a 20-DOF model (the spatial chain
//! of 10 rods, two Cardan joints each, hanging under gravity; 40 poles), swept in g:
//! per value one evaluation of the compiled linear matrices, one LU for A, one
//! eigenvalue problem, the branch assignment; boundaries refined included (none here).
//! The derivation (Symbolica) is set up outside the timed part. `cargo bench --bench
//! sweep`; BENCHMARKS.md has the figure.

use divan::Bencher;
use eomgen::sweep;

fn main() {
    divan::main();
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn sweep_spatial_chain_10_of_1000_values(b: Bencher) {
    let m = eomgen::model::from_str(&eomgen::generators::spatial_chain(10)).unwrap();
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
    let range = sweep::Range::parse("g=1:20:1000").unwrap();
    b.bench(|| sweep::run(&d, &range, &[]).unwrap());
}

/// The same with a boundary to refine: the inverted pendulum on springs (1 DOF) swept
/// in k through its divergence, to show the cost of a refinement (about 45 bisection
/// steps) next to that of the grid.
#[divan::bench(sample_count = 20)]
fn sweep_inverted_pendulum_of_1000_values_one_boundary(b: Bencher) {
    let p = format!("{}/examples/models/inverted_pendulum_springs.json", env!("CARGO_MANIFEST_DIR"));
    let m = eomgen::model::load(std::path::Path::new(&p)).unwrap();
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
    let range = sweep::Range::parse("k=0:20:1000").unwrap();
    b.bench(|| sweep::run(&d, &range, &[]).unwrap());
}
