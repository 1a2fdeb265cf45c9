//! The derivation on named intermediates (issue 14) against the fully expanded one:
//! the same kinematics, energies, M, h, Q and linear matrices, numerically at random
//! states, with the intermediates evaluated in order.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use eomgen::eval::Env;
use eomgen::intermediates::Form;
use eomgen::{Derivation, Options};
use symbolica::atom::Atom;

fn derive(m: eomgen::model::Model, form: Form) -> Derivation {
    eomgen::derive(m, &Options { form, ..Options::default() }).unwrap()
}

/// The state with the intermediates of `d` evaluated.
fn with_intermediates(d: &Derivation, mut env: Env) -> Env {
    for (n, a) in &d.intermediates {
        let v = env.num(a);
        env.set(n, v);
    }
    env
}

fn compare(what: &str, a: &Atom, b: &Atom, ea: &Env, eb: &Env) {
    compare_tol(what, a, b, ea, eb, 1e-9);
}

fn compare_tol(what: &str, a: &Atom, b: &Atom, ea: &Env, eb: &Env, tol: f64) {
    let (x, y) = (ea.num(a), eb.num(b));
    assert_close(x, y, tol, what);
}

fn compare_all(name: &str, m: eomgen::model::Model, samples: usize) {
    compare_all_tol(name, m, samples, 1e-9);
}

/// Both routes of `m` equal at `samples` random states (each entry within `tol`): M,
/// h, Q, T, V, D, every body's kinematics, every frame's A_IK, ω and rotation
/// Jacobians, every frame of interest, and the linear matrices at the reference.
fn compare_all_tol(name: &str, m: eomgen::model::Model, samples: usize, tol: f64) {
    let e = derive(m.clone(), Form::Expanded);
    let i = derive(m.clone(), Form::Intermediates);
    let general = m
        .frames
        .iter()
        .any(|f| !matches!(f.orientation, eomgen::model::Orientation::Rotations { small_angles: false, .. }));
    assert!(!general || !i.intermediates.is_empty(), "{name}: derived on intermediates");
    assert!(!i.warnings.iter().any(|w| w.contains("fully expanded")), "{name}: {:?}", i.warnings);
    let compare = |what: &str, a: &Atom, b: &Atom, ea: &Env, eb: &Env| compare_tol(what, a, b, ea, eb, tol);
    let mut rng = Rng::new(7);
    let f = m.dof();
    for _ in 0..samples {
        let env = random_state(&m, &mut rng);
        let ei = with_intermediates(&i, env.clone());
        for r in 0..f {
            for c in 0..f {
                compare(&format!("{name} M[{r}][{c}]"), &e.eom.mass_matrix[r][c], &i.eom.mass_matrix[r][c], &env, &ei);
            }
            compare(&format!("{name} h[{r}]"), &e.eom.h[r], &i.eom.h[r], &env, &ei);
            compare(&format!("{name} Q[{r}]"), &e.eom.q[r], &i.eom.q[r], &env, &ei);
        }
        compare(&format!("{name} T"), &e.energies.kinetic, &i.energies.kinetic, &env, &ei);
        compare(&format!("{name} V"), &e.energies.potential, &i.energies.potential, &env, &ei);
        compare(&format!("{name} D"), &e.energies.dissipation, &i.energies.dissipation, &env, &ei);
        for (k, (fe, fi)) in e.kinematics.frames.iter().zip(&i.kinematics.frames).enumerate() {
            for x in 0..3 {
                let w = format!("{name} frame {k} row {x}");
                compare(&format!("{w} omega"), &fe.omega[x], &fi.omega[x], &env, &ei);
                compare(&format!("{w} omega_body"), &fe.omega_body[x], &fi.omega_body[x], &env, &ei);
                let (ab, ai) = (&fe.angular_acceleration[x], &fi.angular_acceleration[x]);
                compare(&format!("{w} alpha"), ab, ai, &env, &ei);
                for y in 0..3 {
                    compare(&format!("{w} A[{y}]"), &fe.a_ik[x][y], &fi.a_ik[x][y], &env, &ei);
                }
                for c in 0..f {
                    compare(&format!("{w} JR[{c}]"), &fe.jacobian[x][c], &fi.jacobian[x][c], &env, &ei);
                    let (je, ji) = (&fe.jacobian_body[x][c], &fi.jacobian_body[x][c]);
                    compare(&format!("{w} JR_body[{c}]"), je, ji, &env, &ei);
                }
            }
        }
        for (fe, fi) in e.kinematics.frames_of_interest.iter().zip(&i.kinematics.frames_of_interest) {
            let w = format!("{name} frame of interest {}", fe.name);
            for x in 0..6 {
                compare(&format!("{w} bias[{x}]"), &fe.bias[x], &fi.bias[x], &env, &ei);
                compare(&format!("{w} bias_body[{x}]"), &fe.bias_body[x], &fi.bias_body[x], &env, &ei);
                for c in 0..f {
                    compare(&format!("{w} J[{x}][{c}]"), &fe.jacobian[x][c], &fi.jacobian[x][c], &env, &ei);
                    let (je, ji) = (&fe.jacobian_body[x][c], &fi.jacobian_body[x][c]);
                    compare(&format!("{w} J_body[{x}][{c}]"), je, ji, &env, &ei);
                }
            }
        }
        for (b, (kb, ki)) in e.kinematics.bodies.iter().zip(&i.kinematics.bodies).enumerate() {
            for x in 0..3 {
                let w = format!("{name} body {b} component {x}");
                compare(&format!("{w} r"), &kb.point.position[x], &ki.point.position[x], &env, &ei);
                compare(&format!("{w} v"), &kb.point.velocity[x], &ki.point.velocity[x], &env, &ei);
                compare(&format!("{w} a"), &kb.point.acceleration[x], &ki.point.acceleration[x], &env, &ei);
                for c in 0..f {
                    compare(&format!("{w} J[{c}]"), &kb.point.jacobian[x][c], &ki.point.jacobian[x][c], &env, &ei);
                }
                for (c, (ka, kc)) in kb.point.k_matrix[x].iter().zip(&ki.point.k_matrix[x]).enumerate() {
                    compare(&format!("{w} K[{c}]"), ka, kc, &env, &ei);
                }
                if let (Some(rb), Some(ri)) = (&kb.rotation, &ki.rotation) {
                    compare(&format!("{w} omega"), &rb.omega[x], &ri.omega[x], &env, &ei);
                    compare(&format!("{w} omega_body"), &rb.omega_body[x], &ri.omega_body[x], &env, &ei);
                    let (ab, ai) = (&rb.angular_acceleration[x], &ri.angular_acceleration[x]);
                    compare(&format!("{w} alpha"), ab, ai, &env, &ei);
                    for y in 0..3 {
                        compare(&format!("{w} A[{y}]"), &rb.a_ik[x][y], &ri.a_ik[x][y], &env, &ei);
                    }
                }
            }
        }
    }
    if let (Some(le), Some(li)) = (&e.linearized, &i.linearized) {
        let env = Env::defaults(&m);
        for (key, a, b) in [("M", &le.m, &li.m), ("C", &le.c, &li.c), ("G", &le.g, &li.g), ("K", &le.k, &li.k)]
            .into_iter()
            .chain([("N", &le.n, &li.n), ("F", &le.f, &li.f)])
        {
            for (r, (ra, rb)) in a.iter().zip(b).enumerate() {
                for (c, (x, y)) in ra.iter().zip(rb).enumerate() {
                    compare(&format!("{name} linear {key}[{r}][{c}]"), x, y, &env, &env);
                }
            }
        }
    }
}

