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
//! printed here, by [`crate::emit::latex_expr`]. Long sums are broken over lines
//! (`\\ &\quad + ...`) by an estimate of their printed width, and a matrix too wide
//! for a line is given entry by entry. The output is deterministic and has no
//! trailing whitespace.

use std::collections::HashMap;

use minijinja::{AutoEscape, Environment, UndefinedBehavior};
use serde::Serialize;

use crate::emit::ir::{BodyDoc, Doc, ExprMatrix, LinearDoc, NumericDoc};
use crate::emit::latex_expr;
use crate::expr::Expr;

const FRAGMENT: &str = include_str!("../../templates/latex/fragment.tex.j2");
const STANDALONE: &str = include_str!("../../templates/latex/standalone.tex.j2");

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
    eom: String,
    scalar: String,
    linear: Option<Linear>,
    numeric: Option<Numeric>,
    kinematics: Option<Kinematics>,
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
            eom: p.eom(doc),
            scalar: align(&p.scalar_equations(doc), true),
            linear: doc.linear.as_ref().map(|l| p.linear(doc, l)),
            numeric: doc.numeric.as_ref().map(numeric),
            kinematics: opts.kinematics.then(|| p.kinematics(doc)),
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

/// Prints expressions with the model's name overrides, the symbols of a product
/// in the model's order.
struct Printer<'a> {
    names: &'a [(String, String)],
    /// Symbol → its place: parameters, inputs, time, coordinates, velocities,
    /// accelerations, each in model order.
    rank: HashMap<&'a str, usize>,
}

