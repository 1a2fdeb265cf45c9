//! The one place that talks to Symbolica: conversion between [`Expr`] and Symbolica
//! atoms, differentiation, substitution and expansion.
//!
//! Every other stage works through these functions, so the derivation reads in the
//! notes' vocabulary and the computer algebra stays replaceable.

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::OnceLock;

use symbolica::atom::{Atom, AtomCore, AtomView, Symbol};
use symbolica::coefficient::CoefficientView;
use symbolica::symbol;

use crate::expr::{Expr, Func};

mod parity;
pub use parity::parity;

/// Symbolica's user functions for the functions it does not know by themselves, each
/// with its derivative rule (∂f/∂ of the argument asked for; Symbolica applies the
/// chain rule). `abs` and `sign` are piecewise: d|x| = sign(x) dx, d sign(x) = 0
/// (away from x = 0, where they have no derivative).
struct UserFunctions {
    asin: Symbol,
    acos: Symbol,
    atan2: Symbol,
    abs: Symbol,
    sign: Symbol,
}

fn user() -> &'static UserFunctions {
    static USER: OnceLock<UserFunctions> = OnceLock::new();
    USER.get_or_init(|| {
        // sign and abs of a number are numbers (sign(0) = 0).
        let sign = symbol!(
            "eomgen_fn::sign",
            norm = |f, out| {
                if let Some((p, _)) = numeric_argument(f) {
                    **out = Atom::num(p.signum());
                }
            },
            der = |_f, _arg, out| {
                **out = Atom::num(0);
            }
        );
        let abs = symbol!(
            "eomgen_fn::abs",
            norm = |f, out| {
                if let Some((p, q)) = numeric_argument(f) {
                    **out = Atom::num((p.abs(), q));
                }
            },
            der = |f, _arg, out| {
                if let AtomView::Fun(f) = f {
                    let x = f.iter().next().expect("one argument").to_owned();
                    **out = symbolica::function!(user_sign(), x);
                }
            }
        );
        let asin = symbol!(
            "eomgen_fn::asin",
            der = |f, _arg, out| {
                if let AtomView::Fun(f) = f {
                    let x = f.iter().next().expect("one argument").to_owned();
                    **out = (Atom::num(1) - &x * &x).pow(Atom::num((-1, 2)));
                }
            }
        );
        let acos = symbol!(
            "eomgen_fn::acos",
            der = |f, _arg, out| {
                if let AtomView::Fun(f) = f {
                    let x = f.iter().next().expect("one argument").to_owned();
                    **out = -(Atom::num(1) - &x * &x).pow(Atom::num((-1, 2)));
                }
            }
        );
        // ∂atan2(y, x)/∂y = x/(x² + y²), ∂/∂x = −y/(x² + y²).
        let atan2 = symbol!(
            "eomgen_fn::atan2",
            der = |f, arg, out| {
                if let AtomView::Fun(f) = f {
                    let a: Vec<Atom> = f.iter().map(|v| v.to_owned()).collect();
                    let r2 = &a[0] * &a[0] + &a[1] * &a[1];
                    **out = if arg == 0 { &a[1] / &r2 } else { -(&a[0] / &r2) };
                }
            }
        );
        UserFunctions { asin, acos, atan2, abs, sign }
    })
}

/// The rational argument of a one-argument function, if it is one.
fn numeric_argument(f: AtomView<'_>) -> Option<(i128, i128)> {
    let AtomView::Fun(f) = f else { return None };
    match f.iter().next()? {
        AtomView::Num(n) => match n.get_coeff_view() {
            CoefficientView::Natural(p, q, _, _) => Some((p as i128, q as i128)),
            _ => None,
        },
        _ => None,
    }
}

/// The sign function's symbol (for the derivative of `abs`, defined before it).
fn user_sign() -> Symbol {
    symbol!("eomgen_fn::sign")
}

thread_local! {
    /// Symbols by name: looking a name up in Symbolica's registry parses it and checks
    /// the licence each time, which dominated small derivatives.
    static SYMBOLS: RefCell<HashMap<String, Symbol>> = RefCell::new(HashMap::new());
}

