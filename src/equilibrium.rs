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

/// Why a start guess is not accepted ([`parse_guess`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GuessError {
    /// Not JSON text.
    #[error("`{text}` is not JSON: {reason}")]
    NotJson {
        /// The guess as given.
        text: String,
        /// The JSON parser's reason.
        reason: String,
    },
    /// JSON, but not an object.
    #[error("`{text}` must be a JSON object of coordinates, e.g. {{\"{example}\": 0.5}}")]
    NotObject {
        /// The guess as given.
        text: String,
        /// A coordinate of the model, for the example.
        example: String,
    },
    /// A key that is not a coordinate.
    #[error("`{name}` is not a coordinate (the coordinates are {coordinates})")]
    NotCoordinate {
        /// The key.
        name: String,
        /// The model's coordinates, comma-separated.
        coordinates: String,
    },
    /// An expression string that does not parse.
    #[error("`{name}`: `{text}` at column {column}: {message}")]
    Syntax {
        /// The coordinate.
        name: String,
        /// The expression.
        text: String,
        /// Where (1-based).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// An expression without a value (it uses more than the parameters).
    #[error("`{name}`: {source} (a guess may use the parameters only)")]
    Value {
        /// The coordinate.
        name: String,
        /// Why it has no value.
        #[source]
        source: crate::expr::EvalError,
    },
    /// Neither a number nor a string.
    #[error("`{name}`: {value} is neither a number nor an expression string")]
    NotANumber {
        /// The coordinate.
        name: String,
        /// The JSON value given.
        value: String,
    },
    /// Not finite.
    #[error("`{name}`: the guess is not a finite number")]
    NotFinite {
        /// The coordinate.
        name: String,
    },
}

/// Why Newton's method found no equilibrium ([`find`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A guess with a value count other than the coordinate count.
    #[error("the guess has {found} values for {expected} coordinates")]
    GuessLength {
        /// The number of coordinates.
        expected: usize,
        /// The number of values given.
        found: usize,
    },
    /// Φ is not finite at a state.
    #[error("h − Q is not finite at {at}")]
    NotFinite {
        /// The state, `q1 = …, q2 = …`.
        at: String,
    },
    /// No step lowers the residual.
    #[error("Newton's method stalled at {at} (max |h − Q| = {residual:.3e}): no step lowers the residual, as where the stiffness ∂(h − Q)/∂q nearly vanishes; try another guess")]
    Stalled {
        /// The state.
        at: String,
        /// max |h − Q| there.
        residual: f64,
    },
    /// ∂Φ/∂q is singular.
    #[error("the stiffness ∂(h − Q)/∂q is singular at {at}: the equilibrium there is not isolated, or the guess sits where the stiffness vanishes; try another guess")]
    Singular {
        /// The state.
        at: String,
    },
    /// No convergence within the step limit.
    #[error("no static equilibrium reached from the guess in {steps} Newton steps (max |h − Q| = {residual:.3e} at {at}); try another guess")]
    NoConvergence {
        /// The limit.
        steps: usize,
        /// max |h − Q| at the last state.
        residual: f64,
        /// The last state.
        at: String,
    },
}

/// Reads a start guess `{"q": number or expression}`; coordinates not named start at 0.
/// Expressions may use the parameters (at their defaults).
pub fn parse_guess(m: &Model, text: &str) -> Result<Vec<f64>, GuessError> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| GuessError::NotJson { text: text.to_string(), reason: e.to_string() })?;
    let Value::Object(entries) = value else {
        return Err(GuessError::NotObject { text: text.to_string(), example: m.coordinates[0].clone() });
    };
    let mut guess = vec![0.0; m.dof()];
    for (name, v) in entries {
        let Some(i) = m.coordinates.iter().position(|q| *q == name) else {
            return Err(GuessError::NotCoordinate { name, coordinates: m.coordinates.join(", ") });
        };
        guess[i] = match &v {
            Value::Number(x) => x.as_f64().unwrap_or(f64::NAN),
            Value::String(s) => {
                let e = crate::parser::parse(s).map_err(|e| GuessError::Syntax {
                    name: name.clone(),
                    text: s.clone(),
                    column: e.column,
                    message: e.message.clone(),
                })?;
                e.eval(&|s| m.parameters.iter().find(|(p, _)| p == s).map(|(_, x)| *x))
                    .map_err(|source| GuessError::Value { name: name.clone(), source })?
            }
            other => return Err(GuessError::NotANumber { name, value: other.to_string() }),
        };
        if !guess[i].is_finite() {
            return Err(GuessError::NotFinite { name });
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
pub fn find(m: &Model, k: &Kinematics, eom: &Eom, guess: &[f64]) -> Result<Equilibrium, Error> {
    if guess.len() != m.dof() {
        return Err(Error::GuessLength { expected: m.dof(), found: guess.len() });
    }
    let sys = System::new(m, k, eom);
    let mut q = DVector::from_column_slice(guess);
    let residual = |q: &DVector<f64>| vector(&at(m, q.as_slice()), &sys.phi);
    let mut f = residual(&q);
    let start = f.amax();
    for steps in 0..=MAX_STEPS {
        if !f.iter().all(|x| x.is_finite()) {
            return Err(Error::NotFinite { at: show(m, &q) });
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
                        return Err(Error::Stalled { at: show(m, &q), residual: r });
                    }
                }
            }
            None => return Err(Error::Singular { at: show(m, &q) }),
        }
    }
    Err(Error::NoConvergence { steps: MAX_STEPS, residual: f.amax(), at: show(m, &q) })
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