impl<'a> Printer<'a> {
    fn new(doc: &'a Doc) -> Printer<'a> {
        let names = doc.parameters.iter().map(|(n, _)| n).chain(&doc.inputs).chain([&doc.time]);
        let names = names.chain(&doc.coordinates).chain(&doc.velocities).chain(&doc.accelerations);
        let mut rank = HashMap::new();
        for (i, n) in names.enumerate() {
            rank.entry(n.as_str()).or_insert(i);
        }
        Printer { names: &doc.latex_names, rank }
    }

    /// The override of `name`; a velocity or acceleration of an overridden name gets
    /// its accent: `phi_dot` with `phi → \phi` is `\dot{\phi}`.
    fn name(&self, name: &str) -> Option<String> {
        let find = |n: &str| self.names.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
        find(name).or_else(|| {
            [("_ddot", "\\ddot"), ("_dot", "\\dot")].iter().find_map(|(suffix, accent)| {
                let base = name.strip_suffix(suffix).filter(|b| !b.is_empty())?;
                find(base).map(|t| format!("{accent}{{{t}}}"))
            })
        })
    }

    fn expr(&self, e: &Expr) -> String {
        latex_expr::latex(&self.arrange(e), &|s| self.name(s))
    }

    fn sym(&self, s: &str) -> String {
        self.expr(&Expr::sym(s))
    }

    /// The signed terms of a sum as line pieces: `a`, `- b`, `+ c`; a term too long
    /// for a line is broken inside its widest parenthesised sum.
    fn pieces(&self, e: &Expr) -> Vec<String> {
        let e = self.arrange(e);
        let terms = match &e {
            Expr::Add(ts) => ts.as_slice(),
            _ => std::slice::from_ref(&e),
        };
        let mut out = Vec::new();
        for (i, t) in terms.iter().enumerate() {
            let (neg, mut parts) = self.term(t);
            parts[0] = match (i, neg) {
                (0, false) => std::mem::take(&mut parts[0]),
                (0, true) => format!("-{}", parts[0]),
                (_, false) => format!("+ {}", parts[0]),
                (_, true) => format!("- {}", parts[0]),
            };
            out.extend(parts);
        }
        out
    }

    /// A term's sign and its magnitude as one piece, or, when it is longer than
    /// [`LONG`], as `prefix \bigl(t1`, `+ t2`, ..., `tn\bigr) suffix`: the factors
    /// before and after its widest sum as the printer orders them (velocities and
    /// accelerations after it).
    fn term(&self, t: &Expr) -> (bool, Vec<String>) {
        let s = match t {
            Expr::Add(_) => paren(&self.expr(t)),
            _ => self.expr(t),
        };
        let (neg, mag) = match s.strip_prefix('-') {
            Some(rest) => (true, rest.to_string()),
            None => (false, s),
        };
        let Expr::Mul(fs) = t else { return (neg, vec![mag]) };
        let widest = fs
            .iter()
            .enumerate()
            .filter(|(_, f)| matches!(f, Expr::Add(_)))
            .max_by(|a, b| width(&self.expr(a.1)).total_cmp(&width(&self.expr(b.1))).then(b.0.cmp(&a.0)));
        let Some((at, Expr::Add(inner))) = widest.filter(|_| width(&mag) > LONG) else { return (neg, vec![mag]) };
        let (mut before, mut after) = (vec![Expr::int(1)], vec![Expr::int(1)]);
        for (j, f) in fs.iter().enumerate().filter(|(j, _)| *j != at) {
            match (j, f) {
                (0, Expr::Num(n, d)) => before[0] = Expr::Num(n.abs(), *d),
                _ if is_rate(f) => after.push(f.clone()),
                _ => before.push(f.clone()),
            }
        }
        let (before, after) = (self.expr(&Expr::Mul(before)), self.expr(&Expr::Mul(after)));
        let mut parts = self.pieces(&Expr::Add(inner.clone()));
        let (open, close) =
            if parts.iter().any(|p| p.contains("\\frac")) { ("\\Bigl(", "\\Bigr)") } else { ("\\bigl(", "\\bigr)") };
        let before = if before == "1" { String::new() } else { format!("{before} ") };
        parts[0] = format!("{before}{open}{}", parts[0]);
        let last = parts.len() - 1;
        parts[last] =
            if after == "1" { format!("{}{close}", parts[last]) } else { format!("{}{close} {after}", parts[last]) };
        (neg, parts)
    }

    /// An output's name: its override, its symbol when that is a letter (`x3` is
    /// `x_{3}`), else the word upright (`\mathrm{tip\_x}`).
    fn output(&self, name: &str) -> String {
        let sym = self.sym(name);
        if self.name(name).is_some() || !sym.contains("\\mathit") {
            sym
        } else {
            let mut word = String::new();
            word_text(name, false, &mut word);
            format!("\\mathrm{{{word}}}")
        }
    }

    /// `[a & b & c]^T` of symbols.
    fn row_vector(&self, names: &[String]) -> String {
        let xs: Vec<String> = names.iter().map(|n| self.sym(n)).collect();
        format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", xs.join(" & "))
    }

    /// `[a & b & c]^T` of expressions.
    fn row_vector_of(&self, xs: &[Expr]) -> String {
        let xs: Vec<String> = xs.iter().map(|x| self.expr(x)).collect();
        format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", xs.join(" & "))
    }

    /// The `bmatrix` of `m`, if it fits on a line after `lhs`.
    fn bmatrix(&self, lhs: &str, m: &ExprMatrix) -> Option<String> {
        let cells: Vec<Vec<String>> = m.iter().map(|r| r.iter().map(|e| self.expr(e)).collect()).collect();
        let cols = cells.first().map_or(0, Vec::len);
        let col_width = |j: usize| cells.iter().map(|r| width(&r[j])).fold(0.0, f64::max);
        let total: f64 = (0..cols).map(col_width).sum::<f64>() + 2.0 * cols as f64 + width(lhs) + 3.0;
        if cols > MAX_COLS || total > WIDTH {
            return None;
        }
        Some(bmatrix(&cells))
    }

    /// Matrices as `lhs = [..]` lines of one `align*`, zero matrices together at
    /// the end as `A = B = 0`. A matrix too wide for a line is given entry by entry,
    /// after a line `lhs = [A_ij]`: the entries that are not zero, of a symmetric
    /// matrix those on and above the diagonal.
    fn define(&self, defs: &[Def]) -> String {
        let mut eqs: Vec<Eq> = Vec::new();
        let mut zeros: Vec<&str> = Vec::new();
        for d in defs {
            if d.m.iter().flatten().all(Expr::is_zero) {
                zeros.push(&d.lhs);
            } else if is_identity(d.m) {
                eqs.push(Eq::new(&d.lhs, vec!["\\mathbf{I}".into()]));
            } else if let Some(b) = self.bmatrix(&d.lhs, d.m) {
                eqs.push(Eq::new(&d.lhs, vec![b]));
            } else {
                eqs.extend(self.entries(d));
            }
        }
        if let Some((first, rest)) = zeros.split_first() {
            let chain: Vec<String> = rest.iter().map(|z| format!("{z} = ")).collect();
            eqs.push(Eq::new(*first, vec![format!("{}\\mathbf{{0}}", chain.concat())]));
        }
        if eqs.is_empty() {
            String::new()
        } else {
            align(&eqs, false)
        }
    }

    /// `lhs = [A_ij]` and the entries.
    fn entries(&self, d: &Def) -> Vec<Eq> {
        let vector = d.m.iter().all(|r| r.len() == 1);
        let big = d.m.len().max(d.m.first().map_or(0, Vec::len)) > 9;
        let index = |i: usize, j: usize| match (vector, big) {
            (true, _) => format!("{}", i + 1),
            (false, false) => format!("{}{}", i + 1, j + 1),
            (false, true) => format!("{},{}", i + 1, j + 1),
        };
        let mut eqs = Vec::new();
        let mut omitted = false;
        for (i, row) in d.m.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                if d.symmetric && j < i {
                    continue;
                }
                if e.is_zero() {
                    omitted = true;
                    continue;
                }
                eqs.push(Eq::new(format!("{}_{{{}}}", d.entry, index(i, j)), self.pieces(e)));
            }
        }
        let e = &d.entry;
        let mut notes: Vec<&str> = Vec::new();
        if d.symmetric {
            notes.push("symmetric");
        }
        if omitted {
            notes.push("zeros not listed");
        }
        let all = if vector { format!("{e}_{{i}}") } else { format!("{e}_{{ij}}") };
        let mut head = vec![format!("\\begin{{bmatrix}} {all} \\end{{bmatrix}}")];
        if !notes.is_empty() {
            head.push(format!("\\quad \\text{{({})}}", notes.join(", ")));
        }
        eqs.insert(0, Eq::new(&d.lhs, head));
        eqs
    }

    fn energies(&self, doc: &Doc) -> String {
        let eqs = [("E_{\\mathrm{kin}}", &doc.kinetic), ("E_{\\mathrm{pot}}", &doc.potential), ("D", &doc.dissipation)];
        align(&eqs.map(|(lhs, e)| Eq::new(lhs, self.pieces(e))), false)
    }

    fn eom(&self, doc: &Doc) -> String {
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let (h, q) = (col(&doc.h), col(&doc.generalized_forces));
        let mass = Def {
            symmetric: is_symmetric(&doc.mass_matrix),
            ..Def::new("\\mathbf{M}(\\mathbf{q})", "M", &doc.mass_matrix)
        };
        let h =
            Def::new(format!("\\mathbf{{h}}(\\mathbf{{q}}, \\dot{{\\mathbf{{q}}}}, {})", self.sym(&doc.time)), "h", &h);
        self.define(&[mass, h, Def::new("\\mathbf{Q}", "Q", &q)])
    }

    /// `Σ_j M_kj q̈_j + h_k = Q_k`, one per coordinate.
    fn scalar_equations(&self, doc: &Doc) -> Vec<Eq> {
        let rows = doc.mass_matrix.iter().zip(&doc.h).zip(&doc.generalized_forces);
        rows.map(|((m_row, h), q)| {
            let mut terms: Vec<Expr> =
                m_row.iter().zip(&doc.accelerations).filter(|(m, _)| !m.is_zero()).map(|(m, a)| times(m, a)).collect();
            match h {
                Expr::Add(ts) => terms.extend(ts.iter().cloned()),
                e if !e.is_zero() => terms.push(e.clone()),
                _ => {}
            }
            let lhs = if terms.is_empty() { Expr::int(0) } else { sum(terms) };
            let mut pieces = self.pieces(&lhs);
            let mut rhs = self.pieces(q);
            rhs[0] = format!("= {}", rhs[0]);
            pieces.extend(rhs);
            Eq::new("", pieces)
        })
        .collect()
    }

    fn linear(&self, doc: &Doc, l: &LinearDoc) -> Linear {
        let t = if l.time_variant { format!("({})", self.sym(&doc.time)) } else { String::new() };
        let has_inputs = !doc.inputs.is_empty();
        let rhs = if has_inputs { "\\mathbf{F}\\,\\Delta\\mathbf{u}" } else { "\\Delta\\mathbf{Q}" };
        let equation = format!(
            "\\mathbf{{M}}{t}\\,\\Delta\\ddot{{\\mathbf{{q}}}} + \\left(\\mathbf{{C}}{t} + \\mathbf{{G}}{t}\\right)\\Delta\\dot{{\\mathbf{{q}}}} + \\left(\\mathbf{{K}}{t} + \\mathbf{{N}}{t}\\right)\\Delta\\mathbf{{q}} = {rhs}"
        );
        let mut defs: Vec<Def> = [("M", &l.m), ("C", &l.c), ("G", &l.g), ("K", &l.k), ("N", &l.n)]
            .into_iter()
            .map(|(s, m)| Def::new(format!("\\mathbf{{{s}}}{t}"), s, m))
            .collect();
        if has_inputs {
            defs.push(Def::new(format!("\\mathbf{{F}}{t}"), "F", &l.f));
        }
        let state_space = match (&l.a, &l.b) {
            (Some(a), Some(b)) => Some(self.define(&[
                Def::new(format!("\\mathbf{{A}}{t}"), "A", a),
                Def::new(format!("\\mathbf{{B}}{t}"), "B", b),
            ])),
            _ => None,
        };
        let outputs = (!l.outputs.is_empty()).then(|| {
            let names: Vec<String> = l.outputs.iter().map(|n| self.output(n)).collect();
            let y =
                format!("\\mathbf{{y}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", names.join(" & "));
            let m = self.define(&[
                Def::new("\\mathbf{C}_{\\mathrm{meas}}", "C^{\\mathrm{meas}}", &l.c_meas),
                Def::new("\\mathbf{D}_{\\mathrm{meas}}", "D^{\\mathrm{meas}}", &l.d_meas),
            ]);
            format!("\\begin{{equation*}}\n  {y}\n\\end{{equation*}}\nwith\n{m}")
        });
        let u = if has_inputs { "\\Delta\\mathbf{u}" } else { "\\Delta\\mathbf{Q}" };
        Linear {
            reference: self.row_vector_of(&l.reference),
            reference_inputs: l
                .reference_inputs
                .iter()
                .any(|u| !u.is_zero())
                .then(|| self.row_vector_of(&l.reference_inputs)),
            time_variant: l.time_variant,
            equation,
            matrices: self.define(&defs),
            state: format!(
                "\\mathbf{{z}} = \\begin{{bmatrix}} \\Delta\\mathbf{{q}} \\\\ \\Delta\\dot{{\\mathbf{{q}}}} \\end{{bmatrix}}, \\qquad \\mathbf{{u}} = {u}"
            ),
            state_space,
            outputs,
            warnings: l.warnings.iter().map(|w| text(w)).collect(),
        }
    }

    fn kinematics(&self, doc: &Doc) -> Kinematics {
        let f = doc.velocities.len();
        let mut qq = Vec::new();
        for i in 0..f {
            for j in i..f {
                let (a, b) = (self.sym(&doc.velocities[i]), self.sym(&doc.velocities[j]));
                qq.push(if i == j { format!("{}^{{2}}", brace_if_scripted(&a)) } else { format!("2 {a} {b}") });
            }
        }
        let qd_quadratic = format!(
            "\\dot{{\\mathbf{{q}}}}_{{Q}} = \\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}",
            qq.join(" & ")
        );
        let bodies = doc.bodies.iter().map(|b| [text(&b.name), self.body(b)]).collect();
        Kinematics { qd_quadratic, bodies }
    }

    fn body(&self, b: &BodyDoc) -> String {
        let col = |v: &[Expr]| v.iter().map(|e| vec![e.clone()]).collect::<ExprMatrix>();
        let (r, rt, v) = (col(&b.position), col(&b.jacobian_t), col(&b.velocity));
        let mut defs = vec![
            Def::new("\\mathbf{r}_{S}", "(\\mathbf{r}_{S})", &r),
            Def::new("\\mathbf{J}_{rq}", "(\\mathbf{J}_{rq})", &b.jacobian),
        ];
        let (omega, omega_k) = (b.angular_velocity.as_deref().map(col), b.angular_velocity_body.as_deref().map(col));
        if !b.jacobian_t.iter().all(Expr::is_zero) {
            defs.push(Def::new(
                "\\frac{\\partial \\mathbf{r}_{S}}{\\partial t}",
                "\\left(\\frac{\\partial \\mathbf{r}_{S}}{\\partial t}\\right)",
                &rt,
            ));
        }
        defs.push(Def::new("\\mathbf{K}_{rq}", "(\\mathbf{K}_{rq})", &b.k_matrix));
        defs.push(Def::new("\\mathbf{v}_{S}", "(\\mathbf{v}_{S})", &v));
        if let Some(a) = &b.rotation {
            defs.push(Def::new("\\mathbf{A}_{IK}", "(\\mathbf{A}_{IK})", a));
        }
        if let Some(w) = &omega {
            defs.push(Def::new("{}_{I}\\boldsymbol{\\omega}", "({}_{I}\\boldsymbol{\\omega})", w));
        }
        if let Some(w) = &omega_k {
            defs.push(Def::new("{}_{K}\\boldsymbol{\\omega}", "({}_{K}\\boldsymbol{\\omega})", w));
        }
        self.define(&defs)
    }
}

