//! The derivation as plain data for the emitters: every expression an [`Expr`] in
//! its presentation form, every number an `f64`. The Rust and LaTeX emitters work on
//! this alone, so they need no computer algebra.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};
use symbolica::atom::Atom;

use crate::expr::Expr;
use crate::kinematics::Matrix;
use crate::simplify::present;
use crate::Derivation;

/// A matrix of expressions, rows.
pub type ExprMatrix = Vec<Vec<Expr>>;

/// Everything an emitter needs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Doc {
    /// Model name (an identifier).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The time symbol.
    pub time: String,
    /// q.
    pub coordinates: Vec<String>,
    /// q̇ names (`q_dot`).
    pub velocities: Vec<String>,
    /// q̈ names (`q_ddot`).
    pub accelerations: Vec<String>,
    /// Parameters with defaults, in model order.
    pub parameters: Vec<(String, f64)>,
    /// Inputs u.
    pub inputs: Vec<String>,
    /// The model's LaTeX spellings of names.
    pub latex_names: Vec<(String, String)>,
    /// Named intermediates in order (empty in the expanded form): the expressions
    /// below may use these names, each defined by model symbols and earlier names.
    #[serde(default)]
    pub intermediates: Vec<(String, Expr)>,
    /// Bodies in model order.
    pub bodies: Vec<BodyDoc>,
    /// T.
    pub kinetic: Expr,
    /// V.
    pub potential: Expr,
    /// D.
    pub dissipation: Expr,
    /// M(q).
    pub mass_matrix: ExprMatrix,
    /// h(q, q̇, t).
    pub h: Vec<Expr>,
    /// Q(q, q̇, t, u).
    pub generalized_forces: Vec<Expr>,
    /// The linear model, if any.
    pub linear: Option<LinearDoc>,
    /// Its numeric analysis, if any.
    pub numeric: Option<NumericDoc>,
    /// The constrained equations, for a model with `constraints`.
    #[serde(default)]
    pub constraints: Option<ConstraintsDoc>,
    /// q̇_Q, the velocity products of the K matrices.
    #[serde(default)]
    pub qdot_quadratic: Vec<Expr>,
    /// The frames of interest, in model order.
    #[serde(default)]
    pub frames_of_interest: Vec<FrameOfInterestDoc>,
    /// The limits of coordinates, in model order.
    #[serde(default)]
    pub limits: Vec<LimitDoc>,
}

/// A frame of interest's kinematics ([`crate::kinematics::FrameOfInterestKinematics`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrameOfInterestDoc {
    /// Name.
    pub name: String,
    /// r_P.
    pub position: Vec<Expr>,
    /// A_IK.
    pub rotation: ExprMatrix,
    /// [J_P; J_R], 6×f, inertial components.
    pub jacobian: ExprMatrix,
    /// The same in the frame's components.
    pub jacobian_body: ExprMatrix,
    /// [a_P; ω̇] at q̈ = 0, inertial components.
    pub bias: Vec<Expr>,
    /// The same in the frame's components.
    pub bias_body: Vec<Expr>,
}

/// The limits of one coordinate, as written, with their values at the defaults.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LimitDoc {
    /// The coordinate.
    pub coordinate: String,
    /// lower, upper, velocity, effort: each the expression and its value.
    pub bounds: Vec<(String, Expr, f64)>,
}

/// The constrained equations (notes 2.2.8; [`crate::constraints`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConstraintsDoc {
    /// Φ(q, t).
    pub holonomic: Vec<Expr>,
    /// Φ_q, NH × f.
    pub holonomic_jacobian: ExprMatrix,
    /// Coordinate indices of the dependent holonomic coordinates.
    pub holonomic_dependent: Vec<usize>,
    /// A = [Φ_q; Ψ_q̇], NC × f.
    pub jacobian: ExprMatrix,
    /// Coordinate indices of the dependent velocities, one per constraint.
    pub dependent: Vec<usize>,
    /// Coordinate indices of the independent velocities.
    pub independent: Vec<usize>,
    /// T, f × f_i.
    pub t: ExprMatrix,
    /// τ.
    pub tau: Vec<Expr>,
    /// Ṫ q̇_i + τ̇.
    pub bias: Vec<Expr>,
    /// M_r.
    pub mass_matrix: ExprMatrix,
    /// h_r.
    pub h: Vec<Expr>,
    /// Q_r.
    pub generalized_forces: Vec<Expr>,
    /// The nonholonomic constraints ψ.
    #[serde(default)]
    pub nonholonomic: Vec<Expr>,
    /// The constraint forces: λ of the holonomic, then μ of the nonholonomic ones.
    #[serde(default)]
    pub forces: Vec<Expr>,
}

