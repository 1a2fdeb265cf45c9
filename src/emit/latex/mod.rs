//! LaTeX emitter: the derivation written out as a piece of lecture notes, in the
//! notes' notation.
//!
//! The output is either a fragment for `\input` (it needs only `amsmath`) or, with
//! [`LatexOptions::standalone`], a complete `article` document. Its sections:
//!
//! - the generalized coordinates `q`, the inputs `u` and a table of the parameters
//!   with their default values;
//! - `E_kin`, `E_pot` and Rayleigh's dissipation function `D` (notes 3.142, 3.145);
//! - the equations of motion `M(q) q̈ + h(q, q̇, t) = Q` (notes 3.148) with `M`, `h`,
//!   `Q`, and then each scalar equation written out;
//! - the linearized equations `M Δq̈ + (C + G) Δq̇ + (K + N) Δq = F Δu` (notes 3.155,
//!   3.156), the state space matrices `A`, `B` (notes 3.170–3.172) and the measurement
//!   equation (3.173);
//! - the poles, natural frequencies `f = |λ| / 2π` and damping ratios `D` (notes 4.72,
//!   4.73), the undamped natural frequencies and the modal matrix `Φ` (notes 5.22,
//!   5.27), where the derivation has numbers;
//! - with [`LatexOptions::kinematics`], per body `r_S`, `J_rq`, `∂r/∂t`, `K_rq`, `v_S`
//!   (notes 2.10–2.17), `A_IK` and the angular velocities (notes 2.40, 2.54, 2.71).
//!
//! The skeletons are minijinja templates (`templates/latex/`); every formula is
//! printed here, by [`crate::emit::latex::expr`]. Long sums are broken over lines
//! (`\\ &\quad + ...`) by an estimate of their printed width, and a matrix too wide
//! for a line is given entry by entry. The output is deterministic and has no
//! trailing whitespace.

use minijinja::{AutoEscape, Environment, UndefinedBehavior};
use serde::Serialize;

use crate::emit::ir::{BodyDoc, ConstraintsDoc, Doc, ExprMatrix, LinearDoc, NumericDoc};
use crate::expr::Expr;

pub mod expr;
mod layout;
mod printer;
mod sections;
#[cfg(test)]
mod tests;
mod text;

use layout::*;
use printer::*;
use text::*;

const FRAGMENT: &str = include_str!("../../../templates/latex/fragment.tex.j2");
const STANDALONE: &str = include_str!("../../../templates/latex/standalone.tex.j2");

/// The width of a display line, in units of about half an em (a letter is 1): the
/// text block of a 10pt `article`, less room for the equation number.
const WIDTH: f64 = 56.0;

/// A term wider than this is broken inside its widest parenthesised sum.
const LONG: f64 = 40.0;

/// How far a short `= ..` may overrun a line's budget.
const SLACK: f64 = 8.0;

/// The widest matrix `amsmath`'s `bmatrix` takes without raising `MaxMatrixCols`.
const MAX_COLS: usize = 10;

/// What to emit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LatexOptions {
    /// A complete document (`article`, `amsmath`) instead of a fragment for `\input`.
    pub standalone: bool,
    /// Also the kinematics of every body (`r_S`, `J_rq`, `K_rq`, ...): long.
    pub kinematics: bool,
}

/// The derivation `doc` as LaTeX; see the module documentation.
pub fn latex(doc: &Doc, opts: &LatexOptions) -> String {
    let page = Page::new(doc, opts, &Printer::new(doc));
    let mut env = Environment::new();
    env.set_auto_escape_callback(|_| AutoEscape::None);
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    env.set_trim_blocks(true);
    env.set_lstrip_blocks(true);
    env.add_template("fragment.tex.j2", FRAGMENT).expect("the fragment template parses");
    env.add_template("standalone.tex.j2", STANDALONE).expect("the standalone template parses");
    let name = if opts.standalone { "standalone.tex.j2" } else { "fragment.tex.j2" };
    let out = env.get_template(name).and_then(|t| t.render(&page)).expect("the LaTeX templates render");
    tidy(&out)
}

/// The template context.
#[derive(Serialize)]
struct Page {
    standalone: bool,
    /// The model name as an identifier (comments and labels).
    model: String,
    /// The model name as text.
    name: String,
    description: String,
    dof: usize,
    coordinates: String,
    time: String,
    inputs: Option<String>,
    parameters: Vec<[String; 3]>,
    energies: String,
    /// The definitions of the named intermediates, if the derivation has them.
    intermediates: Option<String>,
    eom: String,
    scalar: String,
    constraints: Option<Constraints>,
    linear: Option<Linear>,
    numeric: Option<Numeric>,
    kinematics: Option<Kinematics>,
    /// Per frame of interest: its name (text) and its definitions.
    frames: Vec<[String; 2]>,
    /// Per coordinate with limits: the coordinate, lower, upper, velocity, effort.
    limits: Vec<[String; 5]>,
}

