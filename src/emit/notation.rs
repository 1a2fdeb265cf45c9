//! The core that the JSON, Rust and LaTeX expression printers share: the signs of a
//! sum's terms, a term's rational coefficient taken apart into numerator and
//! denominator, and where a sum needs parentheses. Each printer implements
//! [`Notation`] for what differs (literals, how a product and its factors are written,
//! the parentheses) and calls [`top`] for an expression.
//!
//! A term's sign is the sign of its leading numeric coefficient, so a subtracted sum
//! `a + (-1)·(b + c)` prints as `a - (b + c)`: the sum is a factor of the term's
//! magnitude, and factors that are sums are parenthesised by every notation.

use crate::expr::Expr;

/// What a printer writes its own way.
pub trait Notation {
    /// The value 0 (the empty sum).
    fn zero(&self) -> String;

    /// A positive rational p/q standing alone as a term.
    fn number(&self, p: u128, q: u128) -> String {
        self.product(p, q, &[])
    }

    /// The magnitude of a product term, (p/q) · factors with p, q ≥ 1 (the factors
    /// as the tree has them, in its order).
    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String;

    /// A symbol, a function application or π as an operand of a product.
    fn factor(&self, e: &Expr) -> String;

    /// A printed sum in parentheses.
    fn paren(&self, s: &str) -> String {
        format!("({s})")
    }
}

/// Any expression, needing no parentheses around it.
pub fn top<N: Notation + ?Sized>(n: &N, e: &Expr) -> String {
    match e {
        Expr::Add(terms) => sum(n, terms),
        _ => {
            let (neg, mag) = term(n, e);
            if neg {
                format!("-{mag}")
            } else {
                mag
            }
        }
    }
}

/// A sum, with ` - ` before negative terms (never `+ -t`).
pub fn sum<N: Notation + ?Sized>(n: &N, terms: &[Expr]) -> String {
    if terms.is_empty() {
        return n.zero();
    }
    let mut out = String::new();
    for (i, t) in terms.iter().enumerate() {
        let (neg, mag) = term(n, t);
        out.push_str(match (i == 0, neg) {
            (true, false) => "",
            (true, true) => "-",
            (false, false) => " + ",
            (false, true) => " - ",
        });
        out.push_str(&mag);
    }
    out
}

/// The sign of a term and its magnitude, at multiplicative precedence.
pub fn term<N: Notation + ?Sized>(n: &N, e: &Expr) -> (bool, String) {
    match e {
        Expr::Num(p, q) => (*p < 0, n.number(p.unsigned_abs(), q.unsigned_abs())),
        // A tree that was not normalised may have numbers after the first factor
        // (`x*-1*-1`): their signs go into the term's sign too, so that the magnitude
        // a notation prints never carries one.
        Expr::Mul(fs) if fs.iter().skip(1).any(|f| matches!(f, Expr::Num(p, _) if *p < 0)) => {
            let negative = fs.iter().filter(|f| matches!(f, Expr::Num(p, _) if *p < 0)).count() % 2 == 1;
            let abs = |f: &Expr| match f {
                Expr::Num(p, q) => Expr::Num(p.abs(), *q),
                f => f.clone(),
            };
            let (_, mag) = term(n, &Expr::Mul(fs.iter().map(abs).collect()));
            (negative, mag)
        }
        Expr::Mul(fs) => match fs.split_first() {
            Some((Expr::Num(p, q), rest)) => (*p < 0, n.product(p.unsigned_abs(), q.unsigned_abs(), rest)),
            _ => (false, n.product(1, 1, fs)),
        },
        Expr::Pow(..) => (false, n.product(1, 1, std::slice::from_ref(e))),
        Expr::Add(_) => (false, n.paren(&top(n, e))),
        Expr::Sym(_) | Expr::Fun(..) | Expr::Pi => (false, n.factor(e)),
    }
}
