//! Frequency response of the linear model (notes 4.4, 5.3): the complex amplitudes
//! y = H(iΩ) u of harmonic inputs u e^{iΩt}, at the reference, with the parameter
//! defaults.
//!
//! H(iΩ) = C_meas (iΩ I − A)⁻¹ B + D_meas, solved at each frequency, never inverted.
//! With the states [Δq, Δq̇] this is one complex solve of the dynamic stiffness
//!
//! (K + N − Ω² M + iΩ (C + G)) X = F,  H = (C_q + iΩ C_q̇) X + D_meas,
//!
//! half the size of iΩ I − A: one LU factorization per frequency for all inputs, in a
//! workspace allocated once ([`solve`]); the peaks are refined by Newton's method with
//! derivatives from the same factorization. The reference route, [`compute_dense`],
//! solves with nalgebra's LU ([`Plant::response`]) and refines by values alone.
//!
//! Input shaping ([`Excitation`]): a harmonic force (the default), an unbalance whose
//! force amplitude is m_u e Ω² (notes 4.114: the columns scale by Ω²), or a ground
//! motion x₀ (and rate ẋ₀) named by model parameters: the force is
//! −∂(h − Q)/∂x₀ − iΩ ∂(h − Q)/∂ẋ₀ (notes 4.119, 4.123, 5.13).

use nalgebra::{Complex, DMatrix};
use symbolica::atom::Atom;

use crate::eval::Env;
use crate::evaluator::Evaluator;
use crate::model::Model;
use crate::Derivation;

pub mod solve;

use solve::Solver;

/// Why a frequency response cannot be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// An excitation that is none of the forms.
    #[error("`{0}` is not an excitation\n  hint: write `force`, `unbalance`, `ground:X0` or `ground:X0:V0` (X0, V0: parameters of the model)")]
    Excitation(String),
    /// A range that is not `FMIN:FMAX:N`.
    #[error("`{0}` is not a frequency range\n  hint: write FMIN:FMAX:N in Hz, e.g. `0.1:100:400`")]
    Range(String),
    /// A range with bounds out of order or too few frequencies.
    #[error("`{0}`: need 0 < FMIN < FMAX (0 ≤ FMIN with --frf-linear) and N ≥ 2\n  hint: write FMIN:FMAX:N in Hz, e.g. `0.1:100:400`")]
    Bounds(String),
    /// A model without a linearization.
    #[error("the frequency response needs a linear model\n  hint: add a `linearize` reference to the model (or pass --point)")]
    NotLinear,
    /// The equations cannot be compiled for evaluation.
    #[error("the equations cannot be evaluated: {0}")]
    Evaluation(String),
    /// A ground-motion name that is not a parameter.
    #[error("--frf-excitation: `{name}` is not a parameter of the model\n  hint: the ground motion and its rate must be parameters (default 0) used in V, D, the forces or the outputs; the model has: {parameters}")]
    NotAParameter {
        /// The name given.
        name: String,
        /// The model's parameters, comma-separated.
        parameters: String,
    },
}

/// How the inputs excite the mechanism.
#[derive(Clone, Debug, PartialEq)]
pub enum Excitation {
    /// The model's inputs (or generalized forces) as harmonic forces.
    Force,
    /// Each input is an unbalance m_u e; its force amplitude is m_u e Ω².
    Unbalance,
    /// A ground motion: the parameter named `displacement` (x₀), and optionally the one
    /// named `rate` (ẋ₀ = iΩ x₀), both appearing in V, D, forces or outputs.
    Ground {
        /// The ground displacement parameter.
        displacement: String,
        /// The ground velocity parameter, if the model has one.
        rate: Option<String>,
    },
}

impl Excitation {
    /// Parses `force`, `unbalance`, `ground:X0` or `ground:X0:V0`.
    pub fn parse(s: &str) -> Result<Excitation, Error> {
        let parts: Vec<&str> = s.split(':').map(str::trim).collect();
        match parts.as_slice() {
            ["force"] => Ok(Excitation::Force),
            ["unbalance"] => Ok(Excitation::Unbalance),
            ["ground", x] if !x.is_empty() => Ok(Excitation::Ground { displacement: x.to_string(), rate: None }),
            ["ground", x, v] if !x.is_empty() && !v.is_empty() => {
                Ok(Excitation::Ground { displacement: x.to_string(), rate: Some(v.to_string()) })
            }
            _ => Err(Error::Excitation(s.to_string())),
        }
    }
}

