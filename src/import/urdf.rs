//! URDF → eomgen/1 (`eomgen import urdf ROBOT.urdf -o robot.json`).
//!
//! The file is read by the `urdf-rs` crate; this module checks the tree and writes the
//! model. What each URDF element becomes:
//!
//! - each `revolute`, `continuous` or `prismatic` joint: one coordinate named after the
//!   joint (sanitised to an identifier; the original name is kept in the description),
//!   and an input torque or force `tau_<q>` added to Q;
//! - a joint origin `xyz`: a point named after the joint, placed from the parent link's
//!   origin in the parent link's frame (`{"from", "in", "offset"}`);
//! - a joint origin `rpy`: the fixed elementary rotations z(yaw), y(pitch), x(roll), as
//!   successive rotations of the child link's frame. URDF's R = Rz(yaw) Ry(pitch)
//!   Rx(roll) about fixed axes is the same matrix as yaw about z, then pitch about the
//!   new y, then roll about the newest x (notes 2.2.1: successive rotations about the
//!   rotated axes compose in the opposite order);
//! - a joint axis along ±x, ±y or ±z: one elementary rotation (angle ±q); a general unit
//!   axis n: fixed alignment rotations around it, z(φ) y(θ) z(q) y(−θ) z(−φ) with
//!   n = (sin θ cos φ, sin θ sin φ, cos θ);
//! - a prismatic joint: a point moved by q along the axis, in the child frame;
//! - a fixed joint: the child link keeps its own frame and body, rigidly on the parent's
//!   frame (no coordinate);
//! - `inertial`: the link's body with mass `m_<link>`, the centre of mass placed in the
//!   link frame and the inertia tensor in the frame of the inertial origin's rpy;
//! - gravity −g e_z with g = 9.81;
//! - joint `damping` d: Rayleigh dissipation d q̇²/2; `friction` μ: the Coulomb
//!   generalized force −μ sign(q̇) where the expression language has `sign`, otherwise
//!   reported and left out;
//! - a `mimic` joint: no coordinate of its own, its angle is multiplier·q_master +
//!   offset;
//! - visuals, collisions (with their meshes), transmissions and gazebo tags: ignored,
//!   with one note.
//!
//! Every number of the file becomes a named parameter (`m_upper_arm_link`,
//! `y_shoulder_lift_joint`, `ixx_forearm_link`), so that outputs stay symbolic; zeros
//! stay `0`, and fixed rotation angles that are multiples of π/2 to 1e-9 (URDF files
//! write 1.57079632679) are written exactly with `pi` when the expression language has
//! it (unless [`Options::exact_right_angles`] is off: `--angles-as-written`).

use std::collections::HashMap;
use std::fmt;

use serde_json::{json, Map, Value};

/// A converted robot: the model as JSON text and what the user should know.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The eomgen/1 model, pretty-printed JSON.
    pub json: String,
    /// Notes and warnings (ignored elements, normalised axes, mimic joints, ...).
    pub notes: Vec<String>,
}