/// The Symbolica symbol of a model name.
pub fn symbol(name: &str) -> Symbol {
    SYMBOLS.with(|m| {
        if let Some(s) = m.borrow().get(name) {
            return *s;
        }
        let s = symbol!(name);
        m.borrow_mut().insert(name.to_string(), s);
        s
    })
}

/// The atom of a model name.
pub fn var(name: &str) -> Atom {
    Atom::var(symbol(name))
}

/// The rational number `n/d` as an atom.
pub fn num(n: i128, d: i128) -> Atom {
    Atom::num((n, d))
}

/// Converts an expression tree into an atom (normalising it).
pub fn to_atom(e: &Expr) -> Atom {
    match e {
        Expr::Num(n, d) => num(*n, *d),
        Expr::Pi => Atom::var(Symbol::PI),
        Expr::Sym(s) => var(s),
        // One n-way merge each (Symbolica's `add_many`/`mul_many`), not one normalisation
        // of the growing partial result per operand.
        Expr::Add(xs) => Atom::add_many(xs.iter().map(to_atom).collect::<Vec<_>>().iter()),
        Expr::Mul(xs) => Atom::mul_many(xs.iter().map(to_atom).collect::<Vec<_>>().iter()),
        Expr::Pow(b, x) => to_atom(b).pow(to_atom(x)),
        Expr::Fun(f, xs) => {
            let arg = to_atom(&xs[0]);
            let u = user();
            match f {
                Func::Sin => sin(&arg),
                Func::Cos => cos(&arg),
                Func::Exp => arg.exp(),
                Func::Log => arg.log(),
                // tan is carried as sin/cos so that differentiation needs no rule of its own.
                Func::Tan => {
                    let (s, c) = (sin(&arg), cos(&arg));
                    // tan(pi/4): Symbolica keeps sqrt(1/2)/sqrt(1/2) as sqrt(1/2)*sqrt(2).
                    if s == c {
                        Atom::num(1)
                    } else if s == -&c {
                        Atom::num(-1)
                    } else {
                        s / c
                    }
                }
                Func::Asin => symbolica::function!(u.asin, arg),
                Func::Acos => symbolica::function!(u.acos, arg),
                Func::Abs => symbolica::function!(u.abs, arg),
                Func::Sign => symbolica::function!(u.sign, arg),
                Func::Atan2 => {
                    let x = to_atom(xs.get(1).expect("atan2 has two arguments"));
                    symbolica::function!(u.atan2, arg, x)
                }
            }
        }
    }
}

/// The exact value of sin(c π) or cos(c π) for a rational c (`sine` chooses), where
/// it is a short closed form: every multiple of π/6 and π/4.
fn trig_at_rational_pi(sine: bool, n: i128, d: i128) -> Option<Atom> {
    // c mod 2, in [0, 2), as quarter turns m and the rest r = c - m/2 in [0, 1/2).
    let two_d = 2 * d;
    let c = n.rem_euclid(two_d); // c/d in [0, 2)
    let m = (2 * c) / d; // 0..=3
    let r = (2 * c - m * d, 2 * d); // r = c/d - m/2, as a fraction
                                    // sin((m/2 + r)π) and cos((m/2 + r)π) from sin(rπ), cos(rπ).
    let (s, co) = match (r.0 * 12) % r.1 {
        0 => match (r.0 * 12) / r.1 {
            0 => (Atom::num(0), Atom::num(1)),
            2 => (Atom::num((1, 2)), Atom::num(3).pow(Atom::num((1, 2))) / Atom::num(2)),
            3 => {
                // 1/√2 rather than √2/2: Symbolica cancels it in tan = sin/cos.
                let h = Atom::num(2).pow(Atom::num((-1, 2)));
                (h.clone(), h)
            }
            4 => (Atom::num(3).pow(Atom::num((1, 2))) / Atom::num(2), Atom::num((1, 2))),
            _ => return None,
        },
        _ => return None,
    };
    Some(match (sine, m) {
        (true, 0) | (false, 3) => s,
        (true, 1) | (false, 0) => co,
        (true, 2) | (false, 1) => -s,
        _ => -co,
    })
}

