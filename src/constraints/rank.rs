//! The numeric rank of the constraint Jacobian A = [Φ_q; Ψ_q̇] (issue 24): redundant
//! rows, and the dependent names of `"dependent": "auto"`.
//!
//! - Redundant rows: at states on Φ = 0 (least-norm Newton steps in q from the fixed
//!   sample states), the rows of A are taken in order and each one is tested against
//!   the span of the independent ones before it (Gram–Schmidt on the normalised rows);
//!   a row that lies in that span at every such state is a combination of them, with
//!   the coefficients of a least-squares fit naming which.
//! - `"auto"`: Gaussian elimination of A with column pivoting (in each row the largest
//!   |entry| among the columns not chosen yet, ties to the lowest index) at the
//!   linearization reference, else at q = 0 (zero velocities, default parameters),
//!   else at the first sample state on Φ = 0 where no pivot is ~0. Holonomic rows pick
//!   coordinates (their velocities are dependent with them), nonholonomic rows pick
//!   velocities among the rest.

use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

use crate::evaluator::Evaluator;
use crate::model::{Model, Problem};

/// |pivot| below this times the row's largest |entry| counts as zero.
const PIVOT: f64 = 1e-9;
/// A normalised row whose part outside the span of the earlier rows is below this is
/// a combination of them.
const SPAN: f64 = 1e-8;

/// Φ and Ψ compiled once, with their Jacobians by forward differentiation.
pub(crate) struct Numeric {
    ev: Evaluator,
    /// Holonomic rows (the first outputs).
    nh: usize,
    f: usize,
    /// The slots of q then of q̇.
    wrt: Vec<usize>,
}

/// A choice of `"auto"`: the names (coordinates first, then velocities, each in
/// coordinate order) and where the elimination ran.
pub(crate) struct Choice {
    pub names: Vec<String>,
    pub at: String,
}

impl Numeric {
    /// Φ (in q, t) and Ψ (in q, q̇, t), written in `entries`.
    pub(crate) fn new(m: &Model, entries: &[(String, Atom)], phi: &[Atom], psi: &[Atom]) -> Result<Self, Problem> {
        let exprs: Vec<Atom> = phi.iter().chain(psi).cloned().collect();
        let ev = Evaluator::for_model(m, entries, &exprs)
            .map_err(|e| Problem::new("constraints", format!("the constraint Jacobian cannot be evaluated: {e}")))?;
        let f = m.dof();
        let wrt = (0..f).map(|j| ev.layout.q(j)).chain((0..f).map(|j| ev.layout.qd(j))).collect();
        Ok(Numeric { ev, nh: phi.len(), f, wrt })
    }

    /// Φ and A at `slots`.
    fn at(&self, slots: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let (v, jac) = self.ev.jacobian(slots, &self.wrt);
        let (f, w) = (self.f, self.wrt.len());
        let rows = v.len();
        let a = DMatrix::from_fn(rows, f, |i, j| if i < self.nh { jac[i * w + j] } else { jac[i * w + f + j] });
        (DVector::from_column_slice(&v[..self.nh]), a)
    }

    /// `slots` moved onto Φ = 0 by least-norm Newton steps in q (t fixed); `None` where
    /// Newton does not converge.
    fn onto_manifold(&self, mut slots: Vec<f64>) -> Option<Vec<f64>> {
        if self.nh == 0 {
            return Some(slots);
        }
        for _ in 0..40 {
            let (phi, a) = self.at(&slots);
            if phi.iter().any(|x| !x.is_finite()) || a.iter().any(|x| !x.is_finite()) {
                return None;
            }
            if phi.amax() < 1e-11 {
                return Some(slots);
            }
            let j = a.rows(0, self.nh).into_owned();
            let svd = j.svd(true, true);
            let eps = 1e-10 * svd.singular_values.max().max(1e-300);
            let step = svd.solve(&phi, eps).ok()?;
            for (k, x) in step.iter().enumerate() {
                slots[self.ev.layout.q(k)] -= x;
            }
        }
        None
    }

    /// The slots of the fixed sample states, moved onto Φ = 0 (those where Newton
    /// converges and A is finite).
    fn sample_slots(&self, m: &Model) -> Vec<(usize, Vec<f64>)> {
        let states = super::sample_states(m).into_iter().enumerate();
        let moved =
            states.filter_map(|(k, env)| Some((k, self.onto_manifold(super::slots(&self.ev.layout, m, &env))?)));
        moved.filter(|(_, s)| self.at(s).1.iter().all(|x| x.is_finite())).collect()
    }

