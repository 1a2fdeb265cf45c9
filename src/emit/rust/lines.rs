//! Line lengths: long expressions are cut into temporaries so that every statement
//! fits on one line.

use super::*;

/// Moves parts of long expressions into further temporaries so that every statement
/// fits on one line and no method chain is longer than `chain_width`.
pub(super) struct Lowering {
    /// The temporaries in the order they are emitted, by internal number.
    pub(super) defs: Vec<(usize, Expr)>,
    /// The next internal number.
    pub(super) next: usize,
    /// A temporary's name as measured (the prefix and [`TEMP_DIGITS`] digits).
    pub(super) wide: String,
    /// The room for the value of `let x = …;`.
    pub(super) let_budget: usize,
}

impl Lowering {
    pub(super) fn new(prefix: &str, next: usize) -> Lowering {
        let wide = format!("{prefix}{}", "9".repeat(TEMP_DIGITS));
        let let_budget = MAX_WIDTH - INDENT.len() - "let ".len() - wide.len() - " = ;".len();
        Lowering { defs: Vec::new(), next, wide, let_budget }
    }

    /// The temporaries and outputs of a body computing `exprs`: shared
    /// subexpressions first, then whatever keeps each statement on one line. With
    /// `places` the outputs are assigned (`out[0] = …;`), else they are the result.
    pub(super) fn run(prefix: &str, exprs: &[Expr], places: Option<&[String]>) -> (Lowering, Vec<Expr>) {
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
    pub(super) fn statements(
        &self,
        prefix: &str,
        outputs: &[Expr],
        fill: Option<&(String, Vec<String>)>,
    ) -> Vec<String> {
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
    pub(super) fn width(&self, e: &Expr) -> usize {
        rust(e, &|s: &str| if s.starts_with(TEMP_MARK) { self.wide.clone() } else { s.to_string() }).len()
    }

    /// `e`, shortened to print within `budget` columns.
    pub(super) fn lower(&mut self, e: Expr, budget: usize) -> Expr {
        let e = self.chains(e);
        self.fit(e, budget)
    }

    /// A temporary holding `e` (or `e` itself if it is a number or a symbol).
    pub(super) fn hoist(&mut self, e: Expr) -> Expr {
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
    pub(super) fn chains(&mut self, e: Expr) -> Expr {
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
            Expr::Fun(f, xs) if crate::emit::rust::expr::is_method(f) && xs.len() == 1 => {
                if is_call(&xs[0]) && self.width(&Expr::Fun(f, xs.clone())) > CHAIN_WIDTH {
                    Expr::Fun(f, xs.into_iter().map(|x| self.hoist(x)).collect())
                } else {
                    Expr::Fun(f, xs)
                }
            }
            Expr::Fun(f, xs) if self.width(&Expr::Fun(f, xs.clone())) > CALL_WIDTH => {
                Expr::Fun(f, xs.into_iter().map(|x| self.hoist(x)).collect())
            }
            e => e,
        }
    }

    /// `e`, with operands moved into temporaries until it prints within `budget`.
    pub(super) fn fit(&mut self, e: Expr, budget: usize) -> Expr {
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
    pub(super) fn split(&mut self, xs: Vec<Expr>, budget: usize, make: fn(Vec<Expr>) -> Expr) -> Vec<Expr> {
        let half = (budget.min(self.let_budget) / 2).saturating_sub(4);
        let mut xs: Vec<Expr> =
            xs.into_iter().map(|x| if self.width(&x) + 2 > half { self.hoist(x) } else { x }).collect();
        // k operands print at least 2k − 1 characters (one each, and an operator
        // between), so a list longer than that bound is too wide without printing it,
        // and no prefix longer than it fits a `let`: the same decisions, without
        // printing the whole list at every step (quadratic on long sums).
        let surely_wider = |k: usize, width: usize| 2 * k > width + 1;
        while xs.len() > 2 && (surely_wider(xs.len(), budget) || self.width(&make(xs.clone())) > budget) {
            // The longest prefix of at least 2 operands that fits: a prefix prints no
            // shorter than its own prefixes, so bisection finds it.
            let fits = |k: usize| self.width(&make(xs[..k].to_vec())) <= self.let_budget;
            let cap = self.let_budget.div_ceil(2);
            let (mut lo, mut hi) = (2, (xs.len() - 1).min(cap.max(2)));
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
pub(super) fn is_call(e: &Expr) -> bool {
    match e {
        Expr::Pow(_, x) => !matches!(**x, Expr::Num(n, _) if n < 0),
        Expr::Fun(f, xs) => xs.len() == 1 && crate::emit::rust::expr::is_method(*f),
        _ => false,
    }
}

/// `let ident = def;` for an intermediate, with parts of a long definition in
/// temporaries `ident_0`, `ident_1`, … before it.
pub(super) fn intermediate_lines(ident: &str, def: &Expr) -> Vec<String> {
    let prefix = format!("{ident}_");
    let mut low = Lowering::new(&prefix, 0);
    let budget = MAX_WIDTH - INDENT.len() - "let  = ;".len() - ident.len();
    let e = low.lower(def.clone(), budget);
    let mut lines = low.statements(&prefix, &[e], None);
    let last = lines.pop().expect("a tail line");
    lines.push(format!("{INDENT}let {ident} = {};", last.trim_start()));
    lines
}

/// A statement `let x = value;` or `place = value;` wider than `max_width`, as rustfmt
/// writes it: the value on the next line, indented once more, if it fits there. The
/// lowering keeps values within their budget, but not below a sum or product of two
/// names: long names (a URDF robot's intermediates, `j_wrist_1_joint_shoulder_lift_joint_x`)
/// can leave such a statement too wide for one line.
pub(super) fn wrapped(line: String) -> String {
    if line.len() <= MAX_WIDTH || !line.ends_with(';') {
        return line;
    }
    let Some(at) = line.find(" = ") else { return line };
    let (head, value) = (&line[..at], &line[at + " = ".len()..]);
    let single = |s: &str| !s.contains('\n') && !s.contains(" = ");
    if single(head) && single(value) && 2 * INDENT.len() + value.len() <= MAX_WIDTH {
        return format!("{head} =\n{INDENT}{INDENT}{value}");
    }
    // A binary operation of two names too wide for the next line: rustfmt breaks before
    // the operator, after `head = a` if that fits, else with the value on the next line.
    let parts: Vec<&str> = value.split(' ').collect();
    if !(single(head) && parts.len() == 3 && ["+", "-", "*", "/"].contains(&parts[1])) {
        return line;
    }
    let (a, op, b) = (parts[0], parts[1], parts[2]);
    if head.len() + " = ".len() + a.len() <= MAX_WIDTH {
        format!("{head} = {a}\n{INDENT}{INDENT}{op} {b}")
    } else {
        format!("{head} =\n{INDENT}{INDENT}{a}\n{INDENT}{INDENT}{INDENT}{op} {b}")
    }
}