/// A body's kinematics.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BodyDoc {
    /// Name.
    pub name: String,
    /// r_S.
    pub position: Vec<Expr>,
    /// J_rq, 3×f.
    pub jacobian: ExprMatrix,
    /// ∂r/∂t.
    pub jacobian_t: Vec<Expr>,
    /// K_rq, 3×f(f+1)/2.
    pub k_matrix: ExprMatrix,
    /// v_S.
    pub velocity: Vec<Expr>,
    /// A_IK, if the body has a frame.
    pub rotation: Option<ExprMatrix>,
    /// I ω, if the body has a frame.
    pub angular_velocity: Option<Vec<Expr>>,
    /// K ω, if the body has a frame.
    pub angular_velocity_body: Option<Vec<Expr>>,
    /// The acceleration of the centre of mass.
    #[serde(default)]
    pub acceleration: Vec<Expr>,
    /// J_R = ∂ω/∂q̇ (inertial components).
    #[serde(default)]
    pub rotation_jacobian: Option<ExprMatrix>,
    /// J_R in body components.
    #[serde(default)]
    pub rotation_jacobian_body: Option<ExprMatrix>,
    /// The angular acceleration (inertial components).
    #[serde(default)]
    pub angular_acceleration: Option<Vec<Expr>>,
}

/// The linear model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LinearDoc {
    /// q_r(t).
    pub reference: Vec<Expr>,
    /// u_r(t), one per input.
    pub reference_inputs: Vec<Expr>,
    /// Whether the matrices depend on t.
    pub time_variant: bool,
    /// M q̈_r + h − Q at the reference.
    pub residual: Vec<Expr>,
    /// M, C, G, K, N, F.
    pub m: ExprMatrix,
    /// C.
    pub c: ExprMatrix,
    /// G.
    pub g: ExprMatrix,
    /// K.
    pub k: ExprMatrix,
    /// N.
    pub n: ExprMatrix,
    /// F (f×m, or f×f identity without inputs).
    pub f: ExprMatrix,
    /// A, where symbolic.
    pub a: Option<ExprMatrix>,
    /// B, where symbolic.
    pub b: Option<ExprMatrix>,
    /// Output names, in order.
    pub outputs: Vec<String>,
    /// C_meas.
    pub c_meas: ExprMatrix,
    /// D_meas.
    pub d_meas: ExprMatrix,
    /// Warnings.
    pub warnings: Vec<String>,
    /// The independent coordinates and velocities of a constrained model, and the
    /// kinematic rows of its state equations.
    #[serde(default)]
    pub constrained: Option<ConstrainedLinearDoc>,
}

/// [`crate::linearize::ConstrainedLinear`] as expressions.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConstrainedLinearDoc {
    /// q_s, the positions of the linear model.
    pub positions: Vec<String>,
    /// q̇_i, its velocities.
    pub velocities: Vec<String>,
    /// W = ∂q/∂q_s (f × f_s).
    pub tangent: ExprMatrix,
    /// T_s (f_s × f_i).
    pub velocity_map: ExprMatrix,
    /// E (f_s × f_s).
    pub position_rates: ExprMatrix,
}

/// Numbers of the linear model (defaults, t = 0).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NumericDoc {
    /// Eigenvalues of A as (re, im).
    pub poles: Vec<(f64, f64)>,
    /// No pole with positive real part.
    pub stable: bool,
    /// Per pole pair: (frequency in Hz, damping ratio).
    pub pairs: Vec<(f64, f64)>,
    /// Undamped natural frequencies in Hz.
    pub mode_frequencies_hz: Vec<f64>,
    /// Mass-normalised mode shapes, rows = coordinates, columns = modes.
    pub mode_shapes: Vec<Vec<f64>>,
}

thread_local! {
    /// Whether the derivation being converted is on intermediates: its expressions are
    /// sums over named quantities, which the presentation form (collecting terms by
    /// velocity products and factoring their coefficients) would only slow down.
    static PLAIN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// The presented form of each atom met in the conversion under way: the same
    /// expression recurs (M is symmetric, a chain's bodies share Jacobian columns, the
    /// linear model repeats entries), and presenting is a pure function of the atom.
    static MEMO: std::cell::RefCell<HashMap<Atom, Expr>> = std::cell::RefCell::new(HashMap::new());
}

