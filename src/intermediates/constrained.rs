//! Constraints on the list of intermediates: the reduction of [`crate::constraints`]
//! (the same T, τ, M_r, h_r, Q_r and ν) with A_d inverted by elimination on named
//! entries instead of adj/det of expanded expressions, so that its cost grows
//! polynomially with the mechanism.
//!
//! - A = [Φ_q; Ψ_q̇] and a = [Φ_t; Ψ(q̇ = 0)], each entry named; the acceleration-level
//!   bias γ = d/dt(A q̇ + a) at q̈ = 0 through the list (forward mode, [`Tape::diff`]).
//! - A_d⁻¹ by Gauss–Jordan elimination on the entries, with the pivots a partial
//!   pivoting chooses at the linearization reference (or at a fixed sample state):
//!   O(k³) named entries for k dependent velocities, exact where those pivots do not
//!   vanish (near the state they were chosen at; the numeric checks of
//!   [`crate::constraints`] look at sample states and at the reference).
//! - T_d = −A_d⁻¹ A_i, τ_d = −A_d⁻¹ a, and q̈_d = T_d q̈_i − A_d⁻¹ γ, so the bias
//!   Ṫ q̇_i + τ̇ of the closed form is −A_d⁻¹ γ here (equal in value).
//! - Every entry that depends on a dependent velocity is copied once with q̇_d replaced
//!   by its entry T_d q̇_i + τ_d (suffix `_c`), so h_r stays on the list.
//! - Redundant rows and the names of `"dependent": "auto"` as on the expanded route
//!   (`constraints::dependent_names`, the rows evaluated through the list).

use std::collections::HashMap;

use symbolica::atom::{Atom, Symbol};

use super::mechanics::Output;
use super::tape::Tape;
use crate::cas;
use crate::constraints::{self, rows, Reduced};
use crate::evaluator::Evaluator;
use crate::kinematics::{Matrix, Symbols, M3, V3};
use crate::model::{Model, Problem, Site};

