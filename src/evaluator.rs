//! The one compiled evaluator of a derivation: `simulate`, `--equilibrium`, `--frf` and
//! the constrained analyses evaluate M, h, Q, the reduced equations and the energies
//! through it, named intermediates included.
//!
//! [`Program`] is a flat instruction list over registers: each expression tree is
//! walked once at compile time, common subexpressions shared, dead instructions
//! dropped; evaluation is one pass over the list. [`Program::jacobian`] evaluates it in
//! forward mode with dual numbers, so exact partial derivatives by any slot (∂/∂q for
//! the stiffness of an equilibrium, ∂/∂p for ground excitation, ∂/∂q_d for Newton on
//! Φ = 0) come through the intermediates by the chain rule, with no symbolic
//! derivative of a long expression.
//!
//! [`Evaluator`] binds a program to a [`Layout`] of a model's symbols: parameters,
//! coordinates, velocities, accelerations, inputs and time, each a slot.
//!
//! [`Program::eval`] runs native code where it can (feature `jit`, on by default: the
//! instruction list translated to machine code by Cranelift, equal to the interpreter
//! bit for bit) and the interpreter otherwise. A program is interpreted for its first
//! [`JIT_AFTER`] evaluations and translated at the next one, so a program evaluated a
//! few times (a numeric section, an equilibrium's residual) never pays for the
//! translation; a caller that knows better ([`Program::prefer_native`]: a simulation's
//! right-hand side) translates at the first evaluation.
//! `EOMGEN_EVALUATOR=interpreter` keeps every program interpreted, `native` translates
//! each at its first evaluation ([`Backend`]). [`Program::jacobian`] is interpreted.
//!
//! Symbolica's own `ExpressionEvaluator` is not used here: the evaluator must also give
//! forward-mode derivatives by chosen inputs, and it evaluates our own [`Expr`] trees,
//! so that no Symbolica state is needed while a simulation runs.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;

use symbolica::atom::Atom;

use crate::cas;
use crate::expr::{Expr, Func};
use crate::model::Model;
use crate::Derivation;

#[cfg(feature = "jit")]
mod native;

/// How many evaluations a program is interpreted for before [`Backend::Auto`]
/// translates it to native code. Translating costs about as much as this many
/// interpreted evaluations, whatever the size of the program (3 to 9 µs against 4 to 16
/// ns per instruction: the UR5's right-hand side and the bicycle's, BENCHMARKS.md), so a
/// program evaluated fewer times never pays for it and one evaluated more pays at most
/// twice what the better choice would have cost.
pub const JIT_AFTER: usize = 500;

/// Which code [`Program::eval`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Interpreted for the first [`JIT_AFTER`] evaluations, native code after.
    Auto,
    /// The interpreter only.
    Interpreter,
    /// Native code from the first evaluation.
    Native,
}

impl Backend {
    /// The backend `EOMGEN_EVALUATOR` asks for (`auto`, `interpreter` or `native`);
    /// unset or empty is [`Backend::Auto`]. Another value is an error here (the command
    /// line reports it and stops); [`Program::compile`] takes [`Backend::Auto`] for it.
    pub fn from_env() -> Result<Backend, CompileError> {
        match std::env::var("EOMGEN_EVALUATOR") {
            Err(std::env::VarError::NotPresent) => Ok(Backend::Auto),
            Ok(v) => match v.as_str() {
                "" | "auto" => Ok(Backend::Auto),
                "interpreter" => Ok(Backend::Interpreter),
                "native" => Ok(Backend::Native),
                _ => Err(CompileError::Backend(v)),
            },
            Err(std::env::VarError::NotUnicode(v)) => Err(CompileError::Backend(v.to_string_lossy().into_owned())),
        }
    }
}

