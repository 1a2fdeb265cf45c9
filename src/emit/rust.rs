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

use std::collections::{BTreeSet, HashMap};

use serde::Serialize;

use crate::emit::ir::{Doc, ExprMatrix};
use crate::emit::rust_expr::{rust, rust_ident};
use crate::emit::rust_trig::expand_angle_sums;
use crate::expr::Expr;

/// The module skeleton.
const TEMPLATE: &str = include_str!("../../templates/rust/module.rs.j2");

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
/// One-argument functions that [`rust`] prints as `f64` methods (keep in sync).
const METHODS: &[&str] =
    &["sin", "cos", "tan", "exp", "log", "ln", "sqrt", "abs", "sinh", "cosh", "tanh", "asin", "acos", "atan"];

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

// ---------------------------------------------------------------------------
// Template context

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
                nf: if doc.inputs.is_empty() { "NQ" } else { "NU" }.to_string(),
                warnings: l
                    .warnings
                    .iter()
                    .flat_map(|w| std::iter::once(String::new()).chain(doc_lines(&format!("Warning: {w}"))))
                    .collect(),
                reference: f.vector("reference", &[T, P], &l.reference),
                reference_inputs: f.vector_of("NU", "reference_inputs", &[T, P], &l.reference_inputs),
                coefficients: f.coefficients(l),
            }),
        }
    }
}

/// The lines of a doc comment (each to follow `///`, with a leading space unless
/// empty): the paragraphs of `text`, words filled to [`MAX_WIDTH`] columns.
fn doc_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for para in text.trim().lines().filter(|l| !l.trim().is_empty()) {
        let mut line = String::new();
        for word in para.split_whitespace() {
            if !line.is_empty() && "///".len() + line.len() + 1 + word.len() > MAX_WIDTH {
                out.push(std::mem::take(&mut line));
            }
            line.push(' ');
            line.push_str(word);
        }
        out.push(line);
    }
    out
}

/// The `std::f64::consts` values, which clippy's `approx_constant` knows.
const CONSTANTS: &[(f64, &str)] = {
    use std::f64::consts::*;
    &[
        (PI, "PI"),
        (TAU, "TAU"),
        (E, "E"),
        (FRAC_PI_2, "FRAC_PI_2"),
        (FRAC_PI_3, "FRAC_PI_3"),
        (FRAC_PI_4, "FRAC_PI_4"),
        (FRAC_PI_6, "FRAC_PI_6"),
        (FRAC_PI_8, "FRAC_PI_8"),
        (FRAC_1_PI, "FRAC_1_PI"),
        (FRAC_2_PI, "FRAC_2_PI"),
        (FRAC_2_SQRT_PI, "FRAC_2_SQRT_PI"),
        (SQRT_2, "SQRT_2"),
        (FRAC_1_SQRT_2, "FRAC_1_SQRT_2"),
        (LN_2, "LN_2"),
        (LN_10, "LN_10"),
        (LOG2_E, "LOG2_E"),
        (LOG10_E, "LOG10_E"),
        (LOG2_10, "LOG2_10"),
        (LOG10_2, "LOG10_2"),
    ]
};

/// An `f64` literal that round-trips (`{:?}`, the shortest such form), or the
/// `std::f64::consts` value it is exactly.
fn float(v: f64) -> String {
    if let Some((_, name)) = CONSTANTS.iter().find(|(c, _)| *c == v.abs()) {
        let sign = if v < 0.0 { "-" } else { "" };
        return format!("{sign}std::f64::consts::{name}");
    }
    match v {
        _ if v.is_nan() => "f64::NAN".into(),
        f64::INFINITY => "f64::INFINITY".into(),
        f64::NEG_INFINITY => "f64::NEG_INFINITY".into(),
        _ => format!("{v:?}"),
    }
}

/// Whether clippy's `approx_constant` lint (deny by default) may take the literal
/// `lit` for a mistyped `std::f64::consts` value: it has four characters or more and,
/// but for its last digit (which may be rounded), starts one of theirs. A model's
/// default is data, so the generated `default()` then allows the lint.
fn approximates_constant(lit: &str) -> bool {
    let digits = lit.trim_start_matches('-');
    if digits.len() < 4 || !digits.bytes().all(|b| b.is_ascii_digit() || b == b'.') {
        return false;
    }
    let stem = &digits[..digits.len() - 1];
    CONSTANTS.iter().any(|(c, _)| format!("{c:?}").starts_with(stem))
}

// ---------------------------------------------------------------------------
// Layout of multi-line constructs, by rustfmt's default rules

