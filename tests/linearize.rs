//! Linearization and state space: finite differences of the nonlinear equations,
//! exact symmetry, textbook single- and multi-DOF results, discrete time.
mod common;

use common::*;
use eomgen::eval::Env;
use eomgen::kinematics::Matrix;
use eomgen::model::{self, Model};
use eomgen::state_space::{evaluate, numeric};
use eomgen::{cas, Derivation, Options};
use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

fn derive(m: Model) -> Derivation {
    eomgen::derive(m, &Options::default()).unwrap()
}

/// The reference state at time t: q_r, q̇_r, q̈_r and u_r evaluated.
fn reference_state(d: &Derivation, t: f64) -> Env {
    let m = &d.model;
    let mut env = Env::defaults(m);
    env.set(&m.time, t);
    let lin = d.linearized.as_ref().unwrap();
    let time = &m.time;
    for (i, q) in m.coordinates.iter().enumerate() {
        let r = &lin.reference[i];
        let rd = cas::d(r, time);
        let rdd = cas::d(&rd, time);
        env.set(q, env.num(r));
        env.set(&Model::velocity(q), env.num(&rd));
        env.set(&Model::acceleration(q), env.num(&rdd));
    }
    for (u, r) in m.inputs.iter().zip(&lin.reference_inputs) {
        env.set(u, env.num(r));
    }
    env
}

/// Φ(q, q̇, q̈, u) = M q̈ + h − Q at a state.
fn phi(d: &Derivation, env: &Env) -> DVector<f64> {
    let f = d.model.dof();
    DVector::from_fn(f, |i, _| {
        let mq: f64 = (0..f)
            .map(|j| {
                env.num(&d.eom.mass_matrix[i][j]) * env.get(&Model::acceleration(&d.model.coordinates[j])).unwrap()
            })
            .sum();
        mq + env.num(&d.eom.h[i]) - env.num(&d.eom.q[i])
    })
}

fn fd_column(d: &Derivation, env: &Env, var: &str, h: f64) -> DVector<f64> {
    let mut p = env.clone();
    let mut n = env.clone();
    p.set(var, env.get(var).unwrap() + h);
    n.set(var, env.get(var).unwrap() - h);
    (phi(d, &p) - phi(d, &n)) / (2.0 * h)
}

fn num(env: &Env, m: &Matrix) -> DMatrix<f64> {
    evaluate(env, m)
}

#[test]
fn linear_matrices_equal_finite_differences_of_the_nonlinear_equations() {
    for (name, m) in examples() {
        if m.linearize.is_none() {
            continue;
        }
        check_finite_differences(&name, &derive(m));
    }
}

/// A pendulum whose generalized force depends on u, q and q̇ nonlinearly, about a
/// moving reference with moving reference inputs.
const DRIVEN: &str = r#"{
    "name": "driven", "coordinates": ["phi"], "parameters": {"m": 1.5, "l": 0.8, "g": 9.81, "c": 0.2},
    "inputs": ["u"],
    "bodies": [{"name": "bob", "mass": "m", "position": ["l*sin(phi)", "0", "-l*cos(phi)"]}],
    "gravity": ["0", "0", "-g"],
    "generalized_forces": ["u^2*cos(phi) + c*u*phi_dot^2"],
    "linearize": {"point": {"phi": "1/10*sin(t)"}, "inputs": {"u": "1/2 + t/4"}}
}"#;

#[test]
fn reference_inputs_enter_every_matrix_and_every_output() {
    let d = derive(model(DRIVEN));
    check_finite_differences("driven", &d);
    let lin = d.linearized.as_ref().unwrap();
    // F = ∂Q/∂u = 2 u_r cos(φ_r) + c φ̇_r², exactly.
    let env = reference_state(&d, 0.37);
    let (u, phi, phid) = (0.5 + 0.37 / 4.0, 0.1 * 0.37f64.sin(), 0.1 * 0.37f64.cos());
    assert_close(env.num(&lin.f[0][0]), 2.0 * u * phi.cos() + 0.2 * phid * phid, 1e-12, "F");
    let json: serde_json::Value = serde_json::from_str(&eomgen::emit::json::to_string(&d)).unwrap();
    assert_eq!(json["linearized"]["reference_inputs"], serde_json::json!({"u": "1/2 + t/4"}));
    let doc = eomgen::emit::ir::doc(&d);
    let tex = eomgen::emit::latex::latex(&doc, &eomgen::emit::latex::LatexOptions::default());
    assert!(tex.contains("the reference inputs\n$\\mathbf{u}_{r} = "), "{tex}");
    let code = eomgen::emit::rust::module(&doc, "test");
    assert!(code.contains("pub fn reference_inputs(t: f64, _p: &Params) -> SVector<f64, NU> {"), "{code}");
    assert!(code.contains("    out[0] = 0.5 + t / 4.0;\n"), "{code}");
    // A model without inputs has no `reference_inputs` key.
    let plain = derive(example("inverted_pendulum_springs"));
    assert!(plain.model.inputs.is_empty());
    let json: serde_json::Value = serde_json::from_str(&eomgen::emit::json::to_string(&plain)).unwrap();
    assert!(json["linearized"].get("reference_inputs").is_none());
}

