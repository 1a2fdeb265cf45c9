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

mod limits;
pub use limits::limit_warnings;

use std::cell::RefCell;

use nalgebra::{DMatrix, DVector};
use serde_json::Value;

use crate::cas;
use crate::evaluator::{Evaluator, Layout};
use crate::expr::Expr;
use crate::model::Model;
use crate::Derivation;
use ode_solvers::dop_shared::OutputType;

pub use crate::evaluator::{CompileError, Program, Source};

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
    /// The constraint Jacobian in the dependent velocities, A_d, is singular.
    #[error("the constraint Jacobian A_d in the dependent velocities {dependent} is singular at t = {t} s, {state}\n  hint: the mechanism reached a position where the constraints do not determine the dependent velocities (a dead centre); choose other `constraints.dependent`, or stop before it with --t-end")]
    Singular {
        /// The time.
        t: f64,
        /// The coordinates there.
        state: String,
        /// The dependent velocities.
        dependent: String,
    },
    /// Newton's method did not bring the coordinates back onto Φ = 0.
    #[error("the projection onto the holonomic constraints failed at t = {t} s (max |Φ| = {residual:.3e})\n  hint: tighten --rtol/--atol or shorten --dt-out")]
    Projection {
        /// The time.
        t: f64,
        /// max |Φ| after the Newton steps.
        residual: f64,
    },
}

fn argument(path: String, message: String, hint: Option<String>) -> Error {
    Error::Argument { path, message, hint }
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
    /// [q, q̇] per time (every coordinate and velocity, the dependent ones of a
    /// constrained model included).
    pub states: Vec<Vec<f64>>,
    /// T per time.
    pub kinetic: Vec<f64>,
    /// V per time.
    pub potential: Vec<f64>,
    /// ∫ Q·q̇ dt per time.
    pub work: Vec<f64>,
    /// ∫ 2D dt per time.
    pub dissipated: Vec<f64>,
    /// Whether T, V or D depend on t, or a constraint does (the balance then does not
    /// hold as written).
    pub rheonomic: bool,
    /// Integrator statistics: accepted steps, rejected steps, rhs evaluations.
    pub steps: (u32, u32, u32),
    /// The names of the constraint forces (`lambda_1`, …, `mu_1`, …); empty for a model
    /// without constraints.
    pub force_names: Vec<String>,
    /// The constraint forces λ, μ per time.
    pub forces: Vec<Vec<f64>>,
    /// Of a constrained model: how well the constraints held.
    pub constraints: Option<ConstraintReport>,
    /// The instruction counts of the compiled right-hand side and energies.
    pub instructions: (usize, usize),
    /// How long translating the right-hand side to native code took, if it ran as
    /// native code (after its first [`crate::evaluator::JIT_AFTER`] evaluations); `None`
    /// if it was interpreted throughout.
    pub native: Option<std::time::Duration>,
}

/// How well the constraints held along a constrained simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstraintReport {
    /// max |Φ| at the output times, before each projection onto Φ = 0 (the drift of
    /// one output interval).
    pub drift: f64,
    /// max |Φ| at the output times after projection (what the CSV holds).
    pub holonomic: f64,
    /// max |Ψ| at the output times.
    pub nonholonomic: f64,
    /// The projections onto Φ = 0.
    pub projections: usize,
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

    /// The CSV text: `t,<coordinates>,<velocities>[,<constraint forces>],T,V,E`.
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
        for n in &self.force_names {
            s.push(',');
            s.push_str(n);
        }
        s.push_str(",T,V,E\n");
        for k in 0..self.t.len() {
            s.push_str(&format!("{}", self.t[k]));
            for x in &self.states[k] {
                s.push_str(&format!(",{x}"));
            }
            if let Some(fs) = self.forces.get(k) {
                for x in fs {
                    s.push_str(&format!(",{x}"));
                }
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
            s.push_str("note: T, V, D or a constraint depend on t explicitly; the balance above leaves out ∂(T + V)/∂t and the work of the constraint forces\n");
        }
        if let Some(c) = &self.constraints {
            s.push_str(&format!(
                "constraints: max |Φ| = {:.3e} (before each of {} projections onto Φ = 0: {:.3e}), max |Ψ| = {:.3e}\n",
                c.holonomic, c.projections, c.drift, c.nonholonomic
            ));
        }
        s
    }
}