/// `head` + an array literal of `items` + `tail`, at `indent` columns: on one line if
/// it fits (and the literal is at most `array_width`), else filled line by line if all
/// items are short, else one item per line.
fn array(head: &str, items: &[String], tail: &str, indent: usize) -> String {
    let one = format!("[{}]", items.join(", "));
    if one.len() <= ARRAY_WIDTH && indent + head.len() + one.len() + tail.len() <= MAX_WIDTH {
        return format!("{head}{one}{tail}");
    }
    let inner = " ".repeat(indent + 4);
    let mut out = format!("{head}[\n");
    if items.iter().all(|i| i.len() <= SHORT_ITEM_WIDTH) {
        let mut line = String::new();
        for item in items {
            if !line.is_empty() && inner.len() + line.len() + 1 + item.len() + 1 > MAX_WIDTH {
                out.push_str(&format!("{inner}{line}\n"));
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(item);
            line.push(',');
        }
        out.push_str(&format!("{inner}{line}\n"));
    } else {
        for item in items {
            out.push_str(&format!("{inner}{item},\n"));
        }
    }
    out.push_str(&format!("{}]{tail}", " ".repeat(indent)));
    out
}

/// A struct literal `name { field: value, … }` at `indent` columns: on one line while
/// its fields fit in `struct_lit_width`, else one field per line.
fn struct_literal(name: &str, fields: &[(String, String)], indent: usize) -> String {
    let body: Vec<String> = fields.iter().map(|(f, v)| format!("{f}: {v}")).collect();
    let one = body.join(", ");
    if fields.is_empty() {
        return format!("{name} {{}}");
    }
    if one.len() <= STRUCT_LIT_WIDTH && indent + name.len() + one.len() + 4 <= MAX_WIDTH {
        return format!("{name} {{ {one} }}");
    }
    let inner = " ".repeat(indent + 4);
    let lines: String = body.iter().map(|b| format!("{inner}{b},\n")).collect();
    format!("{name} {{\n{lines}{}}}", " ".repeat(indent))
}

/// A function signature up to its `{`: on one line if it fits, else one parameter per
/// line.
fn signature(head: &str, params: &[String], ret: &str) -> String {
    let one = format!("{head}({}) -> {ret} {{", params.join(", "));
    if one.len() <= MAX_WIDTH {
        return one;
    }
    let lines: String = params.iter().map(|p| format!("    {p},\n")).collect();
    format!("{head}(\n{lines}) -> {ret} {{")
}

// ---------------------------------------------------------------------------
// Symbols

/// Where a symbol's value comes from in a generated function; the order is the
/// order of the bindings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Source {
    Time,
    Q(usize),
    Qd(usize),
    U(usize),
    P(usize),
}

/// A generated function's arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Arg {
    T,
    Q,
    Qd,
    U,
    P,
}
use Arg::{Qd, P, Q, T, U};

impl Arg {
    /// The argument's name and type.
    fn decl(self) -> (&'static str, &'static str) {
        match self {
            T => ("t", "f64"),
            Q => ("q", "&SVector<f64, NQ>"),
            Qd => ("qd", "&SVector<f64, NQ>"),
            U => ("u", "&SVector<f64, NU>"),
            P => ("p", "&Params"),
        }
    }
}

impl Source {
    /// The argument the value is read from.
    fn arg(self) -> Arg {
        match self {
            Source::Time => T,
            Source::Q(_) => Q,
            Source::Qd(_) => Qd,
            Source::U(_) => U,
            Source::P(_) => P,
        }
    }
}

/// The identifiers of a model's symbols.
struct Names {
    /// Each symbol's source and identifier.
    symbols: HashMap<String, (Source, String)>,
    /// Each source's identifier.
    idents: HashMap<Source, String>,
    /// The parameters' identifiers (the `Params` fields), in model order.
    params: Vec<String>,
    /// The temporaries' prefix.
    temp: String,
}

impl Names {
    fn new(doc: &Doc) -> Names {
        let mut all: Vec<(&str, Source)> = vec![(doc.time.as_str(), Source::Time)];
        all.extend(doc.coordinates.iter().enumerate().map(|(i, n)| (n.as_str(), Source::Q(i))));
        all.extend(doc.velocities.iter().enumerate().map(|(i, n)| (n.as_str(), Source::Qd(i))));
        all.extend(doc.inputs.iter().enumerate().map(|(i, n)| (n.as_str(), Source::U(i))));
        all.extend(doc.parameters.iter().enumerate().map(|(i, (n, _))| (n.as_str(), Source::P(i))));
        let idents = identifiers(&all.iter().map(|(n, _)| *n).collect::<Vec<_>>());
        let mut symbols = HashMap::new();
        for ((name, source), ident) in all.iter().zip(&idents) {
            symbols.entry(name.to_string()).or_insert((*source, ident.clone()));
        }
        let params = all.iter().zip(&idents).filter(|((_, s), _)| matches!(s, Source::P(_)));
        Names {
            idents: all.iter().zip(&idents).map(|((_, s), i)| (*s, i.clone())).collect(),
            params: params.map(|(_, i)| i.clone()).collect(),
            temp: temp_prefix(&idents),
            symbols,
        }
    }

    /// The identifier of `source`'s local variable.
    fn ident(&self, source: Source) -> &str {
        &self.idents[&source]
    }

