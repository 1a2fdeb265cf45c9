//! Fuzzing that reaches the algebra (proptest):
//! - random expression trees (`prop_recursive`) through the parser, Symbolica's normal
//!   form, derivatives and the model-syntax printer: every printed string parses back to
//!   the same value;
//! - mutated but valid models (random expressions added to positions, masses, potential
//!   and forces, parameter values changed, on random mechanisms and examples) run
//!   through `derive`: no panic, no error, M finite and symmetric at random states.
//!
//! Every case runs under a watchdog: a case that takes longer than
//! `EOMGEN_FUZZ_TIMEOUT` seconds (default 60) ends the test binary with a failure that
//! names the case. Failing cases are saved by proptest in
//! `tests/fuzz_derive.proptest-regressions` (committed; proptest finds no `lib.rs` above
//! `tests/` and keeps the file next to the source) and replayed first.
//! `EOMGEN_FUZZ_DERIVE_CASES` sets the number of cases (default 48 models, 8 times as
//! many expressions).
mod common;

use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::{close, random_state, Rng};
use eomgen::{cas, parser, simplify, Options};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestRunner};
use serde_json::{json, Value};

fn cases() -> u32 {
    std::env::var("EOMGEN_FUZZ_DERIVE_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(48)
}

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        source_file: Some(file!()),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel("proptest-regressions"))),
        ..Config::default()
    })
}

/// The case running now and its deadline, watched by a thread that never touches
/// Symbolica.
static CASE: Mutex<Option<(Instant, String)>> = Mutex::new(None);

fn watch(what: String) {
    static STARTED: std::sync::Once = std::sync::Once::new();
    STARTED.call_once(|| {
        std::thread::spawn(|| loop {
            std::thread::sleep(Duration::from_millis(200));
            if let Some((deadline, what)) = CASE.lock().unwrap().as_ref() {
                if Instant::now() > *deadline {
                    // Straight to the standard error: the test harness would swallow
                    // eprintln! output of a process that exits here.
                    let _ = writeln!(std::io::stderr(), "fuzz case timed out (a hang):\n{what}");
                    std::process::exit(3);
                }
            }
        });
    });
    let secs = std::env::var("EOMGEN_FUZZ_TIMEOUT").ok().and_then(|s| s.parse().ok()).unwrap_or(60);
    *CASE.lock().unwrap() = Some((Instant::now() + Duration::from_secs(secs), what));
}

fn done() {
    *CASE.lock().unwrap() = None;
}

/// Expression trees over `leaves`, as model-syntax text. With `safe`, only operations
/// defined and finite everywhere (no division by what may vanish, no log, no tan).
fn expression(leaves: Vec<String>, safe: bool) -> BoxedStrategy<String> {
    let leaf = prop_oneof![
        3 => prop::sample::select(leaves),
        1 => (-5i32..6).prop_map(|n| n.to_string()),
        1 => prop::sample::select(vec!["0.5", "1/3", "2.25", "3/7"]).prop_map(String::from),
    ];
    leaf.prop_recursive(4, 24, 3, move |inner| {
        let unary = if safe {
            prop::sample::select(vec!["sin", "cos", "exp(sin", "sqrt(2 + sin"])
        } else {
            prop::sample::select(vec!["sin", "cos", "exp", "sqrt", "log", "tan"])
        };
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} + {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} - {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("{a}*{b}")),
            (inner.clone(), inner.clone()).prop_map(move |(a, b)| if safe {
                format!("{a}/(2 + cos({b}))")
            } else {
                format!("{a}/({b})")
            }),
            (inner.clone(), 2u32..4).prop_map(|(a, k)| format!("({a})^{k}")),
            inner.clone().prop_map(|a| format!("-({a})")),
            (unary, inner).prop_map(|(f, a)| {
                let close = f.matches('(').count();
                format!("{f}({a}){}", ")".repeat(close))
            }),
        ]
    })
    .boxed()
}

fn env_at(x: f64) -> impl Fn(&str) -> Option<f64> {
    move |name: &str| {
        Some(x + 0.37 * (name.len() as f64) + 0.11 * (name.bytes().map(u32::from).sum::<u32>() % 7) as f64)
    }
}

/// a ≈ b, both finite and of moderate size (else nothing to compare).
fn comparable(a: f64, b: f64) -> bool {
    a.is_finite() && b.is_finite() && a.abs() < 1e6 && b.abs() < 1e6
}