fn one(a: &Atom) -> Expr {
    if PLAIN.with(|p| p.get()) {
        return crate::cas::to_expr(a);
    }
    if let Some(e) = MEMO.with(|m| m.borrow().get(a).cloned()) {
        return e;
    }
    let e = present(a);
    MEMO.with(|m| m.borrow_mut().insert(a.clone(), e.clone()));
    e
}

fn v(xs: &[Atom]) -> Vec<Expr> {
    xs.iter().map(one).collect()
}

fn m(xs: &Matrix) -> ExprMatrix {
    xs.iter().map(|r| v(r)).collect()
}

fn m3(xs: &[[Atom; 3]; 3]) -> ExprMatrix {
    xs.iter().map(|r| v(r)).collect()
}

/// Which emitter a [`Doc`] is built for. Presenting an expression (collecting its
/// terms by velocity products, factoring the coefficients) is the costly part of the
/// conversion, so a document for one emitter presents only the fields that emitter
/// reads and leaves the others empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reader {
    /// Every field: the JSON document, the LaTeX emitter, inspection.
    All,
    /// [`crate::emit::rust::module`]: the bodies' positions and Jacobians J_rq (not
    /// their velocities, K_rq, rotations, angular velocities or accelerations), the
    /// linear model's coefficients and references (not its residual, the symbolic A
    /// and B, C_meas or D_meas), the constrained equations without ψ and the
    /// constraint forces, and no q̇_Q. Its Rust module equals that of the full [`doc`].
    Rust,
}

/// The plain-data form of a derivation.
pub fn doc(d: &Derivation) -> Doc {
    doc_for(d, Reader::All)
}

/// The plain-data form of a derivation, with only the fields `reader` reads (the
/// others empty: `[]`, `None`).
pub fn doc_for(d: &Derivation, reader: Reader) -> Doc {
    PLAIN.with(|p| p.set(!d.intermediates.is_empty()));
    let out = doc_of(d, reader == Reader::All);
    PLAIN.with(|p| p.set(false));
    MEMO.with(|m| m.borrow_mut().clear());
    out
}

/// [`v`] where `keep`, else empty.
fn v_if(keep: bool, xs: &[Atom]) -> Vec<Expr> {
    if keep {
        v(xs)
    } else {
        Vec::new()
    }
}

/// [`m`] where `keep`, else empty.
fn m_if(keep: bool, xs: &Matrix) -> ExprMatrix {
    if keep {
        m(xs)
    } else {
        Vec::new()
    }
}