    /// The expression that reads `source` from the function's arguments.
    fn value(&self, source: Source) -> String {
        match source {
            Source::Time => "t".into(),
            Source::Q(i) => format!("q[{i}]"),
            Source::Qd(i) => format!("qd[{i}]"),
            Source::U(i) => format!("u[{i}]"),
            Source::P(i) => format!("p.{}", self.params[i]),
        }
    }

    /// `e` with every symbol replaced by its identifier; `used` collects their sources.
    fn localise(&self, e: &Expr, used: &mut BTreeSet<Source>) -> Expr {
        match e {
            Expr::Num(..) => e.clone(),
            Expr::Sym(s) => {
                let (source, ident) = self.symbols.get(s).unwrap_or_else(|| {
                    panic!("`{s}` is not the time, a coordinate, a velocity, an input or a parameter")
                });
                used.insert(*source);
                Expr::Sym(ident.clone())
            }
            Expr::Add(xs) => Expr::Add(xs.iter().map(|x| self.localise(x, used)).collect()),
            Expr::Mul(xs) => Expr::Mul(xs.iter().map(|x| self.localise(x, used)).collect()),
            Expr::Pow(b, x) => Expr::Pow(Box::new(self.localise(b, used)), Box::new(self.localise(x, used))),
            Expr::Fun(f, xs) => Expr::Fun(f.clone(), xs.iter().map(|x| self.localise(x, used)).collect()),
        }
    }
}

/// Distinct identifiers for `names` (the time first), none of them [`RESERVED`]
/// except the time's own `t`; see the module documentation for the rule.
fn identifiers(names: &[&str]) -> Vec<String> {
    let mut taken: BTreeSet<String> = RESERVED.iter().map(|s| s.to_string()).collect();
    let mut out: Vec<Option<String>> = vec![None; names.len()];
    if names.first().is_some_and(|t| rust_ident(t) == "t") {
        out[0] = Some("t".into());
    }
    for (slot, name) in out.iter_mut().zip(names) {
        if slot.is_none() && rust_ident(name) == *name && taken.insert(name.to_string()) {
            *slot = Some(name.to_string());
        }
    }
    for (slot, name) in out.iter_mut().zip(names) {
        if slot.is_none() {
            let base = rust_ident(name);
            let stem = base.trim_end_matches('_').to_string();
            let ident = std::iter::once(base)
                .chain((2..).map(|k| format!("{stem}_{k}")))
                .find(|c| !taken.contains(c))
                .expect("an unbounded sequence has a free name");
            taken.insert(ident.clone());
            *slot = Some(ident);
        }
    }
    out.into_iter().map(|s| s.expect("every slot is filled")).collect()
}

/// The first prefix `x` in [`TEMP_PREFIXES`] (then `tmp_`, `tmp__`, …, which
/// [`rust_ident`] never produces) such that no identifier is `x` followed by digits.
fn temp_prefix(idents: &[String]) -> String {
    let clash = |prefix: &str| {
        idents.iter().any(|i| {
            i.strip_prefix(prefix).is_some_and(|rest| !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit()))
        })
    };
    TEMP_PREFIXES
        .iter()
        .map(|p| p.to_string())
        .chain((1..).map(|k| format!("tmp{}", "_".repeat(k))))
        .find(|p| !clash(p))
        .expect("an unbounded sequence has a free prefix")
}

// ---------------------------------------------------------------------------
// Functions

/// Builds the symbolic functions of one module.
struct Functions<'a> {
    names: &'a Names,
}

/// How a function returns its outputs.
enum Sink {
    /// `let mut out = init;`, then `out{place} = value;` for the non-zero outputs, then
    /// `out` (or just `init` when all are zero).
    Fill { init: String, places: Vec<String> },
    /// The outputs themselves: one is the result, several a tuple.
    Tail,
}

