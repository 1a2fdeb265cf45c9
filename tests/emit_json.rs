//! The JSON output: schema keys, every expression string parses back with eomgen's
//! parser to the value derived in memory, and the document is deterministic.
mod common;

use common::*;
use eomgen::eval::Env;
use eomgen::{emit, parser, Options};
use serde_json::Value;
use symbolica::atom::Atom;

fn value_of(s: &Value, env: &Env) -> f64 {
    let e = parser::parse(s.as_str().expect("an expression string"))
        .unwrap_or_else(|e| panic!("`{s}` does not parse: {e:?}"));
    e.eval(&|x| env.get(x)).unwrap()
}

#[track_caller]
fn same(s: &Value, a: &Atom, env: &Env, what: &str) {
    assert_close(value_of(s, env), env.num(a), 1e-12, what);
}

#[test]
fn every_expression_parses_back_to_the_derived_value() {
    for (name, m) in examples() {
        let d = eomgen::derive(m.clone(), &Options::default(), &mut |_| {}).unwrap();
        let doc: Value = serde_json::from_str(&emit::json::to_string(&d)).unwrap();
        let mut rng = Rng::new(17);
        for _ in 0..5 {
            let env = random_state(&m, &mut rng);
            same(&doc["energy"]["kinetic"], &d.energies.kinetic, &env, &format!("{name} T"));
            same(&doc["energy"]["potential"], &d.energies.potential, &env, &format!("{name} V"));
            same(&doc["energy"]["dissipation"], &d.energies.dissipation, &env, &format!("{name} D"));
            for i in 0..m.dof() {
                same(&doc["eom"]["h"][i], &d.eom.h[i], &env, &format!("{name} h"));
                same(&doc["eom"]["generalized_forces"][i], &d.eom.q[i], &env, &format!("{name} Q"));
                for j in 0..m.dof() {
                    same(&doc["eom"]["mass_matrix"][i][j], &d.eom.mass_matrix[i][j], &env, &format!("{name} M"));
                }
            }
            for (bk, b) in d.kinematics.bodies.iter().zip(&m.bodies) {
                let jb = &doc["kinematics"]["bodies"][&b.name];
                for c in 0..3 {
                    same(&jb["position"][c], &bk.point.position[c], &env, "position");
                    same(&jb["velocity"][c], &bk.point.velocity[c], &env, "velocity");
                    same(&jb["acceleration"][c], &bk.point.acceleration[c], &env, "acceleration");
                    same(&jb["jacobian_t"][c], &bk.point.jacobian_t[c], &env, "dr/dt");
                    for (k, x) in bk.point.jacobian[c].iter().enumerate() {
                        same(&jb["jacobian"][c][k], x, &env, "J");
                    }
                    for (k, x) in bk.point.k_matrix[c].iter().enumerate() {
                        same(&jb["k_matrix"][c][k], x, &env, "K_rq");
                    }
                    if let Some(r) = &bk.rotation {
                        same(&jb["angular_velocity"][c], &r.omega[c], &env, "Iω");
                        same(&jb["angular_velocity_body"][c], &r.omega_body[c], &env, "Kω");
                        for k in 0..3 {
                            same(&jb["rotation"][c][k], &r.a_ik[c][k], &env, "A_IK");
                        }
                    }
                }
            }
            if let Some(l) = &d.linearized {
                let jl = &doc["linearized"];
                for (key, mat) in [
                    ("M", &l.m),
                    ("C", &l.c),
                    ("G", &l.g),
                    ("K", &l.k),
                    ("N", &l.n),
                    ("F", &l.f),
                    ("C_meas", &l.c_meas),
                    ("D_meas", &l.d_meas),
                ] {
                    for (i, row) in mat.iter().enumerate() {
                        for (j, x) in row.iter().enumerate() {
                            same(&jl[key][i][j], x, &env, &format!("{name} {key}"));
                        }
                    }
                }
                if let Some(a) = &l.a {
                    for (i, row) in a.iter().enumerate() {
                        for (j, x) in row.iter().enumerate() {
                            same(&jl["A"][i][j], x, &env, &format!("{name} A"));
                        }
                    }
                }
            }
        }
        let qq = &doc["kinematics"]["qdot_quadratic"];
        assert_eq!(qq.as_array().unwrap().len(), m.dof() * (m.dof() + 1) / 2);
    }
}

#[test]
fn symbolic_state_matrices_agree_with_the_numeric_section() {
    for (name, m) in examples() {
        let d = eomgen::derive(m.clone(), &Options::default(), &mut |_| {}).unwrap();
        let (Some(l), Some(n)) = (&d.linearized, &d.numeric) else { continue };
        let (Some(a), Some((an, bn))) = (&l.a, &n.state_space) else { continue };
        let env = Env::defaults(&m);
        for (i, row) in a.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert_close(env.num(x), an[(i, j)], 1e-12, &format!("{name} A"));
            }
        }
        for (i, row) in l.b.as_ref().unwrap().iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert_close(env.num(x), bn[(i, j)], 1e-12, &format!("{name} B"));
            }
        }
    }
}

#[test]
fn the_document_is_deterministic_and_follows_the_schema_order() {
    let m = example("rotating_roll");
    let a = emit::json::to_string(&eomgen::derive(m.clone(), &Options::default(), &mut |_| {}).unwrap());
    let b = emit::json::to_string(&eomgen::derive(m, &Options::default(), &mut |_| {}).unwrap());
    assert_eq!(a, b);
    let doc: Value = serde_json::from_str(&a).unwrap();
    let keys: Vec<&str> = doc.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        [
            "format",
            "name",
            "description",
            "time",
            "coordinates",
            "velocities",
            "accelerations",
            "parameters",
            "inputs",
            "kinematics",
            "energy",
            "eom",
            "linearized",
            "numeric"
        ]
    );
    let lin: Vec<&str> = doc["linearized"].as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        &lin[..13],
        ["reference", "time_variant", "residual", "M", "C", "G", "K", "N", "F", "A", "B", "C_meas", "D_meas"]
    );
}
