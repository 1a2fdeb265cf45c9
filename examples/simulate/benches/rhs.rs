//! Time per call of the generated `rhs` of the planar n-link pendulum, n = 5, 10, 20:
//! `cargo bench -p simulate` (see BENCHMARKS.md).
use divan::{black_box, Bencher};
use nalgebra::SVector;

#[allow(dead_code)]
mod pendulum_5 {
    include!(concat!(env!("OUT_DIR"), "/pendulum_5.rs"));
}
#[allow(dead_code)]
mod pendulum_10 {
    include!(concat!(env!("OUT_DIR"), "/pendulum_10.rs"));
}
#[allow(dead_code)]
mod pendulum_20 {
    include!(concat!(env!("OUT_DIR"), "/pendulum_20.rs"));
}

fn main() {
    divan::main();
}

macro_rules! bench_rhs {
    ($name:ident, $m:ident) => {
        // Many calls per sample: a call takes about as long as the timer's resolution.
        #[divan::bench(sample_size = 2000, sample_count = 200)]
        fn $name(b: Bencher) {
            let p = $m::Params::default();
            let z = SVector::<f64, { $m::NZ }>::from_fn(|i, _| 0.1 * (i as f64 + 1.0).sin());
            let u = SVector::<f64, { $m::NU }>::from_element(0.3);
            b.bench(|| $m::rhs(black_box(0.0), black_box(&z), black_box(&u), black_box(&p)));
        }
    };
}

bench_rhs!(rhs_n05, pendulum_5);
bench_rhs!(rhs_n10, pendulum_10);
bench_rhs!(rhs_n20, pendulum_20);