/// Why a URDF file could not be imported.
#[derive(Debug)]
pub enum ImportError {
    /// The file could not be read.
    Read {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// Not well-formed XML.
    Xml {
        /// The file.
        file: String,
        /// The XML parser's reason, with its line and column.
        message: String,
    },
    /// Well-formed XML, but not a URDF `robot` that urdf-rs reads.
    Urdf {
        /// The file.
        file: String,
        /// urdf-rs's message.
        message: String,
    },
    /// A robot eomgen cannot import; every problem found.
    Invalid {
        /// The file.
        file: String,
        /// One line each, with a `hint:` line where useful.
        problems: Vec<String>,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Read { file, reason } => write!(f, "cannot read `{file}`: {reason}"),
            ImportError::Xml { file, message } => write!(f, "`{file}` is not well-formed XML: {message}"),
            ImportError::Urdf { file, message } => write!(f, "`{file}` is not valid URDF: {message}"),
            ImportError::Invalid { file, problems } => {
                let n = problems.len();
                write!(f, "cannot import `{file}` ({n} problem{}):", if n == 1 { "" } else { "s" })?;
                for p in problems {
                    write!(f, "\n- {}", p.replace('\n', "\n "))?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// How to convert.
#[derive(Clone, Debug)]
pub struct Options {
    /// Fixed rotation angles within 1e-9 of a multiple of π/2 (URDF files write
    /// 1.57079632679) become exact multiples of `pi`, so that the fixed rotations
    /// simplify. That moves such an angle by up to 1e-9 (by 4.9e-12 for 1.57079632679);
    /// `false` keeps every angle as written. Default `true`.
    pub exact_right_angles: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options { exact_right_angles: true }
    }
}

/// Reads a URDF file and converts it.
pub fn import_file(path: &std::path::Path) -> Result<Imported, ImportError> {
    import_file_with(path, &Options::default())
}

/// Reads a URDF file and converts it with `options`.
pub fn import_file_with(path: &std::path::Path, options: &Options) -> Result<Imported, ImportError> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| ImportError::Read { file: file.clone(), reason: e.to_string() })?;
    let stem = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or(file.clone());
    import_str_with(&text, &file, &stem, options)
}

/// Converts URDF text; `file` names it in messages, `source` in the description.
pub fn import_str(text: &str, file: &str, source: &str) -> Result<Imported, ImportError> {
    import_str_with(text, file, source, &Options::default())
}

/// [`import_str`] with `options`.
pub fn import_str_with(text: &str, file: &str, source: &str, options: &Options) -> Result<Imported, ImportError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| match xml_syntax_error(text) {
        Some(message) => ImportError::Xml { file: file.to_string(), message },
        None => {
            let message = e.to_string();
            // serde's `custom:` prefix of urdf-rs's messages says nothing to a user.
            let message = message.trim().trim_start_matches("custom: ").to_string();
            ImportError::Urdf { file: file.to_string(), message }
        }
    })?;
    let tree = Tree::check(&robot).map_err(|problems| ImportError::Invalid { file: file.to_string(), problems })?;
    let mut w = Writer::new(&robot, &tree, options);
    w.ignored_elements(text);
    w.walk();
    if !w.problems.is_empty() {
        return Err(ImportError::Invalid { file: file.to_string(), problems: w.problems });
    }
    let notes = std::mem::take(&mut w.notes);
    Ok(Imported { json: w.finish(source), notes })
}

/// Where the text is not well-formed XML: the reason with its line and column, from a
/// pre-parse with xml-rs (the XML parser under urdf-rs, whose own messages carry no
/// position). `None` for well-formed XML.
fn xml_syntax_error(text: &str) -> Option<String> {
    use xml::common::Position;
    for event in xml::reader::EventReader::new(text.as_bytes()) {
        if let Err(e) = event {
            let p = e.position();
            let full = e.to_string();
            let reason = full.strip_prefix(&format!("{p} ")).unwrap_or(&full);
            return Some(format!("{reason} at line {} column {}", p.row + 1, p.column + 1));
        }
    }
    None
}

/// Sanitises a URDF name to an identifier that no eomgen rule forbids.
pub fn identifier(name: &str) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "j_");
    }
    if s.ends_with("_dot")
        || s.ends_with("_ddot")
        || crate::parser::FUNCTIONS.contains(&s.as_str())
        || s == "t"
        || s == "pi"
    {
        s.push('_');
    }
    s
}

/// The kinematic tree: the root link and each link's parent joint.
struct Tree {
    root: usize,
    /// Joint indices by parent link index, in file order.
    children: Vec<Vec<usize>>,
    /// Link index by name.
    link: HashMap<String, usize>,
}

