//! Parameter studies (notes ch. 4–5): the poles of the linear model along a range of
//! one parameter, tracked into branches, with the stability boundaries and the points
//! of critical damping.
//!
//! The linear model M Δq̈ + (C + G) Δq̇ + (K + N) Δq = F Δu (of a constrained model
//! also E and T_s, notes 3.170–3.172) is derived once, symbolically in every parameter,
//! and compiled into one [`Evaluator`]; each point of the sweep is one evaluation, one
//! LU solve for A and one eigenvalue problem, never a derivation. The other parameters
//! keep their values (defaults or overrides); one whose value is an expression of the
//! swept parameter follows it.
//!
//! - [`track`]: eigenvalues into branches by continuity (a linear predictor and a
//!   minimum-cost assignment), so that a branch keeps its mode where two cross.
//! - [`boundary`]: where the largest real part crosses zero (divergence: a real pole
//!   through 0; flutter: a complex pair through the imaginary axis) and where a pair
//!   turns real (critical damping), each refined by bisection on the parameter to
//!   1e-13 relative.

pub mod boundary;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;
pub mod track;

use nalgebra::DMatrix;

use crate::evaluator::Evaluator;
use crate::model::parameters::{self, Override};
use crate::model::Model;
use crate::state_space::numeric::{self, Pole, PolePair};
use crate::Derivation;

pub use boundary::{Boundary, Kind};

/// Why a sweep cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A range that is not NAME=START:STOP:N.
    #[error("--param `{0}` is not a sweep range\n  hint: write NAME=START:STOP:N with N ≥ 2 and START ≠ STOP, e.g. `--param c=0:100:201`")]
    Range(String),
    /// No range, or more than one.
    #[error(
        "{0}\n  hint: sweep one parameter: `--param NAME=START:STOP:N`; other `--param NAME=VALUE` flags fix the rest"
    )]
    Ranges(String),
    /// The swept parameter also has a fixed value.
    #[error("`{0}` is swept and also given a value\n  hint: leave out `--param {0}=...` (or its entry in --params)")]
    Fixed(String),
    /// Parameter values that cannot be resolved.
    #[error(transparent)]
    Parameters(#[from] parameters::Error),
    /// A model without a linearization.
    #[error("a sweep needs a linear model\n  hint: add a `linearize` reference to the model (or pass --point)")]
    NotLinear,
    /// The linear matrices cannot be compiled.
    #[error("the linear model cannot be evaluated: {0}")]
    Evaluation(String),
    /// No state space form at a point of the range.
    #[error(
        "at {name} = {value}: no state space form: {reason}\n  hint: choose a range where the mass matrix is regular"
    )]
    Singular {
        /// The swept parameter.
        name: String,
        /// Its value.
        value: f64,
        /// Why.
        reason: String,
    },
}

/// `NAME=START:STOP:N`: N equally spaced values from START to STOP.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    /// The swept parameter.
    pub name: String,
    /// The first value.
    pub start: f64,
    /// The last value.
    pub stop: f64,
    /// The number of values.
    pub n: usize,
}

impl Range {
    /// Parses `NAME=START:STOP:N` (START and STOP numbers).
    pub fn parse(s: &str) -> Result<Range, Error> {
        let bad = || Error::Range(s.to_string());
        let (name, range) = s.split_once('=').ok_or_else(bad)?;
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [a, b, n] = parts.as_slice() else { return Err(bad()) };
        let num = |x: &str| x.parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(start), Some(stop), Ok(n)) = (num(a), num(b), n.parse::<usize>()) else { return Err(bad()) };
        if n < 2 || start == stop || name.trim().is_empty() {
            return Err(bad());
        }
        Ok(Range { name: name.trim().to_string(), start, stop, n })
    }

    /// The values, the last exactly STOP.
    pub fn values(&self) -> Vec<f64> {
        let h = (self.stop - self.start) / (self.n - 1) as f64;
        (0..self.n).map(|i| if i + 1 == self.n { self.stop } else { self.start + h * i as f64 }).collect()
    }
}

/// The linear model compiled once: its matrices at any parameter values, t = 0.
pub struct Linear {
    evaluator: Evaluator,
    slots: Vec<f64>,
    out: Vec<f64>,
    /// f_i (rows of M), f_s (columns of K; f_s = f_i without constraints).
    dims: (usize, usize),
    constrained: bool,
}

impl Linear {
    /// Compiles M, C, G, K, N (and E, T_s of a constrained model) of `d`.
    pub fn new(d: &Derivation) -> Result<Linear, Error> {
        let l = d.linearized.as_ref().ok_or(Error::NotLinear)?;
        let mut exprs = Vec::new();
        for m in [&l.m, &l.c, &l.g, &l.k, &l.n] {
            exprs.extend(m.iter().flatten().cloned());
        }
        if let Some(cl) = &l.constrained {
            exprs.extend(cl.position_rates.iter().flatten().cloned());
            exprs.extend(cl.velocity_map.iter().flatten().cloned());
        }
        let fi = l.m.len();
        let fs = l.k.first().map_or(0, Vec::len);
        let evaluator = Evaluator::new(d, &exprs).map_err(|e| Error::Evaluation(e.to_string()))?;
        let slots = evaluator.layout.defaults(&d.model);
        let out = vec![0.0; exprs.len()];
        Ok(Linear { evaluator, slots, out, dims: (fi, fs), constrained: l.constrained.is_some() })
    }

