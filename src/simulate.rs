//! Simulation of the nonlinear equations M(q) q̈ + h(q, q̇, t) = Q(q, q̇, t, u): an
//! adaptive, error-controlled Dormand–Prince 5(4) integrator (crate `ode_solvers`,
//! dense output at a fixed interval) on the state [q, q̇], with two extra states for
//! the energy balance: the work of Q, ∫ Q·q̇ dt, and the dissipated energy ∫ 2D dt
//! (2D = q̇·∂D/∂q̇ for a Rayleigh function quadratic in q̇). Then
//! E(t) − E(0) = ∫ Q·q̇ dt − ∫ 2D dt for a scleronomic model.
//!
//! M, h, Q, D, T and V are compiled once into a [`Program`]: a flat instruction list
//! over registers with common subexpressions shared (one pass over each tree at
//! compile time, none per step).

use std::cell::RefCell;
use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};
use serde_json::Value;

use crate::cas;
use crate::expr::{Expr, Func};
use crate::model::Model;
use crate::Derivation;

/// One instruction; its result goes to the register of its own index.
#[derive(Clone, Debug)]
enum Ins {
    Const(f64),
    Load(usize),
    Add(usize, usize),
    Mul(usize, usize),
    PowI(usize, i32),
    PowF(usize, usize),
    Sqrt(usize),
    Sin(usize),
    Cos(usize),
    Tan(usize),
    Exp(usize),
    Log(usize),
    /// Any other function of one argument.
    Fun(Func, usize),
    Atan2(usize, usize),
}

/// Compiled expressions: evaluate with [`Program::eval`].
#[derive(Clone, Debug)]
pub struct Program {
    ins: Vec<Ins>,
    outputs: Vec<usize>,
    regs: RefCell<Vec<f64>>,
}

/// Where a symbol's value comes from.
#[derive(Clone, Debug)]
pub enum Source {
    /// Index into the slots passed to [`Program::eval`].
    Slot(usize),
    /// A constant (a parameter's default).
    Const(f64),
    /// An expression compiled in place (an input given as a function of t).
    Expr(Expr),
}

struct Compiler<'a> {
    ins: Vec<Ins>,
    memo: HashMap<Expr, usize>,
    symbols: &'a HashMap<String, Source>,
    depth: usize,
}

impl Compiler<'_> {
    fn push(&mut self, i: Ins) -> usize {
        self.ins.push(i);
        self.ins.len() - 1
    }

    fn compile(&mut self, e: &Expr) -> Result<usize, CompileError> {
        if let Some(&r) = self.memo.get(e) {
            return Ok(r);
        }
        let r = match e {
            Expr::Num(n, d) => self.push(Ins::Const(*n as f64 / *d as f64)),
            Expr::Pi => self.push(Ins::Const(std::f64::consts::PI)),
            Expr::Sym(s) => match self.symbols.get(s) {
                Some(Source::Slot(k)) => self.push(Ins::Load(*k)),
                Some(Source::Const(v)) => self.push(Ins::Const(*v)),
                Some(Source::Expr(x)) => {
                    self.depth += 1;
                    if self.depth > 64 {
                        return Err(CompileError::Recursive(s.clone()));
                    }
                    let x = x.clone();
                    let r = self.compile(&x)?;
                    self.depth -= 1;
                    r
                }
                None => return Err(CompileError::Unbound(s.clone())),
            },
            Expr::Add(xs) | Expr::Mul(xs) => {
                let mut acc = self.compile(&xs[0])?;
                for x in &xs[1..] {
                    let r = self.compile(x)?;
                    acc = self.push(if matches!(e, Expr::Add(_)) { Ins::Add(acc, r) } else { Ins::Mul(acc, r) });
                }
                acc
            }
            Expr::Pow(b, x) => {
                let base = self.compile(b)?;
                match **x {
                    Expr::Num(n, 1) if n.abs() < 1 << 20 => self.push(Ins::PowI(base, n as i32)),
                    Expr::Num(1, 2) => self.push(Ins::Sqrt(base)),
                    Expr::Num(-1, 2) => {
                        let s = self.push(Ins::Sqrt(base));
                        self.push(Ins::PowI(s, -1))
                    }
                    _ => {
                        let ex = self.compile(x)?;
                        self.push(Ins::PowF(base, ex))
                    }
                }
            }
            Expr::Fun(f, xs) => {
                let a = self.compile(&xs[0])?;
                let op = match f {
                    Func::Sin => Ins::Sin(a),
                    Func::Cos => Ins::Cos(a),
                    Func::Tan => Ins::Tan(a),
                    Func::Exp => Ins::Exp(a),
                    Func::Log => Ins::Log(a),
                    Func::Atan2 => {
                        let x = self.compile(xs.get(1).ok_or(CompileError::Atan2Arguments)?)?;
                        Ins::Atan2(a, x)
                    }
                    f => Ins::Fun(*f, a),
                };
                self.push(op)
            }
        };
        self.memo.insert(e.clone(), r);
        Ok(r)
    }
}