/// The native code of a program, once asked for.
#[derive(Clone, Debug)]
enum Native {
    /// Not translated (yet).
    Pending,
    /// Translated, in this time.
    #[cfg_attr(not(feature = "jit"), allow(dead_code))]
    Ready(Arc<NativeCode>, Duration),
    /// Not available: the feature is off, the target unsupported, or the translation
    /// failed (the reason).
    Unavailable(String),
}

#[cfg(feature = "jit")]
type NativeCode = native::Code;
#[cfg(not(feature = "jit"))]
type NativeCode = ();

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

impl Ins {
    /// The registers it reads.
    fn args(&self) -> [Option<usize>; 2] {
        match *self {
            Ins::Const(_) | Ins::Load(_) => [None, None],
            Ins::Add(a, b) | Ins::Mul(a, b) | Ins::PowF(a, b) | Ins::Atan2(a, b) => [Some(a), Some(b)],
            Ins::PowI(a, _)
            | Ins::Sqrt(a)
            | Ins::Sin(a)
            | Ins::Cos(a)
            | Ins::Tan(a)
            | Ins::Exp(a)
            | Ins::Log(a)
            | Ins::Fun(_, a) => [Some(a), None],
        }
    }

    fn renamed(&self, r: &[usize]) -> Ins {
        match *self {
            Ins::Const(v) => Ins::Const(v),
            Ins::Load(s) => Ins::Load(s),
            Ins::Add(a, b) => Ins::Add(r[a], r[b]),
            Ins::Mul(a, b) => Ins::Mul(r[a], r[b]),
            Ins::PowI(a, n) => Ins::PowI(r[a], n),
            Ins::PowF(a, b) => Ins::PowF(r[a], r[b]),
            Ins::Sqrt(a) => Ins::Sqrt(r[a]),
            Ins::Sin(a) => Ins::Sin(r[a]),
            Ins::Cos(a) => Ins::Cos(r[a]),
            Ins::Tan(a) => Ins::Tan(r[a]),
            Ins::Exp(a) => Ins::Exp(r[a]),
            Ins::Log(a) => Ins::Log(r[a]),
            Ins::Fun(f, a) => Ins::Fun(f, r[a]),
            Ins::Atan2(a, b) => Ins::Atan2(r[a], r[b]),
        }
    }
}

/// Compiled expressions: evaluate with [`Program::eval`] or [`Program::jacobian`].
#[derive(Clone, Debug)]
pub struct Program {
    ins: Vec<Ins>,
    outputs: Vec<usize>,
    /// One more than the largest slot loaded.
    #[cfg_attr(not(feature = "jit"), allow(dead_code))]
    slots: usize,
    regs: RefCell<Vec<f64>>,
    duals: RefCell<Vec<f64>>,
    backend: Backend,
    evals: Cell<usize>,
    native: RefCell<Native>,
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
    /// `EOMGEN_EVALUATOR` names no backend ([`Backend::from_env`]).
    #[error("`EOMGEN_EVALUATOR` is `{0}`, not a backend\nhint: set it to `auto` (the default), `native` or `interpreter`, or unset it")]
    Backend(String),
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

impl Program {
    /// Compiles `exprs`; `symbols` says where each symbol's value comes from.
    pub fn compile(exprs: &[Expr], symbols: &HashMap<String, Source>) -> Result<Program, CompileError> {
        Program::compile_on(&[], exprs, symbols)
    }

    /// Compiles `exprs` written in the named `intermediates` (each defined in the
    /// symbols and the names before it), which are compiled once each, in order.
    pub fn compile_on(
        intermediates: &[(String, Expr)],
        exprs: &[Expr],
        symbols: &HashMap<String, Source>,
    ) -> Result<Program, CompileError> {
        let mut c = Compiler { ins: Vec::new(), memo: HashMap::new(), symbols, depth: 0 };
        for (name, def) in intermediates {
            let r = c.compile(def)?;
            c.memo.insert(Expr::Sym(name.clone()), r);
        }
        let outputs = exprs.iter().map(|e| c.compile(e)).collect::<Result<Vec<_>, _>>()?;
        let (ins, outputs) = prune(c.ins, outputs);
        let n = ins.len();
        let slots = ins.iter().filter_map(|i| if let Ins::Load(s) = i { Some(s + 1) } else { None }).max().unwrap_or(0);
        Ok(Program {
            ins,
            outputs,
            slots,
            regs: RefCell::new(vec![0.0; n]),
            duals: RefCell::new(Vec::new()),
            backend: Backend::from_env().unwrap_or(Backend::Auto),
            evals: Cell::new(0),
            native: RefCell::new(Native::Pending),
        })
    }

