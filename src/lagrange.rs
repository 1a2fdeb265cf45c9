//! Lagrange's equations of the second kind with Rayleigh dissipation (notes 3.147) in
//! the form M(q) q̈ + h(q, q̇, t) = Q (3.148), and the Newton–Euler projection as an
//! independent second route.
//!
//! Lagrange: with p = ∂T/∂q̇, M = ∂p/∂q̇ and
//! h = Σⱼ (∂p/∂qⱼ) q̇ⱼ + ∂p/∂t − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ (the q̈ part of d/dt p is M q̈).
//!
//! Projection: M = Σ (m J_Tᵀ J_T + J_Rᵀ J_S J_R) and
//! h = Σ (m J_Tᵀ a⁰ + J_Rᵀ (J_S Kω̇⁰ + Kω × J_S Kω)) + ∂V/∂q + ∂D/∂q̇, where a⁰ and
//! Kω̇⁰ are the accelerations at q̈ = 0 (K_rq q̇_Q, the explicit-time terms) and J_R is
//! the body-component rotation Jacobian.

use symbolica::atom::Atom;

use crate::cas;
use crate::energy::{self, Energies};
use crate::kinematics::{dot, Kinematics, Matrix, V3};
use crate::model::Model;
use crate::simplify::simplify;

/// The equations of motion M(q) q̈ + h(q, q̇, t) = Q.
#[derive(Clone, Debug)]
pub struct Eom {
    /// M(q), f×f.
    pub mass_matrix: Matrix,
    /// h(q, q̇, t).
    pub h: Vec<Atom>,
    /// Q(q, q̇, t, u).
    pub q: Vec<Atom>,
}

/// Lagrange's equations from the energies.
pub fn derive(k: &Kinematics, e: &Energies) -> Eom {
    let s = &k.symbols;
    let p: Vec<Atom> = s.qd.iter().map(|v| simplify(&cas::d(&e.kinetic, v))).collect();
    let mass_matrix = p.iter().map(|pk| s.qd.iter().map(|v| simplify(&cas::d(pk, v))).collect()).collect();
    let h = (0..s.dof())
        .map(|c| {
            let mut x = cas::d(&p[c], &s.t);
            for j in 0..s.dof() {
                x += cas::d(&p[c], &s.q[j]) * cas::var(&s.qd[j]);
            }
            x = x - cas::d(&e.kinetic, &s.q[c]) + cas::d(&e.potential, &s.q[c]) + cas::d(&e.dissipation, &s.qd[c]);
            simplify(&x)
        })
        .collect();
    Eom { mass_matrix, h, q: e.generalized_forces.clone() }
}

/// The Newton–Euler equations projected with the Jacobians (the second route).
pub fn project(m: &Model, k: &Kinematics, e: &Energies) -> Eom {
    let s = &k.symbols;
    let f = s.dof();
    let zero_qdd: Vec<(String, Atom)> = s.qdd.iter().map(|a| (a.clone(), Atom::new())).collect();
    let mut mm = vec![vec![Atom::new(); f]; f];
    let mut h: Vec<Atom> = (0..f).map(|c| cas::d(&e.potential, &s.q[c]) + cas::d(&e.dissipation, &s.qd[c])).collect();
    for (i, (b, bk)) in m.bodies.iter().zip(&k.bodies).enumerate() {
        let mass = cas::to_atom(&b.mass);
        let jt = &bk.point.jacobian;
        let a0: V3 = bk.point.acceleration.clone().map(|a| cas::subs(&a, &zero_qdd));
        for r in 0..f {
            for c in 0..f {
                mm[r][c] = &mm[r][c] + &mass * column_dot(jt, r, jt, c);
            }
            h[r] = &h[r] + &mass * (0..3).fold(Atom::new(), |acc, x| acc + &jt[x][r] * &a0[x]);
        }
        let (Some(js), Some(rot)) = (energy::inertia(m, i), &bk.rotation) else { continue };
        let jr = &rot.jacobian_body;
        let w = &rot.omega_body;
        let wdot0: V3 = w.clone().map(|x| cas::subs(&s.dt(&x), &zero_qdd));
        let jw = energy::apply(&js, w);
        let gyro = cross(w, &jw);
        let jwdot = energy::apply(&js, &wdot0);
        for r in 0..f {
            for c in 0..f {
                let jjr: V3 = std::array::from_fn(|x| (0..3).fold(Atom::new(), |acc, y| acc + &js[x][y] * &jr[y][c]));
                mm[r][c] = &mm[r][c] + (0..3).fold(Atom::new(), |acc, x| acc + &jr[x][r] * &jjr[x]);
            }
            h[r] = &h[r] + (0..3).fold(Atom::new(), |acc, x| acc + &jr[x][r] * (&jwdot[x] + &gyro[x]));
        }
    }
    Eom {
        mass_matrix: mm.iter().map(|row| row.iter().map(simplify).collect()).collect(),
        h: h.iter().map(simplify).collect(),
        q: e.generalized_forces.clone(),
    }
}

fn column_dot(a: &Matrix, i: usize, b: &Matrix, j: usize) -> Atom {
    let ai: Vec<Atom> = a.iter().map(|row| row[i].clone()).collect();
    let bj: Vec<Atom> = b.iter().map(|row| row[j].clone()).collect();
    dot(&ai, &bj)
}

/// a × b.
pub fn cross(a: &V3, b: &V3) -> V3 {
    [&a[1] * &b[2] - &a[2] * &b[1], &a[2] * &b[0] - &a[0] * &b[2], &a[0] * &b[1] - &a[1] * &b[0]]
}