/// Why the evaluator of a set of expressions cannot be compiled.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CompileError {
    /// A symbol whose definition refers back to itself.
    #[error("`{0}` is defined in terms of itself")]
    Recursive(String),
    /// A symbol without a value.
    #[error("no value for `{0}`")]
    Unbound(String),
    /// `atan2` with one argument.
    #[error("atan2 needs two arguments")]
    Atan2Arguments,
}

/// Why a simulation cannot run, or stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A bad `--initial` or `--inputs` value: where (`--inputs.tau`), what, and how to
    /// fix it.
    #[error("{path}: {message}{}", hint.as_ref().map_or(String::new(), |h| format!("\n  hint: {h}")))]
    Argument {
        /// The option and key.
        path: String,
        /// What is wrong.
        message: String,
        /// How to fix it.
        hint: Option<String>,
    },
    /// The evaluator of the equations cannot be compiled.
    #[error(transparent)]
    Compile(#[from] CompileError),
    /// M q̈ + h = Q cannot be solved at the initial state.
    #[error("the equations of motion cannot be evaluated at the initial state (M singular, or a value undefined)\n  hint: choose other --initial values")]
    InitialState,
    /// The integrator gave up.
    #[error("the integration failed: {0}\n  hint: loosen --rtol/--atol or shorten --t-end")]
    Integration(String),
    /// The solution left the finite numbers.
    #[error("the solution is not finite at t = {0} s\n  hint: check the model and --initial values")]
    NotFinite(f64),
}

fn argument(path: String, message: String, hint: Option<String>) -> Error {
    Error::Argument { path, message, hint }
}

impl Program {
    /// Compiles `exprs`; `symbols` says where each symbol's value comes from.
    pub fn compile(exprs: &[Expr], symbols: &HashMap<String, Source>) -> Result<Program, CompileError> {
        let mut c = Compiler { ins: Vec::new(), memo: HashMap::new(), symbols, depth: 0 };
        let outputs = exprs.iter().map(|e| c.compile(e)).collect::<Result<Vec<_>, _>>()?;
        let n = c.ins.len();
        Ok(Program { ins: c.ins, outputs, regs: RefCell::new(vec![0.0; n]) })
    }

    /// The number of instructions.
    pub fn len(&self) -> usize {
        self.ins.len()
    }

    /// Whether there are no instructions.
    pub fn is_empty(&self) -> bool {
        self.ins.is_empty()
    }

    /// Evaluates every output at `slots` into `out`.
    pub fn eval(&self, slots: &[f64], out: &mut [f64]) {
        let mut regs = self.regs.borrow_mut();
        let r = regs.as_mut_slice();
        for k in 0..self.ins.len() {
            r[k] = match self.ins[k] {
                Ins::Const(v) => v,
                Ins::Load(s) => slots[s],
                Ins::Add(a, b) => r[a] + r[b],
                Ins::Mul(a, b) => r[a] * r[b],
                Ins::PowI(a, n) => r[a].powi(n),
                Ins::PowF(a, b) => r[a].powf(r[b]),
                Ins::Sqrt(a) => r[a].sqrt(),
                Ins::Sin(a) => r[a].sin(),
                Ins::Cos(a) => r[a].cos(),
                Ins::Tan(a) => r[a].tan(),
                Ins::Exp(a) => r[a].exp(),
                Ins::Log(a) => r[a].ln(),
                Ins::Fun(f, a) => f.eval(&[r[a]]),
                Ins::Atan2(a, b) => r[a].atan2(r[b]),
            };
        }
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = r[k];
        }
    }
}

