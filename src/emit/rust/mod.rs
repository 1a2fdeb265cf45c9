//! Rust emitter: one self-contained module per model, whose only dependency is
//! nalgebra, with M(q, t), h and Q of M q̈ + h = Q (notes 3.148), the state-space
//! right-hand side ż = f(z, u, t) (notes 3.167), T, V, D, the body kinematics and,
//! when the model is linearized, M, C, G, K, N, F and A, B (notes 3.166, 3.170–3.172).
//!
//! The file skeleton is the minijinja template `templates/rust/module.rs.j2`
//! (embedded, so the binary is self-contained); the expressions are printed by
//! [`rust`]. The generated code follows these rules:
//!
//! - **Time first.** Every model function takes `t: f64` first, also for scleronomic
//!   models (the argument is then `_t`), so that the signatures do not change with the
//!   model. Only `linear` drops it when the linear model is time-invariant.
//! - **Identifiers.** Each symbol of the model (the time, q, q̇, u, parameters) gets one
//!   identifier, used for its local variable and, for parameters, its `Params` field.
//!   It is [`rust_ident`] of the name, made unique deterministically: names that are
//!   identifiers already (`m`) keep them, in model order (time, coordinates,
//!   velocities, inputs, parameters); the others get theirs in the same order, with
//!   `_2`, `_3`, … appended on a collision (`M` next to `m` becomes `m_2`). The
//!   argument names `t`, `q`, `qd`, `u`, `p` and the result local `out` are never
//!   given to a symbol. A time symbol whose identifier is `t` is the argument itself.
//! - **Bindings.** A function binds exactly the symbols it reads (`let phi1 = q[0];`,
//!   `let m1 = p.m1;`), and an argument it does not read is named `_q`, so the code is
//!   free of unused-variable warnings.
//! - **Shared subexpressions** of a function's outputs are computed once ([`cse`]) as
//!   temporaries `x0`, `x1`, … in dependency order (another prefix, `w`, `s`, `tmp`,
//!   is taken when a model identifier looks like `x0`).
//! - **Layout.** The output is a fixed point of rustfmt's default configuration
//!   (`max_width = 100`): every statement fits on one line, which is kept short by
//!   moving parts of long expressions into further temporaries (prefixes of long sums
//!   and products, so the order of floating-point operations is unchanged), and the
//!   few multi-line constructs (signatures, arrays, struct literals) are laid out by
//!   rustfmt's rules.

mod constraints;
mod cse;
pub mod expr;
mod functions;
mod layout;
mod lines;
mod names;
#[cfg(test)]
mod tests;
mod text;
pub mod trig;

use std::collections::{BTreeSet, HashMap};

use serde::Serialize;

use crate::emit::ir::{Doc, ExprMatrix};
use crate::emit::rust::expr::{rust, rust_ident};
use crate::emit::rust::trig::expand_angle_sums;
use crate::expr::Expr;

pub use cse::{cse, Shared};
use functions::*;
use layout::*;
use lines::*;
use names::*;
use text::*;

/// The module skeleton.
const TEMPLATE: &str = include_str!("../../../templates/rust/module.rs.j2");

/// rustfmt's default `max_width`, which no generated line exceeds.
const MAX_WIDTH: usize = 100;
/// rustfmt's default `chain_width`: a longer chain of two or more method calls is
/// broken into lines.
const CHAIN_WIDTH: usize = 60;
/// rustfmt's default `fn_call_width`, which also applies to tuples.
const CALL_WIDTH: usize = 60;
/// rustfmt's default `array_width`.
const ARRAY_WIDTH: usize = 60;
/// rustfmt's default `struct_lit_width`.
const STRUCT_LIT_WIDTH: usize = 18;
/// rustfmt's `short_array_element_width_threshold`: arrays of items this short are
/// filled line by line instead of one item per line.
const SHORT_ITEM_WIDTH: usize = 10;
/// Indentation of a function body.
const INDENT: &str = "    ";
/// Identifiers in scope in every generated function body, which no symbol may take.
const RESERVED: &[&str] = &["t", "q", "qd", "u", "p", "out"];
/// Prefixes of temporaries, in order of preference.
const TEMP_PREFIXES: &[&str] = &["x", "w", "s", "tmp"];
/// Digits of a temporary's number assumed when measuring lines.
const TEMP_DIGITS: usize = 5;
/// Marks an internal temporary symbol (`\u{1}7`), which no model name contains.
const TEMP_MARK: char = '\u{1}';

