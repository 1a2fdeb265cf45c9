//! Free bases (`floating` and `planar` joints, `--floating-base`), frames of interest,
//! wrenches, limits and names.

use std::collections::HashMap;

use serde_json::{json, Map, Value};

use super::writer::{placement, Place, Writer};

/// The six coordinates of a floating joint, as suffixes.
const FLOATING: [&str; 6] = ["x", "y", "z", "yaw", "pitch", "roll"];

/// Distinct identifiers for `names` (links or joints, in file order): a name whose
/// identifier an earlier one has gets `_2`, `_3`, ... and a note.
pub(super) fn distinct<'n>(names: impl Iterator<Item = &'n str>, what: &str, notes: &mut Vec<String>) -> Vec<String> {
    let mut seen: HashMap<String, String> = HashMap::new();
    let mut out = Vec::new();
    for n in names {
        let base = super::identifier(n);
        let mut id = base.clone();
        let mut k = 2;
        while seen.contains_key(&id) {
            id = format!("{base}_{k}");
            k += 1;
        }
        if id != base {
            notes.push(format!(
                "the {what} `{}` and `{n}` are both `{base}` as identifiers; `{n}` is named `{id}`",
                seen[&base]
            ));
        }
        seen.insert(id.clone(), n.to_string());
        out.push(id);
    }
    out
}