/// The frequency grid and excitation asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// Lowest frequency in Hz.
    pub fmin: f64,
    /// Highest frequency in Hz.
    pub fmax: f64,
    /// Number of frequencies.
    pub n: usize,
    /// Linear (rather than logarithmic) spacing.
    pub linear: bool,
    /// The input shaping.
    pub excitation: Excitation,
}

impl Spec {
    /// Parses `FMIN:FMAX:N`.
    pub fn parse(range: &str, linear: bool, excitation: Excitation) -> Result<Spec, Error> {
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        let [a, b, n] = parts.as_slice() else {
            return Err(Error::Range(range.to_string()));
        };
        let num = |x: &str| x.parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(fmin), Some(fmax), Ok(n)) = (num(a), num(b), n.parse::<usize>()) else {
            return Err(Error::Range(range.to_string()));
        };
        if n < 2 || fmax <= fmin || fmin < 0.0 || (!linear && fmin <= 0.0) {
            return Err(Error::Bounds(range.to_string()));
        }
        Ok(Spec { fmin, fmax, n, linear, excitation })
    }

    /// The frequencies in Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        let last = (self.n - 1) as f64;
        (0..self.n)
            .map(|k| {
                let s = k as f64 / last;
                if k + 1 == self.n {
                    self.fmax
                } else if self.linear {
                    self.fmin + (self.fmax - self.fmin) * s
                } else {
                    self.fmin * (self.fmax / self.fmin).powf(s)
                }
            })
            .collect()
    }
}

/// The numeric linear model as the frequency response needs it.
#[derive(Clone, Debug)]
pub struct Plant {
    /// M.
    pub m: DMatrix<f64>,
    /// C + G.
    pub c: DMatrix<f64>,
    /// K + N.
    pub k: DMatrix<f64>,
    /// Input forces: the part independent of Ω.
    pub f0: DMatrix<f64>,
    /// Input forces: the part multiplying iΩ.
    pub f1: DMatrix<f64>,
    /// ∂y/∂q.
    pub cq: DMatrix<f64>,
    /// ∂y/∂q̇.
    pub cv: DMatrix<f64>,
    /// Feedthrough independent of Ω.
    pub d0: DMatrix<f64>,
    /// Feedthrough multiplying iΩ.
    pub d1: DMatrix<f64>,
    /// Every input column scales by Ω^power (2 for an unbalance).
    pub power: i32,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
}

impl Plant {
    /// The plant of a force excitation: `(K − Ω²M + iΩC) x = F u`, `y = [Cq Cv] [x; iΩx] + D u`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        m: DMatrix<f64>,
        c: DMatrix<f64>,
        k: DMatrix<f64>,
        f: DMatrix<f64>,
        cq: DMatrix<f64>,
        cv: DMatrix<f64>,
        d: DMatrix<f64>,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Plant {
        let f1 = DMatrix::zeros(f.nrows(), f.ncols());
        let d1 = DMatrix::zeros(d.nrows(), d.ncols());
        Plant { m, c, k, f0: f, f1, cq, cv, d0: d, d1, power: 0, inputs, outputs }
    }

    /// H(iΩ), n_out × n_in; `None` where the dynamic stiffness is singular.
    pub fn response(&self, omega: f64) -> Option<DMatrix<Complex<f64>>> {
        let i = Complex::new(0.0, 1.0);
        let io = i * omega;
        let z = DMatrix::from_fn(self.m.nrows(), self.m.ncols(), |r, s| {
            Complex::new(self.k[(r, s)] - omega * omega * self.m[(r, s)], omega * self.c[(r, s)])
        });
        let rhs = DMatrix::from_fn(self.f0.nrows(), self.f0.ncols(), |r, s| self.f0[(r, s)] + io * self.f1[(r, s)]);
        let x = z.lu().solve(&rhs)?;
        let scale = omega.powi(self.power);
        let y = DMatrix::from_fn(self.cq.nrows(), self.f0.ncols(), |r, s| {
            let mut acc = Complex::new(self.d0[(r, s)], 0.0) + io * self.d1[(r, s)];
            for j in 0..x.nrows() {
                acc += (io * self.cv[(r, j)] + self.cq[(r, j)]) * x[(j, s)];
            }
            acc * scale
        });
        if y.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            Some(y)
        } else {
            None
        }
    }
}

