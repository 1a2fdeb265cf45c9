//! Operation count of the generated M and h of the planar n-link pendulum after
//! common-subexpression elimination: `cargo run --example opcount -- 8 12`.
//!
//! Counting rule (close to SymPy's `count_ops`): a sum of k terms is k − 1 additions or
//! subtractions, a product of k factors k − 1 multiplications or divisions (a numeric
//! coefficient counts as a factor, −1 as a negation), an integer power xⁿ one operation,
//! every function call (sin, cos, sqrt, ...) one; each shared subexpression is counted
//! once, where it is defined.
use eomgen::expr::Expr;

fn ops(e: &Expr) -> usize {
    match e {
        Expr::Num(..) | Expr::Sym(_) => 0,
        Expr::Add(ts) => ts.len() - 1 + ts.iter().map(ops).sum::<usize>(),
        Expr::Mul(fs) => fs.len() - 1 + fs.iter().map(ops).sum::<usize>(),
        Expr::Pow(b, x) => 1 + ops(b) + ops(x),
        Expr::Fun(_, xs) => 1 + xs.iter().map(ops).sum::<usize>(),
    }
}

fn main() {
    for n in std::env::args().skip(1).filter_map(|a| a.parse::<usize>().ok()) {
        let m = eomgen::model::from_str(&eomgen::generators::planar_pendulum(n)).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default(), &mut |_| {}).unwrap();
        let doc = eomgen::emit::ir::doc(&d);
        let roots: Vec<Expr> = doc.mass_matrix.iter().flatten().chain(doc.h.iter()).cloned().collect();
        let raw: usize = roots.iter().map(ops).sum();
        let shared = eomgen::emit::rust::cse(&roots, &|i| format!("x{i}"));
        let after: usize = shared.defs.iter().chain(&shared.roots).map(ops).sum();
        eprintln!(
            "n = {n}: M and h {raw} operations as derived, {after} after CSE ({} shared subexpressions)",
            shared.defs.len()
        );
    }
}