    /// Problems at `constraints` for every row that is a combination of earlier rows at
    /// every sample state on Φ = 0; `labels` names the rows (in A's order).
    pub(crate) fn redundant(&self, m: &Model, labels: &[String]) -> Vec<Problem> {
        let states: Vec<Vec<f64>> = self.sample_slots(m).into_iter().map(|(_, s)| s).collect();
        let Some(first) = states.first() else { return Vec::new() };
        let mut found = dependent_rows(&self.at(first).1);
        for s in &states[1..] {
            let here = dependent_rows(&self.at(s).1);
            found.retain_mut(|(row, of)| match here.iter().find(|(r, _)| r == row) {
                Some((_, more)) => {
                    of.extend(more);
                    of.sort_unstable();
                    of.dedup();
                    true
                }
                None => false,
            });
        }
        let n = labels.len();
        let rank = n - found.len();
        found
            .iter()
            .map(|(row, of)| {
                let what = if of.is_empty() {
                    format!("the row {} has a zero Jacobian", labels[*row])
                } else {
                    let list: Vec<&str> = of.iter().map(|&k| labels[k].as_str()).collect();
                    format!("the row {} is a combination of {}", labels[*row], list.join(", "))
                };
                Problem::new(
                    "constraints",
                    format!(
                        "{what} at every sample state on Φ = 0 (the constraint Jacobian has rank {rank} for {n} rows): the rows are redundant"
                    ),
                )
                .hint("remove one of them: a redundant row constrains nothing more (name one dependent fewer)")
            })
            .collect()
    }

    /// The dependent names of `"dependent": "auto"`.
    pub(crate) fn choose(&self, m: &Model) -> Result<Choice, Vec<Problem>> {
        let layout = &self.ev.layout;
        let mut states: Vec<(String, Vec<f64>)> = match super::reference_env(m) {
            Some(env) => vec![("the linearization reference".into(), super::slots(layout, m, &env))],
            None => vec![("q = 0".into(), super::slots(layout, m, &crate::eval::Env::defaults(m)))],
        };
        let samples = self.sample_slots(m).into_iter();
        states.extend(samples.map(|(k, s)| (format!("the sample state {} (moved onto Φ = 0)", k + 1), s)));
        for (at, slots) in &states {
            let a = self.at(slots).1;
            let Some(columns) = a.iter().all(|x| x.is_finite()).then(|| pivot_columns(&a)).flatten() else { continue };
            if columns.len() >= self.f {
                let p = Problem::new(
                    "constraints.dependent",
                    format!("the {} constraint rows leave no independent velocity", columns.len()),
                )
                .hint("a constrained model needs more coordinates than independent constraints");
                return Err(vec![p]);
            }
            let mut coordinates: Vec<usize> = columns[..self.nh].to_vec();
            let mut velocities: Vec<usize> = columns[self.nh..].to_vec();
            coordinates.sort_unstable();
            velocities.sort_unstable();
            let names = coordinates
                .iter()
                .map(|&j| m.coordinates[j].clone())
                .chain(velocities.iter().map(|&j| Model::velocity(&m.coordinates[j])))
                .collect();
            return Ok(Choice { names, at: at.clone() });
        }
        Err(vec![Problem::new(
            "constraints.dependent",
            "`auto` finds no dependent names: the constraint Jacobian is singular at q = 0 (or the reference) and at every sample state",
        )
        .hint("name the dependent coordinates and velocities in a list")])
    }
}

/// The columns of a Gaussian elimination with column pivoting, one per row in row
/// order (largest |entry|, ties to the lowest index); `None` where a pivot is ~0.
pub(crate) fn pivot_columns(a: &DMatrix<f64>) -> Option<Vec<usize>> {
    let mut x = a.clone();
    let mut chosen: Vec<usize> = Vec::new();
    for r in 0..x.nrows() {
        let scale = a.row(r).amax();
        let free: Vec<usize> = (0..x.ncols()).filter(|j| !chosen.contains(j)).collect();
        let largest = free.iter().map(|&j| x[(r, j)].abs()).fold(0.0, f64::max);
        if !(largest > PIVOT * scale && largest > 0.0) {
            return None;
        }
        let p = *free.iter().find(|&&j| x[(r, j)].abs() >= largest * (1.0 - 1e-12)).expect("a largest entry");
        for below in r + 1..x.nrows() {
            let factor = x[(below, p)] / x[(r, p)];
            for j in 0..x.ncols() {
                x[(below, j)] -= factor * x[(r, j)];
            }
        }
        chosen.push(p);
    }
    Some(chosen)
}

