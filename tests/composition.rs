//! Every capability on every model class (issue 23): the consumers `simulate`,
//! `--equilibrium` and `--frf` on models derived on named intermediates (a URDF robot,
//! a spatial chain) and on constrained models (holonomic and nonholonomic), each cell
//! checked against something independent of the compiled evaluator:
//!
//! - the UR5's q̈ in the simulator against Pinocchio's M and h (stored fixture);
//! - the rolling wheel's motion against the notes' closed form (2.112, 2.113), rolling
//!   straight and on a circle;
//! - every constrained example: Φ and Ψ along the run, energy, and the constraint
//!   forces against the full equations M q̈ + h − Q = Aᵀ ν with q̈ from differences of
//!   the simulated velocities;
//! - equilibria: a constrained pendulum in closed form (position and poles ±i√(g/l)),
//!   a spatial chain on intermediates against its expanded form;
//! - frequency responses: a spatial chain on intermediates against its expanded form
//!   (force and ground excitation), the rolling wheel (nonholonomic) against the
//!   response of its second-order equations written out in the test.
mod common;

use std::path::Path;

use common::*;
use eomgen::eval::Env;
use eomgen::intermediates::Form;
use eomgen::model::Model;
use eomgen::simulate::{self, Simulator};
use eomgen::{equilibrium, frf, Derivation, Options};
use nalgebra::{Complex, DMatrix, DVector};

/// An example of examples/constrained.
fn constrained(name: &str) -> Model {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
    eomgen::model::load(&p).unwrap()
}

fn derive(m: Model) -> Derivation {
    eomgen::derive(m, &Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn derive_in(m: Model, form: Form) -> Derivation {
    eomgen::derive(m, &Options { form, ..Options::default() }).unwrap_or_else(|e| panic!("{e}"))
}

fn sim_options(initial: Vec<f64>, t_end: f64, dt_out: f64) -> simulate::Options {
    simulate::Options { t_end, dt_out, rtol: 1e-10, atol: 1e-12, initial, inputs: vec![] }
}

/// The initial state from `--initial` text, made consistent as the CLI does.
fn initial(d: &Derivation, text: &str) -> Vec<f64> {
    let (z, given) = simulate::parse_initial_given(&d.model, Some(text)).unwrap();
    simulate::consistent_initial(d, &z, &given).unwrap_or_else(|e| panic!("{e}")).0
}

fn column(traj: &simulate::Trajectory, name: &str) -> Vec<f64> {
    let f = traj.coordinates.len();
    let i = traj
        .coordinates
        .iter()
        .position(|q| q == name)
        .or_else(|| traj.coordinates.iter().position(|q| Model::velocity(q) == name).map(|i| i + f))
        .unwrap_or_else(|| panic!("no column {name}"));
    traj.states.iter().map(|z| z[i]).collect()
}

// ---------------------------------------------------------------------------------
// Robots and spatial chains on named intermediates.

fn ur5() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_robot.urdf");
    let i = eomgen::import::urdf::import_file(&path).unwrap_or_else(|e| panic!("{e}"));
    eomgen::model::from_str(&i.json).unwrap()
}

/// The simulator's q̈ of the UR5 (intermediates compiled in order) equals
/// M⁻¹(−h) of Pinocchio's crba and rnea at the 20 stored states (no input: Q = 0).
#[test]
fn ur5_simulator_accelerations_match_pinocchio() {
    let d = derive(ur5());
    assert!(!d.intermediates.is_empty(), "the UR5 is derived on intermediates");
    let sim = Simulator::new(&d, &[]).unwrap_or_else(|e| panic!("{e}"));
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_pinocchio.json")).unwrap(),
    )
    .unwrap();
    let n = 6;
    for s in reference["states"].as_array().unwrap() {
        let q: Vec<f64> = (0..n).map(|i| s["q"][i].as_f64().unwrap()).collect();
        let v: Vec<f64> = (0..n).map(|i| s["v"][i].as_f64().unwrap()).collect();
        let m = DMatrix::from_fn(n, n, |i, j| s["M"][i][j].as_f64().unwrap());
        let h = DVector::from_fn(n, |i, _| s["h"][i].as_f64().unwrap());
        let qdd = m.lu().solve(&-h).unwrap();
        let mut z: Vec<f64> = q.iter().chain(&v).copied().collect();
        z.extend([0.0, 0.0]);
        let mut dz = vec![0.0; z.len()];
        sim.derivative(0.0, &z, &mut dz);
        for i in 0..n {
            assert_close(dz[i], v[i], 1e-15, "q̇");
            assert_close(dz[n + i], qdd[i], 1e-9, &format!("q̈[{i}]"));
        }
    }
}

