//! Points and placements (`{"from", "in", "offset"}`): the relative form of a model
//! gives exactly the M, h, Q and linear matrices of the same model written with
//! flattened inertial positions, and the structured form is resolved in dependency order.
#![allow(clippy::needless_range_loop)]
mod common;

use common::*;
use eomgen::model::{Application, Model, Site};
use eomgen::simplify::simplify;
use eomgen::{derive, Derivation, Options};
use serde_json::{json, Map, Value};
use symbolica::atom::Atom;

fn run(m: Model) -> Derivation {
    derive(m, &Options { form: eomgen::intermediates::Form::Expanded, ..Options::default() })
        .unwrap_or_else(|e| panic!("{e}"))
}

#[track_caller]
fn same(a: &Atom, b: &Atom, what: &str) {
    let d = simplify(&(a - b));
    assert!(d.is_zero(), "{what}: {} != {}", eomgen::cas::to_expr(a), eomgen::cas::to_expr(b));
}

/// M, h, Q and (when present) M, C, G, K, N, F of the linearization agree exactly.
fn assert_equivalent(relative: &str, flat: &str) {
    let (r, f) = (run(model(relative)), run(model(flat)));
    let n = r.eom.h.len();
    for i in 0..n {
        same(&r.eom.h[i], &f.eom.h[i], &format!("h[{i}]"));
        same(&r.eom.q[i], &f.eom.q[i], &format!("Q[{i}]"));
        for j in 0..n {
            same(&r.eom.mass_matrix[i][j], &f.eom.mass_matrix[i][j], &format!("M[{i}][{j}]"));
        }
    }
    same(&r.energies.potential, &f.energies.potential, "V");
    if let (Some(a), Some(b)) = (&r.linearized, &f.linearized) {
        for (name, x, y) in [
            ("M", &a.m, &b.m),
            ("C", &a.c, &b.c),
            ("G", &a.g, &b.g),
            ("K", &a.k, &b.k),
            ("N", &a.n, &b.n),
            ("F", &a.f, &b.f),
        ] {
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                for (j, (p, q)) in u.iter().zip(v).enumerate() {
                    same(p, q, &format!("{name}[{i}][{j}]"));
                }
            }
        }
    } else {
        assert!(r.linearized.is_none() && f.linearized.is_none());
    }
}

/// The spatial chain as `generators::spatial_chain` wrote it before placements: every
/// position flattened by hand through definitions of the A_IK entries.
fn spatial_chain_flat(n: usize) -> String {
    let mut coords = Vec::new();
    let mut params = Map::new();
    let mut defs = Map::new();
    let mut frames = Map::new();
    let mut bodies = Vec::new();
    params.insert("g".into(), json!(9.81));
    let mut joint = ["0".to_string(), "0".to_string(), "0".to_string()];
    for i in 1..=n {
        coords.push(format!("a{i}"));
        coords.push(format!("b{i}"));
        params.insert(format!("m{i}"), json!(1.0));
        params.insert(format!("l{i}"), json!(0.4));
        let mut frame = Map::new();
        frame.insert("rotation".into(), json!([["x", format!("a{i}")], ["y", format!("b{i}")]]));
        if i > 1 {
            frame.insert("parent".into(), json!(format!("K{}", i - 1)));
        }
        frames.insert(format!("K{i}"), Value::Object(frame));
        let local_a = [
            [format!("cos(b{i})"), "0".to_string(), format!("sin(b{i})")],
            [format!("sin(a{i})*sin(b{i})"), format!("cos(a{i})"), format!("-sin(a{i})*cos(b{i})")],
            [format!("-cos(a{i})*sin(b{i})"), format!("sin(a{i})"), format!("cos(a{i})*cos(b{i})")],
        ];
        for r in 0..3 {
            for c in 0..3 {
                let e = if i == 1 {
                    local_a[r][c].clone()
                } else {
                    (0..3).map(|k| format!("A{}_{r}{k}*({})", i - 1, local_a[k][c])).collect::<Vec<_>>().join(" + ")
                };
                defs.insert(format!("A{i}_{r}{c}"), json!(e));
            }
        }
        let centre: Vec<String> = (0..3).map(|r| format!("{} - l{i}/2*A{i}_{r}2", joint[r])).collect();
        bodies.push(json!({
            "name": format!("rod{i}"), "mass": format!("m{i}"), "position": centre, "frame": format!("K{i}"),
            "inertia": {"rod": {"length": format!("l{i}"), "axis": "z"}},
        }));
        joint = std::array::from_fn(|r| format!("{} - l{i}*A{i}_{r}2", joint[r]));
    }
    let point: Map<String, Value> = coords.iter().map(|c| (c.clone(), json!("0"))).collect();
    json!({
        "name": format!("spatial_chain_{n}"), "coordinates": coords, "parameters": params, "definitions": defs,
        "frames": frames, "bodies": bodies, "gravity": ["0", "0", "-g"], "linearize": {"point": point},
    })
    .to_string()
}

