//! Uses the generated module and the pinned `either`.
#[allow(dead_code)] // the module has more than this program calls
mod pendulum {
    include!(concat!(env!("OUT_DIR"), "/pendulum.rs"));
}

fn main() {
    let p = pendulum::Params::default();
    let z = nalgebra::SVector::<f64, { pendulum::NZ }>::new(0.5, 0.0);
    let u = nalgebra::SVector::<f64, { pendulum::NU }>::zeros();
    let phi_ddot = pendulum::rhs(0.0, &z, &u, &p)[1];
    let side: either::Either<f64, f64> = either::Either::Left(phi_ddot);
    println!("phi_ddot(0.5) = {:.12}", side.into_inner());
    assert!((phi_ddot + 9.81 * 0.5f64.sin()).abs() < 1e-12);
}