/// A local maximum of one magnitude curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Peak {
    /// Output index.
    pub output: usize,
    /// Input index.
    pub input: usize,
    /// Refined frequency in Hz.
    pub frequency_hz: f64,
    /// |H| there.
    pub magnitude: f64,
}

/// The frequency response on a grid.
#[derive(Clone, Debug)]
pub struct Frf {
    /// Frequencies in Hz.
    pub frequencies_hz: Vec<f64>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// |H|, `[output][input][frequency]`.
    pub magnitude: Vec<Vec<Vec<f64>>>,
    /// arg H in degrees, unwrapped along frequency, `[output][input][frequency]`.
    pub phase_deg: Vec<Vec<Vec<f64>>>,
    /// Local maxima of every magnitude curve, refined between grid points.
    pub peaks: Vec<Peak>,
}

/// The frequency response of `plant` at `frequencies_hz`: one LU factorization of the
/// dynamic stiffness per frequency for all inputs ([`solve`]), then the peaks of every
/// curve refined by Newton's method.
pub fn compute(plant: &Plant, frequencies_hz: &[f64]) -> Frf {
    compute_by(Solver::new(plant), frequencies_hz)
}

/// The same by the reference route: a dense LU solve of the dynamic stiffness
/// ([`Plant::response`]) at every frequency and refinement step. Slower; for checks.
pub fn compute_dense(plant: &Plant, frequencies_hz: &[f64]) -> Frf {
    compute_by(Solver::dense(plant), frequencies_hz)
}

fn compute_by(mut solver: Solver, frequencies_hz: &[f64]) -> Frf {
    let plant = solver.plant();
    let (no, ni) = (plant.outputs.len(), plant.inputs.len());
    let mut magnitude = vec![vec![Vec::with_capacity(frequencies_hz.len()); ni]; no];
    let mut phase = vec![vec![Vec::with_capacity(frequencies_hz.len()); ni]; no];
    let mut h = vec![Complex::new(0.0, 0.0); no * ni];
    for &f in frequencies_hz {
        if !solver.all(2.0 * std::f64::consts::PI * f, &mut h) {
            h.fill(Complex::new(f64::INFINITY, 0.0));
        }
        for o in 0..no {
            for i in 0..ni {
                let v = h[o * ni + i];
                magnitude[o][i].push(v.norm());
                phase[o][i].push(v.im.atan2(v.re).to_degrees());
            }
        }
    }
    for curve in phase.iter_mut().flatten() {
        unwrap_degrees(curve);
    }
    let mut peaks = Vec::new();
    for o in 0..no {
        for i in 0..ni {
            let g = &magnitude[o][i];
            for k in 1..g.len().saturating_sub(1) {
                if g[k].is_finite() && g[k] > g[k - 1] && g[k] >= g[k + 1] {
                    let fk = |j: usize| (frequencies_hz[j], g[j]);
                    let newton =
                        if solver.is_dense() { None } else { newton(&mut solver, o, i, fk(k - 1), fk(k), fk(k + 1)) };
                    let (f, m) = newton.unwrap_or_else(|| {
                        let curve = |f: f64| solver.magnitude(2.0 * std::f64::consts::PI * f, o, i);
                        refine(curve, fk(k - 1), fk(k), fk(k + 1))
                    });
                    peaks.push(Peak { output: o, input: i, frequency_hz: f, magnitude: m });
                }
            }
        }
    }
    Frf {
        frequencies_hz: frequencies_hz.to_vec(),
        inputs: plant.inputs.clone(),
        outputs: plant.outputs.clone(),
        magnitude,
        phase_deg: phase,
        peaks,
    }
}

