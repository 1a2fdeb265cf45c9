//! Linearization about a reference point or trajectory (notes 3.149–3.156):
//! M Δq̈ + (C + G) Δq̇ + (K + N) Δq = F Δu, and the state space form (3.170–3.173).
//!
//! With Φ = h − Q, P = ∂Φ/∂q̇ and R = ∂Φ/∂q + ∂(M q̈_r)/∂q at the reference; C, G are
//! the symmetric and skew parts of P, K, N those of R, F = ∂Q/∂u. q̇_r and q̈_r follow
//! by differentiating q_r(t). The residual M q̈_r + h − Q at the reference is reported;
//! a non-zero residual is a warning, not an error.
//!
//! Symbolic A and B are given when M at the reference is diagonal or f ≤ 2 (then M⁻¹
//! is short); otherwise they are `null` and only the numeric section has them.
//!
//! A model with `constraints` is linearized in its independent coordinates and
//! velocities by [`constrained`].

pub mod constrained;

pub use constrained::ConstrainedLinear;

use symbolica::atom::Atom;

use crate::cas;
use crate::kinematics::{Kinematics, Matrix};
use crate::lagrange::Eom;
use crate::model::{Linearize, Model};
use crate::simplify::simplify;

/// The linear model at the reference.
#[derive(Clone, Debug)]
pub struct Linearized {
    /// The coordinate names.
    pub coordinates: Vec<String>,
    /// The input names.
    pub inputs: Vec<String>,
    /// q_r(t), one per coordinate.
    pub reference: Vec<Atom>,
    /// u_r(t), one per input.
    pub reference_inputs: Vec<Atom>,
    /// Whether M, C, G, K, N or F depend on t.
    pub time_variant: bool,
    /// M q̈_r + h − Q at the reference.
    pub residual: Vec<Atom>,
    /// M at the reference.
    pub m: Matrix,
    /// Symmetric part of P (damping).
    pub c: Matrix,
    /// Skew part of P (gyroscopic).
    pub g: Matrix,
    /// Symmetric part of R (stiffness).
    pub k: Matrix,
    /// Skew part of R (circulatory).
    pub n: Matrix,
    /// ∂Q/∂u, or the identity without inputs (u = ΔQ).
    pub f: Matrix,
    /// State matrix, where symbolic.
    pub a: Option<Matrix>,
    /// Input matrix, where symbolic.
    pub b: Option<Matrix>,
    /// [∂y/∂q, ∂y/∂q̇].
    pub c_meas: Matrix,
    /// ∂y/∂u.
    pub d_meas: Matrix,
    /// Things the user should know (e.g. the reference is not an equilibrium).
    pub warnings: Vec<String>,
    /// For a model with `constraints`: the independent coordinates and velocities the
    /// matrices refer to, and the kinematic rows of the state equations.
    pub constrained: Option<ConstrainedLinear>,
}

/// The reference q_r(t), its inputs u_r(t), and q̇_r, q̈_r by differentiation (format
/// semantics 9), shared by both linearization routes.
pub(crate) fn reference_trajectory(lin: &Linearize, t: &str) -> (Vec<Atom>, Vec<Atom>, Vec<Atom>, Vec<Atom>) {
    let reference: Vec<Atom> = lin.point.iter().map(cas::to_atom).collect();
    let reference_inputs: Vec<Atom> = lin.inputs.iter().map(cas::to_atom).collect();
    let qd_r: Vec<Atom> = reference.iter().map(|x| simplify(&cas::d(x, t))).collect();
    let qdd_r: Vec<Atom> = qd_r.iter().map(|x| simplify(&cas::d(x, t))).collect();
    (reference, reference_inputs, qd_r, qdd_r)
}

