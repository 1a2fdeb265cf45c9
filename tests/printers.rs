//! Property tests of the expression printers (issue 13): random expression trees,
//! normalised by the computer algebra and not, printed and evaluated again.
//!
//! - JSON (model syntax): printed, parsed back with the model parser, and compared with
//!   the tree's own value at random points (relative 1e-12);
//! - Rust: every printed tree goes into one generated program, compiled once with
//!   `rustc -D warnings` and run; its values are compared with the tree's own;
//! - LaTeX: printed, read back by the independent evaluator `common::latex_eval`, and
//!   compared with the tree's own value (1e-12);
//! - signs out of trigonometric arguments (issue 24): the normal form, `cas::parity` of
//!   raw atoms and the simplifier keep the value (1e-12), print no `sin(-` or `cos(-`
//!   and are fixed points of `cas::parity`.
//!
//! The trees contain what the derivation makes and what broke the printers before:
//! `Mul(-1, Add)`, nested negations, fractions of sums, powers of negative bases,
//! functions of sums and differences, `pi`, and every function of the language.

use std::collections::BTreeSet;
use std::process::Command;

use eomgen::cas;
use eomgen::emit::json::syntax as json_expr;
use eomgen::emit::latex::expr::{latex, latex_symbol};
use eomgen::emit::rust::expr::{rust, rust_ident};
use eomgen::expr::{Expr, Func};
use eomgen::parser;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRng, TestRunner};

mod common;

const SYMBOLS: [&str; 4] = ["a", "b", "phi1", "x_dot"];

fn leaf() -> impl Strategy<Value = Expr> {
    prop_oneof![
        (-5i128..6, 1i128..5).prop_map(|(n, d)| {
            let g = parser::gcd(n, d);
            Expr::Num(n / g, d / g)
        }),
        proptest::sample::select(SYMBOLS.to_vec()).prop_map(Expr::sym),
        Just(Expr::Pi),
    ]
}

/// Trees kept well inside the domains of the functions: the arguments of `asin`,
/// `acos`, `log` and non-integer powers are made safe by construction.
fn tree() -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(4, 24, 3, |inner| {
        let neg = |e: Expr| Expr::Mul(vec![Expr::int(-1), e]);
        prop_oneof![
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::Add),
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::Mul),
            // a - (b + c): the subtracted sum.
            (inner.clone(), inner.clone(), inner.clone())
                .prop_map(move |(a, b, c)| Expr::Add(vec![a, neg(Expr::Add(vec![b, c]))])),
            // Nested negations.
            inner.clone().prop_map(move |e| neg(neg(e))),
            // A fraction of sums: (a + b) / (c^2 + 1).
            (inner.clone(), inner.clone(), inner.clone()).prop_map(|(a, b, c)| {
                let den = Expr::Add(vec![Expr::Pow(Box::new(c), Box::new(Expr::int(2))), Expr::int(1)]);
                Expr::Mul(vec![Expr::Add(vec![a, b]), Expr::Pow(Box::new(den), Box::new(Expr::int(-1)))])
            }),
            // Integer powers, of negative bases too.
            (inner.clone(), -3i128..4).prop_map(|(b, k)| Expr::Pow(Box::new(b), Box::new(Expr::int(k)))),
            (inner.clone(), 1i128..4).prop_map(move |(b, k)| Expr::Pow(Box::new(neg(b)), Box::new(Expr::int(k)))),
            // sqrt and x^(3/2) of a positive base: b^2 + 1.
            (inner.clone(), prop_oneof![Just((1, 2)), Just((3, 2)), Just((-1, 2))]).prop_map(|(b, (p, q))| {
                let base = Expr::Add(vec![Expr::Pow(Box::new(b), Box::new(Expr::int(2))), Expr::int(1)]);
                Expr::Pow(Box::new(base), Box::new(Expr::Num(p, q)))
            }),
            // Functions of sums and differences.
            (proptest::sample::select(vec![Func::Sin, Func::Cos, Func::Tan, Func::Abs, Func::Sign]), inner.clone())
                .prop_map(|(f, x)| Expr::Fun(f, vec![x])),
            (inner.clone(), inner.clone())
                .prop_map(move |(x, y)| { Expr::Fun(Func::Cos, vec![Expr::Add(vec![x, neg(y)])]) }),
            // exp and log of bounded arguments, asin/acos of sin, atan2.
            inner.clone().prop_map(|x| Expr::Fun(Func::Exp, vec![Expr::Fun(Func::Sin, vec![x])])),
            inner.clone().prop_map(|x| {
                let pos = Expr::Add(vec![Expr::Pow(Box::new(x), Box::new(Expr::int(2))), Expr::int(1)]);
                Expr::Fun(Func::Log, vec![pos])
            }),
            (proptest::sample::select(vec![Func::Asin, Func::Acos]), inner.clone()).prop_map(|(f, x)| {
                let s = Expr::Mul(vec![Expr::Num(1, 2), Expr::Fun(Func::Sin, vec![x])]);
                Expr::Fun(f, vec![s])
            }),
            (inner.clone(), inner).prop_map(|(y, x)| Expr::Fun(Func::Atan2, vec![y, x])),
        ]
    })
}