/// Removes the jumps of ±360° between neighbouring points.
fn unwrap_degrees(p: &mut [f64]) {
    for k in 1..p.len() {
        if !(p[k].is_finite() && p[k - 1].is_finite()) {
            continue;
        }
        let turns = ((p[k] - p[k - 1]) / 360.0).round();
        p[k] -= 360.0 * turns;
    }
}

/// The maximum of |H_oi| near the grid maximum `(fm, gm)` between `fa` and `fb` (Hz):
/// Newton's method for the minimum of 1/|H|² over u = Ω² (a parabola for a single-mass
/// oscillator, so one step is exact there; near a mode of a chain it nearly is), kept
/// inside the bracket by bisection on the sign of the slope. It stops as soon as the
/// step falls below 1e-9 Ω: convergence is quadratic (the error after a step of δ is
/// ~δ²/(DΩ) for a mode of damping D), so that step's end is the peak to rounding, and
/// |H| there is the Taylor expansion of |H|² to second order (an error ~(δ/DΩ)³), no
/// further solve. Typically three solves per peak. (argmax, max), or `None` if it does
/// not end at least as high as the grid maximum (then [`refine`] takes over).
fn newton(
    s: &mut Solver,
    o: usize,
    i: usize,
    (fa, _): (f64, f64),
    (fm, gm): (f64, f64),
    (fb, _): (f64, f64),
) -> Option<(f64, f64)> {
    let tau = 2.0 * std::f64::consts::PI;
    let (mut a, mut b, mut w) = (tau * fa, tau * fb, tau * fm);
    let mut best = (w, gm);
    for _ in 0..60 {
        let slope = s.slope(w, o, i)?;
        if slope.magnitude > best.1 {
            best = (w, slope.magnitude);
        }
        // with g = |H|² and F1 = g'/g, F2 = g''/g (in Ω): d(1/g)/du over d²(1/g)/du²
        let (f1, f2) = (slope.first, slope.second);
        if f1 > 0.0 {
            a = w;
        } else {
            b = w;
        }
        let curvature = 2.0 * f1 * f1 - f2 + f1 / w;
        let next = (w * w + 2.0 * w * f1 / curvature).sqrt();
        if curvature > 0.0 && (next - w).abs() <= 1e-9 * w {
            let dw = next - w;
            let m = slope.magnitude * (1.0 + f1 * dw + 0.5 * f2 * dw * dw).max(0.0).sqrt();
            return (m >= gm).then_some((next / tau, m));
        }
        w = if curvature > 0.0 && next > a && next < b { next } else { 0.5 * (a + b) };
        if b - a <= 1e-13 * w {
            break;
        }
    }
    (best.1 > gm).then_some((best.0 / tau, best.1))
}

/// The maximum of `g` near the grid maximum `(xm, gm)` between `(xa, ga)` and
/// `(xb, gb)`: successive parabolic interpolation of 1/g² over x² (exact in one step for
/// a single-mass oscillator, where 1/|H|² is a parabola in Ω²), safeguarded by
/// golden-section steps; (argmax, max).
fn refine(
    mut g: impl FnMut(f64) -> f64,
    (xa, ga): (f64, f64),
    (xm, gm): (f64, f64),
    (xb, gb): (f64, f64),
) -> (f64, f64) {
    let inv = |v: f64| 1.0 / (v * v);
    let (mut x1, mut x2, mut x3) = (xa, xm, xb);
    let (mut p1, mut p2, mut p3) = (inv(ga), inv(gm), inv(gb));
    let golden = 0.381_966_011_250_105_1;
    for _ in 0..100 {
        let (u1, u2, u3) = (x1 * x1, x2 * x2, x3 * x3);
        let num = (u2 - u1).powi(2) * (p2 - p3) - (u2 - u3).powi(2) * (p2 - p1);
        let den = (u2 - u1) * (p2 - p3) - (u2 - u3) * (p2 - p1);
        let mut u = u2 - 0.5 * num / den;
        let margin = 1e-3 * (u3 - u1);
        if !(u.is_finite() && u > u1 + margin && u < u3 - margin) {
            // a golden-section step into the larger part of the bracket
            u = if u3 - u2 > u2 - u1 { u2 + golden * (u3 - u2) } else { u2 - golden * (u2 - u1) };
        }
        let x = u.sqrt();
        if (x - x2).abs() <= 1e-13 * x2 || (x3 - x1) <= 1e-13 * x2 {
            break;
        }
        let px = inv(g(x));
        if !px.is_finite() {
            return (x, f64::INFINITY);
        }
        if px < p2 {
            if x < x2 {
                (x3, p3) = (x2, p2);
            } else {
                (x1, p1) = (x2, p2);
            }
            (x2, p2) = (x, px);
        } else if x < x2 {
            (x1, p1) = (x, px);
        } else {
            (x3, p3) = (x, px);
        }
    }
    (x2, 1.0 / p2.sqrt())
}