#[test]
fn every_example_agrees_with_the_expanded_form() {
    for (name, m) in examples() {
        compare_all(&name, m, 3);
    }
}

#[test]
fn spatial_chain_agrees_with_the_expanded_form() {
    let m = model(&eomgen::generators::spatial_chain(2));
    compare_all("spatial_chain_2", m, 3);
}

#[test]
fn the_rule_keeps_the_notes_examples_expanded() {
    for (name, m) in examples() {
        assert!(!eomgen::intermediates::wants_intermediates(&m), "{name}");
    }
    assert!(eomgen::intermediates::wants_intermediates(&model(&eomgen::generators::spatial_chain(2))));
    assert!(!eomgen::intermediates::wants_intermediates(&model(&eomgen::generators::spatial_chain(1))));
}

/// The JSON output read back with eomgen's parser: the intermediates evaluated in
/// order, then M, h, Q, T and the body positions, against the expanded derivation.
#[test]
fn json_parses_back_with_its_intermediates() {
    let m = model(&eomgen::generators::spatial_chain(2));
    let e = derive(m.clone(), Form::Expanded);
    let i = derive(m.clone(), Form::Intermediates);
    let j: serde_json::Value = serde_json::from_str(&eomgen::emit::json::to_string(&i)).unwrap();
    let defs = j["intermediates"].as_object().expect("an `intermediates` object");
    assert_eq!(defs.len(), i.intermediates.len());
    let mut rng = Rng::new(11);
    let parse = |v: &serde_json::Value| eomgen::parser::parse(v.as_str().unwrap()).unwrap();
    for _ in 0..3 {
        let env = random_state(&m, &mut rng);
        let mut vals = env.clone();
        for (name, def) in defs {
            let v = parse(def).eval(&|s| vals.get(s)).unwrap();
            vals.set(name, v);
        }
        let num = |v: &serde_json::Value| parse(v).eval(&|s| vals.get(s)).unwrap();
        for r in 0..m.dof() {
            for c in 0..m.dof() {
                let want = env.num(&e.eom.mass_matrix[r][c]);
                assert_close(num(&j["eom"]["mass_matrix"][r][c]), want, 1e-9, &format!("M[{r}][{c}]"));
            }
            assert_close(num(&j["eom"]["h"][r]), env.num(&e.eom.h[r]), 1e-9, &format!("h[{r}]"));
            assert_close(num(&j["eom"]["generalized_forces"][r]), env.num(&e.eom.q[r]), 1e-9, "Q");
        }
        assert_close(num(&j["energy"]["kinetic"]), env.num(&e.energies.kinetic), 1e-9, "T");
        for b in &e.kinematics.bodies {
            for x in 0..3 {
                let got = num(&j["kinematics"]["bodies"][&b.name]["position"][x]);
                assert_close(got, env.num(&b.point.position[x]), 1e-9, "r");
            }
        }
    }
    // `linearized` uses no intermediate at all (they would have to depend on t and
    // parameters only).
    let lin = j["linearized"].to_string();
    for name in defs.keys() {
        assert!(!lin.contains(&format!("\"{name}\"")) && !lin.contains(&format!("{name}*")), "{name} in linearized");
    }
}

