//! Lagrange's equations of the second kind with Rayleigh dissipation (notes 3.147) in
//! the form M(q) q̈ + h(q, q̇, t) = Q (3.148), and the Newton–Euler projection as an
//! independent second route.
//!
//! Lagrange: T is written as the quadratic form ½ q̇ᵀ M q̇ + bᵀ q̇ + T₀ in q̇ (see
//! [`QuadraticForm`]), and d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ is taken term by term;
//! the q̈ part of d/dt ∂T/∂q̇ is M q̈.
//!
//! Projection: M = Σ (m J_Tᵀ J_T + J_Rᵀ J_S J_R) and
//! h = Σ (m J_Tᵀ a⁰ + J_Rᵀ (J_S Kω̇⁰ + Kω × J_S Kω)) + ∂V/∂q + ∂D/∂q̇, where a⁰ and
//! Kω̇⁰ are the accelerations at q̈ = 0 (K_rq q̇_Q, the explicit-time terms) and J_R is
//! the body-component rotation Jacobian.

use symbolica::atom::Atom;

use crate::cas;
use crate::energy::{self, Energies};
use crate::kinematics::{Kinematics, Matrix, V3};
use crate::linalg::{cross, dot};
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

/// T as a quadratic form in q̇: T = ½ q̇ᵀ M q̇ + bᵀ q̇ + T₀.
///
/// Each body's T is ½ m v_Sᵀ v_S + ½ Kωᵀ J_S Kω (notes 3.129) with v_S = J_S q̇ + ∂r_S/∂t;
/// so per body, with J_S = ∂r_S/∂q, the rotation Jacobian J_R = ∂(Kω)/∂q̇ and the
/// explicit-time parts ∂r_S/∂t and Kω_t = Kω − J_R q̇:
/// M = Σ m J_Sᵀ J_S + J_Rᵀ J_S J_R, b = Σ m J_Sᵀ ∂r_S/∂t + J_Rᵀ J_S Kω_t,
/// T₀ = Σ ½ m |∂r_S/∂t|² + ½ Kω_tᵀ J_S Kω_t. These are the q̇-derivatives of the
/// bodies' T taken in closed form, so no expanded T is differentiated.
#[derive(Clone, Debug)]
pub struct QuadraticForm {
    /// M(q, t), f×f, symmetric.
    pub m: Matrix,
    /// b(q, t).
    pub b: Vec<Atom>,
    /// T₀(q, t).
    pub t0: Atom,
}

/// The quadratic form of T from the kinematics.
pub fn quadratic_form(m: &Model, k: &Kinematics) -> QuadraticForm {
    let s = &k.symbols;
    let f = s.dof();
    let mut mm: Vec<Vec<Vec<Atom>>> = vec![vec![Vec::new(); f]; f];
    let mut b: Vec<Vec<Atom>> = vec![Vec::new(); f];
    let mut t0: Vec<Atom> = Vec::new();
    let zero_qd: Vec<(String, Atom)> = s.qd.iter().map(|v| (v.clone(), Atom::new())).collect();
    for (i, (body, bk)) in m.bodies.iter().zip(&k.bodies).enumerate() {
        let mass = cas::to_atom(&body.mass);
        // Translation: weight m, Jacobian J_S, explicit-time velocity ∂r_S/∂t.
        let jt = &bk.point.jacobian;
        let vt = &bk.point.jacobian_t;
        let mut parts: Vec<(&Matrix, V3, [[Atom; 3]; 3])> = vec![(jt, vt.clone(), scaled_identity(&mass))];
        // Rotation: weight J_S, Jacobian J_R, explicit-time angular velocity Kω_t.
        if let (Some(js), Some(rot)) = (energy::inertia(m, i), &bk.rotation) {
            let wt: V3 = rot.omega_body.clone().map(|w| simplify(&cas::subs(&w, &zero_qd)));
            parts.push((&rot.jacobian_body, wt, js));
        }
        for (jac, vt, weight) in &parts {
            let cols: Vec<usize> = (0..f).filter(|&c| (0..3).any(|x| !jac[x][c].is_zero())).collect();
            // The weighted columns W J_c of the columns that are not zero.
            let wj: Vec<V3> =
                cols.iter().map(|&c| energy::apply(weight, &std::array::from_fn(|x| jac[x][c].clone()))).collect();
            for (ai, &a) in cols.iter().enumerate() {
                for (ci, &c) in cols.iter().enumerate().skip(ai) {
                    mm[a][c].push(column_dot_v(jac, a, &wj[ci]));
                }
            }
            if vt.iter().any(|x| !x.is_zero()) {
                let wv = energy::apply(weight, vt);
                for &a in &cols {
                    b[a].push(column_dot_v(jac, a, &wv));
                }
                t0.push(dot(vt, &wv) / Atom::num(2));
            }
        }
    }
    let mut m_out: Matrix = vec![vec![Atom::new(); f]; f];
    for a in 0..f {
        for c in a..f {
            let e = simplify(&cas::sum(std::mem::take(&mut mm[a][c])));
            m_out[c][a] = e.clone();
            m_out[a][c] = e;
        }
    }
    QuadraticForm { m: m_out, b: b.into_iter().map(|x| simplify(&cas::sum(x))).collect(), t0: simplify(&cas::sum(t0)) }
}

