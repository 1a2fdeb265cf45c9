//! The native code of the compiled evaluator (feature `jit`, issue 23) against its
//! interpreter, the reference: the same values bit for bit (NaN for NaN), on
//!
//! - random expression trees with every function of the language (sin, cos, tan, exp,
//!   log, asin, acos, abs, sign, atan2), integer powers (negative, large), square roots
//!   and non-integer and variable exponents (powf), one program per tree and all of
//!   them in one program (shared subexpressions, many outputs), at points inside and
//!   outside the functions' domains;
//! - every program `simulate` compiles for the UR5 (URDF importer, named
//!   intermediates), the bicycle (examples/constrained/bicycle.json: constrained,
//!   reduced equations, Φ, Ψ, forces) and the double pendulum (planar), at random
//!   states;
//!
//! and the backends' rules: `Auto` interprets the first `JIT_AFTER` evaluations,
//! `prefer_native` translates at the first, `Interpreter` never translates, a short output buffer gets the first outputs, a bad
//! `EOMGEN_EVALUATOR` is an error that says what to set.
#![cfg(feature = "jit")]

use std::collections::HashMap;
use std::path::Path;

use eomgen::evaluator::{Backend, CompileError, Layout, Program, Source, JIT_AFTER};
use eomgen::expr::{Expr, Func};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRng, TestRunner};

const SYMBOLS: [&str; 4] = ["a", "b", "c", "d"];

fn pow(b: Expr, e: Expr) -> Expr {
    Expr::Pow(Box::new(b), Box::new(e))
}

fn leaf() -> impl Strategy<Value = Expr> {
    prop_oneof![
        (-7i128..8, 1i128..5).prop_map(|(n, d)| Expr::Num(n, d)),
        proptest::sample::select(SYMBOLS.to_vec()).prop_map(Expr::sym),
        Just(Expr::Pi),
    ]
}

const FUNCS: [Func; 9] =
    [Func::Sin, Func::Cos, Func::Tan, Func::Exp, Func::Log, Func::Asin, Func::Acos, Func::Abs, Func::Sign];

/// Trees of every instruction the compiler makes; arguments anywhere (NaN and ±∞ are
/// values like any other here).
fn tree() -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::Add),
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::Mul),
            (inner.clone(), -9i128..13).prop_map(|(b, k)| pow(b, Expr::int(k))),
            (inner.clone(), prop_oneof![Just(1_048_575i128), Just(-1_048_575), Just(65_537), Just(-1000)])
                .prop_map(|(b, k)| pow(b, Expr::int(k))),
            (inner.clone(), prop_oneof![Just((1, 2)), Just((-1, 2)), Just((3, 2)), Just((1, 3)), Just((-7, 5))])
                .prop_map(|(b, (p, q))| pow(b, Expr::Num(p, q))),
            (inner.clone(), inner.clone()).prop_map(|(b, e)| pow(b, e)),
            (proptest::sample::select(FUNCS.to_vec()), inner.clone()).prop_map(|(f, x)| Expr::Fun(f, vec![x])),
            (inner.clone(), inner).prop_map(|(y, x)| Expr::Fun(Func::Atan2, vec![y, x])),
        ]
    })
}