/// The reduced equations of a constrained model (notes 2.2.8): the state is
/// [q, q̇_i], the dependent velocities follow from q̇ = T q̇_i + τ.
struct Constrained {
    /// Indices of q̇_i.
    ind: Vec<usize>,
    /// Indices of the holonomic dependent coordinates (Newton on Φ = 0).
    hdep: Vec<usize>,
    /// Names of the dependent velocities (for the singular-A_d error).
    dependent: Vec<String>,
    /// [T (row-major, f × f_i), τ] in q, t.
    velocity: Evaluator,
    /// The values of `velocity`, kept between evaluations.
    values: RefCell<Vec<f64>>,
    /// Φ.
    phi: Evaluator,
    /// Ψ.
    psi: Evaluator,
    /// λ, μ in q, q̇, q̈_i, t.
    forces: Evaluator,
}

/// The compiled model: q̈ and the energies at a state.
pub struct Simulator {
    f: usize,
    layout: Layout,
    /// M, h, Q, 2D; of a constrained model M_r, h_r, Q_r, Q, 2D.
    rhs: Evaluator,
    /// T, V.
    energy: Evaluator,
    constrained: Option<Constrained>,
    /// Every slot of [`Layout`].
    slots: RefCell<Vec<f64>>,
    out: RefCell<Vec<f64>>,
    solve: RefCell<Solve>,
    rheonomic: bool,
    /// The first state at which A_d was singular: (t, q).
    singular: RefCell<Option<(f64, Vec<f64>)>>,
}

fn flat(m: &[Vec<symbolica::atom::Atom>]) -> Vec<symbolica::atom::Atom> {
    m.iter().flatten().cloned().collect()
}

impl Simulator {
    /// Compiles M, h, Q, 2D, T, V of a derivation (its intermediates included), with the
    /// inputs given; of a constrained model the reduced equations M_r q̈_i + h_r = Q_r,
    /// q̇ = T q̇_i + τ, Φ, Ψ and the constraint forces.
    pub fn new(d: &Derivation, inputs: &[(String, Expr)]) -> Result<Simulator, CompileError> {
        let model = &d.model;
        let f = model.coordinates.len();
        // The intermediates in Expr form once, for every evaluator below.
        let intermediates: Vec<(String, Expr)> =
            d.intermediates.iter().map(|(n, a)| (n.clone(), cas::to_expr(a))).collect();
        let compile = |exprs: &[symbolica::atom::Atom]| Evaluator::build_on(model, &intermediates, exprs, Some(inputs));
        // 2D as q̇·∂D/∂q̇ (equal to 2D for a quadratic Rayleigh function).
        let qd: Vec<String> = model.coordinates.iter().map(|q| Model::velocity(q)).collect();
        let two_d = cas::sum(qd.iter().map(|v| cas::var(v) * cas::d(&d.energies.dissipation, v)).collect());
        let mut exprs = Vec::new();
        let constrained = match &d.constraints {
            None => {
                exprs.extend(flat(&d.eom.mass_matrix));
                exprs.extend(d.eom.h.iter().cloned());
                None
            }
            Some(r) => {
                exprs.extend(flat(&r.mass_matrix));
                exprs.extend(r.h.iter().cloned());
                exprs.extend(r.q.iter().cloned());
                let mut velocity = flat(&r.t);
                velocity.extend(r.tau.iter().cloned());
                let values = RefCell::new(vec![0.0; velocity.len()]);
                Some(Constrained {
                    values,
                    ind: r.independent_index.clone(),
                    hdep: r.holonomic_dependent.clone(),
                    dependent: r.dependent_index.iter().map(|&i| qd[i].clone()).collect(),
                    velocity: compile(&velocity)?,
                    phi: compile(&r.holonomic)?,
                    psi: compile(&r.nonholonomic)?,
                    forces: compile(&r.forces)?,
                })
            }
        };
        exprs.extend(d.eom.q.iter().cloned());
        exprs.push(two_d);
        let rhs = compile(&exprs)?;
        let energy = compile(&[d.energies.kinetic.clone(), d.energies.potential.clone()])?;
        let t = &model.time;
        let moving = d.constraints.as_ref().is_some_and(|r| r.tau.iter().any(|x| !x.is_zero()));
        let rheonomic = moving
            || [&d.energies.kinetic, &d.energies.potential, &d.energies.dissipation]
                .iter()
                .any(|e| cas::contains(e, t));
        let layout = rhs.layout.clone();
        let fv = constrained.as_ref().map_or(f, |c| c.ind.len());
        let slots = layout.defaults(model);
        Ok(Simulator {
            f,
            out: RefCell::new(vec![0.0; exprs.len()]),
            solve: RefCell::new(Solve { m: DMatrix::zeros(fv, fv), b: DVector::zeros(fv) }),
            layout,
            rhs,
            energy,
            constrained,
            slots: RefCell::new(slots),
            rheonomic,
            singular: RefCell::new(None),
        })
    }