impl Printer<'_> {
    /// `e` arranged for print: every sum inside a sum spliced into it (`a + (b + c)`
    /// is `a + b + c`), the symbols of a product (and their powers) in model order,
    /// so that the printer, which orders factors stably by kind, writes
    /// `m_{2} l_{1} l_{2} \cos(..)` and `k x`.
    fn arrange(&self, e: &Expr) -> Expr {
        match e {
            Expr::Add(ts) => {
                let mut out = Vec::with_capacity(ts.len());
                for t in ts.iter().map(|t| self.arrange(t)) {
                    match t {
                        Expr::Add(inner) => out.extend(inner),
                        t => out.push(t),
                    }
                }
                Expr::Add(out)
            }
            Expr::Mul(fs) => {
                let mut fs: Vec<Expr> = fs.iter().map(|f| self.arrange(f)).collect();
                fs.sort_by_key(|f| self.factor_rank(f));
                Expr::Mul(fs)
            }
            Expr::Pow(b, x) => Expr::Pow(Box::new(self.arrange(b)), Box::new(self.arrange(x))),
            Expr::Fun(f, args) => Expr::Fun(f.clone(), args.iter().map(|a| self.arrange(a)).collect()),
            Expr::Num(..) | Expr::Sym(_) => e.clone(),
        }
    }

    /// The sort key of a product factor: the number first, then the model's
    /// symbols by rank, then everything else in its order.
    fn factor_rank(&self, f: &Expr) -> (u8, usize) {
        match f {
            Expr::Num(..) => (0, 0),
            Expr::Sym(s) => self.rank.get(s.as_str()).map_or((2, 0), |&r| (1, r)),
            Expr::Pow(b, _) if matches!(**b, Expr::Sym(_)) => self.factor_rank(b),
            _ => (2, 0),
        }
    }
}