impl Functions<'_> {
    /// `M(q, t)`.
    fn mass_matrix(&self, m: &ExprMatrix) -> Function {
        let (places, exprs) = matrix_places("", m);
        let init = "SMatrix::<f64, NQ, NQ>::zeros()".to_string();
        self.function("pub fn mass_matrix", &[T, Q, P], "SMatrix<f64, NQ, NQ>", Sink::Fill { init, places }, exprs)
    }

    /// `(M, Q − h)` for `rhs` in one body, so that M and h share their
    /// subexpressions, with sines and cosines of angle sums expanded
    /// ([`super::rust_trig`]).
    fn rhs_terms(&self, doc: &Doc) -> Function {
        let (mut places, mut exprs) = matrix_places(".0", &doc.mass_matrix);
        for (i, (q, h)) in doc.generalized_forces.iter().zip(&doc.h).enumerate() {
            places.push(format!(".1[{i}]"));
            exprs.push(match (q.is_zero(), h.is_zero()) {
                (_, true) => q.clone(),
                (true, false) => h.negated(),
                (false, false) => {
                    let mut ts = match q {
                        Expr::Add(ts) => ts.clone(),
                        q => vec![q.clone()],
                    };
                    match h.negated() {
                        Expr::Add(hs) => ts.extend(hs),
                        h => ts.push(h),
                    }
                    Expr::Add(ts)
                }
            });
        }
        let exprs = exprs.iter().map(expand_angle_sums).collect();
        let init = "(SMatrix::<f64, NQ, NQ>::zeros(), SVector::<f64, NQ>::zeros())".to_string();
        let ret = "(SMatrix<f64, NQ, NQ>, SVector<f64, NQ>)";
        self.function("fn rhs_terms", &[T, Q, Qd, U, P], ret, Sink::Fill { init, places }, exprs)
    }

    /// A function returning `SVector<f64, NQ>`.
    fn vector(&self, name: &str, args: &[Arg], v: &[Expr]) -> Function {
        self.vector_of("NQ", name, args, v)
    }

    /// A function returning `SVector<f64, {len}>`.
    fn vector_of(&self, len: &str, name: &str, args: &[Arg], v: &[Expr]) -> Function {
        let places = (0..v.len()).map(|i| format!("[{i}]")).collect();
        let init = format!("SVector::<f64, {len}>::zeros()");
        let ret = format!("SVector<f64, {len}>");
        self.function(&format!("pub fn {name}"), args, &ret, Sink::Fill { init, places }, v.to_vec())
    }

    /// A function returning one `f64`.
    fn scalar(&self, name: &str, args: &[Arg], e: &Expr) -> Function {
        self.function(&format!("pub fn {name}"), args, "f64", Sink::Tail, vec![e.clone()])
    }

    /// `(T, V)`.
    fn energy(&self, t: &Expr, v: &Expr) -> Function {
        self.function("pub fn energy", &[T, Q, Qd, P], "(f64, f64)", Sink::Tail, vec![t.clone(), v.clone()])
    }

    /// The bodies' positions r_S.
    fn positions(&self, doc: &Doc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        for (b, body) in doc.bodies.iter().enumerate() {
            for (i, e) in body.position.iter().enumerate() {
                places.push(format!("[{b}][{i}]"));
                exprs.push(e.clone());
            }
        }
        let init = "[SVector::<f64, 3>::zeros(); NBODIES]".to_string();
        self.function("pub fn positions", &[T, Q, P], "[SVector<f64, 3>; NBODIES]", Sink::Fill { init, places }, exprs)
    }

    /// The bodies' Jacobians J_rq.
    fn jacobians(&self, doc: &Doc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        for (b, body) in doc.bodies.iter().enumerate() {
            let (p, e) = matrix_places(&format!("[{b}]"), &body.jacobian);
            places.extend(p);
            exprs.extend(e);
        }
        let init = "[SMatrix::<f64, 3, NQ>::zeros(); NBODIES]".to_string();
        let ret = "[SMatrix<f64, 3, NQ>; NBODIES]";
        self.function("pub fn jacobians", &[T, Q, P], ret, Sink::Fill { init, places }, exprs)
    }

    /// `M, C, G, K, N, F` of the linear model (A and B zero).
    fn coefficients(&self, l: &crate::emit::ir::LinearDoc) -> Function {
        let mut places = Vec::new();
        let mut exprs = Vec::new();
        for (field, m) in [("m", &l.m), ("c", &l.c), ("g", &l.g), ("k", &l.k), ("n", &l.n), ("f", &l.f)] {
            let (p, e) = matrix_places(&format!(".{field}"), m);
            places.extend(p);
            exprs.extend(e);
        }
        let init = "Linear::zeros()".to_string();
        let args: &[Arg] = if l.time_variant { &[T, P] } else { &[P] };
        self.function("fn linear_coefficients", args, "Linear", Sink::Fill { init, places }, exprs)
    }

    /// A function (`head` is `pub fn name`) of `args` returning `ret`, computing
    /// `exprs` into `sink`.
    fn function(&self, head: &str, args: &[Arg], ret: &str, sink: Sink, exprs: Vec<Expr>) -> Function {
        let body = Body::new(self.names, sink, exprs);
        let params: Vec<String> = args
            .iter()
            .map(|a| {
                let (n, ty) = a.decl();
                let unused = if body.args.contains(a) { "" } else { "_" };
                format!("{unused}{n}: {ty}")
            })
            .collect();
        Function { signature: signature(head, &params, ret), body: body.lines.join("\n") }
    }
}

/// The places `{prefix}[(i, j)]` and entries of a matrix, rows first.
fn matrix_places(prefix: &str, m: &ExprMatrix) -> (Vec<String>, Vec<Expr>) {
    let mut places = Vec::new();
    let mut exprs = Vec::new();
    for (i, row) in m.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            places.push(format!("{prefix}[({i}, {j})]"));
            exprs.push(e.clone());
        }
    }
    (places, exprs)
}

/// A function body: its lines (indented) and the arguments it reads.
struct Body {
    lines: Vec<String>,
    args: Vec<Arg>,
}