    /// Every compiled program: the rhs, the energies and, of a constrained model,
    /// q̇ = T q̇_i + τ, Φ, Ψ and the constraint forces.
    pub fn programs(&self) -> Vec<&crate::evaluator::Program> {
        let mut p = vec![self.rhs.program(), self.energy.program()];
        if let Some(c) = &self.constrained {
            p.extend([c.velocity.program(), c.phi.program(), c.psi.program(), c.forces.program()]);
        }
        p
    }

    /// The instruction counts of the two programs (rhs, energies).
    pub fn sizes(&self) -> (usize, usize) {
        (self.rhs.program().len(), self.energy.program().len())
    }

    /// The number of velocities in the state: f, or f_i of a constrained model.
    fn velocities(&self) -> usize {
        self.constrained.as_ref().map_or(self.f, |c| c.ind.len())
    }

    /// Writes q (and t) into the slots.
    fn set_positions(&self, slots: &mut [f64], t: f64, q: &[f64]) {
        for (i, x) in q.iter().enumerate() {
            slots[self.layout.q(i)] = *x;
        }
        slots[self.layout.t()] = t;
    }

    /// The full q̇ of the state z = [q, q̇ or q̇_i, …] into the slots; `false` where the
    /// velocity transform is not finite (A_d singular).
    fn set_velocities(&self, slots: &mut [f64], z: &[f64]) -> bool {
        let f = self.f;
        let Some(c) = &self.constrained else {
            for i in 0..f {
                slots[self.layout.qd(i)] = z[f + i];
            }
            return true;
        };
        let fi = c.ind.len();
        let mut v = c.values.borrow_mut();
        c.velocity.eval(slots, &mut v);
        for r in 0..f {
            let x = v[f * fi + r] + (0..fi).map(|k| v[r * fi + k] * z[f + k]).sum::<f64>();
            slots[self.layout.qd(r)] = x;
        }
        v.iter().all(|x| x.is_finite())
    }

    /// ż for z = [q, q̇, W_Q, W_D]: [q̇, M⁻¹(Q − h), Q·q̇, 2D]; of a constrained model
    /// z = [q, q̇_i, W_Q, W_D] and ż = [T q̇_i + τ, M_r⁻¹(Q_r − h_r), Q·q̇, 2D]. NaN when M
    /// is singular.
    pub fn derivative(&self, t: f64, z: &[f64], dz: &mut [f64]) {
        let f = self.f;
        let fv = self.velocities();
        let mut slots = self.slots.borrow_mut();
        self.set_positions(&mut slots, t, &z[..f]);
        if !self.set_velocities(&mut slots, z) {
            let mut s = self.singular.borrow_mut();
            if s.is_none() {
                *s = Some((t, z[..f].to_vec()));
            }
            dz.fill(f64::NAN);
            return;
        }
        let mut out = self.out.borrow_mut();
        self.rhs.eval(&slots, &mut out);
        let h = &out[fv * fv..fv * fv + fv];
        let (qr, q) = match self.constrained {
            None => (&out[fv * fv + fv..fv * fv + 2 * fv], &out[fv * fv + fv..fv * fv + 2 * fv]),
            Some(_) => (&out[fv * fv + fv..fv * fv + 2 * fv], &out[fv * fv + 2 * fv..fv * fv + 2 * fv + f]),
        };
        let mut solve = self.solve.borrow_mut();
        let Solve { m, b } = &mut *solve;
        for (i, x) in b.iter_mut().enumerate() {
            *x = qr[i] - h[i];
        }
        solve_into(m, &out[..fv * fv], b);
        for i in 0..f {
            dz[i] = slots[self.layout.qd(i)];
        }
        dz[f..f + fv].copy_from_slice(b.as_slice());
        dz[f + fv] = (0..f).map(|i| q[i] * dz[i]).sum();
        dz[f + fv + 1] = out[out.len() - 1];
    }