/// The plant of a derivation with a numeric linear model, for `excitation`.
///
/// A model with nonholonomic constraints has a linear model of first order in
/// z = [Δq_s; Δq̇_i] (more positions than velocities); its plant is written as the
/// dynamic stiffness iΩ I − A of that state (M = 0, C = I, K = −A), so that
/// H = C_z (iΩ I − A)⁻¹ B + D with the same solver, B = [0; M⁻¹ F].
pub fn plant(d: &Derivation, excitation: &Excitation) -> Result<Plant, Error> {
    let (Some(l), Some(n)) = (&d.linearized, &d.numeric) else {
        return Err(Error::NotLinear);
    };
    let get = |name: &str| n.matrices.iter().find(|(k, _)| *k == name).map(|(_, m)| m.clone()).expect("M C G K N F");
    let (m, c, g, k, nn, f) = (get("M"), get("C"), get("G"), get("K"), get("N"), get("F"));
    let model = &d.model;
    let dof = m.nrows();
    let nonholonomic = l.constrained.as_ref().is_some_and(|cl| cl.positions.len() != cl.velocities.len());
    // The coordinates of the linear model: q_s of a constrained model.
    let coordinates = match &l.constrained {
        Some(cl) => cl.positions.clone(),
        None => model.coordinates.clone(),
    };
    let env = reference_env(d);
    // C_meas, D_meas may be written in the intermediates of a constrained linear model.
    let named: Vec<(String, crate::expr::Expr)> = if model.outputs.is_empty() {
        Vec::new()
    } else {
        d.intermediates.iter().map(|(n, a)| (n.clone(), crate::cas::to_expr(a))).collect()
    };
    let inputs: Vec<String> = if !model.inputs.is_empty() {
        model.inputs.clone()
    } else if let Some(cl) = l.constrained.as_ref().filter(|_| nonholonomic) {
        cl.velocities.iter().map(|v| format!("Q_{}", v.strip_suffix("_dot").unwrap_or(v))).collect()
    } else {
        coordinates.iter().map(|q| format!("Q_{q}")).collect()
    };
    let mut p = if nonholonomic {
        let Some((a, b)) = &n.state_space else { return Err(Error::NotLinear) };
        let ns = coordinates.len();
        let nz = a.nrows();
        let (cz, dm, outputs) = if model.outputs.is_empty() {
            let mut cz = DMatrix::zeros(ns, nz);
            cz.view_mut((0, 0), (ns, ns)).fill_with_identity();
            (cz, DMatrix::zeros(ns, b.ncols()), coordinates.clone())
        } else {
            let cm = crate::state_space::evaluate_on(&env, &named, &l.c_meas);
            let dm = crate::state_space::evaluate_on(&env, &named, &l.d_meas);
            (cm, dm, model.outputs.iter().map(|(n, _)| n.clone()).collect())
        };
        let zero = DMatrix::zeros(nz, nz);
        Plant::new(
            zero,
            DMatrix::identity(nz, nz),
            -a,
            b.clone(),
            cz.clone(),
            DMatrix::zeros(cz.nrows(), nz),
            dm,
            inputs,
            outputs,
        )
    } else {
        let (cq, cv, dm, outputs) = if model.outputs.is_empty() {
            (DMatrix::identity(dof, dof), DMatrix::zeros(dof, dof), DMatrix::zeros(dof, f.ncols()), coordinates.clone())
        } else {
            let cm = crate::state_space::evaluate_on(&env, &named, &l.c_meas);
            let dm = crate::state_space::evaluate_on(&env, &named, &l.d_meas);
            let cq = cm.columns(0, dof).into_owned();
            let cv = cm.columns(dof, dof).into_owned();
            (cq, cv, dm, model.outputs.iter().map(|(n, _)| n.clone()).collect())
        };
        Plant::new(m.clone(), c + g, k + nn, f, cq, cv, dm, inputs, outputs)
    };
    // A force column of the second-order equations as one of the plant's: [0; M⁻¹ f]
    // in the first-order state.
    let lift = |col: DMatrix<f64>| -> Result<DMatrix<f64>, Error> {
        if !nonholonomic {
            return Ok(col);
        }
        let nz = p_states(&n.state_space);
        let x = m.clone().lu().solve(&col).ok_or(Error::NotLinear)?;
        let mut z = DMatrix::zeros(nz, col.ncols());
        z.view_mut((nz - dof, 0), (dof, col.ncols())).copy_from(&x);
        Ok(z)
    };
    match excitation {
        Excitation::Force => {}
        Excitation::Unbalance => p.power = 2,
        Excitation::Ground { displacement, rate } => {
            let ground = Ground::new(d, &env)?;
            let (f0, d0) = ground.column(displacement)?;
            p.f0 = lift(f0)?;
            p.d0 = d0;
            match rate {
                Some(v) => {
                    let (f1, d1) = ground.column(v)?;
                    p.f1 = lift(f1)?;
                    p.d1 = d1;
                }
                None => {
                    p.f1 = DMatrix::zeros(p.f0.nrows(), 1);
                    p.d1 = DMatrix::zeros(p.outputs.len(), 1);
                }
            }
            p.inputs = vec![displacement.clone()];
        }
    }
    Ok(p)
}