/// The recursive Newton–Euler algorithm of the textbooks for a serial arm of revolute
/// joints (axes z, y, z, …), in inertial components: joint torques τ(q, q̇, q̈) with
/// gravity. h = τ(q, q̇, 0), column j of M = τ(q, 0, e_j) − τ(q, 0, 0).
mod rnea {
    use nalgebra::{Matrix3, Rotation3, Vector3};

    pub struct Link {
        pub axis: Vector3<f64>,
        /// A prismatic joint: the link slides along `axis` (the previous link's frame)
        /// by its coordinate instead of turning about it.
        pub prismatic: bool,
        pub d: f64,
        pub com: Vector3<f64>,
        pub mass: f64,
        pub inertia: Matrix3<f64>,
    }

    pub fn torques(links: &[Link], g: f64, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let n = links.len();
        let gv = Vector3::new(0.0, 0.0, -g);
        let (mut rot, mut p) = (Matrix3::identity(), Vector3::zeros());
        let (mut w, mut al, mut ap) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        let mut prev_d = 0.0;
        let mut frames = Vec::new();
        for (i, l) in links.iter().enumerate() {
            // Joint i sits at [0, 0, d_{i-1}] in the previous link's frame.
            let step: Vector3<f64> = rot * Vector3::new(0.0, 0.0, prev_d);
            ap += al.cross(&step) + w.cross(&w.cross(&step));
            p += step;
            let z = if l.prismatic {
                // The link's origin slides by z q along z (fixed in the previous link).
                let z = rot * l.axis;
                let s = z * q[i];
                ap += al.cross(&s) + w.cross(&w.cross(&s)) + 2.0 * w.cross(&z) * qd[i] + z * qdd[i];
                p += s;
                z
            } else {
                rot *= Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(l.axis), q[i]).into_inner();
                let z = rot * l.axis;
                al += z * qdd[i] + w.cross(&z) * qd[i];
                w += z * qd[i];
                z
            };
            let c = rot * l.com;
            let ac = ap + al.cross(&c) + w.cross(&w.cross(&c));
            frames.push((rot, p, z, w, al, c, ac));
            prev_d = l.d;
        }
        let mut tau = vec![0.0; n];
        let (mut f_next, mut n_next, mut p_next) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        for i in (0..n).rev() {
            let (rot, p, z, w, al, c, ac) = frames[i];
            let l = &links[i];
            let inertia = rot * l.inertia * rot.transpose();
            let fi = l.mass * (ac - gv);
            let f = fi + f_next;
            let lever: Vector3<f64> = p_next - p;
            let m = inertia * al + w.cross(&(inertia * w)) + c.cross(&fi) + n_next + lever.cross(&f_next);
            tau[i] = if l.prismatic { z.dot(&f) } else { z.dot(&m) };
            (f_next, n_next, p_next) = (f, m, p);
        }
        tau
    }
}

/// M and h of `generators::arm(n)` (`prismatic`: `arm_prismatic(n, k)`), derived in
/// `form`, against the textbook recursive Newton–Euler algorithm, at 1e-10.
fn check_arm_against_rnea(n: usize, prismatic: Option<usize>, form: Form) {
    let json = match prismatic {
        None => eomgen::generators::arm(n),
        Some(k) => eomgen::generators::arm_prismatic(n, k),
    };
    let m = model(&json);
    let d = derive(m.clone(), form);
    assert!(!d.intermediates.is_empty(), "the arm takes the intermediates form");
    let par = |name: String| m.parameters.iter().find(|(k, _)| *k == name).unwrap().1;
    let links: Vec<rnea::Link> = (1..=n)
        .map(|i| {
            let j = |a: &str| par(format!("I{a}{i}"));
            rnea::Link {
                axis: if i % 2 == 1 { nalgebra::Vector3::z() } else { nalgebra::Vector3::y() },
                prismatic: prismatic == Some(i),
                d: if i < n { par(format!("d{i}")) } else { 0.0 },
                com: nalgebra::Vector3::new(par(format!("cx{i}")), par(format!("cy{i}")), par(format!("cz{i}"))),
                mass: par(format!("m{i}")),
                inertia: nalgebra::Matrix3::new(
                    j("xx"),
                    j("xy"),
                    j("xz"),
                    j("xy"),
                    j("yy"),
                    j("yz"),
                    j("xz"),
                    j("yz"),
                    j("zz"),
                ),
            }
        })
        .collect();
    let g = par("g".into());
    let mut rng = Rng::new(3);
    for _ in 0..5 {
        let mut env = random_state(&m, &mut rng);
        let q: Vec<f64> = m.coordinates.iter().map(|c| 3.0 * env.get(c).unwrap()).collect();
        for (c, v) in m.coordinates.iter().zip(&q) {
            env.set(c, *v);
        }
        let qd: Vec<f64> = m.coordinates.iter().map(|c| env.get(&format!("{c}_dot")).unwrap()).collect();
        let env = with_intermediates(&d, env);
        let zero = vec![0.0; n];
        let h = rnea::torques(&links, g, &q, &qd, &zero);
        let tau0 = rnea::torques(&links, g, &q, &zero, &zero);
        for r in 0..n {
            assert_close(env.num(&d.eom.h[r]), h[r], 1e-10, &format!("{} h[{r}]", m.name));
        }
        for c in 0..n {
            let mut e = zero.clone();
            e[c] = 1.0;
            let col = rnea::torques(&links, g, &q, &zero, &e);
            for r in 0..n {
                let what = format!("{} M[{r}][{c}]", m.name);
                assert_close(env.num(&d.eom.mass_matrix[r][c]), col[r] - tau0[r], 1e-10, &what);
            }
        }
    }
}