impl Body {
    /// Bindings of the symbols used, temporaries, then the result.
    fn new(names: &Names, sink: Sink, exprs: Vec<Expr>) -> Body {
        // Zero outputs of a filled result stay as initialised.
        let (fill, exprs) = match sink {
            Sink::Fill { init, places } => {
                let (p, e): (Vec<String>, Vec<Expr>) =
                    places.into_iter().zip(exprs).filter(|(_, e)| !e.is_zero()).unzip();
                (Some((init, p)), e)
            }
            Sink::Tail => (None, exprs),
        };
        let mut used = BTreeSet::new();
        let local: Vec<Expr> = exprs.iter().map(|e| names.localise(e, &mut used)).collect();
        let (lower, outputs) = Lowering::run(&names.temp, &local, fill.as_ref().map(|(_, p)| p.as_slice()));
        let mut lines = bindings(names, &used);
        lines.extend(lower.statements(&names.temp, &outputs, fill.as_ref()));
        let mut args: Vec<Arg> = used.iter().map(|s| s.arg()).collect();
        args.dedup();
        Body { lines, args }
    }
}

/// `let x = q[0];` for each symbol used, in the order of [`Source`].
fn bindings(names: &Names, used: &BTreeSet<Source>) -> Vec<String> {
    used.iter()
        .filter(|s| !(**s == Source::Time && names.ident(**s) == "t"))
        .map(|s| format!("{INDENT}let {} = {};", names.ident(*s), names.value(*s)))
        .collect()
}

// ---------------------------------------------------------------------------
// Common subexpressions

/// The result of [`cse`]: `defs[k]` defines the temporary `k`, in dependency order
/// (a definition refers only to earlier temporaries), and `roots` are the
/// expressions rewritten with them.
#[derive(Clone, Debug, PartialEq)]
pub struct Shared {
    /// The temporaries' definitions.
    pub defs: Vec<Expr>,
    /// The rewritten expressions.
    pub roots: Vec<Expr>,
}

/// Common subexpression elimination over `roots`: every subtree that is not a
/// number, a symbol or the negation of one and occurs at least twice (not counting occurrences inside
/// another repeated subtree) becomes a temporary `Expr::Sym(name(k))`.
///
/// Subtrees are hash-consed, so equal subtrees are found in time linear in the size
/// of the trees. Temporaries are numbered in the post-order of their first
/// occurrence (roots in order, operands in order), so the result is deterministic
/// and each definition comes after those it uses.
pub fn cse(roots: &[Expr], name: &dyn Fn(usize) -> String) -> Shared {
    let mut dag = Dag::default();
    let ids: Vec<usize> = roots.iter().map(|e| dag.intern(e)).collect();
    let mut counts = vec![0usize; dag.nodes.len()];
    let mut order = Vec::new();
    for &id in &ids {
        dag.count(id, &mut counts, &mut order);
    }
    let mut temp: Vec<Option<usize>> = vec![None; dag.nodes.len()];
    let mut shared = Vec::new();
    for id in order {
        if counts[id] >= 2 && !dag.is_trivial(id) {
            temp[id] = Some(shared.len());
            shared.push(id);
        }
    }
    Shared {
        defs: shared.iter().map(|&id| dag.build(id, &temp, name, true)).collect(),
        roots: ids.iter().map(|&id| dag.build(id, &temp, name, false)).collect(),
    }
}

/// A hash-consed expression node; operands are node ids.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Node {
    Leaf(Expr),
    Add(Vec<usize>),
    Mul(Vec<usize>),
    Pow(usize, usize),
    Fun(String, Vec<usize>),
}

/// Expressions as a DAG of distinct nodes.
#[derive(Default)]
struct Dag {
    nodes: Vec<Node>,
    index: HashMap<Node, usize>,
}

