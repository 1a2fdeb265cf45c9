//! Static equilibria found numerically: q* with h(q*, 0, t) = Q(q*, 0, t, u), i.e.
//! M q̈ + h = Q at rest (notes 3.148), at t = 0 with the parameter defaults and the
//! inputs at their reference values (0 where the model gives none).
//!
//! Newton's method on Φ(q) = h(q, 0) − Q(q, 0, u) with the exact Jacobian ∂Φ/∂q (the
//! stiffness at q, by the forward mode of the compiled [`Evaluator`], through the named
//! intermediates of a robot), and a backtracking line search so that each step
//! decreases |Φ|. At the point found, the linearization (M, C = ∂Φ/∂q̇, K = ∂Φ/∂q)
//! gives the poles and a stability verdict.
//!
//! A constrained model is at rest on its constraints: h_r = Q_r at q̇_i = 0 together
//! with the holonomic Φ_h(q, 0) = 0, every coordinate unknown. With holonomic
//! constraints only the system is square; nonholonomic ones leave a manifold of
//! equilibria (a wheel rests anywhere on the plane) and the step is the least-norm one,
//! so the point found is the one nearest the guess. The poles are those of the
//! constrained linear model in q_s and q̇_i (tangent W of Φ_h = 0, E, T_s).

use nalgebra::{DMatrix, DVector};
use serde_json::Value;

use symbolica::atom::Atom;

use crate::cas;
use crate::eval::Env;
use crate::evaluator::Evaluator;
use crate::model::Model;
use crate::state_space::numeric::{self, Pole};
use crate::Derivation;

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
    /// The directions in which the equilibrium is not isolated (the nullity of the
    /// stiffness ∂(h − Q)/∂q at q*, of [∂(h_r − Q_r)/∂q; Φ_q] for a constrained model):
    /// 0 for an isolated one, 1 for a robot whose first joint turns about the vertical.
    pub free: usize,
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
    /// A row of h − Q at rest is the same non-zero value at every position tried: no
    /// position balances it (a free body under gravity falls).
    #[error("h − Q along `{coordinate}` is {residual:.6e} at rest wherever the coordinates are (the guess and four positions about it): nothing balances it, so there is no static equilibrium (as for a free-floating body under gravity)")]
    Unbalanced {
        /// The coordinate.
        coordinate: String,
        /// Its residual.
        residual: f64,
    },
    /// The equations cannot be compiled for evaluation.
    #[error("the equations cannot be evaluated: {0}")]
    Compile(String),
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

/// The compiled pieces: Φ = h − Q (of a constrained model [h_r − Q_r; Φ_holonomic])
/// and M, evaluated with their derivatives by the [`Evaluator`] at rest.
struct System<'a> {
    model: &'a Model,
    /// [h − Q] (unconstrained) or [h_r − Q_r, Φ] (constrained).
    residual: Evaluator,
    /// M or M_r.
    mass: Evaluator,
    /// T (f × f_i) and τ of a constrained model.
    velocity: Option<Evaluator>,
    /// Slot values at rest: parameters, inputs at the reference at t = 0.
    slots: Vec<f64>,
    /// The slots of q and of the velocities of the linear model (q̇ or q̇_i).
    q_slots: Vec<usize>,
    v_slots: Vec<usize>,
    /// Of a constrained model: (holonomic dependent indices, the number of equations
    /// h_r − Q_r).
    constrained: Option<(Vec<usize>, usize)>,
}