fn p_states(ab: &Option<(DMatrix<f64>, DMatrix<f64>)>) -> usize {
    ab.as_ref().map_or(0, |(a, _)| a.nrows())
}

/// Values at the reference (t = 0): parameters, q_r, q̇_r, q̈_r and u_r.
fn reference_env(d: &Derivation) -> Env {
    let model = &d.model;
    let mut env = Env::defaults(model);
    let Some(l) = &d.linearized else { return env };
    let t = &model.time;
    for (q, r) in model.coordinates.iter().zip(&l.reference) {
        let rd = crate::cas::d(r, t);
        let rdd = crate::cas::d(&rd, t);
        let (x, v, a) = (env.num(r), env.num(&rd), env.num(&rdd));
        env.set(q, x);
        env.set(&Model::velocity(q), v);
        env.set(&Model::acceleration(q), a);
    }
    for (u, r) in model.inputs.iter().zip(&l.reference_inputs) {
        let x = env.num(r);
        env.set(u, x);
    }
    env
}

/// h − Q (of the reduced equations of a constrained model, which the linear model is
/// taken from) and the outputs y, compiled with the derivation's intermediates, at
/// the reference.
struct Ground<'a> {
    d: &'a Derivation,
    program: Evaluator,
    slots: Vec<f64>,
}