    /// (T, V) at a state.
    pub fn energies(&self, t: f64, z: &[f64]) -> (f64, f64) {
        let f = self.f;
        let mut slots = self.slots.borrow_mut();
        self.set_positions(&mut slots, t, &z[..f]);
        self.set_velocities(&mut slots, z);
        let mut out = [0.0; 2];
        self.energy.eval(&slots, &mut out);
        (out[0], out[1])
    }

    /// Of a constrained model at z: the full [q, q̇], λ and μ, |Φ| and |Ψ| (max norms).
    fn outputs(&self, t: f64, z: &[f64]) -> (Vec<f64>, Vec<f64>, f64, f64) {
        let f = self.f;
        let mut dz = vec![0.0; z.len()];
        self.derivative(t, z, &mut dz);
        let c = self.constrained.as_ref().expect("a constrained model");
        let mut slots = self.slots.borrow_mut();
        self.set_positions(&mut slots, t, &z[..f]);
        self.set_velocities(&mut slots, z);
        for (k, &i) in c.ind.iter().enumerate() {
            slots[self.layout.qdd(i)] = dz[f + k];
        }
        let state: Vec<f64> = (0..f).map(|i| z[i]).chain((0..f).map(|i| slots[self.layout.qd(i)])).collect();
        let amax = |v: Vec<f64>| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        (state, c.forces.values(&slots), amax(c.phi.values(&slots)), amax(c.psi.values(&slots)))
    }

    /// Newton's method on Φ(q, t) = 0 in the holonomic dependent coordinates of z;
    /// returns max |Φ| before.
    fn project(&self, t: f64, z: &mut [f64]) -> Result<f64, Error> {
        let c = self.constrained.as_ref().expect("a constrained model");
        let n = c.hdep.len();
        if n == 0 {
            return Ok(0.0);
        }
        let wrt: Vec<usize> = c.hdep.iter().map(|&i| self.layout.q(i)).collect();
        let mut before = None;
        for _ in 0..30 {
            let (phi, jac) = {
                let mut slots = self.slots.borrow_mut();
                self.set_positions(&mut slots, t, &z[..self.f]);
                c.phi.jacobian(&slots, &wrt)
            };
            let r = phi.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let first = *before.get_or_insert(r);
            let scale = 1.0 + c.hdep.iter().map(|&i| z[i].abs()).fold(0.0, f64::max);
            if r <= 1e-14 * scale {
                return Ok(first);
            }
            let step = DMatrix::from_row_slice(n, n, &jac).lu().solve(&-DVector::from_column_slice(&phi));
            match step.filter(|d| d.iter().all(|x| x.is_finite())) {
                Some(d) => {
                    for (k, &i) in c.hdep.iter().enumerate() {
                        z[i] += d[k];
                    }
                    if d.amax() <= 1e-15 * scale {
                        return Ok(first);
                    }
                }
                None => return Err(self.singular_error(t, &z[..self.f])),
            }
        }
        let phi = {
            let mut slots = self.slots.borrow_mut();
            self.set_positions(&mut slots, t, &z[..self.f]);
            c.phi.values(&slots)
        };
        let r = phi.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if r <= 1e-9 {
            Ok(before.unwrap_or(r))
        } else {
            Err(Error::Projection { t, residual: r })
        }
    }

