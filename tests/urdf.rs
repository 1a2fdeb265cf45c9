//! `eomgen import urdf`: the UR5 of tests/data (example-robot-data, BSD 3-Clause,
//! tests/data/LICENSE.example-robot-data) imports, derives, and its M(q) and h(q, q̇)
//! equal Pinocchio's crba and rnea(q, v, 0) at 20 random states (stored in
//! tests/data/ur5_pinocchio.json by benches/pinocchio_urdf.py, so no Python or network
//! is needed here); bad files get exact messages.
mod common;
#[path = "urdf/floating.rs"]
mod floating;

use std::path::Path;

use eomgen::eval::Env;
use eomgen::import::urdf;
use eomgen::intermediates::Form;
use eomgen::model::{self, Model};

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn ur5() -> (Model, Vec<String>) {
    let i = urdf::import_file(&data("ur5_robot.urdf")).unwrap_or_else(|e| panic!("{e}"));
    (model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json)), i.notes)
}

#[test]
fn ur5_imports_with_points_placements_and_frames() {
    let (m, notes) = ur5();
    assert_eq!(
        m.coordinates,
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    let body_names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        body_names,
        ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
    );
    let p = |n: &str| m.parameters.iter().find(|(k, _)| k == n).map(|(_, v)| *v);
    assert_eq!(p("m_upper_arm_link"), Some(8.393));
    assert_eq!(p("y_shoulder_lift_joint"), Some(0.13585));
    assert_eq!(p("ixx_forearm_link"), Some(0.049443313556));
    assert_eq!(p("com_z_upper_arm_link"), Some(0.28));
    assert_eq!(p("g"), Some(9.81));
    assert!(!m.points.is_empty() && m.frames.len() >= 6);
    assert_eq!(m.inputs.len(), 6);
    assert_eq!(
        notes,
        [
            "ignored (they carry no dynamics): 7 visual, 8 collision, 6 transmission, 8 gazebo elements (meshes and geometry with them)",
            "links without a body: `world`, `base_link`, `ee_link`, `tool0`, `base` (no mass, or fixed to the world so that they carry no dynamics)",
        ]
    );
}

#[test]
fn ur5_import_is_deterministic() {
    let a = urdf::import_file(&data("ur5_robot.urdf")).unwrap().json;
    let b = urdf::import_file(&data("ur5_robot.urdf")).unwrap().json;
    assert_eq!(a, b);
}

/// Import, derive, evaluate: M and h against Pinocchio at 20 random states, 1e-10.
#[test]
fn ur5_mass_matrix_and_h_match_pinocchio() {
    let (m, _) = ur5();
    for form in [Form::Expanded, Form::Intermediates] {
        let (abs, rel) = matches_pinocchio(&m, "ur5_pinocchio.json", form, 1e-10);
        eprintln!("UR5 ({form:?}): largest difference from Pinocchio: {abs:.1e}, relative {rel:.1e}");
    }
}

/// The UR5 with its angles as written (1.57079632679, not pi/2): M and h are Pinocchio's
/// to 1e-13. The 1e-10 of the default import is the 4.9e-12 rad by which pi/2 differs
/// from the file's 1.57079632679.
#[test]
fn ur5_with_angles_as_written_matches_pinocchio_to_rounding() {
    let as_written = urdf::Options { exact_right_angles: false, ..Default::default() };
    let i = urdf::import_file_with(&data("ur5_robot.urdf"), &as_written).unwrap_or_else(|e| panic!("{e}"));
    assert!(i.json.contains("\"pitch_shoulder_lift_joint\": 1.57079632679"), "{}", i.json);
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    for form in [Form::Expanded, Form::Intermediates] {
        let (abs, rel) = matches_pinocchio(&m, "ur5_pinocchio.json", form, 1e-13);
        eprintln!("UR5 as written ({form:?}): largest difference from Pinocchio: {abs:.1e}, relative {rel:.1e}");
    }
    let i = urdf::import_file_with(&data("general_axes_mimic.urdf"), &as_written).unwrap();
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    let (abs, rel) = matches_pinocchio(&m, "general_axes_mimic_pinocchio.json", Form::Intermediates, 1e-13);
    eprintln!("general axes and mimic as written: largest difference from Pinocchio: {abs:.1e}, relative {rel:.1e}");
}

