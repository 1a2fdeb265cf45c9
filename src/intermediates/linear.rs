//! Linearization on intermediates (notes 3.149–3.156): every intermediate is evaluated
//! at the reference together with its partial derivatives by q and q̇ (forward mode
//! over the list, sparse), so the matrices M, C, G, K, N, F come out as expressions
//! in t and the parameters only, with no intermediate left in them.

use std::collections::HashMap;

use symbolica::atom::{Atom, Symbol};

use super::tape::Tape;
use crate::cas;
use crate::kinematics::{Kinematics, Matrix, Symbols};
use crate::lagrange::Eom;
use crate::linearize::{self, Linearized};
use crate::model::{Linearize, Model};
use crate::simplify::simplify;

/// A value at the reference and its non-zero partial derivatives by the variables
/// (q by index j, q̇ by f + j).
#[derive(Clone, Default)]
struct Dual {
    value: Atom,
    tangent: HashMap<usize, Atom>,
}

/// Every entry of a list at a reference, with its partial derivatives by q (index j),
/// q̇ (f + j) and the inputs (2f + k).
pub struct Reference<'a> {
    tape: &'a Tape,
    /// Values of model symbols and of the entries seen so far.
    values: HashMap<Symbol, Atom>,
    /// Tangent variables: q and q̇ symbols → index.
    vars: HashMap<Symbol, usize>,
    duals: Vec<Dual>,
}

