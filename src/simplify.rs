//! Compact forms: expansion followed by the trigonometric identities that shorten a sum.
//!
//! Symbolica applies no trigonometric identities. After expansion, pairs of terms
//! that differ only in their trigonometric factors are combined:
//!
//! - `c X sin²a + c X cos²a → c X`
//! - `c X cos a cos b ± c X sin a sin b → c X cos(a ∓ b)`
//! - `c X sin a cos b ± c X cos a sin b → c X sin(a ± b)`
//!
//! so that, e.g., the double pendulum's M₁₂ comes out as `m2*l1*l2*cos(phi1 - phi2)`.
//! Each rule is an identity, so the result equals the input for every value.

use std::collections::{BTreeMap, HashMap};

use symbolica::atom::Atom;

use crate::cas;
use crate::expr::{Expr, Func};

/// Expands and combines trigonometric terms.
pub fn simplify(a: &Atom) -> Atom {
    let mut cur = cas::expand(a);
    for _ in 0..8 {
        // Only a sum can combine.
        if !cas::is_sum(&cur) {
            break;
        }
        let e = cas::to_expr_raw(&cur);
        match combine_sum(&e) {
            Some(next) => cur = cas::expand(&cas::to_atom(&next)),
            None => break,
        }
    }
    cur
}

/// Whether a symbol is a velocity or acceleration (`_dot`, `_ddot`): no declared name
/// may end so (MODEL_FORMAT semantics 1).
pub fn is_rate(name: &str) -> bool {
    name.ends_with("_dot") || name.ends_with("_ddot")
}

fn is_rate_factor(f: &Expr) -> bool {
    match f {
        Expr::Sym(s) => is_rate(s),
        Expr::Pow(b, e) => matches!(**e, Expr::Num(_, 1)) && is_rate_factor(b),
        _ => false,
    }
}

/// The form for people: terms collected by their velocity products, each coefficient
/// factored (`(m1 + m2)*l1^2*phi1_dot^2/2`). Equal in value to the input.
pub fn present(a: &Atom) -> Expr {
    let e = cas::to_expr(a);
    let Expr::Add(ts) = &e else { return e };
    let mut groups: Vec<(Vec<Expr>, Vec<Expr>)> = Vec::new();
    let mut index: HashMap<Vec<Expr>, usize> = HashMap::new();
    for t in ts {
        let Term { coef, factors } = split(t);
        let (rates, rest): (Vec<Expr>, Vec<Expr>) = factors.into_iter().partition(is_rate_factor);
        let c = coefficient(coef, rest);
        match index.get(&rates) {
            Some(&g) => groups[g].1.push(c),
            None => {
                index.insert(rates.clone(), groups.len());
                groups.push((rates, vec![c]));
            }
        }
    }
    if groups.len() == ts.len() {
        return e;
    }
    let mut terms: Vec<Expr> = Vec::new();
    for (rates, cs) in groups {
        let coef = if cs.len() == 1 { cs.into_iter().next().unwrap() } else { factor_expr(&Expr::Add(cs)) };
        match product(coef, rates) {
            // A sum of terms without velocities stays flat in the outer sum.
            Expr::Add(inner) => terms.extend(inner),
            t => terms.push(t),
        }
    }
    if terms.len() == 1 {
        terms.into_iter().next().unwrap()
    } else {
        Expr::Add(terms)
    }
}

/// A term's coefficient without its velocity factors, in the canonical form that a
/// round trip through the computer algebra would give: the term was canonical, and
/// leaving factors out of a sorted product keeps it sorted (the velocity factors are
/// symbols and their powers, so no sign of a sum factor moves).
fn coefficient(coef: (i128, i128), mut rest: Vec<Expr>) -> Expr {
    match (coef, rest.len()) {
        ((n, d), 0) => Expr::Num(n, d),
        ((1, 1), 1) => rest.pop().expect("one factor"),
        ((1, 1), _) => Expr::Mul(rest),
        _ => join(coef, rest),
    }
}

