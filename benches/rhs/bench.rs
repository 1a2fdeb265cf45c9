//! Times the generated `rhs` of one model per call, prints q̈ at the timed state (for
//! the comparison with Pinocchio's ABA there), and integrates a 1 s drop from rest at
//! q = 0 (RK4, h = 1 ms, zero inputs). Built and run by benches/rhs.sh, copied into a
//! scratch crate; `RHS_MODULE` is the module `eomgen derive --emit rust` wrote.
#[allow(dead_code)]
mod generated {
    include!(env!("RHS_MODULE"));
}

use std::hint::black_box;
use std::time::Instant;

use generated::{Params, NQ, NU, NZ};
use nalgebra::SVector;

type State = SVector<f64, NZ>;

fn main() {
    let p = Params::default();
    let u = SVector::<f64, NU>::zeros();
    // q_i = 0.3 sin(i + 1), q̇_i = 0.3 sin(NQ + i + 1): benches/rhs/pinocchio_aba.cpp's state.
    let z = State::from_fn(|i, _| 0.3 * (i as f64 + 1.0).sin());
    let n = 200_000;
    let mut best = f64::INFINITY;
    let mut all = Vec::new();
    for _ in 0..7 {
        let t0 = Instant::now();
        for _ in 0..n {
            black_box(generated::rhs(black_box(0.0), black_box(&z), black_box(&u), black_box(&p)));
        }
        let per_call = t0.elapsed().as_secs_f64() / n as f64;
        best = best.min(per_call);
        all.push(per_call * 1e9);
    }
    all.sort_by(f64::total_cmp);
    println!("eomgen rhs: {:.3} us per call (best of 7 x {n}; median {:.0} ns)", best * 1e6, all[3]);
    let zd = generated::rhs(0.0, &z, &u, &p);
    let qdd: Vec<String> = (NQ..NZ).map(|i| format!("{:.17e}", zd[i])).collect();
    println!("eomgen rhs qdd: {}", qdd.join(" "));
    let mut z = State::zeros();
    let h = 1e-3;
    for step in 0..1000 {
        let t = step as f64 * h;
        let f = |t: f64, z: &State| generated::rhs(t, z, &u, &p);
        let k1 = f(t, &z);
        let k2 = f(t + h / 2.0, &(z + k1 * (h / 2.0)));
        let k3 = f(t + h / 2.0, &(z + k2 * (h / 2.0)));
        let k4 = f(t + h, &(z + k3 * h));
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    let q: Vec<String> = (0..NQ).map(|i| format!("{:.4}", z[i])).collect();
    println!("drop from rest, after 1 s: q = [{}]", q.join(", "));
}