    /// The program with `backend` instead of the one `EOMGEN_EVALUATOR` chose at
    /// compile time (`auto` where it names none: the command line refuses such a
    /// value, see [`Backend::from_env`]); its native code, if any, is dropped.
    pub fn with_backend(mut self, backend: Backend) -> Program {
        self.backend = backend;
        self.evals.set(0);
        self.native = RefCell::new(Native::Pending);
        self
    }

    /// Translates at the first evaluation, where the backend is [`Backend::Auto`]: for a
    /// caller that knows it will evaluate the program many times (a simulation).
    pub fn prefer_native(&mut self) {
        if self.backend == Backend::Auto {
            self.backend = Backend::Native;
        }
    }

    /// The backend asked for.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// How long the translation to native code took, if [`Program::eval`] runs native
    /// code now.
    pub fn native_time(&self) -> Option<Duration> {
        match &*self.native.borrow() {
            Native::Ready(_, t) => Some(*t),
            _ => None,
        }
    }

    /// Why there is no native code, if it was asked for and is not available.
    pub fn native_unavailable(&self) -> Option<String> {
        match &*self.native.borrow() {
            Native::Unavailable(why) => Some(why.clone()),
            _ => None,
        }
    }

    /// The number of instructions.
    pub fn len(&self) -> usize {
        self.ins.len()
    }

    /// Whether there are no instructions.
    pub fn is_empty(&self) -> bool {
        self.ins.is_empty()
    }

    /// The number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Evaluates every output at `slots` into `out` (up to the shorter of the two),
    /// by native code or the interpreter ([`Backend`]): the same values.
    pub fn eval(&self, slots: &[f64], out: &mut [f64]) {
        if let Native::Ready(code, _) = &*self.native.borrow() {
            return self.run(code, slots, out);
        }
        if self.native_due() {
            self.translate();
            return self.eval(slots, out);
        }
        self.interpret(slots, out)
    }

    /// Counts an evaluation; whether to translate now.
    fn native_due(&self) -> bool {
        if !matches!(*self.native.borrow(), Native::Pending) {
            return false;
        }
        let n = self.evals.get() + 1;
        self.evals.set(n);
        match self.backend {
            Backend::Interpreter => false,
            Backend::Native => true,
            Backend::Auto => n > JIT_AFTER,
        }
    }

    /// Translates the program to native code, or records why not.
    fn translate(&self) {
        #[cfg(feature = "jit")]
        let state = {
            let start = std::time::Instant::now();
            match native::compile(&self.ins, &self.outputs, true) {
                Ok(code) => Native::Ready(Arc::new(code), start.elapsed()),
                Err(why) => Native::Unavailable(why),
            }
        };
        #[cfg(not(feature = "jit"))]
        let state = Native::Unavailable("eomgen was built without the feature `jit`".to_string());
        *self.native.borrow_mut() = state;
    }

    #[cfg(feature = "jit")]
    fn run(&self, code: &NativeCode, slots: &[f64], out: &mut [f64]) {
        assert!(slots.len() >= self.slots, "{} slots given, the program loads {}", slots.len(), self.slots);
        let n = self.outputs.len();
        if out.len() >= n {
            // SAFETY: `slots` holds every slot loaded and `out` every output.
            unsafe { code.call(slots.as_ptr(), out.as_mut_ptr()) }
        } else {
            let mut all = vec![0.0; n];
            // SAFETY: as above, into a buffer of every output.
            unsafe { code.call(slots.as_ptr(), all.as_mut_ptr()) }
            out.copy_from_slice(&all[..out.len()]);
        }
    }

