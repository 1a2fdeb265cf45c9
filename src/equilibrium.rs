//! Static equilibria found numerically: q* with h(q*, 0, t) = Q(q*, 0, t, u), i.e.
//! M q̈ + h = Q at rest (notes 3.148), at t = 0 with the parameter defaults and the
//! inputs at their reference values (0 where the model gives none).
//!
//! Newton's method on Φ(q) = h(q, 0) − Q(q, 0, u) with the exact Jacobian ∂Φ/∂q (the
//! stiffness at q, symbolic once, then evaluated), and a backtracking line search so
//! that each step decreases |Φ|. At the point found, the linearization (M, C = ∂Φ/∂q̇,
//! K = ∂Φ/∂q) gives the poles and a stability verdict.

use nalgebra::{DMatrix, DVector};
use serde_json::Value;

use crate::cas;
use crate::eval::Env;
use crate::expr::Expr;
use crate::kinematics::Kinematics;
use crate::lagrange::Eom;
use crate::model::Model;
use crate::state_space::numeric::{self, Pole};

/// Newton steps before giving up.
const MAX_STEPS: usize = 100;

/// A static equilibrium and its stability.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    /// The start guess, one value per coordinate.
    pub guess: Vec<f64>,
    /// q*, one value per coordinate.
    pub point: Vec<f64>,
    /// max |h − Q| at q*.
    pub residual: f64,
    /// Newton steps taken.
    pub steps: usize,
    /// Eigenvalues of A of the linearization at q*.
    pub poles: Vec<Pole>,
    /// No pole with positive real part; `None` if M is singular at q*.
    pub stable: Option<bool>,
}

/// Reads a start guess `{"q": number or expression}`; coordinates not named start at 0.
/// Expressions may use the parameters (at their defaults).
pub fn parse_guess(m: &Model, text: &str) -> Result<Vec<f64>, String> {
    let value: Value = serde_json::from_str(text).map_err(|e| format!("`{text}` is not JSON: {e}"))?;
    let Value::Object(entries) = value else {
        return Err(format!("`{text}` must be a JSON object of coordinates, e.g. {{\"{}\": 0.5}}", m.coordinates[0]));
    };
    let mut guess = vec![0.0; m.dof()];
    for (name, v) in entries {
        let Some(i) = m.coordinates.iter().position(|q| *q == name) else {
            return Err(format!("`{name}` is not a coordinate (the coordinates are {})", m.coordinates.join(", ")));
        };
        guess[i] = match &v {
            Value::Number(x) => x.as_f64().unwrap_or(f64::NAN),
            Value::String(s) => {
                let e = crate::parser::parse(s)
                    .map_err(|e| format!("`{name}`: `{s}` at column {}: {}", e.column, e.message))?;
                e.eval(&|s| m.parameters.iter().find(|(p, _)| p == s).map(|(_, x)| *x))
                    .map_err(|e| format!("`{name}`: {e} (a guess may use the parameters only)"))?
            }
            other => return Err(format!("`{name}`: {other} is neither a number nor an expression string")),
        };
        if !guess[i].is_finite() {
            return Err(format!("`{name}`: the guess is not a finite number"));
        }
    }
    Ok(guess)
}

/// The symbolic pieces, converted once for evaluation.
struct System {
    /// Φ(q) = h − Q at rest.
    phi: Vec<Expr>,
    /// ∂Φ/∂q at rest.
    stiffness: Vec<Vec<Expr>>,
    /// ∂(h − Q)/∂q̇ at rest.
    damping: Vec<Vec<Expr>>,
    /// M(q).
    mass: Vec<Vec<Expr>>,
}

impl System {
    fn new(m: &Model, k: &Kinematics, eom: &Eom) -> System {
        let s = &k.symbols;
        let mut rest: Vec<(String, symbolica::atom::Atom)> = s.qd.iter().map(|v| (v.clone(), cas::num(0, 1))).collect();
        let inputs = m.linearize.as_ref().map(|l| l.inputs.clone()).unwrap_or_default();
        for (i, u) in m.inputs.iter().enumerate() {
            rest.push((u.clone(), inputs.get(i).map_or_else(|| cas::num(0, 1), cas::to_atom)));
        }
        let full: Vec<_> = eom.h.iter().zip(&eom.q).map(|(h, q)| h - q).collect();
        let phi: Vec<_> = full.iter().map(|x| cas::subs(x, &rest)).collect();
        let expr = |a: &symbolica::atom::Atom| cas::to_expr_raw(a);
        System {
            stiffness: phi.iter().map(|p| s.q.iter().map(|q| expr(&cas::d(p, q))).collect()).collect(),
            damping: full
                .iter()
                .map(|p| s.qd.iter().map(|v| expr(&cas::subs(&cas::d(p, v), &rest))).collect())
                .collect(),
            mass: eom.mass_matrix.iter().map(|r| r.iter().map(expr).collect()).collect(),
            phi: phi.iter().map(expr).collect(),
        }
    }
}

