//! State space and vibration analysis with the parameter defaults at t = 0 (notes
//! 3.157–3.177, ch. 4–5): A, B, discrete-time A_dis, B_dis, poles, stability, natural
//! frequencies and damping ratios per pole pair, undamped modes K φ = ω² M φ.

pub mod numeric;

use std::collections::HashMap;

use nalgebra::DMatrix;

use crate::cas;
use crate::eval::Env;
use crate::evaluator::{Program, Source};
use crate::expr::Expr;
use crate::kinematics::Matrix;
use crate::linearize::Linearized;
use crate::model::Model;
use numeric::{Modes, Pole, PolePair};

/// The numeric linear model and its analysis.
#[derive(Clone, Debug)]
pub struct Numeric {
    /// M, C, G, K, N, F with the defaults at t = 0.
    pub matrices: Vec<(&'static str, DMatrix<f64>)>,
    /// A and B, when M is regular.
    pub state_space: Option<(DMatrix<f64>, DMatrix<f64>)>,
    /// Eigenvalues of A.
    pub poles: Vec<Pole>,
    /// No pole with positive real part.
    pub stable: bool,
    /// One per complex-conjugate pair, ascending frequency.
    pub pairs: Vec<PolePair>,
    /// Undamped modes, when M is positive definite.
    pub modes: Option<Modes>,
    /// (Δt, A_dis, B_dis) when a time step was asked for.
    pub discrete: Option<(f64, DMatrix<f64>, DMatrix<f64>)>,
    /// What could not be computed, and why.
    pub warnings: Vec<String>,
}

/// Evaluates a symbolic matrix with the values of `env`, by the compiled evaluator
/// ([`crate::evaluator::Program`]); NaN where an entry has no value.
pub fn evaluate(env: &Env, m: &Matrix) -> DMatrix<f64> {
    evaluate_on(env, &[], m)
}

/// [`evaluate`] of a matrix written in named intermediates (each an [`Expr`]).
pub fn evaluate_on(env: &Env, intermediates: &[(String, Expr)], m: &Matrix) -> DMatrix<f64> {
    let rows = m.len();
    let cols = m.first().map_or(0, Vec::len);
    let symbols: HashMap<String, Source> = env.0.iter().map(|(k, v)| (k.clone(), Source::Const(*v))).collect();
    let exprs: Vec<Expr> = m.iter().flatten().map(cas::to_expr).collect();
    match Program::compile_on(intermediates, &exprs, &symbols) {
        Ok(p) => {
            let mut out = vec![0.0; exprs.len()];
            p.eval(&[], &mut out);
            DMatrix::from_row_slice(rows, cols, &out)
        }
        // A symbol without a value: each entry on its own, NaN where it has none.
        Err(_) => DMatrix::from_fn(rows, cols, |i, j| env.num(&m[i][j])),
    }
}

/// Every matrix of `all` by one compiled program; `None` where a symbol has no value
/// (then [`evaluate_on`] takes each matrix, entry by entry where needed).
fn evaluate_all(env: &Env, intermediates: &[(String, Expr)], all: &[&Matrix]) -> Option<Vec<DMatrix<f64>>> {
    let symbols: HashMap<String, Source> = env.0.iter().map(|(k, v)| (k.clone(), Source::Const(*v))).collect();
    let exprs: Vec<Expr> = all.iter().flat_map(|m| m.iter().flatten().map(cas::to_expr)).collect();
    let p = Program::compile_on(intermediates, &exprs, &symbols).ok()?;
    let mut out = vec![0.0; exprs.len()];
    p.eval(&[], &mut out);
    let mut at = 0;
    Some(
        all.iter()
            .map(|m| {
                let (rows, cols) = (m.len(), m.first().map_or(0, Vec::len));
                let d = DMatrix::from_row_slice(rows, cols, &out[at..at + rows * cols]);
                at += rows * cols;
                d
            })
            .collect(),
    )
}

/// The numeric section for a linearization; `dt` adds the discrete-time matrices.
pub fn derive(model: &Model, l: &Linearized, dt: Option<f64>) -> Numeric {
    derive_on(model, &[], l, dt)
}

/// [`derive()`] of a linear model written in the named `intermediates`.
pub fn derive_on(
    model: &Model,
    intermediates: &[(String, symbolica::atom::Atom)],
    l: &Linearized,
    dt: Option<f64>,
) -> Numeric {
    let env = Env::defaults(model);
    let named: Vec<(String, Expr)> = intermediates.iter().map(|(n, a)| (n.clone(), cas::to_expr(a))).collect();
    let mut all: Vec<&Matrix> = vec![&l.m, &l.c, &l.g, &l.k, &l.n, &l.f];
    if let Some(cl) = &l.constrained {
        all.extend([&cl.position_rates, &cl.velocity_map]);
    }
    // Written in entries: one program for every matrix (the entries' closure compiled
    // once, not once per matrix).
    let mut values = if named.is_empty() { None } else { evaluate_all(&env, &named, &all) }
        .unwrap_or_else(|| all.iter().map(|m| evaluate_on(&env, &named, m)).collect())
        .into_iter();
    let mut next = || values.next().expect("one value per matrix");
    let (m, c, g, k, n, f) = (next(), next(), next(), next(), next(), next());
    let mut warnings = Vec::new();
    let solved = match &l.constrained {
        None => numeric::state_space(&m, &c, &g, &k, &n, &f),
        Some(_) => {
            let (e, ts) = (next(), next());
            numeric::constrained_state_space(&m, &c, &g, &k, &n, &f, &e, &ts)
        }
    };
    let state_space = match solved {
        Ok(ab) => Some(ab),
        Err(e) => {
            warnings.push(format!("no state space form: {e}"));
            None
        }
    };
    let poles = state_space.as_ref().map(|(a, _)| numeric::poles(a)).unwrap_or_default();
    let nonholonomic = l.constrained.as_ref().is_some_and(|cl| cl.positions.len() != cl.velocities.len());
    let modes = if nonholonomic {
        warnings.push(
            "no modes: with nonholonomic constraints the linear model has more positions than velocities; the poles are those of A"
                .to_string(),
        );
        None
    } else {
        match numeric::modes(&m, &k) {
            Ok(md) => Some(md),
            Err(e) => {
                warnings.push(format!("no modes: {e}"));
                None
            }
        }
    };
    let discrete = match (dt, &state_space) {
        (Some(dt), Some((a, b))) => {
            let (ad, bd) = numeric::discretize(a, b, dt);
            Some((dt, ad, bd))
        }
        _ => None,
    };
    Numeric {
        stable: numeric::is_stable(&poles),
        pairs: numeric::pole_pairs(&poles),
        matrices: vec![("M", m), ("C", c), ("G", g), ("K", k), ("N", n), ("F", f)],
        state_space,
        poles,
        modes,
        discrete,
        warnings,
    }
}
