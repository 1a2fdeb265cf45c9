//! Lagrange's equations: a second route (Newton–Euler projection), properties (M
//! symmetric positive definite, energy balance) and exact textbook results.
mod common;

use common::*;
use eomgen::cas;
use eomgen::energy::{self, Energies};
use eomgen::eval::Env;
use eomgen::kinematics::{self, Kinematics};
use eomgen::lagrange::{self, Eom};
use eomgen::linalg;
use eomgen::model::Model;
use eomgen::parser::parse;
use eomgen::simplify::simplify;
use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

fn atom(s: &str) -> Atom {
    cas::to_atom(&parse(s).unwrap())
}

#[track_caller]
fn assert_same(a: &Atom, expected: &str) {
    let diff = simplify(&(a - atom(expected)));
    assert!(diff.is_zero(), "{} != {expected} (difference {})", cas::to_expr(a), cas::to_expr(&diff));
}

fn derive(m: &Model) -> (Kinematics, Energies, Eom) {
    let k = kinematics::derive(m);
    let e = energy::derive(m, &k);
    let eom = lagrange::derive(m, &k, &e);
    (k, e, eom)
}

fn mass_matrix(env: &Env, eom: &Eom) -> DMatrix<f64> {
    let f = eom.h.len();
    DMatrix::from_fn(f, f, |i, j| env.num(&eom.mass_matrix[i][j]))
}

fn vector(env: &Env, v: &[Atom]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| env.num(x)))
}

#[test]
fn lagrange_equals_newton_euler_projection_on_every_example() {
    for (name, m) in examples() {
        let (k, e, eom) = derive(&m);
        let proj = lagrange::project(&m, &k, &e);
        let mut rng = Rng::new(3);
        for _ in 0..20 {
            let env = random_state(&m, &mut rng);
            let (ml, mp) = (mass_matrix(&env, &eom), mass_matrix(&env, &proj));
            for (a, b) in ml.iter().zip(mp.iter()) {
                assert_close(*a, *b, 1e-12, &format!("{name} M"));
            }
            for (a, b) in vector(&env, &eom.h).iter().zip(vector(&env, &proj.h).iter()) {
                assert_close(*a, *b, 1e-12, &format!("{name} h"));
            }
        }
    }
}

#[test]
fn lagrange_equals_the_textbook_differentiation_of_t_exactly_on_every_example() {
    // The library forms M, b, T₀ from the Jacobians; here T itself is differentiated.
    for (name, m) in examples() {
        let (k, e, eom) = derive(&m);
        let book = lagrange_from_t(&k, &e);
        let f = m.dof();
        for i in 0..f {
            for j in 0..f {
                let d = simplify(&(&eom.mass_matrix[i][j] - &book.mass_matrix[i][j]));
                assert!(d.is_zero(), "{name} M[{i}][{j}] differs by {}", cas::to_expr(&d));
            }
        }
        let mut rng = Rng::new(4);
        for _ in 0..20 {
            let env = random_state(&m, &mut rng);
            for (a, b) in vector(&env, &eom.h).iter().zip(vector(&env, &book.h).iter()) {
                assert_close(*a, *b, 1e-12, &format!("{name} h"));
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_on_every_example() {
    for (name, m) in examples() {
        let (_, _, eom) = derive(&m);
        let f = m.dof();
        for i in 0..f {
            for j in 0..f {
                assert!(simplify(&(&eom.mass_matrix[i][j] - &eom.mass_matrix[j][i])).is_zero(), "{name} M symmetric");
            }
        }
        let mut rng = Rng::new(5);
        for _ in 0..20 {
            let env = random_state(&m, &mut rng);
            assert!(mass_matrix(&env, &eom).cholesky().is_some(), "{name}: M not positive definite");
        }
    }
}

/// q̈ = M⁻¹ (Q − h) at the state, written into the state.
fn with_accelerations(m: &Model, eom: &Eom, env: &Env) -> Env {
    let rhs = vector(env, &eom.q) - vector(env, &eom.h);
    let qdd = mass_matrix(env, eom).lu().solve(&rhs).unwrap();
    let mut out = env.clone();
    for (q, a) in m.coordinates.iter().zip(qdd.iter()) {
        out.set(&Model::acceleration(q), *a);
    }
    out
}

#[test]
fn energy_balance_on_every_example() {
    // Jacobi's energy function E = q̇ᵀ ∂T/∂q̇ − T + V (= T + V when nothing moves by a
    // prescribed law) obeys dE/dt = Qᵀq̇ − q̇ᵀ ∂D/∂q̇ − ∂(T − V)/∂t along solutions.
    for (name, m) in examples() {
        let (k, e, eom) = derive(&m);
        let s = &k.symbols;
        let qd = s.qd_atoms();
        let pt: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.kinetic, v)).collect();
        let energy = kinematics::dot(&qd, &pt) - &e.kinetic + &e.potential;
        let de = s.dt(&energy);
        let dd: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.dissipation, v)).collect();
        let power =
            kinematics::dot(&eom.q, &qd) - kinematics::dot(&qd, &dd) - cas::d(&(&e.kinetic - &e.potential), &s.t);
        let mut rng = Rng::new(9);
        for _ in 0..20 {
            let env = with_accelerations(&m, &eom, &random_state(&m, &mut rng));
            assert_close(env.num(&de), env.num(&power), 1e-10, &format!("{name} energy balance"));
        }
    }
}

