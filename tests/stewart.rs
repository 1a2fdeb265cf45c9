//! The Gough–Stewart platform of `generators::stewart` (issue 24, item 1: 24
//! coordinates, 18 `coincide` rows, the plate's pose independent), derived once on named
//! intermediates and checked by routes that share nothing with the reduction:
//!
//! - the reference inputs (the actuator forces by hand statics with the legs' weights,
//!   written in the generator) make the home pose an equilibrium of the derived equations;
//! - the reduced mass matrix M_r = Tᵀ M T at a pose off the symmetric one against the
//!   second central differences of the kinetic energy T(q, T q̇_i) in q̇_i;
//! - the linear model's K + N (with W = T at the reference) against central differences
//!   of h_r − Q_r along the manifold: the plate's pose stepped, the legs' coordinates
//!   put back on Φ = 0 by Newton's method here, at rest, at the reference inputs;
//! - the poles: ±λ pairs (no damping) and the double poles of the threefold symmetry.
//!
//! The generated Rust (simulation with `project`, the constraint forces of a static
//! load against a hand 6 × 6 force and moment balance) is in tests/constrained_rust.rs.

use std::sync::OnceLock;

use eomgen::evaluator::Evaluator;
use eomgen::Derivation;
use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

fn platform() -> &'static Derivation {
    static D: OnceLock<Derivation> = OnceLock::new();
    D.get_or_init(|| {
        let m = eomgen::model::from_str(&eomgen::generators::stewart()).unwrap();
        eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("{e}"))
    })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Evaluates the derivation's expressions at q, q̇ and u (parameters at their defaults).
struct Numbers {
    ev: Evaluator,
    slots: Vec<f64>,
}

impl Numbers {
    fn new(d: &Derivation, exprs: &[Atom]) -> Numbers {
        let ev = Evaluator::new(d, exprs).unwrap();
        let slots = ev.layout.defaults(&d.model);
        Numbers { ev, slots }
    }

    fn at(&mut self, q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
        for (i, (x, v)) in q.iter().zip(qd).enumerate() {
            self.slots[self.ev.layout.q(i)] = *x;
            self.slots[self.ev.layout.qd(i)] = *v;
        }
        for (k, x) in u.iter().enumerate() {
            self.slots[self.ev.layout.u(k)] = *x;
        }
        self.ev.values(&self.slots)
    }
}

/// The reference q_r and u_r at the parameters' defaults.
fn reference(d: &Derivation) -> (Vec<f64>, Vec<f64>) {
    let l = d.linearized.as_ref().unwrap();
    let all: Vec<Atom> = l.reference.iter().chain(&l.reference_inputs).cloned().collect();
    let v = Numbers::new(d, &all).at(&[], &[], &[]);
    let f = l.reference.len();
    (v[..f].to_vec(), v[f..].to_vec())
}

/// q with the holonomic-dependent coordinates moved onto Φ = 0 (Newton's method on
/// Φ and Φ_q of the derivation), the others kept.
fn project(d: &Derivation, q: &[f64]) -> Vec<f64> {
    let r = d.constraints.as_ref().unwrap();
    let mut exprs = r.holonomic.clone();
    exprs.extend(r.holonomic_jacobian.iter().flatten().cloned());
    let mut n = Numbers::new(d, &exprs);
    let (nh, f) = (r.holonomic.len(), q.len());
    let dep = &r.holonomic_dependent;
    let mut q = q.to_vec();
    for _ in 0..30 {
        let v = n.at(&q, &vec![0.0; f], &[]);
        let phi = DVector::from_column_slice(&v[..nh]);
        if phi.norm() < 1e-14 {
            return q;
        }
        let jd = DMatrix::from_fn(nh, nh, |i, j| v[nh + i * f + dep[j]]);
        let step = jd.lu().solve(&phi).expect("Φ_q,d regular near the home pose");
        for (j, &k) in dep.iter().enumerate() {
            q[k] -= step[j];
        }
    }
    panic!("Newton's method did not reach Φ = 0")
}

#[test]
fn platform_is_derived_on_intermediates_with_the_legs_dependent() {
    let d = platform();
    let r = d.constraints.as_ref().unwrap();
    assert!(!d.intermediates.is_empty());
    assert_eq!((d.model.coordinates.len(), r.holonomic.len(), r.independent_index.len()), (24, 18, 6));
    assert_eq!(r.independent_velocities, ["x_dot", "y_dot", "z_dot", "alpha_dot", "beta_dot", "gamma_dot"]);
}

/// The generator's actuator forces (hand statics: the weight of each leg about its base
/// joint, a sixth of the plate's weight per leg) hold the home pose: no residual
/// warning, and Q_r − h_r = 0 there to rounding.
#[test]
fn home_pose_is_an_equilibrium_at_the_hand_actuator_forces() {
    let d = platform();
    let all = format!("{:?} {:?}", d.warnings, d.linearized.as_ref().unwrap().warnings);
    assert!(!all.contains("not an equilibrium"), "{all}");
    let r = d.constraints.as_ref().unwrap();
    let (q, u) = reference(d);
    let exprs: Vec<Atom> = r.q.iter().zip(&r.h).map(|(q, h)| q - h).collect();
    let v = Numbers::new(d, &exprs).at(&q, &[0.0; 24], &u);
    let weight = 10.0 * 9.81;
    assert!(v.iter().all(|x| x.abs() < 1e-9 * weight), "Q_r − h_r at home: {v:?}");
    // Equal forces (the symmetry), more than a sixth of the weight (the legs lean).
    assert!(u.iter().all(|x| close(*x, u[0], 1e-12) && *x > weight / 6.0), "{u:?}");
    // Without the actuators the plate falls: −Q_r = h_r − Q_r ≠ 0 (the check is not void).
    let v = Numbers::new(d, &exprs).at(&q, &[0.0; 24], &[0.0; 6]);
    assert!(v[2] < -weight, "{v:?}");
}

