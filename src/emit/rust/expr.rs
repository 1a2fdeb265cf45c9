//! Rust printer for [`Expr`]: an `f64` expression accepted by `rustc` and default
//! `clippy` without warnings.
//!
//! Conventions:
//!
//! - **Numbers**: an integer is `2.0` (beyond 2^53 the nearest `f64`, shortest form,
//!   e.g. `1.152921504606847e18`); a rational whose denominator is a power of two is
//!   its exact decimal (`0.5`, `-0.75`, `1.5`); any other rational is a quotient
//!   `1.0 / 3.0` (parenthesised where precedence requires it).
//! - **Sums** keep the order of their terms, negative terms as ` - t` (never `+ -t`).
//! - **Products** keep the order of their factors and are printed as
//!   `p * f1 * f2 / (q * g1 * g2)`: factors with a negative numeric exponent go to
//!   the denominator (`x^-1` → `1.0 / x`, `x^-2` → `1.0 / x.powi(2)`,
//!   `x^(-1/2)` → `1.0 / x.sqrt()`), and so does the denominator `q` of a rational
//!   coefficient `p/q` (`(1/2) m l^2` → `m * l.powi(2) / 2.0`, one correctly rounded
//!   division instead of a multiplication by a rounded `1/3`). A coefficient `±1` is
//!   never printed (`-x`, not `-1.0 * x`); a single denominator factor needs no
//!   parentheses (`a / b`, `a / (b + c)`), several do (`a * c / (b * d)`).
//! - **Powers**: an integer exponent is `x.powi(n)` (also for `n = 2`), `1/2` is
//!   `x.sqrt()`, anything else `x.powf(e)`.
//! - **Functions** are method calls: `x.sin()`, `x.cos()`, `x.tan()`, `x.exp()`,
//!   `x.ln()` (for `log`), `x.asin()`, `x.acos()`, `x.abs()`, `y.atan2(x)`; `sign(x)`
//!   is `f64::from(i8::from(x > 0.0) - i8::from(x < 0.0))` (0 at 0, where
//!   `f64::signum` would give 1). The constant π is `std::f64::consts::PI`.
//! - **Receivers** of method calls are parenthesised unless they are atoms or
//!   method chains: `(a + b).sin()`, `(-x).powi(2)` (while `-(x^2)` is
//!   `-x.powi(2)`), `(a / b).sin()`. A receiver without any symbol gets typed
//!   literals so the method resolves: `2.0_f64.sqrt()`, `(-2.0_f64).powi(2)`,
//!   `(1.0_f64 / 3.0_f64).powf(x)`.
//! - Other parentheses only where precedence needs them: `a * (b + c)`,
//!   `a - (b + c)`, `a * (-b)`.
//!
//! Symbols are printed by the caller's `ident` function, whose result must be a
//! postfix-safe Rust expression (an identifier, a field access `p.m`, an index
//! `q[0]`); [`rust_ident`] is the default identifier rule.

use crate::emit::notation::{self, Notation};
use crate::expr::{Expr, Func};

/// Prints `e` as an `f64` Rust expression; `ident` prints a symbol name.
///
/// See the module documentation for the conventions. For trees that keep the
/// invariants of [`Expr`] the output is free of `rustc` and default `clippy`
/// warnings.
pub fn rust(e: &Expr, ident: &dyn Fn(&str) -> String) -> String {
    Printer { ident, typed: false }.top(e)
}

/// Turns a model name into a Rust identifier in lower snake case.
///
/// - ASCII letters are lowercased, and an `_` is inserted before an uppercase
///   letter that follows a lowercase letter or a digit: `L0` → `l0`,
///   `l_AB` → `l_ab`, `dL` → `d_l`, `Omega` → `omega`; names already in snake
///   case (`phi1_dot`) are unchanged;
/// - any other character becomes `_`, and runs of `_` collapse to one;
/// - a strict or reserved Rust keyword gets an `_` suffix: `type` → `type_`,
///   `in` → `in_`, `self` / `Self` → `self_` (no raw identifiers);
/// - a name starting with a digit, or empty or made only of `_`, gets a `v_`
///   prefix (the model format does not allow them, this is only a safeguard).
///
/// The map is not injective (`Phi` and `phi` both give `phi`); callers that
/// bind several names should check the results for collisions.
pub fn rust_ident(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 2);
    let mut prev: Option<char> = None;
    for c in name.chars() {
        let mapped = if c.is_ascii_uppercase() {
            if prev.is_some_and(|p| p.is_ascii_lowercase() || p.is_ascii_digit()) {
                out.push('_');
            }
            c.to_ascii_lowercase()
        } else if c.is_ascii_alphanumeric() {
            c
        } else {
            '_'
        };
        if !(mapped == '_' && out.ends_with('_')) {
            out.push(mapped);
        }
        prev = Some(c);
    }
    if out.chars().all(|c| c == '_') || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "v_");
        if out.ends_with("__") {
            out.pop();
        }
    }
    if KEYWORDS.contains(&out.as_str()) {
        out.push('_');
    }
    out
}