/// What to simulate.
#[derive(Clone, Debug)]
pub struct Options {
    /// End time in s.
    pub t_end: f64,
    /// Output interval in s.
    pub dt_out: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Initial [q, q̇].
    pub initial: Vec<f64>,
    /// Inputs as expressions (of t, parameters, q, q̇); missing inputs are 0.
    pub inputs: Vec<(String, Expr)>,
}

/// A computed trajectory at the output times.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Output times.
    pub t: Vec<f64>,
    /// [q, q̇] per time.
    pub states: Vec<Vec<f64>>,
    /// T per time.
    pub kinetic: Vec<f64>,
    /// V per time.
    pub potential: Vec<f64>,
    /// ∫ Q·q̇ dt per time.
    pub work: Vec<f64>,
    /// ∫ 2D dt per time.
    pub dissipated: Vec<f64>,
    /// Whether T, V or D depend on t (the balance then does not hold as written).
    pub rheonomic: bool,
    /// Integrator statistics: accepted steps, rejected steps, rhs evaluations.
    pub steps: (u32, u32, u32),
}

impl Trajectory {
    /// E = T + V at output k.
    pub fn energy(&self, k: usize) -> f64 {
        self.kinetic[k] + self.potential[k]
    }

    /// E(end) − E(0) − (∫Q·q̇ − ∫2D): zero up to the integration error.
    pub fn balance_error(&self) -> f64 {
        let n = self.t.len() - 1;
        self.energy(n) - self.energy(0) - (self.work[n] - self.dissipated[n])
    }

    /// The CSV text: `t,<coordinates>,<velocities>,T,V,E`.
    pub fn csv(&self) -> String {
        let mut s = String::from("t");
        for q in &self.coordinates {
            s.push(',');
            s.push_str(q);
        }
        for q in &self.coordinates {
            s.push(',');
            s.push_str(&Model::velocity(q));
        }
        s.push_str(",T,V,E\n");
        for k in 0..self.t.len() {
            s.push_str(&format!("{}", self.t[k]));
            for x in &self.states[k] {
                s.push_str(&format!(",{x}"));
            }
            s.push_str(&format!(",{},{},{}\n", self.kinetic[k], self.potential[k], self.energy(k)));
        }
        s
    }

    /// The energy report printed at the end.
    pub fn report(&self) -> String {
        let n = self.t.len() - 1;
        let (e0, e1) = (self.energy(0), self.energy(n));
        let mut s =
            format!("steps: {} accepted, {} rejected, {} rhs evaluations\n", self.steps.0, self.steps.1, self.steps.2);
        if self.dissipated[n].abs() == 0.0 && self.work[n].abs() == 0.0 {
            s.push_str(&format!(
                "energy drift: E(end) − E(0) = {:.3e} J (relative {:.3e}), E(0) = {e0:.6e} J\n",
                e1 - e0,
                (e1 - e0) / e0.abs().max(f64::MIN_POSITIVE)
            ));
        } else {
            s.push_str(&format!(
                "energy balance: E(end) − E(0) = {:.6e} J, work of Q ∫Q·q̇ dt = {:.6e} J, dissipated ∫2D dt = {:.6e} J, mismatch {:.3e} J\n",
                e1 - e0,
                self.work[n],
                self.dissipated[n],
                self.balance_error()
            ));
        }
        if self.rheonomic {
            s.push_str("note: T, V or D depend on t explicitly; the balance above leaves out ∂(T + V)/∂t\n");
        }
        s
    }
}

