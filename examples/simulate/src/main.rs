//! Simulates the double pendulum from code that eomgen generated in `build.rs`, and
//! prints a short trajectory table with the energy T + V (constant: no damping).
//!
//! Run with `cargo run -p simulate`.

// The example uses only part of the generated API.
#[allow(dead_code)]
mod double_pendulum {
    include!(concat!(env!("OUT_DIR"), "/double_pendulum.rs"));
}

use double_pendulum as dp;
use nalgebra::SVector;

type State = SVector<f64, { dp::NZ }>;

/// One classical Runge–Kutta step of ż = rhs(t, z).
fn rk4(t: f64, z: &State, h: f64, p: &dp::Params) -> State {
    let u = SVector::<f64, { dp::NU }>::zeros();
    let f = |t: f64, z: &State| dp::rhs(t, z, &u, p);
    let k1 = f(t, z);
    let k2 = f(t + h / 2.0, &(z + k1 * (h / 2.0)));
    let k3 = f(t + h / 2.0, &(z + k2 * (h / 2.0)));
    let k4 = f(t + h, &(z + k3 * h));
    z + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

fn energy(t: f64, z: &State, p: &dp::Params) -> f64 {
    let q = z.fixed_rows::<{ dp::NQ }>(0).into_owned();
    let qd = z.fixed_rows::<{ dp::NQ }>(dp::NQ).into_owned();
    let (kinetic, potential) = dp::energy(t, &q, &qd, p);
    kinetic + potential
}

fn main() {
    let p = dp::Params::default();
    let mut z = State::from_column_slice(&[1.0, -0.5, 0.0, 0.0]);
    let (h, steps_per_row) = (1e-3, 250);
    let e0 = energy(0.0, &z, &p);
    println!("{:>6} {:>10} {:>10} {:>12}", "t [s]", "phi1", "phi2", "T+V - E0");
    for row in 0..=20 {
        let t = (row * steps_per_row) as f64 * h;
        println!("{t:>6.2} {:>10.5} {:>10.5} {:>12.3e}", z[0], z[1], energy(t, &z, &p) - e0);
        for step in 0..steps_per_row {
            z = rk4(t + step as f64 * h, &z, h, &p);
        }
    }
    let lin = dp::linear(&p);
    println!("linearized about hanging: A = {:.4}", lin.a);
}
