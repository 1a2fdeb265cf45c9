//! Operation count of the generated M and h of the planar n-link pendulum after
//! common-subexpression elimination: `cargo run --example opcount -- 8 12`; `arm7`
//! (or `armN`) counts the serial arm of `generators::arm(N)`, derived on named
//! intermediates: every intermediate that M and h need is counted once, plus the
//! CSE of M and h on top of them; `arm7p` (or `armNpK`) the same arm with joint K
//! prismatic, `generators::arm_prismatic(N, K)` (K = N/2 + 1 when left out).
//!
//! Counting rule (close to SymPy's `count_ops`): a sum of k terms is k − 1 additions or
//! subtractions, a product of k factors k − 1 multiplications or divisions (a numeric
//! coefficient counts as a factor, −1 as a negation), an integer power xⁿ one operation,
//! every function call (sin, cos, sqrt, ...) one; each shared subexpression is counted
//! once, where it is defined.
use eomgen::expr::{Expr, Func};

fn ops(e: &Expr) -> usize {
    match e {
        Expr::Num(..) | Expr::Pi | Expr::Sym(_) => 0,
        Expr::Add(ts) => ts.len() - 1 + ts.iter().map(ops).sum::<usize>(),
        Expr::Mul(fs) => fs.len() - 1 + fs.iter().map(ops).sum::<usize>(),
        Expr::Pow(b, x) => 1 + ops(b) + ops(x),
        Expr::Fun(_, xs) => 1 + xs.iter().map(ops).sum::<usize>(),
    }
}

fn trig_calls(e: &Expr) -> usize {
    match e {
        Expr::Num(..) | Expr::Pi | Expr::Sym(_) => 0,
        Expr::Add(xs) | Expr::Mul(xs) => xs.iter().map(trig_calls).sum(),
        Expr::Pow(b, x) => trig_calls(b) + trig_calls(x),
        Expr::Fun(f, xs) => usize::from(matches!(f, Func::Sin | Func::Cos)) + xs.iter().map(trig_calls).sum::<usize>(),
    }
}

/// The symbols an expression mentions.
fn symbols<'a>(e: &'a Expr, out: &mut Vec<&'a str>) {
    match e {
        Expr::Num(..) | Expr::Pi => {}
        Expr::Sym(s) => out.push(s),
        Expr::Add(xs) | Expr::Mul(xs) | Expr::Fun(_, xs) => xs.iter().for_each(|x| symbols(x, out)),
        Expr::Pow(b, x) => {
            symbols(b, out);
            symbols(x, out);
        }
    }
}

/// `armN` (`None`), or `armNp` / `armNpK` (`Some(K)`).
fn arm_arg(a: &str) -> Option<(usize, Option<usize>)> {
    let rest = a.strip_prefix("arm")?;
    match rest.split_once('p') {
        None => Some((rest.parse().ok()?, None)),
        Some((n, "")) => n.parse().ok().map(|n: usize| (n, Some(n / 2 + 1))),
        Some((n, k)) => Some((n.parse().ok()?, Some(k.parse().ok()?))),
    }
}

fn arm(n: usize, prismatic: Option<usize>) {
    let model = match prismatic {
        None => eomgen::generators::arm(n),
        Some(k) => eomgen::generators::arm_prismatic(n, k),
    };
    let m = eomgen::model::from_str(&model).unwrap();
    let what = match prismatic {
        None => format!("arm n = {n}"),
        Some(k) => format!("arm n = {n}, joint {k} prismatic"),
    };
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
    let doc = eomgen::emit::ir::doc(&d);
    for (label, fast) in [("as derived", false), ("with angle sums expanded (as in rhs)", true)] {
        let mut roots: Vec<Expr> = doc.mass_matrix.iter().flatten().chain(doc.h.iter()).cloned().collect();
        if fast {
            roots = roots.iter().map(eomgen::emit::rust::trig::expand_angle_sums).collect();
        }
        let index: std::collections::HashMap<&str, usize> =
            doc.intermediates.iter().enumerate().map(|(i, (n, _))| (n.as_str(), i)).collect();
        let mut need = vec![false; doc.intermediates.len()];
        let mut stack = Vec::new();
        for r in &roots {
            let mut s = Vec::new();
            symbols(r, &mut s);
            stack.extend(s.into_iter().filter_map(|x| index.get(x).copied()));
        }
        while let Some(i) = stack.pop() {
            if !std::mem::replace(&mut need[i], true) {
                let mut s = Vec::new();
                symbols(&doc.intermediates[i].1, &mut s);
                stack.extend(s.into_iter().filter_map(|x| index.get(x).copied()));
            }
        }
        let used: Vec<&Expr> = doc.intermediates.iter().zip(&need).filter(|(_, k)| **k).map(|((_, e), _)| e).collect();
        let inter: usize = used.iter().map(|e| ops(e)).sum();
        let calls: usize = used.iter().map(|e| trig_calls(e)).sum();
        let shared = eomgen::emit::rust::cse(&roots, &|i| format!("x{i}"));
        let after: usize = shared.defs.iter().chain(&shared.roots).map(ops).sum();
        eprintln!(
            "{what} ({label}): {} intermediates, {inter} operations ({calls} sin/cos calls), \
             M and h on them {after} after CSE: {} in all",
            used.len(),
            inter + after
        );
    }
}

fn main() {
    for a in std::env::args().skip(1) {
        if let Some((n, prismatic)) = arm_arg(&a) {
            arm(n, prismatic);
        }
    }
    for n in std::env::args().skip(1).filter_map(|a| a.parse::<usize>().ok()) {
        let m = eomgen::model::from_str(&eomgen::generators::planar_pendulum(n)).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
        let doc = eomgen::emit::ir::doc(&d);
        let roots: Vec<Expr> = doc.mass_matrix.iter().flatten().chain(doc.h.iter()).cloned().collect();
        let raw: usize = roots.iter().map(ops).sum();
        let shared = eomgen::emit::rust::cse(&roots, &|i| format!("x{i}"));
        let after: usize = shared.defs.iter().chain(&shared.roots).map(ops).sum();
        // As `rhs` computes them: sines and cosines of angle differences expanded.
        let fast: Vec<Expr> = roots.iter().map(eomgen::emit::rust::trig::expand_angle_sums).collect();
        let shared_fast = eomgen::emit::rust::cse(&fast, &|i| format!("x{i}"));
        let after_fast: usize = shared_fast.defs.iter().chain(&shared_fast.roots).map(ops).sum();
        let calls = |es: &[Expr]| es.iter().map(trig_calls).sum::<usize>();
        eprintln!(
            "n = {n}: M and h {raw} operations as derived, {after} after CSE ({} sin/cos calls); \
             with angle sums expanded (as in rhs) {after_fast} ({} sin/cos calls)",
            calls(&[shared.defs.clone(), shared.roots.clone()].concat()),
            calls(&[shared_fast.defs.clone(), shared_fast.roots.clone()].concat()),
        );
    }
}