/// Linearizes the equations of motion about the model's (or a given) reference.
pub fn derive(model: &Model, k: &Kinematics, eom: &Eom, lin: &Linearize) -> Linearized {
    let s = &k.symbols;
    let f = s.dof();
    let t = &s.t;
    let (reference, reference_inputs, qd_r, qdd_r) = reference_trajectory(lin, t);
    // The reference, split by kind of variable: a partial derivative by q at the
    // reference may take q̇, q̈, u at their reference values first (and vice versa),
    // which shrinks h before it is differentiated.
    let pos: Vec<(String, Atom)> = s.q.iter().cloned().zip(reference.iter().cloned()).collect();
    let mut rates: Vec<(String, Atom)> = s.qd.iter().cloned().zip(qd_r.iter().cloned()).collect();
    rates.extend(s.qdd.iter().cloned().zip(qdd_r.iter().cloned()));
    let ins: Vec<(String, Atom)> = model.inputs.iter().cloned().zip(reference_inputs.iter().cloned()).collect();
    let join = |parts: &[&[(String, Atom)]]| -> Vec<(String, Atom)> { parts.concat() };
    let at = join(&[&pos, &rates, &ins]);
    let here = |a: &Atom| simplify(&cas::subs(a, &at));
    let phi: Vec<Atom> = (0..f).map(|i| &eom.h[i] - &eom.q[i]).collect();
    let m_qdd: Vec<Atom> = (0..f).map(|i| crate::kinematics::dot(&eom.mass_matrix[i], &qdd_r)).collect();
    // P = ∂Φ/∂q̇ with q, u at the reference; R = ∂(Φ + M q̈_r)/∂q with q̇, q̈, u there.
    let not_pos = join(&[&rates, &ins]);
    let not_rates = join(&[&pos, &ins]);
    let phi_rates: Vec<Atom> = phi.iter().map(|x| cas::subs(x, &not_rates)).collect();
    let phi_pos: Vec<Atom> = (0..f).map(|i| cas::subs(&(&phi[i] + &m_qdd[i]), &not_pos)).collect();
    let jacobian = |xs: &[Atom], vars: &[String]| -> Matrix {
        xs.iter()
            .map(|x| {
                let deps = cas::depends_on(x, vars);
                (0..vars.len())
                    .map(|j| if deps.contains(&j) { here(&cas::d(x, &vars[j])) } else { Atom::new() })
                    .collect()
            })
            .collect()
    };
    let p = jacobian(&phi_rates, &s.qd);
    let r = jacobian(&phi_pos, &s.q);
    let m: Matrix = eom.mass_matrix.iter().map(|row| row.iter().map(here).collect()).collect();
    let fm: Matrix = if model.inputs.is_empty() {
        (0..f).map(|i| (0..f).map(|j| Atom::num(i64::from(i == j))).collect()).collect()
    } else {
        let not_ins = join(&[&pos, &rates]);
        let q_ins: Vec<Atom> = eom.q.iter().map(|x| cas::subs(x, &not_ins)).collect();
        jacobian(&q_ins, &model.inputs)
    };
    let residual: Vec<Atom> = (0..f).map(|i| here(&(&m_qdd[i] + &phi[i]))).collect();
    let (c, g) = split(&p);
    let (kk, n) = split(&r);
    let time_variant = [&m, &c, &g, &kk, &n, &fm].iter().any(|x| x.iter().flatten().any(|e| cas::contains(e, t)));
    let (a, b) = symbolic_state_space(&m, &c, &g, &kk, &n, &fm, None);
    let (c_meas, d_meas) = measurement(model, s, &here);
    let warnings = warnings(&s.q, &residual, &reference, t);
    Linearized {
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
        constrained: None,
    }
}

/// (symmetric part, skew part).
pub(crate) fn split(p: &Matrix) -> (Matrix, Matrix) {
    let f = p.len();
    let sym = (0..f).map(|i| (0..f).map(|j| simplify(&((&p[i][j] + &p[j][i]) / Atom::num(2)))).collect()).collect();
    let skew = (0..f).map(|i| (0..f).map(|j| simplify(&((&p[i][j] - &p[j][i]) / Atom::num(2)))).collect()).collect();
    (sym, skew)
}

/// The warning of a non-zero residual, one `name: value` per row (`rows` names them).
pub(crate) fn warnings(rows: &[String], residual: &[Atom], reference: &[Atom], t: &str) -> Vec<String> {
    let nonzero: Vec<String> = residual
        .iter()
        .enumerate()
        .filter(|(_, r)| !r.is_zero())
        .map(|(i, r)| format!("{}: {}", rows[i], cas::to_expr(r)))
        .collect();
    if nonzero.is_empty() {
        return vec![];
    }
    let what = if reference.iter().any(|x| cas::contains(x, t)) {
        "the reference trajectory is not a solution of the equations of motion"
    } else {
        "the reference point is not an equilibrium"
    };
    vec![format!("{what}; residual M q̈_r + h − Q ≠ 0 ({})", nonzero.join("; "))]
}