/// A `bmatrix` of printed cells. Fractions are in display size, with room between
/// the rows (a row's `\\[..]` only counts beyond its own depth, hence more after a
/// row of fractions than before one).
fn bmatrix(cells: &[Vec<String>]) -> String {
    let tall: Vec<bool> = cells.iter().map(|r| r.iter().any(|c| c.contains("\\frac"))).collect();
    let mut out = String::from("\\begin{bmatrix} ");
    for (i, row) in cells.iter().enumerate() {
        let row: Vec<String> = row.iter().map(|c| dfrac(c)).collect();
        out.push_str(&row.join(" & "));
        out.push_str(match (tall[i], tall.get(i + 1)) {
            (_, None) => " ",
            (true, Some(_)) => " \\\\[2ex] ",
            (false, Some(true)) => " \\\\[1ex] ",
            (false, Some(false)) => " \\\\ ",
        });
    }
    out.push_str("\\end{bmatrix}");
    out
}

/// `\frac` outside any braces as `\dfrac`: display size in a matrix cell, while
/// fractions in exponents and nested fractions stay as they are.
fn dfrac(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    let mut depth = 0usize;
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        if depth == 0 && rest.starts_with("\\frac") {
            out.push_str("\\dfrac");
            rest = &rest[5..];
            continue;
        }
        if rest.starts_with('\\') && rest.len() > 1 {
            let n = 1 + rest[1..].chars().next().map_or(0, char::len_utf8);
            out.push_str(&rest[..n]);
            rest = &rest[n..];
            continue;
        }
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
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

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Whether a product factor is a velocity or an acceleration (or a power of one):
/// the printer puts those last.
fn is_rate(f: &Expr) -> bool {
    match f {
        Expr::Sym(s) => s.ends_with("_dot") || s.ends_with("_ddot"),
        Expr::Pow(b, _) => is_rate(b),
        _ => false,
    }
}

/// `e * symbol`, flattened into one product so the printer orders its factors.
fn times(e: &Expr, symbol: &str) -> Expr {
    let s = Expr::sym(symbol);
    match e {
        Expr::Num(1, 1) => s,
        Expr::Mul(fs) => Expr::Mul(fs.iter().cloned().chain([s]).collect()),
        _ => Expr::Mul(vec![e.clone(), s]),
    }
}

fn sum(mut terms: Vec<Expr>) -> Expr {
    if terms.len() == 1 {
        terms.pop().expect("one term")
    } else {
        Expr::Add(terms)
    }
}

fn is_identity(m: &ExprMatrix) -> bool {
    m.len() > 1
        && m.iter().all(|r| r.len() == m.len())
        && m.iter().enumerate().all(|(i, r)| r.iter().enumerate().all(|(j, e)| *e == Expr::int((i == j) as i128)))
}

fn is_symmetric(m: &ExprMatrix) -> bool {
    m.iter().enumerate().all(|(i, r)| r.len() == m.len() && r.iter().enumerate().all(|(j, e)| *e == m[j][i]))
}

fn paren(s: &str) -> String {
    if s.contains("\\frac") {
        format!("\\left({s}\\right)")
    } else {
        format!("({s})")
    }
}

fn brace_if_scripted(s: &str) -> String {
    if s.contains(['_', '^']) {
        format!("{{{s}}}")
    } else {
        s.to_string()
    }
}

/// The equations as an `align` (each numbered on its last line) or `align*`, a long
/// right-hand side broken before a piece and continued as `&\quad ...`.
fn align(eqs: &[Eq], numbered: bool) -> String {
    let env = if numbered { "align" } else { "align*" };
    let mut rows = Vec::new();
    for eq in eqs {
        let (lead, budget) = match eq.lhs.as_str() {
            "" => ("& ".to_string(), WIDTH),
            lhs => (format!("{lhs} &= "), WIDTH - width(lhs) - 3.0),
        };
        let lines = break_lines(&eq.pieces, budget);
        for (i, line) in lines.iter().enumerate() {
            let mut row = if i == 0 { format!("{lead}{line}") } else { format!("&\\quad {line}") };
            if i + 1 < lines.len() && numbered {
                row.push_str(" \\nonumber");
            }
            if let (true, Some(label)) = (i + 1 == lines.len(), &eq.label) {
                row.push_str(&format!(" \\label{{{label}}}"));
            }
            rows.push(row);
        }
    }
    format!("\\begin{{{env}}}\n  {}\n\\end{{{env}}}", rows.join(" \\\\\n  "))
}

/// Joins pieces into lines greedily, a line at most `budget` wide (a piece wider
/// than that gets a line of its own); a short right-hand side `= ..` may overrun
/// the budget by [`SLACK`] rather than stand alone.
fn break_lines(pieces: &[String], budget: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let (mut line, mut used) = (String::new(), 0.0);
    for p in pieces {
        let w = width(p) + 1.0;
        let slack = if p.starts_with("= ") && w <= SLACK { SLACK } else { 0.0 };
        if !line.is_empty() && used + w > budget + slack {
            lines.push(std::mem::take(&mut line));
            used = 0.0;
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(p);
        used += w;
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// An estimate of the printed width of math-mode LaTeX, in units of about half an
/// em: a letter or digit 1, a binary operator with its spaces 2.4, a sub- or
/// superscript 0.7 of its content, a fraction its wider part.
fn width(s: &str) -> f64 {
    let chars: Vec<char> = s.chars().collect();
    Width { chars: &chars, at: 0 }.until_close()
}

struct Width<'a> {
    chars: &'a [char],
    at: usize,
}

impl Width<'_> {
    fn until_close(&mut self) -> f64 {
        let mut w = 0.0;
        while let Some(&c) = self.chars.get(self.at) {
            if c == '}' {
                self.at += 1;
                break;
            }
            w += self.token();
        }
        w
    }

    /// The next token: a group, a command with its arguments, a script, a character.
    fn token(&mut self) -> f64 {
        let Some(&c) = self.chars.get(self.at) else { return 0.0 };
        self.at += 1;
        match c {
            '{' => self.until_close(),
            '\\' => self.command(),
            '_' | '^' => 0.7 * self.token(),
            '+' | '-' | '<' | '>' => 2.4,
            '=' => 2.8,
            '(' | ')' | '[' | ']' | '|' | ',' | '.' => 0.8,
            ' ' | '&' | '\n' => 0.0,
            _ => 1.0,
        }
    }

    fn command(&mut self) -> f64 {
        let start = self.at;
        while self.chars.get(self.at).is_some_and(|c| c.is_ascii_alphabetic()) {
            self.at += 1;
        }
        if self.at == start {
            let c = self.chars.get(self.at).copied();
            self.at += 1;
            return match c {
                Some(',') => 0.3,
                Some(';') => 0.6,
                Some('\\') => 0.0,
                _ => 1.0,
            };
        }
        let name: String = self.chars[start..self.at].iter().collect();
        match name.as_str() {
            "frac" | "dfrac" => self.token().max(self.token()) + 0.4,
            "sqrt" => self.token() + 1.6,
            "left" | "right" => 0.8 * self.token().min(1.0),
            "label" => {
                self.token();
                0.0
            }
            "bigl" | "bigr" | "Bigl" | "Bigr" => 0.0,
            "mathit" | "mathrm" | "mathbf" | "mathsf" | "boldsymbol" | "operatorname" | "text" | "dot" | "ddot"
            | "hat" | "bar" | "tilde" | "vec" | "nonumber" | "begin" | "end" => 0.0,
            "sin" | "cos" | "tan" | "ln" | "exp" | "sinh" | "cosh" | "tanh" | "arcsin" | "arccos" | "arctan" => {
                0.9 * name.len() as f64 + 0.3
            }
            "cdot" | "pm" | "mp" | "times" => 2.4,
            "neq" | "leq" | "geq" | "approx" => 2.8,
            "quad" => 2.0,
            "qquad" => 4.0,
            _ => 1.0,
        }
    }
}

/// A number to about four significant digits, as math-mode LaTeX: `0.3815`,
/// `48.54`, `3000`, `1.235 \cdot 10^{5}`; `-0` is `0`.
fn significant(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return if x.is_nan() {
            "\\mathrm{NaN}".into()
        } else if x > 0.0 {
            "\\infty".into()
        } else {
            "-\\infty".into()
        };
    }
    let sci = format!("{x:.3e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    let exp: i32 = exp.parse().expect("`{:e}` has an integer exponent");
    if (-3..4).contains(&exp) {
        trim_zeros(&format!("{x:.*}", (3 - exp).max(0) as usize))
    } else {
        format!("{} \\cdot 10^{{{exp}}}", trim_zeros(mantissa))
    }
}

/// A parameter's default value in full (shortest round-trip digits), as
/// math-mode LaTeX: `9.81`, `3000`, `1.5 \cdot 10^{-6}`.
fn decimal(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return significant(x);
    }
    if (1e-3..1e6).contains(&x.abs()) {
        return format!("{x}");
    }
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    format!("{mantissa} \\cdot 10^{{{exp}}}")
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// Text-mode LaTeX of plain text: the special characters escaped, common Unicode
/// (Greek letters, math signs, combining dots) spelled in LaTeX, anything else
/// outside Latin-1 as `?`. A word longer than [`LONG_WORD`] characters may break
/// after `*`, `=`, `/`, `,` and `+`.
fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for (i, word) in s.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        word_text(word, word.chars().count() > LONG_WORD, &mut out);
    }
    out
}