/// The Rust module for `doc`; `version` goes into the `@generated` header.
///
/// # Panics
///
/// If an expression of `doc` mentions a symbol that is not the time, a coordinate,
/// a velocity, an input or a parameter (the derivation produces none).
pub fn module(doc: &Doc, version: &str) -> String {
    let names = Names::new(doc);
    let context = Context::new(doc, &names, version);
    let mut env = minijinja::Environment::new();
    env.set_trim_blocks(true);
    env.set_lstrip_blocks(true);
    env.set_keep_trailing_newline(true);
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::None);
    env.set_undefined_behavior(minijinja::UndefinedBehavior::Strict);
    env.add_template("module.rs.j2", TEMPLATE).expect("the embedded template parses");
    let template = env.get_template("module.rs.j2").expect("the template was added");
    template.render(&context).expect("the template renders with the context it was written for")
}

/// Everything the template reads.
#[derive(Serialize)]
struct Context {
    version: String,
    name: String,
    name_literal: String,
    description: Vec<String>,
    nq: usize,
    nu: usize,
    np: usize,
    nbodies: usize,
    coordinates: String,
    inputs: String,
    parameters: String,
    bodies: String,
    params: Vec<ParamCtx>,
    /// Every default is `0.0`: `Params` derives `Default` (clippy's
    /// `derivable_impls` rejects the manual impl).
    derive_default: bool,
    default_attr: Option<String>,
    default_value: String,
    to_array: String,
    from_array_sig: String,
    from_array: String,
    mass_matrix: Function,
    h: Function,
    generalized_forces: Function,
    rhs_terms: Function,
    energy: Function,
    dissipation: Function,
    positions: Function,
    jacobians: Function,
    linear: Option<LinearCtx>,
    constraints: Option<constraints::ConstraintsCtx>,
    frames: Vec<FrameCtx>,
    limits: Option<LimitsCtx>,
}

/// A frame of interest's functions.
#[derive(Serialize)]
struct FrameCtx {
    name: String,
    pose: Function,
    jacobian: Function,
    bias: Function,
}

/// The limits as constant arrays, one entry per coordinate.
#[derive(Serialize)]
struct LimitsCtx {
    allow: Option<String>,
    lower: String,
    upper: String,
    velocity: String,
    effort: String,
}

/// The limits' arrays: each coordinate's bound at the parameters' defaults, infinite
/// where the model gives none.
fn limits(doc: &Doc) -> Option<LimitsCtx> {
    if doc.limits.is_empty() {
        return None;
    }
    let column = |key: &str, absent: f64| -> Vec<String> {
        doc.coordinates
            .iter()
            .map(|q| {
                let l = doc.limits.iter().find(|l| &l.coordinate == q);
                let b = l.and_then(|l| l.bounds.iter().find(|(k, _, _)| k == key));
                float(b.map_or(absent, |(_, _, v)| *v))
            })
            .collect()
    };
    let [lower, upper, velocity, effort] = [
        ("lower", f64::NEG_INFINITY),
        ("upper", f64::INFINITY),
        ("velocity", f64::INFINITY),
        ("effort", f64::INFINITY),
    ]
    .map(|(k, absent)| column(k, absent));
    let allow = lower
        .iter()
        .chain(&upper)
        .chain(&velocity)
        .chain(&effort)
        .any(|v| approximates_constant(v))
        .then(|| "#[allow(clippy::approx_constant)]".to_string());
    let arr = |name: &str, items: &[String]| array(&format!("pub const {name}: [f64; NQ] = "), items, ";", 0);
    Some(LimitsCtx {
        allow,
        lower: arr("LOWER_LIMITS", &lower),
        upper: arr("UPPER_LIMITS", &upper),
        velocity: arr("VELOCITY_LIMITS", &velocity),
        effort: arr("EFFORT_LIMITS", &effort),
    })
}

/// A `Params` field.
#[derive(Serialize)]
struct ParamCtx {
    name: String,
    ident: String,
    default: String,
}

/// The linear model's pieces.
#[derive(Serialize)]
struct LinearCtx {
    time_variant: bool,
    nf: String,
    /// For a constrained model: the number of positions q_s and their names.
    ns: usize,
    positions: String,
    warnings: Vec<String>,
    reference: Function,
    reference_inputs: Function,
    coefficients: Function,
}