impl Writer<'_> {
    /// The joint's origin: its point (`xyz`, named after the joint) and the frame of its
    /// `rpy` (`<id>_joint`), each the parent's where zero.
    fn joint_origin(&mut self, xyz: [f64; 3], rpy: [f64; 3], id: &str, parent: &Place) -> Place {
        let mut origin = parent.origin.clone();
        if xyz.iter().any(|&x| x != 0.0) {
            let offset: Vec<String> =
                ["x", "y", "z"].iter().zip(xyz).map(|(c, v)| self.param(format!("{c}_{id}"), v)).collect();
            let name = self.unique(id.to_string());
            self.points.insert(name.clone(), placement(parent.origin.as_deref(), parent.frame.as_deref(), &offset));
            origin = Some(name);
        }
        let steps = self.rpy_steps(rpy, id);
        let frame = if steps.is_empty() {
            parent.frame.clone()
        } else {
            self.own_frame(&format!("{id}_joint"), parent.frame.as_deref(), steps)
        };
        Place { frame, origin, moves: parent.moves }
    }

    /// A floating joint `id` (or the free root): the child's origin translated by
    /// three coordinates in the joint frame's components, its frame turned by z-y-x
    /// angles.
    pub(super) fn floating(&mut self, xyz: [f64; 3], rpy: [f64; 3], id: &str, child: &str, parent: &Place) -> Place {
        let q: Vec<String> = FLOATING.iter().map(|s| format!("{id}_{s}")).collect();
        self.coordinates.extend(q.iter().cloned());
        self.unactuated.extend(q.iter().cloned());
        self.free_coordinates.insert(id.to_string(), q.clone());
        let joint = self.joint_origin(xyz, rpy, id, parent);
        let point = self.unique(format!("{child}_origin"));
        self.points.insert(point.clone(), placement(joint.origin.as_deref(), joint.frame.as_deref(), &q[..3]));
        let steps = vec![json!(["z", q[3]]), json!(["y", q[4]]), json!(["x", q[5]])];
        let frame = self.own_frame(child, joint.frame.as_deref(), steps);
        let components =
            if self.aligned(joint.frame.as_deref()) { "inertial components" } else { "the joint frame's components" };
        self.notes.push(format!(
            "link `{child}` floats: six coordinates {}, {}, {} (the position of its origin, {components}) and {}, {}, {} (z-y-x angles as URDF's rpy, A = Rz(yaw) Ry(pitch) Rx(roll); singular at {} = ±pi/2), no input on them",
            q[0], q[1], q[2], q[3], q[4], q[5], q[4]
        ));
        Place { frame, origin: Some(point), moves: true }
    }

    /// Whether a frame is the inertial frame turned by nothing (a chain of empty
    /// rotations).
    fn aligned(&self, frame: Option<&str>) -> bool {
        let Some(f) = frame.and_then(|f| self.frames.get(f)) else { return true };
        f["rotation"].as_array().is_some_and(Vec::is_empty) && self.aligned(f.get("parent").and_then(Value::as_str))
    }

    /// A planar joint: translations along the two axes perpendicular to its axis (which
    /// is x, y or z, either sign) and the angle about it.
    pub(super) fn planar(&mut self, j: usize, id: &str, child: &str, parent: &Place) -> Place {
        let jt = &self.robot.joints[j];
        let (xyz, rpy) = (jt.origin.xyz.0, jt.origin.rpy.0);
        let name = jt.name.clone();
        let axis = self.axis(j);
        let k = axis.and_then(|n| (0..3).find(|&i| (0..3).filter(|&o| o != i).all(|o| n[o].abs() < 1e-12)));
        let (Some(n), Some(k)) = (axis, k) else {
            if let Some(n) = axis {
                self.problems.push(format!(
                    "joint `{name}` is planar with the axis ({} {} {}), which is not x, y or z\n  hint: eomgen imports planar joints whose axis (the plane's normal) is along x, y or z of the joint frame",
                    n[0], n[1], n[2]
                ));
            }
            return parent.clone();
        };
        let letters = ["x", "y", "z"];
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        let q = vec![format!("{id}_{}", letters[a]), format!("{id}_{}", letters[b]), format!("{id}_theta")];
        self.coordinates.extend(q.iter().cloned());
        self.unactuated.extend(q.iter().cloned());
        self.free_coordinates.insert(id.to_string(), q.clone());
        let joint = self.joint_origin(xyz, rpy, id, parent);
        self.notes.push(format!(
            "link `{child}` moves in a plane: three coordinates {}, {} (translations along {} and {} of the joint frame) and {} (the angle about {}), no input on them",
            q[0], q[1], letters[a], letters[b], q[2], letters[k]
        ));
        let mut offset = vec!["0".to_string(); 3];
        offset[a] = q[0].clone();
        offset[b] = q[1].clone();
        let point = self.unique(format!("{child}_origin"));
        self.points.insert(point.clone(), placement(joint.origin.as_deref(), joint.frame.as_deref(), &offset));
        let angle = if n[k] > 0.0 { q[2].clone() } else { format!("-{}", q[2]) };
        let frame = self.own_frame(child, joint.frame.as_deref(), vec![json!([letters[k], angle])]);
        Place { frame, origin: Some(point), moves: true }
    }

    /// The `limit` of joint j: lower and upper of revolute and prismatic joints (when
    /// lower < upper), velocity and effort when positive.
    pub(super) fn limit(&mut self, j: usize) {
        let jt = &self.robot.joints[j];
        let l = &jt.limit;
        let angular = !matches!(jt.joint_type, urdf_rs::JointType::Prismatic);
        let positional = !matches!(jt.joint_type, urdf_rs::JointType::Continuous) && l.lower < l.upper;
        let mut entry = Map::new();
        let mut put = |w: &Writer, key: &str, v: f64| {
            let exact = if angular { w.right_angle(v) } else { None };
            entry.insert(key.into(), json!(exact.unwrap_or_else(|| format!("{v}"))));
        };
        if positional {
            put(self, "lower", l.lower);
            put(self, "upper", l.upper);
        }
        if l.velocity > 0.0 && l.velocity.is_finite() {
            put(self, "velocity", l.velocity);
        }
        if l.effort > 0.0 && l.effort.is_finite() {
            put(self, "effort", l.effort);
        }
        if !entry.is_empty() {
            self.limits.insert(self.joint_id[j].clone(), Value::Object(entry));
        }
    }

    /// A leaf link (no child joint) is a frame of interest named after it.
    pub(super) fn leaf_interest(&mut self, l: usize, place: &Place) {
        if self.tree.children[l].is_empty() {
            let id = self.link_id[l].clone();
            self.interest.insert(id, interest(place));
        }
    }

    /// `--wrench LINK`: the link's frame of interest with six inputs.
    pub(super) fn wrenches(&mut self, places: &HashMap<usize, Place>) {
        let names: Vec<&str> = self.robot.links.iter().map(|l| l.name.as_str()).collect();
        for w in self.options.wrenches.clone() {
            let Some(l) = (0..names.len()).find(|&i| names[i] == w || self.link_id[i] == w) else {
                self.problems.push(format!(
                    "`--wrench {w}`: the robot has no link `{w}`\n  hint: {}",
                    match crate::model::problem::nearest(&w, names.iter().copied()) {
                        Some(n) => format!("did you mean `{n}`?"),
                        None => format!("the links are {}", crate::model::read::list(&names)),
                    }
                ));
                continue;
            };
            let id = self.link_id[l].clone();
            let u: Vec<String> = ["fx", "fy", "fz", "mx", "my", "mz"].iter().map(|c| format!("{c}_{id}")).collect();
            let mut entry = interest(&places[&l]);
            entry.as_object_mut().expect("an object").insert("wrench".into(), json!(u));
            self.interest.insert(id, entry);
            self.wrench_inputs.extend(u);
        }
    }

    /// The `latex` table: q_i, τ_i, the wrench inputs and the parameters (see the module
    /// documentation).
    pub(super) fn latex_names(&self, inputs: &[String]) -> Map<String, Value> {
        let mut t = Map::new();
        for (i, q) in self.coordinates.iter().enumerate() {
            t.insert(q.clone(), json!(format!("q_{{{}}}", i + 1)));
            if inputs.contains(&format!("tau_{q}")) {
                t.insert(format!("tau_{q}"), json!(format!("\\tau_{{{}}}", i + 1)));
            }
        }
        for u in &self.wrench_inputs {
            let (c, link) = u.split_at(2);
            let head = if c.starts_with('f') { "f" } else { "M" };
            t.insert(u.clone(), json!(format!("{head}_{{{},{}}}", &c[1..], upright(&link[1..]))));
        }
        for name in self.parameters.keys() {
            if let Some(l) = parameter_latex(name) {
                t.insert(name.clone(), json!(l));
            }
        }
        t
    }
}