const LONG_WORD: usize = 12;

fn word_text(word: &str, breakable: bool, out: &mut String) {
    let mut chars = word.chars().peekable();
    while let Some(c) = chars.next() {
        let accent = match chars.peek() {
            Some('\u{307}') => Some("\\."),
            Some('\u{308}') => Some("\\\""),
            _ => None,
        };
        if let Some(a) = accent {
            chars.next();
            out.push_str(a);
            out.push('{');
            word_text(&c.to_string(), false, out);
            out.push('}');
            continue;
        }
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '#' | '$' | '%' | '&' | '_' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '<' => out.push_str("\\textless{}"),
            '>' => out.push_str("\\textgreater{}"),
            '|' => out.push_str("\\textbar{}"),
            '\u{307}' | '\u{308}' => {}
            '*' | '=' | '/' | ',' | '+' if breakable && chars.peek().is_some() => {
                out.push(c);
                out.push_str("\\allowbreak{}");
            }
            c if c.is_ascii() => out.push(c),
            c => out.push_str(&unicode(c)),
        }
    }
}

/// A non-ASCII character in text mode.
fn unicode(c: char) -> String {
    let math = |m: &str| format!("\\ensuremath{{{m}}}");
    match c {
        '−' => math("-"),
        '≠' => math("\\neq"),
        '≤' => math("\\leq"),
        '≥' => math("\\geq"),
        '≈' => math("\\approx"),
        '±' => math("\\pm"),
        '×' => math("\\times"),
        '·' | '⋅' => math("\\cdot"),
        '→' => math("\\to"),
        '∂' => math("\\partial"),
        '∞' => math("\\infty"),
        '√' => math("\\surd"),
        '²' => math("^{2}"),
        '³' => math("^{3}"),
        'ᵀ' => math("^{\\mathrm{T}}"),
        '₀'..='₉' => math(&format!("_{{{}}}", c as u32 - '₀' as u32)),
        '°' => "\\textdegree{}".into(),
        '–' => "--".into(),
        '—' => "---".into(),
        '‘' => "`".into(),
        '’' => "'".into(),
        '“' => "``".into(),
        '”' => "''".into(),
        '…' => "\\dots{}".into(),
        '\u{a0}' => "~".into(),
        c if ('\u{c0}'..='\u{ff}').contains(&c) && c != '×' && c != '÷' => c.to_string(),
        c => greek_letter(c).map_or_else(|| "?".into(), math),
    }
}

