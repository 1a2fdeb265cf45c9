//! Linearization of a model with `constraints` in its independent coordinates and
//! velocities.
//!
//! The positions of the linear model are the coordinates that no holonomic constraint
//! makes dependent, q_s (every coordinate when there are only nonholonomic ones); its
//! velocities are the independent velocities q̇_i of [`crate::constraints`]. Near the
//! reference the holonomic constraints give Δq = W Δq_s with W the tangent of Φ = 0:
//! unit rows for q_s and −Φ_{q,d}⁻¹ Φ_{q,s} for the dependent coordinates. From the
//! reduced equations M_r q̈_i + h_r = Q_r and the velocity transform q̇ = T q̇_i + τ:
//!
//! - M Δq̈_i + (C + G) Δq̇_i + (K + N) Δq_s = F Δu with M = M_r, C + G = ∂(h_r − Q_r)/∂q̇_i,
//!   K + N = ∂(h_r − Q_r + M_r q̈_ir)/∂q W and F = ∂Q_r/∂u, all at the reference;
//! - Δq̇_s = E Δq_s + T_s Δq̇_i with T_s the rows of T for q_s and
//!   E = ∂(T_s q̇_i + τ_s)/∂q W.
//!
//! The state is z = [Δq_s; Δq̇_i] and A = [E, T_s; −M⁻¹(K + N), −M⁻¹(C + G)]. Without
//! nonholonomic constraints q̇_i are the rates of q_s, so T_s = I, E = 0 and the form is
//! that of an unconstrained model. With them q_s has more entries than q̇_i: the matrix
//! of Δq_s is then f_i × f_s, so K holds it whole and N is zero (a symmetric and skew
//! split needs a square matrix). For the rolling wheel the state is (Δx, Δy, Δβ, Δγ,
//! Δβ̇, Δγ̇).

use symbolica::atom::Atom;

use super::{reference_trajectory, split, symbolic_state_space, warnings, Linearized};
use crate::cas;
use crate::constraints::{inverse, Reduced};
use crate::kinematics::{Kinematics, Matrix};
use crate::model::{Linearize, Model, Problem};
use crate::simplify::simplify;

/// What a constrained linear model adds: the names of its positions and velocities and
/// the kinematic rows of its state equations.
#[derive(Clone, Debug)]
pub struct ConstrainedLinear {
    /// q_s, the coordinates that are not holonomic-dependent (the columns of K and N).
    pub positions: Vec<String>,
    /// q̇_i, the independent velocities (the rows of M, C, G, K, N, F).
    pub velocities: Vec<String>,
    /// W = ∂q/∂q_s at the reference (f × f_s): Δq = W Δq_s.
    pub tangent: Matrix,
    /// T_s at the reference (f_s × f_i).
    pub velocity_map: Matrix,
    /// E = ∂(T_s q̇_i + τ_s)/∂q W at the reference (f_s × f_s).
    pub position_rates: Matrix,
}

/// Linearizes the reduced equations `r` about the model's reference.
pub fn derive(model: &Model, k: &Kinematics, r: &Reduced, lin: &Linearize) -> Result<Linearized, Vec<Problem>> {
    let s = &k.symbols;
    let (reference, reference_inputs, qd_r, qdd_r) = reference_trajectory(lin, &s.t);
    let mut at: Vec<(String, Atom)> = s.q.iter().cloned().zip(reference.iter().cloned()).collect();
    at.extend(s.qd.iter().cloned().zip(qd_r.iter().cloned()));
    at.extend(s.qdd.iter().cloned().zip(qdd_r.iter().cloned()));
    at.extend(model.inputs.iter().cloned().zip(reference_inputs.iter().cloned()));
    let here = |a: &Atom| simplify(&cas::subs(a, &at));
    let deriv = |x: &Atom, v: &str| {
        if cas::depends_on(x, &[v.to_string()]).is_empty() {
            Atom::new()
        } else {
            here(&cas::d(x, v))
        }
    };
    derive_with(model, s, r, lin, &here, &deriv, None)
}