#[test]
fn arm_matches_recursive_newton_euler() {
    check_arm_against_rnea(7, None, Form::Auto);
}

/// The arm with a prismatic joint (composite rigid bodies with a slide, issue 23)
/// against the textbook recursion with the slide in it.
#[test]
fn prismatic_arm_matches_recursive_newton_euler() {
    check_arm_against_rnea(7, Some(4), Form::Auto);
    check_arm_against_rnea(4, Some(1), Form::Intermediates);
}

/// An arm in the relative form with a small-angle frame, a body placed from another
/// body, forces at named and placed points, an input, and a reference off zero.
const ARM: &str = r#"{
    "name": "arm", "coordinates": ["phi", "theta", "eps"],
    "parameters": {"h": 0.8, "l1": 0.5, "l2": 0.4, "d": 0.1, "c": 0.05, "m1": 2, "m2": 1.5, "m3": 0.5,
                   "a": 0.1, "b": 0.2, "J1": 0.01, "J2": 0.02, "J3": 0.03, "F": 3, "Fx": 1, "g": 9.81, "k": 40},
    "inputs": ["u"],
    "frames": {
        "K1": {"rotation": [["z", "phi"]]},
        "K2": {"parent": "K1", "rotation": [["y", "theta"]]},
        "K3": {"parent": "K2", "rotation": [["x", "eps"], ["z", "theta/3"]]}
    },
    "gravity": ["0", "0", "-g"],
    "potential": "1/2*k*eps^2",
    "dissipation": "1/2*c*phi_dot^2",
    "linearize": {"point": {"phi": "0", "theta": "1/2", "eps": "0"}},
    "points": {
        "tip": {"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "0"]},
        "elbow": {"from": "shoulder", "in": "K2", "offset": ["l1", "0", "0"]},
        "shoulder": {"offset": ["0", "0", "h"]}
    },
    "bodies": [
        {"name": "upper", "mass": "m1", "frame": "K2", "inertia": {"cuboid": {"x": "l1", "y": "a", "z": "b"}},
         "position": {"from": "shoulder", "in": "K2", "offset": ["l1/2", "0", "0"]}},
        {"name": "payload", "mass": "m3", "position": {"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "d"]}},
        {"name": "forearm", "mass": "m2", "frame": "K3", "inertia": ["J1", "J2", "J3"],
         "position": {"from": "elbow", "in": "K3", "offset": ["l2/2", "0", "0"]}}
    ],
    "forces": [
        {"force": ["0", "0", "-F"], "point": "tip"},
        {"force": ["Fx + u", "0", "0"], "point": {"from": "elbow", "in": "K2", "offset": ["0", "0", "c"]}},
        {"force": ["0", "u*theta_dot", "0"], "body": "payload"}
    ],
    "moments": [{"moment": ["u", "0", "1/10"], "body": "forearm", "components": "body"}]
}"#;

#[test]
fn relative_arm_with_forces_at_points_agrees_with_the_expanded_form() {
    compare_all("arm", model(ARM), 4);
}

#[test]
fn rheonomic_chain_agrees_with_the_expanded_form() {
    // A prescribed spin of the first frame and a time-varying offset: the explicit
    // time derivatives (∂r/∂t, ∂ω/∂t) through the list.
    let m = model(
        r#"{"name": "spun", "coordinates": ["a", "b"], "parameters": {"W": 2, "l": 0.5, "m": 1, "g": 9.81},
        "frames": {"K0": {"rotation": [["z", "W*t"], ["x", "a"]]},
                   "K1": {"parent": "K0", "rotation": [["y", "b"], ["z", "a*b"]]}},
        "points": {"j": {"in": "K0", "offset": ["0", "0", "-l*(1 + sin(t)/4)"]}},
        "bodies": [{"name": "r", "mass": "m", "frame": "K1", "inertia": [["1/10", "1/50", "0"], ["1/50", "1/5", "1/30"], ["0", "1/30", "1/4"]],
                    "position": {"from": "j", "in": "K1", "offset": ["l*a", "0", "-l/2"]}}],
        "gravity": ["0", "0", "-g"], "linearize": {"point": {"a": "0", "b": "0"}}}"#,
    );
    compare_all("spun", m, 4);
}

/// The arm's M (composite rigid bodies) and h (backward recursion of forces and
/// moments) are each one named intermediate, or a number: no sum over bodies is left
/// in them (issue 14: 1,846 operations with the intermediates they need, at most
/// 3,000).
#[test]
fn arm_mass_matrix_and_h_are_single_entries() {
    let d = derive(model(&eomgen::generators::arm(7)), Form::Auto);
    for (k, x) in d.eom.mass_matrix.iter().flatten().chain(&d.eom.h).enumerate() {
        assert!(eomgen::cas::is_trivial(x), "entry {k}: {x}");
    }
}

/// The arm with one prismatic joint keeps composite rigid bodies (issue 23): every entry
/// of M and h is one named intermediate or a number, as for the all-revolute arm (the
/// body-by-body sum, taken where an offset depending on q was refused, leaves sums).
#[test]
fn prismatic_arm_mass_matrix_and_h_are_single_entries() {
    for k in [1, 4, 7] {
        let d = derive(model(&eomgen::generators::arm_prismatic(7, k)), Form::Auto);
        for (e, x) in d.eom.mass_matrix.iter().flatten().chain(&d.eom.h).enumerate() {
            assert!(eomgen::cas::is_trivial(x), "joint {k} prismatic, entry {e}: {x}");
        }
    }
}

/// Short prismatic arms, every joint prismatic in turn, against the expanded form.
#[test]
fn prismatic_arms_agree_with_the_expanded_form() {
    for k in 1..=3 {
        compare_all(&format!("arm_3_prismatic_{k}"), model(&eomgen::generators::arm_prismatic(3, k)), 2);
    }
}

/// Slides of every kind the composite recursion accepts, against the expanded form: a
/// cart along x in inertial components (two sites sliding with x) with a pendulum on
/// it, a telescoping rod and a rigid body that is itself a sliding site and the pivot of
/// the next rotation (three sites sliding with s), a slide along a skew axis whose
/// coefficients change with time, a screw (the angle and the offset of one frame follow
/// one coordinate), on a base that moves with time; forces at sliding points.
const SLIDES: &str = r#"{
    "name": "slides", "coordinates": ["x", "phi", "s", "psi", "u3"],
    "parameters": {"mc": 2, "m1": 1.5, "m2": 0.7, "m3": 0.4, "m4": 0.9, "l": 0.6, "a": 0.2, "p": 0.05,
                   "W": 0.7, "g": 9.81, "k": 3},
    "frames": {
        "K1": {"rotation": [["y", "phi"]]},
        "K2": {"parent": "K1", "rotation": [["x", "psi"]]},
        "K3": {"parent": "K2", "rotation": [["z", "u3"]]}
    },
    "gravity": ["0", "0", "-g"],
    "potential": "1/2*k*s^2",
    "points": {
        "cart_top": {"offset": ["x", "1/10*sin(W*t)", "0"]},
        "sleeve": {"from": "cart_top", "in": "K1", "offset": ["0", "0", "-(l + s)"]},
        "skew": {"from": "slider", "in": "K2", "offset": ["3/5*s*(1 + t/4)", "4/5*s", "a"]}
    },
    "bodies": [
        {"name": "cart", "mass": "mc", "position": ["x", "1/10*sin(W*t)", "-1/10"]},
        {"name": "rod", "mass": "m1", "frame": "K1", "inertia": {"rod": {"length": "l", "axis": "z"}},
         "position": {"from": "cart_top", "in": "K1", "offset": ["0", "0", "-l/2"]}},
        {"name": "slider", "mass": "m2", "frame": "K2", "inertia": [["1/20", "1/100", "0"], ["1/100", "1/30", "1/70"], ["0", "1/70", "1/25"]],
         "position": {"from": "sleeve", "in": "K1", "offset": ["a*s", "3/4*a*s", "0"]}},
        {"name": "tip", "mass": "m3", "position": {"from": "skew", "in": "K2", "offset": ["0", "a", "0"]}},
        {"name": "nut", "mass": "m4", "frame": "K3", "inertia": ["1/40", "1/50", "1/60"],
         "position": {"from": "tip", "in": "K3", "offset": ["a", "0", "p*u3"]}}
    ],
    "forces": [
        {"force": ["1", "0", "s_dot"], "point": "skew"},
        {"force": ["0", "1/2", "0"], "point": {"from": "sleeve", "in": "K1", "offset": ["0", "0", "s"]}}
    ]
}"#;