/// The rows of `a` that lie in the span of the independent rows before them, each with
/// the rows of its combination (those with a coefficient that is not ~0).
pub(crate) fn dependent_rows(a: &DMatrix<f64>) -> Vec<(usize, Vec<usize>)> {
    let largest = (0..a.nrows()).map(|i| a.row(i).norm()).fold(0.0, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut independent: Vec<usize> = Vec::new();
    let mut out = Vec::new();
    for i in 0..a.nrows() {
        let row: DVector<f64> = a.row(i).transpose();
        let norm = row.norm();
        if norm <= 1e-12 * largest || norm == 0.0 {
            out.push((i, Vec::new()));
            continue;
        }
        let mut rest = &row / norm;
        for _ in 0..2 {
            for b in &basis {
                rest -= b * b.dot(&rest);
            }
        }
        if rest.norm() > SPAN {
            basis.push(rest.normalize());
            independent.push(i);
            continue;
        }
        // row = Σ c_k a_k: least squares on the independent rows.
        let b = DMatrix::from_fn(a.ncols(), independent.len(), |j, k| a[(independent[k], j)]);
        let c = b.svd(true, true).solve(&row, 1e-12).unwrap_or_else(|_| DVector::zeros(independent.len()));
        let of = independent
            .iter()
            .zip(c.iter())
            .filter(|(&k, c)| c.abs() * a.row(k).norm() > SPAN * norm)
            .map(|(&k, _)| k)
            .collect();
        out.push((i, of));
    }
    out
}

/// The source of every row of A, in its order: the `holonomic` strings, the
/// `coincide` components, the `rolling` contacts (those of `vanishing`, indices into
/// the generated holonomic rows, left out), the `nonholonomic` strings, the `rolling`
/// no-slip rows, the `velocity` rows.
pub(crate) fn labels(m: &Model, vanishing: &[usize]) -> Vec<String> {
    let c = m.constraints.as_ref().expect("a constrained model");
    let mut out: Vec<String> = (0..c.holonomic.len()).map(|i| format!("`constraints.holonomic[{i}]`")).collect();
    let mut generated = Vec::new();
    for (i, co) in c.coincide.iter().enumerate() {
        for &k in &co.components {
            generated.push(format!("`constraints.coincide[{i}]` component `{}`", ["x", "y", "z"][k]));
        }
    }
    generated.extend((0..c.rolling.len()).map(|i| format!("`constraints.rolling[{i}]` (contact on the plane)")));
    out.extend(generated.into_iter().enumerate().filter(|(k, _)| !vanishing.contains(k)).map(|(_, l)| l));
    out.extend((0..c.nonholonomic.len()).map(|i| format!("`constraints.nonholonomic[{i}]`")));
    for i in 0..c.rolling.len() {
        for t in ["t1", "t2"] {
            out.push(format!("`constraints.rolling[{i}]` (no slip along {t})"));
        }
    }
    out.extend((0..c.velocity.len()).map(|i| format!("`constraints.velocity[{i}]`")));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pivots_take_the_largest_entry_and_the_lowest_index_on_ties() {
        let a = DMatrix::from_row_slice(2, 3, &[1.0, -3.0, 3.0, 2.0, 1.0, 5.0]);
        // Row 0: |−3| = |3|, the lowest index 1; row 1 after elimination: [2 + 2/3, 0, 6].
        assert_eq!(pivot_columns(&a), Some(vec![1, 2]));
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(pivot_columns(&singular), None);
    }

    #[test]
    fn dependent_rows_name_their_combination() {
        let a = DMatrix::from_row_slice(4, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 2.0, 0.0, 2.0, 1.0, 1.0, 1.0]);
        assert_eq!(dependent_rows(&a), vec![(2, vec![0]), (3, vec![0, 1])]);
        let zero = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(dependent_rows(&zero), vec![(1, vec![])]);
    }
}