/// [`derive()`] with the values at the reference (`here`) and the partial derivatives
/// there by a q, q̇ or input (`deriv`) given: symbolic differentiation of closed forms,
/// or forward mode through named intermediates
/// ([`crate::intermediates::linear::Reference`]). `w` is the tangent W when the caller
/// has it ([`tangent_of_velocity_transform`]); `None` computes it from Φ_q at the
/// reference by adj/det (small k only).
pub fn derive_with(
    model: &Model,
    s: &crate::kinematics::Symbols,
    r: &Reduced,
    lin: &Linearize,
    here: &dyn Fn(&Atom) -> Atom,
    deriv: &dyn Fn(&Atom, &str) -> Atom,
    w: Option<Matrix>,
) -> Result<Linearized, Vec<Problem>> {
    let f = s.dof();
    let t = &s.t;
    let (reference, reference_inputs, _, qdd_r) = reference_trajectory(lin, t);
    let dependent = &r.holonomic_dependent;
    let positions: Vec<usize> = (0..f).filter(|i| !dependent.contains(i)).collect();
    let ind = &r.independent_index;
    let fi = ind.len();

    let w = match w {
        Some(w) => w,
        None => tangent(r, &positions, dependent, here).ok_or_else(|| vec![singular(&s.q, dependent)])?,
    };
    // ∂x/∂q_s along Φ = 0: Σ_j ∂x/∂q_j W_j.
    let along = |x: &Atom| -> Vec<Atom> {
        let dq: Vec<Atom> = s.q.iter().map(|q| deriv(x, q)).collect();
        (0..positions.len())
            .map(|c| simplify(&cas::sum((0..f).filter(|&j| !dq[j].is_zero()).map(|j| &dq[j] * &w[j][c]).collect())))
            .collect()
    };

    let qdd_i: Vec<Atom> = ind.iter().map(|&i| qdd_r[i].clone()).collect();
    let phi: Vec<Atom> = (0..fi).map(|i| &r.h[i] - &r.q[i]).collect();
    let p: Matrix = phi.iter().map(|x| ind.iter().map(|&j| deriv(x, &s.qd[j])).collect()).collect();
    let m_qdd: Vec<Atom> = (0..fi).map(|i| crate::kinematics::dot(&r.mass_matrix[i], &qdd_i)).collect();
    let rr: Matrix = (0..fi).map(|i| along(&(&phi[i] + &m_qdd[i]))).collect();
    let m: Matrix = r.mass_matrix.iter().map(|row| row.iter().map(here).collect()).collect();
    let fm: Matrix = if model.inputs.is_empty() {
        (0..fi).map(|i| (0..fi).map(|j| Atom::num(i64::from(i == j))).collect()).collect()
    } else {
        r.q.iter().map(|x| model.inputs.iter().map(|u| deriv(x, u)).collect()).collect()
    };
    let residual: Vec<Atom> = (0..fi).map(|i| here(&(&m_qdd[i] + &phi[i]))).collect();

    let qdi: Vec<Atom> = ind.iter().map(|&i| cas::var(&s.qd[i])).collect();
    let rate = |row: usize| -> Atom {
        let terms = r.t[row].iter().zip(&qdi).map(|(x, v)| x * v).chain(std::iter::once(r.tau[row].clone()));
        cas::sum(terms.collect())
    };
    let velocity_map: Matrix = positions.iter().map(|&i| r.t[i].iter().map(here).collect()).collect();
    let position_rates: Matrix = positions.iter().map(|&i| along(&rate(i))).collect();

    let (c, g) = split(&p);
    let (kk, n) = if positions.len() == fi {
        split(&rr)
    } else {
        let zeros = rr.iter().map(|row| vec![Atom::new(); row.len()]).collect();
        (rr, zeros)
    };
    let time_variant = [&m, &c, &g, &kk, &n, &fm, &velocity_map, &position_rates]
        .iter()
        .any(|x| x.iter().flatten().any(|e| cas::contains(e, t)));
    let (a, b) = symbolic_state_space(&m, &c, &g, &kk, &n, &fm, Some((&position_rates, &velocity_map)));

    // Outputs y(q, q̇, u) with every dependent velocity replaced by T q̇_i + τ.
    let velocity: Vec<(String, Atom)> = r.dependent_index.iter().map(|&d| (s.qd[d].clone(), rate(d))).collect();
    let ys: Vec<Atom> = model.outputs.iter().map(|(_, e)| cas::subs(&cas::to_atom(e), &velocity)).collect();
    let c_meas: Matrix = ys
        .iter()
        .map(|y| {
            let mut row = along(y);
            row.extend(ind.iter().map(|&j| deriv(y, &s.qd[j])));
            row
        })
        .collect();
    let d_meas: Matrix = ys
        .iter()
        .map(|y| {
            if model.inputs.is_empty() {
                vec![Atom::new(); fi]
            } else {
                model.inputs.iter().map(|u| deriv(y, u)).collect()
            }
        })
        .collect();
    let velocities: Vec<String> = ind.iter().map(|&i| s.qd[i].clone()).collect();
    let warnings = warnings(&velocities, &residual, &reference, t);
    Ok(Linearized {
        coordinates: s.q.clone(),
        inputs: model.inputs.clone(),
        reference,
        reference_inputs,
        time_variant,
        residual,
        m,
        c,
        g,
        k: kk,
        n,
        f: fm,
        a,
        b,
        c_meas,
        d_meas,
        warnings,
        constrained: Some(ConstrainedLinear {
            positions: positions.iter().map(|&i| s.q[i].clone()).collect(),
            velocities,
            tangent: w,
            velocity_map,
            position_rates,
        }),
    })
}