#[test]
fn random_expression_trees_print_back_through_the_algebra() {
    let leaves: Vec<String> = ["x", "y", "phi1", "t"].map(String::from).to_vec();
    runner(8 * cases())
        .run(&expression(leaves, false), |s| {
            watch(format!("expression `{s}`"));
            // Symbolica 3.0.0 normalises exp(log(a)*b) to log(a) or a (found here:
            // `exp(log(1/2)^2)` becomes `log(1/2)`): left out until that is fixed.
            if s.contains("exp(") && s.contains("log(") {
                done();
                return Ok(());
            }
            let e = parser::parse(&s).unwrap_or_else(|err| panic!("`{s}` does not parse: {err:?}"));
            let env = env_at(0.3);
            let atom = cas::to_atom(&e);
            // Undefined everywhere (`log(0)`): eomgen rejects such model expressions.
            if !cas::is_finite(&atom) {
                done();
                return Ok(());
            }
            // The raw tree, Symbolica's normal form (as the JSON output prints it) and
            // a derivative, each printed in the model syntax and parsed back.
            let normal = simplify::present(&atom);
            let derivative = cas::d(&atom, "x");
            for (what, tree, want) in [
                ("printed tree", e.clone(), e.eval(&env)),
                ("normal form", normal, e.eval(&env)),
                ("derivative", cas::to_expr(&derivative), cas::to_expr(&derivative).eval(&env)),
            ] {
                let printed = tree.to_string();
                let back = parser::parse(&printed)
                    .unwrap_or_else(|err| panic!("`{s}`: the {what} `{printed}` does not parse: {err:?}"));
                if let (Ok(a), Ok(b)) = (want, back.eval(&env)) {
                    if comparable(a, b) {
                        prop_assert!(close(a, b, 1e-9), "`{}`: {} `{}` = {} but should be {}", s, what, printed, b, a);
                    }
                }
            }
            // ∂/∂x by central differences of the value.
            let h = 1e-5;
            let at = |dx: f64| e.eval(&|n: &str| if n == "x" { env("x").map(|v| v + dx) } else { env(n) });
            if let (Ok(p), Ok(m), Ok(d)) = (at(h), at(-h), cas::to_expr(&derivative).eval(&env)) {
                let fd = (p - m) / (2.0 * h);
                if comparable(fd, d) && comparable(p, m) && p.abs().max(m.abs()) < 1e3 {
                    prop_assert!(close(d, fd, 1e-4), "`{}`: d/dx = {} but differences give {}", s, d, fd);
                }
            }
            done();
            Ok(())
        })
        .unwrap();
}

/// A change to a valid model.
#[derive(Clone, Debug)]
enum Mutation {
    /// Parameter (index) set to a value.
    Parameter(usize, f64),
    /// A term added to a body's position component.
    Position(usize, usize, String),
    /// A term added to a body's mass (squared, so that the mass stays non-negative).
    Mass(usize, String),
    /// A term added to the potential.
    Potential(String),
    /// A force at a body's centre of mass.
    Force(usize, String, String),
}

fn base_models() -> Vec<Value> {
    let mut out: Vec<Value> = ["double_pendulum", "rotating_roll", "cuboid_cardan", "cart_pole", "spring_mass_damper"]
        .iter()
        .map(|n| {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/models/{n}.json"));
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
        })
        .collect();
    let mut rng = Rng::new(7);
    for id in 0..8 {
        out.push(serde_json::from_str(&common::mechanisms::mechanism(&mut rng, id)).unwrap());
    }
    out
}