    #[cfg(not(feature = "jit"))]
    fn run(&self, _: &NativeCode, slots: &[f64], out: &mut [f64]) {
        self.interpret(slots, out)
    }

    /// [`Program::eval`] by the interpreter, whatever the backend: the reference.
    pub fn interpret(&self, slots: &[f64], out: &mut [f64]) {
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

    /// Evaluates every output at `slots` into `out`, and its partial derivatives by the
    /// slots `wrt` into `jac` (row-major, one row per output, one column per slot of
    /// `wrt`), in forward mode.
    pub fn jacobian(&self, slots: &[f64], wrt: &[usize], out: &mut [f64], jac: &mut [f64]) {
        let w = wrt.len();
        let mut regs = self.regs.borrow_mut();
        let r = regs.as_mut_slice();
        let mut duals = self.duals.borrow_mut();
        duals.clear();
        duals.resize(self.ins.len() * w, 0.0);
        let d = duals.as_mut_slice();
        for k in 0..self.ins.len() {
            let (done, rest) = d.split_at_mut(k * w);
            let dk = &mut rest[..w];
            // dk = s·da (+ t·db).
            let mut chain = |s: f64, a: usize, t: f64, b: Option<usize>| {
                for j in 0..w {
                    dk[j] = s * done[a * w + j] + b.map_or(0.0, |b| t * done[b * w + j]);
                }
            };
            r[k] = match self.ins[k] {
                Ins::Const(v) => v,
                Ins::Load(s) => {
                    for (j, &x) in wrt.iter().enumerate() {
                        dk[j] = if x == s { 1.0 } else { 0.0 };
                    }
                    slots[s]
                }
                Ins::Add(a, b) => {
                    chain(1.0, a, 1.0, Some(b));
                    r[a] + r[b]
                }
                Ins::Mul(a, b) => {
                    chain(r[b], a, r[a], Some(b));
                    r[a] * r[b]
                }
                Ins::PowI(a, n) => {
                    chain(if n == 0 { 0.0 } else { f64::from(n) * r[a].powi(n - 1) }, a, 0.0, None);
                    r[a].powi(n)
                }
                Ins::PowF(a, b) => {
                    let v = r[a].powf(r[b]);
                    let constant_exponent = done[b * w..(b + 1) * w].iter().all(|x| *x == 0.0);
                    if constant_exponent {
                        chain(r[b] * r[a].powf(r[b] - 1.0), a, 0.0, None);
                    } else {
                        chain(r[b] * r[a].powf(r[b] - 1.0), a, v * r[a].ln(), Some(b));
                    }
                    v
                }
                Ins::Sqrt(a) => {
                    let v = r[a].sqrt();
                    chain(0.5 / v, a, 0.0, None);
                    v
                }
                Ins::Sin(a) => {
                    chain(r[a].cos(), a, 0.0, None);
                    r[a].sin()
                }
                Ins::Cos(a) => {
                    chain(-r[a].sin(), a, 0.0, None);
                    r[a].cos()
                }
                Ins::Tan(a) => {
                    let v = r[a].tan();
                    chain(1.0 + v * v, a, 0.0, None);
                    v
                }
                Ins::Exp(a) => {
                    let v = r[a].exp();
                    chain(v, a, 0.0, None);
                    v
                }
                Ins::Log(a) => {
                    chain(1.0 / r[a], a, 0.0, None);
                    r[a].ln()
                }
                Ins::Fun(f, a) => {
                    let x = r[a];
                    let s = match f {
                        Func::Abs | Func::Sign if x == 0.0 => 0.0,
                        Func::Abs => x.signum(),
                        Func::Sign => 0.0,
                        Func::Asin => 1.0 / (1.0 - x * x).sqrt(),
                        Func::Acos => -1.0 / (1.0 - x * x).sqrt(),
                        Func::Sin => x.cos(),
                        Func::Cos => -x.sin(),
                        Func::Tan => 1.0 + x.tan().powi(2),
                        Func::Exp => x.exp(),
                        Func::Log => 1.0 / x,
                        Func::Atan2 => f64::NAN,
                    };
                    chain(s, a, 0.0, None);
                    f.eval(&[x])
                }
                Ins::Atan2(a, b) => {
                    let (y, x) = (r[a], r[b]);
                    let n = x * x + y * y;
                    chain(x / n, a, -y / n, Some(b));
                    y.atan2(x)
                }
            };
        }
        for (i, &k) in self.outputs.iter().enumerate() {
            out[i] = r[k];
            jac[i * w..(i + 1) * w].copy_from_slice(&d[k * w..(k + 1) * w]);
        }
    }
}

/// Drops the instructions no output needs (intermediates a program does not use) and
/// renumbers the rest, keeping their order.
fn prune(ins: Vec<Ins>, outputs: Vec<usize>) -> (Vec<Ins>, Vec<usize>) {
    let mut live = vec![false; ins.len()];
    for &o in &outputs {
        live[o] = true;
    }
    for k in (0..ins.len()).rev() {
        if live[k] {
            for a in ins[k].args().into_iter().flatten() {
                live[a] = true;
            }
        }
    }
    let mut rename = vec![usize::MAX; ins.len()];
    let mut kept = Vec::with_capacity(live.iter().filter(|x| **x).count());
    for (k, i) in ins.iter().enumerate() {
        if live[k] {
            rename[k] = kept.len();
            kept.push(i.renamed(&rename));
        }
    }
    (kept, outputs.iter().map(|&o| rename[o]).collect())
}

/// The slots of a model's symbols: parameters, q, q̇, q̈, inputs, t, in this order.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The symbol of each slot.
    pub names: Vec<String>,
    index: HashMap<String, usize>,
    np: usize,
    f: usize,
    nu: usize,
}

impl Layout {
    /// The layout of a model.
    pub fn of(m: &Model) -> Layout {
        let mut names: Vec<String> = m.parameters.iter().map(|(p, _)| p.clone()).collect();
        names.extend(m.coordinates.iter().cloned());
        names.extend(m.coordinates.iter().map(|q| Model::velocity(q)));
        names.extend(m.coordinates.iter().map(|q| Model::acceleration(q)));
        names.extend(m.inputs.iter().cloned());
        names.push(m.time.clone());
        let index = names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        Layout { names, index, np: m.parameters.len(), f: m.dof(), nu: m.inputs.len() }
    }

