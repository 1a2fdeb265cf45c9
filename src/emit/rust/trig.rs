//! A rewrite for fast generated code: the sine and cosine of a sum or difference of
//! two symbols, `cos(phi1 - phi2)`, in terms of the symbols' own sines and cosines,
//! `cos(phi1)*cos(phi2) + sin(phi1)*sin(phi2)`.
//!
//! A chain's M and h hold such a term for every pair of coordinates, f(f − 1) calls of
//! `sin` or `cos`; rewritten, the common-subexpression pass leaves 2f calls and a few
//! multiplications per pair. The symbolic outputs keep the compact form; only the
//! generated `rhs` uses this one.

use crate::expr::{Expr, Func};

/// `e` with every `sin(±a ± b)` and `cos(±a ± b)` of symbols a, b expanded.
pub fn expand_angle_sums(e: &Expr) -> Expr {
    let e = match e {
        Expr::Add(xs) => Expr::Add(xs.iter().map(expand_angle_sums).collect()),
        Expr::Mul(xs) => Expr::Mul(xs.iter().map(expand_angle_sums).collect()),
        Expr::Pow(b, x) => Expr::Pow(Box::new(expand_angle_sums(b)), Box::new(expand_angle_sums(x))),
        Expr::Fun(f, xs) => Expr::Fun(*f, xs.iter().map(expand_angle_sums).collect()),
        leaf => return leaf.clone(),
    };
    let Expr::Fun(f, xs) = &e else { return e };
    let [Expr::Add(terms)] = xs.as_slice() else { return e };
    let ([x, y], true) = (terms.as_slice(), matches!(f, Func::Sin | Func::Cos)) else { return e };
    let (Some(x), Some(y)) = (signed_symbol(x), signed_symbol(y)) else { return e };
    if *f == Func::Cos {
        // cos(x + y) = cos x cos y − sin x sin y
        sum(product(1, &[cos(&x), cos(&y)]), product(-x.0 * y.0, &[sin(&x), sin(&y)]))
    } else {
        // sin(x + y) = sin x cos y + cos x sin y
        sum(product(x.0, &[sin(&x), cos(&y)]), product(y.0, &[cos(&x), sin(&y)]))
    }
}

/// ±a as (sign, a).
fn signed_symbol(t: &Expr) -> Option<(i128, Expr)> {
    match t {
        Expr::Sym(_) => Some((1, t.clone())),
        Expr::Mul(fs) => match fs.as_slice() {
            [Expr::Num(-1, 1), s @ Expr::Sym(_)] => Some((-1, s.clone())),
            _ => None,
        },
        _ => None,
    }
}

fn sin(x: &(i128, Expr)) -> Expr {
    Expr::Fun(Func::Sin, vec![x.1.clone()])
}

fn cos(x: &(i128, Expr)) -> Expr {
    Expr::Fun(Func::Cos, vec![x.1.clone()])
}

/// sign · f₁ · f₂, with the sign as the leading numeric factor.
fn product(sign: i128, fs: &[Expr]) -> Expr {
    let mut v = if sign < 0 { vec![Expr::int(-1)] } else { vec![] };
    v.extend(fs.iter().cloned());
    Expr::Mul(v)
}

fn sum(a: Expr, b: Expr) -> Expr {
    Expr::Add(vec![a, b])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parser::parse;

    fn check(src: &str) {
        let e = parse(src).unwrap();
        let x = expand_angle_sums(&e);
        for (a, b) in [(0.3, -1.1), (2.0, 0.7), (-0.4, -2.9)] {
            let env = |s: &str| match s {
                "a" => Some(a),
                "b" => Some(b),
                "c" => Some(0.5),
                _ => None,
            };
            let (u, v) = (e.eval(&env).unwrap(), x.eval(&env).unwrap());
            assert!((u - v).abs() < 1e-14, "{src}: {u} vs {x} = {v}");
        }
    }

    #[test]
    fn sums_and_differences_of_two_symbols_expand_with_the_same_value() {
        for src in ["cos(a - b)", "cos(a + b)", "sin(a - b)", "sin(a + b)", "sin(-a - b)", "cos(-a + b)"] {
            check(src);
            let x = expand_angle_sums(&parse(src).unwrap());
            assert!(!has_sum_argument(&x), "{src} → {x}");
        }
        check("c*cos(a - b)^2 + sin(a + b)*cos(a)");
    }

    fn has_sum_argument(e: &Expr) -> bool {
        match e {
            Expr::Fun(_, xs) => xs.iter().any(|x| matches!(x, Expr::Add(_)) || has_sum_argument(x)),
            Expr::Add(xs) | Expr::Mul(xs) => xs.iter().any(has_sum_argument),
            Expr::Pow(b, x) => has_sum_argument(b) || has_sum_argument(x),
            _ => false,
        }
    }

    #[test]
    fn other_arguments_are_left_alone() {
        for src in ["cos(a)", "sin(2*a - b)", "cos(a + b + c)", "sin(a*b + c)", "exp(a + b)"] {
            let e = parse(src).unwrap();
            assert_eq!(expand_angle_sums(&e), e, "{src}");
        }
    }
}