impl Tree {
    fn check(r: &urdf_rs::Robot) -> Result<Tree, Vec<String>> {
        let mut problems = Vec::new();
        let mut link = HashMap::new();
        for (i, l) in r.links.iter().enumerate() {
            if link.insert(l.name.clone(), i).is_some() {
                problems.push(format!("two links are named `{}`\n  hint: link names are unique", l.name));
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; r.links.len()];
        let mut children = vec![Vec::new(); r.links.len()];
        let names: Vec<&str> = r.links.iter().map(|l| l.name.as_str()).collect();
        for (j, jt) in r.joints.iter().enumerate() {
            if joint_names.insert(jt.name.clone(), j).is_some() {
                problems.push(format!("two joints are named `{}`\n  hint: joint names are unique", jt.name));
            }
            let (p, c) = (link.get(&jt.parent.link), link.get(&jt.child.link));
            for (role, name, found) in [("parent", &jt.parent.link, p), ("child", &jt.child.link, c)] {
                if found.is_none() {
                    problems.push(format!(
                        "joint `{}`: its {role} link `{name}` is not in the file\n  hint: {}",
                        jt.name,
                        match crate::model::problem::nearest(name, names.iter().copied()) {
                            Some(n) => format!("did you mean `{n}`?"),
                            None => format!("the links are {}", quoted(&names)),
                        }
                    ));
                }
            }
            if let Some(kind) = unsupported(&jt.joint_type) {
                problems.push(format!(
                    "joint `{}` is a {kind} joint, which eomgen does not import\n  hint: {}",
                    jt.name,
                    "model it with coordinates of its own by hand, or make it `fixed`, `revolute`, `continuous` or `prismatic`"
                ));
            }
            if let (Some(&p), Some(&c)) = (p, c) {
                match parent_joint[c] {
                    Some(other) => problems.push(format!(
                        "link `{}` is the child of two joints, `{}` and `{}`: a kinematic loop\n  hint: eomgen imports tree-shaped robots (every link has one parent joint)",
                        jt.child.link, r.joints[other].name, jt.name
                    )),
                    None => parent_joint[c] = Some(j),
                }
                children[p].push(j);
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let roots: Vec<usize> = (0..r.links.len()).filter(|&i| parent_joint[i].is_none()).collect();
        if roots.len() > 1 {
            let names: Vec<&str> = roots.iter().map(|&i| r.links[i].name.as_str()).collect();
            problems.push(format!(
                "a second root: the links {} have no parent joint\n  hint: connect every link but one (the root, fixed to the world) to a parent by a joint",
                quoted(&names)
            ));
        }
        // Links not reached from a root hang on a cycle of parent joints.
        let mut reached = vec![false; r.links.len()];
        let mut stack = roots.clone();
        while let Some(l) = stack.pop() {
            reached[l] = true;
            stack.extend(children[l].iter().filter_map(|&j| link.get(&r.joints[j].child.link).copied()));
        }
        if let Some(start) = (0..r.links.len()).find(|&i| !reached[i]) {
            let mut cycle = vec![start];
            let mut cur = start;
            while let Some(j) = parent_joint[cur] {
                cur = link[&r.joints[j].parent.link];
                if let Some(k) = cycle.iter().position(|&c| c == cur) {
                    cycle.drain(..k);
                    cycle.push(cur);
                    break;
                }
                cycle.push(cur);
            }
            let names: Vec<&str> = cycle.iter().rev().map(|&i| r.links[i].name.as_str()).collect();
            problems.push(format!(
                "a kinematic loop: {}\n  hint: eomgen imports tree-shaped robots (every link has one parent joint, and one link is the root)",
                names.join(" -> ")
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        Ok(Tree { root: roots[0], children, link })
    }
}

fn unsupported(t: &urdf_rs::JointType) -> Option<&'static str> {
    match t {
        urdf_rs::JointType::Floating => Some("floating"),
        urdf_rs::JointType::Planar => Some("planar"),
        urdf_rs::JointType::Spherical => Some("spherical"),
        _ => None,
    }
}

fn quoted(names: &[&str]) -> String {
    crate::model::read::list(names)
}

/// Where a link is: its frame (None: inertial) and its origin point (None: the origin).
#[derive(Clone, Default)]
struct Place {
    frame: Option<String>,
    origin: Option<String>,
    moves: bool,
}

struct Writer<'a> {
    robot: &'a urdf_rs::Robot,
    tree: &'a Tree,
    coordinates: Vec<String>,
    /// Coordinate of each movable, non-mimic joint (by joint index).
    coordinate_of: HashMap<usize, String>,
    parameters: Map<String, Value>,
    frames: Map<String, Value>,
    points: Map<String, Value>,
    bodies: Vec<Value>,
    dissipation: Vec<String>,
    friction: Vec<(String, String)>,
    used: std::collections::HashSet<String>,
    notes: Vec<String>,
    problems: Vec<String>,
    pi: bool,
    sign: bool,
}

impl<'a> Writer<'a> {
    fn new(robot: &'a urdf_rs::Robot, tree: &'a Tree, options: &Options) -> Writer<'a> {
        Writer {
            robot,
            tree,
            coordinates: Vec::new(),
            coordinate_of: HashMap::new(),
            parameters: Map::new(),
            frames: Map::new(),
            points: Map::new(),
            bodies: Vec::new(),
            dissipation: Vec::new(),
            friction: Vec::new(),
            used: Default::default(),
            notes: Vec::new(),
            problems: Vec::new(),
            pi: options.exact_right_angles && !matches!(crate::parser::parse("pi"), Ok(crate::expr::Expr::Sym(_))),
            sign: crate::parser::parse("sign(x)").is_ok(),
        }
    }

    fn ignored_elements(&mut self, text: &str) {
        let count = |tag: &str| text.matches(&format!("<{tag}")).filter(|_| true).count();
        let found: Vec<String> = ["visual", "collision", "transmission", "gazebo"]
            .iter()
            .map(|t| (t, count(t)))
            .filter(|(_, n)| *n > 0)
            .map(|(t, n)| format!("{n} {t}"))
            .collect();
        if !found.is_empty() {
            self.notes.push(format!(
                "ignored (they carry no dynamics): {} element{} (meshes and geometry with them)",
                found.join(", "),
                if found.len() == 1 && found[0].starts_with("1 ") { "" } else { "s" }
            ));
        }
    }

    /// A unique name in the namespace of points and bodies.
    fn unique(&mut self, base: String) -> String {
        let mut name = base.clone();
        let mut k = 2;
        while self.used.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(name.clone());
        name
    }

    /// A parameter for a non-zero number, or `0`.
    fn param(&mut self, name: String, value: f64) -> String {
        if value == 0.0 {
            return "0".into();
        }
        self.parameters.insert(name.clone(), json!(value));
        name
    }

    /// A fixed rotation angle: `None` for zero, exact multiples of π/2, else a parameter.
    fn fixed_angle(&mut self, name: String, value: f64) -> Option<String> {
        if value == 0.0 {
            return None;
        }
        let k = (value / std::f64::consts::FRAC_PI_2).round();
        if self.pi && (value - k * std::f64::consts::FRAC_PI_2).abs() < 1e-9 {
            let k = k as i64;
            return Some(match k {
                1 => "pi/2".into(),
                -1 => "-pi/2".into(),
                2 => "pi".into(),
                -2 => "-pi".into(),
                k if k % 2 == 0 => format!("{}*pi", k / 2),
                k => format!("{k}*pi/2"),
            });
        }
        Some(self.param(name, value))
    }

    /// The rpy of an origin as successive rotations z(yaw), y(pitch), x(roll).
    fn rpy_steps(&mut self, rpy: [f64; 3], what: &str) -> Vec<Value> {
        let mut steps = Vec::new();
        for (axis, i, label) in [("z", 2, "yaw"), ("y", 1, "pitch"), ("x", 0, "roll")] {
            if let Some(a) = self.fixed_angle(format!("{label}_{what}"), rpy[i]) {
                steps.push(json!([axis, a]));
            }
        }
        steps
    }

    fn walk(&mut self) {
        for (j, jt) in self.robot.joints.iter().enumerate() {
            if is_movable(&jt.joint_type) && jt.mimic.is_none() {
                let q = identifier(&jt.name);
                self.coordinate_of.insert(j, q);
            }
        }
        for l in &self.robot.links {
            self.used.insert(identifier(&l.name));
        }
        let mut stack: Vec<(usize, Place)> = vec![(self.tree.root, Place::default())];
        let mut massless_or_fixed = Vec::new();
        while let Some((l, place)) = stack.pop() {
            self.link_body(l, &place, &mut massless_or_fixed);
            let kids: Vec<usize> = self.tree.children[l].clone();
            for &j in kids.iter().rev() {
                let child = self.tree.link[&self.robot.joints[j].child.link];
                let p = self.joint(j, &place);
                stack.push((child, p));
            }
        }
        if !massless_or_fixed.is_empty() {
            self.notes.push(format!(
                "links without a body: {} (no mass, or fixed to the world so that they carry no dynamics)",
                massless_or_fixed.join(", ")
            ));
        }
    }

    /// The angle (or displacement) of a movable joint: its coordinate, or for a mimic
    /// joint multiplier·q_master + offset.
    fn joint_variable(&mut self, j: usize) -> Option<String> {
        let jt = &self.robot.joints[j];
        if let Some(q) = self.coordinate_of.get(&j) {
            self.coordinates.push(q.clone());
            return Some(q.clone());
        }
        let m = jt.mimic.as_ref()?;
        let master = self.robot.joints.iter().position(|o| o.name == m.joint);
        let Some(q) = master.and_then(|i| self.coordinate_of.get(&i)).cloned() else {
            self.problems.push(format!(
                "joint `{}` mimics `{}`, which is not a revolute, continuous or prismatic joint of its own\n  hint: a mimic joint follows a joint with a coordinate",
                jt.name, m.joint
            ));
            return None;
        };
        let id = identifier(&jt.name);
        let mult = m.multiplier.unwrap_or(1.0);
        let mut e =
            if mult == 1.0 { q.clone() } else { format!("{}*{q}", self.param(format!("mimic_multiplier_{id}"), mult)) };
        if let Some(o) = m.offset.filter(|o| *o != 0.0) {
            e = format!("{e} + {}", self.param(format!("mimic_offset_{id}"), o));
        }
        self.notes.push(format!(
            "joint `{}` mimics `{}`: it has no coordinate of its own, its {} is {e}",
            jt.name,
            m.joint,
            if matches!(jt.joint_type, urdf_rs::JointType::Prismatic) { "displacement" } else { "angle" }
        ));
        Some(format!("({e})"))
    }

    /// The child link's place after joint j.
    fn joint(&mut self, j: usize, parent: &Place) -> Place {
        let jt = &self.robot.joints[j];
        let id = identifier(&jt.name);
        let child = identifier(&jt.child.link);
        let movable = is_movable(&jt.joint_type);
        let variable = if movable { self.joint_variable(j) } else { None };
        // The joint's point: the child link's origin (before a prismatic displacement).
        let xyz = jt.origin.xyz.0;
        let mut origin = parent.origin.clone();
        if xyz.iter().any(|&x| x != 0.0) {
            let offset: Vec<String> =
                ["x", "y", "z"].iter().zip(xyz).map(|(c, v)| self.param(format!("{c}_{id}"), v)).collect();
            let name = self.unique(id.clone());
            self.points.insert(name.clone(), placement(parent.origin.as_deref(), parent.frame.as_deref(), &offset));
            origin = Some(name);
        }
        let mut steps = self.rpy_steps(jt.origin.rpy.0, &id);
        let axis = if movable { self.axis(j) } else { None };
        let revolute = matches!(jt.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous);
        if let (true, Some(n), Some(q)) = (revolute, axis, &variable) {
            steps.extend(self.axis_steps(n, q, &id));
        }
        let frame = if steps.is_empty() {
            parent.frame.clone()
        } else {
            let mut f = Map::new();
            if let Some(p) = &parent.frame {
                f.insert("parent".into(), json!(p));
            }
            f.insert("rotation".into(), Value::Array(steps));
            self.frames.insert(child.clone(), Value::Object(f));
            Some(child.clone())
        };
        if let (false, Some(n), Some(q)) = (revolute, axis, &variable) {
            let offset: Vec<String> = n.iter().map(|&c| scaled(c, q)).collect();
            let name = self.unique(format!("{id}_slider"));
            self.points.insert(name.clone(), placement(origin.as_deref(), frame.as_deref(), &offset));
            origin = Some(name);
        }
        if movable {
            self.dynamics(j, variable.as_deref());
        }
        Place { frame, origin, moves: parent.moves || (movable && variable.is_some()) }
    }

    /// The unit axis of a movable joint (normalised with a note; a zero axis is a problem).
    fn axis(&mut self, j: usize) -> Option<[f64; 3]> {
        let jt = &self.robot.joints[j];
        let a = jt.axis.xyz.0;
        let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            self.problems.push(format!(
                "joint `{}`: the axis ({} {} {}) has no direction\n  hint: give a non-zero axis, e.g. <axis xyz=\"0 0 1\"/>",
                jt.name, a[0], a[1], a[2]
            ));
            return None;
        }
        let n = a.map(|x| x / norm);
        if (norm - 1.0).abs() > 1e-9 {
            self.notes.push(format!(
                "warning: joint `{}`: the axis ({} {} {}) is not a unit vector; normalised to ({} {} {})",
                jt.name, a[0], a[1], a[2], n[0], n[1], n[2]
            ));
        }
        Some(n)
    }

    /// Rotation steps about a unit axis by angle q.
    fn axis_steps(&mut self, n: [f64; 3], q: &str, id: &str) -> Vec<Value> {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            let others_zero = (0..3).filter(|&k| k != i).all(|k| n[k].abs() < 1e-12);
            if others_zero {
                return vec![json!([axis, if n[i] > 0.0 { q.to_string() } else { format!("-{q}") }])];
            }
        }
        let theta = n[2].clamp(-1.0, 1.0).acos();
        let phi = n[1].atan2(n[0]);
        let (th, ph) = (self.param(format!("axis_theta_{id}"), theta), self.param(format!("axis_phi_{id}"), phi));
        let mut steps = Vec::new();
        let neg = |s: &str| if s == "0" { "0".to_string() } else { format!("-{s}") };
        if ph != "0" {
            steps.push(json!(["z", ph]));
        }
        if th != "0" {
            steps.push(json!(["y", th]));
        }
        steps.push(json!(["z", q]));
        if th != "0" {
            steps.push(json!(["y", neg(&th)]));
        }
        if ph != "0" {
            steps.push(json!(["z", neg(&ph)]));
        }
        steps
    }

    fn dynamics(&mut self, j: usize, variable: Option<&str>) {
        let jt = &self.robot.joints[j];
        let Some(d) = &jt.dynamics else { return };
        let Some(q) = self.coordinate_of.get(&j).cloned() else {
            if d.damping != 0.0 || d.friction != 0.0 {
                self.notes.push(format!("joint `{}`: damping and friction of a mimic joint are left out", jt.name));
            }
            let _ = variable;
            return;
        };
        let id = identifier(&jt.name);
        if d.damping != 0.0 {
            let c = self.param(format!("damping_{id}"), d.damping);
            self.dissipation.push(format!("1/2*{c}*{q}_dot^2"));
        }
        if d.friction != 0.0 {
            if self.sign {
                let mu = self.param(format!("friction_{id}"), d.friction);
                let f = format!("{mu}*sign({q}_dot)");
                self.friction.push((q, f));
            } else {
                self.notes.push(format!(
                    "joint `{}`: Coulomb friction {} left out (the expression language has no `sign` function)",
                    jt.name, d.friction
                ));
            }
        }
    }

    fn link_body(&mut self, l: usize, place: &Place, skipped: &mut Vec<String>) {
        let link = &self.robot.links[l];
        let id = identifier(&link.name);
        let inertial = &link.inertial;
        if inertial.mass.value == 0.0 || !place.moves {
            skipped.push(format!("`{}`", link.name));
            return;
        }
        let m = self.param(format!("m_{id}"), inertial.mass.value);
        let com: Vec<String> = ["x", "y", "z"]
            .iter()
            .zip(inertial.origin.xyz.0)
            .map(|(c, v)| self.param(format!("com_{c}_{id}"), v))
            .collect();
        let i = &inertial.inertia;
        let tensor = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        let mut body = Map::new();
        body.insert("name".into(), json!(id));
        body.insert("mass".into(), json!(m));
        body.insert("position".into(), placement(place.origin.as_deref(), place.frame.as_deref(), &com));
        if tensor.iter().any(|&x| x != 0.0) {
            let names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
            let e: Vec<String> = names.iter().zip(tensor).map(|(n, v)| self.param(format!("{n}_{id}"), v)).collect();
            let steps = self.rpy_steps(inertial.origin.rpy.0, &format!("inertial_{id}"));
            let frame = if steps.is_empty() && place.frame.is_some() {
                place.frame.clone().expect("checked")
            } else {
                let name = format!("{id}_inertial");
                let mut f = Map::new();
                if let Some(p) = &place.frame {
                    f.insert("parent".into(), json!(p));
                }
                f.insert("rotation".into(), Value::Array(steps));
                self.frames.insert(name.clone(), Value::Object(f));
                name
            };
            body.insert("frame".into(), json!(frame));
            body.insert("inertia".into(), json!([[e[0], e[1], e[2]], [e[1], e[3], e[4]], [e[2], e[4], e[5]]]));
        }
        self.bodies.push(Value::Object(body));
    }

    fn finish(mut self, source: &str) -> String {
        self.parameters.insert("g".into(), json!(9.81));
        let inputs: Vec<String> = self.coordinates.iter().map(|q| format!("tau_{q}")).collect();
        let gf: Vec<String> = self
            .coordinates
            .iter()
            .zip(&inputs)
            .map(|(q, u)| match self.friction.iter().find(|(c, _)| c == q) {
                Some((_, f)) => format!("{u} - {f}"),
                None => u.clone(),
            })
            .collect();
        let joints: Vec<String> = self
            .robot
            .joints
            .iter()
            .filter_map(|jt| {
                let q = identifier(&jt.name);
                self.coordinates.contains(&q).then(|| format!("{q} (`{}`, {})", jt.name, kind(&jt.joint_type)))
            })
            .collect();
        let description = format!(
            "Imported from the URDF file `{source}` (robot `{}`) by `eomgen import urdf`. Coordinates: {}. Inputs tau_<q>: the joint torques (forces for prismatic joints). Gravity -g along z.",
            self.robot.name,
            joints.join(", ")
        );
        let name = identifier(if self.robot.name.is_empty() { "robot" } else { &self.robot.name });
        let mut m = Map::new();
        m.insert("format".into(), json!("eomgen/1"));
        m.insert("name".into(), json!(name));
        m.insert("description".into(), json!(description));
        m.insert("coordinates".into(), json!(self.coordinates));
        m.insert("parameters".into(), Value::Object(self.parameters));
        m.insert("inputs".into(), json!(inputs));
        if !self.frames.is_empty() {
            m.insert("frames".into(), Value::Object(self.frames));
        }
        if !self.points.is_empty() {
            m.insert("points".into(), Value::Object(self.points));
        }
        m.insert("bodies".into(), Value::Array(self.bodies));
        m.insert("gravity".into(), json!(["0", "0", "-g"]));
        if !self.dissipation.is_empty() {
            m.insert("dissipation".into(), json!(self.dissipation));
        }
        m.insert("generalized_forces".into(), json!(gf));
        let mut s = serde_json::to_string_pretty(&Value::Object(m)).expect("a JSON value serialises");
        s.push('\n');
        s
    }
}

fn is_movable(t: &urdf_rs::JointType) -> bool {
    matches!(t, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic)
}

fn kind(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        _ => "fixed",
    }
}

/// c·q as an expression.
fn scaled(c: f64, q: &str) -> String {
    if c.abs() < 1e-12 {
        "0".into()
    } else if c == 1.0 {
        q.to_string()
    } else if c == -1.0 {
        format!("-{q}")
    } else {
        format!("{c}*{q}")
    }
}

fn placement(from: Option<&str>, frame: Option<&str>, offset: &[String]) -> Value {
    let mut p = Map::new();
    if let Some(f) = from {
        p.insert("from".into(), json!(f));
    }
    if let Some(k) = frame {
        p.insert("in".into(), json!(k));
    }
    p.insert("offset".into(), json!(offset));
    Value::Object(p)
}
