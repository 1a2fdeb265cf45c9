//! The JSON output: schema keys, every expression string parses back with eomgen's
//! parser to the value derived in memory, and the document is deterministic.
mod common;

use std::collections::BTreeSet;

use common::*;
use eomgen::eval::Env;
use eomgen::model::Model;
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
        let d = eomgen::derive(m.clone(), &Options::default()).unwrap();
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

/// Compares expression strings of the document, addressed by JSON pointer, with the
/// derived atoms, and remembers which strings it has seen.
struct Keys<'a> {
    doc: &'a Value,
    env: &'a Env,
    seen: BTreeSet<String>,
    name: &'a str,
}

impl Keys<'_> {
    #[track_caller]
    fn one(&mut self, ptr: &str, a: &Atom) {
        let s = self.doc.pointer(ptr).unwrap_or_else(|| panic!("{}: no key {ptr}", self.name));
        assert_close(value_of(s, self.env), self.env.num(a), 1e-12, &format!("{}: {ptr} = `{s}`", self.name));
        self.seen.insert(ptr.to_string());
    }

    fn vector(&mut self, ptr: &str, v: &[Atom]) {
        for (i, x) in v.iter().enumerate() {
            self.one(&format!("{ptr}/{i}"), x);
        }
    }

    fn matrix(&mut self, ptr: &str, m: &[Vec<Atom>]) {
        for (i, row) in m.iter().enumerate() {
            self.vector(&format!("{ptr}/{i}"), row);
        }
    }

    fn named(&mut self, ptr: &str, names: &[String], v: &[Atom]) {
        for (n, x) in names.iter().zip(v) {
            self.one(&format!("{ptr}/{n}"), x);
        }
    }
}

/// The pointers of every string under `v`, except warnings.
fn strings(v: &Value, ptr: &str, out: &mut Vec<String>) {
    match v {
        Value::String(_) => out.push(ptr.to_string()),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| strings(x, &format!("{ptr}/{i}"), out)),
        Value::Object(o) => {
            for (k, x) in o {
                if k != "warnings" {
                    strings(x, &format!("{ptr}/{k}"), out);
                }
            }
        }
        _ => {}
    }
}

/// Every expression of the document (kinematics, energy, eom, linearized: every key)
/// against the derivation in memory, at random parameters and states.
fn every_key(m: &Model, rng: &mut Rng) {
    let d = eomgen::derive(m.clone(), &Options { form: eomgen::intermediates::Form::Expanded, ..Options::default() })
        .unwrap();
    let doc: Value = serde_json::from_str(&emit::json::to_string(&d)).unwrap();
    assert_eq!(doc["coordinates"], serde_json::json!(m.coordinates));
    assert_eq!(doc["inputs"], serde_json::json!(m.inputs));
    let mut all = Vec::new();
    for key in ["kinematics", "energy", "eom", "linearized"] {
        strings(&doc[key], &format!("/{key}"), &mut all);
    }
    for _ in 0..3 {
        let mut env = random_state(m, rng);
        random_parameters(m, &mut env, rng);
        let mut c = Keys { doc: &doc, env: &env, seen: BTreeSet::new(), name: &m.name };
        c.vector("/kinematics/qdot_quadratic", &d.kinematics.qdot_quadratic);
        for bk in &d.kinematics.bodies {
            let b = format!("/kinematics/bodies/{}", bk.name);
            let p = &bk.point;
            c.vector(&format!("{b}/position"), &p.position);
            c.matrix(&format!("{b}/jacobian"), &p.jacobian);
            c.vector(&format!("{b}/jacobian_t"), &p.jacobian_t);
            c.matrix(&format!("{b}/k_matrix"), &p.k_matrix);
            c.vector(&format!("{b}/velocity"), &p.velocity);
            c.vector(&format!("{b}/acceleration"), &p.acceleration);
            if let Some(r) = &bk.rotation {
                let a: Vec<Vec<Atom>> = r.a_ik.iter().map(|row| row.to_vec()).collect();
                c.matrix(&format!("{b}/rotation"), &a);
                c.vector(&format!("{b}/angular_velocity"), &r.omega);
                c.vector(&format!("{b}/angular_velocity_body"), &r.omega_body);
                c.matrix(&format!("{b}/rotation_jacobian"), &r.jacobian);
                c.matrix(&format!("{b}/rotation_jacobian_body"), &r.jacobian_body);
                c.vector(&format!("{b}/angular_acceleration"), &r.angular_acceleration);
            }
        }
        c.one("/energy/kinetic", &d.energies.kinetic);
        c.one("/energy/potential", &d.energies.potential);
        c.one("/energy/dissipation", &d.energies.dissipation);
        c.matrix("/eom/mass_matrix", &d.eom.mass_matrix);
        c.vector("/eom/h", &d.eom.h);
        c.vector("/eom/generalized_forces", &d.eom.q);
        if let Some(l) = &d.linearized {
            c.named("/linearized/reference", &l.coordinates, &l.reference);
            c.named("/linearized/reference_inputs", &l.inputs, &l.reference_inputs);
            c.vector("/linearized/residual", &l.residual);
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
                c.matrix(&format!("/linearized/{key}"), mat);
            }
            if let (Some(a), Some(b)) = (&l.a, &l.b) {
                c.matrix("/linearized/A", a);
                c.matrix("/linearized/B", b);
            }
        }
        let missed: Vec<&String> = all.iter().filter(|p| !c.seen.contains(*p)).collect();
        assert!(missed.is_empty(), "{}: strings of the document not compared: {missed:?}", m.name);
    }
}

#[test]
fn every_key_parses_back_at_random_parameters_on_examples_and_random_mechanisms() {
    let mut rng = Rng::new(5);
    for (_, m) in examples() {
        every_key(&m, &mut rng);
    }
    let seed = common::mechanisms::seed(2024);
    common::mechanisms::for_each(seed ^ 0x5eed, common::mechanisms::cases(40) / 2, &mut |m| every_key(m, &mut rng));
}

#[test]
fn symbolic_state_matrices_agree_with_the_numeric_section() {
    for (name, m) in examples() {
        let d = eomgen::derive(m.clone(), &Options::default()).unwrap();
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
    let a = emit::json::to_string(&eomgen::derive(m.clone(), &Options::default()).unwrap());
    let b = emit::json::to_string(&eomgen::derive(m, &Options::default()).unwrap());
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