/// sin or cos of an argument that may hold π: exact at rational multiples of π/6
/// and π/4, and shifted by multiples of π/2 (`sin(x + pi/2) = cos(x)`).
/// The sign taken out of a negative argument: `sin(-x) = -sin(x)`, `cos(-x) = cos(x)`.
fn trig(sine: bool, a: &Atom) -> Atom {
    if let Some(d) = parity::distributed(a) {
        return trig(sine, &d);
    }
    let plain = |a: &Atom| odd_even(sine, a);
    if !a.contains_symbol(Symbol::PI) {
        return plain(a);
    }
    // The coefficient of π (a rational) and the rest of the argument.
    let e = to_expr_raw(a);
    let terms = match &e {
        Expr::Add(ts) => ts.clone(),
        other => vec![other.clone()],
    };
    let (mut n, mut d) = (0i128, 1i128);
    let mut rest = Vec::new();
    for t in terms {
        let c = match &t {
            Expr::Pi => Some((1, 1)),
            Expr::Mul(fs) => match fs.as_slice() {
                [Expr::Num(p, q), Expr::Pi] | [Expr::Pi, Expr::Num(p, q)] => Some((*p, *q)),
                _ => None,
            },
            _ => None,
        };
        match c {
            Some((p, q)) => {
                let g = crate::parser::gcd(n * q + p * d, d * q);
                (n, d) = ((n * q + p * d) / g, d * q / g);
            }
            None => rest.push(t),
        }
    }
    if rest.is_empty() {
        return trig_at_rational_pi(sine, n, d).unwrap_or_else(|| plain(a));
    }
    // A shift by a multiple of π/2 turns into a sign and a swap of sin and cos.
    if (2 * n) % d != 0 {
        return plain(a);
    }
    let m = ((2 * n) / d).rem_euclid(4);
    let x = to_atom(&if rest.len() == 1 { rest.pop().expect("one term") } else { Expr::Add(rest) });
    match (sine, m) {
        (true, 0) | (false, 3) => odd_even(true, &x),
        (true, 1) | (false, 0) => odd_even(false, &x),
        (true, 2) | (false, 1) => -odd_even(true, &x),
        _ => -odd_even(false, &x),
    }
}

/// The argument of a sine or cosine without its sign: (−x, true) for a negative x
/// (canonical sign, see `parity`), else (x, false). So sin x = ±sin(first), cos x =
/// cos(first).
pub fn unsigned(x: &Atom) -> (Atom, bool) {
    if parity::negative(x) {
        (parity::minus(x), true)
    } else {
        (x.clone(), false)
    }
}

/// sin x or cos x with the parity applied where x is negative (see `parity`).
fn odd_even(sine: bool, x: &Atom) -> Atom {
    match (parity::negative(x), sine) {
        (false, true) => x.sin(),
        (false, false) => x.cos(),
        (true, true) => -parity::minus(x).sin(),
        (true, false) => parity::minus(x).cos(),
    }
}

/// Why an atom has no [`Expr`] form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unrepresentable(pub String);

/// Converts an atom into the printer tree, keeping the [`Expr`] invariants.
pub fn to_expr(a: &Atom) -> Expr {
    view_to_expr(a.as_view(), true)
}

/// Like [`to_expr`], in Symbolica's own operand order (cheaper; for internal rewriting
/// whose result goes back into Symbolica).
pub fn to_expr_raw(a: &Atom) -> Expr {
    view_to_expr(a.as_view(), false)
}

/// Whether the atom is a sum.
pub fn is_sum(a: &Atom) -> bool {
    matches!(a.as_view(), AtomView::Add(_))
}