fn doc_of(d: &Derivation, all: bool) -> Doc {
    let model = &d.model;
    let s = &d.kinematics.symbols;
    let bodies = d
        .kinematics
        .bodies
        .iter()
        .map(|b| BodyDoc {
            name: b.name.clone(),
            position: v(&b.point.position),
            jacobian: m(&b.point.jacobian),
            jacobian_t: v_if(all, &b.point.jacobian_t),
            k_matrix: m_if(all, &b.point.k_matrix),
            velocity: v_if(all, &b.point.velocity),
            rotation: b.rotation.as_ref().filter(|_| all).map(|r| m3(&r.a_ik)),
            angular_velocity: b.rotation.as_ref().filter(|_| all).map(|r| v(&r.omega)),
            angular_velocity_body: b.rotation.as_ref().filter(|_| all).map(|r| v(&r.omega_body)),
            acceleration: v_if(all, &b.point.acceleration),
            rotation_jacobian: b.rotation.as_ref().filter(|_| all).map(|r| m(&r.jacobian)),
            rotation_jacobian_body: b.rotation.as_ref().filter(|_| all).map(|r| m(&r.jacobian_body)),
            angular_acceleration: b.rotation.as_ref().filter(|_| all).map(|r| v(&r.angular_acceleration)),
        })
        .collect();
    let linear = d.linearized.as_ref().map(|l| LinearDoc {
        reference: v(&l.reference),
        reference_inputs: v(&l.reference_inputs),
        time_variant: l.time_variant,
        residual: v_if(all, &l.residual),
        m: m(&l.m),
        c: m(&l.c),
        g: m(&l.g),
        k: m(&l.k),
        n: m(&l.n),
        f: m(&l.f),
        a: l.a.as_ref().filter(|_| all).map(m),
        b: l.b.as_ref().filter(|_| all).map(m),
        outputs: model.outputs.iter().map(|(n, _)| n.clone()).collect(),
        c_meas: m_if(all, &l.c_meas),
        d_meas: m_if(all, &l.d_meas),
        warnings: l.warnings.clone(),
        constrained: l.constrained.as_ref().map(|cl| ConstrainedLinearDoc {
            positions: cl.positions.clone(),
            velocities: cl.velocities.clone(),
            tangent: m(&cl.tangent),
            velocity_map: m(&cl.velocity_map),
            position_rates: m(&cl.position_rates),
        }),
    });
    let numeric = d.numeric.as_ref().map(|n| NumericDoc {
        poles: n.poles.iter().map(|p| (p.re, p.im)).collect(),
        stable: n.stable,
        pairs: n.pairs.iter().map(|p| (p.frequency_hz, p.damping_ratio)).collect(),
        mode_frequencies_hz: n.modes.as_ref().map(|md| md.frequencies_hz.clone()).unwrap_or_default(),
        mode_shapes: n
            .modes
            .as_ref()
            .map(|md| {
                (0..md.shapes.nrows()).map(|i| (0..md.shapes.ncols()).map(|j| md.shapes[(i, j)]).collect()).collect()
            })
            .unwrap_or_default(),
    });
    Doc {
        name: model.name.clone(),
        description: model.description.clone(),
        time: model.time.clone(),
        coordinates: s.q.clone(),
        velocities: s.qd.clone(),
        accelerations: s.qdd.clone(),
        parameters: model.parameters.clone(),
        inputs: model.inputs.clone(),
        latex_names: model.latex.clone(),
        intermediates: d.intermediates.iter().map(|(n, a)| (n.clone(), crate::cas::to_expr(a))).collect(),
        bodies,
        kinetic: one(&d.energies.kinetic),
        potential: one(&d.energies.potential),
        dissipation: one(&d.energies.dissipation),
        mass_matrix: m(&d.eom.mass_matrix),
        h: v(&d.eom.h),
        generalized_forces: v(&d.eom.q),
        linear,
        numeric,
        constraints: d.constraints.as_ref().map(|c| ConstraintsDoc {
            holonomic: v(&c.holonomic),
            holonomic_jacobian: m(&c.holonomic_jacobian),
            holonomic_dependent: c.holonomic_dependent.clone(),
            jacobian: m(&c.jacobian),
            dependent: c.dependent_index.clone(),
            independent: c.independent_index.clone(),
            t: m(&c.t),
            tau: v(&c.tau),
            bias: v(&c.bias),
            mass_matrix: m(&c.mass_matrix),
            h: v(&c.h),
            generalized_forces: v(&c.q),
            nonholonomic: v_if(all, &c.nonholonomic),
            forces: v_if(all, &c.forces),
        }),
        qdot_quadratic: v_if(all, &d.kinematics.qdot_quadratic),
        frames_of_interest: d
            .kinematics
            .frames_of_interest
            .iter()
            .map(|f| FrameOfInterestDoc {
                name: f.name.clone(),
                position: v(&f.position),
                rotation: m3(&f.rotation),
                jacobian: m(&f.jacobian),
                jacobian_body: m(&f.jacobian_body),
                bias: v(&f.bias),
                bias_body: v(&f.bias_body),
            })
            .collect(),
        limits: limits(model),
    }
}

/// The model's limits with their values at the parameters' defaults.
fn limits(model: &crate::Model) -> Vec<LimitDoc> {
    let value = |e: &Expr| {
        let env = |s: &str| {
            if s == model.time {
                Some(0.0)
            } else {
                model.parameters.iter().find(|(n, _)| n == s).map(|(_, x)| *x)
            }
        };
        e.eval(&env).unwrap_or(f64::NAN)
    };
    model
        .limits
        .iter()
        .map(|l| LimitDoc {
            coordinate: model.coordinates[l.coordinate].clone(),
            bounds: [("lower", &l.lower), ("upper", &l.upper), ("velocity", &l.velocity), ("effort", &l.effort)]
                .into_iter()
                .filter_map(|(k, e)| e.as_ref().map(|e| (k.to_string(), e.clone(), value(e))))
                .collect(),
        })
        .collect()
}