/// The values of the symbols at one random point.
fn point(seed: u64) -> impl Fn(&str) -> Option<f64> {
    move |s: &str| {
        let h = s.bytes().fold(seed ^ 0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        SYMBOLS.contains(&s).then(|| -2.0 + 4.0 * ((h >> 11) as f64 / (1u64 << 53) as f64))
    }
}

/// Whether `a` and `b` agree to 1e-12 (relative, or absolute near zero), or both are
/// not finite.
fn agree(a: f64, b: f64) -> bool {
    if !a.is_finite() || !b.is_finite() {
        return a.is_finite() == b.is_finite();
    }
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Whether the tree is tame enough at the point to compare values: finite and of
/// moderate size, and no `sign` or `abs` argument so close to 0 that rounding could
/// flip it.
fn comparable(e: &Expr, env: &dyn Fn(&str) -> Option<f64>) -> bool {
    let Ok(v) = e.eval(env) else { return false };
    if !v.is_finite() || v.abs() > 1e6 {
        return false;
    }
    match e {
        Expr::Fun(Func::Sign | Func::Abs, xs) => {
            xs[0].eval(env).is_ok_and(|x| x.abs() > 1e-6) && comparable(&xs[0], env)
        }
        // Near the negative x axis atan2 jumps by 2π (and -0.0 and 0.0 differ there).
        Expr::Fun(Func::Atan2, xs) => {
            xs.iter().all(|x| comparable(x, env)) && xs[0].eval(env).is_ok_and(|y| y.abs() > 1e-6)
        }
        Expr::Fun(_, xs) | Expr::Add(xs) | Expr::Mul(xs) => xs.iter().all(|x| comparable(x, env)),
        Expr::Pow(b, x) => comparable(b, env) && comparable(x, env),
        _ => true,
    }
}

fn check_json(e: &Expr) -> Result<(), TestCaseError> {
    let text = json_expr::print(e);
    let back = parser::parse(&text).map_err(|err| TestCaseError::fail(format!("`{text}` does not parse: {err:?}")))?;
    for seed in 0..4 {
        let env = point(seed);
        if !comparable(e, &env) {
            continue;
        }
        let (want, got) = (e.eval(&env).unwrap(), back.eval(&env).unwrap());
        prop_assert!(agree(want, got), "{e:?}\nprinted `{text}`: {want} vs {got}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 400, failure_persistence: None, rng_seed: RngSeed::Fixed(13), ..Config::default() })]

    /// Raw trees, as the parser and the rewriters build them.
    #[test]
    fn json_printer_round_trips_raw_trees(e in tree()) {
        check_json(&e)?;
    }
}

proptest! {
    #![proptest_config(Config { cases: 150, failure_persistence: None, rng_seed: RngSeed::Fixed(13), ..Config::default() })]

    /// Trees in the computer algebra's normal form (as every output is printed).
    #[test]
    fn json_printer_round_trips_normalised_trees(e in tree()) {
        prop_assume!(!exp_of_log(&e));
        let n = cas::to_expr(&cas::to_atom(&e));
        // The normal form has the value of the tree.
        for seed in 0..4 {
            let env = point(seed);
            if comparable(&e, &env) && comparable(&n, &env) {
                let (a, b) = (e.eval(&env).unwrap(), n.eval(&env).unwrap());
                prop_assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "{e:?} → {n}: {a} vs {b}");
            }
        }
        check_json(&n)?;
    }
}

/// Whether `exp` is applied to something with a `log` in it: Symbolica 3.0.0's normal
/// form of such a power is wrong (found by this test: `exp(sin(log(2)))` becomes `0`,
/// and `𝑒^sin(log(2))` prints as another atom), so those trees are not sent to it.
fn exp_of_log(e: &Expr) -> bool {
    fn has_log(e: &Expr) -> bool {
        match e {
            Expr::Fun(Func::Log, _) => true,
            Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().any(has_log),
            Expr::Pow(b, x) => has_log(b) || has_log(x),
            _ => false,
        }
    }
    match e {
        Expr::Fun(Func::Exp, v) => v.iter().any(has_log) || v.iter().any(exp_of_log),
        Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().any(exp_of_log),
        Expr::Pow(b, x) => exp_of_log(b) || exp_of_log(x),
        _ => false,
    }
}

fn symbols(e: &Expr, out: &mut BTreeSet<String>) {
    match e {
        Expr::Sym(s) => {
            out.insert(s.clone());
        }
        Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().for_each(|t| symbols(t, out)),
        Expr::Pow(b, x) => {
            symbols(b, out);
            symbols(x, out);
        }
        Expr::Num(..) | Expr::Pi => {}
    }
}

/// Random trees (raw and normalised), printed as Rust functions into one program,
/// compiled once and run; each value must be the tree's own.
#[test]
fn rust_printer_agrees_with_evaluation_on_random_trees() {
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]));
    let strategy = tree();
    let mut cases: Vec<(Expr, u64)> = Vec::new();
    while cases.len() < 300 {
        let e = strategy.new_tree(&mut runner).unwrap().current();
        let e = if cases.len().is_multiple_of(2) || exp_of_log(&e) { e } else { cas::to_expr(&cas::to_atom(&e)) };
        let seed = cases.len() as u64 % 5;
        if comparable(&e, &point(seed)) {
            cases.push((e, seed));
        }
    }
    let mut src = String::from("//! Generated by tests/printers.rs.\n#![allow(clippy::all)]\n");
    let mut calls = String::new();
    for (i, (e, seed)) in cases.iter().enumerate() {
        let mut syms = BTreeSet::new();
        symbols(e, &mut syms);
        let env = point(*seed);
        let params: Vec<String> = syms.iter().map(|s| format!("{}: f64", rust_ident(s))).collect();
        let args: Vec<String> = syms.iter().map(|s| format!("{:?}_f64", env(s).unwrap())).collect();
        src.push_str(&format!("fn f{i}({}) -> f64 {{\n    {}\n}}\n", params.join(", "), rust(e, &rust_ident)));
        calls.push_str(&format!("    println!(\"{{:?}}\", f{i}({}));\n", args.join(", ")));
    }
    src.push_str(&format!("fn main() {{\n{calls}}}\n"));
    let dir = std::env::temp_dir().join(format!("eomgen_printers_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("generated.rs");
    std::fs::write(&file, &src).unwrap();
    let out = Command::new("rustc")
        .args(["--edition", "2021", "-O", "-A", "warnings", "-o"])
        .arg(dir.join("generated"))
        .arg(&file)
        .output()
        .expect("rustc runs");
    assert!(out.status.success(), "rustc:\n{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(dir.join("generated")).output().expect("the generated program runs");
    assert!(run.status.success());
    let got: Vec<f64> = String::from_utf8(run.stdout).unwrap().lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(got.len(), cases.len());
    for ((e, seed), g) in cases.iter().zip(got) {
        let want = e.eval(&point(*seed)).unwrap();
        assert!(agree(want, g), "{}\n= {g}, the tree gives {want}", rust(e, &rust_ident));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn check_latex(e: &Expr) -> Result<(), TestCaseError> {
    let text = latex(e, &|_| None);
    for seed in 0..4 {
        let env = point(seed);
        if !comparable(e, &env) {
            continue;
        }
        let symbols: common::latex_eval::Symbols = SYMBOLS.iter().map(|s| (latex_symbol(s), env(s).unwrap())).collect();
        let got = common::latex_eval::eval(&text, &symbols)
            .map_err(|err| TestCaseError::fail(format!("{e:?}\nprinted `{text}`: {err}")))?;
        let want = e.eval(&env).unwrap();
        prop_assert!(agree(want, got), "{e:?}\nprinted `{text}`: {want} vs {got}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 400, failure_persistence: None, rng_seed: RngSeed::Fixed(13), ..Config::default() })]

    /// The LaTeX printer on raw trees: what it writes reads back to the tree's value.
    #[test]
    fn latex_printer_reads_back_raw_trees(e in tree()) {
        check_latex(&e)?;
    }
}

proptest! {
    #![proptest_config(Config { cases: 150, failure_persistence: None, rng_seed: RngSeed::Fixed(13), ..Config::default() })]

    /// The LaTeX printer on trees in the computer algebra's normal form.
    #[test]
    fn latex_printer_reads_back_normalised_trees(e in tree()) {
        prop_assume!(!exp_of_log(&e));
        check_latex(&cas::to_expr(&cas::to_atom(&e)))?;
    }
}

/// The compiled evaluator on a random tree: its value equals the tree's own (1e-12),
/// and its forward-mode derivative by each symbol equals central differences of its
/// value (checked where two step sizes agree, i.e. where the tree is smooth enough at
/// the point for differences to be exact to 1e-6).
fn check_evaluator(e: &Expr) -> Result<(), TestCaseError> {
    use eomgen::evaluator::{Program, Source};
    let symbols: std::collections::HashMap<String, Source> =
        SYMBOLS.iter().enumerate().map(|(i, s)| (s.to_string(), Source::Slot(i))).collect();
    let p = match Program::compile(std::slice::from_ref(e), &symbols) {
        Ok(p) => p,
        // The normal form of 0^-1 and the like.
        Err(eomgen::evaluator::CompileError::Unbound(s)) if s == "undefined" => return Ok(()),
        Err(err) => return Err(TestCaseError::fail(format!("{e:?}: {err}"))),
    };
    let wrt: Vec<usize> = (0..SYMBOLS.len()).collect();
    for seed in 0..4 {
        let env = point(seed);
        if !comparable(e, &env) {
            continue;
        }
        let x: Vec<f64> = SYMBOLS.iter().map(|s| env(s).unwrap()).collect();
        let value = |x: &[f64]| {
            let mut out = [0.0];
            p.eval(x, &mut out);
            out[0]
        };
        let want = e.eval(&env).unwrap();
        prop_assert!(agree(want, value(&x)), "{e:?}: tree {want} vs compiled {}", value(&x));
        let (mut out, mut jac) = ([0.0], vec![0.0; SYMBOLS.len()]);
        p.jacobian(&x, &wrt, &mut out, &mut jac);
        prop_assert!(agree(want, out[0]), "{e:?}: value of the forward mode {}", out[0]);
        for i in 0..SYMBOLS.len() {
            let diff = |h: f64| {
                let (mut a, mut b) = (x.clone(), x.clone());
                a[i] += h;
                b[i] -= h;
                (value(&a) - value(&b)) / (2.0 * h)
            };
            let (coarse, fine) = (diff(1e-4), diff(1e-5));
            let scale = 1.0 + fine.abs();
            if !(coarse.is_finite() && fine.is_finite()) || (coarse - fine).abs() > 1e-6 * scale {
                continue;
            }
            prop_assert!(
                (jac[i] - fine).abs() <= 1e-5 * scale,
                "{e:?}: ∂/∂{} {} vs differences {fine}",
                SYMBOLS[i],
                jac[i]
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 400, failure_persistence: None, rng_seed: RngSeed::Fixed(13), ..Config::default() })]

    /// Raw trees and their normal form through the evaluator of simulate, equilibrium
    /// and FRF.
    #[test]
    fn compiled_evaluator_and_its_forward_mode_on_random_trees(e in tree()) {
        check_evaluator(&e)?;
        prop_assume!(!exp_of_log(&e));
        check_evaluator(&cas::to_expr(&cas::to_atom(&e)))?;
    }
}

/// `e` built with Symbolica's own sine and cosine (no sign taken out) where `e` has
/// them, the rest through the converter: what a substitution can leave behind.
fn raw_atom(e: &Expr) -> symbolica::atom::Atom {
    use symbolica::atom::{Atom, AtomCore};
    match e {
        Expr::Fun(Func::Sin, x) => raw_atom(&x[0]).sin(),
        Expr::Fun(Func::Cos, x) => raw_atom(&x[0]).cos(),
        Expr::Add(xs) => xs.iter().fold(Atom::new(), |acc, x| acc + raw_atom(x)),
        Expr::Mul(xs) => xs.iter().fold(Atom::num(1), |acc, x| acc * raw_atom(x)),
        Expr::Pow(b, x) => raw_atom(b).pow(raw_atom(x)),
        other => cas::to_atom(other),
    }
}

/// The sines and cosines of an argument printed with a leading minus.
fn negative_trig(e: &Expr, out: &mut Vec<String>) {
    match e {
        Expr::Fun(f @ (Func::Sin | Func::Cos), xs) => {
            let printed = json_expr::print(&xs[0]);
            if printed.starts_with('-') {
                out.push(format!("{f}({printed})"));
            }
            negative_trig(&xs[0], out);
        }
        Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().for_each(|t| negative_trig(t, out)),
        Expr::Pow(b, x) => {
            negative_trig(b, out);
            negative_trig(x, out);
        }
        _ => {}
    }
}

/// Whether every sine, cosine and tangent has an argument below 100 at the point (the
/// sine of 3·10⁴ loses 1e-12 to the rounding of its argument), and no tangent is near
/// a pole (tan(tan(x)) magnifies the rounding of x by 1/cos²).
fn small_angles(e: &Expr, env: &dyn Fn(&str) -> Option<f64>) -> bool {
    match e {
        Expr::Fun(f @ (Func::Sin | Func::Cos | Func::Tan), xs) => {
            xs[0].eval(env).is_ok_and(|x| x.abs() < 100.0 && (*f != Func::Tan || x.cos().abs() > 0.1))
                && small_angles(&xs[0], env)
        }
        Expr::Fun(_, xs) | Expr::Add(xs) | Expr::Mul(xs) => xs.iter().all(|x| small_angles(x, env)),
        Expr::Pow(b, x) => small_angles(b, env) && small_angles(x, env),
        _ => true,
    }
}

/// The sign normalisation `n` of `e`: the value of `e` at random points (`tol`,
/// relative), no sine or cosine of an argument printed with a leading minus, and a
/// fixed point of `cas::parity` (which rewrites every negative argument it meets, by
/// the canonical sign of the atom).
fn check_parity(e: &Expr, n: &symbolica::atom::Atom, tol: f64) -> Result<(), TestCaseError> {
    let ne = cas::to_expr(n);
    for seed in 0..4 {
        let env = point(seed);
        if comparable(e, &env) && comparable(&ne, &env) && small_angles(e, &env) {
            let (a, b) = (e.eval(&env).unwrap(), ne.eval(&env).unwrap());
            prop_assert!((a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0), "{e:?} → {ne}: {a} vs {b}");
        }
    }
    let mut bad = Vec::new();
    negative_trig(&ne, &mut bad);
    prop_assert!(bad.is_empty(), "{e:?} → {ne}: {bad:?}");
    prop_assert_eq!(&cas::parity(n), n, "not a fixed point: {}", ne);
    // Read back (as a model string would be), the signs stay out.
    negative_trig(&cas::to_expr(&cas::to_atom(&ne)), &mut bad);
    prop_assert!(bad.is_empty(), "{ne} read back: {bad:?}");
    Ok(())
}

/// Trees with negated and subtracted arguments of sines and cosines, often.
fn signed_trig_tree() -> impl Strategy<Value = Expr> {
    tree().prop_flat_map(|e| {
        let neg = |e: Expr| Expr::Mul(vec![Expr::int(-1), e]);
        (Just(e.clone()), tree(), proptest::sample::select(vec![Func::Sin, Func::Cos])).prop_map(move |(x, y, f)| {
            let d = Expr::Add(vec![y.clone(), neg(x.clone())]);
            Expr::Add(vec![
                Expr::Mul(vec![Expr::Fun(f, vec![neg(x.clone())]), y.clone()]),
                Expr::Fun(f, vec![d]),
                Expr::Fun(Func::Sin, vec![Expr::Mul(vec![Expr::int(-2), x])]),
            ])
        })
    })
}

proptest! {
    #![proptest_config(Config { cases: 1000, failure_persistence: None, rng_seed: RngSeed::Fixed(24), ..Config::default() })]

    /// Issue 24, item 4: odd and even signs out of trigonometric arguments, on the
    /// converter's normal form (every sine built with the sign out), on raw atoms through
    /// `cas::parity` (what a substitution leaves), and after the simplifier.
    #[test]
    fn signs_come_out_of_trigonometric_arguments(e in prop_oneof![tree(), signed_trig_tree()]) {
        prop_assume!(!exp_of_log(&e));
        check_parity(&e, &cas::to_atom(&e), 1e-12)?;
        let raw = raw_atom(&e);
        check_parity(&e, &cas::parity(&raw), 1e-12)?;
        // Expanded, 1/(x - 1)^3 loses digits near x = 1: the normal-form test's 1e-9.
        check_parity(&e, &eomgen::simplify::simplify(&cas::parity(&raw)), 1e-9)?;
    }
}