    fn show(&self, q: &[f64]) -> String {
        self.layout.names[self.layout.q(0)..self.layout.q(0) + self.f]
            .iter()
            .zip(q)
            .map(|(n, x)| format!("{n} = {x:.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn singular_error(&self, t: f64, q: &[f64]) -> Error {
        let c = self.constrained.as_ref().expect("a constrained model");
        Error::Singular { t, state: self.show(q), dependent: list(&c.dependent) }
    }
}

/// The buffers of M q̈ = Q − h, kept between evaluations so that an evaluation
/// allocates nothing.
struct Solve {
    /// M, then its Cholesky factor.
    m: DMatrix<f64>,
    /// Q − h, then q̈.
    b: DVector<f64>,
}

/// Solves M x = b in place for M given row-major in `values`: by Cholesky, else by LU
/// (NaN where M is singular), the same arithmetic as `DMatrix::cholesky` and
/// `Cholesky::solve`; `m` holds the factor after, its storage reused.
fn solve_into(m: &mut DMatrix<f64>, values: &[f64], b: &mut DVector<f64>) {
    let n = b.len();
    let fill = |m: &mut DMatrix<f64>| {
        for r in 0..n {
            for c in 0..n {
                m[(r, c)] = values[r * n + c];
            }
        }
    };
    fill(m);
    match std::mem::replace(m, DMatrix::zeros(0, 0)).cholesky() {
        Some(c) => {
            c.solve_mut(b);
            *m = c.unpack_dirty();
        }
        None => {
            *m = DMatrix::zeros(n, n);
            match DMatrix::from_row_slice(n, n, values).lu().solve(b) {
                Some(x) => b.copy_from(&x),
                None => b.fill(f64::NAN),
            }
        }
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

/// Dormand–Prince 5(4) over `span` from `y` with the tolerances of `o`, dense output at
/// `o.dt_out`, steps at most `h_max`, the initial step chosen by the integrator.
fn dopri5<'a>(
    ode: Ode<'a>,
    span: (f64, f64),
    y: Vec<f64>,
    o: &Options,
    h_max: f64,
    output: OutputType,
) -> ode_solvers::Dopri5<f64, ode_solvers::DVector<f64>, Ode<'a>> {
    let y = ode_solvers::DVector::from_vec(y);
    let (rtol, atol) = (o.rtol, o.atol);
    ode_solvers::Dopri5::from_param(
        ode,
        span.0,
        span.1,
        o.dt_out,
        y,
        rtol,
        atol,
        0.9,
        0.04,
        0.2,
        10.0,
        h_max,
        0.0,
        u32::MAX,
        u32::MAX,
        output,
    )
}

/// Integrates from t = 0 to `t_end`; `progress` hears the time reached after each step.
///
/// A constrained model is integrated in [q, q̇_i] from one output time to the next;
/// at each output time the holonomic dependent coordinates are projected onto Φ = 0
/// by Newton's method. `o.initial` must then lie on the constraints
/// ([`consistent_initial`]).
pub fn run(d: &Derivation, o: &Options, progress: &mut dyn FnMut(f64)) -> Result<Trajectory, Error> {
    let mut sim = Simulator::new(d, &o.inputs)?;
    // Dormand–Prince takes 6 evaluations a step, at least a step per output interval
    // of a constrained model: where that many evaluations pay for the translation to
    // native code, the rhs is translated before the first (else after JIT_AFTER).
    let intervals = o.t_end / o.dt_out;
    if 6.0 * intervals >= crate::evaluator::JIT_AFTER as f64 {
        sim.rhs.prefer_native();
        if let Some(c) = &mut sim.constrained {
            // q̇ = T q̇_i + τ is evaluated with every rhs.
            c.velocity.prefer_native();
        }
    }
    // The energies (and of a constrained model Φ, Ψ and the forces) are evaluated at
    // each output time: where these are JIT_AFTER or more, translating them before the
    // first saves JIT_AFTER interpreted evaluations.
    if intervals + 1.0 >= crate::evaluator::JIT_AFTER as f64 {
        sim.energy.prefer_native();
        if let Some(c) = &mut sim.constrained {
            for e in [&mut c.phi, &mut c.psi, &mut c.forces] {
                e.prefer_native();
            }
        }
    }
    let f = sim.f;
    if o.initial.len() != 2 * f {
        let message = format!("{} values for {} coordinates and velocities", o.initial.len(), 2 * f);
        return Err(argument("--initial".into(), message, Some("give [q, q̇] (parse_initial reads them)".into())));
    }
    let fv = sim.velocities();
    let mut y0: Vec<f64> = o.initial[..f].to_vec();
    match &sim.constrained {
        None => y0.extend_from_slice(&o.initial[f..2 * f]),
        Some(c) => y0.extend(c.ind.iter().map(|&i| o.initial[f + i])),
    }
    y0.extend([0.0, 0.0]);
    let mut dz = vec![0.0; fv + f + 2];
    sim.derivative(0.0, &y0, &mut dz);
    if let Some((t, q)) = sim.singular.borrow_mut().take() {
        return Err(sim.singular_error(t, &q));
    }
    if dz.iter().any(|x| !x.is_finite()) {
        return Err(Error::InitialState);
    }
    let mut traj = Trajectory {
        coordinates: d.model.coordinates.clone(),
        t: Vec::new(),
        states: Vec::new(),
        kinetic: Vec::new(),
        potential: Vec::new(),
        work: Vec::new(),
        dissipated: Vec::new(),
        rheonomic: sim.rheonomic,
        steps: (0, 0, 0),
        force_names: Vec::new(),
        forces: Vec::new(),
        constraints: None,
        instructions: sim.sizes(),
        native: None,
    };
    let push = |traj: &mut Trajectory, t: f64, z: &[f64]| -> Result<(), Error> {
        if z.iter().any(|x| !x.is_finite()) {
            return Err(Error::NotFinite(t));
        }
        let (kin, pot) = sim.energies(t, z);
        traj.t.push(t);
        traj.kinetic.push(kin);
        traj.potential.push(pot);
        traj.work.push(z[f + fv]);
        traj.dissipated.push(z[f + fv + 1]);
        if sim.constrained.is_some() {
            let (state, forces, phi, psi) = sim.outputs(t, z);
            let c = traj.constraints.get_or_insert_with(ConstraintReport::default);
            c.holonomic = c.holonomic.max(phi);
            c.nonholonomic = c.nonholonomic.max(psi);
            traj.states.push(state);
            traj.forces.push(forces);
        } else {
            traj.states.push(z[..2 * f].to_vec());
        }
        Ok(())
    };
    let Some(r) = &d.constraints else {
        let ode = Ode { sim: &sim, progress: RefCell::new(progress) };
        // Integrate half an output step further, so that floating-point drift of the
        // dense output times never drops the last one.
        let mut solver = dopri5(ode, (0.0, o.t_end + 0.5 * o.dt_out), y0, o, o.t_end, OutputType::Dense);
        let stats = solver.integrate().map_err(|e| Error::Integration(e.to_string()))?;
        traj.steps = (stats.accepted_steps, stats.rejected_steps, stats.num_eval);
        let (_, ys) = solver.results().get();
        for (k, y) in ys.iter().enumerate() {
            let t = k as f64 * o.dt_out;
            if t > o.t_end * (1.0 + 1e-12) + 1e-300 {
                break;
            }
            push(&mut traj, t, y.as_slice())?;
        }
        traj.native = sim.rhs.program().native_time();
        return Ok(traj);
    };
    let nh = r.holonomic.len();
    traj.force_names =
        (1..=nh).map(|i| format!("lambda_{i}")).chain((1..=r.nonholonomic.len()).map(|i| format!("mu_{i}"))).collect();
    push(&mut traj, 0.0, &y0)?;
    let mut report = ConstraintReport::default();
    let mut y = y0;
    let intervals = (o.t_end / o.dt_out * (1.0 + 1e-12)).floor() as usize;
    for k in 1..=intervals {
        let (t0, t1) = ((k - 1) as f64 * o.dt_out, k as f64 * o.dt_out);
        let ode = Ode { sim: &sim, progress: RefCell::new(&mut *progress) };
        let mut solver = dopri5(ode, (t0, t1), y.clone(), o, o.dt_out, OutputType::Sparse);
        let result = solver.integrate();
        if let Some((t, q)) = sim.singular.borrow_mut().take() {
            // A trial stage past the singular position may carry NaN already: then the
            // last state reached before it is the one to show.
            if q.iter().all(|x| x.is_finite()) {
                return Err(sim.singular_error(t, &q));
            }
            return Err(sim.singular_error(t0, &y[..f]));
        }
        let stats = result.map_err(|e| Error::Integration(e.to_string()))?;
        traj.steps.0 += stats.accepted_steps;
        traj.steps.1 += stats.rejected_steps;
        traj.steps.2 += stats.num_eval;
        y = solver.results().get().1.last().expect("the end of the interval").as_slice().to_vec();
        if y.iter().any(|x| !x.is_finite()) {
            return Err(Error::NotFinite(t1));
        }
        let drift = sim.project(t1, &mut y)?;
        report.drift = report.drift.max(drift);
        report.projections += 1;
        push(&mut traj, t1, &y)?;
    }
    let c = traj.constraints.get_or_insert_with(ConstraintReport::default);
    c.drift = report.drift;
    c.projections = report.projections;
    traj.native = sim.rhs.program().native_time();
    Ok(traj)
}

/// The initial state of a constrained model from `--initial` ([`parse_initial_given`]):
/// the holonomic dependent coordinates solved from Φ(q, 0) = 0 by Newton's method, a
/// given value as the start (else the linearization reference at t = 0, else 0; the
/// start picks the branch of a linkage), the dependent velocities from q̇ = T q̇_i + τ.
/// Returns the state and a note for each coordinate the solution moved. A given
/// dependent velocity that the constraints do not allow is an error naming the
/// constraint, and so is a start from which no position on Φ = 0 is reached.
pub fn consistent_initial(d: &Derivation, z: &[f64], given: &[bool]) -> Result<(Vec<f64>, Vec<String>), Error> {
    let Some(r) = &d.constraints else { return Ok((z.to_vec(), Vec::new())) };
    let model = &d.model;
    let f = model.dof();
    let sim = Simulator::new(d, &[])?;
    let c = sim.constrained.as_ref().expect("a constrained model");
    let mut z = z.to_vec();
    let reference = model.linearize.as_ref().map(|l| {
        let env = crate::eval::Env::defaults(model);
        l.point.iter().map(|e| env.num(&cas::to_atom(e))).collect::<Vec<f64>>()
    });
    for &i in &c.hdep {
        if !given[i] {
            z[i] = reference.as_ref().map_or(0.0, |p| if p[i].is_finite() { p[i] } else { 0.0 });
        }
    }
    let before = z.clone();
    let paths: Vec<String> = (0..r.holonomic.len())
        .map(|i| format!("constraints.holonomic[{i}]"))
        .chain((0..r.nonholonomic.len()).map(|i| format!("constraints.nonholonomic[{i}]")))
        .collect();
    let phi_at = |z: &[f64]| {
        let mut slots = sim.slots.borrow_mut();
        sim.set_positions(&mut slots, 0.0, &z[..f]);
        c.phi.values(&slots)
    };
    let violated = |values: Vec<f64>, offset: usize| -> Vec<String> {
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_nan() || v.abs() > 1e-9)
            .map(|(k, v)| format!("`{}` = {v:.6e}", paths[offset + k]))
            .collect()
    };
    let at_given = phi_at(&before);
    let mut w = z.clone();
    w.truncate(f);
    w.extend(c.ind.iter().map(|&i| z[f + i]));
    w.extend([0.0, 0.0]);
    sim.project(0.0, &mut w).map_err(|_| {
        argument(
            "--initial".into(),
            format!(
                "no position on the constraints near the given values: {}",
                violated(at_given.clone(), 0).join(", ")
            ),
            Some("give the dependent coordinates (as a start) nearer to a position on the constraints".into()),
        )
    })?;
    let names = &model.coordinates;
    let mut notes = Vec::new();
    for &i in &c.hdep {
        if (w[i] - before[i]).abs() > 1e-9 * (1.0 + before[i].abs()) {
            let start = if given[i] { "given" } else { "start" };
            notes.push(format!("{} = {:.9} (solved from the constraints; {start} {})", names[i], w[i], before[i]));
        }
    }
    z[..f].copy_from_slice(&w[..f]);
    // The dependent velocities.
    let full = {
        let mut slots = sim.slots.borrow_mut();
        sim.set_positions(&mut slots, 0.0, &w[..f]);
        if !sim.set_velocities(&mut slots, &w) {
            return Err(sim.singular_error(0.0, &w[..f]));
        }
        (0..f).map(|i| slots[sim.layout.qd(i)]).collect::<Vec<f64>>()
    };
    // Given dependent velocities must satisfy the velocity constraints with the rest:
    // Φ_q q̇ + Φ_t = 0 and Ψ = 0, each row checked and named.
    let mut qd: Vec<f64> = full.clone();
    for i in 0..f {
        if given[f + i] {
            qd[i] = z[f + i];
        }
    }
    if (0..f).any(|i| given[f + i] && !c.ind.contains(&i) && (qd[i] - full[i]).abs() > 1e-9 * (1.0 + full[i].abs())) {
        let mut slots = sim.slots.borrow_mut();
        sim.set_positions(&mut slots, 0.0, &w[..f]);
        for (i, v) in qd.iter().enumerate() {
            slots[sim.layout.qd(i)] = *v;
        }
        let mut wrt: Vec<usize> = (0..f).map(|i| sim.layout.q(i)).collect();
        wrt.push(sim.layout.t());
        let (_, jac) = c.phi.jacobian(&slots, &wrt);
        let mut rates: Vec<f64> = (0..r.holonomic.len())
            .map(|k| (0..f).map(|i| jac[k * (f + 1) + i] * qd[i]).sum::<f64>() + jac[k * (f + 1) + f])
            .collect();
        rates.extend(c.psi.values(&slots));
        let i = (0..f)
            .find(|&i| given[f + i] && !c.ind.contains(&i) && (qd[i] - full[i]).abs() > 1e-9 * (1.0 + full[i].abs()));
        let name = Model::velocity(&names[i.expect("a violating velocity")]);
        let rows: Vec<String> = rates
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_nan() || v.abs() > 1e-9)
            .map(|(k, v)| {
                let what = if k < r.holonomic.len() { "the rate of " } else { "" };
                format!("{what}`{}` = {v:.6e}", paths[k])
            })
            .collect();
        return Err(argument(
            format!("--initial.{name}"),
            format!(
                "`{name}` = {} violates {}; with the other values the constraints give {name} = {:.9}",
                z[f + i.unwrap()],
                rows.join(", "),
                full[i.unwrap()]
            ),
            Some(format!("leave `{name}` out to have it computed from q̇ = T q̇_i + τ")),
        ));
    }
    z[f..2 * f].copy_from_slice(&full);
    Ok((z, notes))
}