/// A frame of interest at a place.
fn interest(place: &Place) -> Value {
    json!({"frame": place.frame.clone().expect("every link has a frame"), "point": place.origin.clone().expect("every link has a point")})
}

/// `\mathrm{upper\_arm\_link}`.
fn upright(s: &str) -> String {
    format!("\\mathrm{{{}}}", s.replace('_', "\\_"))
}

/// The LaTeX of an imported parameter: its kind as a letter, the rest upright.
fn parameter_latex(name: &str) -> Option<String> {
    const KINDS: [(&str, &str); 19] = [
        ("com_x_", "s_{x,"),
        ("com_y_", "s_{y,"),
        ("com_z_", "s_{z,"),
        ("ixx_", "I_{xx,"),
        ("ixy_", "I_{xy,"),
        ("ixz_", "I_{xz,"),
        ("iyy_", "I_{yy,"),
        ("iyz_", "I_{yz,"),
        ("izz_", "I_{zz,"),
        ("m_", "m_{"),
        ("x_", "x_{"),
        ("y_", "y_{"),
        ("z_", "z_{"),
        ("roll_", "\\varphi_{"),
        ("pitch_", "\\vartheta_{"),
        ("yaw_", "\\psi_{"),
        ("damping_", "d_{"),
        ("friction_", "\\mu_{"),
        ("axis_", "\\mathrm{axis}_{"),
    ];
    let (prefix, head) = KINDS.iter().find(|(p, _)| name.starts_with(p))?;
    Some(format!("{head}{}}}", upright(&name[prefix.len()..])))
}