/// W = ∂q/∂q_s on Φ = 0 at the reference; `None` if Φ_q is singular in the dependent
/// coordinates there.
fn tangent(r: &Reduced, positions: &[usize], dependent: &[usize], here: &dyn Fn(&Atom) -> Atom) -> Option<Matrix> {
    let f = positions.len() + dependent.len();
    let jac: Matrix = r.holonomic_jacobian.iter().map(|row| row.iter().map(here).collect()).collect();
    let mut w = vec![vec![Atom::new(); positions.len()]; f];
    for (c, &i) in positions.iter().enumerate() {
        w[i][c] = Atom::num(1);
    }
    if dependent.is_empty() {
        return Some(w);
    }
    let a_d: Matrix = jac.iter().map(|row| dependent.iter().map(|&j| row[j].clone()).collect()).collect();
    let inv = inverse(&a_d)?;
    for (row, &d) in dependent.iter().enumerate() {
        for (c, &i) in positions.iter().enumerate() {
            let terms = (0..dependent.len()).map(|k| -(&inv[row][k] * &jac[k][i])).collect();
            w[d][c] = cas::cancel(&simplify(&cas::sum(terms)));
        }
    }
    Some(w)
}

/// W at the reference read off the velocity transform, W = T(q_r): without
/// nonholonomic rows A = Φ_q, the independent velocities are the rates of q_s and
/// T_d = −Φ_{q,d}⁻¹ Φ_{q,s}, which is W at every state (the reduction on intermediates
/// has it as named entries, whose reference values `here` gives). `None` with
/// nonholonomic rows, where T also eliminates the nonholonomic dependent velocities.
pub fn tangent_of_velocity_transform(r: &Reduced, here: &dyn Fn(&Atom) -> Atom) -> Option<Matrix> {
    let f = r.t.len();
    let positions: Vec<usize> = (0..f).filter(|i| !r.holonomic_dependent.contains(i)).collect();
    if r.jacobian.len() != r.holonomic_jacobian.len() || positions != r.independent_index {
        return None;
    }
    Some(r.t.iter().map(|row| row.iter().map(here).collect()).collect())
}

pub(crate) fn singular(coordinates: &[String], dependent: &[usize]) -> Problem {
    let names: Vec<String> = dependent.iter().map(|&d| format!("`{}`", coordinates[d])).collect();
    Problem::new(
        "constraints.dependent",
        format!(
            "the holonomic constraints' Jacobian with respect to the dependent coordinates {} is singular at the linearization reference `linearize.point`",
            names.join(", ")
        ),
    )
    .hint("name as dependent coordinates those the holonomic constraints determine near the reference, or choose another reference")
}
