//! The printer for the model's own expression syntax (used in JSON output and
//! messages): every string it writes parses back with eomgen's own parser (the model reader's) to the
//! same value.
//!
//! Conventions: the numeric coefficient first (`2*m*l`), quotients as one fraction
//! (`m*l^2/2`, `-3*a/(4*b)`), `sqrt(x)` for `x^(1/2)`, `exp(x)` not `𝑒^x`, negative
//! terms as ` - `, parentheses only where precedence needs them.

use crate::emit::notation::{self, Notation};
use crate::expr::Expr;

/// Prints an expression in the model syntax.
pub fn print(e: &Expr) -> String {
    notation::top(&Syntax, e)
}

/// The model syntax as a [`Notation`]: signs, sums and term coefficients come from
/// the shared core; products, powers and atoms are written here.
struct Syntax;

impl Notation for Syntax {
    fn zero(&self) -> String {
        "0".to_string()
    }

    fn number(&self, p: u128, q: u128) -> String {
        if q == 1 {
            p.to_string()
        } else {
            format!("{p}/{q}")
        }
    }

    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String {
        let mut fs = Vec::with_capacity(factors.len() + 1);
        if (p, q) != (1, 1) {
            // p, q come from an i128 rational.
            fs.push(Expr::Num(p as i128, q as i128));
        }
        fs.extend_from_slice(factors);
        product(&fs)
    }

    fn factor(&self, e: &Expr) -> String {
        factor(e)
    }
}

/// Splits a product into (sign, numerator factors, denominator factors), the rational
/// coefficient's parts included as numbers.
pub fn fraction(fs: &[Expr]) -> (bool, Vec<Expr>, Vec<Expr>) {
    let mut negative = false;
    let (mut num, mut den) = (Vec::new(), Vec::new());
    for f in fs {
        match f {
            Expr::Num(n, d) => {
                negative ^= *n < 0;
                if n.abs() != 1 {
                    num.push(Expr::Num(n.abs(), 1));
                }
                if *d != 1 {
                    den.push(Expr::Num(*d, 1));
                }
            }
            Expr::Pow(b, e) => match **e {
                Expr::Num(k, d) if k < 0 => {
                    let inv = if (k, d) == (-1, 1) {
                        (**b).clone()
                    } else {
                        Expr::Pow(b.clone(), Box::new(Expr::Num(-k, d)))
                    };
                    den.push(inv);
                }
                _ => num.push(f.clone()),
            },
            _ => num.push(f.clone()),
        }
    }
    (negative, num, den)
}

fn product(fs: &[Expr]) -> String {
    let mut fs = fs.to_vec();
    fs.sort_by_key(Expr::factor_rank);
    let (negative, num, den) = fraction(&fs);
    let factors = |xs: &[Expr]| xs.iter().map(factor).collect::<Vec<_>>().join("*");
    let top = if num.is_empty() { "1".to_string() } else { factors(&num) };
    let mut out = if negative { format!("-{top}") } else { top };
    match den.len() {
        0 => {}
        1 => out = format!("{out}/{}", factor(&den[0])),
        _ => out = format!("{out}/({})", factors(&den)),
    }
    out
}

/// An operand of `*` and `/`: sums, products, fractions and negative numbers in
/// parentheses; atoms, functions and powers as they are.
fn factor(e: &Expr) -> String {
    match e {
        Expr::Add(_) | Expr::Mul(_) => format!("({})", print(e)),
        // A fraction or a negative number inside a product (only in trees that were
        // not normalised, e.g. `1/.1*E`): `E/(1/10)`, not `E/1/10`.
        Expr::Num(n, d) if *d != 1 || *n < 0 => format!("({})", print(e)),
        Expr::Num(n, _) => n.to_string(),
        Expr::Pi => "pi".to_string(),
        Expr::Sym(s) => s.clone(),
        Expr::Fun(f, xs) => format!("{f}({})", xs.iter().map(print).collect::<Vec<_>>().join(", ")),
        Expr::Pow(..) => power(e),
    }
}

