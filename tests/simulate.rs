//! `eomgen::simulate` (issue 16): energy conservation, the dissipated-energy balance
//! against ∫ 2D dt evaluated independently (tree evaluation, Simpson's rule), the
//! compiled evaluator against tree evaluation, and the parsing of --initial/--inputs.

use eomgen::eval::Env;
use eomgen::model::Model;
use eomgen::simulate::{self, Options, Program, Source};

fn derive(json: &str) -> eomgen::Derivation {
    eomgen::derive(eomgen::model::from_str(json).unwrap(), &eomgen::Options::default()).unwrap()
}

fn example(name: &str) -> String {
    std::fs::read_to_string(format!("{}/examples/models/{name}.json", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn options(initial: Vec<f64>, t_end: f64, dt_out: f64) -> Options {
    Options { t_end, dt_out, rtol: 1e-11, atol: 1e-12, initial, inputs: vec![] }
}

#[test]
fn conservative_double_pendulum_keeps_t_plus_v() {
    let d = derive(&example("double_pendulum"));
    let traj = simulate::run(&d, &options(vec![1.0, -0.5, 0.0, 0.0], 5.0, 0.01), &mut |_| {}).unwrap();
    assert_eq!(traj.t.len(), 501);
    assert!((traj.t[500] - 5.0).abs() < 1e-12);
    let e0 = traj.energy(0);
    let drift = (0..traj.t.len()).map(|k| (traj.energy(k) - e0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-8 * e0.abs(), "max |E − E0| = {drift:e}, E0 = {e0}");
    assert!(traj.dissipated[500] == 0.0 && traj.work[500] == 0.0);
    assert!(traj.report().contains("energy drift"));
    // the motion is not trivial
    assert!(traj.states.iter().any(|z| z[1] > 0.5));
    let csv = traj.csv();
    assert_eq!(csv.lines().next().unwrap(), "t,phi1,phi2,phi1_dot,phi2_dot,T,V,E");
    assert_eq!(csv.lines().count(), 502);
}

/// ∫ 2D dt by Simpson's rule over the outputs, D evaluated on the derivation's tree.
fn dissipated_by_simpson(d: &eomgen::Derivation, traj: &simulate::Trajectory) -> f64 {
    let m = &d.model;
    let two_d: Vec<f64> = traj
        .states
        .iter()
        .map(|z| {
            let mut env = Env::defaults(m);
            for (i, q) in m.coordinates.iter().enumerate() {
                env.set(q, z[i]);
                env.set(&Model::velocity(q), z[m.coordinates.len() + i]);
            }
            2.0 * env.eval(&d.energies.dissipation).unwrap()
        })
        .collect();
    let h = traj.t[1] - traj.t[0];
    let n = two_d.len() - 1;
    assert_eq!(n % 2, 0);
    let mut s = two_d[0] + two_d[n];
    for (k, x) in two_d.iter().enumerate().take(n).skip(1) {
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * x;
    }
    s * h / 3.0
}

#[test]
fn damped_pendulum_dissipates_the_integral_of_2d() {
    let d = derive(&eomgen::generators::planar_pendulum(3));
    let traj = simulate::run(&d, &options(vec![0.8, -0.4, 0.3, 0.0, 1.0, 0.0], 4.0, 0.001), &mut |_| {}).unwrap();
    let n = traj.t.len() - 1;
    let lost = traj.energy(0) - traj.energy(n);
    let simpson = dissipated_by_simpson(&d, &traj);
    assert!(lost > 0.1, "the dampers take energy: {lost}");
    assert!((lost - simpson).abs() < 1e-8 * simpson, "E(0) − E(end) = {lost:e}, ∫2D dt = {simpson:e}");
    assert!((traj.dissipated[n] - simpson).abs() < 1e-8 * simpson);
    assert!(traj.balance_error().abs() < 1e-9 * simpson);
    assert!(traj.report().contains("energy balance"));
}

#[test]
fn input_work_closes_the_balance() {
    let d = derive(&eomgen::generators::planar_pendulum(2));
    let m = &d.model;
    let mut o = options(vec![0.0; 4], 3.0, 0.01);
    o.inputs = simulate::parse_inputs(m, Some(r#"{"u": "2*sin(3*t)"}"#)).unwrap();
    let traj = simulate::run(&d, &o, &mut |_| {}).unwrap();
    let n = traj.t.len() - 1;
    assert!(traj.work[n].abs() > 1e-3, "the torque does work: {}", traj.work[n]);
    assert!(traj.balance_error().abs() < 1e-9 * traj.work[n].abs().max(traj.dissipated[n]));
}

#[test]
fn compiled_program_equals_tree_evaluation() {
    let d = derive(&eomgen::generators::planar_pendulum(4));
    let m = &d.model;
    let f = m.coordinates.len();
    let mut symbols = std::collections::HashMap::new();
    for (p, v) in &m.parameters {
        symbols.insert(p.clone(), Source::Const(*v));
    }
    for (i, q) in m.coordinates.iter().enumerate() {
        symbols.insert(q.clone(), Source::Slot(i));
        symbols.insert(Model::velocity(q), Source::Slot(f + i));
    }
    symbols.insert(m.time.clone(), Source::Slot(2 * f));
    symbols.insert("u".into(), Source::Expr(eomgen::parser::parse("cos(t)/2").unwrap()));
    let exprs: Vec<eomgen::expr::Expr> =
        d.eom.mass_matrix.iter().flatten().chain(&d.eom.h).chain(&d.eom.q).map(eomgen::cas::to_expr).collect();
    let p = Program::compile(&exprs, &symbols).unwrap();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    for _ in 0..20 {
        let slots: Vec<f64> = (0..=2 * f).map(|_| rnd()).collect();
        let mut out = vec![0.0; exprs.len()];
        p.eval(&slots, &mut out);
        let mut env = Env::defaults(m);
        for (i, q) in m.coordinates.iter().enumerate() {
            env.set(q, slots[i]);
            env.set(&Model::velocity(q), slots[f + i]);
        }
        env.set(&m.time, slots[2 * f]);
        env.set("u", (slots[2 * f]).cos() / 2.0);
        for (e, got) in exprs.iter().zip(&out) {
            let want = e.eval(&|s| env.get(s)).unwrap();
            assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "{e}: {got} vs {want}");
        }
    }
    // shared subexpressions are compiled once
    assert!(p.len() < exprs.iter().map(|e| e.to_string().len()).sum::<usize>() / 2);
}

#[test]
fn bad_initial_and_inputs_name_their_path() {
    let d = derive(&eomgen::generators::planar_pendulum(2));
    let m = &d.model;
    let e = simulate::parse_initial(m, Some(r#"{"phi3": 1}"#)).unwrap_err().to_string();
    assert!(e.starts_with("--initial.phi3: ") && e.contains("`phi1`") && e.contains("hint"), "{e}");
    let e = simulate::parse_initial(m, Some(r#"{"phi1": true}"#)).unwrap_err().to_string();
    assert!(e.starts_with("--initial.phi1: "), "{e}");
    assert!(simulate::parse_initial(m, Some("[1]")).unwrap_err().to_string().contains("JSON object"));
    assert_eq!(simulate::parse_initial(m, Some(r#"{"phi2_dot": "l1*2"}"#)).unwrap(), vec![0.0, 0.0, 0.0, 1.0]);
    let e = simulate::parse_inputs(m, Some(r#"{"tau": "sin(t)"}"#)).unwrap_err().to_string();
    assert!(e.starts_with("--inputs.tau: ") && e.contains("`u`"), "{e}");
    let e = simulate::parse_inputs(m, Some(r#"{"u": "sin(3*s)"}"#)).unwrap_err().to_string();
    assert!(e.starts_with("--inputs.u: unknown symbol `s`"), "{e}");
    let e = simulate::parse_inputs(m, Some(r#"{"u": "sin(3*"}"#)).unwrap_err().to_string();
    assert!(e.starts_with("--inputs.u: "), "{e}");
}

#[test]
fn every_operation_compiles_like_tree_evaluation() {
    let mut symbols = std::collections::HashMap::new();
    symbols.insert("x".to_string(), Source::Slot(0));
    symbols.insert("y".to_string(), Source::Slot(1));
    symbols.insert("a".to_string(), Source::Const(0.75));
    let texts = ["x^(-1/2)", "sqrt(x)*exp(y) - log(x)/tan(y)", "x^y + a^3/x^2", "sin(a*x)*cos(y)^2", "(x + y)^(3/2)"];
    let exprs: Vec<eomgen::expr::Expr> =
        texts.iter().map(|t| eomgen::cas::to_expr(&eomgen::cas::to_atom(&eomgen::parser::parse(t).unwrap()))).collect();
    let p = Program::compile(&exprs, &symbols).unwrap();
    for (x, y) in [(0.3, 1.1), (2.5, 0.2), (1.7, -0.4)] {
        let mut out = vec![0.0; exprs.len()];
        p.eval(&[x, y], &mut out);
        for (e, got) in exprs.iter().zip(&out) {
            let want =
                e.eval(&|s| [("x", x), ("y", y), ("a", 0.75)].iter().find(|(n, _)| *n == s).map(|p| p.1)).unwrap();
            assert!((got - want).abs() <= 1e-13 * (1.0 + want.abs()), "{e} at ({x}, {y}): {got} vs {want}");
        }
    }
    let unknown = Program::compile(&[eomgen::expr::Expr::sym("z")], &symbols).unwrap_err().to_string();
    assert!(unknown.contains("`z`"));
}