/// The constraints section: Φ, Ψ (each `None` if there are none), the dependent and
/// independent velocities, T and τ, and M_r, h_r, Q_r.
#[derive(Serialize)]
struct Constraints {
    holonomic: Option<String>,
    nonholonomic: Option<String>,
    dependent: String,
    independent: String,
    transform: String,
    reduced: String,
}

#[derive(Serialize)]
struct Linear {
    reference: String,
    /// u_r, where some reference input is not zero.
    reference_inputs: Option<String>,
    time_variant: bool,
    equation: String,
    matrices: String,
    state: String,
    /// The positions q_s and velocities q̇_i of a constrained model.
    independent: Option<String>,
    /// Whether the model has nonholonomic constraints (a kinematic row in the equation).
    nonholonomic: bool,
    state_space: Option<String>,
    outputs: Option<String>,
    warnings: Vec<String>,
}

#[derive(Serialize)]
struct Numeric {
    stable: bool,
    poles: Vec<String>,
    pairs: Vec<[String; 2]>,
    frequencies: Vec<String>,
    statically_unstable: bool,
    shapes: Option<String>,
}

#[derive(Serialize)]
struct Kinematics {
    qd_quadratic: String,
    bodies: Vec<[String; 2]>,
}

impl Page {
    fn new(doc: &Doc, opts: &LatexOptions, p: &Printer) -> Page {
        let f = doc.coordinates.len();
        let inputs = (!doc.inputs.is_empty()).then(|| format!("\\mathbf{{u}} = {}", p.row_vector(&doc.inputs)));
        Page {
            standalone: opts.standalone,
            model: label_safe(&doc.name),
            name: text(&doc.name),
            description: text(&doc.description),
            dof: f,
            coordinates: format!("\\mathbf{{q}} = {}", p.row_vector(&doc.coordinates)),
            time: p.sym(&doc.time),
            inputs,
            parameters: doc.parameters.iter().map(|(n, v)| [p.sym(n), text(n), decimal(*v)]).collect(),
            energies: p.energies(doc),
            intermediates: p.intermediates(doc),
            eom: p.eom(doc),
            scalar: align(&p.scalar_equations(doc), true),
            constraints: doc.constraints.as_ref().map(|c| p.constraints(doc, c)),
            linear: doc.linear.as_ref().map(|l| p.linear(doc, l)),
            numeric: doc.numeric.as_ref().map(numeric),
            kinematics: opts.kinematics.then(|| p.kinematics(doc)),
            frames: doc.frames_of_interest.iter().map(|f| [text(&f.name), p.frame_of_interest(f)]).collect(),
            limits: p.limits(doc),
        }
    }
}

/// One equation of an `align`: `lhs &= pieces`, or with an empty `lhs` the pieces
/// from the alignment point on. The pieces are the terms of a sum (`a`, `- b`, `+ c`)
/// or anything else that a line may break before.
struct Eq {
    lhs: String,
    pieces: Vec<String>,
    label: Option<String>,
}

impl Eq {
    fn new(lhs: impl Into<String>, pieces: Vec<String>) -> Eq {
        Eq { lhs: lhs.into(), pieces, label: None }
    }
}

/// A matrix (or a column vector) to define: `lhs = [..]`, or entry by entry.
struct Def<'m> {
    lhs: String,
    /// The entry's name without indices: `M` gives `M_{12}`.
    entry: String,
    m: &'m ExprMatrix,
    symmetric: bool,
}

impl<'m> Def<'m> {
    fn new(lhs: impl Into<String>, entry: impl Into<String>, m: &'m ExprMatrix) -> Def<'m> {
        Def { lhs: lhs.into(), entry: entry.into(), m, symmetric: false }
    }
}

/// The poles (conjugate pairs as `a ± b i`), pole pairs, natural frequencies and modes.
fn numeric(n: &NumericDoc) -> Numeric {
    let mut poles = Vec::new();
    for &(re, im) in &n.poles {
        let re_part = match significant(re) {
            z if z == "0" => String::new(),
            r => format!("{r} "),
        };
        if im > 0.0 {
            poles.push(format!("{re_part}\\pm {}\\,\\mathrm{{i}}", significant(im)));
        } else if im == 0.0 {
            poles.push(significant(re));
        } else if !n.poles.iter().any(|&(r, i)| i > 0.0 && close(r, re) && close(i, -im)) {
            poles.push(format!("{re_part}- {}\\,\\mathrm{{i}}", significant(-im)));
        }
    }
    let shapes = (!n.mode_shapes.is_empty()).then(|| {
        let rows: Vec<String> =
            n.mode_shapes.iter().map(|r| r.iter().map(|x| significant(*x)).collect::<Vec<_>>().join(" & ")).collect();
        format!("\\boldsymbol{{\\Phi}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}", rows.join(" \\\\ "))
    });
    Numeric {
        stable: n.stable,
        poles,
        pairs: n.pairs.iter().map(|&(f, d)| [significant(f), significant(d)]).collect(),
        frequencies: n.mode_frequencies_hz.iter().map(|&f| significant(f)).collect(),
        statically_unstable: n.mode_frequencies_hz.iter().any(|&f| f < 0.0),
        shapes,
    }
}