fn list(names: &[String]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// Parses `--initial`: a JSON object of coordinates and velocities (`phi_dot`) with
/// numbers; the others start at 0. Returns [q, q̇].
pub fn parse_initial(model: &Model, text: Option<&str>) -> Result<Vec<f64>, Error> {
    parse_initial_given(model, text).map(|(z, _)| z)
}

/// [`parse_initial`], with which entries of [q, q̇] were given.
pub fn parse_initial_given(model: &Model, text: Option<&str>) -> Result<(Vec<f64>, Vec<bool>), Error> {
    let f = model.coordinates.len();
    let mut z = vec![0.0; 2 * f];
    let mut given = vec![false; 2 * f];
    let Some(text) = text else { return Ok((z, given)) };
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
            Some(x) => {
                z[i] = x;
                given[i] = true;
            }
            None => {
                return Err(argument(
                    format!("--initial.{k}"),
                    format!("`{val}` is not a finite number"),
                    Some("write a number (or an expression of the parameters as a string)".into()),
                ))
            }
        }
    }
    Ok((z, given))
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

#[cfg(test)]
mod tests {
    use super::solve_into;
    use nalgebra::{DMatrix, DVector};

    /// What `derivative` solved before the buffers: a new matrix from the row-major
    /// values, Cholesky, else LU, else NaN.
    fn reference(values: &[f64], b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let m = || DMatrix::from_row_slice(n, n, values);
        let b = DVector::from_column_slice(b);
        let x = match m().cholesky() {
            Some(c) => c.solve(&b),
            None => m().lu().solve(&b).unwrap_or_else(|| DVector::from_element(n, f64::NAN)),
        };
        x.as_slice().to_vec()
    }

