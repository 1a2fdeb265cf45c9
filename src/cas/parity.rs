//! Odd and even: `sin(-x) = -sin(x)`, `cos(-x) = cos(x)` (and so `tan(-x) = -tan(x)`,
//! tan being carried as sin/cos), applied wherever a sine or cosine is built, so that
//! `cos(l)*sin(-l) + cos(-l)*sin(l)` is `-cos(l)*sin(l) + cos(l)*sin(l)` = 0 by the
//! computer algebra's own cancellation (issue 24, item 4).
//!
//! "Negative" is a canonical sign, decided on the printer tree's canonical form (as
//! printed, and independent of Symbolica's symbol-creation order): a negative number,
//! a product with a negative numeric coefficient, a sum whose first term in the
//! canonical order is one. So `sin(b - a)` (canonically `-a + b`) becomes `-sin(a - b)` and both
//! spellings meet. Where that rule cannot tell x from −x (odd powers of sums, whose
//! signs the canonical form moves around), the smaller canonical tree of the two is the
//! non-negative one; either way exactly one of x and −x is negative, for x ≠ 0.

use std::cell::RefCell;
use std::collections::HashMap;

use symbolica::atom::{Atom, AtomCore, AtomView, FunctionBuilder, Symbol};

use crate::expr::Expr;

/// Whether the argument of a sine or cosine has the negative canonical sign.
pub(super) fn negative(x: &Atom) -> bool {
    match x.as_view() {
        AtomView::Var(_) => false,
        // A function or a power is a positive term (odd powers of sums aside).
        AtomView::Fun(_) => false,
        _ => cached(x),
    }
}

thread_local! {
    /// The sign of each distinct argument: the same few (`-lam`, `phi1 - phi2`) come
    /// back for every term.
    static SIGNS: RefCell<HashMap<Atom, bool>> = RefCell::new(HashMap::new());
}

fn cached(x: &Atom) -> bool {
    if let Some(s) = SIGNS.with(|c| c.borrow().get(x).copied()) {
        return s;
    }
    let neg = minus(x);
    let (e, m) = (super::to_expr(x), super::to_expr(&neg));
    let s = match (leads_negative(&e), leads_negative(&m)) {
        (a, b) if a != b => a,
        // Undecided by the leading sign: the smaller tree is the representative.
        _ => m < e,
    };
    SIGNS.with(|c| {
        let mut c = c.borrow_mut();
        // A bound on the memory of a long-lived process; the table refills.
        if c.len() >= 1 << 16 {
            c.clear();
        }
        // Only x: −(−x) need not be the atom x (Symbolica keeps `-(a + b)` as a
        // product), and the sign of another atom is its own decision.
        c.insert(x.clone(), s);
    });
    s
}

/// −x, a sum negated term by term: Symbolica keeps `-(a - b)` as a product with the
/// sum, another atom than `-a + b`, so `sin` of the one would not cancel `sin` of the
/// other.
pub(super) fn minus(x: &Atom) -> Atom {
    let m = match x.as_view() {
        AtomView::Add(s) => super::sum(s.iter().map(|t| -t.to_owned()).collect()),
        _ => -x,
    };
    // −(2*(a + b)) is −2*(a + b), another product of a number and a sum.
    distributed(&m).unwrap_or(m)
}

/// The argument with every number times a sum multiplied out (`-(a - b)` as
/// `-a + b`, also as a term of a sum: Symbolica keeps such products), so that equal
/// arguments are equal atoms and the canonical form's first term is the sum's own;
/// `None` where there is none.
pub(super) fn distributed(x: &Atom) -> Option<Atom> {
    match x.as_view() {
        AtomView::Mul(m) if number_times_sum(x.as_view()) => {
            let fs: Vec<AtomView<'_>> = m.iter().collect();
            let (c, s) = match fs.as_slice() {
                [c @ AtomView::Num(_), AtomView::Add(s)] | [AtomView::Add(s), c @ AtomView::Num(_)] => {
                    (c.to_owned(), s)
                }
                _ => return None,
            };
            Some(super::sum(
                s.iter()
                    .map(|t| {
                        let ct = &c * t.to_owned();
                        distributed(&ct).unwrap_or(ct)
                    })
                    .collect(),
            ))
        }
        AtomView::Add(s) => {
            if !s.iter().any(number_times_sum) {
                return None;
            }
            Some(super::sum(
                s.iter()
                    .map(|t| {
                        let t = t.to_owned();
                        distributed(&t).unwrap_or(t)
                    })
                    .collect(),
            ))
        }
        _ => None,
    }
}