#[test]
fn slides_agree_with_the_expanded_form() {
    compare_all("slides", model(SLIDES), 4);
}

/// Random mechanisms (relative joints and placements, parent frames, moving bases,
/// frames spinning with time, forces at points, moments): the recursions of the
/// intermediates route (composite-body M where the structure allows it, the backward
/// force recursion for h) against the expanded derivation, not only on the examples.
#[test]
fn random_mechanisms_agree_with_the_expanded_form() {
    let seed = common::mechanisms::seed(2024);
    common::mechanisms::for_each(seed ^ 0x1e7, common::mechanisms::cases(40) / 2, &mut |m| {
        compare_all(&m.name, m.clone(), 2);
    });
}

/// A steering head tilted by `lam`: the rotation sandwich y(lam) z(delta) y(-lam) on a
/// rolling rear frame, with `sin(-lam)` and an identically zero sum
/// `cos(lam)*sin(-lam) + cos(-lam)*sin(lam)` written into a position and the potential
/// (issue 24, item 4). `head` is either the sandwich or the same rotation as a matrix.
fn steering_head(head: &str, offset: &str, extra_potential: &str) -> String {
    format!(
        r#"{{
  "name": "steering_head",
  "coordinates": ["phi", "delta"],
  "parameters": {{"m1": 10.0, "m2": 2.0, "h1": 0.6, "a2": 0.3, "b2": 0.1, "e2": 0.7, "k2": 3.0,
                  "J1": 1.5, "J2x": 0.2, "J2y": 0.3, "J2z": 0.1, "lam": "pi/10", "k": 50.0, "g": 9.81}},
  "frames": {{
    "rear": {{"rotation": [["x", "phi"]]}},
    "head": {{"parent": "rear", {head}}}
  }},
  "bodies": [
    {{"name": "frame", "mass": "m1", "position": {{"in": "rear", "offset": ["0", "0", "h1"]}}, "frame": "rear",
      "inertia": ["J1", "J1", "J1"]}},
    {{"name": "fork", "mass": "m2", "position": {{"in": "head", "offset": [{offset}]}}, "frame": "head",
      "inertia": ["J2x", "J2y", "J2z"]}}
  ],
  "gravity": ["0", "0", "-g"],
  "potential": ["1/2*k*delta^2"{extra_potential}],
  "linearize": {{"point": {{"phi": "0", "delta": "0"}}}}
}}"#
    )
}