fn power(e: &Expr) -> String {
    let Expr::Pow(b, x) = e else { unreachable!() };
    if **x == Expr::Num(1, 2) {
        return format!("sqrt({})", print(b));
    }
    if let Expr::Num(k, d) = **x {
        if k < 0 {
            return product(std::slice::from_ref(e));
        }
        let base = base(b);
        return if d == 1 { format!("{base}^{k}") } else { format!("{base}^({k}/{d})") };
    }
    let exp = match **x {
        Expr::Sym(_) | Expr::Fun(..) | Expr::Pi => factor(x),
        _ => format!("({})", print(x)),
    };
    format!("{}^{exp}", base(b))
}

fn base(b: &Expr) -> String {
    match b {
        Expr::Sym(_) | Expr::Fun(..) | Expr::Pi => factor(b),
        Expr::Num(n, 1) if *n >= 0 => factor(b),
        _ => format!("({})", print(b)),
    }
}

impl std::fmt::Display for Expr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&print(self))
    }
}

impl Expr {
    /// The model-syntax string (as written into JSON output).
    pub fn to_json(&self) -> String {
        print(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cas;
    use crate::parser::parse;

    /// Normal form of a string, printed.
    fn p(s: &str) -> String {
        print(&cas::to_expr(&cas::to_atom(&parse(s).unwrap())))
    }

    macro_rules! case {
        ($name:ident, $input:expr, $expected:expr) => {
            #[test]
            fn $name() {
                let out = p($input);
                assert_eq!(out, $expected);
                // And it parses back to the same value.
                assert_eq!(p(&out), out);
            }
        };
    }

    case!(negated_power, "-x^2", "-x^2");
    case!(power_of_negative, "(-x)^2", "x^2");
    case!(power_of_sum, "(a+b)^2", "(a + b)^2");
    case!(inverse, "x^-1", "1/x");
    case!(inverse_square, "a/x^2", "a/x^2");
    case!(rational, "1/2*m*l^2", "l^2*m/2");
    case!(negative_rational, "-3/4*a/b", "-3*a/(4*b)");
    case!(quotient_by_sum, "a/(b+c)", "a/(b + c)");
    case!(sqrt_of_sum, "sqrt(a+b)", "sqrt(a + b)");
    case!(inverse_sqrt, "1/sqrt(x)", "1/sqrt(x)");
    case!(three_halves, "x^(3/2)", "x^(3/2)");
    case!(symbolic_exponent, "x^(a+b)", "x^(a + b)");
    case!(function_of_sum, "sin(a - b)", "sin(a - b)");
    case!(exp_is_exp, "exp(x)", "exp(x)");
    case!(negative_number_base, "(-2)^x", "(-2)^x");

    #[test]
    fn two_negative_numbers_in_a_raw_product_cancel() {
        // Found by tests/fuzz_derive.rs: the parser's raw tree of `x*-1*-1` printed as `-x`.
        assert_eq!(print(&parse("x*-1*-1").unwrap()), "x");
        assert_eq!(print(&parse("-2*x*-3").unwrap()), "2*3*x");
    }

    #[test]
    fn a_subtracted_sum_keeps_its_parentheses() {
        // Issue 13, defect 1: the tree `a + (-1)*(b + c)` was printed `a - b + c`.
        use crate::expr::build::*;
        let b_c = add(vec![s("b"), s("c")]);
        assert_eq!(print(&add(vec![s("a"), neg(b_c.clone())])), "a - (b + c)");
        assert_eq!(print(&add(vec![neg(b_c.clone()), s("a")])), "-(b + c) + a");
        assert_eq!(print(&add(vec![s("a"), mul(vec![n(-2), b_c.clone()])])), "a - 2*(b + c)");
        assert_eq!(print(&fun("sin", add(vec![s("a"), neg(b_c)]))), "sin(a - (b + c))");
        // And the normal form of such a difference prints what it means.
        assert_eq!(p("a - (b + c)*d"), "a - d*(b + c)");
    }

    #[test]
    fn fractions_inside_unnormalised_products_keep_parentheses() {
        // Found by the fuzz suite: the parser's raw tree of `1/.1*E`.
        let raw = parse("1/.1*E").unwrap();
        assert_eq!(print(&raw), "E/(1/10)");
    }
}