impl<'a> Ground<'a> {
    fn new(d: &'a Derivation, env: &Env) -> Result<Ground<'a>, Error> {
        let (h, q) = match &d.constraints {
            Some(r) => (&r.h, &r.q),
            None => (&d.eom.h, &d.eom.q),
        };
        let mut exprs: Vec<Atom> = h.iter().zip(q).map(|(h, q)| h - q).collect();
        exprs.extend(d.model.outputs.iter().map(|(_, y)| crate::cas::to_atom(y)));
        let program = Evaluator::new(d, &exprs).map_err(|e| Error::Evaluation(e.to_string()))?;
        let slots = program.layout.names.iter().map(|n| env.get(n).unwrap_or(0.0)).collect();
        Ok(Ground { d, program, slots })
    }

    /// −∂(h − Q)/∂p and ∂y/∂p at the reference, for the parameter p, by the forward mode
    /// of the evaluator (through the intermediates by the chain rule).
    fn column(&self, p: &str) -> Result<(DMatrix<f64>, DMatrix<f64>), Error> {
        let model = &self.d.model;
        let Some(slot) = model.parameters.iter().position(|(n, _)| n == p) else {
            let names: Vec<&str> = model.parameters.iter().map(|(n, _)| n.as_str()).collect();
            return Err(Error::NotAParameter { name: p.to_string(), parameters: names.join(", ") });
        };
        let (_, jac) = self.program.jacobian(&self.slots, &[self.program.layout.p(slot)]);
        let ny = model.outputs.len();
        let dof = jac.len() - ny;
        let f = DMatrix::from_fn(dof, 1, |i, _| -jac[i]);
        let y = if ny == 0 { DMatrix::zeros(dof, 1) } else { DMatrix::from_fn(ny, 1, |o, _| jac[dof + o]) };
        Ok((f, y))
    }
}

/// A pgfplots figure of the magnification curves |H| against frequency (log axes),
/// one curve per output and input, resonances marked. Needs `\usepackage{pgfplots}`.
pub fn latex_figure(r: &Frf) -> String {
    let mut s = String::new();
    s.push_str("\\begin{figure}[htbp]\n\\centering\n\\begin{tikzpicture}\n");
    s.push_str("\\begin{loglogaxis}[width=0.9\\textwidth, height=0.55\\textwidth, grid=major,\n");
    s.push_str("  xlabel={frequency $f$ / Hz}, ylabel={magnification $|H(\\mathrm{i}\\,2\\pi f)|$},\n");
    s.push_str("  legend pos=outer north east, legend cell align=left, unbounded coords=jump]\n");
    for (o, out) in r.outputs.iter().enumerate() {
        for (i, inp) in r.inputs.iter().enumerate() {
            s.push_str("\\addplot+[no marks, thick] coordinates {\n");
            for (f, m) in r.frequencies_hz.iter().zip(&r.magnitude[o][i]) {
                if m.is_finite() && *m > 0.0 {
                    s.push_str(&format!("  ({f:.6e}, {m:.6e})\n"));
                } else {
                    s.push_str(&format!("  ({f:.6e}, nan)\n"));
                }
            }
            s.push_str(&format!(
                "}};\n\\addlegendentry{{\\texttt{{{}}} / \\texttt{{{}}}}}\n",
                tex_text(out),
                tex_text(inp)
            ));
        }
    }
    let marks: Vec<String> = r
        .peaks
        .iter()
        .filter(|p| p.magnitude.is_finite() && p.magnitude > 0.0)
        .map(|p| format!("({:.6e}, {:.6e})", p.frequency_hz, p.magnitude))
        .collect();
    if !marks.is_empty() {
        s.push_str(&format!("\\addplot[only marks, mark=o, forget plot] coordinates {{{}}};\n", marks.join(" ")));
    }
    s.push_str("\\end{loglogaxis}\n\\end{tikzpicture}\n");
    s.push_str(
        "\\caption{Magnification curves $|H|$ of the linear model (outputs / inputs); circles mark the resonances.}\n",
    );
    s.push_str("\\end{figure}\n");
    s
}

/// Escapes a name for text mode.
fn tex_text(s: &str) -> String {
    s.replace('\\', "\\textbackslash{}").replace('_', "\\_").replace('&', "\\&").replace('%', "\\%").replace('#', "\\#")
}

/// Adds the figure to an emitted LaTeX text: at the end of a fragment, or before
/// `\end{document}` of a standalone document (whose preamble gains pgfplots).
pub fn add_latex_figure(tex: &str, r: &Frf) -> String {
    let fig = latex_figure(r);
    match (tex.find("\\begin{document}"), tex.rfind("\\end{document}")) {
        (Some(b), Some(e)) => {
            let mut s = String::new();
            s.push_str(&tex[..b]);
            s.push_str("\\usepackage{pgfplots}\n\\pgfplotsset{compat=1.16}\n\n");
            s.push_str(&tex[b..e]);
            s.push_str(&fig);
            s.push('\n');
            s.push_str(&tex[e..]);
            s
        }
        _ => format!("{tex}\n% The magnification figure needs \\usepackage{{pgfplots}} in the preamble.\n{fig}"),
    }
}