    /// The state matrix A at parameter values `p` (in model order), t = 0.
    pub fn state_matrix(&mut self, p: &[f64]) -> Result<DMatrix<f64>, numeric::NumericError> {
        self.slots[..p.len()].copy_from_slice(p);
        self.evaluator.eval(&self.slots, &mut self.out);
        let (fi, fs) = self.dims;
        let mut at = 0;
        let mut next = |rows: usize, cols: usize| {
            let m = DMatrix::from_fn(rows, cols, |i, j| self.out[at + i * cols + j]);
            at += rows * cols;
            m
        };
        let (m, c, g, k, n) = (next(fi, fi), next(fi, fi), next(fi, fi), next(fi, fs), next(fi, fs));
        let f = DMatrix::zeros(fi, 0);
        if self.constrained {
            let (e, ts) = (next(fs, fs), next(fs, fi));
            numeric::constrained_state_space(&m, &c, &g, &k, &n, &f, &e, &ts).map(|(a, _)| a)
        } else {
            numeric::state_space(&m, &c, &g, &k, &n, &f).map(|(a, _)| a)
        }
    }
}

/// Whether `range` can be swept on `m` with `overrides` (before the derivation): the
/// name is a parameter without a fixed value, the model has a `linearize` reference.
pub fn check(m: &Model, range: &Range, overrides: &[Override]) -> Result<(), Error> {
    check_names(m, &range.name, overrides)?;
    if m.linearize.is_none() {
        return Err(Error::NotLinear);
    }
    Ok(())
}

fn check_names(m: &Model, name: &str, overrides: &[Override]) -> Result<(), Error> {
    if overrides.iter().any(|o| o.name == name) {
        return Err(Error::Fixed(name.to_string()));
    }
    let current = m.parameters.iter().find(|(p, _)| p == name).map_or(0.0, |(_, x)| *x);
    let probe = Override { origin: "--param".into(), name: name.into(), value: parameters::Value::Number(current) };
    let mut all = overrides.to_vec();
    all.push(probe);
    parameters::resolve(m, &all, &[])?;
    Ok(())
}

/// The poles at any value of the swept parameter.
pub struct Study<'a> {
    d: &'a Derivation,
    linear: Linear,
    overrides: Vec<Override>,
    index: usize,
    /// The swept parameter.
    pub name: String,
}

impl<'a> Study<'a> {
    /// A study of `d` in the parameter `name`, the others at their `overrides` or defaults.
    pub fn new(d: &'a Derivation, name: &str, overrides: &[Override]) -> Result<Study<'a>, Error> {
        check_names(&d.model, name, overrides)?;
        let index = d.model.parameters.iter().position(|(p, _)| p == name).expect("a checked parameter");
        let linear = Linear::new(d)?;
        Ok(Study { d, linear, overrides: overrides.to_vec(), index, name: name.to_string() })
    }

    /// Every parameter's value with the swept one at `x`.
    pub fn parameters(&self, x: f64) -> Result<Vec<f64>, Error> {
        Ok(parameters::resolve(&self.d.model, &self.overrides, &[(self.index, x)])?)
    }

    /// The state matrix A at `x`.
    pub fn state_matrix(&mut self, x: f64) -> Result<DMatrix<f64>, Error> {
        let p = self.parameters(x)?;
        self.linear.state_matrix(&p).map_err(|e| Error::Singular {
            name: self.name.clone(),
            value: x,
            reason: e.to_string(),
        })
    }

    /// The poles at `x`, sorted as in the numeric section ([`numeric::poles`]).
    pub fn poles(&mut self, x: f64) -> Result<Vec<Pole>, Error> {
        Ok(numeric::poles(&self.state_matrix(x)?))
    }
}

/// The result of a sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The swept parameter.
    pub parameter: String,
    /// The swept values.
    pub values: Vec<f64>,
    /// Every parameter's value at the first point (those that follow the swept one
    /// change along the sweep).
    pub parameters: Vec<(String, f64)>,
    /// The poles at each value, sorted as in the numeric section.
    pub poles: Vec<Vec<Pole>>,
    /// `branches[b][i]`: branch b at value i, tracked by continuity.
    pub branches: Vec<Vec<Pole>>,
    /// No pole with positive real part, at each value.
    pub stable: Vec<bool>,
    /// Natural frequency and damping ratio per pole pair, at each value.
    pub pairs: Vec<Vec<PolePair>>,
    /// Stability boundaries and critical damping, in order of value.
    pub boundaries: Vec<Boundary>,
    /// What the user should know.
    pub warnings: Vec<String>,
}

/// Sweeps `range` over `d`'s linear model, the other parameters at `overrides`.
pub fn run(d: &Derivation, range: &Range, overrides: &[Override]) -> Result<Sweep, Error> {
    let mut study = Study::new(d, &range.name, overrides)?;
    let values = range.values();
    let poles = values.iter().map(|&x| study.poles(x)).collect::<Result<Vec<_>, _>>()?;
    let probe = study.poles(values[0] + 1e-3 * (values[1] - values[0]))?;
    let branches = track::branches(&values, &poles, &probe, values[0] + 1e-3 * (values[1] - values[0]));
    let stable: Vec<bool> = poles.iter().map(|p| numeric::is_stable(p)).collect();
    let pairs = poles.iter().map(|p| numeric::pole_pairs(p)).collect();
    let boundaries = boundary::find(&mut study, &values, &branches, &stable)?;
    let mut warnings = Vec::new();
    if d.linearized.as_ref().is_some_and(|l| l.time_variant) {
        warnings
            .push("the linear model changes with t: the poles are those of its matrices frozen at t = 0".to_string());
    }
    let first = study.parameters(values[0])?;
    let parameters = d.model.parameters.iter().map(|(n, _)| n.clone()).zip(first).collect();
    Ok(Sweep {
        parameter: range.name.clone(),
        values,
        parameters,
        poles,
        branches,
        stable,
        pairs,
        boundaries,
        warnings,
    })
}