/// `simulate` of the UR5: the 1 s gravity drop from rest at q = 0 against Pinocchio's
/// ABA integrated by RK4 at 1 ms (the `drop` of tests/data/ur5_pinocchio.json, written
/// by benches/pinocchio_urdf.py --drop).
#[test]
fn ur5_drop_matches_pinocchio() {
    let d = derive(ur5());
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_pinocchio.json")).unwrap(),
    )
    .unwrap();
    let traj = simulate::run(&d, &sim_options(vec![0.0; 12], 1.0, 0.5), &mut |_| {}).unwrap();
    let end = traj.states.last().unwrap();
    for i in 0..6 {
        assert_close(end[i], reference["drop"]["q"][i].as_f64().unwrap(), 1e-7, &format!("q[{i}](1 s)"));
        assert_close(end[6 + i], reference["drop"]["v"][i].as_f64().unwrap(), 1e-7, &format!("v[{i}](1 s)"));
    }
}

/// The UR5 simulated for 1 s keeps T + V, and its equilibrium search from the issue's
/// guess ends at a root of h − Q evaluated by tree evaluation of the intermediates.
#[test]
fn ur5_simulates_and_rests() {
    let d = derive(ur5());
    let z0 = initial(&d, r#"{"shoulder_lift_joint": -1.0, "elbow_joint": 0.5}"#);
    let traj = simulate::run(&d, &sim_options(z0, 1.0, 0.1), &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let e0 = traj.energy(0);
    let e1 = traj.energy(traj.t.len() - 1);
    assert!((e1 - e0).abs() <= 1e-7 * e0.abs().max(1.0), "energy drift {}", e1 - e0);
    assert!(column(&traj, "shoulder_lift_joint").iter().any(|x| (x + 1.0).abs() > 0.1), "the arm falls");

    let mut guess = vec![0.0; 6];
    guess[1] = -1.5;
    let e = equilibrium::find(&d, &guess).unwrap_or_else(|e| panic!("{e}"));
    let mut env = Env::defaults(&d.model);
    for (q, x) in d.model.coordinates.iter().zip(&e.point) {
        env.set(q, *x);
    }
    for (name, a) in &d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    for i in 0..6 {
        let r = env.num(&d.eom.h[i]) - env.num(&d.eom.q[i]);
        assert!(r.abs() < 1e-9, "h − Q = {r} at {:?}", e.point);
    }
    assert_eq!(e.poles.len(), 12);
}

/// A spatial chain (4 DOF) derived both ways: equal equilibria and poles, equal
/// frequency responses under force and ground excitation (a spring to a support
/// displacement x0 on the first joint, so that ground excitation goes through the
/// intermediates of h).
#[test]
fn spatial_chain_on_intermediates_matches_the_expanded_form() {
    let mut json: serde_json::Value = serde_json::from_str(&eomgen::generators::spatial_chain(2)).unwrap();
    json["parameters"]["k"] = serde_json::json!(30.0);
    json["parameters"]["x0"] = serde_json::json!(0.0);
    json["potential"] = serde_json::json!(["1/2*k*(a1 - x0)^2 + 1/2*k*b2^2"]);
    let m = eomgen::model::from_str(&json.to_string()).unwrap();
    let (di, de) = (derive_in(m.clone(), Form::Intermediates), derive_in(m, Form::Expanded));
    assert!(!di.intermediates.is_empty() && de.intermediates.is_empty());

    let guess = [0.3, -0.2, 0.1, 0.2];
    let (ei, ee) = (equilibrium::find(&di, &guess).unwrap(), equilibrium::find(&de, &guess).unwrap());
    for (a, b) in ei.point.iter().zip(&ee.point) {
        assert_close(*a, *b, 1e-10, "equilibrium");
    }
    assert!(ei.point.iter().all(|x| x.abs() < 1e-9), "hanging straight down: {:?}", ei.point);
    let sorted = |p: &[eomgen::state_space::numeric::Pole]| {
        let mut v: Vec<(f64, f64)> = p.iter().map(|p| (p.re, p.im)).collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
        v
    };
    for (a, b) in sorted(&ei.poles).iter().zip(&sorted(&ee.poles)) {
        assert_close(a.1, b.1, 1e-8, "pole");
    }

    let freqs: Vec<f64> = (1..=40).map(|k| 0.05 * k as f64).collect();
    for excitation in [frf::Excitation::Force, frf::Excitation::Ground { displacement: "x0".into(), rate: None }] {
        let (pi, pe) = (frf::plant(&di, &excitation).unwrap(), frf::plant(&de, &excitation).unwrap());
        let (ri, re) = (frf::compute(&pi, &freqs), frf::compute(&pe, &freqs));
        let mut largest = 0.0f64;
        for (a, b) in ri.magnitude.iter().flatten().flatten().zip(re.magnitude.iter().flatten().flatten()) {
            assert_close(*a, *b, 1e-9, &format!("|H| under {excitation:?}"));
            largest = largest.max(a.abs());
        }
        assert!(largest > 1e-3, "a response under {excitation:?}");
    }
}

// ---------------------------------------------------------------------------------
// Constrained models through simulate.

/// Notes 2.112, 2.113: the upright wheel has constant β̇ and γ̇ (M_r constant, h_r = 0),
/// so it rolls straight (γ̇ = 0), x = x₀ − R β̇ t cos γ₀, or on a circle of radius
/// R β̇ / γ̇.
#[test]
fn rolling_wheel_rolls_straight_and_on_a_circle() {
    let d = derive(constrained("rolling_wheel"));
    let r = 0.3;
    // Straight, heading 0.4.
    let z0 = initial(&d, r#"{"beta_dot": 2.0, "gamma": 0.4}"#);
    let traj = simulate::run(&d, &sim_options(z0, 2.0, 0.05), &mut |_| {}).unwrap();
    let (x, y, xd) = (column(&traj, "x"), column(&traj, "y"), column(&traj, "x_dot"));
    for (k, t) in traj.t.iter().enumerate() {
        assert_close(x[k], -r * 2.0 * t * 0.4f64.cos(), 1e-9, "x straight");
        assert_close(y[k], -r * 2.0 * t * 0.4f64.sin(), 1e-9, "y straight");
        assert_close(xd[k], -r * 2.0 * 0.4f64.cos(), 1e-12, "x_dot straight");
    }
    assert!(x.last().unwrap().abs() > 1.0, "the wheel moves: x = {}", x.last().unwrap());
    // On a circle.
    let (bd, gd) = (2.0, 0.7);
    let z0 = initial(&d, &format!(r#"{{"beta_dot": {bd}, "gamma_dot": {gd}}}"#));
    let traj = simulate::run(&d, &sim_options(z0, 3.0, 0.05), &mut |_| {}).unwrap();
    let (x, y) = (column(&traj, "x"), column(&traj, "y"));
    let rho = r * bd / gd;
    for (k, t) in traj.t.iter().enumerate() {
        assert_close(x[k], -rho * (gd * t).sin(), 1e-8, "x circle");
        assert_close(y[k], rho * ((gd * t).cos() - 1.0), 1e-8, "y circle");
    }
    let c = traj.constraints.unwrap();
    assert!(c.nonholonomic < 1e-12, "|Ψ| = {}", c.nonholonomic);
}

/// Every constrained example simulated for 2 s from a consistent state: Φ and Ψ hold,
/// the energy balance closes (scleronomic examples), and λ, μ satisfy the full
/// equations M q̈ + h − Q = Aᵀ ν, with q̈ from fourth-order central differences of the simulated q̇.
#[test]
fn constrained_examples_simulate_on_their_constraints() {
    let starts = [
        ("rolling_wheel", r#"{"beta_dot": 2.0, "gamma_dot": 0.5}"#),
        ("rolling_disc", r#"{"q2": 0.3, "q3_dot": 4.0, "q1_dot": 0.5}"#),
        ("four_bar", r#"{"theta2": 1.0, "theta3": 0.5, "theta4": 1.5, "theta2_dot": 3.0}"#),
        ("slider_crank", r#"{"phi_dot": 5.0}"#),
        ("disc_on_incline", r#"{"phi_dot": 1.0}"#),
    ];
    for (name, text) in starts {
        let d = derive(constrained(name));
        let r = d.constraints.as_ref().unwrap();
        let z0 = initial(&d, text);
        let dt = 0.001;
        let traj = match simulate::run(&d, &sim_options(z0, 0.3, dt), &mut |_| {}) {
            Ok(t) => t,
            Err(e) => panic!("{name}: {e}"),
        };
        let c = traj.constraints.unwrap();
        assert!(c.holonomic < 1e-10, "{name}: |Φ| = {}", c.holonomic);
        assert!(c.nonholonomic < 1e-10, "{name}: |Ψ| = {}", c.nonholonomic);
        assert!(c.drift < 1e-6, "{name}: drift {}", c.drift);
        if !traj.rheonomic {
            let err = traj.balance_error();
            let scale = traj.energy(0).abs().max(1.0);
            assert!(err.abs() < 1e-7 * scale, "{name}: energy balance {err}");
        }
        let f = d.model.dof();
        let nh = r.holonomic.len();
        assert_eq!(traj.force_names.len(), nh + r.nonholonomic.len());
        let mut worst = 0.0f64;
        for k in 2..traj.t.len() - 2 {
            let mut env = Env::defaults(&d.model);
            env.set(&d.model.time, traj.t[k]);
            for (i, q) in d.model.coordinates.iter().enumerate() {
                env.set(q, traj.states[k][i]);
                env.set(&Model::velocity(q), traj.states[k][f + i]);
                // Fourth-order central difference of the simulated velocity.
                let v = |j: usize| traj.states[j][f + i];
                let a = (v(k - 2) - 8.0 * v(k - 1) + 8.0 * v(k + 1) - v(k + 2)) / (12.0 * dt);
                env.set(&Model::acceleration(q), a);
            }
            let nu = &traj.forces[k];
            let scale = 1.0 + nu.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..f {
                let mq: f64 = (0..f)
                    .map(|j| {
                        env.num(&d.eom.mass_matrix[i][j])
                            * env.get(&Model::acceleration(&d.model.coordinates[j])).unwrap()
                    })
                    .sum();
                let lhs = mq + env.num(&d.eom.h[i]) - env.num(&d.eom.q[i]);
                let at: f64 = (0..nu.len()).map(|c| env.num(&r.jacobian[c][i]) * nu[c]).sum();
                worst = worst.max((lhs - at).abs() / scale);
            }
        }
        eprintln!("{name}: max |M q̈ + h − Q − Aᵀν| / (1 + |ν|) = {worst:.2e}");
        assert!(worst < 1e-6, "{name}: M q̈ + h − Q − Aᵀν = {worst}");
    }
}

/// The consistent initial state: dependent coordinates solved, dependent velocities
/// computed; a given value that violates a constraint is an error naming it.
#[test]
fn constrained_initial_states() {
    let d = derive(constrained("rolling_wheel"));
    let z = initial(&d, r#"{"beta_dot": 2.0}"#);
    assert_close(z[4], -0.3 * 2.0, 1e-15, "x_dot from the constraint");
    let (z, given) = simulate::parse_initial_given(&d.model, Some(r#"{"beta_dot": 2.0, "x_dot": 1.0}"#)).unwrap();
    let e = simulate::consistent_initial(&d, &z, &given).unwrap_err().to_string();
    assert!(e.starts_with("--initial.x_dot: `x_dot` = 1 violates `constraints.nonholonomic[0]` = 1.6"), "{e}");

    let d = derive(constrained("slider_crank"));
    let z = initial(&d, "{}");
    let r = d.constraints.as_ref().unwrap();
    let mut env = Env::defaults(&d.model);
    for (q, x) in d.model.coordinates.iter().zip(&z) {
        env.set(q, *x);
    }
    for phi in &r.holonomic {
        assert!(env.num(phi).abs() < 1e-12, "Φ = {}", env.num(phi));
    }
    // A given dependent coordinate is the start of Newton's method: it picks the branch
    // and is reported where the solution moved it.
    let dep = d.model.coordinates[r.holonomic_dependent[0]].clone();
    let text = format!(r#"{{"{dep}": {}}}"#, z[r.holonomic_dependent[0]] + 0.01);
    let (z1, given) = simulate::parse_initial_given(&d.model, Some(&text)).unwrap();
    let (z1, notes) = simulate::consistent_initial(&d, &z1, &given).unwrap();
    assert_close(z1[r.holonomic_dependent[0]], z[r.holonomic_dependent[0]], 1e-12, "the same solution");
    assert!(notes.iter().any(|n| n.starts_with(&format!("{dep} = ")) && n.contains("given")), "{notes:?}");
    // No position on the constraints near the start: an error naming the constraint.
    let d = derive(constrained("four_bar"));
    let (z, given) = simulate::parse_initial_given(&d.model, Some("{}")).unwrap();
    let e = simulate::consistent_initial(&d, &z, &given).unwrap_err().to_string();
    assert!(e.starts_with("--initial: no position on the constraints near the given values: `constraints.holonomic[0]` = -2.000000e-1"), "{e}");
}

/// A particle on the unit circle with y dependent: A_d = 2y is singular at y = 0.
/// Started there, the run stops at once with the time and the state. Started at the
/// top with ẋ = 1, it passes y = 0 at t = π/2 (where q̇_d = T q̇_i stays finite along
/// the motion) and follows x = sin t, y = cos t on the other side.
#[test]
fn a_singular_dependent_jacobian_stops_the_run_with_time_and_state() {
    let d = derive(model(
        r#"{"name": "ring", "coordinates": ["x", "y"], "parameters": {"m": 1},
            "bodies": [{"name": "p", "mass": "m", "position": ["x", "y", "0"]}],
            "constraints": {"holonomic": ["x^2 + y^2 - 1"], "dependent": ["y"]}}"#,
    ));
    let z0 = initial(&d, r#"{"x": 0, "y": 1, "x_dot": 1}"#);
    let traj = match simulate::run(&d, &sim_options(z0, 3.0, 0.01), &mut |_| {}) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    };
    for (k, t) in traj.t.iter().enumerate() {
        assert_close(traj.states[k][0], t.sin(), 1e-7, "x");
        assert_close(traj.states[k][1], t.cos(), 1e-7, "y");
    }
    let (z, given) = simulate::parse_initial_given(&d.model, Some(r#"{"x": 1, "y": 0, "x_dot": 0.5}"#)).unwrap();
    let e = match simulate::consistent_initial(&d, &z, &given) {
        Ok(_) => panic!("a singular start is accepted"),
        Err(e) => e,
    };
    assert!(matches!(e, simulate::Error::Singular { t, .. } if t == 0.0), "{e}");
    assert!(e.to_string().starts_with("the constraint Jacobian A_d in the dependent velocities `y_dot` is singular at t = 0 s, x = 1.000000, y = 0.000000"), "{e}");
    // A state of the wrong length from the library is an error, not a panic.
    let e = simulate::run(&d, &sim_options(vec![0.0; 3], 1.0, 0.1), &mut |_| {}).map(|_| ()).unwrap_err();
    assert!(e.to_string().starts_with("--initial: 3 values for 4 coordinates and velocities"), "{e}");
}

// ---------------------------------------------------------------------------------
// Constrained models through equilibrium and FRF.

/// A pendulum written in x, y with x² + y² = l² (y dependent): the equilibrium at
/// x = 0, y = −l and its poles ±i√(g/l), in closed form.
#[test]
fn constrained_pendulum_equilibrium_in_closed_form() {
    let d = derive(model(
        r#"{"name": "cpend", "coordinates": ["x", "y"], "parameters": {"m": 1.5, "l": 0.8, "g": 9.81},
            "bodies": [{"name": "p", "mass": "m", "position": ["x", "0", "y"]}],
            "gravity": ["0", "0", "-g"],
            "constraints": {"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["y"]}}"#,
    ));
    let e = equilibrium::find(&d, &[0.3, -0.6]).unwrap_or_else(|e| panic!("{e}"));
    assert_close(e.point[0], 0.0, 1e-12, "x*");
    assert_close(e.point[1], -0.8, 1e-12, "y*");
    let w = (9.81f64 / 0.8).sqrt();
    assert_eq!(e.poles.len(), 2);
    for p in &e.poles {
        assert_close(p.re, 0.0, 1e-9, "Re");
        assert_close(p.im.abs(), w, 1e-9, "|Im|");
    }
    assert_eq!(e.stable, Some(true));
    // The upright one is unstable.
    let up = equilibrium::find(&d, &[0.1, 0.7]).unwrap();
    assert_close(up.point[1], 0.8, 1e-12, "y* upright");
    assert_eq!(up.stable, Some(false));
}

/// The rolling wheel (nonholonomic) rests wherever it stands: the least-norm Newton
/// step keeps the guess, and its poles are those of A at rest (all zero).
#[test]
fn nonholonomic_equilibrium_keeps_the_guess() {
    let d = derive(constrained("rolling_wheel"));
    let e = equilibrium::find(&d, &[0.5, -0.2, 1.0, 0.3]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(e.point, vec![0.5, -0.2, 1.0, 0.3]);
    assert_eq!(e.poles.len(), 6);
    assert!(e.poles.iter().all(|p| p.re.abs() < 1e-12 && p.im.abs() < 1e-12), "{:?}", e.poles);
}

/// The rolling wheel's frequency response about rolling straight: the plant's
/// C_z (iΩ I − A)⁻¹ B against the second-order equations written out here,
/// [iΩ M + C + G + (K + N)(iΩ I − E)⁻¹ T_s] V = F, X_s = (iΩ I − E)⁻¹ T_s V.
#[test]
fn nonholonomic_frequency_response_equals_its_second_order_equations() {
    let d = derive(constrained("rolling_wheel"));
    let n = d.numeric.as_ref().unwrap();
    let get = |k: &str| n.matrices.iter().find(|(name, _)| *name == k).unwrap().1.clone();
    let (m, c, g, k, nn, f) = (get("M"), get("C"), get("G"), get("K"), get("N"), get("F"));
    let cl = d.linearized.as_ref().unwrap().constrained.as_ref().unwrap();
    let env = Env::defaults(&d.model);
    let e = eomgen::state_space::evaluate(&env, &cl.position_rates);
    let ts = eomgen::state_space::evaluate(&env, &cl.velocity_map);
    let p = frf::plant(&d, &frf::Excitation::Force).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.outputs, cl.positions);
    let cplx = |a: &DMatrix<f64>| a.map(|x| Complex::new(x, 0.0));
    for &hz in &[0.1, 0.5, 2.0] {
        let w = 2.0 * std::f64::consts::PI * hz;
        let iw = Complex::new(0.0, w);
        let ns = e.nrows();
        let shift = DMatrix::<Complex<f64>>::identity(ns, ns) * iw - cplx(&e);
        let ts_v = shift.clone().lu().solve(&cplx(&ts)).unwrap();
        let dyn_ = cplx(&m) * iw + cplx(&(c.clone() + g.clone())) + cplx(&(k.clone() + nn.clone())) * &ts_v;
        let v = dyn_.lu().solve(&cplx(&f)).unwrap();
        let xs = &ts_v * v;
        let h = p.response(w).unwrap();
        for r in 0..ns {
            for s in 0..f.ncols() {
                let (a, b) = (h[(r, s)], xs[(r, s)]);
                assert!((a - b).norm() <= 1e-10 * (1.0 + b.norm()), "H[{r}][{s}] at {hz} Hz: {a} vs {b}");
            }
        }
    }
    // A steering torque turns the heading: |H(γ, M_γ)| = 4/(m R² Ω²) at Ω.
    let w = 1.0;
    let h = p.response(w).unwrap();
    let gamma = cl.positions.iter().position(|q| q == "gamma").unwrap();
    assert_close(h[(gamma, 1)].norm(), 4.0 / (2.0 * 0.09 * w * w), 1e-10, "|H(gamma, M_gamma)|");
}

// ---------------------------------------------------------------------------------
// The matrix: every model class through every consumer.

/// A rigid body on a spring-loaded two-axis joint written with small angles (notes
/// 2.49), and the Cardan body of tests/kinematics.rs with a `matrix` frame, both with
/// springs so that they have an equilibrium.
fn small_angle_and_matrix_models() -> Vec<(String, Model, &'static str)> {
    vec![
        ("small angles".into(), model(SMALL_ANGLES), r#"{"a": 0.1, "b_dot": 0.5}"#),
        ("matrix frame".into(), model(MATRIX_FRAME), r#"{"alpha": 0.2, "z_dot": 0.5}"#),
    ]
}

/// The UR5 with a `linearize` reference (the arm stretched out sideways).
fn ur5_linearized() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ur5_robot.urdf");
    let i = eomgen::import::urdf::import_file(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&i.json).unwrap();
    v["linearize"] = serde_json::json!({"point": {"shoulder_pan_joint": "0", "shoulder_lift_joint": "-pi/2", "elbow_joint": "0.3",
        "wrist_1_joint": "0", "wrist_2_joint": "0", "wrist_3_joint": "0"}});
    eomgen::model::from_str(&v.to_string()).unwrap()
}

/// h − Q (or of a constrained model h_r − Q_r and Φ) at q, q̇ = 0 by tree evaluation
/// (intermediates evaluated in order): independent of the compiled evaluator.
fn static_residual(d: &Derivation, q: &[f64]) -> f64 {
    let mut env = Env::defaults(&d.model);
    for (name, x) in d.model.coordinates.iter().zip(q) {
        env.set(name, *x);
    }
    if let Some(l) = &d.model.linearize {
        for (u, e) in d.model.inputs.iter().zip(&l.inputs) {
            let v = env.num(&eomgen::cas::to_atom(e));
            env.set(u, v);
        }
    }
    for (name, a) in &d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    let rows: Vec<f64> = match &d.constraints {
        None => d.eom.h.iter().zip(&d.eom.q).map(|(h, x)| env.num(h) - env.num(x)).collect(),
        Some(r) => {
            let mut v: Vec<f64> = r.h.iter().zip(&r.q).map(|(h, x)| env.num(h) - env.num(x)).collect();
            v.extend(r.holonomic.iter().map(|p| env.num(p)));
            v
        }
    };
    rows.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Each model class (planar explicit, spatial on intermediates, URDF, holonomic,
/// nonholonomic, a time-varying reference, small angles, a matrix frame) through each
/// consumer (JSON, Rust, LaTeX, linearization with its numeric section, simulate,
/// equilibrium, FRF). Every cell works and is checked (simulate: the energy balance or
/// the constraints; equilibrium: the residual by tree evaluation; FRF: finite and equal
/// on the grid and dense routes), or refuses with the reason.
#[test]
fn every_model_class_through_every_consumer() {
    let mut classes: Vec<(String, Model, &str)> = vec![
        ("planar explicit".into(), example("double_pendulum"), r#"{"phi1": 0.3}"#),
        (
            "spatial on intermediates".into(),
            eomgen::model::from_str(&eomgen::generators::spatial_chain(2)).unwrap(),
            r#"{"a1": 0.3, "b2": -0.2}"#,
        ),
        ("URDF".into(), ur5_linearized(), r#"{"shoulder_lift_joint": -1.0}"#),
        ("holonomic".into(), constrained("slider_crank"), r#"{"phi_dot": 3.0}"#),
        ("nonholonomic".into(), constrained("rolling_wheel"), r#"{"beta_dot": 2.0, "gamma_dot": 0.3}"#),
        ("time-varying reference".into(), example("rotating_roll"), r#"{"theta": 0.01, "phi_dot": 100}"#),
    ];
    classes.extend(small_angle_and_matrix_models());
    let mut table = Vec::new();
    for (class, m, start) in classes {
        let d = derive(m);
        let mut row = vec![class.clone()];
        // Emitters.
        let json = eomgen::emit::json::to_string(&d);
        assert!(json.contains("\"mass_matrix\""), "{class}: JSON");
        let doc = eomgen::emit::ir::doc(&d);
        assert!(eomgen::emit::rust::module(&doc, "test").contains("pub fn rhs"), "{class}: Rust");
        let tex = eomgen::emit::latex::latex(&doc, &eomgen::emit::latex::LatexOptions::default());
        assert!(tex.contains("M"), "{class}: LaTeX");
        row.push("json rust latex".into());
        // Linearization and its numeric section.
        let n = d.numeric.as_ref().unwrap_or_else(|| panic!("{class}: a numeric section"));
        let (a, _) = n.state_space.as_ref().unwrap_or_else(|| panic!("{class}: A, B"));
        assert!(a.iter().all(|x| x.is_finite()), "{class}: A finite");
        row.push(format!("A {}x{}", a.nrows(), a.ncols()));
        // simulate.
        let (z, given) = simulate::parse_initial_given(&d.model, Some(start)).unwrap();
        let (z, _) = simulate::consistent_initial(&d, &z, &given).unwrap_or_else(|e| panic!("{class}: {e}"));
        let traj = match simulate::run(&d, &sim_options(z, 0.2, 0.01), &mut |_| {}) {
            Ok(t) => t,
            Err(e) => panic!("{class}: simulate: {e}"),
        };
        if !traj.rheonomic {
            let err = traj.balance_error();
            assert!(err.abs() <= 1e-7 * traj.energy(0).abs().max(1.0), "{class}: energy balance {err}");
        }
        if let Some(c) = traj.constraints {
            assert!(c.holonomic < 1e-10 && c.nonholonomic < 1e-10, "{class}: {c:?}");
        }
        assert!(traj.states.last().unwrap() != &traj.states[0], "{class}: it moves");
        row.push(format!("simulate E err {:.1e}", traj.balance_error()));
        // equilibrium, from the state simulated to (coordinates only).
        let guess: Vec<f64> = traj.states.last().unwrap()[..d.model.dof()].to_vec();
        match equilibrium::find(&d, &guess) {
            Ok(e) => {
                let r = static_residual(&d, &e.point);
                assert!(r < 1e-8, "{class}: equilibrium residual {r} by tree evaluation at {:?}", e.point);
                row.push(format!("equilibrium free {}", e.free));
            }
            // A gyroscopic rotor about a spinning reference has none at rest nearby.
            Err(e) => row.push(format!("equilibrium: {e}")),
        }
        // FRF.
        let freqs = [0.3, 1.0, 3.0];
        match frf::plant(&d, &frf::Excitation::Force) {
            Ok(p) => {
                let (g, dense) = (frf::compute(&p, &freqs), frf::compute_dense(&p, &freqs));
                for (x, y) in g.magnitude.iter().flatten().flatten().zip(dense.magnitude.iter().flatten().flatten()) {
                    assert!(x.is_finite() && (x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{class}: FRF {x} vs {y}");
                }
                row.push("frf".into());
            }
            Err(e) => panic!("{class}: FRF: {e}"),
        }
        table.push(row.join(" | "));
    }
    eprintln!("{}", table.join("\n"));
}

/// The quadruped of tests/data/quadruped.urdf with `--floating-base`, through the
/// consumers: `simulate` from rest falls freely (no joint moves, the trunk's height is
/// 1 − g t²/2), and `--equilibrium` refuses with the reason: the weight along the
/// trunk's height is balanced nowhere.
#[test]
fn a_floating_quadruped_falls_freely_and_has_no_equilibrium() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/quadruped.urdf");
    let options = eomgen::import::urdf::Options { floating_base: true, ..Default::default() };
    let i = eomgen::import::urdf::import_file_with(&urdf, &options).unwrap_or_else(|e| panic!("{e}"));
    let d = derive(eomgen::model::from_str(&i.json).unwrap());
    let f = d.model.dof();
    let mut z0 = vec![0.0; 2 * f];
    z0[2] = 1.0;
    z0[6 + 1] = 0.4; // fl_thigh_joint: an asymmetric pose
    let traj = simulate::run(&d, &sim_options(z0.clone(), 0.2, 0.1), &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let end = traj.states.last().unwrap();
    for i in 0..2 * f {
        let expected = if i == 2 {
            1.0 - 9.81 * 0.2 * 0.2 / 2.0
        } else if i == f + 2 {
            -9.81 * 0.2
        } else {
            z0[i]
        };
        assert_close(end[i], expected, 1e-9, &format!("state {i} after 0.2 s"));
    }
    let e = equilibrium::find(&d, &z0[..f]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "h − Q along `trunk_z` is 1.255680e2 at rest wherever the coordinates are (the guess and four positions about it): nothing balances it, so there is no static equilibrium (as for a free-floating body under gravity)"
    );
}

/// `simulate` warns, with the joint and the time, where a trajectory leaves a position
/// or velocity limit of the model's `limits`.
#[test]
fn leaving_a_limit_is_a_warning_with_time_and_joint() {
    let m = eomgen::model::from_str(
        r#"{"name": "pendulum", "coordinates": ["phi"], "parameters": {"m": 1, "l": 1, "g": 9.81},
            "bodies": [{"name": "bob", "mass": "m", "position": ["l*sin(phi)", "0", "-l*cos(phi)"]}],
            "gravity": ["0", "0", "-g"],
            "limits": {"phi": {"lower": "-1/2", "upper": "pi/6", "velocity": "2", "effort": "5"}}}"#,
    )
    .unwrap();
    let d = derive(m);
    let traj = simulate::run(&d, &sim_options(vec![0.0, 1.7], 1.0, 0.01), &mut |_| {}).unwrap();
    assert_eq!(
        simulate::limit_warnings(&d, &traj),
        ["`phi` leaves its position limits [-0.5, 0.5235987755982988] at t = 0.4099 s",]
    );
    let traj = simulate::run(&d, &sim_options(vec![0.4, 2.5], 1.0, 0.01), &mut |_| {}).unwrap();
    assert_eq!(
        simulate::limit_warnings(&d, &traj),
        [
            "`phi` leaves its position limits [-0.5, 0.5235987755982988] at t = 0.0517 s",
            "`phi` leaves its velocity limit |phi_dot| <= 2 at t = 0.0000 s",
        ]
    );
}

/// The small-angle and matrix-frame classes on the named-intermediates route (issue 23
/// item 1: every feature on the one route) through the consumers: the state matrix,
/// `simulate`, `--equilibrium` and the FRF equal those of the expanded route.
#[test]
fn small_angle_and_matrix_classes_on_intermediates_equal_the_expanded_route_in_every_consumer() {
    for (class, m, start) in small_angle_and_matrix_models() {
        let (e, i) = (derive_in(m.clone(), Form::Expanded), derive_in(m, Form::Intermediates));
        assert!(e.intermediates.is_empty() && !i.intermediates.is_empty(), "{class}: the two routes");
        let a = |d: &Derivation| d.numeric.as_ref().unwrap().state_space.as_ref().unwrap().0.clone();
        let (ae, ai) = (a(&e), a(&i));
        assert!((&ae - &ai).amax() <= 1e-10 * (1.0 + ae.amax()), "{class}: A\n{ae}\n{ai}");
        let run = |d: &Derivation| {
            let (z, given) = simulate::parse_initial_given(&d.model, Some(start)).unwrap();
            let (z, _) = simulate::consistent_initial(d, &z, &given).unwrap();
            simulate::run(d, &sim_options(z, 0.5, 0.05), &mut |_| {}).unwrap_or_else(|err| panic!("{class}: {err}"))
        };
        let (te, ti) = (run(&e), run(&i));
        for (x, y) in te.states.iter().flatten().zip(ti.states.iter().flatten()) {
            assert!((x - y).abs() <= 1e-8 * (1.0 + x.abs()), "{class}: simulate {x} vs {y}");
        }
        let guess = vec![0.05; e.model.dof()];
        let (qe, qi) = (equilibrium::find(&e, &guess).unwrap(), equilibrium::find(&i, &guess).unwrap());
        for (x, y) in qe.point.iter().zip(&qi.point) {
            assert!((x - y).abs() <= 1e-10, "{class}: equilibrium {x} vs {y}");
        }
        let freqs = [0.3, 1.0, 3.0];
        let g = |d: &Derivation| frf::compute(&frf::plant(d, &frf::Excitation::Force).unwrap(), &freqs).magnitude;
        for (x, y) in g(&e).iter().flatten().flatten().zip(g(&i).iter().flatten().flatten()) {
            assert!(x.is_finite() && (x - y).abs() <= 1e-9 * (1.0 + x.abs()), "{class}: FRF {x} vs {y}");
        }
    }
}