fn trees(n: usize) -> Vec<Expr> {
    let config = Config { rng_seed: RngSeed::Fixed(23), ..Config::default() };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[23; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    (0..n).map(|_| tree().new_tree(&mut runner).unwrap().current()).collect()
}

/// Points with small, large, negative, zero and non-finite coordinates.
fn points() -> Vec<Vec<f64>> {
    let mut p = vec![
        vec![0.3, -0.7, 1.9, 0.05],
        vec![-2.5, 0.5, -0.25, 3.75],
        vec![0.0, -0.0, 1.0, -1.0],
        vec![12.0, -40.0, 1e-3, 7.5],
        vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.5],
    ];
    let mut x = 0.61f64;
    for _ in 0..5 {
        p.push(
            (0..4)
                .map(|_| {
                    x = (x * 997.0 + 0.123).fract();
                    6.0 * x - 3.0
                })
                .collect(),
        );
    }
    p
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The native code of `p` equals its interpreter at every point, bit for bit.
fn assert_native_equal(p: &Program, points: &[Vec<f64>], what: &str) {
    let native = p.clone().with_backend(Backend::Native);
    let n = p.outputs();
    let (mut want, mut got) = (vec![0.0; n], vec![0.0; n]);
    for x in points {
        p.interpret(x, &mut want);
        native.eval(x, &mut got);
        assert!(native.native_time().is_some(), "{what}: no native code: {:?}", native.native_unavailable());
        for i in 0..n {
            assert!(
                same(want[i], got[i]),
                "{what}, output {i} at {x:?}: interpreter {:e}, native {:e}",
                want[i],
                got[i]
            );
        }
    }
}

fn symbols() -> HashMap<String, Source> {
    SYMBOLS.iter().enumerate().map(|(i, s)| (s.to_string(), Source::Slot(i))).collect()
}

#[test]
fn native_code_equals_the_interpreter_on_random_trees() {
    let trees = trees(300);
    let points = points();
    let mut finite = 0;
    for e in &trees {
        let p = Program::compile(std::slice::from_ref(e), &symbols()).unwrap_or_else(|err| panic!("{e:?}: {err}"));
        assert_native_equal(&p, &points, &format!("{e:?}"));
        let mut v = [0.0];
        p.interpret(&points[0], &mut v);
        finite += usize::from(v[0].is_finite() && v[0] != 0.0);
    }
    // The trees are not all NaN or 0: the comparison compares numbers.
    assert!(finite > 150, "only {finite} of 300 trees have a finite non-zero value");
    // All of them in one program: shared subexpressions, 300 outputs, registers spilled.
    let p = Program::compile(&trees, &symbols()).unwrap();
    assert!(p.len() > 900, "{} instructions", p.len());
    assert_native_equal(&p, &points, "the 300 trees in one program");
}

fn path(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn derive(m: eomgen::model::Model) -> eomgen::Derivation {
    eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Every program of the model's simulator at random states (parameters at their
/// defaults, coordinates, velocities, accelerations, inputs and t random).
fn check_simulator(d: &eomgen::Derivation, what: &str) -> usize {
    let sim = eomgen::simulate::Simulator::new(d, &[]).unwrap_or_else(|e| panic!("{what}: {e}"));
    let layout = Layout::of(&d.model);
    let np = d.model.parameters.len();
    let mut x = 0.37f64;
    let points: Vec<Vec<f64>> = (0..6)
        .map(|_| {
            let mut s = layout.defaults(&d.model);
            for v in &mut s[np..] {
                x = (x * 991.0 + 0.317).fract();
                *v = 4.0 * x - 2.0;
            }
            s
        })
        .collect();
    let programs = sim.programs();
    for (k, p) in programs.iter().enumerate() {
        assert_native_equal(p, &points, &format!("{what}, program {k}"));
    }
    programs.iter().map(|p| p.len()).sum()
}

#[test]
fn native_code_equals_the_interpreter_on_the_ur5_the_bicycle_and_a_planar_pendulum() {
    let urdf = eomgen::import::urdf::import_file(&path("tests/data/ur5_robot.urdf")).unwrap_or_else(|e| panic!("{e}"));
    let ur5 = derive(eomgen::model::from_str(&urdf.json).unwrap());
    assert!(!ur5.intermediates.is_empty());
    assert!(check_simulator(&ur5, "UR5") > 800);
    let bicycle = derive(eomgen::model::load(&path("examples/constrained/bicycle.json")).unwrap());
    assert!(bicycle.constraints.is_some());
    assert!(check_simulator(&bicycle, "bicycle") > 5000);
    let pendulum = derive(eomgen::model::load(&path("examples/models/double_pendulum.json")).unwrap());
    check_simulator(&pendulum, "double pendulum");
}

#[test]
fn auto_translates_after_jit_after_evaluations_and_interpreter_never() {
    let e = Expr::Fun(Func::Cos, vec![Expr::Mul(vec![Expr::sym("a"), Expr::sym("b")])]);
    let auto = Program::compile(std::slice::from_ref(&e), &symbols()).unwrap().with_backend(Backend::Auto);
    let interpreter = auto.clone().with_backend(Backend::Interpreter);
    let x = [0.5, 3.0, 0.0, 0.0];
    let mut out = [0.0];
    for _ in 0..JIT_AFTER {
        auto.eval(&x, &mut out);
        interpreter.eval(&x, &mut out);
    }
    assert_eq!(auto.native_time(), None, "translated before {JIT_AFTER} evaluations");
    auto.eval(&x, &mut out);
    interpreter.eval(&x, &mut out);
    assert!(auto.native_time().is_some(), "not translated at evaluation {}", JIT_AFTER + 1);
    assert_eq!(interpreter.native_time(), None);
    assert_eq!(out[0], 1.5f64.cos());
    // A simulation's rhs: at the first evaluation, unless the interpreter is asked for.
    let (mut eager, mut kept) = (auto.clone().with_backend(Backend::Auto), interpreter.clone());
    eager.prefer_native();
    kept.prefer_native();
    eager.eval(&x, &mut out);
    kept.eval(&x, &mut out);
    assert!(eager.native_time().is_some());
    assert_eq!((kept.backend(), kept.native_time()), (Backend::Interpreter, None));
}

#[test]
fn a_short_output_buffer_gets_the_first_outputs() {
    let exprs = [Expr::sym("a"), Expr::Fun(Func::Sin, vec![Expr::sym("b")]), Expr::sym("c")];
    let p = Program::compile(&exprs, &symbols()).unwrap().with_backend(Backend::Native);
    let mut out = [0.0; 2];
    p.eval(&[1.0, 2.0, 3.0, 4.0], &mut out);
    assert!(p.native_time().is_some());
    assert_eq!(out, [1.0, 2.0f64.sin()]);
}

#[test]
fn a_bad_eomgen_evaluator_names_the_backends() {
    std::env::set_var("EOMGEN_EVALUATOR", "jit");
    let got = Backend::from_env();
    // The library takes `auto` for it (the command line refuses it: tests/cli.rs).
    let compiled = Program::compile(&[Expr::sym("a")], &symbols()).map(|p| p.backend());
    std::env::set_var("EOMGEN_EVALUATOR", "interpreter");
    let interpreted = Program::compile(&[Expr::sym("a")], &symbols()).unwrap();
    std::env::remove_var("EOMGEN_EVALUATOR");
    assert_eq!(got, Err(CompileError::Backend("jit".into())));
    assert_eq!(compiled, Ok(Backend::Auto));
    let msg = CompileError::Backend("jit".into()).to_string();
    assert_eq!(
        msg,
        "`EOMGEN_EVALUATOR` is `jit`, not a backend\nhint: set it to `auto` (the default), `native` or `interpreter`, or unset it"
    );
    assert_eq!(interpreted.backend(), Backend::Interpreter);
    assert_eq!(Backend::from_env(), Ok(Backend::Auto));
}

/// The timings of BENCHMARKS.md ("Native code for the evaluator"), not a check:
/// `cargo test --release --test native -- --ignored --nocapture` (under the Symbolica
/// lock). The rhs program of the UR5 and of the bicycle, translated and evaluated by
/// each backend, and the UR5's `Simulator::derivative` with each.
#[test]
#[ignore]
fn timings() {
    use std::time::Instant;
    let best = |n: usize, f: &mut dyn FnMut()| {
        (0..5)
            .map(|_| {
                let t0 = Instant::now();
                (0..n).for_each(|_| f());
                t0.elapsed().as_secs_f64() / n as f64 * 1e6
            })
            .fold(f64::INFINITY, f64::min)
    };
    let urdf = eomgen::import::urdf::import_file(&path("tests/data/ur5_robot.urdf")).unwrap();
    let ur5 = derive(eomgen::model::from_str(&urdf.json).unwrap());
    let bicycle = derive(eomgen::model::load(&path("examples/constrained/bicycle.json")).unwrap());
    for (name, d) in [("UR5", &ur5), ("bicycle", &bicycle)] {
        let sim = eomgen::simulate::Simulator::new(d, &[]).unwrap();
        let p = sim.programs()[0].clone();
        let mut s = Layout::of(&d.model).defaults(&d.model);
        let np = d.model.parameters.len();
        for (i, v) in s[np..].iter_mut().enumerate() {
            *v = 0.1 * (i as f64 + 1.0).sin();
        }
        let mut out = vec![0.0; p.outputs()];
        let mut translations = Vec::new();
        let mut native = f64::INFINITY;
        for _ in 0..5 {
            let n = p.clone().with_backend(Backend::Native);
            n.eval(&s, &mut out);
            translations.push(n.native_time().unwrap().as_secs_f64() * 1e3);
            native = native.min(best(20_000, &mut || n.eval(&s, &mut out)));
        }
        translations.sort_by(f64::total_cmp);
        let i = p.clone().with_backend(Backend::Interpreter);
        let interpreted = best(2_000, &mut || i.eval(&s, &mut out));
        println!(
            "{name}: {} instructions, translation min {:.2} ms, median {:.2} ms; eval native {native:.3} µs, interpreted {interpreted:.3} µs (best of 5)",
            p.len(),
            translations[0],
            translations[2]
        );
    }
    let f = ur5.model.coordinates.len();
    let z: Vec<f64> = (0..2 * f + 2).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
    let mut dz = vec![0.0; z.len()];
    for backend in ["native", "interpreter"] {
        std::env::set_var("EOMGEN_EVALUATOR", backend);
        let sim = eomgen::simulate::Simulator::new(&ur5, &[]).unwrap();
        std::env::remove_var("EOMGEN_EVALUATOR");
        let t = best(20_000, &mut || sim.derivative(0.0, &z, &mut dz));
        println!("UR5: Simulator::derivative ({backend}) {t:.3} µs (best of 5)");
    }
}