#[test]
fn double_pendulum_is_the_textbook_result() {
    let (_, _, eom) = derive(&example("double_pendulum"));
    assert_same(&eom.mass_matrix[0][0], "(m1 + m2)*l1^2");
    assert_same(&eom.mass_matrix[0][1], "m2*l1*l2*cos(phi1 - phi2)");
    assert_same(&eom.mass_matrix[1][1], "m2*l2^2");
    assert_same(&eom.h[0], "m2*l1*l2*sin(phi1 - phi2)*phi2_dot^2 + (m1 + m2)*g*l1*sin(phi1)");
    assert_same(&eom.h[1], "-m2*l1*l2*sin(phi1 - phi2)*phi1_dot^2 + m2*g*l2*sin(phi2)");
    // Compact: M12 is printed as one product with one cosine.
    let m12 = cas::to_expr(&eom.mass_matrix[0][1]).to_string();
    assert!(m12.matches("cos").count() == 1 && !m12.contains('+'), "M12 = {m12}");
}

#[test]
fn three_mass_chain_is_eq_5_3() {
    let m = example("three_mass_chain");
    let (k, _, eom) = derive(&m);
    let s = &k.symbols;
    let mm = [["m1", "0", "0"], ["0", "m2", "0"], ["0", "0", "m3"]];
    let kk = [["k1 + k2 + k3", "-k2", "-k3"], ["-k2", "k2", "0"], ["-k3", "0", "k3"]];
    let cc = [["c1", "0", "0"], ["0", "0", "0"], ["0", "0", "0"]];
    for i in 0..3 {
        for j in 0..3 {
            assert_same(&eom.mass_matrix[i][j], mm[i][j]);
            assert_same(&cas::d(&eom.h[i], &s.q[j]), kk[i][j]);
            assert_same(&cas::d(&eom.h[i], &s.qd[j]), cc[i][j]);
        }
        assert_same(&eom.q[i], &format!("F{}", i + 1));
    }
}

#[test]
fn free_rigid_body_obeys_eulers_equations() {
    // Notes 3.116: J1 ω̇1 + (J3 − J2) ω2 ω3 = M1 (and cyclic), body components.
    let m = model(
        r#"{"name": "free_body", "coordinates": ["alpha", "beta", "gamma"],
        "parameters": {"J1": 1.5, "J2": 2.5, "J3": 4.0, "M1": 0.3, "M2": -0.7, "M3": 1.1},
        "frames": {"K": {"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}},
        "bodies": [{"name": "b", "mass": "1", "position": ["0","0","0"], "frame": "K", "inertia": ["J1","J2","J3"]}],
        "moments": [{"moment": ["M1","M2","M3"], "body": "b", "components": "body"}]}"#,
    );
    let (k, _, eom) = derive(&m);
    let r = k.bodies[0].rotation.as_ref().unwrap();
    let wdot: Vec<Atom> = r.omega_body.iter().map(|w| k.symbols.dt(w)).collect();
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let env = with_accelerations(&m, &eom, &random_state(&m, &mut rng));
        let w: Vec<f64> = r.omega_body.iter().map(|x| env.num(x)).collect();
        let wd: Vec<f64> = wdot.iter().map(|x| env.num(x)).collect();
        let j = [1.5, 2.5, 4.0];
        let mo = [0.3, -0.7, 1.1];
        for i in 0..3 {
            let (a, b) = ((i + 1) % 3, (i + 2) % 3);
            assert_close(j[i] * wd[i] + (j[b] - j[a]) * w[a] * w[b], mo[i], 1e-10, "Euler's equation");
        }
    }
}