/// The reduced equations of `m` on `tape` (which gains the entries of the reduction);
/// `None` for a model without constraints.
pub fn derive(m: &Model, out: &mut Output) -> Result<Option<Reduced>, Vec<Problem>> {
    let Some(c) = &m.constraints else { return Ok(None) };
    let s = &out.kinematics.symbols.clone();
    let eom = &out.eom;
    let tape = &mut out.tape;
    let f = s.dof();
    let mut holonomic: Vec<Atom> = c.holonomic.iter().map(cas::to_atom).collect();
    let mut nonholonomic: Vec<Atom> = c.nonholonomic.iter().map(cas::to_atom).collect();
    let problems = constraints::nonlinear(s, &nonholonomic, &c.nonholonomic);
    if !problems.is_empty() {
        return Err(problems);
    }
    let generated =
        rows::rows(m, s, &mut OnTape { tape, sites: &out.sites, frames: &out.frames, points: m.points.len() });
    let entries: Vec<(String, Atom)> = tape.entries().map(|(n, d)| (n.to_string(), d.clone())).collect();
    let phi: Vec<Atom> = generated.holonomic.iter().map(|(x, _)| x.clone()).collect();
    let phi_paths: Vec<String> = generated.holonomic.iter().map(|(_, p)| p.clone()).collect();
    let psi: Vec<Atom> = generated.nonholonomic.iter().map(|(r, _)| rows::psi(s, r)).collect();
    let psi_paths: Vec<String> = generated.nonholonomic.iter().map(|(_, p)| p.clone()).collect();
    let vanishing = constraints::vanishing_rows(m, s, &entries, &phi);
    let mut problems = Vec::new();
    for (i, x) in phi.iter().enumerate() {
        if !vanishing.contains(&i) {
            holonomic.push(x.clone());
        }
    }
    let vanishing_paths: Vec<String> = vanishing.iter().map(|&i| phi_paths[i].clone()).collect();
    if !c.auto {
        let (_, _, holonomic_dependent) = constraints::indices(s, &c.dependent);
        problems.extend(constraints::check_counts(m, holonomic.len(), &holonomic_dependent, &vanishing_paths));
    }
    problems.extend(constraints::check_generated_reference(m, &entries, &phi, &phi_paths));
    problems.extend(constraints::check_generated_reference(m, &entries, &psi, &psi_paths));
    if !problems.is_empty() {
        return Err(problems);
    }
    let all: Vec<Atom> = nonholonomic.iter().chain(&psi).cloned().collect();
    let (dependent, choice) = constraints::dependent_names(m, &entries, &holonomic, &all, &vanishing)?;
    let (dependent_index, independent_index, holonomic_dependent) = constraints::indices(s, &dependent);
    let (mut jacobian, mut a) = velocity_form(tape, s, &holonomic, &nonholonomic);
    let h = holonomic.len();
    for (i, ((row, rest), _)) in generated.nonholonomic.iter().enumerate() {
        let r = h + nonholonomic.len() + i;
        jacobian.push(row.iter().zip(&s.q).map(|(x, q)| tape.bind(x.clone(), &format!("A{r}_{q}"))).collect());
        a.push(tape.bind(rest.clone(), &format!("a{r}")));
    }
    nonholonomic.extend(psi);
    let gamma = acceleration_bias(tape, s, &jacobian, &a);
    let a_d: Matrix = jacobian.iter().map(|r| dependent_index.iter().map(|&j| r[j].clone()).collect()).collect();
    let pivots = numeric_pivots(m, tape, &dependent, &a_d)?;
    let inv = invert(tape, &a_d, &pivots);

    // T, τ and the dependent velocities as entries.
    let k = dependent_index.len();
    let fi = independent_index.len();
    let mut t = vec![vec![Atom::new(); fi]; f];
    let mut tau = vec![Atom::new(); f];
    for (col, &i) in independent_index.iter().enumerate() {
        t[i][col] = Atom::num(1);
    }
    for (r, &d) in dependent_index.iter().enumerate() {
        for (col, &i) in independent_index.iter().enumerate() {
            let terms = (0..k).map(|j| -(&inv[r][j] * &jacobian[j][i])).collect();
            t[d][col] = tape.bind(cas::sum(terms), &format!("T_{}_{}", s.q[d], s.q[i]));
        }
        tau[d] = tape.bind(cas::sum((0..k).map(|j| -(&inv[r][j] * &a[j])).collect()), &format!("tau_{}", s.q[d]));
    }
    let mut map: HashMap<Symbol, Atom> = HashMap::new();
    for &d in &dependent_index {
        let terms = independent_index.iter().enumerate().map(|(col, &i)| &t[d][col] * cas::var(&s.qd[i]));
        let v = cas::sum(terms.chain(std::iter::once(tau[d].clone())).collect());
        let entry = tape.bind(v, &format!("{}_c", s.qd[d]));
        map.insert(cas::symbol(&s.qd[d]), entry);
    }
    copy_with_dependent_velocities(tape, s, &dependent_index, &mut map);
    let sub = |x: &Atom| cas::expand(&cas::subs_table(x, &map));

    // q̈ = T q̈_i + bias, bias_d = −A_d⁻¹ γ (dependent velocities replaced).
    let gamma: Vec<Atom> = gamma.iter().map(sub).collect();
    let mut bias = vec![Atom::new(); f];
    for (r, &d) in dependent_index.iter().enumerate() {
        let terms = (0..k).map(|j| -(&inv[r][j] * &gamma[j])).collect();
        bias[d] = tape.bind(cas::sum(terms), &format!("b_{}", s.q[d]));
    }
    // M T, then M_r = Tᵀ M T, h_r = Tᵀ (h + M bias), Q_r = Tᵀ Q.
    let mt: Matrix = (0..f)
        .map(|r| {
            (0..fi)
                .map(|col| {
                    let terms = (0..f).filter(|&j| !t[j][col].is_zero()).map(|j| &eom.mass_matrix[r][j] * &t[j][col]);
                    tape.bind(cas::sum(terms.collect()), &format!("MT_{r}_{col}"))
                })
                .collect()
        })
        .collect();
    let project = |v: &[Atom], col: usize| -> Atom {
        cas::expand(&cas::sum((0..f).filter(|&r| !t[r][col].is_zero()).map(|r| &t[r][col] * &v[r]).collect()))
    };
    let mut mass_matrix = vec![vec![Atom::new(); fi]; fi];
    for i in 0..fi {
        for j in i..fi {
            let column: Vec<Atom> = mt.iter().map(|row| row[j].clone()).collect();
            let x = project(&column, i);
            mass_matrix[j][i] = x.clone();
            mass_matrix[i][j] = x;
        }
    }
    let hb: Vec<Atom> = (0..f)
        .map(|r| {
            let mb = (0..f).filter(|&j| !bias[j].is_zero()).map(|j| &eom.mass_matrix[r][j] * &bias[j]);
            let x = sub(&eom.h[r]) + cas::sum(mb.collect());
            tape.bind(x, &format!("hb_{}", s.q[r]))
        })
        .collect();
    let qs: Vec<Atom> = eom.q.iter().map(sub).collect();
    let h: Vec<Atom> = (0..fi).map(|col| project(&hb, col)).collect();
    let q: Vec<Atom> = (0..fi).map(|col| project(&qs, col)).collect();

    // ν = A_d⁻ᵀ (M q̈ + h − Q)_d with q̈ = T q̈_i + bias (M bias is in hb).
    let qdd: Vec<Atom> = (0..f)
        .map(|r| {
            let terms = independent_index.iter().enumerate().map(|(col, &i)| &t[r][col] * cas::var(&s.qdd[i]));
            cas::sum(terms.collect())
        })
        .collect();
    let residual: Vec<Atom> = dependent_index
        .iter()
        .map(|&d| {
            let mq = (0..f).filter(|&j| !qdd[j].is_zero()).map(|j| &eom.mass_matrix[d][j] * &qdd[j]);
            cas::sum(mq.collect()) + &hb[d] - &qs[d]
        })
        .collect();
    let forces: Vec<Atom> =
        (0..k).map(|j| cas::expand(&cas::sum((0..k).map(|r| &inv[r][j] * &residual[r]).collect()))).collect();
    Ok(Some(Reduced {
        holonomic_jacobian: jacobian[..holonomic.len()].to_vec(),
        holonomic,
        nonholonomic,
        dependent,
        choice,
        holonomic_dependent,
        independent_velocities: independent_index.iter().map(|&i| s.qd[i].clone()).collect(),
        dependent_index,
        independent_index,
        jacobian,
        t,
        tau,
        bias,
        mass_matrix,
        h,
        q,
        forces,
    }))
}