/// A sum with its common factor taken out (`l1*l2*(m2 + m3)`), where that prints
/// shorter; other expressions as they are. Small cofactors are factored further by
/// Symbolica.
///
/// `e` is a sum of distinct canonical terms (the coefficients of one velocity product),
/// so sorting its terms gives the computer algebra's canonical form.
fn factor_expr(e: &Expr) -> Expr {
    let mut plain = e.clone();
    plain.canonical_order();
    let Expr::Add(ts) = &plain else { return plain };
    let Some((common, rest)) = content(ts) else {
        return factor_small(&plain).unwrap_or(plain);
    };
    let cofactor = factor_small(&rest).unwrap_or(rest);
    let mut fs = common;
    fs.push(cofactor);
    let f = cas::to_expr(&cas::to_atom(&Expr::Mul(fs)));
    if f.to_string().len() < plain.to_string().len() {
        f
    } else {
        plain
    }
}

/// Symbolica's factorisation of a sum of at most [`FACTOR_TERMS`] terms, if it is shorter.
fn factor_small(e: &Expr) -> Option<Expr> {
    let Expr::Add(ts) = e else { return None };
    if ts.len() > FACTOR_TERMS {
        return None;
    }
    let f = cas::to_expr(&cas::factor(&cas::to_atom(e)));
    (f.to_string().len() < e.to_string().len()).then_some(f)
}

/// Sums longer than this are not given to the (superlinear) factorisation.
const FACTOR_TERMS: usize = 8;

/// The factors every term has (a rational content and the powers of common bases,
/// at their smallest exponent) and the sum of what is left of each term; `None` if
/// the terms share nothing but ±1.
fn content(ts: &[Expr]) -> Option<(Vec<Expr>, Expr)> {
    let parts: Vec<((i128, i128), Powers)> = ts
        .iter()
        .map(|t| {
            let Term { coef, factors } = split(t);
            (coef, factors.into_iter().map(power).collect())
        })
        .collect();
    // The rational content; none where the common denominator leaves 128 bits (long
    // decimals multiply up quickly), and then no factoring at all.
    let (num, den) =
        parts.iter().try_fold((0i128, 1i128), |(n, d), ((a, b), _)| Some((gcd(n, a.abs()), lcm(d, *b)?)))?;
    let num = if num == 0 { 1 } else { num };
    let scaled: Vec<i128> = parts.iter().map(|((a, b), _)| (a / num).checked_mul(den / b)).collect::<Option<_>>()?;
    // Bases with a positive exponent in every term, at the smallest.
    let mut common: Vec<(Expr, i128)> = parts[0].1.iter().filter(|(_, k)| *k > 0).cloned().collect();
    for (_, fs) in &parts[1..] {
        common.retain_mut(|(b, k)| match fs.iter().find(|(c, j)| c == b && *j > 0) {
            Some((_, j)) => {
                *k = (*k).min(*j);
                true
            }
            None => false,
        });
    }
    if common.is_empty() && (num, den) == (1, 1) {
        return None;
    }
    let rest: Vec<Expr> = parts
        .iter()
        .zip(scaled)
        .map(|((_, fs), scaled)| {
            // (a/b) / (num/den), exact: den is a multiple of b and num divides a.
            let c = (scaled, 1);
            let mut left: Vec<Expr> = Vec::new();
            for (base, k) in fs {
                let k = k - common.iter().find(|(c, _)| c == base).map_or(0, |(_, j)| *j);
                if k != 0 {
                    left.push(if k == 1 {
                        base.clone()
                    } else {
                        Expr::Pow(Box::new(base.clone()), Box::new(Expr::int(k)))
                    });
                }
            }
            join(c, left)
        })
        .collect();
    let mut fs = vec![Expr::Num(num, den)];
    fs.extend(common.into_iter().map(|(b, k)| if k == 1 { b } else { Expr::Pow(Box::new(b), Box::new(Expr::int(k))) }));
    Some((fs, Expr::Add(rest)))
}

/// The factors of a term as (base, integer exponent).
type Powers = Vec<(Expr, i128)>;