#[test]
fn rotating_roll_needs_the_gyroscopic_moment_of_eq_3_123() {
    // On the reference motion psi = Omega_z t, theta = 0, phi = Omega_x t the theta
    // equation needs Jxx Ωx Ωz (3.123) beyond the weight's moment −m g a.
    let m = example("rotating_roll");
    let (_, _, eom) = derive(&m);
    let reference: Vec<(String, Atom)> = vec![
        ("psi".into(), atom("Omega_z*t")),
        ("theta".into(), atom("0")),
        ("phi".into(), atom("Omega_x*t")),
        ("psi_dot".into(), atom("Omega_z")),
        ("theta_dot".into(), atom("0")),
        ("phi_dot".into(), atom("Omega_x")),
    ];
    let h_theta = cas::subs(&eom.h[1], &reference);
    assert_same(&h_theta, "m*r^2/2*Omega_x*Omega_z - m*g*a");
}

/// A cuboid in Cardan angles whose pivot A moves with a cart coordinate x; S hangs at
/// body-fixed r_AS = (0, 0, −s) below A.
fn pivoted_cuboid(reference_point: &str) -> String {
    format!(
        r#"{{"name": "cart_cuboid", "coordinates": ["x", "alpha", "beta", "gamma"],
        "parameters": {{"m": 2, "a": 0.2, "b": 0.3, "c": 0.4, "s": 0.2, "g": 9.81}},
        "frames": {{"K": {{"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}}}},
        "bodies": [{{"name": "box", "mass": "m", "frame": "K",
            "position": ["x - s*sin(beta)", "s*sin(alpha)*cos(beta)", "-s*cos(alpha)*cos(beta)"],
            "inertia": {{"cuboid": {{"x": "a", "y": "b", "z": "c"}}}}{reference_point}}}],
        "gravity": ["0", "0", "-g"]}}"#
    )
}

#[test]
fn kinetic_energy_about_a_reference_point_has_the_coupling_term_3_127() {
    let about_s = model(&pivoted_cuboid(""));
    let about_a =
        model(&pivoted_cuboid(r#", "reference_point": {"position": ["x", "0", "0"], "offset": ["0", "0", "-s"]}"#));
    let (_, es, eom_s) = derive(&about_s);
    let k = kinematics::derive(&about_a);
    let ea = energy::derive(&about_a, &k);
    assert!(simplify(&(&es.kinetic - &ea.kinetic)).is_zero(), "T about A (with coupling term and Steiner) = T about S");
    let eom_a = lagrange::derive(&about_a, &k, &ea);
    for i in 0..4 {
        assert!(simplify(&(&eom_s.h[i] - &eom_a.h[i])).is_zero());
    }
    // Without the coupling term the two would differ: m v_A·(ω × r_AS) is not zero here.
    let r = k.bodies[0].rotation.as_ref().unwrap();
    let coupling = kinematics::dot(
        &[atom("x_dot"), atom("0"), atom("0")],
        &linalg::cross(&r.omega, &r.a_ik.clone().map(|row| row[2].clone()).map(|x| -x * atom("s"))),
    );
    assert!(!simplify(&coupling).is_zero());
}

#[test]
fn steiner_for_a_rod_about_its_end() {
    // Rod of length l about its end: J = m l²/12 + m (l/2)² = m l²/3 (3.78).
    let js = [
        [atom("m*l^2/12"), atom("0"), atom("0")],
        [atom("0"), atom("m*l^2/12"), atom("0")],
        [atom("0"), atom("0"), atom("0")],
    ];
    let ja = linalg::steiner(&js, &atom("m"), &[atom("0"), atom("0"), atom("l/2")]);
    assert_same(&ja[0][0], "m*l^2/3");
    assert_same(&ja[1][1], "m*l^2/3");
    assert_same(&ja[2][2], "0");
}

#[test]
fn an_inconsistent_reference_point_is_an_error() {
    let bad =
        model(&pivoted_cuboid(r#", "reference_point": {"position": ["x", "0", "0"], "offset": ["0", "0", "s"]}"#));
    let e = eomgen::derive(bad, &eomgen::Options::default()).unwrap_err().to_string();
    assert_eq!(
        e,
        "model `cart_cuboid` is inconsistent:\n- `bodies[0].reference_point`: `position` is not `reference_point.position` + A_IK `offset` (components [0, 1, 2] differ)\n   hint: the offset is r_AS in body components; the centre of mass must be at r_A + A_IK r_AS"
    );
}

/// A cart of 1000 kg on a mount of stiffness 1e8 N/m carrying a pendulum of 0.1 g and
/// 10 cm: h = (k x − m l sin φ φ̇², m g l sin φ) has a first entry about 1e11 times the
/// second, so an error in h₂ that is 1e-13 of max|h| is a 10 % error of h₂. The
/// comparison is per entry (`common::close`); one relative to the vector's largest
/// entry would let it pass.
const STIFF_MOUNT: &str = r#"{
  "name": "stiff_mount", "coordinates": ["x", "phi"],
  "parameters": {"M": 1000, "k": 100000000, "m": 0.0001, "l": 0.1, "g": 9.81},
  "bodies": [{"name": "cart", "mass": "M", "position": ["x", "0", "0"]},
             {"name": "bob", "mass": "m", "position": ["x + l*sin(phi)", "0", "-l*cos(phi)"]}],
  "gravity": ["0", "0", "-g"], "potential": ["1/2*k*x^2"]
}"#;

#[test]
fn small_entries_next_to_large_ones_are_compared_per_entry() {
    let m = model(STIFF_MOUNT);
    let (k, e, eom) = derive(&m);
    let proj = lagrange::project(&m, &k, &e);
    let book = lagrange_from_t(&k, &e);
    let mut rng = Rng::new(21);
    for _ in 0..20 {
        let mut env = random_state(&m, &mut rng);
        env.set("x", rng.uniform(0.5, 1.0));
        let (phi, phid, xd) = (env.get("phi").unwrap(), env.get("phi_dot").unwrap(), env.get("x_dot").unwrap());
        let h = vector(&env, &eom.h);
        // The premise: h₂ is at least 1e10 below h₁ (so 1e-12 · max|h| exceeds |h₂| / 100).
        assert!(h[0].abs() > 1e10 * h[1].abs(), "h = {h}");
        // h by the notes' formula, and by the two other routes, per entry.
        let (mm, l, g, kk) = (1e-4, 0.1, 9.81, 1e8);
        let x = env.get("x").unwrap();
        let closed = [kk * x - mm * l * phi.sin() * phid * phid, mm * g * l * phi.sin()];
        for (what, other) in
            [("Lagrange", &h), ("projection", &vector(&env, &proj.h)), ("textbook", &vector(&env, &book.h))]
        {
            for i in 0..2 {
                assert_close(other[i], closed[i], 1e-12, &format!("{what} h[{i}] at x_dot = {xd}"));
            }
        }
        let ml = mass_matrix(&env, &eom);
        let mb = mass_matrix(&env, &book);
        for (a, b) in ml.iter().zip(mb.iter()) {
            assert_close(*a, *b, 1e-12, "M");
        }
    }
}

#[test]
fn long_decimals_stay_exact_beyond_64_bits() {
    // (0.123456789012 x)²/2 has the coefficient 123456789012²/(2·10²⁴), beyond 64 bits:
    // it was converted to the symbol `undefined` (NaN, and "undefined" in the JSON);
    // found by the random constrained mechanisms.
    let m = model(
        r#"{"name": "long", "coordinates": ["x"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}],
        "potential": ["1/2*(0.123456789012*x)^2"]}"#,
    );
    let (_, _, eom) = derive(&m);
    let text = cas::to_expr(&eom.h[0]).to_string();
    assert!(!text.contains("undefined"), "{text}");
    let mut env = Env::defaults(&m);
    env.set("x", 0.7);
    assert_close(env.num(&eom.h[0]), 0.123456789012_f64.powi(2) * 0.7, 1e-15, "h");
}