#[test]
fn spatial_chain_relative_equals_flattened() {
    for n in [1, 2, 3] {
        assert_equivalent(&eomgen::generators::spatial_chain(n), &spatial_chain_flat(n));
    }
}

/// An arm on a turntable: a shoulder point, an upper arm (frame K2), an elbow point, a
/// forearm on a small-angle frame K3, a payload placed from the forearm's centre of mass
/// (a body placed from a body), a tip point placed from a body, and forces at a named
/// point, at a placement and at a body.
const ARM_COMMON: &str = r#"
    "name": "arm", "coordinates": ["phi", "theta", "eps"],
    "parameters": {"h": 0.8, "l1": 0.5, "l2": 0.4, "d": 0.1, "c": 0.05, "m1": 2, "m2": 1.5, "m3": 0.5,
                   "a": 0.1, "b": 0.2, "J1": 0.01, "J2": 0.02, "J3": 0.03, "F": 3, "Fx": 1, "g": 9.81, "k": 40},
    "inputs": ["u"],
    "frames": {
        "K1": {"rotation": [["z", "phi"]]},
        "K2": {"parent": "K1", "rotation": [["y", "theta"]]},
        "K3": {"parent": "K2", "rotation": [["x", "eps"]], "small_angles": true}
    },
    "gravity": ["0", "0", "-g"],
    "potential": "1/2*k*eps^2",
    "dissipation": "1/2*c*phi_dot^2",
    "linearize": {"point": {"phi": "0", "theta": "1/2", "eps": "0"}},
"#;

fn arm_relative() -> String {
    format!(
        r#"{{{ARM_COMMON}
    "points": {{
        "tip": {{"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "0"]}},
        "elbow": {{"from": "shoulder", "in": "K2", "offset": ["l1", "0", "0"]}},
        "shoulder": {{"offset": ["0", "0", "h"]}}
    }},
    "bodies": [
        {{"name": "upper", "mass": "m1", "frame": "K2", "inertia": {{"cuboid": {{"x": "l1", "y": "a", "z": "b"}}}},
          "position": {{"from": "shoulder", "in": "K2", "offset": ["l1/2", "0", "0"]}}}},
        {{"name": "payload", "mass": "m3", "position": {{"from": "forearm", "in": "K3", "offset": ["l2/2", "0", "d"]}}}},
        {{"name": "forearm", "mass": "m2", "frame": "K3", "inertia": ["J1", "J2", "J3"],
          "position": {{"from": "elbow", "in": "K3", "offset": ["l2/2", "0", "0"]}}}}
    ],
    "forces": [
        {{"force": ["0", "0", "-F"], "point": "tip"}},
        {{"force": ["Fx + u", "0", "0"], "point": {{"from": "elbow", "in": "K2", "offset": ["0", "0", "c"]}}}},
        {{"force": ["0", "u*theta_dot", "0"], "body": "payload"}}
    ]
}}"#
    )
}