impl<'a> System<'a> {
    fn new(d: &'a Derivation) -> Result<System<'a>, Error> {
        let m = &d.model;
        let compile = |exprs: &[Atom]| Evaluator::new(d, exprs).map_err(|e| Error::Compile(e.to_string()));
        let (residual, mass, velocity, v_index, constrained) = match &d.constraints {
            None => {
                let r: Vec<Atom> = d.eom.h.iter().zip(&d.eom.q).map(|(h, q)| h - q).collect();
                let mass: Vec<Atom> = d.eom.mass_matrix.iter().flatten().cloned().collect();
                (compile(&r)?, compile(&mass)?, None, (0..m.dof()).collect::<Vec<_>>(), None)
            }
            Some(c) => {
                let mut r: Vec<Atom> = c.h.iter().zip(&c.q).map(|(h, q)| h - q).collect();
                let fi = r.len();
                r.extend(c.holonomic.iter().cloned());
                let mass: Vec<Atom> = c.mass_matrix.iter().flatten().cloned().collect();
                let mut v: Vec<Atom> = c.t.iter().flatten().cloned().collect();
                v.extend(c.tau.iter().cloned());
                let constrained = Some((c.holonomic_dependent.clone(), fi));
                (compile(&r)?, compile(&mass)?, Some(compile(&v)?), c.independent_index.clone(), constrained)
            }
        };
        let layout = &residual.layout;
        let mut slots = layout.defaults(m);
        let env = Env::defaults(m);
        let inputs = m.linearize.as_ref().map(|l| l.inputs.clone()).unwrap_or_default();
        for (i, e) in inputs.iter().enumerate().take(m.inputs.len()) {
            slots[layout.u(i)] = env.num(&cas::to_atom(e));
        }
        let q_slots = (0..m.dof()).map(|i| layout.q(i)).collect();
        let v_slots = v_index.iter().map(|&i| layout.qd(i)).collect();
        Ok(System { model: m, residual, mass, velocity, slots, q_slots, v_slots, constrained })
    }

    fn at(&self, q: &[f64]) -> Vec<f64> {
        let mut s = self.slots.clone();
        for (k, x) in self.q_slots.iter().zip(q) {
            s[*k] = *x;
        }
        s
    }

    /// The residual at q.
    fn residual(&self, q: &DVector<f64>) -> DVector<f64> {
        DVector::from_vec(self.residual.values(&self.at(q.as_slice())))
    }

    /// The residual and its Jacobian by q at q.
    fn stiffness(&self, q: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>) {
        let (r, j) = self.residual.jacobian(&self.at(q.as_slice()), &self.q_slots);
        let n = r.len();
        (DVector::from_vec(r), DMatrix::from_row_slice(n, self.q_slots.len(), &j))
    }

    /// The Newton step: by LU where the Jacobian is square and regular, else the
    /// least-norm step, which moves only across a manifold of equilibria (a joint that
    /// gravity does not load; nonholonomic constraints, under which a wheel rests
    /// anywhere), so the point found is the one nearest the guess.
    fn step(&self, jac: DMatrix<f64>, f: &DVector<f64>) -> Option<DVector<f64>> {
        if jac.is_square() {
            if let Some(d) = jac.clone().lu().solve(&-f).filter(|d| d.iter().all(|x| x.is_finite())) {
                return Some(d);
            }
        }
        let svd = jac.svd(true, true);
        let eps = 1e-12 * svd.singular_values.max();
        if svd.singular_values.max() == 0.0 && f.amax() > 0.0 {
            return None;
        }
        svd.solve(&-f, eps).ok()
    }
}

/// [`Error::Unbalanced`] for the first row of `f` (the residual at `q`) that is the
/// same non-zero value at four further positions about `q`.
fn unbalanced(m: &Model, sys: &System, q: &DVector<f64>, f: &DVector<f64>) -> Result<(), Error> {
    let others: Vec<DVector<f64>> = (1..=4)
        .map(|k| {
            let dq = DVector::from_fn(q.len(), |i, _| 0.7 * ((k * (i + 1)) as f64 + 0.3 * k as f64).sin());
            sys.residual(&(q + dq))
        })
        .collect();
    for (i, &r) in f.iter().enumerate() {
        let same = others.iter().all(|o| (o[i] - r).abs() <= 1e-12 * r.abs().max(1.0));
        if r.is_finite() && r.abs() > 1e-9 && same {
            return Err(Error::Unbalanced { coordinate: m.coordinates[i].clone(), residual: r });
        }
    }
    Ok(())
}

fn show(m: &Model, q: &DVector<f64>) -> String {
    m.coordinates.iter().zip(q.iter()).map(|(n, x)| format!("{n} = {x:.6}")).collect::<Vec<_>>().join(", ")
}

/// Finds the static equilibrium nearest (in Newton's sense) to `guess`: h = Q at rest,
/// or of a constrained model h_r = Q_r at q̇_i = 0 on Φ(q, 0) = 0, the dependent
/// coordinates solved with the others. M, h, Q (and the reduced equations) are
/// evaluated by the compiled [`Evaluator`], intermediates included; ∂/∂q and ∂/∂q̇
/// come from its forward mode.
///
/// # Errors
///
/// A message naming the state if Φ is not finite there, if ∂Φ/∂q is singular (the
/// equilibrium is not isolated, or the guess sits where the stiffness vanishes), or
/// if no equilibrium is reached in 100 Newton steps.
pub fn find(d: &Derivation, guess: &[f64]) -> Result<Equilibrium, Error> {
    let m = &d.model;
    if guess.len() != m.dof() {
        return Err(Error::GuessLength { expected: m.dof(), found: guess.len() });
    }
    let sys = System::new(d)?;
    let mut q = DVector::from_column_slice(guess);
    let mut f = sys.residual(&q);
    if d.constraints.is_none() {
        unbalanced(m, &sys, &q, &f)?;
    }
    let start = f.amax();
    for steps in 0..=MAX_STEPS {
        if !f.iter().all(|x| x.is_finite()) {
            return Err(Error::NotFinite { at: show(m, &q) });
        }
        let r = f.amax();
        let (_, jac) = sys.stiffness(&q);
        let step = sys.step(jac, &f).filter(|d| d.iter().all(|x| x.is_finite()));
        let converged = |d: &DVector<f64>| d.amax() <= 1e-12 * (1.0 + q.amax()) && r <= 1e-8 * (1.0 + start);
        match step {
            _ if r == 0.0 => return Ok(finish(&sys, q, r, steps, guess)),
            Some(d) if converged(&d) => return Ok(finish(&sys, q, r, steps, guess)),
            Some(d) => {
                // A step no longer than 1 + |q|, halved until |Φ| decreases.
                let mut lambda = (1.0 + q.amax()) / d.amax().max(f64::MIN_POSITIVE);
                lambda = lambda.min(1.0);
                loop {
                    let trial = &q + &d * lambda;
                    let ft = sys.residual(&trial);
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

/// The linearization at q* (M, C = ∂Φ/∂q̇, K = ∂Φ/∂q; of a constrained model in q_s and
/// q̇_i with the tangent W of Φ = 0, E and T_s) and its poles.
fn finish(sys: &System, q: DVector<f64>, residual: f64, steps: usize, guess: &[f64]) -> Equilibrium {
    let slots = sys.at(q.as_slice());
    let nv = sys.v_slots.len();
    let mass = DMatrix::from_row_slice(nv, nv, &sys.mass.values(&slots));
    let (_, jq) = sys.residual.jacobian(&slots, &sys.q_slots);
    let (_, jv) = sys.residual.jacobian(&slots, &sys.v_slots);
    let nr = jq.len() / sys.q_slots.len();
    let jq = DMatrix::from_row_slice(nr, sys.q_slots.len(), &jq);
    let jv = DMatrix::from_row_slice(nr, nv, &jv);
    let solved = match (&sys.constrained, &sys.velocity) {
        (Some((hdep, fi)), Some(velocity)) => constrained_linear(sys, velocity, &slots, hdep, *fi, &mass, &jq, &jv),
        _ => {
            let zero = DMatrix::zeros(nv, nv);
            numeric::state_space(&mass, &jv, &zero, &jq, &zero, &DMatrix::zeros(nv, 0)).ok()
        }
    };
    let poles = solved.map(|(a, _)| numeric::poles(&a)).unwrap_or_default();
    let svd = jq.clone().svd(false, false);
    let tol = 1e-9 * svd.singular_values.max().max(f64::MIN_POSITIVE);
    let rank = svd.singular_values.iter().filter(|s| **s > tol).count();
    Equilibrium {
        free: sys.q_slots.len() - rank,
        guess: guess.to_vec(),
        point: q.iter().copied().collect(),
        residual,
        steps,
        stable: (!poles.is_empty()).then(|| numeric::is_stable(&poles)),
        poles,
    }
}

/// A, B of the constrained linear model at rest (see [`crate::linearize::constrained`]).
#[allow(clippy::too_many_arguments)]
fn constrained_linear(
    sys: &System,
    velocity: &Evaluator,
    slots: &[f64],
    hdep: &[usize],
    fi: usize,
    mass: &DMatrix<f64>,
    jq: &DMatrix<f64>,
    jv: &DMatrix<f64>,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let f = sys.model.dof();
    let nh = hdep.len();
    let qs: Vec<usize> = (0..f).filter(|i| !hdep.contains(i)).collect();
    // W: Δq = W Δq_s on Φ = 0; the rows of Φ are the last nh rows of jq.
    let mut w = DMatrix::zeros(f, qs.len());
    for (c, &i) in qs.iter().enumerate() {
        w[(i, c)] = 1.0;
    }
    if nh > 0 {
        let phi_q = jq.rows(fi, nh);
        let phi_d = DMatrix::from_fn(nh, nh, |r, c| phi_q[(r, hdep[c])]);
        let phi_s = DMatrix::from_fn(nh, qs.len(), |r, c| phi_q[(r, qs[c])]);
        let wd = phi_d.lu().solve(&-phi_s)?;
        for (r, &i) in hdep.iter().enumerate() {
            w.set_row(i, &wd.row(r));
        }
    }
    let k = jq.rows(0, fi) * &w;
    let c = jv.rows(0, fi).into_owned();
    // T_s and E = ∂τ_s/∂q W (at q̇_i = 0 the term T_s q̇_i drops out).
    let (v, dv) = velocity.jacobian(slots, &sys.q_slots);
    let ts = DMatrix::from_fn(qs.len(), fi, |r, col| v[qs[r] * fi + col]);
    let dtau = DMatrix::from_fn(qs.len(), f, |r, col| dv[(f * fi + qs[r]) * f + col]);
    let e = dtau * &w;
    let zero = DMatrix::zeros(fi, fi);
    numeric::constrained_state_space(
        mass,
        &c,
        &zero,
        &k,
        &DMatrix::zeros(fi, qs.len()),
        &DMatrix::zeros(fi, 0),
        &e,
        &ts,
    )
    .ok()
}
