//! The walk over the kinematic tree that writes the model: links, joints, bodies.

use std::collections::{HashMap, HashSet};

use serde_json::{json, Map, Value};

use super::Tree;

/// Where a link is: its frame (None: inertial) and its origin point (None: the origin).
#[derive(Clone, Default)]
pub(super) struct Place {
    pub(super) frame: Option<String>,
    pub(super) origin: Option<String>,
    pub(super) moves: bool,
}

pub(super) struct Writer<'a> {
    pub(super) robot: &'a urdf_rs::Robot,
    pub(super) tree: &'a Tree,
    pub(super) options: &'a super::Options,
    /// The sanitised, distinct identifier of each link and joint, by index.
    pub(super) link_id: Vec<String>,
    pub(super) joint_id: Vec<String>,
    pub(super) coordinates: Vec<String>,
    /// The coordinates without an input of their own (a free base).
    pub(super) unactuated: HashSet<String>,
    /// Coordinate of each movable, non-mimic joint (by joint index).
    pub(super) coordinate_of: HashMap<usize, String>,
    pub(super) parameters: Map<String, Value>,
    pub(super) frames: Map<String, Value>,
    pub(super) points: Map<String, Value>,
    pub(super) bodies: Vec<Value>,
    pub(super) dissipation: Vec<String>,
    pub(super) friction: Vec<(String, String)>,
    pub(super) limits: Map<String, Value>,
    pub(super) interest: Map<String, Value>,
    pub(super) wrench_inputs: Vec<String>,
    /// The description's entries for free bases.
    pub(super) described: Vec<String>,
    /// The coordinates of each floating or planar joint (by joint identifier).
    pub(super) free_coordinates: HashMap<String, Vec<String>>,
    pub(super) used: HashSet<String>,
    pub(super) notes: Vec<String>,
    pub(super) problems: Vec<String>,
    pub(super) pi: bool,
    sign: bool,
}

