//! SymPy's rolling disc (issue 15): the reduced equations of
//! examples/constrained/rolling_disc.json, q̈_i = M_r⁻¹ (Q_r − h_r), against SymPy's
//! KanesMethod (u = q̇, u_x and u_y dependent through the rolling constraints, u̇ = M⁻¹ F)
//! at the random consistent states of tests/data/sympy_rolling_disc.json. The fixture is
//! written by `benches/constraints/sympy_rolling_disc.py --write-fixture`, which also
//! compares the two symbolically derived systems at 30 digits; this test needs no SymPy.

mod common;

use std::path::PathBuf;

use eomgen::constraints::Reduced;
use eomgen::eval::Env;
use eomgen::model::{self, Model};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn model_text() -> String {
    std::fs::read_to_string(path("examples/constrained/rolling_disc.json")).unwrap()
}

fn fixture() -> Value {
    let text = std::fs::read_to_string(path("tests/data/sympy_rolling_disc.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The reduced accelerations at `env`.
fn accelerations(r: &Reduced, env: &Env) -> DVector<f64> {
    let n = r.mass_matrix.len();
    let m = DMatrix::from_fn(n, n, |i, j| env.num(&r.mass_matrix[i][j]));
    let rhs = DVector::from_iterator(n, (0..n).map(|i| env.num(&r.q[i]) - env.num(&r.h[i])));
    m.lu().solve(&rhs).expect("M_r regular")
}

/// The largest difference |ours − SymPy's| / max(1, |ours|, |SymPy's|) over the fixture,
/// and the number of states.
fn worst_difference(m: Model) -> (f64, usize) {
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("{e}"));
    let r = d.constraints.as_ref().expect("a constrained derivation");
    assert_eq!(r.dependent, ["x_dot", "y_dot"]);
    assert_eq!(r.independent_velocities, ["q1_dot", "q2_dot", "q3_dot"]);
    let fx = fixture();
    let names: Vec<&str> = fx["accelerations"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(names, ["q1_ddot", "q2_ddot", "q3_ddot"]);
    let states = fx["states"].as_array().unwrap();
    let mut worst = 0f64;
    for s in states {
        let mut env = Env::defaults(&d.model);
        for (k, v) in s["values"].as_object().unwrap() {
            env.set(k, v.as_f64().unwrap());
        }
        let ours = accelerations(r, &env);
        let theirs: Vec<f64> = s["accelerations"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        for (a, b) in ours.iter().zip(&theirs) {
            worst = worst.max((a - b).abs() / 1f64.max(a.abs()).max(b.abs()));
        }
    }
    (worst, states.len())
}

#[test]
fn reduced_equations_agree_with_sympy_kanes_method() {
    let (worst, n) = worst_difference(model::from_str(&model_text()).unwrap_or_else(|e| panic!("{e}")));
    println!("max difference {worst:e} over {n} states");
    assert!(n >= 20, "{n} states");
    assert!(worst <= 1e-10, "max difference {worst:e} over {n} states");
}

/// The comparison has teeth: the rolling constraint with the wrong sense of rolling in y,
/// or the disc axis along the ground line instead of the axle, is far off SymPy's.
#[test]
fn a_wrong_constraint_or_inertia_axis_is_caught() {
    let text = model_text();
    for (from, to) in [("y_dot - r*q3_dot*sin(q1)", "y_dot + r*q3_dot*sin(q1)"), ("\"axis\": \"y\"", "\"axis\": \"x\"")]
    {
        assert!(text.contains(from), "{from}");
        let (worst, _) = worst_difference(model::from_str(&text.replace(from, to)).unwrap());
        assert!(worst > 1e-3, "{to}: {worst:e}");
    }
}

#[test]
fn the_fixture_states_satisfy_the_rolling_constraints() {
    let d = eomgen::derive(model::from_str(&model_text()).unwrap(), &eomgen::Options::default()).unwrap();
    let r = d.constraints.as_ref().unwrap();
    for s in fixture()["states"].as_array().unwrap() {
        let mut env = Env::defaults(&d.model);
        for (k, v) in s["values"].as_object().unwrap() {
            env.set(k, v.as_f64().unwrap());
        }
        for psi in &r.nonholonomic {
            common::assert_close(env.num(psi), 0.0, 1e-14, "Ψ");
        }
    }
}