/// Strict and reserved keywords (edition 2024 included), which cannot be identifiers.
const KEYWORDS: &[&str] = &[
    "abstract", "as", "async", "await", "become", "box", "break", "const", "continue", "crate", "do", "dyn", "else",
    "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "macro", "match", "mod",
    "move", "mut", "override", "priv", "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true",
    "try", "type", "typeof", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// Whether a function is printed as an `f64` method call on its first argument
/// (`x.sin()`, `y.atan2(x)`); `sign` is not.
pub fn is_method(f: Func) -> bool {
    f != Func::Sign
}

/// The `f64` method of a function printed as one.
fn method(f: Func) -> &'static str {
    match f {
        Func::Log => "ln",
        f => f.name(),
    }
}

/// Largest integer below which every integer is an exact `f64`.
const EXACT: u128 = 1 << 53;

/// Whether `e` mentions a symbol.
fn has_sym(e: &Expr) -> bool {
    match e {
        Expr::Num(..) | Expr::Pi => false,
        Expr::Sym(_) => true,
        Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().any(has_sym),
        Expr::Pow(b, x) => has_sym(b) || has_sym(x),
    }
}

/// The printer; `typed` adds `_f64` to literals (for symbol-free receivers).
struct Printer<'a> {
    ident: &'a dyn Fn(&str) -> String,
    typed: bool,
}

impl Printer<'_> {
    /// Any expression, needing no parentheses around it.
    fn top(&self, e: &Expr) -> String {
        notation::top(self, e)
    }

    /// The product `(p/q) * factors` as `p * num / (q * den)`.
    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String {
        let mut num = Vec::with_capacity(factors.len() + 1);
        let mut den = Vec::new();
        if p != 1 {
            num.push(self.int(p));
        }
        if q != 1 {
            den.push(self.int(q));
        }
        for f in factors {
            match f.reciprocal() {
                Some(d) => den.push(self.factor(&d)),
                None => num.push(self.factor(f)),
            }
        }
        let num = if num.is_empty() { self.int(1) } else { num.join(" * ") };
        match den.as_slice() {
            [] => num,
            [d] => format!("{num} / {d}"),
            _ => format!("{num} / ({})", den.join(" * ")),
        }
    }

    /// An operand of `*` or `/`: an atom, a method chain, or parenthesised.
    fn factor(&self, e: &Expr) -> String {
        match e {
            Expr::Sym(s) => (self.ident)(s),
            Expr::Pi => "std::f64::consts::PI".to_string(),
            Expr::Num(n, d) if *n >= 0 => match self.literal(n.unsigned_abs(), d.unsigned_abs()) {
                Some(l) => l,
                None => format!("({})", self.top(e)),
            },
            Expr::Pow(b, x) if !matches!(**x, Expr::Num(n, _) if n < 0) => self.power(b, x),
            Expr::Fun(f, args) => self.function(*f, args),
            _ => format!("({})", self.top(e)),
        }
    }

    /// The receiver of a method call: an atom, a method chain, or parenthesised;
    /// literals typed when the receiver has no symbol.
    fn recv(&self, e: &Expr) -> String {
        if !self.typed && !has_sym(e) {
            return Printer { ident: self.ident, typed: true }.recv(e);
        }
        match e {
            Expr::Sym(_) | Expr::Fun(..) | Expr::Pi => self.factor(e),
            Expr::Num(n, d) if *n >= 0 && self.literal(n.unsigned_abs(), d.unsigned_abs()).is_some() => self.factor(e),
            Expr::Pow(_, x) if !matches!(**x, Expr::Num(n, _) if n < 0) => self.factor(e),
            _ => format!("({})", self.top(e)),
        }
    }

    /// `b^x` for an exponent that is not a negative number.
    fn power(&self, b: &Expr, x: &Expr) -> String {
        match x {
            Expr::Num(1, 2) => format!("{}.sqrt()", self.recv(b)),
            Expr::Num(k, 1) if i32::try_from(*k).is_ok() => format!("{}.powi({k})", self.recv(b)),
            _ => format!("{}.powf({})", self.recv(b), self.top(x)),
        }
    }

    /// A function application: an `f64` method, or a free call.
    fn function(&self, f: Func, args: &[Expr]) -> String {
        match args {
            // (`0.0 > 0.0` would be clippy's `eq_op`.)
            [Expr::Num(0, _)] if f == Func::Sign => self.int(0),
            [x] if f == Func::Sign => {
                let x = self.top(x);
                format!("f64::from(i8::from({x} > 0.0) - i8::from({x} < 0.0))")
            }
            [a] => format!("{}.{}()", self.recv(a), method(f)),
            [a, rest @ ..] => {
                let rest: Vec<String> = rest.iter().map(|a| self.top(a)).collect();
                format!("{}.{}({})", self.recv(a), method(f), rest.join(", "))
            }
            [] => unreachable!("a function without arguments"),
        }
    }

    /// The exact decimal literal of `p/q`, if there is a short one: integers,
    /// and rationals with a power-of-two denominator.
    fn literal(&self, p: u128, q: u128) -> Option<String> {
        if q == 1 {
            return Some(self.int(p));
        }
        if !(q.is_power_of_two() && q <= 1 << 60 && p < EXACT) {
            return None;
        }
        // p < 2^53 and q = 2^k: the quotient is exact, and `{:?}` round-trips.
        #[allow(clippy::cast_precision_loss)]
        let v = p as f64 / q as f64;
        Some(format!("{v:?}{}", self.suffix()))
    }

    /// The literal of a non-negative integer.
    fn int(&self, n: u128) -> String {
        if n <= EXACT {
            format!("{n}.0{}", self.suffix())
        } else {
            #[allow(clippy::cast_precision_loss)]
            let v = n as f64;
            format!("{v:?}{}", self.suffix())
        }
    }

    /// The literal suffix: `_f64` in typed mode.
    fn suffix(&self) -> &'static str {
        if self.typed {
            "_f64"
        } else {
            ""
        }
    }
}