/// The kinematics on the list, for [`rows::rows`].
struct OnTape<'a> {
    tape: &'a mut Tape,
    sites: &'a [(V3, Vec<V3>, V3)],
    frames: &'a [(M3, Vec<V3>, V3)],
    points: usize,
}

impl rows::Geometry for OnTape<'_> {
    fn point(&mut self, site: Site) -> (V3, Vec<V3>, V3) {
        match site {
            Site::Point(i) => self.sites[i].clone(),
            Site::Body(i) => self.sites[self.points + i].clone(),
        }
    }

    fn frame(&mut self, frame: usize) -> (M3, Vec<V3>, V3) {
        self.frames[frame].clone()
    }

    fn name(&mut self, a: Atom, name: &str) -> Atom {
        self.tape.bind(a, name)
    }
}

/// A = [Φ_q; Ψ_q̇] and a = [Φ_t; Ψ(q̇ = 0)] through the list, non-trivial entries named.
fn velocity_form(tape: &mut Tape, s: &Symbols, phi: &[Atom], psi: &[Atom]) -> (Matrix, Vec<Atom>) {
    let f = s.dof();
    let zero: Vec<(String, Atom)> = s.qd.iter().map(|v| (v.clone(), Atom::new())).collect();
    let t = tape.var(&s.t);
    let mut rows = Vec::new();
    let mut a = Vec::new();
    for (r, e) in phi.iter().enumerate() {
        let row = (0..f)
            .map(|j| {
                let x = tape.diff(e, tape.var(&s.q[j]));
                tape.bind(x, &format!("A{r}_{}", s.q[j]))
            })
            .collect();
        rows.push(row);
        let x = tape.diff(e, t);
        a.push(tape.bind(x, &format!("a{r}")));
    }
    for (i, e) in psi.iter().enumerate() {
        let r = phi.len() + i;
        let row = (0..f)
            .map(|j| {
                let x = tape.diff(e, tape.var(&s.qd[j]));
                tape.bind(x, &format!("A{r}_{}", s.q[j]))
            })
            .collect();
        rows.push(row);
        a.push(tape.bind(cas::subs(e, &zero), &format!("a{r}")));
    }
    (rows, a)
}

/// γ = d/dt(A q̇ + a) at q̈ = 0, one per row: A q̈ + γ = 0 along every motion.
fn acceleration_bias(tape: &mut Tape, s: &Symbols, jac: &Matrix, a: &[Atom]) -> Vec<Atom> {
    let f = s.dof();
    let t = tape.var(&s.t);
    jac.iter()
        .zip(a)
        .enumerate()
        .map(|(r, (row, a))| {
            let v = cas::sum((0..f).map(|j| &row[j] * cas::var(&s.qd[j])).chain([a.clone()]).collect());
            let mut terms = vec![tape.diff(&v, t)];
            for j in 0..f {
                terms.push(tape.diff(&v, tape.var(&s.q[j])) * cas::var(&s.qd[j]));
            }
            tape.bind(cas::sum(terms), &format!("gamma{r}"))
        })
        .collect()
}