impl<'a> Writer<'a> {
    pub(super) fn new(robot: &'a urdf_rs::Robot, tree: &'a Tree, options: &'a super::Options) -> Writer<'a> {
        let mut notes = Vec::new();
        let link_id = super::free::distinct(robot.links.iter().map(|l| l.name.as_str()), "links", &mut notes);
        let joint_id = super::free::distinct(robot.joints.iter().map(|j| j.name.as_str()), "joints", &mut notes);
        Writer {
            robot,
            tree,
            options,
            link_id,
            joint_id,
            coordinates: Vec::new(),
            unactuated: HashSet::new(),
            coordinate_of: HashMap::new(),
            parameters: Map::new(),
            frames: Map::new(),
            points: Map::new(),
            bodies: Vec::new(),
            dissipation: Vec::new(),
            friction: Vec::new(),
            limits: Map::new(),
            interest: Map::new(),
            wrench_inputs: Vec::new(),
            described: Vec::new(),
            free_coordinates: HashMap::new(),
            used: Default::default(),
            notes,
            problems: Vec::new(),
            pi: options.exact_right_angles && !matches!(crate::parser::parse("pi"), Ok(crate::expr::Expr::Sym(_))),
            sign: crate::parser::parse("sign(x)").is_ok(),
        }
    }

    pub(super) fn ignored_elements(&mut self, text: &str) {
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
    pub(super) fn unique(&mut self, base: String) -> String {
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
    pub(super) fn param(&mut self, name: String, value: f64) -> String {
        if value == 0.0 {
            return "0".into();
        }
        self.parameters.insert(name.clone(), json!(value));
        name
    }

    /// A multiple of π/2 within 1e-9 written with `pi` (when the expression language has
    /// it and [`super::Options::exact_right_angles`] is on).
    pub(super) fn right_angle(&self, value: f64) -> Option<String> {
        let k = (value / std::f64::consts::FRAC_PI_2).round();
        if !(self.pi && (value - k * std::f64::consts::FRAC_PI_2).abs() < 1e-9) {
            return None;
        }
        let k = k as i64;
        Some(match k {
            0 => "0".into(),
            1 => "pi/2".into(),
            -1 => "-pi/2".into(),
            2 => "pi".into(),
            -2 => "-pi".into(),
            k if k % 2 == 0 => format!("{}*pi", k / 2),
            k => format!("{k}*pi/2"),
        })
    }

    /// A fixed rotation angle: `None` for zero, exact multiples of π/2, else a parameter.
    pub(super) fn fixed_angle(&mut self, name: String, value: f64) -> Option<String> {
        if value == 0.0 {
            return None;
        }
        Some(self.right_angle(value).unwrap_or_else(|| self.param(name, value)))
    }

    /// The rpy of an origin as successive rotations z(yaw), y(pitch), x(roll).
    pub(super) fn rpy_steps(&mut self, rpy: [f64; 3], what: &str) -> Vec<Value> {
        let mut steps = Vec::new();
        for (axis, i, label) in [("z", 2, "yaw"), ("y", 1, "pitch"), ("x", 0, "roll")] {
            if let Some(a) = self.fixed_angle(format!("{label}_{what}"), rpy[i]) {
                steps.push(json!([axis, a]));
            }
        }
        steps
    }

    pub(super) fn walk(&mut self) {
        for (j, jt) in self.robot.joints.iter().enumerate() {
            if is_movable(&jt.joint_type) && jt.mimic.is_none() {
                self.coordinate_of.insert(j, self.joint_id[j].clone());
            }
        }
        let ids = self.link_id.clone();
        self.used.extend(ids);
        let root = self.tree.root;
        let mut stack: Vec<(usize, Option<usize>, Place)> = vec![(root, None, Place::default())];
        let mut massless_or_fixed = Vec::new();
        let mut places = HashMap::new();
        // Depth first, children in file order: the coordinates in the order of the tree.
        while let Some((l, joint, parent)) = stack.pop() {
            let place = match joint {
                None => self.root_place(),
                Some(j) => self.joint(j, &parent),
            };
            self.link_body(l, &place, &mut massless_or_fixed);
            self.leaf_interest(l, &place);
            for &j in self.tree.children[l].iter().rev() {
                let child = self.tree.link[&self.robot.joints[j].child.link];
                stack.push((child, Some(j), place.clone()));
            }
            places.insert(l, place);
        }
        self.wrenches(&places);
        if !massless_or_fixed.is_empty() {
            self.notes.push(format!(
                "links without a body: {} (no mass, or fixed to the world so that they carry no dynamics)",
                massless_or_fixed.join(", ")
            ));
        }
    }

    /// The root link's place: fixed to the world, or with `--floating-base` free.
    fn root_place(&mut self) -> Place {
        let root = self.tree.root;
        let id = self.link_id[root].clone();
        let floating = self.robot.joints.iter().position(|j| matches!(j.joint_type, urdf_rs::JointType::Floating));
        if self.options.floating_base {
            if let Some(j) = floating {
                self.problems.push(format!(
                    "`--floating-base`: the robot already has a floating joint `{}`\n  hint: its six coordinates make the base free; import without `--floating-base`",
                    self.robot.joints[j].name
                ));
            }
            let place = self.floating([0.0; 3], [0.0; 3], &id, &id, &Place::default());
            let coordinates = self.coordinates.join(", ");
            self.described.push(format!("{coordinates} (root link `{}`, floating base)", self.robot.links[root].name));
            return place;
        }
        let frame = self.own_frame(&id, None, Vec::new());
        let origin = self.link_point(&id, &Place::default(), frame.as_deref());
        Place { frame, origin: Some(origin), moves: false }
    }

    /// The link's own frame named `id`: `steps` from `parent`.
    pub(super) fn own_frame(&mut self, id: &str, parent: Option<&str>, steps: Vec<Value>) -> Option<String> {
        let mut f = Map::new();
        if let Some(p) = parent {
            f.insert("parent".into(), json!(p));
        }
        f.insert("rotation".into(), Value::Array(steps));
        self.frames.insert(id.to_string(), Value::Object(f));
        Some(id.to_string())
    }

    /// The point `<id>_origin` at a place's origin.
    fn link_point(&mut self, id: &str, at: &Place, frame: Option<&str>) -> String {
        let name = self.unique(format!("{id}_origin"));
        let zero = ["0".to_string(), "0".to_string(), "0".to_string()];
        self.points.insert(name.clone(), placement(at.origin.as_deref(), frame, &zero));
        name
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
        let id = self.joint_id[j].clone();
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
        let id = self.joint_id[j].clone();
        let child_link = self.tree.link[&jt.child.link];
        let child = self.link_id[child_link].clone();
        match jt.joint_type {
            urdf_rs::JointType::Floating => {
                return self.floating(jt.origin.xyz.0, jt.origin.rpy.0, &id, &child, parent);
            }
            urdf_rs::JointType::Planar => return self.planar(j, &id, &child, parent),
            _ => {}
        }
        let movable = is_movable(&jt.joint_type);
        let variable = if movable { self.joint_variable(j) } else { None };
        if self.coordinate_of.contains_key(&j) {
            self.limit(j);
        }
        let prismatic = matches!(jt.joint_type, urdf_rs::JointType::Prismatic);
        // The joint's point: the child link's origin (before a prismatic displacement).
        let xyz = jt.origin.xyz.0;
        let mut origin = parent.origin.clone();
        let mut own_point = false;
        if xyz.iter().any(|&x| x != 0.0) {
            let offset: Vec<String> =
                ["x", "y", "z"].iter().zip(xyz).map(|(c, v)| self.param(format!("{c}_{id}"), v)).collect();
            let name = if prismatic { self.unique(id.clone()) } else { self.unique(format!("{child}_origin")) };
            own_point = !prismatic;
            self.points.insert(name.clone(), placement(parent.origin.as_deref(), parent.frame.as_deref(), &offset));
            origin = Some(name);
        }
        let mut steps = self.rpy_steps(jt.origin.rpy.0, &id);
        let axis = if movable { self.axis(j) } else { None };
        let revolute = matches!(jt.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous);
        if let (true, Some(n), Some(q)) = (revolute, axis, &variable) {
            steps.extend(self.axis_steps(n, q, &id));
        }
        let frame = self.own_frame(&child, parent.frame.as_deref(), steps);
        if let (false, Some(n), Some(q)) = (revolute, axis, &variable) {
            let offset: Vec<String> = n.iter().map(|&c| scaled(c, q)).collect();
            let name = self.unique(format!("{child}_origin"));
            self.points.insert(name.clone(), placement(origin.as_deref(), frame.as_deref(), &offset));
            origin = Some(name);
            own_point = true;
        }
        if !own_point {
            let at = Place { origin, ..Place::default() };
            origin = Some(self.link_point(&child, &at, frame.as_deref()));
        }
        if movable {
            self.dynamics(j, variable.as_deref());
        }
        Place { frame, origin, moves: parent.moves || (movable && variable.is_some()) }
    }

    /// The unit axis of a movable joint (normalised with a note; a zero axis is a problem).
    pub(super) fn axis(&mut self, j: usize) -> Option<[f64; 3]> {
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
        let id = self.joint_id[j].clone();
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
        let id = self.link_id[l].clone();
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

    pub(super) fn finish(mut self, source: &str) -> String {
        self.parameters.insert("g".into(), json!(9.81));
        let actuated: Vec<String> =
            self.coordinates.iter().filter(|q| !self.unactuated.contains(*q)).cloned().collect();
        let mut inputs: Vec<String> = actuated.iter().map(|q| format!("tau_{q}")).collect();
        let gf: Vec<String> = self
            .coordinates
            .iter()
            .map(|q| {
                let u = if self.unactuated.contains(q) { None } else { Some(format!("tau_{q}")) };
                let f = self.friction.iter().find(|(c, _)| c == q).map(|(_, f)| f.clone());
                match (u, f) {
                    (Some(u), Some(f)) => format!("{u} - {f}"),
                    (Some(u), None) => u,
                    (None, Some(f)) => format!("-{f}"),
                    (None, None) => "0".into(),
                }
            })
            .collect();
        let mut joints: Vec<String> = std::mem::take(&mut self.described);
        joints.extend(self.robot.joints.iter().zip(&self.joint_id).filter_map(|(jt, q)| {
            let own = match self.free_coordinates.get(q) {
                Some(cs) => cs.clone(),
                None if self.coordinates.contains(q) => vec![q.clone()],
                None => return None,
            };
            Some(format!("{} (`{}`, {})", own.join(", "), jt.name, kind(&jt.joint_type)))
        }));
        let free: Vec<&String> = self.coordinates.iter().filter(|q| self.unactuated.contains(*q)).collect();
        let free = if free.is_empty() {
            String::new()
        } else {
            let names: Vec<&str> = free.iter().map(|s| s.as_str()).collect();
            format!(" Free coordinates (no input): {}.", names.join(", "))
        };
        let description = format!(
            "Imported from the URDF file `{source}` (robot `{}`) by `eomgen import urdf`. Coordinates: {}.{free} Inputs tau_<q>: the joint torques (forces for prismatic joints). Gravity -g along z.",
            self.robot.name,
            joints.join(", ")
        );
        inputs.extend(self.wrench_inputs.iter().cloned());
        let latex = self.latex_names(&inputs);
        let name = super::identifier(if self.robot.name.is_empty() { "robot" } else { &self.robot.name });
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
        if !self.interest.is_empty() {
            m.insert("frames_of_interest".into(), Value::Object(self.interest));
        }
        if !self.limits.is_empty() {
            m.insert("limits".into(), Value::Object(self.limits));
        }
        m.insert("latex".into(), Value::Object(latex));
        let mut s = serde_json::to_string_pretty(&Value::Object(m)).expect("a JSON value serialises");
        s.push('\n');
        s
    }
}

pub(super) fn is_movable(t: &urdf_rs::JointType) -> bool {
    matches!(t, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic)
}

fn kind(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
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

pub(super) fn placement(from: Option<&str>, frame: Option<&str>, offset: &[String]) -> Value {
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
