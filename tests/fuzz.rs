//! Fuzzing the model front end (JSON reader, validator, expression parser) with a fixed
//! budget: no input may panic or hang. Seeds are the example models and the bad-input
//! cases. `EOMGEN_FUZZ_CASES` sets the cases per strategy (default 2000 in `cargo test`;
//! a local run used 150000 per strategy, 450000 in all).
//!
//! Validation needs no computer algebra, so this binary never touches Symbolica.

use eomgen::{model, parser};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn cases() -> u32 {
    std::env::var("EOMGEN_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(2000)
}

fn seeds() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    let mut out: Vec<String> = files.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect();
    out.extend(
        [
            r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": 1}, "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}]}"#,
            r#"{"name": "a", "coordinates": ["x"], "frames": {"A": {"rotation": [["z", "x"]], "parent": "B"}, "B": {"matrix": [["1","0","0"],["0","1","0"],["0","0","1"]], "parent": "A"}}, "bodies": []}"#,
            r#"{"name": "a", "coordinates": ["x"], "definitions": {"d": "x^-1", "e": "d*sqrt(d)"}, "bodies": [{"name": "b", "mass": "1", "position": ["e", "0", "0"], "frame": "K", "inertia": {"hollow_cylinder": {"inner": "1", "outer": "2", "length": "3", "axis": "y"}}}], "linearize": {"point": {"x": "1"}, "inputs": {}}}"#,
            // Bad-input cases of tests/model_errors.rs.
            r#"{"name": "a", "coordinates": ["x", "x"], "parameters": {"m": 1, "x": 2}, "inputs": ["m", "k_dot", "t", "sqrt"], "bodies": []}"#,
            r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": NaN}, "bodies": [], "gravity": ["0", "0", "0"], "gravity": ["0"]}"#,
            r#"{"name": "2 a", "coordinates": ["x"], "bodies": [{"name": "b", "mass": 1, "position": ["x*", "sin(x", "f(x)"], "inertia": [["1","0.1","0"],["0","2","0"],["0","0","3"]]}]}"#,
            r#"{"name": "a", "coordinates": ["x"], "bodies": [{"name": "b", "mass": "1", "position": ["x","0","0"]}], "forces": [{"force": ["1","0","0"], "body": "b", "point": ["0","0","0"]}, {"force": ["1","0","0"]}], "moments": [{"moment": ["1","0","0"], "body": "b"}], "linearize": {"point": {"y": "x"}}}"#,
            r#"{"name": "a", "coordinates": ["x"], "frames": {"K": {"rotation": [["q", "x"]], "small_angles": true}}, "bodies": [{"name": "b", "mass": "1", "position": ["x","0","0"], "frame": "K", "inertia": {"cylinder": {"radius": "1"}}, "reference_point": {"position": ["0","0","0"], "offset": ["0","0"]}}]}"#,
        ]
        .map(String::from),
    );
    out
}

/// Runs the front end; any panic fails the property.
fn front_end(text: &str) {
    match model::from_str(text) {
        Ok(m) => assert!(!m.name.is_empty()),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

fn runner() -> TestRunner {
    TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() })
}

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    let token = prop::sample::select(vec![
        "{",
        "}",
        "[",
        "]",
        ",",
        ":",
        "\"",
        "\"x\"",
        "0",
        "-1e999",
        "NaN",
        "null",
        "true",
        "\"sin(\"",
        "\"x_dot\"",
        "\"t\"",
        "\"bodies\"",
        "\"frames\"",
        "\"parent\"",
        "\"inertia\"",
        "\"linearize\"",
        "\"point\"",
        "\"force\"",
        "\\u0000",
        "é",
        "\u{10FFFF}",
    ]);
    prop_oneof![
        (any::<usize>(), 0usize..8).prop_map(|(p, n)| Edit::Delete(p, n)),
        (any::<usize>(), token).prop_map(|(p, t)| Edit::Insert(p, t.to_string())),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Replace(p, b)),
    ]
}

fn apply(seed: &str, edits: &[Edit]) -> String {
    let mut bytes = seed.as_bytes().to_vec();
    for e in edits {
        let len = bytes.len().max(1);
        match e {
            Edit::Delete(p, n) => {
                let p = p % len;
                let end = (p + n).min(bytes.len());
                if p < end {
                    bytes.drain(p..end);
                }
            }
            Edit::Insert(p, t) => {
                let p = p % (bytes.len() + 1);
                bytes.splice(p..p, t.bytes());
            }
            Edit::Replace(p, b) => {
                if !bytes.is_empty() {
                    let p = p % bytes.len();
                    bytes[p] = *b;
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

#[test]
fn mutated_model_files_never_panic() {
    let seeds = seeds();
    let n = seeds.len();
    runner()
        .run(&(0..n, prop::collection::vec(edit(), 1..6)), |(i, edits)| {
            front_end(&apply(&seeds[i], &edits));
            Ok(())
        })
        .unwrap();
}

/// Replaces one JSON node (chosen by a path of indices) by another value.
fn replace_node(v: &mut serde_json::Value, path: &[usize], new: &serde_json::Value) {
    let Some((&i, rest)) = path.split_first() else {
        *v = new.clone();
        return;
    };
    match v {
        serde_json::Value::Object(m) if !m.is_empty() => {
            let k = m.keys().nth(i % m.len()).unwrap().clone();
            replace_node(m.get_mut(&k).unwrap(), rest, new);
        }
        serde_json::Value::Array(a) if !a.is_empty() => {
            let l = a.len();
            replace_node(&mut a[i % l], rest, new);
        }
        _ => *v = new.clone(),
    }
}

#[test]
fn structurally_mutated_models_never_panic() {
    let seeds: Vec<serde_json::Value> = seeds().iter().filter_map(|s| serde_json::from_str(s).ok()).collect();
    let n = seeds.len();
    let value = prop_oneof![
        Just(serde_json::json!(null)),
        Just(serde_json::json!(1.5)),
        Just(serde_json::json!("x")),
        Just(serde_json::json!("q_ddot")),
        Just(serde_json::json!([])),
        Just(serde_json::json!({})),
        Just(serde_json::json!(["0", "0"])),
        Just(serde_json::json!([["x", "phi"]])),
        Just(serde_json::json!({"cuboid": {"x": "1"}})),
        "[a-z_]{1,6}".prop_map(serde_json::Value::String),
    ];
    runner()
        .run(&(0..n, prop::collection::vec(any::<usize>(), 0..6), value), |(i, path, new)| {
            let mut v = seeds[i].clone();
            replace_node(&mut v, &path, &new);
            front_end(&v.to_string());
            Ok(())
        })
        .unwrap();
}

#[test]
fn expression_parser_never_panics_and_printing_round_trips() {
    let expr = "[a-z0-9_+*/^().\\- eE]{0,40}";
    runner()
        .run(&expr, |s| {
            if let Ok(e) = parser::parse(&s) {
                let _ = parser::symbols(&e);
                // The model-syntax printer writes something that parses to the same value.
                let printed = e.to_string();
                let back =
                    parser::parse(&printed).unwrap_or_else(|err| panic!("`{s}` printed as `{printed}`: {err:?}"));
                let env = |name: &str| Some(0.3 + (name.len() as f64) * 0.17);
                if let (Ok(a), Ok(b)) = (e.eval(&env), back.eval(&env)) {
                    if a.is_finite() && b.is_finite() {
                        prop_assert!(
                            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                            "`{}` = {} but `{}` = {}",
                            s,
                            a,
                            printed,
                            b
                        );
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}