/// The compiled model: q̈ and the energies at a state.
pub struct Simulator {
    f: usize,
    rhs: Program,
    energy: Program,
    /// q, q̇, t slots.
    slots: RefCell<Vec<f64>>,
    out: RefCell<Vec<f64>>,
    rheonomic: bool,
}

fn symbols(model: &Model, inputs: &[(String, Expr)]) -> HashMap<String, Source> {
    let mut s: HashMap<String, Source> = HashMap::new();
    for (p, v) in &model.parameters {
        s.insert(p.clone(), Source::Const(*v));
    }
    let f = model.coordinates.len();
    for (i, q) in model.coordinates.iter().enumerate() {
        s.insert(q.clone(), Source::Slot(i));
        s.insert(Model::velocity(q), Source::Slot(f + i));
    }
    s.insert(model.time.clone(), Source::Slot(2 * f));
    for u in &model.inputs {
        let e = inputs.iter().find(|(n, _)| n == u).map_or(Expr::int(0), |(_, e)| e.clone());
        s.insert(u.clone(), Source::Expr(e));
    }
    s
}

impl Simulator {
    /// Compiles M, h, Q, 2D, T, V of a derivation, with the inputs given.
    pub fn new(d: &Derivation, inputs: &[(String, Expr)]) -> Result<Simulator, CompileError> {
        let model = &d.model;
        let f = model.coordinates.len();
        let syms = symbols(model, inputs);
        let mut exprs: Vec<Expr> = Vec::new();
        for row in &d.eom.mass_matrix {
            exprs.extend(row.iter().map(cas::to_expr));
        }
        exprs.extend(d.eom.h.iter().map(cas::to_expr));
        exprs.extend(d.eom.q.iter().map(cas::to_expr));
        // 2D as q̇·∂D/∂q̇ (equal to 2D for a quadratic Rayleigh function).
        let qd: Vec<String> = model.coordinates.iter().map(|q| Model::velocity(q)).collect();
        let two_d = cas::sum(qd.iter().map(|v| cas::var(v) * cas::d(&d.energies.dissipation, v)).collect());
        exprs.push(cas::to_expr(&two_d));
        let rhs = Program::compile(&exprs, &syms)?;
        let energy =
            Program::compile(&[cas::to_expr(&d.energies.kinetic), cas::to_expr(&d.energies.potential)], &syms)?;
        let t = &model.time;
        let rheonomic =
            [&d.energies.kinetic, &d.energies.potential, &d.energies.dissipation].iter().any(|e| cas::contains(e, t));
        let n_out = exprs.len();
        Ok(Simulator {
            f,
            rhs,
            energy,
            slots: RefCell::new(vec![0.0; 2 * f + 1]),
            out: RefCell::new(vec![0.0; n_out]),
            rheonomic,
        })
    }

    /// The instruction counts of the two programs (rhs, energies).
    pub fn sizes(&self) -> (usize, usize) {
        (self.rhs.len(), self.energy.len())
    }

    /// ż for z = [q, q̇, W_Q, W_D]: [q̇, M⁻¹(Q − h), Q·q̇, 2D]. NaN when M is singular.
    pub fn derivative(&self, t: f64, z: &[f64], dz: &mut [f64]) {
        let f = self.f;
        let mut slots = self.slots.borrow_mut();
        slots[..2 * f].copy_from_slice(&z[..2 * f]);
        slots[2 * f] = t;
        let mut out = self.out.borrow_mut();
        self.rhs.eval(&slots, &mut out);
        let m = DMatrix::from_row_slice(f, f, &out[..f * f]);
        let h = &out[f * f..f * f + f];
        let q = &out[f * f + f..f * f + 2 * f];
        let rhs = DVector::from_fn(f, |i, _| q[i] - h[i]);
        let qdd = match m.clone().cholesky() {
            Some(c) => c.solve(&rhs),
            None => m.lu().solve(&rhs).unwrap_or_else(|| DVector::from_element(f, f64::NAN)),
        };
        dz[..f].copy_from_slice(&z[f..2 * f]);
        dz[f..2 * f].copy_from_slice(qdd.as_slice());
        dz[2 * f] = (0..f).map(|i| q[i] * z[f + i]).sum();
        dz[2 * f + 1] = out[f * f + 2 * f];
    }