#[test]
fn a_steering_head_prints_no_sign_in_a_trigonometric_argument() {
    let zero = "(cos(lam)*sin(-lam) + cos(-lam)*sin(lam))";
    let sandwich = model(&steering_head(
        r#""rotation": [["y", "lam"], ["z", "delta"], ["y", "-lam"]]"#,
        &format!(r#""a2 + e2*{zero}", "-b2*sin(-lam)/sin(lam)", "h1*cos(-lam)/cos(lam)""#),
        &format!(r#", "k2*{zero}^2*delta^2""#),
    ));
    // The same rotation, about the head axis u = (sin lam, 0, cos lam) of the rear
    // frame by delta, written out by Rodrigues' formula:
    // A = cos(delta) I + sin(delta) [u]x + (1 - cos(delta)) u u^T.
    let (cd, sd, s, c) = ("cos(delta)", "sin(delta)", "sin(lam)", "cos(lam)");
    let rodrigues = format!(
        r#""matrix": [["{cd} + (1 - {cd})*{s}^2", "-{sd}*{c}", "(1 - {cd})*{s}*{c}"],
                    ["{sd}*{c}", "{cd}", "-{sd}*{s}"],
                    ["(1 - {cd})*{s}*{c}", "{sd}*{s}", "{cd} + (1 - {cd})*{c}^2"]]"#
    );
    let matrix = model(&steering_head(&rodrigues, r#""a2", "b2", "h1""#, ""));
    let reference = derive(matrix.clone(), Form::Expanded);
    let mut rng = Rng::new(24);
    for form in [Form::Expanded, Form::Intermediates] {
        let d = derive(sandwich.clone(), form);
        assert_eq!(d.intermediates.is_empty(), form == Form::Expanded);
        let doc = eomgen::emit::ir::doc(&d);
        let latex_options = eomgen::emit::latex::LatexOptions { standalone: false, kinematics: true };
        for (what, text) in [
            ("JSON", eomgen::emit::json::to_string(&d)),
            ("Rust", eomgen::emit::rust::module(&doc, "test")),
            ("LaTeX", eomgen::emit::latex::latex(&doc, &latex_options)),
        ] {
            for bad in ["sin(-", "cos(-", "(-\\mathit{lam})", "(-lam).sin()", "(-lam).cos()"] {
                assert!(!text.contains(bad), "{form:?} {what}: `{bad}` in the output");
            }
        }
        // The planted zero sum vanishes: e2 and k2 occur nowhere.
        let mut all: Vec<&Atom> = d.eom.mass_matrix.iter().flatten().chain(&d.eom.h).collect();
        all.push(&d.energies.potential);
        all.extend(d.kinematics.bodies.iter().flat_map(|b| b.point.position.iter()));
        all.extend(d.intermediates.iter().map(|(_, a)| a));
        for a in all {
            assert!(!eomgen::cas::contains(a, "e2") && !eomgen::cas::contains(a, "k2"), "{form:?}: {a}");
        }
        // M and h against the matrix frame's, at random states.
        for _ in 0..4 {
            let env = random_state(&sandwich, &mut rng);
            let ei = with_intermediates(&d, env.clone());
            for r in 0..2 {
                for c in 0..2 {
                    let (a, b) = (&reference.eom.mass_matrix[r][c], &d.eom.mass_matrix[r][c]);
                    compare(&format!("{form:?} M[{r}][{c}]"), a, b, &env, &ei);
                }
                compare(&format!("{form:?} h[{r}]"), &reference.eom.h[r], &d.eom.h[r], &env, &ei);
            }
        }
    }
}

// ---------------------------------------------------------------------------------
// Small-angle (notes 2.49) and `matrix` frames on intermediates (issue 23, item 1):
// the definitions of the expanded route (kinematics.rs) taken through the list.

/// Every test model with a `small_angles` or `matrix` frame (copied from
/// tests/kinematics.rs, tests/placements.rs, tests/constraints.rs, tests/composition.rs
/// and tests/fuzz.rs; no model of examples/ has one). The frames of tests/placements.rs
/// are shortened to one rotation each for A and B (their products of nine rotations
/// take minutes on the expanded route).
fn small_angle_and_matrix_models() -> Vec<(&'static str, String)> {
    let cardan = r#"{"name": "cardan", "coordinates": ["alpha", "beta", "gamma"],
      "frames": {"K": {"rotation": [["x","alpha"],["y","beta"],["z","gamma"]], "small_angles": true}},
      "bodies": [{"name": "b", "mass": "1", "position": ["0","0","0"], "frame": "K", "inertia": ["1","2","3"]}]}"#;
    let cardan_matrix = r#"{"name": "matrix", "coordinates": ["alpha", "beta", "gamma"],
      "frames": {"K": {"matrix": [["cos(alpha)","-sin(alpha)","0"],["sin(alpha)","cos(alpha)","0"],["0","0","1"]]}},
      "bodies": [{"name": "b", "mass": "1", "position": ["0","0","0"], "frame": "K", "inertia": ["1","2","3"]}]}"#;
    let frames = r#"{"name": "frames", "coordinates": ["q1", "q2", "q3"],
      "frames": {
        "A": {"rotation": [["x", "q1"]]},
        "B": {"parent": "A", "rotation": [["z", "q2"]]},
        "C": {"parent": "B", "matrix": [["cos(q1)", "-sin(q1)", "0"], ["sin(q1)", "cos(q1)", "0"], ["0", "0", "1"]]},
        "D": {"parent": "C", "rotation": [["y", "q2"], ["z", "q1"], ["x", "q3"]], "small_angles": true}
      },
      "bodies": [{"name": "b", "mass": "1", "position": {"in": "D", "offset": ["1", "2", "3"]}}]}"#;
    let arm = r#"{"name": "arm", "coordinates": ["phi", "theta", "eps"],
      "parameters": {"h": 0.8, "l1": 0.5, "l2": 0.4, "d": 0.1, "c": 0.05, "m1": 2, "m2": 1.5, "m3": 0.5,
                     "a": 0.1, "b": 0.2, "J1": 0.01, "J2": 0.02, "J3": 0.03, "F": 3, "Fx": 1, "g": 9.81, "k": 40},
      "inputs": ["u"],
      "frames": {
        "K1": {"rotation": [["z", "phi"]]},
        "K2": {"parent": "K1", "rotation": [["y", "theta"]]},
        "K3": {"parent": "K2", "rotation": [["x", "eps"]], "small_angles": true}
      },
      "gravity": ["0", "0", "-g"], "potential": "1/2*k*eps^2", "dissipation": "1/2*c*phi_dot^2",
      "linearize": {"point": {"phi": "0", "theta": "1/2", "eps": "0"}},
      "points": {
        "tip": {"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "0"]},
        "elbow": {"from": "shoulder", "in": "K2", "offset": ["l1", "0", "0"]},
        "shoulder": {"offset": ["0", "0", "h"]}
      },
      "bodies": [
        {"name": "upper", "mass": "m1", "frame": "K2", "inertia": {"cuboid": {"x": "l1", "y": "a", "z": "b"}},
         "position": {"from": "shoulder", "in": "K2", "offset": ["l1/2", "0", "0"]}},
        {"name": "payload", "mass": "m3", "position": {"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "d"]}},
        {"name": "forearm", "mass": "m2", "frame": "K3", "inertia": ["J1", "J2", "J3"],
         "position": {"from": "elbow", "in": "K3", "offset": ["l2/2", "0", "0"]}}
      ],
      "forces": [
        {"force": ["0", "0", "-F"], "point": "tip"},
        {"force": ["Fx + u", "0", "0"], "point": {"from": "elbow", "in": "K2", "offset": ["0", "0", "c"]}},
        {"force": ["0", "u*theta_dot", "0"], "body": "payload"}
      ]}"#;
    let fuzz = r#"{"name": "a", "coordinates": ["x"], "frames": {"K": {"rotation": [["q", "x"]], "small_angles": true}},
      "bodies": [{"name": "b", "mass": "1", "position": ["x","0","0"], "frame": "K", "inertia": {"cylinder": {"radius": "1", "length": "2"}}}]}"#;
    vec![
        ("kinematics small-angle Cardan", cardan.to_string()),
        ("kinematics matrix", cardan_matrix.to_string()),
        ("placements frames", frames.to_string()),
        ("placements arm", arm.to_string()),
        ("constraints slider-crank explicit", SLIDER_CRANK_EXPLICIT.to_string()),
        ("composition small angles", SMALL_ANGLES.to_string()),
        ("composition matrix frame", MATRIX_FRAME.to_string()),
        ("fuzz small angle about q", fuzz.replace(r#"["q", "x"]"#, r#"["z", "x"]"#)),
        ("small-angle and matrix chain", small_angle_matrix_chain()),
    ]
}

/// Every test model with a small-angle or `matrix` frame on both routes: the same M,
/// h, Q, T, V, D, kinematics, frames of interest and linear matrices (1e-12), and no
/// fallback.
#[test]
fn small_angle_and_matrix_frames_agree_with_the_expanded_form() {
    for (name, json) in small_angle_and_matrix_models() {
        compare_all_tol(name, model(&json), 3, 1e-12);
    }
}

/// The chain of small-angle and matrix joints: `--form auto` takes intermediates, and
/// simulate (1 s, with a steady input torque) and the static equilibrium (with its
/// poles) on intermediates equal the expanded route's.
#[test]
fn a_small_angle_and_matrix_chain_simulates_and_rests_as_expanded() {
    use eomgen::{equilibrium, simulate};
    let m = model(&small_angle_matrix_chain());
    assert!(eomgen::intermediates::wants_intermediates(&m));
    let (di, de) = (derive(m.clone(), Form::Auto), derive(m, Form::Expanded));
    assert!(!di.intermediates.is_empty() && de.intermediates.is_empty());
    assert!(di.warnings.iter().all(|w| !w.contains("expanded")), "{:?}", di.warnings);
    let initial = vec![0.3, -0.2, 0.1, 0.4, 0.0, 1.0, -0.5, 0.2];
    let inputs = vec![("Mz".to_string(), eomgen::expr::Expr::Num(1, 1))];
    let o = simulate::Options { t_end: 1.0, dt_out: 0.25, rtol: 1e-10, atol: 1e-12, initial, inputs };
    let (ti, te) = (simulate::run(&di, &o, &mut |_| {}).unwrap(), simulate::run(&de, &o, &mut |_| {}).unwrap());
    assert_eq!(ti.t.len(), 5);
    for (k, (a, b)) in ti.states.iter().zip(&te.states).enumerate() {
        for (x, y) in a.iter().zip(b) {
            assert_close(*x, *y, 1e-7, &format!("state at t = {}", ti.t[k]));
        }
    }
    assert!((ti.states[4][0] - 0.3).abs() > 1e-2, "the chain moves");
    let guess = [0.2, 0.1, -0.1, 0.3];
    let (ei, ee) = (equilibrium::find(&di, &guess).unwrap(), equilibrium::find(&de, &guess).unwrap());
    for (a, b) in ei.point.iter().zip(&ee.point) {
        assert_close(*a, *b, 1e-10, "equilibrium");
    }
    assert!(ei.residual < 1e-9, "{}", ei.residual);
    let sorted = |p: &[eomgen::state_space::numeric::Pole]| {
        let mut v: Vec<(f64, f64)> = p.iter().map(|p| (p.re, p.im)).collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
        v
    };
    assert_eq!(ei.poles.len(), 8);
    for (a, b) in sorted(&ei.poles).iter().zip(&sorted(&ee.poles)) {
        assert_close(a.0, b.0, 1e-8, "pole (real part)");
        assert_close(a.1, b.1, 1e-8, "pole (imaginary part)");
    }
}

fn inline_all(a: &symbolica::atom::Atom, list: &[(String, Atom)]) -> symbolica::atom::Atom {
    let mut out = a.clone();
    for (n, d) in list.iter().rev() {
        if eomgen::cas::contains(&out, n) {
            out = eomgen::cas::subs(&out, &[(n.clone(), d.clone())]);
        }
    }
    eomgen::cas::expand(&out)
}

/// Issue 23 item 1, a measurement for the next step (the expanded closed forms as a
/// presentation of the intermediates derivation): every example of examples/models on
/// intermediates, each entry of M, h, Q, T, V, the bodies' r and J_rq and the linear
/// matrices inlined (entries substituted last to first), simplified and presented,
/// against the expanded route's printed form. On 22 Dec 2026: 542 of 546 entries
/// identical, 9 of 11 models entirely (cuboid_cardan and rotating_roll differ by
/// sin² + cos² = 1 rewrites). `cargo test --test intermediates -- --ignored --nocapture`.
#[test]
#[ignore]
fn inlined_intermediates_print_as_the_expanded_forms() {
    let (mut same, mut total, mut models_same) = (0, 0, 0);
    for (name, m) in common::examples() {
        let opt = |form| eomgen::Options { form, ..Default::default() };
        let Ok(e) = eomgen::derive(m.clone(), &opt(eomgen::Form::Expanded)) else { continue };
        let Ok(i) = eomgen::derive(m.clone(), &opt(eomgen::Form::Intermediates)) else { continue };
        let all = |d: &eomgen::Derivation| {
            let mut v: Vec<symbolica::atom::Atom> = d.eom.mass_matrix.iter().flatten().cloned().collect();
            v.extend(d.eom.h.iter().cloned());
            v.extend(d.eom.q.iter().cloned());
            v.push(d.energies.kinetic.clone());
            v.push(d.energies.potential.clone());
            for b in &d.kinematics.bodies {
                v.extend(b.point.position.iter().cloned());
                v.extend(b.point.jacobian.iter().flatten().cloned());
            }
            if let Some(l) = &d.linearized {
                for m in [&l.m, &l.c, &l.g, &l.k, &l.n, &l.f] {
                    v.extend(m.iter().flatten().cloned());
                }
            }
            v
        };
        let (ent_e, ent_i) = (all(&e), all(&i));
        assert_eq!(ent_e.len(), ent_i.len(), "{name}");
        let mut s = 0;
        for (x, y) in ent_e.iter().zip(&ent_i) {
            let y = eomgen::simplify::simplify(&inline_all(y, &i.intermediates));
            let (px, py) = (format!("{}", eomgen::simplify::present(x)), format!("{}", eomgen::simplify::present(&y)));
            if px == py {
                s += 1;
            } else if px.len() < 200 {
                eprintln!("  {name}: {px}  |  {py}");
            }
        }
        eprintln!("{name}: {s}/{} entries identical", ent_e.len());
        same += s;
        total += ent_e.len();
        if s == ent_e.len() {
            models_same += 1;
        }
    }
    eprintln!("TOTAL {same}/{total}, models all-identical {models_same}");
}