/// A generated function: its signature line(s), ending in `{`, and its body.
#[derive(Serialize)]
struct Function {
    signature: String,
    body: String,
}

impl Context {
    fn new(doc: &Doc, names: &Names, version: &str) -> Context {
        let nq = doc.coordinates.len();
        let quoted = |xs: &[String]| xs.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>();
        let param_names: Vec<String> = doc.parameters.iter().map(|(n, _)| n.clone()).collect();
        let body_names: Vec<String> = doc.bodies.iter().map(|b| b.name.clone()).collect();
        let params: Vec<ParamCtx> = doc
            .parameters
            .iter()
            .zip(&names.params)
            .map(|((name, value), ident)| ParamCtx { name: name.clone(), ident: ident.clone(), default: float(*value) })
            .collect();
        let defaults: Vec<(String, String)> = params.iter().map(|p| (p.ident.clone(), p.default.clone())).collect();
        let from: Vec<(String, String)> =
            names.params.iter().enumerate().map(|(i, f)| (f.clone(), format!("v[{i}]"))).collect();
        let fields: Vec<String> = names.params.iter().map(|f| format!("self.{f}")).collect();
        let f = Functions { names };
        Context {
            version: version.to_string(),
            name: doc.name.clone(),
            name_literal: format!("{:?}", doc.name),
            description: doc_lines(&doc.description),
            nq,
            nu: doc.inputs.len(),
            np: doc.parameters.len(),
            nbodies: doc.bodies.len(),
            coordinates: array("pub const COORDINATES: [&str; NQ] = ", &quoted(&doc.coordinates), ";", 0),
            inputs: array("pub const INPUTS: [&str; NU] = ", &quoted(&doc.inputs), ";", 0),
            parameters: array("pub const PARAMETERS: [&str; NP] = ", &quoted(&param_names), ";", 0),
            bodies: array("pub const BODIES: [&str; NBODIES] = ", &quoted(&body_names), ";", 0),
            derive_default: doc.parameters.iter().all(|(_, v)| v.to_bits() == 0),
            default_attr: doc
                .parameters
                .iter()
                .any(|(_, v)| approximates_constant(&float(*v)))
                .then(|| "#[allow(clippy::approx_constant)]".to_string()),
            default_value: struct_literal("Self", &defaults, 8),
            params,
            to_array: array("", &fields, "", 8),
            from_array_sig: format!(
                "pub fn from_array({}: [f64; NP]) -> Self {{",
                if doc.parameters.is_empty() { "_v" } else { "v" }
            ),
            from_array: struct_literal("Self", &from, 8),
            mass_matrix: f.mass_matrix(&doc.mass_matrix),
            h: f.vector("h", &[T, Q, Qd, P], &doc.h),
            generalized_forces: f.vector("generalized_forces", &[T, Q, Qd, U, P], &doc.generalized_forces),
            rhs_terms: f.rhs_terms(doc),
            energy: f.energy(&doc.kinetic, &doc.potential),
            dissipation: f.scalar("dissipation", &[T, Q, Qd, P], &doc.dissipation),
            positions: f.positions(doc),
            jacobians: f.jacobians(doc),
            linear: doc.linear.as_ref().map(|l| LinearCtx {
                time_variant: l.time_variant,
                nf: match (doc.inputs.is_empty(), &l.constrained) {
                    (false, _) => "NU",
                    (true, None) => "NQ",
                    (true, Some(_)) => "NI",
                }
                .to_string(),
                ns: l.constrained.as_ref().map_or(0, |c| c.positions.len()),
                positions: l.constrained.as_ref().map_or(String::new(), |c| {
                    array("pub const POSITIONS: [&str; NS] = ", &quoted(&c.positions), ";", 0)
                }),
                warnings: l
                    .warnings
                    .iter()
                    .flat_map(|w| std::iter::once(String::new()).chain(doc_lines(&format!("Warning: {w}"))))
                    .collect(),
                reference: f.vector("reference", &[T, P], &l.reference),
                reference_inputs: f.vector_of("NU", "reference_inputs", &[T, P], &l.reference_inputs),
                coefficients: f.coefficients(l),
            }),
            constraints: doc.constraints.as_ref().map(|c| f.constraints(c)),
            frames: doc.frames_of_interest.iter().map(|fr| f.frame_of_interest(fr)).collect(),
            limits: limits(doc),
        }
    }
}