impl<'a> Reference<'a> {
    /// The entries of `tape` at the reference q, q̇, q̈ and inputs (expressions in t and
    /// the parameters).
    pub fn new(model: &Model, tape: &'a Tape, s: &Symbols, at: &Values) -> Reference<'a> {
        let mut r = Reference::start(model, tape, s, at);
        for (name, def) in tape.entries() {
            let d = r.dual(def);
            r.values.insert(cas::symbol(name), d.value.clone());
            r.duals.push(d);
        }
        r
    }

    /// The reference's values of the model's symbols, no entry evaluated yet.
    fn start(model: &Model, tape: &'a Tape, s: &Symbols, at: &Values) -> Reference<'a> {
        let f = s.dof();
        let mut values = HashMap::new();
        let mut vars = HashMap::new();
        for j in 0..f {
            values.insert(cas::symbol(&s.q[j]), at.q[j].clone());
            values.insert(cas::symbol(&s.qd[j]), at.qd[j].clone());
            values.insert(cas::symbol(&s.qdd[j]), at.qdd[j].clone());
            vars.insert(cas::symbol(&s.q[j]), j);
            vars.insert(cas::symbol(&s.qd[j]), f + j);
        }
        for (k, (u, r)) in model.inputs.iter().zip(&at.inputs).enumerate() {
            values.insert(cas::symbol(u), r.clone());
            vars.insert(cas::symbol(u), 2 * f + k);
        }
        Reference { tape, values, vars, duals: Vec::with_capacity(tape.len()) }
    }

    /// [`Reference::new`] with every value and partial derivative of an entry itself an
    /// entry of `named` (suffix `_r`), so that nothing is expanded: for references at
    /// which the values are long expressions in the parameters (a constrained mechanism
    /// off its zero configuration).
    pub fn named(model: &Model, tape: &'a Tape, s: &Symbols, at: &Values, named: &mut Tape) -> Reference<'a> {
        let mut r = Reference::start(model, tape, s, at);
        let var_names: Vec<String> = s.q.iter().chain(&s.qd).chain(&model.inputs).cloned().collect();
        for (name, def) in tape.entries() {
            let d = r.dual(def);
            let value = named.bind(d.value, &format!("{name}_r"));
            let mut keys: Vec<usize> = d.tangent.keys().copied().collect();
            keys.sort_unstable();
            let tangent = keys
                .into_iter()
                .map(|k| (k, named.bind(d.tangent[&k].clone(), &format!("d{name}_d{}_r", var_names[k]))))
                .filter(|(_, t)| !t.is_zero())
                .collect();
            r.values.insert(cas::symbol(name), value.clone());
            r.duals.push(Dual { value, tangent });
        }
        r
    }

    /// The value of `a` at the reference, simplified.
    pub fn value(&self, a: &Atom) -> Atom {
        simplify(&cas::subs_table(a, &self.values))
    }

    /// ∂a/∂v at the reference for a q, q̇ or input `v`, simplified.
    pub fn partial(&self, a: &Atom, v: &str) -> Atom {
        let Some(&k) = self.vars.get(&cas::symbol(v)) else { return Atom::new() };
        self.dual(a).tangent.get(&k).map_or_else(Atom::new, simplify)
    }

    fn dual(&self, a: &Atom) -> Dual {
        let value = cas::expand(&cas::subs_table(a, &self.values));
        let mut tangent: HashMap<usize, Vec<Atom>> = HashMap::new();
        for s in cas::symbols_in(a) {
            let inner: Vec<(usize, Atom)> = if let Some(&v) = self.vars.get(&s) {
                vec![(v, Atom::num(1))]
            } else if let Some(i) = self.tape.entry_of(s) {
                self.duals[i].tangent.iter().map(|(k, t)| (*k, t.clone())).collect()
            } else {
                continue;
            };
            if inner.is_empty() {
                continue;
            }
            let coef = cas::expand(&cas::subs_table(&cas::d_symbol(a, s), &self.values));
            if coef.is_zero() {
                continue;
            }
            for (k, t) in inner {
                tangent.entry(k).or_default().push(&coef * t);
            }
        }
        let tangent =
            tangent.into_iter().map(|(k, ts)| (k, cas::expand(&cas::sum(ts)))).filter(|(_, t)| !t.is_zero()).collect();
        Dual { value, tangent }
    }
}

/// A reference state: q, q̇, q̈ and the inputs (expressions in t and the parameters).
pub struct Values {
    /// q.
    pub q: Vec<Atom>,
    /// q̇.
    pub qd: Vec<Atom>,
    /// q̈.
    pub qdd: Vec<Atom>,
    /// u.
    pub inputs: Vec<Atom>,
}

/// The linear model of reduced equations `r` on `tape` (constraints on intermediates),
/// and the list of the reference's values and partial derivatives that it is written in
/// (to be appended to `tape`'s entries).
pub fn constrained(
    model: &Model,
    tape: &Tape,
    s: &Symbols,
    r: &crate::constraints::Reduced,
    lin: &Linearize,
) -> Result<(Linearized, Tape), Vec<crate::model::Problem>> {
    let (q, inputs, qd, qdd) = linearize::reference_trajectory(lin, &s.t);
    let taken = tape.entries().map(|(n, _)| n.to_string()).chain(model.parameters.iter().map(|(n, _)| n.clone()));
    let mut named = Tape::new(s, taken.chain(model.inputs.iter().cloned()));
    let reference = Reference::named(model, tape, s, &Values { q, qd, qdd, inputs }, &mut named);
    let here = |a: &Atom| reference.value(a);
    let deriv = |a: &Atom, v: &str| reference.partial(a, v);
    // W = T at the reference (A_d⁻¹ is already eliminated on the list); with
    // nonholonomic rows W = −Φ_{q,d}⁻¹ Φ_{q,s} at the reference, on named entries for
    // more than CLOSED_TANGENT dependent coordinates, else by adj/det.
    let w = match linearize::constrained::tangent_of_velocity_transform(r, &here) {
        Some(w) => Some(w),
        None => tangent_on_entries(model, s, r, &here, &mut named)?,
    };
    let mut l = linearize::constrained::derive_with(model, s, r, lin, &here, &deriv, w)?;
    drop(reference);
    numeric_residual(model, tape, &named, &mut l);
    l.time_variant |= reads_time(&l, tape, &named, &s.t);
    Ok((l, named))
}

/// Up to this many holonomic dependent coordinates, W at the reference of a model with
/// nonholonomic rows comes by adj/det (short closed forms: the bicycle's one); above it
/// by Gauss–Jordan elimination on named entries.
const CLOSED_TANGENT: usize = 2;

/// W = −Φ_{q,d}⁻¹ Φ_{q,s} at the reference, Φ_{q,d} eliminated on `named` with the rows
/// a partial pivoting takes at the parameters' defaults and t = 0; `None` for small
/// blocks (the caller's adj/det).
fn tangent_on_entries(
    model: &Model,
    s: &Symbols,
    r: &crate::constraints::Reduced,
    here: &dyn Fn(&Atom) -> Atom,
    named: &mut Tape,
) -> Result<Option<Matrix>, Vec<crate::model::Problem>> {
    let dependent = &r.holonomic_dependent;
    let k = dependent.len();
    if k <= CLOSED_TANGENT {
        return Ok(None);
    }
    let f = s.dof();
    let positions: Vec<usize> = (0..f).filter(|i| !dependent.contains(i)).collect();
    let jac: Matrix = r.holonomic_jacobian.iter().map(|row| row.iter().map(here).collect()).collect();
    let a_d: Matrix = jac.iter().map(|row| dependent.iter().map(|&j| row[j].clone()).collect()).collect();
    let singular = || vec![linearize::constrained::singular(&s.q, dependent)];
    let order = reference_pivots(model, named, &a_d).ok_or_else(singular)?;
    let inv = super::constrained::invert(named, &a_d, &order);
    let mut w = vec![vec![Atom::new(); positions.len()]; f];
    for (c, &i) in positions.iter().enumerate() {
        w[i][c] = Atom::num(1);
    }
    for (row, &d) in dependent.iter().enumerate() {
        for (c, &i) in positions.iter().enumerate() {
            let terms = (0..k).map(|m| -(&inv[row][m] * &jac[m][i])).collect();
            w[d][c] = named.bind(cas::sum(terms), &format!("W_{}_{}", s.q[d], s.q[i]));
        }
    }
    Ok(Some(w))
}

/// The row order of a partially pivoted elimination of `a` (entries of `named`) at the
/// parameters' defaults and t = 0; `None` where it is singular there.
fn reference_pivots(model: &Model, named: &Tape, a: &Matrix) -> Option<Vec<usize>> {
    let k = a.len();
    let entries: Vec<(String, Atom)> = named.entries().map(|(n, d)| (n.to_string(), d.clone())).collect();
    let flat: Vec<Atom> = a.iter().flatten().cloned().collect();
    let ev = crate::evaluator::Evaluator::for_model(model, &entries, &flat).ok()?;
    let x = nalgebra::DMatrix::from_row_slice(k, k, &ev.values(&ev.layout.defaults(model)));
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let det = x.clone().lu().determinant() / scale.powi(k as i32);
    (det.is_finite() && det.abs() > 1e-12).then(|| super::constrained::pivot_order(x))
}

/// Whether the matrices of a linear model written in named entries depend on t through
/// them (a reference that moves with time: its values are entries of t): the generated
/// `linear_coefficients` then takes t.
fn reads_time(l: &Linearized, tape: &Tape, named: &Tape, t: &str) -> bool {
    let mut timed: std::collections::HashSet<Symbol> = std::collections::HashSet::new();
    let t = cas::symbol(t);
    for (name, def) in tape.entries().chain(named.entries()) {
        if cas::symbols_in(def).iter().any(|x| *x == t || timed.contains(x)) {
            timed.insert(cas::symbol(name));
        }
    }
    let mut matrices = vec![&l.m, &l.c, &l.g, &l.k, &l.n, &l.f];
    if let Some(c) = &l.constrained {
        matrices.extend([&c.tangent, &c.velocity_map, &c.position_rates]);
    }
    matrices
        .iter()
        .flat_map(|m| m.iter().flatten())
        .any(|e| cas::symbols_in(e).iter().any(|x| *x == t || timed.contains(x)))
}

/// The residual of a linear model written in named entries is judged by its value at
/// the parameters' defaults (and t = 0), not by its form: the warning of
/// [`linearize::warnings`] is kept, with the values, only where they are not zero.
fn numeric_residual(model: &Model, tape: &Tape, named: &Tape, l: &mut Linearized) {
    let Some(i) = l.warnings.iter().position(|w| w.contains("residual M q̈_r + h − Q")) else { return };
    let entries: Vec<(String, Atom)> =
        tape.entries().chain(named.entries()).map(|(n, d)| (n.to_string(), d.clone())).collect();
    let Ok(ev) = crate::evaluator::Evaluator::for_model(model, &entries, &l.residual) else { return };
    let values = ev.values(&ev.layout.defaults(model));
    let rows = l.constrained.as_ref().map_or(&l.coordinates, |c| &c.velocities);
    let nonzero: Vec<String> = values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_nan() || v.abs() > 1e-9)
        .map(|(k, v)| format!("{}: {v:.6e}", rows[k]))
        .collect();
    if nonzero.is_empty() {
        l.warnings.remove(i);
    } else {
        let head = l.warnings[i].split(';').next().unwrap_or_default().to_string();
        l.warnings[i] =
            format!("{head}; residual M q̈_r + h − Q ≠ 0 at the parameters' defaults ({})", nonzero.join("; "));
    }
}

/// The linear model about `lin`, from M, h, Q on the intermediates of `tape`.
pub fn derive(model: &Model, tape: &Tape, k: &Kinematics, eom: &Eom, lin: &Linearize) -> Linearized {
    let s = &k.symbols;
    let f = s.dof();
    let t = &s.t;
    let (reference, reference_inputs, qd_r, qdd_r) = linearize::reference_trajectory(lin, t);
    let at = Values { q: reference.clone(), qd: qd_r, qdd: qdd_r.clone(), inputs: reference_inputs.clone() };
    let r = Reference::new(model, tape, s, &at);
    let here = |a: &Atom| r.value(a);
    let m_ref: Matrix = eom.mass_matrix.iter().map(|row| row.iter().map(here).collect()).collect();
    let mut p: Matrix = vec![vec![Atom::new(); f]; f];
    let mut rr: Matrix = vec![vec![Atom::new(); f]; f];
    let mut residual = Vec::with_capacity(f);
    for i in 0..f {
        let m_qdd = crate::kinematics::dot(&eom.mass_matrix[i], &qdd_r);
        let phi = &eom.h[i] - &eom.q[i] + m_qdd;
        let d = r.dual(&phi);
        residual.push(simplify(&d.value));
        for (kk, v) in d.tangent {
            let v = simplify(&v);
            if kk < f {
                rr[i][kk] = v;
            } else if kk < 2 * f {
                p[i][kk - f] = v;
            }
        }
    }
    let fm: Matrix = if model.inputs.is_empty() {
        (0..f).map(|i| (0..f).map(|j| Atom::num(i64::from(i == j))).collect()).collect()
    } else {
        eom.q.iter().map(|q| model.inputs.iter().map(|u| here(&cas::d(q, u))).collect()).collect()
    };
    let (c, g) = linearize::split(&p);
    let (kk, n) = linearize::split(&rr);
    let time_variant = [&m_ref, &c, &g, &kk, &n, &fm].iter().any(|x| x.iter().flatten().any(|e| cas::contains(e, t)));
    let (a, b) = linearize::symbolic_state_space(&m_ref, &c, &g, &kk, &n, &fm, None);
    let (c_meas, d_meas) = linearize::measurement(model, s, &here);
    let warnings = linearize::warnings(&s.q, &residual, &reference, t);
    Linearized {
        coordinates: s.q.clone(),
        inputs: model.inputs.clone(),
        reference,
        reference_inputs,
        time_variant,
        residual,
        m: m_ref,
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