impl Dag {
    /// The id of `e`'s node, adding the nodes not seen yet.
    fn intern(&mut self, e: &Expr) -> usize {
        let node = match e {
            Expr::Num(..) | Expr::Sym(_) => Node::Leaf(e.clone()),
            Expr::Add(xs) => Node::Add(xs.iter().map(|x| self.intern(x)).collect()),
            Expr::Mul(xs) => Node::Mul(xs.iter().map(|x| self.intern(x)).collect()),
            Expr::Pow(b, x) => Node::Pow(self.intern(b), self.intern(x)),
            Expr::Fun(f, xs) => Node::Fun(f.clone(), xs.iter().map(|x| self.intern(x)).collect()),
        };
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        self.nodes.push(node.clone());
        self.index.insert(node, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    /// Whether node `id` is a number, a symbol or the negation of one, which is as
    /// cheap to repeat as a temporary.
    fn is_trivial(&self, id: usize) -> bool {
        match &self.nodes[id] {
            Node::Leaf(_) => true,
            Node::Mul(xs) => {
                matches!(xs.as_slice(), [n, x] if self.nodes[*n] == Node::Leaf(Expr::int(-1))
                    && matches!(self.nodes[*x], Node::Leaf(_)))
            }
            _ => false,
        }
    }

    /// The operands of a node.
    fn operands(&self, id: usize) -> Vec<usize> {
        match &self.nodes[id] {
            Node::Leaf(_) => vec![],
            Node::Add(xs) | Node::Mul(xs) | Node::Fun(_, xs) => xs.clone(),
            Node::Pow(b, x) => vec![*b, *x],
        }
    }

    /// Counts the occurrences below `id`, descending into a node only the first time
    /// it is met; `order` gets the nodes in post-order.
    fn count(&self, id: usize, counts: &mut [usize], order: &mut Vec<usize>) {
        counts[id] += 1;
        if counts[id] == 1 {
            for x in self.operands(id) {
                self.count(x, counts, order);
            }
            order.push(id);
        }
    }

    /// The expression of node `id`, with temporaries as symbols below it (and at it,
    /// unless `top`).
    fn build(&self, id: usize, temp: &[Option<usize>], name: &dyn Fn(usize) -> String, top: bool) -> Expr {
        if let (Some(k), false) = (temp[id], top) {
            return Expr::Sym(name(k));
        }
        let all = |xs: &[usize]| xs.iter().map(|&x| self.build(x, temp, name, false)).collect();
        match &self.nodes[id] {
            Node::Leaf(e) => e.clone(),
            Node::Add(xs) => Expr::Add(all(xs)),
            Node::Mul(xs) => Expr::Mul(all(xs)),
            Node::Pow(b, x) => {
                Expr::Pow(Box::new(self.build(*b, temp, name, false)), Box::new(self.build(*x, temp, name, false)))
            }
            Node::Fun(f, xs) => Expr::Fun(f.clone(), all(xs)),
        }
    }
}

// ---------------------------------------------------------------------------
// Line lengths

/// Moves parts of long expressions into further temporaries so that every statement
/// fits on one line and no method chain is longer than `chain_width`.
struct Lowering {
    /// The temporaries in the order they are emitted, by internal number.
    defs: Vec<(usize, Expr)>,
    /// The next internal number.
    next: usize,
    /// A temporary's name as measured (the prefix and [`TEMP_DIGITS`] digits).
    wide: String,
    /// The room for the value of `let x = …;`.
    let_budget: usize,
}

impl Lowering {
    fn new(prefix: &str, next: usize) -> Lowering {
        let wide = format!("{prefix}{}", "9".repeat(TEMP_DIGITS));
        let let_budget = MAX_WIDTH - INDENT.len() - "let ".len() - wide.len() - " = ;".len();
        Lowering { defs: Vec::new(), next, wide, let_budget }
    }

    /// The temporaries and outputs of a body computing `exprs`: shared
    /// subexpressions first, then whatever keeps each statement on one line. With
    /// `places` the outputs are assigned (`out[0] = …;`), else they are the result.
    fn run(prefix: &str, exprs: &[Expr], places: Option<&[String]>) -> (Lowering, Vec<Expr>) {
        let shared = cse(exprs, &|k| format!("{TEMP_MARK}{k}"));
        let mut lower = Lowering::new(prefix, shared.defs.len());
        for (k, def) in shared.defs.into_iter().enumerate() {
            let def = lower.lower(def, lower.let_budget);
            lower.defs.push((k, def));
        }
        let n = shared.roots.len();
        let outputs = shared
            .roots
            .into_iter()
            .enumerate()
            .map(|(i, e)| match places {
                Some(places) => lower.lower(e, MAX_WIDTH - INDENT.len() - "out = ;".len() - places[i].len()),
                None if n == 1 => lower.lower(e, MAX_WIDTH - INDENT.len()),
                None => {
                    // A tuple of temporaries and short values stays on one line.
                    let e = lower.lower(e, lower.let_budget);
                    if lower.width(&e) > (CALL_WIDTH - 2) / n - 2 {
                        lower.hoist(e)
                    } else {
                        e
                    }
                }
            })
            .collect();
        (lower, outputs)
    }

    /// The statements: temporaries numbered in the order they are emitted, then the
    /// result (`fill` is the initial value and the places of a filled result).
    fn statements(&self, prefix: &str, outputs: &[Expr], fill: Option<&(String, Vec<String>)>) -> Vec<String> {
        let number: HashMap<usize, usize> = self.defs.iter().enumerate().map(|(i, (k, _))| (*k, i)).collect();
        let temp = |s: &str| match s.strip_prefix(TEMP_MARK) {
            Some(k) => format!("{prefix}{}", number[&k.parse::<usize>().expect("a temporary's number")]),
            None => s.to_string(),
        };
        let mut lines: Vec<String> = self
            .defs
            .iter()
            .map(|(k, def)| format!("{INDENT}let {prefix}{} = {};", number[k], rust(def, &temp)))
            .collect();
        match fill {
            Some((init, places)) if !places.is_empty() => {
                lines.push(format!("{INDENT}let mut out = {init};"));
                for (place, e) in places.iter().zip(outputs) {
                    lines.push(format!("{INDENT}out{place} = {};", rust(e, &temp)));
                }
                lines.push(format!("{INDENT}out"));
            }
            Some((init, _)) => lines.push(format!("{INDENT}{init}")),
            None => {
                let printed: Vec<String> = outputs.iter().map(|e| rust(e, &temp)).collect();
                lines.push(match printed.as_slice() {
                    [one] => format!("{INDENT}{one}"),
                    many => format!("{INDENT}({})", many.join(", ")),
                });
            }
        }
        lines
    }

    /// The printed width of `e`, temporaries counted at their widest.
    fn width(&self, e: &Expr) -> usize {
        rust(e, &|s: &str| if s.starts_with(TEMP_MARK) { self.wide.clone() } else { s.to_string() }).len()
    }

    /// `e`, shortened to print within `budget` columns.
    fn lower(&mut self, e: Expr, budget: usize) -> Expr {
        let e = self.chains(e);
        self.fit(e, budget)
    }

    /// A temporary holding `e` (or `e` itself if it is a number or a symbol).
    fn hoist(&mut self, e: Expr) -> Expr {
        if matches!(e, Expr::Num(..) | Expr::Sym(_)) {
            return e;
        }
        let e = self.fit(e, self.let_budget);
        let k = self.next;
        self.next += 1;
        self.defs.push((k, e));
        Expr::Sym(format!("{TEMP_MARK}{k}"))
    }

    /// `e` with long method chains and calls cut by temporaries, bottom-up.
    fn chains(&mut self, e: Expr) -> Expr {
        let e = match e {
            Expr::Add(xs) => Expr::Add(xs.into_iter().map(|x| self.chains(x)).collect()),
            Expr::Mul(xs) => Expr::Mul(xs.into_iter().map(|x| self.chains(x)).collect()),
            Expr::Pow(b, x) => Expr::Pow(Box::new(self.chains(*b)), Box::new(self.chains(*x))),
            Expr::Fun(f, xs) => Expr::Fun(f, xs.into_iter().map(|x| self.chains(x)).collect()),
            leaf => leaf,
        };
        match e {
            Expr::Pow(b, x) if is_call(&b) && self.width(&Expr::Pow(b.clone(), x.clone())) > CHAIN_WIDTH => {
                Expr::Pow(Box::new(self.hoist(*b)), x)
            }
            Expr::Fun(f, xs) if METHODS.contains(&f.as_str()) && xs.len() == 1 => {
                if is_call(&xs[0]) && self.width(&Expr::Fun(f.clone(), xs.clone())) > CHAIN_WIDTH {
                    Expr::Fun(f, xs.into_iter().map(|x| self.hoist(x)).collect())
                } else {
                    Expr::Fun(f, xs)
                }
            }
            Expr::Fun(f, xs) if self.width(&Expr::Fun(f.clone(), xs.clone())) > CALL_WIDTH => {
                Expr::Fun(f, xs.into_iter().map(|x| self.hoist(x)).collect())
            }
            e => e,
        }
    }

    /// `e`, with operands moved into temporaries until it prints within `budget`.
    fn fit(&mut self, e: Expr, budget: usize) -> Expr {
        if self.width(&e) <= budget {
            return e;
        }
        match e {
            Expr::Add(xs) => Expr::Add(self.split(xs, budget, Expr::Add)),
            Expr::Mul(xs) => Expr::Mul(self.split(xs, budget, Expr::Mul)),
            Expr::Pow(b, x) => {
                let b = self.hoist(*b);
                let e = Expr::Pow(Box::new(b.clone()), x.clone());
                if self.width(&e) <= budget {
                    return e;
                }
                Expr::Pow(Box::new(b), Box::new(self.hoist(*x)))
            }
            Expr::Fun(f, xs) => Expr::Fun(f, xs.into_iter().map(|x| self.hoist(x)).collect()),
            leaf => leaf,
        }
    }

    /// The operands of a long sum or product: long ones in temporaries, then the
    /// longest prefixes that fit a `let` in temporaries (which keeps the order of
    /// evaluation), until the whole fits `budget`.
    fn split(&mut self, xs: Vec<Expr>, budget: usize, make: fn(Vec<Expr>) -> Expr) -> Vec<Expr> {
        let half = (budget.min(self.let_budget) / 2).saturating_sub(4);
        let mut xs: Vec<Expr> =
            xs.into_iter().map(|x| if self.width(&x) + 2 > half { self.hoist(x) } else { x }).collect();
        while xs.len() > 2 && self.width(&make(xs.clone())) > budget {
            // The longest prefix of at least 2 operands that fits: a prefix prints no
            // shorter than its own prefixes, so bisection finds it.
            let fits = |k: usize| self.width(&make(xs[..k].to_vec())) <= self.let_budget;
            let (mut lo, mut hi) = (2, xs.len() - 1);
            while lo < hi {
                let mid = (lo + hi).div_ceil(2);
                if fits(mid) {
                    lo = mid;
                } else {
                    hi = mid - 1;
                }
            }
            let k = lo;
            let head = self.hoist(make(xs[..k].to_vec()));
            xs.splice(..k, [head]);
        }
        xs
    }
}

/// Whether `e` prints as a method call (so that a call on it makes a chain).
fn is_call(e: &Expr) -> bool {
    match e {
        Expr::Pow(_, x) => !matches!(**x, Expr::Num(n, _) if n < 0),
        Expr::Fun(f, xs) => xs.len() == 1 && METHODS.contains(&f.as_str()),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(name: &str) -> Expr {
        Expr::sym(name)
    }
    fn add(xs: Vec<Expr>) -> Expr {
        Expr::Add(xs)
    }
    fn mul(xs: Vec<Expr>) -> Expr {
        Expr::Mul(xs)
    }
    fn pow(b: Expr, k: i128) -> Expr {
        Expr::Pow(Box::new(b), Box::new(Expr::int(k)))
    }
    fn sin(x: Expr) -> Expr {
        Expr::Fun("sin".into(), vec![x])
    }
    fn ab() -> Expr {
        add(vec![s("a"), s("b")])
    }

    /// The temporaries and roots of `cse(roots)`, printed.
    fn show(roots: &[Expr]) -> String {
        let r = cse(roots, &|k| format!("x{k}"));
        let id = |n: &str| n.to_string();
        let defs = r.defs.iter().enumerate().map(|(k, d)| format!("x{k} = {}; ", rust(d, &id)));
        let roots: Vec<String> = r.roots.iter().map(|e| rust(e, &id)).collect();
        format!("{}{}", defs.collect::<String>(), roots.join(", "))
    }

    macro_rules! check_cse {
        ($roots:expr, $want:expr) => {
            assert_eq!(show(&$roots), $want)
        };
    }

    #[test]
    fn cse_cases() {
        check_cse!([ab()], "a + b");
        check_cse!([ab(), ab()], "x0 = a + b; x0, x0");
        check_cse!([mul(vec![ab(), s("c")]), sin(ab())], "x0 = a + b; x0 * c, x0.sin()");
        check_cse!([mul(vec![s("a"), s("a")]), s("a")], "a * a, a");
        check_cse!([mul(vec![Expr::int(-1), s("a")]), mul(vec![Expr::int(-1), s("a")])], "-a, -a");
        check_cse!([pow(ab(), 2), pow(ab(), 2)], "x0 = (a + b).powi(2); x0, x0");
        check_cse!([sin(ab()), sin(ab()), ab()], "x0 = a + b; x1 = x0.sin(); x1, x1, x0");
        check_cse!(
            [sin(s("b")), mul(vec![sin(s("a")), sin(s("b"))]), sin(s("a"))],
            "x0 = b.sin(); x1 = a.sin(); x0, x1 * x0, x1"
        );
    }

    #[test]
    fn identifier_collisions() {
        assert_eq!(identifiers(&["t", "M", "m", "q", "p", "x"]), ["t", "m_2", "m", "q_2", "p_2", "x"]);
        assert_eq!(identifiers(&["tau", "t", "L0", "l0"]), ["tau", "t_2", "l0_2", "l0"]);
        assert_eq!(identifiers(&["time", "type", "phi_dot"]), ["time", "type_", "phi_dot"]);
    }

    #[test]
    fn temporary_prefix() {
        assert_eq!(temp_prefix(&["x".into(), "phi1".into()]), "x");
        assert_eq!(temp_prefix(&["x1".into()]), "w");
        assert_eq!(temp_prefix(&["x1".into(), "w0".into(), "s2".into(), "tmp3".into()]), "tmp_");
    }

    #[test]
    fn layout() {
        let items: Vec<String> = (0..3).map(|i| format!("\"q{i}\"")).collect();
        assert_eq!(array("const A: [&str; 3] = ", &items, ";", 0), "const A: [&str; 3] = [\"q0\", \"q1\", \"q2\"];");
        assert_eq!(struct_literal("Self", &[("m".into(), "1.0".into())], 8), "Self { m: 1.0 }");
        assert_eq!(signature("fn f", &["x: f64".into()], "f64"), "fn f(x: f64) -> f64 {");
        assert_eq!(float(std::f64::consts::PI), "std::f64::consts::PI");
        assert_eq!(float(9.81), "9.81");
        assert!(approximates_constant("3.1416") && !approximates_constant("9.81"));
    }

    #[test]
    fn long_sums_are_split_in_order() {
        let terms: Vec<Expr> = (0..40).map(|i| mul(vec![s(&format!("a{i}")), s("b")])).collect();
        let mut lower = Lowering::new("x", 0);
        let e = lower.lower(add(terms), 80);
        assert!(lower.width(&e) <= 80);
        assert!(lower.defs.iter().all(|(_, d)| lower.width(d) <= lower.let_budget));
        assert!(matches!(&e, Expr::Add(xs) if matches!(&xs[0], Expr::Sym(n) if n.starts_with(TEMP_MARK))));
    }
}
