//! Kinematics against the notes' formulas (exact) and finite differences (numeric).
#![allow(clippy::needless_range_loop)]
mod common;

use common::*;
use eomgen::cas;
use eomgen::eval::Env;
use eomgen::kinematics::{self, Rotation};
use eomgen::model::Model;
use eomgen::parser::parse;
use eomgen::simplify::simplify;
use symbolica::atom::Atom;

fn atom(s: &str) -> Atom {
    cas::to_atom(&parse(s).unwrap())
}

#[track_caller]
fn assert_same(a: &Atom, expected: &str) {
    let diff = simplify(&(a - atom(expected)));
    assert!(
        diff.is_zero(),
        "{} != {expected} (difference {})",
        cas::to_expr(a).to_json(),
        cas::to_expr(&diff).to_json()
    );
}

const CARDAN: &str = r#"{"name": "cardan", "coordinates": ["alpha", "beta", "gamma"],
  "frames": {"K": {"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}},
  "bodies": [{"name": "b", "mass": "1", "position": ["0","0","0"], "frame": "K", "inertia": [1,2,3]}]}"#;

fn rotation_of(json: &str) -> Rotation {
    let m = model(&json.replace("[1,2,3]", r#"["1","2","3"]"#));
    kinematics::derive(&m).bodies[0].rotation.clone().unwrap()
}

#[test]
fn cardan_rotation_matrix_is_eq_2_40() {
    let r = rotation_of(CARDAN);
    let expected = [
        ["cos(beta)*cos(gamma)", "-cos(beta)*sin(gamma)", "sin(beta)"],
        [
            "cos(alpha)*sin(gamma) + sin(alpha)*sin(beta)*cos(gamma)",
            "cos(alpha)*cos(gamma) - sin(alpha)*sin(beta)*sin(gamma)",
            "-sin(alpha)*cos(beta)",
        ],
        [
            "sin(alpha)*sin(gamma) - cos(alpha)*sin(beta)*cos(gamma)",
            "sin(alpha)*cos(gamma) + cos(alpha)*sin(beta)*sin(gamma)",
            "cos(alpha)*cos(beta)",
        ],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert_same(&r.a_ik[i][j], expected[i][j]);
        }
    }
}

#[test]
fn cardan_angular_velocities_are_table_1_and_compact() {
    let r = rotation_of(CARDAN);
    let body = [
        "cos(beta)*cos(gamma)*alpha_dot + sin(gamma)*beta_dot",
        "-cos(beta)*sin(gamma)*alpha_dot + cos(gamma)*beta_dot",
        "sin(beta)*alpha_dot + gamma_dot",
    ];
    let inertial = [
        "alpha_dot + sin(beta)*gamma_dot",
        "cos(alpha)*beta_dot - sin(alpha)*cos(beta)*gamma_dot",
        "sin(alpha)*beta_dot + cos(alpha)*cos(beta)*gamma_dot",
    ];
    for i in 0..3 {
        assert_same(&r.omega_body[i], body[i]);
        assert_same(&r.omega[i], inertial[i]);
        // Compact as printed: exactly the table's terms, no sin²+cos² residue.
        assert_eq!(cas::to_expr(&r.omega_body[i]), cas::to_expr(&atom(body[i])));
        assert_eq!(cas::to_expr(&r.omega[i]), cas::to_expr(&atom(inertial[i])));
    }
}

#[test]
fn euler_angular_velocities_are_compact() {
    let r = rotation_of(
        &CARDAN
            .replace(r#"[["x","alpha"],["y","beta"],["z","gamma"]]"#, r#"[["z","alpha"],["x","beta"],["z","gamma"]]"#),
    );
    // psi = alpha, theta = beta, phi = gamma (notes 2.43–2.46).
    let body = [
        "sin(beta)*sin(gamma)*alpha_dot + cos(gamma)*beta_dot",
        "sin(beta)*cos(gamma)*alpha_dot - sin(gamma)*beta_dot",
        "cos(beta)*alpha_dot + gamma_dot",
    ];
    let inertial = [
        "cos(alpha)*beta_dot + sin(alpha)*sin(beta)*gamma_dot",
        "sin(alpha)*beta_dot - cos(alpha)*sin(beta)*gamma_dot",
        "alpha_dot + cos(beta)*gamma_dot",
    ];
    for i in 0..3 {
        assert_eq!(cas::to_expr(&r.omega_body[i]), cas::to_expr(&atom(body[i])));
        assert_eq!(cas::to_expr(&r.omega[i]), cas::to_expr(&atom(inertial[i])));
    }
}

#[test]
fn small_angles_are_eq_2_49() {
    let r = rotation_of(&CARDAN.replace(r#"["z","gamma"]]"#, r#"["z","gamma"]], "small_angles": true"#));
    let expected = [["1", "-gamma", "beta"], ["gamma", "1", "-alpha"], ["-beta", "alpha", "1"]];
    for i in 0..3 {
        for j in 0..3 {
            assert_same(&r.a_ik[i][j], expected[i][j]);
        }
    }
    for (i, w) in ["alpha_dot", "beta_dot", "gamma_dot"].iter().enumerate() {
        assert_same(&r.omega[i], w);
    }
}

#[test]
fn parent_chain_equals_one_frame_with_all_rotations() {
    let chained = CARDAN.replace(
        r#""K": {"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}"#,
        r#""K": {"rotation": [["z","gamma"]], "parent": "P"}, "P": {"rotation": [["x","alpha"],["y","beta"]]}"#,
    );
    let (a, b) = (rotation_of(&chained), rotation_of(CARDAN));
    for i in 0..3 {
        for j in 0..3 {
            assert!(simplify(&(&a.a_ik[i][j] - &b.a_ik[i][j])).is_zero());
        }
        assert!(simplify(&(&a.omega[i] - &b.omega[i])).is_zero());
        assert!(simplify(&(&a.omega_body[i] - &b.omega_body[i])).is_zero());
    }
}

#[test]
fn particle_on_a_circular_path() {
    let m = example("circular_particle");
    let k = kinematics::derive(&m);
    let p = &k.bodies[0].point;
    assert_same(&p.velocity[0], "R*cos(phi)*phi_dot");
    assert_same(&p.velocity[2], "R*sin(phi)*phi_dot");
    assert_same(&p.acceleration[0], "R*cos(phi)*phi_ddot - R*sin(phi)*phi_dot^2");
    assert_same(&p.acceleration[2], "R*sin(phi)*phi_ddot + R*cos(phi)*phi_dot^2");
    assert_same(&p.k_matrix[0][0], "-R*sin(phi)");
}

#[test]
fn spherical_pendulum_with_varying_length_has_explicit_time_velocity() {
    let m = example("spherical_pendulum_lt");
    let k = kinematics::derive(&m);
    let p = &k.bodies[0].point;
    let l = "(L0 + dL*cos(w*t))";
    let ldot = "(-dL*w*sin(w*t))";
    // Notes 2.100: v = L̇ e_r + L θ̇ e_θ + L sin θ ψ̇ e_ψ.
    assert_same(&p.jacobian_t[0], &format!("{ldot}*cos(psi)*sin(theta)"));
    assert_same(&p.jacobian_t[2], &format!("{ldot}*cos(theta)"));
    assert_same(
        &p.velocity[0],
        &format!("{ldot}*cos(psi)*sin(theta) + {l}*(cos(psi)*cos(theta)*theta_dot - sin(psi)*sin(theta)*psi_dot)"),
    );
    assert_same(&p.velocity[2], &format!("{ldot}*cos(theta) - {l}*sin(theta)*theta_dot"));
}

fn kin_cache(m: &Model) -> kinematics::Kinematics {
    kinematics::derive(m)
}

fn shifted(env: &Env, moves: &[(&str, f64)]) -> Env {
    let mut e = env.clone();
    for (s, d) in moves {
        e.set(s, e.get(s).unwrap() + d);
    }
    e
}

#[test]
fn jacobians_and_k_matrices_match_finite_differences_on_every_example() {
    for (name, m) in examples() {
        let k = kin_cache(&m);
        let s = &k.symbols;
        let mut rng = Rng::new(7);
        for _ in 0..20 {
            let env = random_state(&m, &mut rng);
            let pos = |e: &Env| -> Vec<[f64; 3]> {
                k.bodies.iter().map(|b| std::array::from_fn(|i| e.num(&b.point.position[i]))).collect()
            };
            let h = 1e-6;
            for (bi, b) in k.bodies.iter().enumerate() {
                for i in 0..3 {
                    for (c, q) in s.q.iter().enumerate() {
                        let fd = (pos(&shifted(&env, &[(q, h)]))[bi][i] - pos(&shifted(&env, &[(q, -h)]))[bi][i])
                            / (2.0 * h);
                        assert_close(env.num(&b.point.jacobian[i][c]), fd, 1e-7, &format!("{name} J[{i}][{c}]"));
                    }
                    let fd = (pos(&shifted(&env, &[(&s.t, h)]))[bi][i] - pos(&shifted(&env, &[(&s.t, -h)]))[bi][i])
                        / (2.0 * h);
                    assert_close(env.num(&b.point.jacobian_t[i]), fd, 1e-7, &format!("{name} dr/dt[{i}]"));
                    let h2 = 1e-4;
                    for (col, (a, c)) in s.pairs().into_iter().enumerate() {
                        let (qa, qc) = (s.q[a].as_str(), s.q[c].as_str());
                        let r = |da: f64, dc: f64| pos(&shifted(&env, &[(qa, da), (qc, dc)]))[bi][i];
                        let fd = (r(h2, h2) - r(h2, -h2) - r(-h2, h2) + r(-h2, -h2)) / (4.0 * h2 * h2);
                        assert_close(env.num(&b.point.k_matrix[i][col]), fd, 1e-6, &format!("{name} K[{i}][{col}]"));
                    }
                }
            }
        }
    }
}

#[test]
fn acceleration_is_the_time_derivative_of_velocity() {
    for (name, m) in examples() {
        let k = kin_cache(&m);
        for b in &k.bodies {
            for i in 0..3 {
                let diff = simplify(&(k.symbols.dt(&b.point.velocity[i]) - &b.point.acceleration[i]));
                assert!(diff.is_zero(), "{name} {}: a[{i}]", b.name);
            }
        }
    }
}

fn num_m3(env: &Env, a: &[[Atom; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| env.num(&a[i][j])))
}

/// Moves every coordinate along its velocity (and time along 1) by h.
fn along_motion(m: &Model, env: &Env, h: f64) -> Env {
    let mut e = env.clone();
    for q in &m.coordinates {
        e.set(q, env.get(q).unwrap() + h * env.get(&Model::velocity(q)).unwrap());
    }
    e.set(&m.time, env.get(&m.time).unwrap() + h);
    e
}

fn check_rotation(name: &str, m: &Model, r: &Rotation, env: &Env) {
    let a = num_m3(env, &r.a_ik);
    for i in 0..3 {
        for j in 0..3 {
            let aat: f64 = (0..3).map(|k| a[i][k] * a[j][k]).sum();
            assert_close(aat, f64::from(u8::from(i == j)), 1e-12, &format!("{name} A Aᵀ"));
        }
    }
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    assert_close(det, 1.0, 1e-12, &format!("{name} det A"));
    let h = 1e-6;
    let (ap, am) = (num_m3(&along_motion(m, env, h), &r.a_ik), num_m3(&along_motion(m, env, -h), &r.a_ik));
    let adot: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| (ap[i][j] - am[i][j]) / (2.0 * h)));
    let w: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| adot[i][k] * a[j][k]).sum()));
    let axial = [(w[2][1] - w[1][2]) / 2.0, (w[0][2] - w[2][0]) / 2.0, (w[1][0] - w[0][1]) / 2.0];
    let wk: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[k][i] * adot[k][j]).sum()));
    let axial_k = [(wk[2][1] - wk[1][2]) / 2.0, (wk[0][2] - wk[2][0]) / 2.0, (wk[1][0] - wk[0][1]) / 2.0];
    for i in 0..3 {
        assert_close(env.num(&r.omega[i]), axial[i], 1e-7, &format!("{name} Iω[{i}] vs Ȧ Aᵀ"));
        assert_close(env.num(&r.omega_body[i]), axial_k[i], 1e-7, &format!("{name} Kω[{i}] vs Aᵀ Ȧ"));
    }
}

#[test]
fn angular_velocity_is_the_axial_vector_of_adot_at_on_every_frame() {
    let mut models = examples();
    let chained = CARDAN.replace(
        r#""K": {"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}"#,
        r#""K": {"rotation": [["z","gamma"], ["x", "alpha*t"]], "parent": "P"}, "P": {"rotation": [["x","alpha"],["y","beta + t"]]}"#,
    );
    models.push(("chained".into(), model(&chained.replace("[1,2,3]", r#"["1","2","3"]"#))));
    let matrix = CARDAN.replace(
        r#"{"rotation": [["x","alpha"],["y","beta"],["z","gamma"]]}"#,
        r#"{"matrix": [["cos(alpha)","-sin(alpha)","0"],["sin(alpha)","cos(alpha)","0"],["0","0","1"]]}"#,
    );
    models.push(("matrix".into(), model(&matrix.replace("[1,2,3]", r#"["1","2","3"]"#))));
    for (name, m) in models {
        let k = kinematics::derive(&m);
        let mut rng = Rng::new(11);
        for _ in 0..20 {
            let env = random_state(&m, &mut rng);
            for r in &k.frames {
                check_rotation(&name, &m, r, &env);
            }
        }
    }
}