/// M and h of `m` against a reference JSON of benches/pinocchio_urdf.py at its 20
/// states, per entry `tol` (relative above 1); joints matched to coordinates by name. `form`: the expanded
/// route (kinematics, energies, Lagrange on expanded expressions) or the named
/// intermediates (the route the CLI takes for these robots, evaluated in order).
/// Returns the largest difference, absolute and relative (to max(1, |entry|)).
fn matches_pinocchio(m: &Model, reference: &str, form: Form, tol: f64) -> (f64, f64) {
    let (eom, intermediates) = match form {
        Form::Expanded => {
            let k = eomgen::kinematics::derive(m);
            let e = eomgen::energy::derive(m, &k);
            (eomgen::lagrange::derive(m, &k, &e), Vec::new())
        }
        _ => {
            let d = eomgen::derive(m.clone(), &eomgen::Options { form, ..Default::default() }).unwrap();
            assert!(!d.intermediates.is_empty());
            (d.eom, d.intermediates)
        }
    };
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data(reference)).unwrap()).unwrap();
    let joints: Vec<String> =
        reference["joints"].as_array().unwrap().iter().map(|j| urdf::identifier(j.as_str().unwrap())).collect();
    assert_eq!(joints, m.coordinates, "the reference's joints are the model's coordinates, in order");
    let states = reference["states"].as_array().unwrap();
    assert_eq!(states.len(), 20);
    let n = m.coordinates.len();
    let (mut worst, mut worst_rel) = (0f64, 0f64);
    for s in states {
        let mut env = Env::defaults(m);
        for (i, q) in m.coordinates.iter().enumerate() {
            env.set(q, s["q"][i].as_f64().unwrap());
            env.set(&Model::velocity(q), s["v"][i].as_f64().unwrap());
        }
        for (name, a) in &intermediates {
            let v = env.num(a);
            env.set(name, v);
        }
        for i in 0..n {
            let h = env.num(&eom.h[i]);
            let h_ref = s["h"][i].as_f64().unwrap();
            worst = worst.max((h - h_ref).abs());
            worst_rel = worst_rel.max((h - h_ref).abs() / h_ref.abs().max(1.0));
            common::assert_close(h, h_ref, tol, &format!("h[{i}]"));
            for j in 0..n {
                let mij = env.num(&eom.mass_matrix[i][j]);
                let r = s["M"][i][j].as_f64().unwrap();
                worst = worst.max((mij - r).abs());
                worst_rel = worst_rel.max((mij - r).abs() / r.abs().max(1.0));
                common::assert_close(mij, r, tol, &format!("M[{i}][{j}]"));
            }
        }
    }
    (worst, worst_rel)
}