/// The same arm with every position written out by hand from A_IK of K1, K2 and K3
/// (K3 = K2 (I + ẽ), so A_IK,3 e_x = A_IK,2 e_x and A_IK,3 e_z = A_IK,2 (e_z − ε e_y)).
fn arm_flat() -> String {
    format!(
        r#"{{{ARM_COMMON}
    "bodies": [
        {{"name": "upper", "mass": "m1", "frame": "K2", "inertia": {{"cuboid": {{"x": "l1", "y": "a", "z": "b"}}}},
          "position": ["l1/2*cos(phi)*cos(theta)", "l1/2*sin(phi)*cos(theta)", "h - l1/2*sin(theta)"]}},
        {{"name": "payload", "mass": "m3", "position": [
            "(l1 + l2)*cos(phi)*cos(theta) + d*(eps*sin(phi) + cos(phi)*sin(theta))",
            "(l1 + l2)*sin(phi)*cos(theta) + d*(-eps*cos(phi) + sin(phi)*sin(theta))",
            "h - (l1 + l2)*sin(theta) + d*cos(theta)"]}},
        {{"name": "forearm", "mass": "m2", "frame": "K3", "inertia": ["J1", "J2", "J3"],
          "position": ["(l1 + l2/2)*cos(phi)*cos(theta)", "(l1 + l2/2)*sin(phi)*cos(theta)", "h - (l1 + l2/2)*sin(theta)"]}}
    ],
    "forces": [
        {{"force": ["0", "0", "-F"], "point": ["(l1 + l2)*cos(phi)*cos(theta)", "(l1 + l2)*sin(phi)*cos(theta)", "h - (l1 + l2)*sin(theta)"]}},
        {{"force": ["Fx + u", "0", "0"], "point": ["l1*cos(phi)*cos(theta) + c*cos(phi)*sin(theta)",
            "l1*sin(phi)*cos(theta) + c*sin(phi)*sin(theta)", "h - l1*sin(theta) + c*cos(theta)"]}},
        {{"force": ["0", "u*theta_dot", "0"], "body": "payload"}}
    ]
}}"#
    )
}

#[test]
fn arm_relative_equals_flattened() {
    assert_equivalent(&arm_relative(), &arm_flat());
}

#[test]
fn converted_examples_equal_their_flattened_form() {
    for (name, from, to) in [
        (
            "cuboid_cardan",
            r#"{"in": "K", "offset": ["0", "0", "-s"]}"#,
            r#"["-s*sin(beta)", "s*sin(alpha)*cos(beta)", "-s*cos(alpha)*cos(beta)"]"#,
        ),
        (
            "rotating_roll",
            r#"{"in": "roll_frame", "offset": ["a", "0", "0"]}"#,
            r#"["a*cos(theta)*cos(psi)", "a*cos(theta)*sin(psi)", "-a*sin(theta)"]"#,
        ),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/models/{name}.json"));
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains(from), "{name} is in relative form");
        assert_equivalent(&text, &text.replace(from, to));
    }
}

#[test]
fn structured_form_is_resolved_in_dependency_order() {
    let m = model(&arm_relative());
    let names: Vec<&str> = m.placement_order.iter().map(|&s| m.site_name(s)).collect();
    for (before, after) in
        [("shoulder", "elbow"), ("elbow", "forearm"), ("forearm", "tip"), ("forearm", "payload"), ("shoulder", "upper")]
    {
        let pos = |n: &str| names.iter().position(|x| *x == n).unwrap();
        assert!(pos(before) < pos(after), "{before} before {after} in {names:?}");
    }
    assert_eq!(names.len(), 6);
    let (tip, elbow) = (&m.points[0], &m.points[1]);
    assert_eq!((tip.name.as_str(), elbow.name.as_str()), ("tip", "elbow"));
    assert_eq!(tip.position.from, Some(Site::Body(2)));
    assert_eq!(elbow.position.from, Some(Site::Point(2)));
    assert_eq!(elbow.position.frame, Some(1));
    assert_eq!(m.bodies[1].position.from, Some(Site::Body(2)), "payload from forearm");
    match &m.forces[0].at {
        Application::Point(p) => assert_eq!(p.from, Some(Site::Point(0))),
        other => panic!("{other:?}"),
    }
    let shoulder = &m.points[2].position;
    assert_eq!((shoulder.from, shoulder.frame), (None, None));
}