/// `p/q` or `p` as printed by Symbolica: exact if it fits in 128 bits, else rounded to
/// a rational that does (both cut to 37 digits while the shorter keeps 19 or more, a
/// relative error below 1e-18; else the exact value of the nearest double). A number
/// even that cannot hold is undefined.
fn large_rational(text: &str) -> Expr {
    let mut parts = text.trim().splitn(2, '/');
    let (p, q) = (parts.next().unwrap_or("").trim(), parts.next().unwrap_or("1").trim());
    if let (Ok(p), Ok(q)) = (p.parse::<i128>(), q.parse::<i128>()) {
        if q > 0 {
            return Expr::Num(p, q);
        }
    }
    let (negative, digits) = p.strip_prefix('-').map_or((false, p), |d| (true, d));
    let cut = digits.len().max(q.len()).saturating_sub(37);
    let keep = |d: &str| d.get(..d.len().saturating_sub(cut)).unwrap_or("").to_string();
    let (pk, qk) = (keep(digits), keep(q));
    let rational = if pk.len().min(qk.len()) >= 19 {
        pk.parse::<i128>().ok().zip(qk.parse::<i128>().ok())
    } else {
        dyadic(digits.parse::<f64>().unwrap_or(f64::NAN) / q.parse::<f64>().unwrap_or(f64::NAN))
    };
    match rational {
        Some((n, d)) if d > 0 => {
            let g = gcd(n.abs(), d);
            Expr::Num(if negative { -n / g } else { n / g }, d / g)
        }
        _ => Expr::Sym("undefined".into()),
    }
}