fn check_finite_differences(name: &str, d: &Derivation) {
    {
        let lin = d.linearized.as_ref().unwrap();
        let qs = d.model.coordinates.clone();
        for t in [0.0, 0.37] {
            let env = reference_state(d, t);
            let (mm, c, g, k, n) =
                (num(&env, &lin.m), num(&env, &lin.c), num(&env, &lin.g), num(&env, &lin.k), num(&env, &lin.n));
            let (p, r) = (&c + &g, &k + &n);
            let h = 1e-6;
            for (j, q) in qs.iter().enumerate() {
                let dq = fd_column(d, &env, q, h);
                let dqd = fd_column(d, &env, &Model::velocity(q), h);
                let dqdd = fd_column(d, &env, &Model::acceleration(q), h);
                for i in 0..qs.len() {
                    assert_close(r[(i, j)], dq[i], 1e-6, &format!("{name} K+N[{i}][{j}] at t={t}"));
                    assert_close(p[(i, j)], dqd[i], 1e-6, &format!("{name} C+G[{i}][{j}] at t={t}"));
                    assert_close(mm[(i, j)], dqdd[i], 1e-6, &format!("{name} M[{i}][{j}] at t={t}"));
                }
            }
            let fm = num(&env, &lin.f);
            for (j, u) in d.model.inputs.iter().enumerate() {
                let du = fd_column(d, &env, u, h);
                for i in 0..qs.len() {
                    assert_close(fm[(i, j)], -du[i], 1e-6, &format!("{name} F[{i}][{j}]"));
                }
            }
            let res = phi(d, &env);
            for i in 0..qs.len() {
                assert_close(env.num(&lin.residual[i]), res[i], 1e-9, &format!("{name} residual"));
            }
        }
    }
}

fn is_zero(a: &Atom) -> bool {
    eomgen::simplify::simplify(a).is_zero()
}

#[test]
fn damping_and_stiffness_symmetric_gyroscopic_and_circulatory_skew_exactly() {
    for (name, m) in examples() {
        let Some(lin) = derive(m).linearized else { continue };
        let f = lin.m.len();
        for i in 0..f {
            for j in 0..f {
                assert!(is_zero(&(&lin.c[i][j] - &lin.c[j][i])), "{name} C symmetric");
                assert!(is_zero(&(&lin.k[i][j] - &lin.k[j][i])), "{name} K symmetric");
                assert!(is_zero(&(&lin.g[i][j] + &lin.g[j][i])), "{name} G skew");
                assert!(is_zero(&(&lin.n[i][j] + &lin.n[j][i])), "{name} N skew");
            }
        }
    }
}

#[test]
fn the_rotating_roll_is_gyroscopic_and_the_follower_force_circulatory() {
    let roll = derive(example("rotating_roll")).linearized.unwrap();
    assert!(roll.g.iter().flatten().any(|x| !x.is_zero()), "G ≠ 0 for the rotating roll");
    assert_eq!(cas::to_expr(&roll.g[0][1]).to_string(), "-Omega_x*m*r^2/2");
    let z = derive(example("ziegler_pendulum")).linearized.unwrap();
    assert!(z.n.iter().flatten().any(|x| !x.is_zero()), "N ≠ 0 under a follower force");
    assert!(z.g.iter().flatten().all(|x| x.is_zero()));
}

#[test]
fn spring_mass_damper_poles_give_omega0_and_damping_ratio_4_60() {
    let d = derive(example("spring_mass_damper"));
    let n = d.numeric.unwrap();
    let (m, k, c) = (2.0f64, 800.0f64, 4.0f64);
    assert_eq!(n.pairs.len(), 1);
    assert_close(n.pairs[0].frequency_hz * 2.0 * std::f64::consts::PI, (k / m).sqrt(), 1e-12, "omega0");
    assert_close(n.pairs[0].damping_ratio, c / (2.0 * (k * m).sqrt()), 1e-12, "D");
    assert!(n.stable);
}