fn greek_letter(c: char) -> Option<&'static str> {
    const LOWER: [&str; 25] = [
        "\\alpha",
        "\\beta",
        "\\gamma",
        "\\delta",
        "\\varepsilon",
        "\\zeta",
        "\\eta",
        "\\vartheta",
        "\\iota",
        "\\kappa",
        "\\lambda",
        "\\mu",
        "\\nu",
        "\\xi",
        "o",
        "\\pi",
        "\\rho",
        "\\varsigma",
        "\\sigma",
        "\\tau",
        "\\upsilon",
        "\\varphi",
        "\\chi",
        "\\psi",
        "\\omega",
    ];
    const UPPER: [&str; 25] = [
        "A",
        "B",
        "\\Gamma",
        "\\Delta",
        "E",
        "Z",
        "H",
        "\\Theta",
        "I",
        "K",
        "\\Lambda",
        "M",
        "N",
        "\\Xi",
        "O",
        "\\Pi",
        "P",
        "?",
        "\\Sigma",
        "T",
        "\\Upsilon",
        "\\Phi",
        "X",
        "\\Psi",
        "\\Omega",
    ];
    match c {
        'α'..='ω' => Some(LOWER[c as usize - 'α' as usize]),
        'Α'..='Ω' if c != '\u{3a2}' => Some(UPPER[c as usize - 'Α' as usize]),
        'ϕ' => Some("\\phi"),
        'ϑ' => Some("\\vartheta"),
        _ => None,
    }
}