/// A factor as (base, integer exponent).
fn power(f: Expr) -> (Expr, i128) {
    match f {
        Expr::Pow(b, e) => match *e {
            Expr::Num(k, 1) => (*b, k),
            e => (Expr::Pow(b, Box::new(e)), 1),
        },
        f => (f, 1),
    }
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The least common multiple; `None` beyond 128 bits.
fn lcm(a: i128, b: i128) -> Option<i128> {
    (a / gcd(a, b)).checked_mul(b)
}

/// coef · rates as one product.
fn product(coef: Expr, rates: Vec<Expr>) -> Expr {
    let mut fs = match coef {
        Expr::Num(1, 1) if !rates.is_empty() => vec![],
        Expr::Mul(fs) => fs,
        other => vec![other],
    };
    fs.extend(rates);
    if fs.len() == 1 {
        fs.pop().unwrap()
    } else {
        Expr::Mul(fs)
    }
}

/// A term split into its rational coefficient and its other factors.
#[derive(Clone, Debug)]
struct Term {
    coef: (i128, i128),
    factors: Vec<Expr>,
}

fn split(t: &Expr) -> Term {
    match t {
        Expr::Num(n, d) => Term { coef: (*n, *d), factors: vec![] },
        Expr::Mul(fs) => {
            let (coef, rest) = match fs.first() {
                Some(Expr::Num(n, d)) => ((*n, *d), fs[1..].to_vec()),
                _ => ((1, 1), fs.clone()),
            };
            Term { coef, factors: rest }
        }
        other => Term { coef: (1, 1), factors: vec![other.clone()] },
    }
}

fn join(coef: (i128, i128), mut factors: Vec<Expr>) -> Expr {
    factors.insert(0, Expr::Num(coef.0, coef.1));
    Expr::Mul(factors)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Shape {
    SinSq,
    CosSq,
    CosCos,
    SinSin,
    SinCos,
}

/// The trigonometric argument of a factor `sin(x)`, `cos(x)`, `sin(x)^2`, `cos(x)^2`.
fn trig(f: &Expr) -> Option<(&'static str, u8, &Expr)> {
    match f {
        Expr::Fun(Func::Sin, a) => Some(("sin", 1, &a[0])),
        Expr::Fun(Func::Cos, a) => Some(("cos", 1, &a[0])),
        Expr::Pow(b, e) if **e == Expr::int(2) => match trig(b)? {
            (n, 1, x) => Some((n, 2, x)),
            _ => None,
        },
        _ => None,
    }
}

type Key = (Shape, Expr, Expr, Vec<Expr>);

/// Every way a term can take part in a rule: (shape, args, the other factors).
fn candidates(t: &Term) -> Vec<Key> {
    let mut out = Vec::new();
    let rest_without = |skip: &[usize]| -> Vec<Expr> {
        t.factors.iter().enumerate().filter(|(i, _)| !skip.contains(i)).map(|(_, f)| f.clone()).collect()
    };
    for (i, fi) in t.factors.iter().enumerate() {
        match trig(fi) {
            Some(("sin", 2, x)) => out.push((Shape::SinSq, x.clone(), x.clone(), rest_without(&[i]))),
            Some(("cos", 2, x)) => out.push((Shape::CosSq, x.clone(), x.clone(), rest_without(&[i]))),
            Some((ni, 1, x)) => {
                for (j, fj) in t.factors.iter().enumerate().skip(i + 1) {
                    let Some((nj, 1, y)) = trig(fj) else { continue };
                    let rest = rest_without(&[i, j]);
                    let (lo, hi) = if x <= y { (x, y) } else { (y, x) };
                    match (ni, nj) {
                        ("cos", "cos") => out.push((Shape::CosCos, lo.clone(), hi.clone(), rest)),
                        ("sin", "sin") => out.push((Shape::SinSin, lo.clone(), hi.clone(), rest)),
                        ("sin", _) => out.push((Shape::SinCos, x.clone(), y.clone(), rest)),
                        _ => out.push((Shape::SinCos, y.clone(), x.clone(), rest)),
                    }
                }
            }
            _ => {}
        }
    }
    out
}

fn sub(a: &Expr, b: &Expr) -> Expr {
    Expr::Add(vec![a.clone(), Expr::Mul(vec![Expr::int(-1), b.clone()])])
}

fn add(a: &Expr, b: &Expr) -> Expr {
    Expr::Add(vec![a.clone(), b.clone()])
}

/// `f(x)` for `f` = sin or cos, the argument in the computer algebra's normal form
/// (expanded, so `th1 - (th1 + th2)` is `-th2`) and the parity applied where the
/// argument reads negative: `cos(-x) = cos(x)`, `sin(-x) = -sin(x)`. Returns the
/// factor and whether the term's sign flips.
///
/// The normal form is a round trip through the computer algebra; the same few
/// arguments (`phi1 - phi2`, ...) come back for every pair of terms that combines, so
/// each distinct argument is normalised once per thread.
fn trig_of(f: Func, x: &Expr) -> (Expr, bool) {
    thread_local! {
        static NORMAL: std::cell::RefCell<HashMap<Expr, Expr>> = std::cell::RefCell::new(HashMap::new());
    }
    let cached = NORMAL.with(|c| c.borrow().get(x).cloned());
    let arg = cached.unwrap_or_else(|| {
        let arg = cas::to_expr(&cas::expand(&cas::to_atom(x)));
        NORMAL.with(|c| {
            let mut c = c.borrow_mut();
            // A bound on the memory of a long-lived process; the table refills.
            if c.len() >= 1 << 16 {
                c.clear();
            }
            c.insert(x.clone(), arg.clone());
        });
        arg
    });
    let negative = match &arg {
        Expr::Add(ts) => ts.first().is_some_and(Expr::is_negative),
        other => other.is_negative(),
    };
    if arg.is_zero() {
        return (if f == Func::Cos { Expr::int(1) } else { Expr::int(0) }, false);
    }
    if negative {
        (Expr::Fun(f, vec![arg.negated()]), f == Func::Sin)
    } else {
        (Expr::Fun(f, vec![arg]), false)
    }
}

/// The partner a candidate needs, and the combined term if the coefficients fit.
fn partner(k: &Key) -> Option<Key> {
    let (s, x, y, rest) = k;
    let other = match s {
        Shape::SinSq => Shape::CosSq,
        Shape::CosCos => Shape::SinSin,
        Shape::SinCos if x < y => Shape::SinCos,
        _ => return None,
    };
    let (px, py) = if *s == Shape::SinCos { (y.clone(), x.clone()) } else { (x.clone(), y.clone()) };
    Some((other, px, py, rest.clone()))
}

fn combined(k: &Key, c1: (i128, i128), c2: (i128, i128)) -> Option<Expr> {
    let (s, x, y, rest) = k;
    let same = c1 == c2;
    let opposite = c1 == (-c2.0, c2.1);
    let mut factors = rest.clone();
    let (f, arg) = match s {
        Shape::SinSq if same => return Some(join(c1, factors)),
        Shape::CosCos if same => (Func::Cos, sub(x, y)),
        Shape::CosCos if opposite => (Func::Cos, add(x, y)),
        Shape::SinCos if same => (Func::Sin, add(x, y)),
        Shape::SinCos if opposite => (Func::Sin, sub(x, y)),
        _ => return None,
    };
    let (t, flip) = trig_of(f, &arg);
    factors.push(t);
    Some(join(if flip { (-c1.0, c1.1) } else { c1 }, factors))
}

/// One pass of the rules over a sum; `None` if nothing combined.
fn combine_sum(e: &Expr) -> Option<Expr> {
    let Expr::Add(ts) = e else { return None };
    let terms: Vec<Term> = ts.iter().map(split).collect();
    let mut index: BTreeMap<Key, Vec<usize>> = BTreeMap::new();
    for (i, t) in terms.iter().enumerate() {
        for k in candidates(t) {
            index.entry(k).or_default().push(i);
        }
    }
    let mut used = vec![false; terms.len()];
    let mut out: Vec<Expr> = Vec::new();
    for (k, is) in &index {
        let Some(pk) = partner(k) else { continue };
        let Some(js) = index.get(&pk) else { continue };
        for &i in is {
            for &j in js {
                if i == j || used[i] || used[j] {
                    continue;
                }
                if let Some(c) = combined(k, terms[i].coef, terms[j].coef) {
                    used[i] = true;
                    used[j] = true;
                    out.push(c);
                }
            }
        }
    }
    if out.is_empty() {
        return None;
    }
    out.extend(ts.iter().zip(&used).filter(|(_, u)| !**u).map(|(t, _)| t.clone()));
    Some(Expr::Add(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parser::parse;

    fn s(x: &str) -> Expr {
        cas::to_expr(&simplify(&cas::to_atom(&parse(x).unwrap())))
    }

    fn n(x: &str) -> Expr {
        cas::to_expr(&cas::to_atom(&parse(x).unwrap()))
    }

    /// Coefficients whose common denominator leaves 128 bits (1/10²⁰ and 1/3⁴⁰) are not
    /// factored; the lcm overflowed (a panic in debug builds, a wrong factor otherwise).
    #[test]
    fn a_content_beyond_128_bits_is_not_factored() {
        let term = |d: i128, x: &str| Expr::Mul(vec![Expr::Num(1, d), Expr::Sym(x.into())]);
        assert!(content(&[term(10i128.pow(20), "x"), term(3i128.pow(40), "y")]).is_none());
        let (fs, _) = content(&[term(10i128.pow(20), "x"), term(10i128.pow(19), "y")]).unwrap();
        assert_eq!(fs[0], Expr::Num(1, 10i128.pow(20)));
    }

    #[test]
    fn pythagoras() {
        assert_eq!(s("a*sin(x)^2 + a*cos(x)^2 + b"), n("a + b"));
    }

    #[test]
    fn cosine_of_difference_and_sum() {
        assert_eq!(s("m*l*(cos(p)*cos(q) + sin(p)*sin(q))"), n("m*l*cos(p - q)"));
        assert_eq!(s("cos(p)*cos(q) - sin(p)*sin(q)"), n("cos(p + q)"));
    }

    #[test]
    fn sine_of_sum_and_difference() {
        assert_eq!(s("2*sin(p)*cos(q) + 2*cos(p)*sin(q)"), n("2*sin(p + q)"));
        assert_eq!(s("sin(p)*cos(q) - cos(p)*sin(q)"), n("sin(p - q)"));
    }

    #[test]
    fn combined_arguments_are_in_normal_form_with_parity() {
        // Issue 13, defect 2: `cos(th1 - (th1 + th2))` must read `cos(th2)`, and
        // `sin(th1 - (th1 + th2))` must read `-sin(th2)`.
        let c = s("cos(th1)*cos(th1 + th2) + sin(th1)*sin(th1 + th2)");
        assert_eq!(c.to_string(), "cos(th2)");
        let d = s("sin(th1)*cos(th1 + th2) - cos(th1)*sin(th1 + th2)");
        assert_eq!(d.to_string(), "-sin(th2)");
        let e = s("sin(th1 + th2)*cos(th1) - cos(th1 + th2)*sin(th1)");
        assert_eq!(e.to_string(), "sin(th2)");
        let f = s("m*cos(th1 + th2)*cos(th3 - th2) - m*sin(th1 + th2)*sin(th3 - th2)");
        assert_eq!(f.to_string(), "m*cos(th1 + th3)");
    }

    #[test]
    fn unequal_coefficients_are_left_alone() {
        assert_eq!(s("a*cos(p)*cos(q) + b*sin(p)*sin(q)"), n("a*cos(p)*cos(q) + b*sin(p)*sin(q)"));
        assert_eq!(s("2*sin(x)^2 + cos(x)^2"), n("2*sin(x)^2 + cos(x)^2"));
    }

    fn p(x: &str) -> String {
        present(&cas::to_atom(&parse(x).unwrap())).to_string()
    }

    #[test]
    fn the_common_factor_of_a_sum_is_taken_out() {
        assert_eq!(p("l1*l2*m2*cos(x) + l1*l2*m3*cos(x) + l1*l2*m4*cos(x)"), "l1*l2*cos(x)*(m2 + m3 + m4)");
        assert_eq!(p("2*a*b^2*x + 4*a*b*y"), "2*a*b*(b*x + 2*y)");
        assert_eq!(p("a/2 + b/3"), "a/2 + b/3");
        // Grouped by velocities, each coefficient with its own common factor.
        assert_eq!(p("a*b*m1*x_dot^2 + a*b*m2*x_dot^2 + b*x_dot"), "a*b*(m1 + m2)*x_dot^2 + b*x_dot");
        // Taken out only where that prints shorter.
        assert_eq!(p("a*m1 + a*m2"), "a*m1 + a*m2");
    }

    #[test]
    fn nothing_in_common_leaves_the_sum_alone() {
        assert_eq!(p("a + b*c"), "a + b*c");
        assert_eq!(p("-a + b"), "-a + b");
    }

    #[test]
    fn value_is_unchanged() {
        let x = "3*sin(a)*cos(b)*c + 3*cos(a)*sin(b)*c - sin(a)^2*c + 2*cos(a)*cos(b) - 2*sin(a)*sin(b) - c*cos(a)^2";
        let env = |v: &str| match v {
            "a" => Some(0.3),
            "b" => Some(-1.1),
            "c" => Some(2.5),
            _ => None,
        };
        let before = parse(x).unwrap().eval(&env).unwrap();
        let after = s(x).eval(&env).unwrap();
        assert!((before - after).abs() < 1e-12, "{before} vs {after}");
    }
}