    /// (T, V) at a state.
    pub fn energies(&self, t: f64, z: &[f64]) -> (f64, f64) {
        let f = self.f;
        let mut slots = self.slots.borrow_mut();
        slots[..2 * f].copy_from_slice(&z[..2 * f]);
        slots[2 * f] = t;
        let mut out = [0.0; 2];
        self.energy.eval(&slots, &mut out);
        (out[0], out[1])
    }
}

struct Ode<'a> {
    sim: &'a Simulator,
    progress: RefCell<&'a mut dyn FnMut(f64)>,
}

impl ode_solvers::System<f64, ode_solvers::DVector<f64>> for Ode<'_> {
    fn system(&self, t: f64, y: &ode_solvers::DVector<f64>, dy: &mut ode_solvers::DVector<f64>) {
        self.sim.derivative(t, y.as_slice(), dy.as_mut_slice());
    }

    fn solout(&mut self, t: f64, _y: &ode_solvers::DVector<f64>, _dy: &ode_solvers::DVector<f64>) -> bool {
        (self.progress.get_mut())(t);
        false
    }
}

/// Integrates from t = 0 to `t_end`; `progress` hears the time reached after each step.
pub fn run(d: &Derivation, o: &Options, progress: &mut dyn FnMut(f64)) -> Result<Trajectory, Error> {
    let sim = Simulator::new(d, &o.inputs)?;
    let f = sim.f;
    let mut y0 = o.initial.clone();
    y0.extend([0.0, 0.0]);
    let mut dz = vec![0.0; 2 * f + 2];
    sim.derivative(0.0, &y0, &mut dz);
    if dz.iter().any(|x| !x.is_finite()) {
        return Err(Error::InitialState);
    }
    let ode = Ode { sim: &sim, progress: RefCell::new(progress) };
    // Integrate half an output step further, so that floating-point drift of the dense
    // output times never drops the last one.
    let mut solver = ode_solvers::Dopri5::from_param(
        ode,
        0.0,
        o.t_end + 0.5 * o.dt_out,
        o.dt_out,
        ode_solvers::DVector::from_vec(y0),
        o.rtol,
        o.atol,
        0.9,
        0.04,
        0.2,
        10.0,
        o.t_end,
        0.0,
        u32::MAX,
        u32::MAX,
        ode_solvers::dop_shared::OutputType::Dense,
    );
    let stats = solver.integrate().map_err(|e| Error::Integration(e.to_string()))?;
    let mut traj = Trajectory {
        coordinates: d.model.coordinates.clone(),
        t: Vec::new(),
        states: Vec::new(),
        kinetic: Vec::new(),
        potential: Vec::new(),
        work: Vec::new(),
        dissipated: Vec::new(),
        rheonomic: sim.rheonomic,
        steps: (stats.accepted_steps, stats.rejected_steps, stats.num_eval),
    };
    let (_, ys) = solver.results().get();
    for (k, y) in ys.iter().enumerate() {
        let t = k as f64 * o.dt_out;
        if t > o.t_end * (1.0 + 1e-12) + 1e-300 {
            break;
        }
        let z = y.as_slice();
        if z.iter().any(|x| !x.is_finite()) {
            return Err(Error::NotFinite(t));
        }
        let (kin, pot) = sim.energies(t, z);
        traj.t.push(t);
        traj.states.push(z[..2 * f].to_vec());
        traj.kinetic.push(kin);
        traj.potential.push(pot);
        traj.work.push(z[2 * f]);
        traj.dissipated.push(z[2 * f + 1]);
    }
    Ok(traj)
}