fn is_diagonal(m: &Matrix) -> bool {
    m.iter().enumerate().all(|(i, r)| r.iter().enumerate().all(|(j, x)| i == j || x.is_zero()))
}

/// M⁻¹ where it is short: diagonal M, or f ≤ 2 (adjugate over determinant).
fn short_inverse(m: &Matrix) -> Option<Matrix> {
    let f = m.len();
    if is_diagonal(m) {
        return Some(
            (0..f)
                .map(|i| (0..f).map(|j| if i == j { Atom::num(1) / &m[i][i] } else { Atom::new() }).collect())
                .collect(),
        );
    }
    if f == 2 {
        let det = simplify(&(&m[0][0] * &m[1][1] - &m[0][1] * &m[1][0]));
        let inv = |x: &Atom| x / &det;
        return Some(vec![vec![inv(&m[1][1]), inv(&-&m[0][1])], vec![inv(&-&m[1][0]), inv(&m[0][0])]]);
    }
    None
}

fn mul(a: &Matrix, b: &Matrix) -> Matrix {
    let cols = b.first().map_or(0, Vec::len);
    a.iter()
        .map(|row| {
            (0..cols)
                .map(|j| cas::cancel(&simplify(&row.iter().zip(b).fold(Atom::new(), |acc, (x, br)| acc + x * &br[j]))))
                .collect()
        })
        .collect()
}

fn add(a: &Matrix, b: &Matrix) -> Matrix {
    a.iter().zip(b).map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| x + y).collect()).collect()
}

/// A and B from M, C, G, K, N, F where M⁻¹ is short. `top` is the kinematic block
/// (E, T_s) of a constrained model, Δq̇_s = E Δq_s + T_s Δq̇_i; without it, Δq̇ = Δq̇
/// (E = 0, T_s = I).
pub(crate) fn symbolic_state_space(
    m: &Matrix,
    c: &Matrix,
    g: &Matrix,
    k: &Matrix,
    n: &Matrix,
    fm: &Matrix,
    top: Option<(&Matrix, &Matrix)>,
) -> (Option<Matrix>, Option<Matrix>) {
    let Some(minv) = short_inverse(m) else { return (None, None) };
    let f = m.len();
    let fs = k.first().map_or(f, Vec::len);
    let neg = |x: Matrix| -> Matrix {
        x.into_iter().map(|r| r.into_iter().map(|e| cas::cancel(&simplify(&-e))).collect()).collect()
    };
    let stiff = neg(mul(&minv, &add(k, n)));
    let damp = neg(mul(&minv, &add(c, g)));
    let inp = mul(&minv, fm);
    let zero = || Atom::new();
    let mut a = Vec::new();
    match top {
        Some((e, ts)) => {
            for i in 0..fs {
                a.push(e[i].iter().chain(&ts[i]).cloned().collect());
            }
        }
        None => {
            for i in 0..f {
                a.push((0..2 * f).map(|j| if j == f + i { Atom::num(1) } else { zero() }).collect());
            }
        }
    }
    for i in 0..f {
        a.push(stiff[i].iter().chain(&damp[i]).cloned().collect());
    }
    let m_in = fm.first().map_or(0, Vec::len);
    let mut b: Matrix = (0..fs).map(|_| vec![zero(); m_in]).collect();
    b.extend(inp);
    (Some(a), Some(b))
}

pub(crate) fn measurement(
    model: &Model,
    s: &crate::kinematics::Symbols,
    here: &dyn Fn(&Atom) -> Atom,
) -> (Matrix, Matrix) {
    let ys: Vec<Atom> = model.outputs.iter().map(|(_, e)| cas::to_atom(e)).collect();
    let c = ys.iter().map(|y| s.q.iter().chain(&s.qd).map(|v| here(&cas::d(y, v))).collect()).collect();
    let d = ys
        .iter()
        .map(|y| {
            if model.inputs.is_empty() {
                vec![Atom::new(); s.dof()]
            } else {
                model.inputs.iter().map(|u| here(&cas::d(y, u))).collect()
            }
        })
        .collect();
    (c, d)
}