fn scaled_identity(x: &Atom) -> [[Atom; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { x.clone() } else { Atom::new() }))
}

/// Column c of a 3×f matrix dotted with a 3-vector.
fn column_dot_v(a: &Matrix, c: usize, v: &V3) -> Atom {
    (0..3).fold(Atom::new(), |acc, x| acc + &a[x][c] * &v[x])
}

/// Lagrange's equations (3.147) applied to T = ½ q̇ᵀ M q̇ + bᵀ q̇ + T₀, V and D:
///
/// hⱼ = Σₖₗ (∂Mⱼₖ/∂qₗ − ½ ∂Mₖₗ/∂qⱼ) q̇ₖ q̇ₗ + Σₖ ∂Mⱼₖ/∂t q̇ₖ + Σₗ (∂bⱼ/∂qₗ − ∂bₗ/∂qⱼ) q̇ₗ
///      + ∂bⱼ/∂t − ∂T₀/∂qⱼ + ∂V/∂qⱼ + ∂D/∂q̇ⱼ.
///
/// Only the derivatives by the variables an entry contains are taken.
pub fn derive(m: &Model, k: &Kinematics, e: &Energies) -> Eom {
    let s = &k.symbols;
    let f = s.dof();
    let qf = quadratic_form(m, k);
    let qd = s.qd_atoms();
    let t = std::slice::from_ref(&s.t);
    let mut h: Vec<Vec<Atom>> = vec![Vec::new(); f];
    for a in 0..f {
        for c in a..f {
            let mac = &qf.m[a][c];
            if mac.is_zero() {
                continue;
            }
            for d in cas::depends_on(mac, &s.q) {
                let x = simplify(&cas::d(mac, &s.q[d]));
                if a == c {
                    h[a].push(&x * &qd[a] * &qd[d]);
                    h[d].push(-(&x * &qd[a] * &qd[a]) / Atom::num(2));
                } else {
                    h[a].push(&x * &qd[c] * &qd[d]);
                    h[c].push(&x * &qd[a] * &qd[d]);
                    h[d].push(-(&x * &qd[a] * &qd[c]));
                }
            }
            if !cas::depends_on(mac, t).is_empty() {
                let x = cas::d(mac, &s.t);
                h[a].push(&x * &qd[c]);
                if a != c {
                    h[c].push(&x * &qd[a]);
                }
            }
        }
    }
    for j in 0..f {
        let bj = &qf.b[j];
        if bj.is_zero() {
            continue;
        }
        for l in cas::depends_on(bj, &s.q) {
            let x = cas::d(bj, &s.q[l]);
            h[j].push(&x * &qd[l]);
            h[l].push(-(&x * &qd[j]));
        }
        h[j].push(cas::d(bj, &s.t));
    }
    for j in cas::depends_on(&qf.t0, &s.q) {
        h[j].push(-cas::d(&qf.t0, &s.q[j]));
    }
    for j in 0..f {
        h[j].push(cas::d(&e.potential, &s.q[j]));
        h[j].push(cas::d(&e.dissipation, &s.qd[j]));
    }
    let h = h.into_iter().map(|x| simplify(&cas::sum(x))).collect();
    Eom { mass_matrix: qf.m, h, q: e.generalized_forces.clone() }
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