#[test]
fn upright_pendulums_are_unstable_and_hanging_ones_stable() {
    let up = derive(example("cart_pole")).numeric.unwrap();
    assert!(!up.stable && up.poles.iter().any(|p| p.re > 0.0), "cart-pole upright");
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/models/cart_pole.json");
    let hanging = model::load_with_point(&path, r#"{"x": "0", "phi": "pi"}"#).unwrap();
    let down = derive(hanging).numeric.unwrap();
    assert!(down.stable, "cart-pole hanging: {:?}", down.poles);
    // The inverted pendulum held by springs: stable with the defaults (2 k h² > m g l),
    // unstable with weak springs.
    assert!(derive(example("inverted_pendulum_springs")).numeric.unwrap().stable);
    let text = std::fs::read_to_string(path.with_file_name("inverted_pendulum_springs.json")).unwrap();
    let weak = model::from_str(&text.replace("\"k\": 100.0", "\"k\": 1.0")).unwrap();
    let n = derive(weak).numeric.unwrap();
    assert!(!n.stable && n.modes.unwrap().frequencies_hz[0] < 0.0);
}

#[test]
fn three_mass_chain_frequencies_equal_a_direct_eigen_solve() {
    let d = derive(example("three_mass_chain"));
    let n = d.numeric.unwrap();
    let (m, k) = (&n.matrices[0].1, &n.matrices[3].1);
    let mk = m.clone().lu().solve(k).unwrap();
    let mut w2: Vec<f64> = mk.complex_eigenvalues().iter().map(|z| z.re).collect();
    w2.sort_by(f64::total_cmp);
    let modes = n.modes.unwrap();
    for (f, w2) in modes.frequencies_hz.iter().zip(&w2) {
        assert_close(*f, w2.sqrt() / (2.0 * std::f64::consts::PI), 1e-10, "mode frequency");
    }
    let (mm, kk) = numeric::modal_orthogonality(m, k, &modes.shapes);
    for i in 0..3 {
        for j in 0..3 {
            assert_close(mm[(i, j)], f64::from(u8::from(i == j)), 1e-10, "ΦᵀMΦ = I");
            if i != j {
                assert!(kk[(i, j)].abs() < 1e-8 * kk[(i, i)].abs(), "ΦᵀKΦ diagonal");
            }
        }
    }
}

#[test]
fn discrete_matrices_equal_a_fine_integration() {
    let d = eomgen::derive(example("three_mass_chain"), &Options { dt: Some(0.01), ..Options::default() }).unwrap();
    let n = d.numeric.unwrap();
    let (a, b) = n.state_space.clone().unwrap();
    let (dt, ad, bd) = n.discrete.unwrap();
    // RK4 on ż = A z + B u, from each unit state (u = 0) and each unit input (z0 = 0).
    let steps = 2000;
    let h = dt / steps as f64;
    let rk4 = |z0: DVector<f64>, u: DVector<f64>| {
        let f = |z: &DVector<f64>| &a * z + &b * &u;
        let mut z = z0;
        for _ in 0..steps {
            let k1 = f(&z);
            let k2 = f(&(&z + &k1 * (h / 2.0)));
            let k3 = f(&(&z + &k2 * (h / 2.0)));
            let k4 = f(&(&z + &k3 * h));
            z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        z
    };
    let nz = a.nrows();
    for j in 0..nz {
        let z = rk4(DVector::from_fn(nz, |i, _| f64::from(u8::from(i == j))), DVector::zeros(b.ncols()));
        for i in 0..nz {
            assert_close(ad[(i, j)], z[i], 1e-9, "A_dis");
        }
    }
    for j in 0..b.ncols() {
        let z = rk4(DVector::zeros(nz), DVector::from_fn(b.ncols(), |i, _| f64::from(u8::from(i == j))));
        for i in 0..nz {
            // Per entry: B_dis's entries are O(Δt), below the floor of 1 of `close`.
            let (x, y) = (bd[(i, j)], z[i]);
            assert!((x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-15, "B_dis[{i}][{j}] {x} vs {y}");
        }
    }
}

#[test]
fn a_time_dependent_reference_gives_time_variant_matrices() {
    // A pendulum whose pivot angle is driven: phi_r = Omega*t makes K depend on t.
    let m = model(
        r#"{"name": "driven", "coordinates": ["phi"], "parameters": {"m": 1, "l": 1, "g": 9.81, "Omega": 2},
        "bodies": [{"name": "bob", "mass": "m", "position": ["l*sin(phi)", "0", "-l*cos(phi)"]}],
        "gravity": ["0", "0", "-g"], "linearize": {"point": {"phi": "Omega*t"}}}"#,
    );
    let lin = derive(m).linearized.unwrap();
    assert!(lin.time_variant);
    assert_eq!(
        cas::to_expr(&lin.k[0][0]).to_string(),
        cas::to_expr(&cas::to_atom(&eomgen::parser::parse("g*l*m*cos(t*Omega)").unwrap())).to_string()
    );
    assert!(!lin.warnings.is_empty(), "a driven pendulum's reference is not a solution");
    let sdof = derive(example("spring_mass_damper")).linearized.unwrap();
    assert!(!sdof.time_variant && sdof.warnings.is_empty());
}