/// A_IK written out for placements ([`Model::rotation`]) equals the rotation of the
/// kinematics stage (built separately from the elementary matrices, parents and
/// small angles) for every kind of frame.
#[test]
fn placement_rotations_equal_the_kinematic_rotations() {
    let m = model(
        r#"{"name": "frames", "coordinates": ["q1", "q2", "q3"],
        "frames": {
            "A": {"rotation": [["x", "q1"], ["y", "q2"], ["z", "q3"]]},
            "B": {"parent": "A", "rotation": [["z", "q2"], ["y", "q1"], ["x", "2*q3"]]},
            "C": {"parent": "B", "matrix": [["cos(q1)", "-sin(q1)", "0"], ["sin(q1)", "cos(q1)", "0"], ["0", "0", "1"]]},
            "D": {"parent": "C", "rotation": [["y", "q2"], ["z", "q1"], ["x", "q3"]], "small_angles": true}
        },
        "bodies": [{"name": "b", "mass": "1", "position": {"in": "D", "offset": ["1", "2", "3"]}}]}"#,
    );
    let k = eomgen::kinematics::derive(&m);
    for (f, rot) in k.frames.iter().enumerate() {
        let a = m.rotation(f);
        for i in 0..3 {
            for j in 0..3 {
                same(&eomgen::cas::to_atom(&a[i][j]), &rot.a_ik[i][j], &format!("frame {f} A_IK[{i}][{j}]"));
            }
        }
    }
}

/// `inertia_frame` (Addition round 3): an inertia written in a frame a constant
/// rotation away from the body's frame gives exactly the equations of the same body
/// whose frame is that one (same angular velocity, the tensor in its own components):
/// the fork of a bicycle, F = A y(lam) z(delta) with its inertia in H = F y(-lam), and
/// the other way round, the body frame a constant rotation below the inertia's frame.
#[test]
fn an_inertia_frame_equals_the_body_in_that_frame() {
    let frames = r#""frames": {"A": {"rotation": [["z", "psi"], ["x", "phi"]]}, "F": {"parent": "A", "rotation": [["y", "lam"], ["z", "delta"]]}, "H": {"parent": "F", "rotation": [["y", "-lam"]]}, "G": {"parent": "F", "rotation": [["x", "beta"]]}}"#;
    let model = |frame: &str, extra: &str| {
        format!(
            r#"{{"name": "fork", "coordinates": ["psi", "phi", "delta"], "parameters": {{"m": 2, "lam": 0.3, "beta": 0.7, "a": 0.4, "Ixx": 0.05, "Iyy": 0.06, "Izz": 0.007, "Ixz": -0.008, "g": 9.81}}, {frames}, "bodies": [{{"name": "fork", "mass": "m", "position": {{"in": "F", "offset": ["a", "0", "-a"]}}, "frame": "{frame}", "inertia": [["Ixx", "0", "Ixz"], ["0", "Iyy", "0"], ["Ixz", "0", "Izz"]]{extra}}}], "gravity": ["0", "0", "g"]}}"#
        )
    };
    assert_equivalent(&model("F", r#", "inertia_frame": "H""#), &model("H", ""));
    // The body's frame G = F x(beta) below the inertia's frame: equal in value (the
    // expanded forms differ by cos⁴β + 2 cos²β sin²β + sin⁴β = 1, which the simplifier
    // does not take).
    let (a, b) = (run(common::model(&model("G", r#", "inertia_frame": "F""#))), run(common::model(&model("F", ""))));
    let mut rng = Rng::new(26);
    for _ in 0..5 {
        let env = random_state(&a.model, &mut rng);
        for i in 0..3 {
            assert_close(env.num(&a.eom.h[i]), env.num(&b.eom.h[i]), 1e-12, &format!("h[{i}]"));
            for j in 0..3 {
                let (x, y) = (env.num(&a.eom.mass_matrix[i][j]), env.num(&b.eom.mass_matrix[i][j]));
                assert_close(x, y, 1e-12, &format!("M[{i}][{j}]"));
            }
        }
    }
    // Teeth: the inertia in H is not the inertia in F.
    let (a, b) = (run(common::model(&model("F", r#", "inertia_frame": "H""#))), run(common::model(&model("F", ""))));
    assert!(!simplify(&(&a.eom.mass_matrix[0][0] - &b.eom.mass_matrix[0][0])).is_zero());
}