/// tests/data/general_axes_mimic.urdf: revolute and prismatic axes off x, y and z, a
/// negative axis, a mimic joint (multiplier −0.5, offset 0.2), general rpy on joint and
/// inertial origins, a link on a fixed joint. M and h against Pinocchio (its mimic
/// joint reduced to the independent coordinates by q_full = S q + c in the bench
/// script; Pinocchio's own mimic joints agree with that to 4e-16). On the named
/// intermediates: fully expanded, the nested axis rotations swell beyond memory.
#[test]
fn general_axes_and_a_mimic_joint_match_pinocchio() {
    let i = urdf::import_file(&data("general_axes_mimic.urdf")).unwrap_or_else(|e| panic!("{e}"));
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    assert_eq!(m.coordinates, ["pan", "tilt", "slide", "roll"]);
    assert!(
        i.notes.contains(&"joint `finger_joint` mimics `tilt`: it has no coordinate of its own, its angle is mimic_multiplier_finger_joint*tilt + mimic_offset_finger_joint".to_string()),
        "{:?}",
        i.notes
    );
    let p = |n: &str| m.parameters.iter().find(|(k, _)| k == n).map(|(_, v)| *v);
    assert_eq!(p("mimic_multiplier_finger_joint"), Some(-0.5));
    assert_eq!(p("mimic_offset_finger_joint"), Some(0.2));
    // tilt's axis (0.36 0.48 0.8) = (sin θ cos φ, sin θ sin φ, cos θ)
    common::assert_close(p("axis_theta_tilt").unwrap(), 0.8f64.acos(), 1e-15, "theta");
    common::assert_close(p("axis_phi_tilt").unwrap(), 0.48f64.atan2(0.36), 1e-15, "phi");
    let (abs, rel) = matches_pinocchio(&m, "general_axes_mimic_pinocchio.json", Form::Intermediates, 1e-10);
    eprintln!("general axes and mimic: largest difference from Pinocchio: {abs:.1e}, relative {rel:.1e}");
}