    /// The slot of a symbol.
    pub fn slot(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// The number of slots.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no slots (never: t has one).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The slot of parameter `i`.
    pub fn p(&self, i: usize) -> usize {
        i
    }

    /// The slot of coordinate `i`.
    pub fn q(&self, i: usize) -> usize {
        self.np + i
    }

    /// The slot of velocity `i`.
    pub fn qd(&self, i: usize) -> usize {
        self.np + self.f + i
    }

    /// The slot of acceleration `i`.
    pub fn qdd(&self, i: usize) -> usize {
        self.np + 2 * self.f + i
    }

    /// The slot of input `i`.
    pub fn u(&self, i: usize) -> usize {
        self.np + 3 * self.f + i
    }

    /// The slot of t.
    pub fn t(&self) -> usize {
        self.np + 3 * self.f + self.nu
    }

    /// Slot values: the parameter defaults, everything else 0.
    pub fn defaults(&self, m: &Model) -> Vec<f64> {
        let mut v = vec![0.0; self.len()];
        for (i, (_, x)) in m.parameters.iter().enumerate() {
            v[i] = *x;
        }
        v
    }

    /// Every symbol bound to its slot.
    pub fn sources(&self) -> HashMap<String, Source> {
        self.index.iter().map(|(n, &i)| (n.clone(), Source::Slot(i))).collect()
    }
}

/// A [`Program`] of a derivation's expressions over the [`Layout`] of its model, with
/// its named intermediates.
#[derive(Clone, Debug)]
pub struct Evaluator {
    /// The slots.
    pub layout: Layout,
    program: Program,
}

impl Evaluator {
    /// Compiles `exprs` of the derivation `d` (written in its symbols and intermediates).
    pub fn new(d: &Derivation, exprs: &[Atom]) -> Result<Evaluator, CompileError> {
        Evaluator::with_inputs(d, exprs, None)
    }