impl Notation for Printer<'_> {
    fn zero(&self) -> String {
        self.int(0)
    }

    /// The exact literal where there is one, else the quotient `1.0 / 3.0`.
    fn number(&self, p: u128, q: u128) -> String {
        self.literal(p, q).unwrap_or_else(|| Printer::product(self, p, q, &[]))
    }

    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String {
        Printer::product(self, p, q, factors)
    }

    fn factor(&self, e: &Expr) -> String {
        Printer::factor(self, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;
    use std::process::Command;

    use crate::expr::build::*;
    fn a_b() -> Expr {
        add(vec![s("a"), s("b")])
    }

    macro_rules! check {
        ($e:expr, $want:expr) => {
            assert_eq!(rust(&$e, &rust_ident), $want)
        };
    }
    macro_rules! ident {
        ($name:expr, $want:expr) => {
            assert_eq!(rust_ident($name), $want)
        };
    }

    #[test]
    fn idents() {
        ident!("phi1_dot", "phi1_dot");
        ident!("x", "x");
        ident!("L0", "l0");
        ident!("l_AB", "l_ab");
        ident!("dL", "d_l");
        ident!("Omega", "omega");
        ident!("phiDot", "phi_dot");
        ident!("type", "type_");
        ident!("in", "in_");
        ident!("fn", "fn_");
        ident!("self", "self_");
        ident!("Self", "self_");
        ident!("loop", "loop_");
        ident!("mod", "mod_");
        ident!("a-b", "a_b");
        ident!("a__b", "a_b");
        ident!("1x", "v_1x");
        ident!("_", "v_");
        ident!("", "v_");
    }

    #[test]
    fn numbers() {
        check!(n(0), "0.0");
        check!(n(2), "2.0");
        check!(n(-7), "-7.0");
        check!(r(1, 2), "0.5");
        check!(r(-3, 4), "-0.75");
        check!(r(3, 2), "1.5");
        check!(r(1, 3), "1.0 / 3.0");
        check!(r(-2, 3), "-2.0 / 3.0");
        check!(n((1 << 60) + 1), "1.152921504606847e18");
        check!(mul(vec![s("x"), r(1, 3)]), "x * (1.0 / 3.0)");
        check!(mul(vec![s("x"), r(1, 4)]), "x * 0.25");
    }

    #[test]
    fn signs() {
        check!(neg(s("x")), "-x");
        check!(neg(neg(s("x"))), "-(-x)");
        check!(neg(pow(s("x"), n(2))), "-x.powi(2)");
        check!(pow(neg(s("x")), n(2)), "(-x).powi(2)");
        check!(pow(n(-2), n(2)), "(-2.0_f64).powi(2)");
        check!(add(vec![neg(s("a")), s("b")]), "-a + b");
        check!(add(vec![s("a"), mul(vec![n(-2), s("b")])]), "a - 2.0 * b");
        check!(add(vec![s("a"), n(-3)]), "a - 3.0");
        check!(add(vec![s("a"), r(-1, 3)]), "a - 1.0 / 3.0");
        check!(add(vec![s("a"), neg(add(vec![s("b"), s("c")]))]), "a - (b + c)");
        check!(neg(a_b()), "-(a + b)");
        check!(add(vec![s("a"), a_b()]), "a + (a + b)");
        check!(mul(vec![s("a"), neg(s("b"))]), "a * (-b)");
        // A number after the first factor (a tree that was not normalised): its sign
        // is the term's (the shared core, `emit::notation`).
        check!(mul(vec![s("a"), n(-2)]), "-a * 2.0");
        check!(add(vec![s("b"), mul(vec![s("a"), n(-2)])]), "b - a * 2.0");
    }

    #[test]
    fn powers() {
        check!(pow(a_b(), n(2)), "(a + b).powi(2)");
        check!(pow(s("x"), n(-1)), "1.0 / x");
        check!(pow(s("x"), n(-2)), "1.0 / x.powi(2)");
        check!(pow(s("x"), a_b()), "x.powf(a + b)");
        check!(pow(s("x"), neg(s("a"))), "x.powf(-a)");
        check!(pow(s("x"), r(3, 2)), "x.powf(1.5)");
        check!(pow(s("x"), r(1, 3)), "x.powf(1.0 / 3.0)");
        check!(pow(pow(s("x"), n(2)), n(3)), "x.powi(2).powi(3)");
        check!(pow(a_b(), r(1, 2)), "(a + b).sqrt()");
        check!(pow(s("x"), r(-1, 2)), "1.0 / x.sqrt()");
        check!(pow(s("x"), r(-3, 2)), "1.0 / x.powf(1.5)");
        check!(pow(n(2), r(1, 2)), "2.0_f64.sqrt()");
        check!(neg(pow(n(2), r(1, 2))), "-2.0_f64.sqrt()");
        check!(mul(vec![n(3), pow(n(2), r(1, 2))]), "3.0 * 2.0_f64.sqrt()");
        check!(pow(r(1, 3), s("x")), "(1.0_f64 / 3.0_f64).powf(x)");
        check!(pow(r(1, 2), s("x")), "0.5_f64.powf(x)");
        check!(pow(pow(s("x"), n(-1)), n(2)), "(1.0 / x).powi(2)");
        check!(pow(mul(vec![s("a"), s("b")]), n(2)), "(a * b).powi(2)");
        check!(pow(s("x"), n(1 << 40)), "x.powf(1099511627776.0)");
    }

    #[test]
    fn quotients() {
        check!(mul(vec![r(1, 2), s("m"), pow(s("l"), n(2))]), "m * l.powi(2) / 2.0");
        check!(mul(vec![r(-3, 4), s("a"), pow(s("b"), n(-1))]), "-3.0 * a / (4.0 * b)");
        check!(mul(vec![s("a"), pow(s("b"), n(-1)), s("c"), pow(s("d"), n(-1))]), "a * c / (b * d)");
        check!(mul(vec![s("a"), pow(add(vec![s("b"), s("c")]), n(-1))]), "a / (b + c)");
        check!(mul(vec![a_b(), pow(s("c"), n(-1))]), "(a + b) / c");
        check!(mul(vec![n(2), pow(s("x"), n(-3))]), "2.0 / x.powi(3)");
        check!(mul(vec![n(-1), s("a"), pow(s("b"), n(-1))]), "-a / b");
        check!(pow(fun("sin", s("x")), n(-1)), "1.0 / x.sin()");
        check!(mul(vec![s("a"), mul(vec![s("b"), pow(s("c"), n(-1))])]), "a * (b / c)");
    }

    #[test]
    fn functions() {
        check!(fun("sin", a_b()), "(a + b).sin()");
        check!(pow(fun("sin", s("x")), n(2)), "x.sin().powi(2)");
        check!(fun("cos", s("phi1")), "phi1.cos()");
        check!(fun("tan", neg(s("x"))), "(-x).tan()");
        check!(fun("exp", neg(s("x"))), "(-x).exp()");
        check!(fun("log", s("x")), "x.ln()");
        check!(fun("sin", mul(vec![s("a"), pow(s("b"), n(-1))])), "(a / b).sin()");
        check!(fun("sin", mul(vec![n(2), s("x")])), "(2.0 * x).sin()");
        check!(fun("cos", n(2)), "2.0_f64.cos()");
        check!(fun("cos", add(vec![n(1), pow(n(2), r(1, 2))])), "(1.0_f64 + 2.0_f64.sqrt()).cos()");
        check!(fun("asin", s("x")), "x.asin()");
        check!(fun("acos", neg(s("x"))), "(-x).acos()");
        check!(fun("abs", a_b()), "(a + b).abs()");
        check!(fun2("atan2", neg(s("y")), a_b()), "(-y).atan2(a + b)");
        check!(fun2("atan2", n(1), s("x")), "1.0_f64.atan2(x)");
        check!(fun("sign", a_b()), "f64::from(i8::from(a + b > 0.0) - i8::from(a + b < 0.0))");
        check!(mul(vec![n(2), Expr::Pi, s("x")]), "2.0 * std::f64::consts::PI * x");
        check!(fun("sin", Expr::Pi), "std::f64::consts::PI.sin()");
        check!(
            mul(vec![n(-1), s("m2"), s("l1"), fun("sin", s("phi1")), pow(s("phi1_dot"), n(2))]),
            "-m2 * l1 * phi1.sin() * phi1_dot.powi(2)"
        );
        check!(mul(vec![s("type"), s("L0")]), "type_ * l0");
    }

    #[test]
    fn custom_ident() {
        let ident = |s: &str| format!("p.{}", rust_ident(s));
        assert_eq!(rust(&fun("sin", s("x")), &ident), "p.x.sin()");
        assert_eq!(rust(&neg(pow(s("in"), n(2))), &ident), "-p.in_.powi(2)");
    }

    /// Evaluates `e` in f64, with the same formulas for the functions.
    fn eval(e: &Expr, env: &dyn Fn(&str) -> f64) -> f64 {
        match e {
            Expr::Num(p, q) => *p as f64 / *q as f64,
            Expr::Sym(s) => env(s),
            Expr::Add(v) => v.iter().map(|t| eval(t, env)).sum(),
            Expr::Mul(v) => v.iter().map(|t| eval(t, env)).product(),
            Expr::Pow(b, x) => {
                let b = eval(b, env);
                match **x {
                    Expr::Num(k, 1) => b.powi(k as i32),
                    Expr::Num(1, 2) => b.sqrt(),
                    _ => b.powf(eval(x, env)),
                }
            }
            Expr::Pi => std::f64::consts::PI,
            Expr::Fun(f, a) => {
                let a: Vec<f64> = a.iter().map(|x| eval(x, env)).collect();
                f.eval(&a)
            }
        }
    }

    /// A value in [0.5, 2) for every symbol, fixed by its name.
    fn value(name: &str) -> f64 {
        let h = name.bytes().fold(0x811c_9dc5_u32, |h, b| (h ^ u32::from(b)).wrapping_mul(0x0100_0193));
        0.5 + f64::from(h % 97) / 64.0
    }

    fn symbols(e: &Expr, out: &mut BTreeSet<String>) {
        match e {
            Expr::Num(..) | Expr::Pi => {}
            Expr::Sym(s) => {
                out.insert(s.clone());
            }
            Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().for_each(|t| symbols(t, out)),
            Expr::Pow(b, x) => {
                symbols(b, out);
                symbols(x, out);
            }
        }
    }

    fn cases() -> Vec<Expr> {
        let x = || s("x");
        vec![
            neg(neg(x())),
            neg(pow(x(), n(2))),
            pow(neg(x()), n(2)),
            pow(n(-2), n(2)),
            neg(pow(n(2), r(1, 2))),
            pow(n(-2), n(3)),
            pow(a_b(), n(2)),
            pow(x(), n(-1)),
            pow(x(), n(-2)),
            r(1, 2),
            r(-3, 4),
            r(1, 3),
            mul(vec![s("a"), pow(s("b"), n(-1)), s("c"), pow(s("d"), n(-1))]),
            mul(vec![r(-3, 4), s("a"), pow(s("b"), n(-1))]),
            mul(vec![s("a"), pow(add(vec![s("b"), neg(s("c"))]), n(-1))]),
            fun("sin", a_b()),
            pow(fun("sin", x()), n(2)),
            pow(a_b(), r(1, 2)),
            pow(x(), r(-1, 2)),
            neg(a_b()),
            add(vec![neg(s("a")), s("b"), mul(vec![n(-2), s("c")]), n(-3)]),
            pow(x(), add(vec![s("a"), neg(s("b"))])),
            pow(r(1, 3), x()),
            fun("cos", add(vec![n(1), pow(n(2), r(1, 2))])),
            mul(vec![r(1, 3), s("type"), fun("exp", neg(s("L0")))]),
            add(vec![s("a"), neg(add(vec![s("b"), s("c")])), mul(vec![s("a"), neg(s("b"))])]),
            mul(vec![fun("log", x()), pow(fun("tan", s("phi1_dot")), n(-3))]),
            mul(vec![n(-1), s("m2"), s("l1"), fun("sin", s("phi1")), pow(s("phi1_dot"), n(2))]),
            pow(x(), r(3, 2)),
            pow(pow(x(), n(-1)), n(2)),
            n((1 << 60) + 1),
            fun("asin", mul(vec![r(1, 3), x()])),
            fun("acos", neg(mul(vec![r(1, 3), x()]))),
            fun2("atan2", neg(s("a")), add(vec![s("b"), n(-3)])),
            fun2("atan2", n(-1), n(-1)),
            fun("abs", add(vec![s("a"), neg(s("b"))])),
            pow(fun("abs", neg(x())), n(3)),
            fun("sign", add(vec![s("a"), neg(s("b"))])),
            fun("sign", n(0)),
            fun("sign", r(-1, 3)),
            mul(vec![n(2), Expr::Pi, pow(fun("sign", x()), n(2))]),
            pow(Expr::Pi, r(1, 2)),
        ]
    }

    /// Compiles the printed expressions as functions with `rustc -D warnings`
    /// (and `clippy-driver -D warnings` when available), runs them and compares
    /// with [`eval`].
    #[test]
    fn generated_code_compiles_and_evaluates() {
        let cases = cases();
        let mut src = String::from("//! Generated by the rust_expr tests.\n");
        let mut calls = String::new();
        for (i, e) in cases.iter().enumerate() {
            let mut syms = BTreeSet::new();
            symbols(e, &mut syms);
            let params: Vec<String> = syms.iter().map(|s| format!("{}: f64", rust_ident(s))).collect();
            let args: Vec<String> = syms.iter().map(|s| format!("{:?}_f64", value(s))).collect();
            src.push_str(&format!("fn f{i}({}) -> f64 {{\n    {}\n}}\n", params.join(", "), rust(e, &rust_ident)));
            calls.push_str(&format!("    println!(\"{{:?}}\", f{i}({}));\n", args.join(", ")));
        }
        src.push_str(&format!("fn main() {{\n{calls}}}\n"));

        let dir = std::env::temp_dir().join(format!("eomgen_rust_expr_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("generated.rs");
        std::fs::write(&file, &src).unwrap();
        let compile = |tool: &str, out: &str| {
            Command::new(tool)
                .args(["--edition", "2021", "-D", "warnings", "-o"])
                .arg(dir.join(out))
                .arg(&file)
                .output()
        };
        let res = compile("rustc", "generated").expect("rustc runs");
        assert!(res.status.success(), "rustc:\n{}\n{src}", String::from_utf8_lossy(&res.stderr));
        match compile("clippy-driver", "generated_clippy") {
            Ok(res) => {
                assert!(res.status.success(), "clippy:\n{}\n{src}", String::from_utf8_lossy(&res.stderr))
            }
            Err(err) => eprintln!("clippy-driver not run: {err}"),
        }
        let run = Command::new(dir.join("generated")).output().expect("generated program runs");
        assert!(run.status.success());
        let got: Vec<f64> = String::from_utf8(run.stdout).unwrap().lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(got.len(), cases.len());
        for (e, g) in cases.iter().zip(got) {
            let want = eval(e, &value);
            assert!(
                (g - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{} = {g}, evaluator {want}",
                rust(e, &rust_ident)
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
