//! The expression printer: names in the notes' notation, terms, vectors and matrices.

use std::collections::HashMap;

use super::*;

/// Prints expressions with the model's name overrides, the symbols of a product
/// in the model's order.
pub(super) struct Printer<'a> {
    pub(super) names: &'a [(String, String)],
    /// Symbol → its place: parameters, inputs, time, coordinates, velocities,
    /// accelerations, each in model order.
    pub(super) rank: HashMap<&'a str, usize>,
}

impl<'a> Printer<'a> {
    pub(super) fn new(doc: &'a Doc) -> Printer<'a> {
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
    pub(super) fn name(&self, name: &str) -> Option<String> {
        let find = |n: &str| self.names.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
        find(name).or_else(|| {
            [("_ddot", "\\ddot"), ("_dot", "\\dot")].iter().find_map(|(suffix, accent)| {
                let base = name.strip_suffix(suffix).filter(|b| !b.is_empty())?;
                find(base).map(|t| format!("{accent}{{{t}}}"))
            })
        })
    }

    pub(super) fn expr(&self, e: &Expr) -> String {
        super::expr::latex(&self.arrange(e), &|s| self.name(s))
    }

    pub(super) fn sym(&self, s: &str) -> String {
        self.expr(&Expr::sym(s))
    }

    /// The signed terms of a sum as line pieces: `a`, `- b`, `+ c`; a term too long
    /// for a line is broken inside its widest parenthesised sum.
    pub(super) fn pieces(&self, e: &Expr) -> Vec<String> {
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
    pub(super) fn term(&self, t: &Expr) -> (bool, Vec<String>) {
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
    pub(super) fn output(&self, name: &str) -> String {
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
    pub(super) fn row_vector(&self, names: &[String]) -> String {
        let xs: Vec<String> = names.iter().map(|n| self.sym(n)).collect();
        format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", xs.join(" & "))
    }

    /// `[a & b & c]^T` of expressions.
    pub(super) fn row_vector_of(&self, xs: &[Expr]) -> String {
        let xs: Vec<String> = xs.iter().map(|x| self.expr(x)).collect();
        format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}^{{\\mathrm{{T}}}}", xs.join(" & "))
    }

    /// The `bmatrix` of `m`, if it fits on a line after `lhs`.
    pub(super) fn bmatrix(&self, lhs: &str, m: &ExprMatrix) -> Option<String> {
        let cells: Vec<Vec<String>> = m.iter().map(|r| r.iter().map(|e| self.expr(e)).collect()).collect();
        let cols = cells.first().map_or(0, Vec::len);
        let col_width = |j: usize| cells.iter().map(|r| width(&r[j])).fold(0.0, f64::max);
        let total: f64 = (0..cols).map(col_width).sum::<f64>() + 2.0 * cols as f64 + width(lhs) + 3.0;
        if cols > MAX_COLS || total > WIDTH {
            return None;
        }
        Some(bmatrix(&cells))
    }
}

impl Printer<'_> {
    /// `e` arranged for print: every sum inside a sum spliced into it (`a + (b + c)`
    /// is `a + b + c`), the symbols of a product (and their powers) in model order,
    /// so that the printer, which orders factors stably by kind, writes
    /// `m_{2} l_{1} l_{2} \cos(..)` and `k x`.
    pub(super) fn arrange(&self, e: &Expr) -> Expr {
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
            Expr::Fun(f, args) => Expr::Fun(*f, args.iter().map(|a| self.arrange(a)).collect()),
            Expr::Num(..) | Expr::Pi | Expr::Sym(_) => e.clone(),
        }
    }

    /// The sort key of a product factor: the number first, then the model's
    /// symbols by rank, then everything else in its order.
    pub(super) fn factor_rank(&self, f: &Expr) -> (u8, usize) {
        match f {
            Expr::Num(..) => (0, 0),
            Expr::Sym(s) => self.rank.get(s.as_str()).map_or((2, 0), |&r| (1, r)),
            Expr::Pow(b, _) if matches!(**b, Expr::Sym(_)) => self.factor_rank(b),
            _ => (2, 0),
        }
    }
}

pub(super) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Whether a product factor is a velocity or an acceleration (or a power of one):
/// the printer puts those last.
pub(super) fn is_rate(f: &Expr) -> bool {
    match f {
        Expr::Sym(s) => s.ends_with("_dot") || s.ends_with("_ddot"),
        Expr::Pow(b, _) => is_rate(b),
        _ => false,
    }
}

/// `e * symbol`, flattened into one product so the printer orders its factors.
pub(super) fn times(e: &Expr, symbol: &str) -> Expr {
    let s = Expr::sym(symbol);
    match e {
        Expr::Num(1, 1) => s,
        Expr::Mul(fs) => Expr::Mul(fs.iter().cloned().chain([s]).collect()),
        _ => Expr::Mul(vec![e.clone(), s]),
    }
}

pub(super) fn sum(mut terms: Vec<Expr>) -> Expr {
    if terms.len() == 1 {
        terms.pop().expect("one term")
    } else {
        Expr::Add(terms)
    }
}

pub(super) fn is_identity(m: &ExprMatrix) -> bool {
    m.len() > 1
        && m.iter().all(|r| r.len() == m.len())
        && m.iter().enumerate().all(|(i, r)| r.iter().enumerate().all(|(j, e)| *e == Expr::int((i == j) as i128)))
}

pub(super) fn is_symmetric(m: &ExprMatrix) -> bool {
    m.iter().enumerate().all(|(i, r)| r.len() == m.len() && r.iter().enumerate().all(|(j, e)| *e == m[j][i]))
}