    /// [`Evaluator::new`] with the inputs given as expressions of the other symbols
    /// (an input that `inputs` leaves out is 0); `None` keeps the inputs as slots.
    pub fn with_inputs(
        d: &Derivation,
        exprs: &[Atom],
        inputs: Option<&[(String, Expr)]>,
    ) -> Result<Evaluator, CompileError> {
        Evaluator::build(&d.model, &d.intermediates, exprs, inputs)
    }

    /// [`Evaluator::new`] before a [`Derivation`] exists: the model and the named
    /// intermediates the expressions are written in.
    pub fn for_model(m: &Model, intermediates: &[(String, Atom)], exprs: &[Atom]) -> Result<Evaluator, CompileError> {
        Evaluator::build(m, intermediates, exprs, None)
    }

    fn build(
        m: &Model,
        intermediates: &[(String, Atom)],
        exprs: &[Atom],
        inputs: Option<&[(String, Expr)]>,
    ) -> Result<Evaluator, CompileError> {
        let intermediates: Vec<(String, Expr)> =
            intermediates.iter().map(|(n, a)| (n.clone(), cas::to_expr(a))).collect();
        Evaluator::build_on(m, &intermediates, exprs, inputs)
    }

    /// [`Evaluator::with_inputs`] on intermediates already in [`Expr`] form: for a
    /// caller compiling several evaluators of one derivation (a simulation), which
    /// converts them once.
    pub(crate) fn build_on(
        m: &Model,
        intermediates: &[(String, Expr)],
        exprs: &[Atom],
        inputs: Option<&[(String, Expr)]>,
    ) -> Result<Evaluator, CompileError> {
        let layout = Layout::of(m);
        let mut symbols = layout.sources();
        if let Some(given) = inputs {
            for u in &m.inputs {
                let e = given.iter().find(|(n, _)| n == u).map_or(Expr::int(0), |(_, e)| e.clone());
                symbols.insert(u.clone(), Source::Expr(e));
            }
        }
        let exprs: Vec<Expr> = exprs.iter().map(cas::to_expr).collect();
        let program = Program::compile_on(intermediates, &exprs, &symbols)?;
        Ok(Evaluator { layout, program })
    }

    /// The compiled program.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// See [`Program::prefer_native`].
    pub fn prefer_native(&mut self) {
        self.program.prefer_native()
    }

    /// Evaluates every expression at `slots` (see [`Layout`]).
    pub fn eval(&self, slots: &[f64], out: &mut [f64]) {
        self.program.eval(slots, out)
    }

    /// The values as a new vector.
    pub fn values(&self, slots: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.program.outputs()];
        self.program.eval(slots, &mut out);
        out
    }

    /// Values and partial derivatives by `wrt` (see [`Program::jacobian`]).
    pub fn jacobian(&self, slots: &[f64], wrt: &[usize]) -> (Vec<f64>, Vec<f64>) {
        let n = self.program.outputs();
        let mut out = vec![0.0; n];
        let mut jac = vec![0.0; n * wrt.len()];
        self.program.jacobian(slots, wrt, &mut out, &mut jac);
        (out, jac)
    }
}