/// The fixture with its general revolute axis (0.36 0.48 0.8) written 2.5 times as long
/// and its prismatic axis (0 0.6 0.8) 5 times: normalised with a warning, the same M
/// and h as Pinocchio's for the unit axes (a prismatic joint's displacement is along the
/// unit axis, not q times the written vector).
#[test]
fn non_unit_general_axes_are_normalised_to_pinocchios_dynamics() {
    let text = std::fs::read_to_string(data("general_axes_mimic.urdf")).unwrap();
    let text = text.replace(r#"<axis xyz="0.36 0.48 0.8"/>"#, r#"<axis xyz="0.9 1.2 2"/>"#);
    let text = text.replace(r#"<axis xyz="0 0.6 0.8"/>"#, r#"<axis xyz="0 3 4"/>"#);
    let i = urdf::import_str(&text, "scaled.urdf", "scaled.urdf").unwrap_or_else(|e| panic!("{e}"));
    let warnings: Vec<&String> = i.notes.iter().filter(|n| n.starts_with("warning")).collect();
    assert_eq!(
        warnings,
        [
            "warning: joint `tilt`: the axis (0.9 1.2 2) is not a unit vector; normalised to (0.36 0.48 0.8)",
            "warning: joint `slide`: the axis (0 3 4) is not a unit vector; normalised to (0 0.6 0.8)",
        ]
    );
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    let (abs, rel) = matches_pinocchio(&m, "general_axes_mimic_pinocchio.json", Form::Intermediates, 1e-10);
    eprintln!("scaled axes: largest difference from Pinocchio: {abs:.1e}, relative {rel:.1e}");
}

/// The UR5's rpy angles of 1.57079632679 and -3.14159265359 (11 digits) are written as
/// exact multiples of π/2, so the fixed rotations simplify; no angle parameter remains.
#[test]
fn rpy_multiples_of_a_right_angle_are_exact() {
    let i = urdf::import_file(&data("ur5_robot.urdf")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&i.json).unwrap();
    assert_eq!(
        v["frames"]["upper_arm_link"]["rotation"],
        serde_json::json!([["y", "pi/2"], ["y", "shoulder_lift_joint"]])
    );
    assert_eq!(v["frames"]["wrist_1_link"]["rotation"][0], serde_json::json!(["y", "pi/2"]));
    assert!(!i.json.contains("pitch_") && !i.json.contains("yaw_") && !i.json.contains("roll_"), "{}", i.json);
    // Not a multiple of π/2 to 1e-9: a parameter.
    let text = robot(&joint("j1", "revolute", "a", "b").replace("<axis", r#"<origin rpy="0 1.5706 0"/><axis"#))
        .replace(r#"<link name="c"/>"#, "");
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&i.json).unwrap();
    assert_eq!(v["parameters"]["pitch_j1"], serde_json::json!(1.5706));
}

/// Joint damping d is Rayleigh dissipation d q̇²/2 (in h as d q̇), friction μ the Coulomb
/// generalized force −μ sign(q̇) in Q.
#[test]
fn damping_and_friction_of_a_joint() {
    let text = robot(
        &joint("j1", "revolute", "a", "b").replace("</joint>", r#"<dynamics damping="0.7" friction="0.3"/></joint>"#),
    )
    .replace(r#"<link name="c"/>"#, "");
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    let k = eomgen::kinematics::derive(&m);
    let e = eomgen::energy::derive(&m, &k);
    let eom = eomgen::lagrange::derive(&m, &k, &e);
    for (qd, tau) in [(2.0, 1.5), (-0.4, 0.0), (0.0, -2.0)] {
        let mut env = Env::defaults(&m);
        env.set("j1", 0.3);
        env.set("j1_dot", qd);
        env.set("tau_j1", tau);
        // b spins about its own z axis through its centre: no gravity or Coriolis term.
        common::assert_close(env.num(&eom.h[0]), 0.7 * qd, 1e-14, "h = d q̇");
        let sign = if qd > 0.0 {
            1.0
        } else if qd < 0.0 {
            -1.0
        } else {
            0.0
        };
        common::assert_close(env.num(&eom.q[0]), tau - 0.3 * sign, 1e-14, "Q = τ − μ sign(q̇)");
    }
}

fn error(urdf_text: &str) -> String {
    match urdf::import_str(urdf_text, "robot.urdf", "robot.urdf") {
        Ok(i) => panic!("imported:\n{}", i.json),
        Err(e) => e.to_string(),
    }
}

const LINKS: &str = r#"<link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="c"/>"#;

fn robot(joints: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="r">
  {LINKS}
  {joints}
</robot>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/></joint>"#
    )
}

macro_rules! bad {
    ($name:ident, $text:expr, $expected:expr) => {
        #[test]
        fn $name() {
            assert_eq!(error(&$text), $expected);
        }
    };
}

bad!(
    malformed_xml_has_its_line,
    "<robot name=\"r\">\n  <link name=\"a\">\n</robot>",
    "`robot.urdf` is not well-formed XML: Unexpected closing tag: robot != link at line 3 column 8"
);

bad!(
    an_unclosed_attribute_has_its_line,
    "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a/>\n</robot>\n",
    "`robot.urdf` is not well-formed XML: Unexpected end of stream: still inside the root element at line 5 column 1"
);

bad!(
    an_unquoted_attribute_has_its_line_and_column,
    "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=b/>\n</robot>\n",
    "`robot.urdf` is not well-formed XML: Unexpected token: b at line 4 column 14"
);

bad!(
    well_formed_xml_that_is_not_urdf,
    "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link/>\n</robot>\n",
    "`robot.urdf` is not valid URDF: missing field `name`"
);

bad!(
    missing_parent_and_child_links,
    robot(&format!("{}{}", joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "bb", "d"))),
    "cannot import `robot.urdf` (2 problems):\n- joint `j2`: its parent link `bb` is not in the file\n   hint: did you mean `b`?\n- joint `j2`: its child link `d` is not in the file\n   hint: the links are `a`, `b`, `c`"
);

bad!(
    a_link_with_two_parents_is_a_loop,
    robot(&format!("{}{}{}", joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "c"), joint("j3", "revolute", "a", "c"))),
    "cannot import `robot.urdf` (1 problem):\n- link `c` is the child of two joints, `j2` and `j3`: a kinematic loop\n   hint: eomgen imports tree-shaped robots (every link has one parent joint)"
);

bad!(a_second_root, robot(&joint("j1", "revolute", "a", "b")),
    "cannot import `robot.urdf` (1 problem):\n- a second root: the links `a`, `c` have no parent joint\n   hint: connect every link but one (the root, fixed to the world) to a parent by a joint"
);

bad!(
    a_cycle_without_root,
    robot(&format!("{}{}{}", joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "c"), joint("j3", "revolute", "c", "a"))),
    "cannot import `robot.urdf` (1 problem):\n- a kinematic loop: a -> b -> c -> a\n   hint: eomgen imports tree-shaped robots (every link has one parent joint, and one link is the root)"
);

bad!(
    a_spherical_joint_is_reported,
    robot(&format!("{}{}", joint("j1", "spherical", "a", "b"), joint("j2", "revolute", "b", "c"))),
    "cannot import `robot.urdf` (1 problem):\n- joint `j1` is a spherical joint, which eomgen does not import\n   hint: model it with coordinates of its own by hand, or make it `fixed`, `revolute`, `continuous`, `prismatic`, `planar` or `floating`"
);

#[test]
fn floating_base_and_a_floating_joint() {
    let text = robot(&format!("{}{}", joint("j1", "floating", "a", "b"), joint("j2", "revolute", "b", "c")));
    assert_eq!(
        error_with(&text, &urdf::Options { floating_base: true, ..Default::default() }),
        "cannot import `robot.urdf` (1 problem):\n- `--floating-base`: the robot already has a floating joint `j1`\n   hint: its six coordinates make the base free; import without `--floating-base`"
    );
}

#[test]
fn a_wrench_on_an_unknown_link() {
    let text = robot(&format!("{}{}", joint("j1", "revolute", "a", "b"), joint("j2", "revolute", "b", "c")));
    assert_eq!(
        error_with(&text, &urdf::Options { wrenches: vec!["cc".into()], ..Default::default() }),
        "cannot import `robot.urdf` (1 problem):\n- `--wrench cc`: the robot has no link `cc`\n   hint: did you mean `c`?"
    );
}

bad!(
    a_planar_joint_off_the_axes,
    robot(&format!("{}{}", joint("j1", "planar", "a", "b").replace("0 0 1", "0 0.6 0.8"), joint("j2", "revolute", "b", "c"))),
    "cannot import `robot.urdf` (1 problem):\n- joint `j1` is planar with the axis (0 0.6 0.8), which is not x, y or z\n   hint: eomgen imports planar joints whose axis (the plane's normal) is along x, y or z of the joint frame"
);

fn error_with(urdf_text: &str, options: &urdf::Options) -> String {
    match urdf::import_str_with(urdf_text, "robot.urdf", "robot.urdf", options) {
        Ok(i) => panic!("imported:\n{}", i.json),
        Err(e) => e.to_string(),
    }
}

/// A `floating` joint in the file (no `--floating-base`): the child link gets six
/// coordinates and no inputs, with a note that names the angle sequence and its
/// singularity.
#[test]
fn a_floating_joint_floats_with_a_note() {
    let text = robot(&format!("{}{}", joint("j1", "floating", "a", "b"), joint("j2", "revolute", "b", "c")));
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        i.notes,
        [
            "link `b` floats: six coordinates j1_x, j1_y, j1_z (the position of its origin, inertial components) and j1_yaw, j1_pitch, j1_roll (z-y-x angles as URDF's rpy, A = Rz(yaw) Ry(pitch) Rx(roll); singular at j1_pitch = ±pi/2), no input on them",
            "links without a body: `a`, `c` (no mass, or fixed to the world so that they carry no dynamics)",
        ]
    );
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    assert_eq!(m.coordinates, ["j1_x", "j1_y", "j1_z", "j1_yaw", "j1_pitch", "j1_roll", "j2"]);
    assert_eq!(m.inputs, ["tau_j2"]);
    // b is a unit cube of inertia at its origin: M's base block is diag(1, 1, 1) for the
    // translations, and at zero angles the identity for the angle rates.
    let d = eomgen::derive(m.clone(), &eomgen::Options::default()).unwrap();
    let env = Env::defaults(&m);
    let mut env = env;
    for (name, a) in &d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    for r in 0..6 {
        for c in 0..6 {
            let expected = if r == c { 1.0 } else { 0.0 };
            common::assert_close(env.num(&d.eom.mass_matrix[r][c]), expected, 1e-14, &format!("M[{r}][{c}]"));
        }
    }
}

/// A planar joint with axis z: x and y translations and the angle about z, no inputs.
#[test]
fn a_planar_joint_has_three_coordinates() {
    let text = robot(&format!("{}{}", joint("j1", "planar", "a", "b"), joint("j2", "revolute", "b", "c")));
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    assert_eq!(m.coordinates, ["j1_x", "j1_y", "j1_theta", "j2"]);
    assert_eq!(m.inputs, ["tau_j2"]);
    assert_eq!(
        i.notes[0],
        "link `b` moves in a plane: three coordinates j1_x, j1_y (translations along x and y of the joint frame) and j1_theta (the angle about z), no input on them"
    );
    let d = eomgen::derive(m.clone(), &eomgen::Options::default()).unwrap();
    let mut env = Env::defaults(&m);
    env.set("j1_theta", 0.7);
    for (name, a) in &d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    for r in 0..3 {
        for c in 0..3 {
            let expected = if r == c { 1.0 } else { 0.0 };
            common::assert_close(env.num(&d.eom.mass_matrix[r][c]), expected, 1e-14, &format!("M[{r}][{c}]"));
        }
    }
}

/// Joints and links whose names sanitise to the same identifier are renamed, with a note.
#[test]
fn colliding_sanitised_names_are_renamed() {
    let text = robot(&format!("{}{}", joint("j-1", "revolute", "a", "b"), joint("j.1", "revolute", "b", "c")));
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(i.notes[0], "the joints `j-1` and `j.1` are both `j_1` as identifiers; `j.1` is named `j_1_2`");
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    assert_eq!(m.coordinates, ["j_1", "j_1_2"]);
}

/// `limit`: lower and upper (multiples of π/2 exact), velocity and effort, in `limits`;
/// a continuous joint's lower and upper are not limits.
#[test]
fn limits_are_read() {
    let j1 = joint("j1", "revolute", "a", "b")
        .replace("</joint>", r#"<limit lower="-1.57079632679" upper="0.5" effort="12" velocity="3.5"/></joint>"#);
    let j2 = joint("j2", "continuous", "b", "c")
        .replace("</joint>", r#"<limit lower="-1" upper="1" effort="0" velocity="2"/></joint>"#);
    let i =
        urdf::import_str(&robot(&format!("{j1}{j2}")), "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&i.json).unwrap();
    assert_eq!(
        v["limits"],
        serde_json::json!({"j1": {"lower": "-pi/2", "upper": "0.5", "velocity": "3.5", "effort": "12"}, "j2": {"velocity": "2"}})
    );
    assert_eq!(v["frames_of_interest"], serde_json::json!({"c": {"frame": "c", "point": "c_origin"}}));
    assert_eq!(v["latex"]["j1"], "q_{1}");
    assert_eq!(v["latex"]["m_b"], "m_{\\mathrm{b}}");
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    assert_eq!(m.limits.len(), 2);
}

#[test]
fn a_non_unit_axis_is_normalised_with_a_warning() {
    let text = robot(&format!(
        "{}{}",
        joint("j1", "revolute", "a", "b").replace("0 0 1", "0 0 2"),
        joint("j2", "prismatic", "b", "c").replace("0 0 1", "3 0 4")
    ));
    let i = urdf::import_str(&text, "robot.urdf", "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
    assert!(
        i.notes
            .contains(&"warning: joint `j1`: the axis (0 0 2) is not a unit vector; normalised to (0 0 1)".to_string()),
        "{:?}",
        i.notes
    );
    assert!(
        i.notes.contains(
            &"warning: joint `j2`: the axis (3 0 4) is not a unit vector; normalised to (0.6 0 0.8)".to_string()
        ),
        "{:?}",
        i.notes
    );
    model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}"));
}