fn list(names: &[String]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// Parses `--initial`: a JSON object of coordinates and velocities (`phi_dot`) with
/// numbers; the others start at 0. Returns [q, q̇].
pub fn parse_initial(model: &Model, text: Option<&str>) -> Result<Vec<f64>, Error> {
    let f = model.coordinates.len();
    let mut z = vec![0.0; 2 * f];
    let Some(text) = text else { return Ok(z) };
    let q0 = &model.coordinates[0];
    let v: Value = serde_json::from_str(text).map_err(|e| {
        let hint = format!("write a JSON object, e.g. '{{\"{q0}\": 0.1}}'");
        argument("--initial".into(), format!("not JSON: {e}"), Some(hint))
    })?;
    let Value::Object(o) = v else {
        let hint = format!("e.g. '{{\"{q0}\": 0.1}}'");
        return Err(argument("--initial".into(), "expected a JSON object".into(), Some(hint)));
    };
    let names: Vec<String> =
        model.coordinates.iter().cloned().chain(model.coordinates.iter().map(|q| Model::velocity(q))).collect();
    for (k, val) in &o {
        let Some(i) = names.iter().position(|n| n == k) else {
            return Err(argument(
                format!("--initial.{k}"),
                format!("`{k}` is not a coordinate or velocity of the model"),
                Some(format!("use one of {}", list(&names))),
            ));
        };
        let x = match val {
            Value::Number(n) => n.as_f64(),
            Value::String(s) => crate::parser::parse(s)
                .ok()
                .and_then(|e| e.eval(&|s| model.parameters.iter().find(|(p, _)| p == s).map(|(_, v)| *v)).ok()),
            _ => None,
        };
        match x.filter(|x| x.is_finite()) {
            Some(x) => z[i] = x,
            None => {
                return Err(argument(
                    format!("--initial.{k}"),
                    format!("`{val}` is not a finite number"),
                    Some("write a number (or an expression of the parameters as a string)".into()),
                ))
            }
        }
    }
    Ok(z)
}

/// Parses `--inputs`: a JSON object of input names and expressions (strings, or
/// numbers) in t, the parameters, coordinates and velocities.
pub fn parse_inputs(model: &Model, text: Option<&str>) -> Result<Vec<(String, Expr)>, Error> {
    let Some(text) = text else { return Ok(vec![]) };
    let example = model.inputs.first().map_or("u".to_string(), Clone::clone);
    let v: Value = serde_json::from_str(text).map_err(|e| {
        let hint = format!("write a JSON object, e.g. '{{\"{example}\": \"sin(3*t)\"}}'");
        argument("--inputs".into(), format!("not JSON: {e}"), Some(hint))
    })?;
    let Value::Object(o) = v else {
        let hint = format!("e.g. '{{\"{example}\": \"sin(3*t)\"}}'");
        return Err(argument("--inputs".into(), "expected a JSON object".into(), Some(hint)));
    };
    let mut known: Vec<String> = model.parameters.iter().map(|(p, _)| p.clone()).collect();
    known.push(model.time.clone());
    known.extend(model.coordinates.iter().cloned());
    known.extend(model.coordinates.iter().map(|q| Model::velocity(q)));
    let mut out = Vec::new();
    for (k, val) in &o {
        if !model.inputs.contains(k) {
            let hint = if model.inputs.is_empty() {
                "the model has no inputs".to_string()
            } else {
                format!("use one of {}", list(&model.inputs))
            };
            return Err(argument(format!("--inputs.{k}"), format!("`{k}` is not an input of the model"), Some(hint)));
        }
        let text = match val {
            Value::String(s) => s.clone(),
            Value::Number(n) => n.to_string(),
            _ => {
                let what = "expected an expression as a string, e.g. \"sin(3*t)\"";
                return Err(argument(format!("--inputs.{k}"), what.into(), None));
            }
        };
        let e = crate::parser::parse(&text).map_err(|e| {
            argument(format!("--inputs.{k}"), format!("`{text}`, column {}: {}", e.column, e.message), None)
        })?;
        for s in crate::parser::symbols(&e) {
            if !known.contains(&s) {
                return Err(argument(
                    format!("--inputs.{k}"),
                    format!("unknown symbol `{s}` in `{text}`"),
                    Some(format!(
                        "an input may use the time `{}`, the parameters, coordinates and velocities",
                        model.time
                    )),
                ));
            }
        }
        out.push((k.clone(), e));
    }
    Ok(out)
}