/// M_r at a pose off the symmetric one equals ∂²T/∂q̇_i∂q̇_j of the kinetic energy with
/// q̇ = T q̇_i (second central differences; T is quadratic in q̇_i, so they are exact up
/// to rounding).
#[test]
fn reduced_mass_matrix_is_the_hessian_of_the_kinetic_energy_on_the_manifold() {
    let d = platform();
    let r = d.constraints.as_ref().unwrap();
    let (mut q, _) = reference(d);
    for (i, dq) in [0.02, -0.015, 0.03, 0.05, -0.04, 0.06].iter().enumerate() {
        q[i] += dq;
    }
    let q = project(d, &q);
    let (f, fi) = (24, 6);
    let mut exprs: Vec<Atom> = r.mass_matrix.iter().flatten().cloned().collect();
    exprs.extend(r.t.iter().flatten().cloned());
    let v = Numbers::new(d, &exprs).at(&q, &[0.0; 24], &[]);
    let mr = DMatrix::from_row_slice(fi, fi, &v[..fi * fi]);
    let t = DMatrix::from_row_slice(f, fi, &v[fi * fi..]);
    let mut kinetic = Numbers::new(d, std::slice::from_ref(&d.energies.kinetic));
    let mut energy = |qdi: &DVector<f64>| kinetic.at(&q, (&t * qdi).as_slice(), &[])[0];
    let h = 1e-3;
    let unit = |i: usize| DVector::from_fn(fi, |k, _| if k == i { h } else { 0.0 });
    let base = DVector::from_column_slice(&[0.3, -0.2, 0.1, 0.4, -0.5, 0.2]);
    for i in 0..fi {
        for j in 0..fi {
            let (ei, ej) = (unit(i), unit(j));
            let fd = (energy(&(&base + &ei + &ej)) - energy(&(&base + &ei - &ej)) - energy(&(&base - &ei + &ej))
                + energy(&(&base - &ei - &ej)))
                / (4.0 * h * h);
            assert!(close(mr[(i, j)], fd, 1e-7), "M_r[{i}][{j}] = {} vs {fd}\n{mr}", mr[(i, j)]);
        }
    }
    assert!(mr.clone().cholesky().is_some(), "M_r positive definite:\n{mr}");
}

/// K + N of the linear model (W = T at the reference) is ∂(h_r − Q_r)/∂q_s along
/// Φ = 0 at rest and the reference inputs, by central differences with the legs
/// projected here; and M is M_r at the reference.
#[test]
fn stiffness_is_the_derivative_of_the_reduced_forces_along_the_manifold() {
    let d = platform();
    let r = d.constraints.as_ref().unwrap();
    let n = d.numeric.as_ref().unwrap();
    let matrix = |name: &str| n.matrices.iter().find(|(m, _)| *m == name).unwrap().1.clone();
    let stiffness = matrix("K") + matrix("N");
    let (q0, u) = reference(d);
    let exprs: Vec<Atom> = r.h.iter().zip(&r.q).map(|(h, q)| h - q).collect();
    let mut forces = Numbers::new(d, &exprs);
    let eps = 1e-5;
    for c in 0..6 {
        let mut step = |s: f64| {
            let mut q = q0.clone();
            q[c] += s;
            forces.at(&project(d, &q), &[0.0; 24], &u)
        };
        let (plus, minus) = (step(eps), step(-eps));
        for i in 0..6 {
            let fd = (plus[i] - minus[i]) / (2.0 * eps);
            assert!(
                close(stiffness[(i, c)], fd, 1e-6),
                "(K + N)[{i}][{c}] = {} vs {fd}\n{stiffness}",
                stiffness[(i, c)]
            );
        }
    }
    let mut mass = Numbers::new(d, &r.mass_matrix.iter().flatten().cloned().collect::<Vec<_>>());
    let mr = DMatrix::from_row_slice(6, 6, &mass.at(&q0, &[0.0; 24], &u));
    assert!(matrix("M").iter().zip(mr.iter()).all(|(a, b)| close(*a, *b, 1e-12)), "{}\nvs\n{mr}", matrix("M"));
}

/// Undamped and conservative at constant actuator forces: the poles come in pairs ±λ;
/// the threefold symmetry of the platform makes the sideways and tilting pairs double.
/// With the forces held constant the home pose is unstable (the legs lean inwards).
#[test]
fn poles_are_symmetric_pairs_with_the_platform_s_double_modes() {
    let n = platform().numeric.as_ref().unwrap();
    let mut re: Vec<f64> = n.poles.iter().map(|p| p.re).collect();
    assert!(n.poles.iter().all(|p| p.im.abs() < 1e-9 * (1.0 + p.re.abs())), "{:?}", n.poles);
    re.sort_by(f64::total_cmp);
    assert_eq!(re.len(), 12);
    for i in 0..6 {
        assert!(close(re[i], -re[11 - i], 1e-9), "{re:?}");
    }
    let doubles = (0..11).filter(|&i| close(re[i], re[i + 1], 1e-9)).count();
    assert_eq!(doubles, 4, "two double pairs: {re:?}");
    assert!(!n.stable);
}