fn at(m: &Model, q: &[f64]) -> Env {
    let mut env = Env::defaults(m);
    for (name, x) in m.coordinates.iter().zip(q) {
        env.set(name, *x);
    }
    env
}

fn vector(env: &Env, xs: &[Expr]) -> DVector<f64> {
    DVector::from_iterator(xs.len(), xs.iter().map(|x| x.eval(&|s| env.get(s)).unwrap_or(f64::NAN)))
}

fn matrix(env: &Env, xs: &[Vec<Expr>]) -> DMatrix<f64> {
    let n = xs.len();
    DMatrix::from_fn(n, n, |i, j| xs[i][j].eval(&|s| env.get(s)).unwrap_or(f64::NAN))
}

fn show(m: &Model, q: &DVector<f64>) -> String {
    m.coordinates.iter().zip(q.iter()).map(|(n, x)| format!("{n} = {x:.6}")).collect::<Vec<_>>().join(", ")
}

/// Finds the static equilibrium nearest (in Newton's sense) to `guess`.
///
/// # Errors
///
/// A message naming the state if Φ is not finite there, if ∂Φ/∂q is singular (the
/// equilibrium is not isolated, or the guess sits where the stiffness vanishes), or
/// if no equilibrium is reached in 100 Newton steps.
pub fn find(m: &Model, k: &Kinematics, eom: &Eom, guess: &[f64]) -> Result<Equilibrium, String> {
    let sys = System::new(m, k, eom);
    let mut q = DVector::from_column_slice(guess);
    let residual = |q: &DVector<f64>| vector(&at(m, q.as_slice()), &sys.phi);
    let mut f = residual(&q);
    let start = f.amax();
    for steps in 0..=MAX_STEPS {
        if !f.iter().all(|x| x.is_finite()) {
            return Err(format!("h − Q is not finite at {}", show(m, &q)));
        }
        let r = f.amax();
        let jac = matrix(&at(m, q.as_slice()), &sys.stiffness);
        let step = jac.clone().lu().solve(&-&f).filter(|d| d.iter().all(|x| x.is_finite()));
        let converged = |d: &DVector<f64>| d.amax() <= 1e-12 * (1.0 + q.amax()) && r <= 1e-8 * (1.0 + start);
        match step {
            _ if r == 0.0 => return Ok(finish(m, &sys, q, r, steps, guess)),
            Some(d) if converged(&d) => return Ok(finish(m, &sys, q, r, steps, guess)),
            Some(d) => {
                // A step no longer than 1 + |q|, halved until |Φ| decreases.
                let mut lambda = (1.0 + q.amax()) / d.amax().max(f64::MIN_POSITIVE);
                lambda = lambda.min(1.0);
                loop {
                    let trial = &q + &d * lambda;
                    let ft = residual(&trial);
                    if ft.amax() < r {
                        q = trial;
                        f = ft;
                        break;
                    }
                    lambda /= 2.0;
                    if lambda < 1e-10 {
                        return Err(format!(
                            "Newton's method stalled at {} (max |h − Q| = {r:.3e}): no step lowers the residual, as where the stiffness ∂(h − Q)/∂q nearly vanishes; try another guess",
                            show(m, &q)
                        ));
                    }
                }
            }
            None => {
                return Err(format!(
                    "the stiffness ∂(h − Q)/∂q is singular at {}: the equilibrium there is not isolated, or the guess sits where the stiffness vanishes; try another guess",
                    show(m, &q)
                ))
            }
        }
    }
    Err(format!(
        "no static equilibrium reached from the guess in {MAX_STEPS} Newton steps (max |h − Q| = {:.3e} at {}); try another guess",
        f.amax(),
        show(m, &q)
    ))
}

fn finish(m: &Model, sys: &System, q: DVector<f64>, residual: f64, steps: usize, guess: &[f64]) -> Equilibrium {
    let env = at(m, q.as_slice());
    let f = m.dof();
    let (mass, c, stiffness) = (matrix(&env, &sys.mass), matrix(&env, &sys.damping), matrix(&env, &sys.stiffness));
    let zero = DMatrix::zeros(f, f);
    let poles = match numeric::state_space(&mass, &c, &zero, &stiffness, &zero, &DMatrix::zeros(f, 0)) {
        Ok((a, _)) => numeric::poles(&a),
        Err(_) => vec![],
    };
    Equilibrium {
        guess: guess.to_vec(),
        point: q.iter().copied().collect(),
        residual,
        steps,
        stable: (!poles.is_empty()).then(|| numeric::is_stable(&poles)),
        poles,
    }
}