/// The row order of a partially pivoted elimination of A_d at the reference (else at
/// q = 0, else at the first regular sample state); errors where A_d is singular at every sample state or at
/// the reference.
fn numeric_pivots(m: &Model, tape: &Tape, dependent: &[String], a_d: &Matrix) -> Result<Vec<usize>, Vec<Problem>> {
    let k = a_d.len();
    let entries: Vec<(String, Atom)> = tape.entries().map(|(n, d)| (n.to_string(), d.clone())).collect();
    let flat: Vec<Atom> = a_d.iter().flatten().cloned().collect();
    let ev = Evaluator::for_model(m, &entries, &flat)
        .map_err(|e| vec![Problem::new("constraints", format!("the constraint Jacobian cannot be evaluated: {e}"))])?;
    let values = |env: &crate::eval::Env| -> nalgebra::DMatrix<f64> {
        let v = ev.values(&constraints::slots(&ev.layout, m, env));
        nalgebra::DMatrix::from_row_slice(k, k, &v)
    };
    let regular = |x: &nalgebra::DMatrix<f64>| {
        let scale = x.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
        let d = x.clone().lu().determinant() / scale.powi(k as i32);
        d.is_finite() && d.abs() > 1e-12
    };
    let samples: Vec<nalgebra::DMatrix<f64>> = constraints::sample_states(m).iter().map(values).collect();
    if !samples.iter().any(regular) {
        return Err(vec![constraints::singular_everywhere(dependent)]);
    }
    let at = match constraints::reference_env(m) {
        Some(env) => {
            let x = values(&env);
            if !regular(&x) {
                return Err(vec![constraints::singular_at_reference(dependent)]);
            }
            x
        }
        // Without a reference: at q = 0 (where a mechanism is usually written and
        // started) if A_d is regular there, else at the first regular sample state.
        None => {
            let zero = values(&crate::eval::Env::defaults(m));
            if regular(&zero) {
                zero
            } else {
                samples.into_iter().find(regular).expect("a regular sample")
            }
        }
    };
    Ok(pivot_order(at))
}

/// The row order of a partially pivoted elimination of `x` (at each column the largest
/// remaining entry).
pub(crate) fn pivot_order(mut x: nalgebra::DMatrix<f64>) -> Vec<usize> {
    let k = x.nrows();
    let mut order: Vec<usize> = (0..k).collect();
    for col in 0..k {
        let p = (col..k).max_by(|&i, &j| x[(i, col)].abs().total_cmp(&x[(j, col)].abs())).expect("a row");
        x.swap_rows(col, p);
        order.swap(col, p);
        for r in col + 1..k {
            let factor = x[(r, col)] / x[(col, col)];
            for c in col..k {
                x[(r, c)] -= factor * x[(col, c)];
            }
        }
    }
    order
}

/// A⁻¹ by Gauss–Jordan elimination on entries, rows taken in `order`.
pub(crate) fn invert(tape: &mut Tape, a: &Matrix, order: &[usize]) -> Matrix {
    let k = a.len();
    let mut m: Matrix = order.iter().map(|&r| a[r].clone()).collect();
    // The right-hand side is the identity with the same rows swapped.
    let mut inv: Matrix = order.iter().map(|&r| (0..k).map(|c| Atom::num(i64::from(r == c))).collect()).collect();
    for col in 0..k {
        let reciprocal = tape.bind(Atom::num(1) / &m[col][col], &format!("piv{col}"));
        for c in col + 1..k {
            m[col][c] = tape.bind(&m[col][c] * &reciprocal, &format!("U{col}_{c}"));
        }
        for c in 0..k {
            inv[col][c] = tape.bind(&inv[col][c] * &reciprocal, &format!("Ainv{col}_{c}"));
        }
        for r in (0..k).filter(|&r| r != col) {
            let factor = m[r][col].clone();
            if factor.is_zero() {
                continue;
            }
            for c in col + 1..k {
                if !m[col][c].is_zero() {
                    m[r][c] = tape.bind(&m[r][c] - &factor * &m[col][c], &format!("U{r}_{c}"));
                }
            }
            for c in 0..k {
                if !inv[col][c].is_zero() {
                    inv[r][c] = tape.bind(&inv[r][c] - &factor * &inv[col][c], &format!("Ainv{r}_{c}"));
                }
            }
        }
    }
    inv
}

/// Copies every entry that depends on a dependent velocity with those velocities (and
/// earlier copies) replaced from `map`; `map` gains the copies.
fn copy_with_dependent_velocities(tape: &mut Tape, s: &Symbols, dependent: &[usize], map: &mut HashMap<Symbol, Atom>) {
    let vars: Vec<usize> = dependent.iter().map(|&d| tape.var(&s.qd[d])).collect();
    let end = tape.len();
    for i in 0..end {
        if !vars.iter().any(|&v| tape.deps(i).contains(v)) {
            continue;
        }
        let def = cas::subs_table(tape.def(i), map);
        let name = format!("{}_c", tape.name(i));
        let copy = tape.bind(def, &name);
        map.insert(tape.symbol(i), copy);
    }
}