    /// One buffer through an SPD, a non-symmetric, an indefinite, a singular and again
    /// an SPD matrix: bit for bit the reference each time, the residual small.
    #[test]
    fn solve_into_equals_the_allocating_solve() {
        let spd = [4.0, 1.0, 0.5, 1.0, 3.0, 0.25, 0.5, 0.25, 2.0];
        let nonsymmetric = [1.0, 2.0, 0.0, -3.0, 1.0, 5.0, 0.5, 0.0, 1.0];
        let indefinite = [1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        let singular = [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0];
        // Cholesky reads the lower triangle only: an upper one unlike it shows a
        // transposed copy.
        let lower = [4.0, 9.0, 9.0, 1.0, 3.0, 9.0, 0.5, 0.25, 2.0];
        let rhs = [1.0, -2.0, 0.7];
        let mut m = DMatrix::zeros(3, 3);
        for values in [&spd, &nonsymmetric, &indefinite, &singular, &lower, &spd] {
            let mut b = DVector::from_column_slice(&rhs);
            solve_into(&mut m, values, &mut b);
            let want = reference(values, &rhs);
            assert_eq!(
                b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
            if values == &lower {
                continue;
            }
            if values != &singular {
                let a = DMatrix::from_row_slice(3, 3, values);
                assert!((a * &b - DVector::from_column_slice(&rhs)).amax() < 1e-12, "{values:?}");
            } else {
                assert!(b.iter().all(|x| x.is_nan()));
            }
        }
    }
}