/// A finite double as the exact rational n/2^k, if that fits in 128 bits.
fn dyadic(x: f64) -> Option<(i128, i128)> {
    if !x.is_finite() {
        return None;
    }
    let (mut n, mut k) = (x, 0i32);
    while n.fract() != 0.0 && k < 126 {
        n *= 2.0;
        k += 1;
    }
    (n.fract() == 0.0 && n.abs() < 1.7e38).then(|| (n as i128, 1i128 << k))
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

fn view_to_expr(v: AtomView<'_>, canonical: bool) -> Expr {
    let rec = |x: AtomView<'_>| view_to_expr(x, canonical);
    match v {
        AtomView::Num(n) => match n.get_coeff_view() {
            CoefficientView::Natural(p, q, _, _) => Expr::Num(p as i128, q as i128),
            // A rational beyond 64 bits (long decimals multiply up quickly: found by the
            // random constrained mechanisms of tests/constraints.rs), exact while it fits
            // in 128 bits.
            CoefficientView::Large(..) => large_rational(&v.to_owned().to_string()),
            // Infinity or an indeterminate value (a division by zero), a float:
            // `derive` reports undefined model expressions before they get here.
            _ => Expr::Sym("undefined".into()),
        },
        AtomView::Var(x) if x.get_symbol() == Symbol::E => Expr::Fun(Func::Exp, vec![Expr::int(1)]),
        AtomView::Var(x) if x.get_symbol() == Symbol::PI => Expr::Pi,
        AtomView::Var(x) => Expr::Sym(x.get_symbol().get_stripped_name().to_string()),
        AtomView::Fun(f) => {
            let s = f.get_symbol();
            let u = user();
            let func = match s {
                _ if s == Symbol::SIN => Func::Sin,
                _ if s == Symbol::COS => Func::Cos,
                _ if s == Symbol::EXP => Func::Exp,
                _ if s == Symbol::LOG => Func::Log,
                _ if s == u.abs || s == Symbol::ABS => Func::Abs,
                _ if s == u.sign => Func::Sign,
                _ if s == u.asin => Func::Asin,
                _ if s == u.acos => Func::Acos,
                _ if s == u.atan2 => Func::Atan2,
                _ if s == Symbol::SQRT => {
                    let x = f.iter().next().map(rec).unwrap_or(Expr::Num(0, 1));
                    return Expr::Pow(Box::new(x), Box::new(Expr::Num(1, 2)));
                }
                // A function the expression language does not have (none is made).
                _ => return Expr::Sym("undefined".into()),
            };
            Expr::Fun(func, f.iter().map(rec).collect())
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            if matches!(b, AtomView::Var(x) if x.get_symbol() == Symbol::E) {
                return Expr::Fun(Func::Exp, vec![rec(e)]);
            }
            Expr::Pow(Box::new(rec(b)), Box::new(rec(e)))
        }
        AtomView::Mul(m) => {
            // Symbolica orders operands by symbol creation, which depends on what the
            // process did before; our own order makes every output independent of that.
            let mut e = Expr::Mul(m.iter().map(rec).collect());
            if canonical {
                e.canonical_order();
            } else if let Expr::Mul(fs) = &mut e {
                // The numeric factor first, as the printers and rewriters expect.
                if let Some(i) = fs.iter().position(|f| matches!(f, Expr::Num(..))) {
                    let c = fs.remove(i);
                    fs.insert(0, c);
                }
            }
            e
        }
        AtomView::Add(s) => {
            let mut e = Expr::Add(s.iter().map(rec).collect());
            if canonical {
                e.canonical_order();
            }
            e
        }
    }
}

/// ∂a/∂x for a model symbol x.
pub fn d(a: &Atom, x: &str) -> Atom {
    a.derivative(symbol(x))
}

/// ∂a/∂s for a symbol.
pub fn d_symbol(a: &Atom, s: Symbol) -> Atom {
    a.derivative(s)
}

/// The sum of the atoms, in one n-way merge (Symbolica's `add_many`).
pub fn sum(xs: Vec<Atom>) -> Atom {
    match xs.len() {
        0 => Atom::new(),
        1 => xs.into_iter().next().unwrap_or_default(),
        _ => Atom::add_many(xs.iter()),
    }
}

/// The indices of the names that occur in the atom, in the order of `names`.
pub fn depends_on(a: &Atom, names: &[String]) -> Vec<usize> {
    let present = a.get_all_symbols(false);
    names.iter().enumerate().filter(|(_, n)| present.contains(&symbol(n))).map(|(i, _)| i).collect()
}

/// The symbols that occur in the atom.
pub fn symbols_in(a: &Atom) -> Vec<Symbol> {
    a.get_all_symbols(false).into_iter().collect()
}

/// Whether the atom is a number, a symbol or a number times a symbol (as cheap to
/// repeat as a name).
pub fn is_trivial(a: &Atom) -> bool {
    match a.as_view() {
        AtomView::Num(_) | AtomView::Var(_) => true,
        AtomView::Mul(m) => m.get_nargs() == 2 && m.iter().all(|x| matches!(x, AtomView::Num(_) | AtomView::Var(_))),
        _ => false,
    }
}

/// Substitutes symbols by atoms from a table (for long substitution lists used often).
/// A sine or cosine whose argument the substitution made negative takes the sign out
/// (`parity`), as [`subs`] does.
pub fn subs_table(a: &Atom, map: &HashMap<Symbol, Atom>) -> Atom {
    parity(&a.replace_map(|v, _ctx, out| {
        if let AtomView::Var(x) = v {
            if let Some(r) = map.get(&x.get_symbol()) {
                **out = r.clone();
            }
        }
    }))
}

/// Substitutes symbols by atoms, all at once; a sine or cosine whose argument the
/// substitution made negative (`sin(q1 - q2)` at q1 = 0) takes the sign out (`parity`).
pub fn subs(a: &Atom, pairs: &[(String, Atom)]) -> Atom {
    if pairs.is_empty() {
        return a.clone();
    }
    let map: HashMap<Symbol, &Atom> = pairs.iter().map(|(s, v)| (symbol(s), v)).collect();
    // One walk with a table lookup per variable; pattern matching is far slower here.
    parity(&a.replace_map(|v, _ctx, out| {
        if let AtomView::Var(x) = v {
            if let Some(r) = map.get(&x.get_symbol()) {
                **out = (*r).clone();
            }
        }
    }))
}

/// Cancels common factors of numerators and denominators.
pub fn cancel(a: &Atom) -> Atom {
    a.cancel()
}

/// Factors over the rationals (functions such as sin(x) taken as variables).
pub fn factor(a: &Atom) -> Atom {
    a.factor()
}

/// Whether the atom is free of infinities and indeterminate values.
pub fn is_finite(a: &Atom) -> bool {
    a.is_finite()
}

/// Whether the symbol occurs in the atom.
pub fn contains(a: &Atom, x: &str) -> bool {
    a.contains_symbol(symbol(x))
}

/// sin(a), exact where a is a simple multiple of π (see `trig`).
pub fn sin(a: &Atom) -> Atom {
    trig(true, a)
}

/// cos(a), exact where a is a simple multiple of π.
pub fn cos(a: &Atom) -> Atom {
    trig(false, a)
}

/// Multiplies out products and integer powers of sums.
pub fn expand(a: &Atom) -> Atom {
    a.expand()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parser::parse;

    fn roundtrip(s: &str) -> Expr {
        to_expr(&to_atom(&parse(s).unwrap()))
    }

    /// Rationals beyond 128 bits come back rounded, not undefined: a power of a long
    /// decimal (as a linearization reference through a random state makes them), a
    /// huge numerator over a short denominator, and a negative one.
    #[test]
    fn rationals_beyond_128_bits_are_rounded() {
        let value = |e: &Expr| e.eval(&|_| None).unwrap();
        for (text, want) in [
            ("0.12345678901234567^5", 0.123_456_789_012_345_67_f64.powi(5)),
            ("(10^45 + 7)/(3*10^9)", 1e36 / 3.0),
            ("-(0.98765432109876543^4)", -0.987_654_321_098_765_4_f64.powi(4)),
            ("3^90/2^100", 3f64.powi(90) / 2f64.powi(100)),
        ] {
            let e = roundtrip(text);
            assert!(matches!(e, Expr::Num(..)), "{text}: {e:?}");
            assert!((value(&e) - want).abs() <= 1e-15 * want.abs(), "{text}: {} vs {want}", value(&e));
        }
    }

    #[test]
    fn rationals_and_symbols_survive() {
        assert_eq!(roundtrip("1/2"), Expr::Num(1, 2));
        assert_eq!(roundtrip("-0.25"), Expr::Num(-1, 4));
        assert_eq!(roundtrip("phi1"), Expr::sym("phi1"));
    }

    #[test]
    fn derivative_of_sin() {
        let a = to_atom(&parse("sin(2*x)").unwrap());
        let da = to_expr(&d(&a, "x"));
        let expect = to_expr(&to_atom(&parse("2*cos(2*x)").unwrap()));
        assert_eq!(da, expect);
    }

    #[test]
    fn builtin_constant_names_are_plain_symbols() {
        // A parameter called `e` is the model's symbol, not Symbolica's constant.
        let a = to_atom(&parse("x*e").unwrap());
        assert_eq!(d(&a, "x"), var("e"));
    }

    fn n(s: &str) -> String {
        roundtrip(s).to_string()
    }

    #[test]
    fn pi_stays_exact_and_fixed_twists_simplify() {
        assert_eq!(n("pi/2"), "pi/2");
        assert_eq!(n("sin(pi/2)"), "1");
        assert_eq!(n("cos(pi/2)"), "0");
        assert_eq!(n("sin(pi)"), "0");
        assert_eq!(n("cos(pi)"), "-1");
        assert_eq!(n("cos(-pi)"), "-1");
        assert_eq!(n("sin(3*pi/2)"), "-1");
        assert_eq!(n("sin(pi/6)"), "1/2");
        assert_eq!(n("cos(pi/3)"), "1/2");
        assert_eq!(n("sin(pi/3)"), "sqrt(3)/2");
        assert_eq!(n("cos(5*pi/6)"), "-sqrt(3)/2");
        assert_eq!(n("sin(pi/4)"), "sqrt(1/2)");
        assert_eq!(n("cos(7*pi/4)"), "sqrt(1/2)");
        assert_eq!(n("sin(x + pi/2)"), "cos(x)");
        assert_eq!(n("cos(x + pi/2)"), "-sin(x)");
        assert_eq!(n("sin(x - pi)"), "-sin(x)");
        assert_eq!(n("cos(x + 2*pi)"), "cos(x)");
        assert_eq!(n("tan(pi/4)"), "1");
        assert_eq!(n("sin(pi/5)"), "sin(pi/5)");
        assert_eq!(n("sin(x + pi/4)"), "sin(x + pi/4)");
    }

    #[test]
    fn every_multiple_of_pi_over_12_has_its_value() {
        for k in -30..30 {
            for (f, g) in [("sin", f64::sin as fn(f64) -> f64), ("cos", f64::cos)] {
                let e = roundtrip(&format!("{f}({k}*pi/12)"));
                let want = g(k as f64 * std::f64::consts::PI / 12.0);
                let got = e.eval(&|_| None).unwrap();
                assert!((got - want).abs() < 1e-14, "{f}({k} pi/12) = {e} = {got}, not {want}");
            }
        }
    }

    #[test]
    fn derivatives_of_the_new_functions() {
        let cases = [
            ("asin(x^2)", "2*x/sqrt(1 - x^4)"),
            ("acos(2*x)", "-2/sqrt(1 - 4*x^2)"),
            ("atan2(x^2, y)", "2*x*y/(x^4 + y^2)"),
            ("atan2(y, x)", "-y/(x^2 + y^2)"),
            ("abs(x^3)", "3*x^2*sign(x^3)"),
            ("sign(x)*x", "sign(x)"),
        ];
        for (f, want) in cases {
            let got = to_expr(&d(&to_atom(&parse(f).unwrap()), "x"));
            let want = parse(want).unwrap();
            for (x, y) in [(0.3, 0.7), (-0.45, 1.3), (0.2, -0.2)] {
                let env = |s: &str| match s {
                    "x" => Some(x),
                    "y" => Some(y),
                    _ => None,
                };
                let (g, w) = (got.eval(&env).unwrap(), want.eval(&env).unwrap());
                assert!((g - w).abs() < 1e-12, "d/dx {f} = {got}: {g} vs {w}");
            }
        }
    }

    #[test]
    fn new_functions_survive_the_round_trip() {
        assert_eq!(n("sign(-3/4) + 2*sign(0) + 4*sign(2)"), "3");
        assert_eq!(n("abs(-3/4)"), "3/4");
        for s in ["asin(x)", "acos(x + 1)", "atan2(y, x)", "abs(x)", "sign(x - y)", "2*pi*x"] {
            assert_eq!(roundtrip(s), roundtrip(&roundtrip(s).to_string()), "{s}");
            let e = parse(s).unwrap();
            let env = |v: &str| match v {
                "x" => Some(-0.25),
                "y" => Some(0.5),
                _ => None,
            };
            let (a, b) = (e.eval(&env).unwrap(), roundtrip(s).eval(&env).unwrap());
            assert!((a - b).abs() < 1e-15, "{s}");
        }
    }

    /// Issue 24, item 4: the sign comes out of a sine or cosine wherever one is built.
    #[test]
    fn odd_and_even_take_the_sign_out() {
        assert_eq!(n("sin(-lam)"), "-sin(lam)");
        assert_eq!(n("cos(-lam)"), "cos(lam)");
        assert_eq!(n("tan(-lam)"), n("-tan(lam)"));
        assert_eq!(n("sin(-3/10)"), "-sin(3/10)");
        assert_eq!(n("cos(-2*x*y)"), "cos(2*x*y)");
        // A sum is negative when its first term in the canonical order is.
        assert_eq!(n("sin(b - a)"), "-sin(a - b)");
        assert_eq!(n("sin(a - b)"), "sin(a - b)");
        assert_eq!(n("cos(b - a)"), "cos(a - b)");
        assert_eq!(n("sin(-x + pi/4)"), "-sin(x - pi/4)");
        assert_eq!(n("sin(-x - pi/2)"), "-cos(x)");
        // The steering head's sum cancels by the computer algebra's own arithmetic.
        assert_eq!(n("cos(l)*sin(-l) + cos(-l)*sin(l)"), "0");
        assert_eq!(n("(cos(lam)*sin(-lam) + cos(-lam)*sin(lam))^2"), "0");
        assert_eq!(n("sin(a - b) + sin(b - a)"), "0");
        assert_eq!(n("sin(-(a - b)) + sin(a - b) + cos(-(b - a)) - cos(2*(b - a)/2)"), "0");
    }

    /// A substitution that makes an argument negative (sin(q1 - q2) at q1 = 0) takes the
    /// sign out too; so does `parity` on an atom built with Symbolica's own sine.
    #[test]
    fn substitutions_and_raw_atoms_take_the_sign_out() {
        let a = to_atom(&parse("sin(q1 - q2) + cos(q1 - q2)*x").unwrap());
        let b = subs(&a, &[("q1".into(), num(0, 1))]);
        assert_eq!(to_expr(&b).to_string(), "x*cos(q2) - sin(q2)");
        let map: HashMap<Symbol, Atom> = [(symbol("q1"), num(0, 1))].into_iter().collect();
        assert_eq!(subs_table(&a, &map), b);
        let raw = (-var("x")).sin() * var("y") + (var("a") - var("b")).cos().pow(num(2, 1)) + (-var("z")).cos();
        let p = parity(&raw);
        assert_eq!(to_expr(&p).to_string(), "-y*sin(x) + cos(a - b)^2 + cos(z)");
        assert_eq!(parity(&p), p);
        // Inside other functions and powers.
        let raw = (-var("x")).sin().exp() + (-var("x")).sin().pow(var("y"));
        assert_eq!(to_expr(&parity(&raw)), to_expr(&to_atom(&parse("exp(-sin(x)) + (-sin(x))^y").unwrap())));
    }

    #[test]
    fn exactly_one_of_x_and_minus_x_is_negative() {
        for s in [
            "lam",
            "-lam",
            "a - b",
            "b - a",
            "(a - b)^3",
            "(b - a)^3",
            "-(a - b)^3 + c",
            "2*(b - a)*c",
            "pi - x",
            "-3/7",
        ] {
            let x = to_atom(&parse(s).unwrap());
            assert_ne!(unsigned(&x).1, unsigned(&-&x).1, "{s}");
            let (y, _) = unsigned(&x);
            assert!(!unsigned(&y).1, "{s}");
        }
    }

    #[test]
    fn pairwise_sum_equals_the_running_sum() {
        let xs: Vec<Atom> = (0..37).map(|i| to_atom(&parse(&format!("x{i}*sin(y) + {i}")).unwrap())).collect();
        let running = xs.iter().fold(Atom::new(), |acc, x| acc + x);
        assert_eq!(sum(xs), running);
        assert_eq!(sum(vec![]), Atom::new());
    }

    #[test]
    fn dependencies_are_listed_in_the_order_of_the_names() {
        let a = to_atom(&parse("q3*sin(q1) + t").unwrap());
        let names: Vec<String> = ["q1", "q2", "q3", "t"].iter().map(|s| s.to_string()).collect();
        assert_eq!(depends_on(&a, &names), vec![0, 2, 3]);
    }

    #[test]
    fn substitution_reaches_into_functions_and_powers() {
        let a = to_atom(&parse("sin(x)^2 + cos(x - y) + (1 + x)^y").unwrap());
        let b = subs(&a, &[("x".into(), num(0, 1)), ("y".into(), num(0, 1))]);
        // sin(0)^2 + cos(0) + 1^0.
        let v = to_expr(&b).eval(&|_| None).unwrap();
        assert!((v - 2.0).abs() < 1e-15, "{}", to_expr(&b));
    }

    #[test]
    fn substitution() {
        let a = to_atom(&parse("x^2 + y").unwrap());
        let b = subs(&a, &[("x".into(), num(3, 1)), ("y".into(), var("z"))]);
        assert_eq!(to_expr(&b), to_expr(&to_atom(&parse("9 + z").unwrap())));
    }
}