/// The model name reduced to label-safe characters.
fn label_safe(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' }).collect()
}

/// No trailing whitespace, no runs of blank lines, one final newline.
fn tidy(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut blank = true;
    for line in s.lines().map(str::trim_end) {
        if line.is_empty() && blank {
            continue;
        }
        blank = line.is_empty();
        out.push_str(line);
        out.push('\n');
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(n: &str) -> Expr {
        Expr::sym(n)
    }
    fn mul(fs: Vec<Expr>) -> Expr {
        Expr::Mul(fs)
    }
    fn pow(b: Expr, k: i128) -> Expr {
        Expr::Pow(Box::new(b), Box::new(Expr::int(k)))
    }
    fn fun(f: &str, x: Expr) -> Expr {
        Expr::Fun(f.into(), vec![x])
    }
    fn strings(xs: &[&str]) -> Vec<String> {
        xs.iter().map(|x| x.to_string()).collect()
    }

    /// A pendulum `m l² φ̈ + m g l sin φ = 0`, linearized about `φ = 0`.
    fn pendulum() -> Doc {
        let zero = || vec![vec![Expr::int(0)]];
        let mass = mul(vec![s("m"), pow(s("l"), 2)]);
        Doc {
            name: "pendulum".into(),
            description: "A mathematical pendulum, notes 3.4.".into(),
            time: "t".into(),
            coordinates: strings(&["phi"]),
            velocities: strings(&["phi_dot"]),
            accelerations: strings(&["phi_ddot"]),
            parameters: vec![("m".into(), 1.0), ("g".into(), 9.81), ("l".into(), 0.5)],
            inputs: vec![],
            latex_names: vec![],
            bodies: vec![],
            kinetic: mul(vec![Expr::Num(1, 2), pow(s("phi_dot"), 2), pow(s("l"), 2), s("m")]),
            potential: mul(vec![Expr::int(-1), s("l"), s("g"), s("m"), fun("cos", s("phi"))]),
            dissipation: Expr::int(0),
            mass_matrix: vec![vec![mass.clone()]],
            h: vec![mul(vec![s("l"), s("g"), s("m"), fun("sin", s("phi"))])],
            generalized_forces: vec![Expr::int(0)],
            linear: Some(LinearDoc {
                reference: vec![Expr::int(0)],
                reference_inputs: vec![],
                time_variant: false,
                residual: vec![Expr::int(0)],
                m: vec![vec![mass]],
                c: zero(),
                g: zero(),
                k: vec![vec![mul(vec![s("l"), s("g"), s("m")])]],
                n: zero(),
                f: vec![vec![Expr::int(1)]],
                a: None,
                b: None,
                outputs: vec![],
                c_meas: vec![],
                d_meas: vec![],
                warnings: vec![],
            }),
            numeric: Some(NumericDoc {
                poles: vec![(0.0, -4.429446918), (0.0, 4.429446918)],
                stable: true,
                pairs: vec![(0.7049722, -0.0)],
                mode_frequencies_hz: vec![0.7049722],
                mode_shapes: vec![vec![2.0]],
            }),
        }
    }

    #[test]
    fn pendulum_fragment() {
        let tex = latex(&pendulum(), &LatexOptions::default());
        let order = [
            "% @generated by eomgen from the model `pendulum`; do not edit.",
            "A mathematical pendulum, notes 3.4.",
            "\\mathbf{q} = \\begin{bmatrix} \\varphi \\end{bmatrix}^{\\mathrm{T}}",
            "    $g$ & \\texttt{g} & $9.81$ \\\\",
            "  E_{\\mathrm{kin}} &= \\frac{m l^{2} \\dot{\\varphi}^{2}}{2} \\\\",
            "  E_{\\mathrm{pot}} &= -m g l \\cos(\\varphi) \\\\",
            "  \\mathbf{M}(\\mathbf{q})\\,\\ddot{\\mathbf{q}} + \\mathbf{h}(\\mathbf{q}, \\dot{\\mathbf{q}}, t) = \\mathbf{Q}",
            "  \\mathbf{M}(\\mathbf{q}) &= \\begin{bmatrix} m l^{2} \\end{bmatrix} \\\\",
            "  \\mathbf{Q} &= \\mathbf{0}",
            "\\begin{align}\n  & m l^{2} \\ddot{\\varphi} + m g l \\sin(\\varphi) = 0\n\\end{align}",
            "= \\Delta\\mathbf{Q}",
            "  \\mathbf{K} &= \\begin{bmatrix} m g l \\end{bmatrix} \\\\",
            "  \\mathbf{C} &= \\mathbf{G} = \\mathbf{N} = \\mathbf{0}",
            "where $\\mathbf{A}$ and $\\mathbf{B}$ are not available in closed form.",
            "    1 & $\\pm 4.429\\,\\mathrm{i}$ \\\\",
            "    1 & $0.705$ & $0$ \\\\",
            "\\boldsymbol{\\Phi} = \\begin{bmatrix} 2 \\end{bmatrix}",
        ];
        let mut at = 0;
        for piece in order {
            let found = tex[at..].find(piece).unwrap_or_else(|| panic!("`{piece}` missing or out of order in\n{tex}"));
            at += found + piece.len();
        }
        assert!(!tex.contains("Kinematics") && !tex.contains("\\documentclass") && !tex.contains("measured"));
    }

    #[test]
    fn long_terms_break_inside_their_sum() {
        let p = Printer { names: &[], rank: HashMap::new() };
        let sum = Expr::Add((1..12).map(|i| mul(vec![Expr::int(i), pow(s("x"), i)])).collect());
        let term = mul(vec![Expr::Num(-1, 12), s("m"), s("x_dot"), sum]);
        let pieces = p.pieces(&term);
        assert_eq!(pieces[0], "-\\frac{m}{12} \\bigl(x^{1}");
        assert_eq!(pieces[1], "+ 2 x^{2}");
        assert_eq!(pieces.last().unwrap(), "+ 11 x^{11}\\bigr) \\dot{x}");
        let short = mul(vec![Expr::Num(-1, 12), s("m"), Expr::Add(vec![s("a"), s("b")])]);
        assert_eq!(p.pieces(&short), vec!["-\\frac{m (a + b)}{12}"]);
    }

    #[test]
    fn nested_sums_are_spliced_and_symbols_follow_the_model() {
        let mut doc = pendulum();
        doc.parameters.push(("k".into(), 1.0));
        let p = Printer::new(&doc);
        let e = Expr::Add(vec![Expr::Add(vec![mul(vec![s("phi"), s("k")]), s("g")]), mul(vec![s("l"), s("m")])]);
        assert_eq!(p.expr(&e), "k \\varphi + g + m l");
        assert_eq!(p.pieces(&e), vec!["k \\varphi", "+ g", "+ m l"]);
    }

    #[test]
    fn numbers_to_four_digits() {
        assert_eq!(significant(0.3815261337469846), "0.3815");
        assert_eq!(significant(48.543187599343504), "48.54");
        assert_eq!(significant(-4.852215988597374), "-4.852");
        assert_eq!(significant(0.016222679032062225), "0.01622");
        assert_eq!(significant(3000.0), "3000");
        assert_eq!(significant(0.05), "0.05");
        assert_eq!(significant(-0.0), "0");
        assert_eq!(significant(9.99996), "10");
        assert_eq!(significant(12345.6), "1.235 \\cdot 10^{4}");
        assert_eq!(significant(-2.5e-5), "-2.5 \\cdot 10^{-5}");
        assert_eq!(significant(f64::NAN), "\\mathrm{NaN}");
    }

    #[test]
    fn defaults_in_full() {
        assert_eq!(decimal(9.81), "9.81");
        assert_eq!(decimal(3000.0), "3000");
        assert_eq!(decimal(0.0), "0");
        assert_eq!(decimal(-0.5), "-0.5");
        assert_eq!(decimal(1.5e-6), "1.5 \\cdot 10^{-6}");
        assert_eq!(decimal(2e9), "2 \\cdot 10^{9}");
    }

    #[test]
    fn text_escapes() {
        assert_eq!(
            text("a_b & 50% #1 {x} ~ ^ \\"),
            "a\\_b \\& 50\\% \\#1 \\{x\\} \\textasciitilde{} \\textasciicircum{} \\textbackslash{}"
        );
        assert_eq!(text("M q̈_r + h − Q ≠ 0"), "M \\\"{q}\\_r + h \\ensuremath{-} Q \\ensuremath{\\neq} 0");
        assert_eq!(text("φ, ω₀ ☃"), "\\ensuremath{\\varphi}, \\ensuremath{\\omega}\\ensuremath{_{0}} ?");
        assert_eq!(text("Müller"), "Müller");
    }

    #[test]
    fn widths() {
        assert_eq!(width("x"), 1.0);
        assert_eq!(width("\\varphi_{1}"), 1.7);
        assert_eq!(width("\\frac{m l^{2}}{2}"), width("m l^{2}") + 0.4);
        assert_eq!(width("a + b"), 4.4);
        assert_eq!(width("\\dot{\\varphi}_{1}"), 1.7);
        assert!((width("\\cos(\\varphi_{1})") - 6.3).abs() < 1e-9);
    }

    #[test]
    fn lines_break_before_pieces() {
        let pieces: Vec<String> = (0..30).map(|i| if i == 0 { "a".into() } else { format!("+ x_{{{i}}}") }).collect();
        let lines = break_lines(&pieces, 20.0);
        assert!(lines.len() > 1);
        assert_eq!(lines.join(" "), pieces.join(" "));
        assert!(lines[1..].iter().all(|l| l.starts_with("+ ")));
        assert_eq!(break_lines(&[], 10.0), vec![String::new()]);
    }

    #[test]
    fn tidy_output() {
        assert_eq!(tidy("a  \n\n\n\nb\t\n\n"), "a\n\nb\n");
    }

    #[test]
    fn overrides_carry_accents() {
        let names = vec![("x".to_string(), "x_{\\mathrm{S}}".to_string())];
        let p = Printer { names: &names, rank: HashMap::new() };
        assert_eq!(p.sym("x"), "x_{\\mathrm{S}}");
        assert_eq!(p.sym("x_dot"), "\\dot{x_{\\mathrm{S}}}");
        assert_eq!(p.sym("x_ddot"), "\\ddot{x_{\\mathrm{S}}}");
        assert_eq!(p.sym("y_dot"), "\\dot{y}");
    }
}