fn number_times_sum(v: AtomView<'_>) -> bool {
    let AtomView::Mul(m) = v else { return false };
    m.get_nargs() == 2
        && m.iter().any(|f| matches!(f, AtomView::Num(_)))
        && m.iter().any(|f| matches!(f, AtomView::Add(_)))
}

/// The leading-sign rule on a canonical tree.
fn leads_negative(e: &Expr) -> bool {
    match e {
        Expr::Add(ts) => ts.first().is_some_and(Expr::is_negative),
        other => other.is_negative(),
    }
}

/// `a` with every sine and cosine of a negative argument rewritten by parity (after a
/// substitution, which can make `sin(q1 - q2)` into `sin(-q2)`), each as `to_atom`
/// would build it; `a` itself, not rebuilt, where there is none.
pub fn parity(a: &Atom) -> Atom {
    // A read-only look first: most atoms have nothing to rewrite, and the walk that
    // rebuilds allocates at every node.
    if !needs(a.as_view()) {
        return a.clone();
    }
    walk(a.as_view()).unwrap_or_else(|| a.clone())
}

/// Whether [`walk`] would rewrite something.
fn needs(v: AtomView<'_>) -> bool {
    match v {
        AtomView::Num(_) | AtomView::Var(_) => false,
        AtomView::Fun(f) => {
            let s = f.get_symbol();
            if (s == Symbol::SIN || s == Symbol::COS) && f.iter().next().is_some_and(|x| needs_sign(x)) {
                return true;
            }
            f.iter().any(needs)
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            needs(b) || needs(e)
        }
        AtomView::Mul(m) => m.iter().any(needs),
        AtomView::Add(s) => s.iter().any(needs),
    }
}

/// Whether a sine's or cosine's argument is negative or has a number times a sum.
fn needs_sign(x: AtomView<'_>) -> bool {
    match x {
        AtomView::Var(_) | AtomView::Fun(_) => false,
        _ => {
            let x = x.to_owned();
            negative(&x) || distributed(&x).is_some()
        }
    }
}

/// The rewritten subtree, `None` if it is unchanged.
fn walk(v: AtomView<'_>) -> Option<Atom> {
    match v {
        AtomView::Num(_) | AtomView::Var(_) => None,
        AtomView::Fun(f) => {
            let s = f.get_symbol();
            let args: Vec<AtomView<'_>> = f.iter().collect();
            let new: Vec<Option<Atom>> = args.iter().map(|x| walk(*x)).collect();
            if s == Symbol::SIN || s == Symbol::COS {
                let x = new.into_iter().next().flatten();
                let changed = x.is_some();
                let x = x.unwrap_or_else(|| args[0].to_owned());
                // The argument's sign and its products of numbers and sums as at
                // construction (where also the shifts by π/2 apply: `cos(pi - x)` is
                // left as it is, `cos(x - pi)` becomes `-cos(x)`).
                if !(changed || negative(&x) || distributed(&x).is_some()) {
                    return None;
                }
                let t = super::trig(s == Symbol::SIN, &x);
                return (changed || t.as_view() != v).then_some(t);
            }
            if new.iter().all(Option::is_none) {
                return None;
            }
            let b = args.iter().zip(new).fold(FunctionBuilder::new(s), |b, (x, n)| match n {
                Some(n) => b.add_arg(&n),
                None => b.add_arg(*x),
            });
            Some(b.finish())
        }
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            let (nb, ne) = (walk(b), walk(e));
            if nb.is_none() && ne.is_none() {
                return None;
            }
            Some(nb.unwrap_or_else(|| b.to_owned()).pow(ne.unwrap_or_else(|| e.to_owned())))
        }
        AtomView::Mul(m) => rebuild(m.iter(), |parts| parts.into_iter().fold(Atom::num(1), |acc, x| acc * x)),
        AtomView::Add(s) => rebuild(s.iter(), super::sum),
    }
}

/// A product or sum with its changed operands, `None` if none changed.
fn rebuild<'a>(ops: impl Iterator<Item = AtomView<'a>>, join: impl Fn(Vec<Atom>) -> Atom) -> Option<Atom> {
    let ops: Vec<AtomView<'a>> = ops.collect();
    let new: Vec<Option<Atom>> = ops.iter().map(|x| walk(*x)).collect();
    if new.iter().all(Option::is_none) {
        return None;
    }
    let parts: Vec<Atom> = ops.iter().zip(new).map(|(x, n)| n.unwrap_or_else(|| x.to_owned())).collect();
    Some(join(parts))
}