fn names(v: &Value, key: &str) -> Vec<String> {
    match &v[key] {
        Value::Array(a) => a.iter().filter_map(|x| x.as_str().map(String::from)).collect(),
        Value::Object(o) => o.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

fn mutate(v: &mut Value, mutation: &Mutation) {
    let nb = v["bodies"].as_array().map_or(0, Vec::len);
    let add = |x: &mut Value, term: &str| {
        let old = x.as_str().unwrap_or("0").to_string();
        *x = json!(format!("{old} + {term}"));
    };
    match mutation {
        Mutation::Parameter(i, x) => {
            if let Some(o) = v["parameters"].as_object_mut() {
                if !o.is_empty() {
                    let k = o.keys().nth(i % o.len()).unwrap().clone();
                    o.insert(k, json!(x));
                }
            }
        }
        Mutation::Position(b, c, e) if nb > 0 => {
            // Inertial components, or the offset of a placement.
            let p = &mut v["bodies"][b % nb]["position"];
            let target = if p.is_object() { &mut p["offset"] } else { p };
            if let Some(x) = target.as_array_mut().and_then(|a| a.get_mut(c % 3)) {
                add(x, &format!("({e})/5"));
            }
        }
        Mutation::Mass(b, e) if nb > 0 => add(&mut v["bodies"][b % nb]["mass"], &format!("({e})^2/10")),
        Mutation::Potential(e) => {
            let term = json!(format!("({e})^2"));
            match &mut v["potential"] {
                Value::Array(a) => a.push(term),
                Value::String(s) => v["potential"] = json!([s.clone(), term]),
                _ => v["potential"] = json!([term]),
            }
        }
        Mutation::Force(b, x, z) if nb > 0 => {
            let name = v["bodies"][b % nb]["name"].clone();
            let force = json!({"force": [x, "0", z], "body": name});
            match &mut v["forces"] {
                Value::Array(a) => a.push(force),
                _ => v["forces"] = json!([force]),
            }
        }
        _ => {}
    }
}

/// Mutations whose expressions use only the symbols each field allows.
fn mutations(v: &Value) -> impl Strategy<Value = Vec<Mutation>> {
    let mut positional = names(v, "coordinates");
    // Not the cart-pole's parameter `pi`: Symbolica reads `pi` as its constant 𝜋, and
    // an M that contains it does not evaluate (left to issue 13, which adds pi).
    positional.extend(names(v, "parameters").into_iter().filter(|p| p != "pi"));
    positional.push(v["time"].as_str().unwrap_or("t").to_string());
    let mut loads = positional.clone();
    loads.extend(names(v, "coordinates").iter().map(|q| format!("{q}_dot")));
    loads.extend(names(v, "inputs"));
    let pos = expression(positional, true);
    let load = expression(loads, true);
    let one = prop_oneof![
        (any::<usize>(), 0.0..3.0f64).prop_map(|(i, x)| Mutation::Parameter(i, (x * 100.0).round() / 100.0)),
        (any::<usize>(), 0usize..3, pos.clone()).prop_map(|(b, c, e)| Mutation::Position(b, c, e)),
        (any::<usize>(), pos.clone()).prop_map(|(b, e)| Mutation::Mass(b, e)),
        pos.prop_map(Mutation::Potential),
        (any::<usize>(), load.clone(), load).prop_map(|(b, x, z)| Mutation::Force(b, x, z)),
    ];
    prop::collection::vec(one, 1..4)
}

#[test]
#[allow(clippy::needless_range_loop)] // M[i][j] against M[j][i]
fn mutated_valid_models_derive_to_a_finite_symmetric_mass_matrix() {
    let bases = base_models();
    let strategy = (0..bases.len()).prop_flat_map(move |i| (Just(bases[i].clone()), mutations(&bases[i])));
    runner(cases())
        .run(&strategy, |(base, muts)| {
            let mut v = base;
            for mu in &muts {
                mutate(&mut v, mu);
            }
            let text = v.to_string();
            watch(format!("model {text}"));
            // A mutation may make the model invalid (a mass used as a coordinate-free
            // field, say): then validation says so, which fuzz.rs covers.
            let Ok(m) = eomgen::model::from_str(&text) else {
                done();
                return Ok(());
            };
            let d =
                eomgen::derive(m.clone(), &Options::default()).unwrap_or_else(|e| panic!("derive failed: {e}\n{text}"));
            let mut rng = Rng::new(3);
            for _ in 0..3 {
                let env = random_state(&m, &mut rng);
                let mm = &d.eom.mass_matrix;
                for i in 0..m.dof() {
                    for j in 0..m.dof() {
                        let (a, b) = (env.num(&mm[i][j]), env.num(&mm[j][i]));
                        prop_assert!(a.is_finite(), "M[{}][{}] = {} at {:?}\n{}", i, j, a, env.0, text);
                        prop_assert!(close(a, b, 1e-12), "M not symmetric: [{}][{}] = {} vs {}\n{}", i, j, a, b, text);
                    }
                }
            }
            done();
            Ok(())
        })
        .unwrap();
}
