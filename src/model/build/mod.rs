//! From the JSON tree to a validated [`Model`]: every field of MODEL_FORMAT.md, every
//! problem collected with its path.

mod bodies;
mod constraints;
mod contacts;
mod frames;
mod interest;
mod positions;
mod sections;

use positions::{Lookup, RawPlacement};

use super::inertia;
use super::json::Json;
use super::problem::{nearest, Problem};
use super::read::{field_path, index_path, is_identifier, list, Fields, Reader};
use super::symbols::{Kind, Scope, SymbolTable};
use super::*;

const FIELDS: [&str; 23] = [
    "format",
    "name",
    "description",
    "time",
    "coordinates",
    "parameters",
    "inputs",
    "definitions",
    "frames",
    "points",
    "bodies",
    "gravity",
    "potential",
    "dissipation",
    "forces",
    "moments",
    "generalized_forces",
    "linearize",
    "outputs",
    "latex",
    "constraints",
    "frames_of_interest",
    "limits",
];

struct Builder {
    r: Reader,
    table: SymbolTable,
    time: String,
    /// The names of `constraints.rolling[i].contact`, as written (for the error of a
    /// position placed from one).
    contact_names: Vec<String>,
}

/// Validates a parsed model; all problems or the model.
pub fn build(j: &Json) -> Result<Model, Vec<Problem>> {
    let mut b =
        Builder { r: Reader::default(), table: SymbolTable::default(), time: "t".into(), contact_names: Vec::new() };
    let model = b.root(j);
    match model {
        Some(m) if b.r.problems.is_empty() => Ok(m),
        _ => Err(b.r.problems),
    }
}

impl Builder {
    pub(super) fn root(&mut self, j: &Json) -> Option<Model> {
        let f = self.r.object(j, "", &FIELDS, &["name", "coordinates", "bodies"])?;
        self.format(&f);
        let name = self.model_name(&f);
        let description = f.get("description").and_then(|d| self.r.string(d, "description")).unwrap_or("").to_string();
        self.declare_time(&f);
        let coordinates = self.coordinates(&f);
        let (parameters, parameter_defaults) = self.parameters(&f);
        let inputs = self.names(&f, "inputs", Kind::Input);
        self.definitions(&f);
        self.contact_names = contacts::names(&f);
        let frames = self.frames(&f);
        let frame_names: Vec<&str> = frames.iter().map(|fr| fr.name.as_str()).collect();
        let raw_points = self.points(&f, &frame_names);
        let (mut bodies, raw_bodies) = self.bodies(&f, &frame_names);
        let mut point_names: Vec<String> = raw_points.iter().map(|(n, _)| n.clone()).collect();
        let (mut points, mut placement_order) = self.resolve_positions(raw_points, &mut bodies, raw_bodies);
        let first_contact = points.len();
        let contacts = self.contact_points(&f, &bodies, &mut points, &mut placement_order);
        point_names.extend(points[first_contact..].iter().map(|p| p.name.clone()));
        self.check_inertia_frames(&frames, &bodies, &coordinates);
        let body_names: Vec<String> = bodies.iter().map(|b| b.name.clone()).collect();
        let lookup = Lookup { points: &point_names, bodies: &body_names };
        let gravity = f.get("gravity").and_then(|g| self.vec3(g, "gravity", Scope::Constant));
        let potential = self.expr_list(&f, "potential", Scope::Geometry);
        let dissipation = self.expr_list(&f, "dissipation", Scope::Dissipation);
        let forces = self.forces(&f, &bodies, &lookup, &frame_names);
        let moments = self.moments(&f, &bodies);
        let generalized_forces = self.generalized_forces(&f, coordinates.len());
        let linearize = self.linearize(&f, &coordinates, &inputs);
        let outputs = self.outputs(&f);
        let latex = self.latex(&f);
        let constraints = self.constraints(&f, &coordinates, &lookup, &frame_names, &bodies);
        let frames_of_interest = self.frames_of_interest(&f, &frame_names, &lookup);
        let limits = self.limits(&f, &coordinates);
        let mut m = Model {
            name: name?,
            description,
            time: self.time.clone(),
            coordinates,
            parameters,
            parameter_defaults,
            inputs,
            frames,
            points,
            bodies,
            placement_order,
            gravity,
            potential,
            dissipation,
            forces,
            moments,
            generalized_forces,
            linearize,
            outputs,
            latex,
            constraints,
            frames_of_interest,
            limits,
        };
        self.place_contacts(&mut m, &contacts);
        Some(m)
    }

    pub(super) fn ex(&mut self, j: &Json, path: &str, scope: Scope) -> Option<Expr> {
        let e = self.r.expr(j, path)?;
        match self.table.check(&e, path, scope) {
            Ok(e) => Some(e),
            Err(ps) => {
                self.r.problems.extend(ps);
                None
            }
        }
    }

    pub(super) fn vec3(&mut self, j: &Json, path: &str, scope: Scope) -> Option<Vec3> {
        let items = self.r.array(j, path, Some(3))?;
        let v: Vec<Expr> =
            items.iter().enumerate().filter_map(|(i, x)| self.ex(x, &index_path(path, i), scope)).collect();
        v.try_into().ok()
    }

    pub(super) fn format(&mut self, f: &Fields) {
        if let Some(v) = f.get("format").and_then(|v| self.r.string(v, "format")) {
            if v != "eomgen/1" {
                self.r.push(
                    Problem::new("format", format!("unsupported format `{v}`")).hint("this eomgen reads `eomgen/1`"),
                );
            }
        }
    }

    pub(super) fn model_name(&mut self, f: &Fields) -> Option<String> {
        let n = self.r.string(f.get("name")?, "name")?;
        if !is_identifier(n) {
            self.r.push(
                Problem::new("name", format!("`{n}` is not an identifier"))
                    .hint("use letters, digits and `_`, not starting with a digit, e.g. `double_pendulum`"),
            );
        }
        Some(n.to_string())
    }

    pub(super) fn declare_time(&mut self, f: &Fields) {
        if let Some(t) = f.get("time").and_then(|t| self.r.string(t, "time")) {
            self.time = t.to_string();
        }
        let time = self.time.clone();
        if let Err(p) = self.table.declare(&time, Kind::Time, "time", &time) {
            self.r.push(p);
        }
    }

    pub(super) fn declare(&mut self, name: &str, kind: Kind, path: &str) {
        let time = self.time.clone();
        if let Err(p) = self.table.declare(name, kind, path, &time) {
            self.r.push(p);
        }
    }

    pub(super) fn names(&mut self, f: &Fields, field: &str, kind: Kind) -> Vec<String> {
        let Some(items) = f.get(field).and_then(|j| self.r.array(j, field, None)) else { return vec![] };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path(field, i);
            if let Some(n) = self.r.string(item, &path) {
                self.declare(n, kind, &path);
                out.push(n.to_string());
            }
        }
        out
    }

    pub(super) fn coordinates(&mut self, f: &Fields) -> Vec<String> {
        let qs = self.names(f, "coordinates", Kind::Coordinate);
        if matches!(f.get("coordinates"), Some(Json::Array(a)) if a.is_empty()) {
            self.r.push(Problem::new("coordinates", "a model needs at least one coordinate"));
        }
        qs
    }

    /// `parameters`: each default a number, or an expression of `pi` and the parameters
    /// before it (evaluated here, in order).
    pub(super) fn parameters(&mut self, f: &Fields) -> (Vec<(String, f64)>, Vec<parameters::Value>) {
        let Some(members) = f.get("parameters").and_then(|j| self.r.table(j, "parameters")) else {
            return (vec![], vec![]);
        };
        let (mut values, mut defaults) = (Vec::new(), Vec::new());
        for (name, v) in members {
            let path = field_path("parameters", name);
            self.declare(name, Kind::Parameter, &path);
            let default = match v {
                Json::Number(x) => Some(parameters::Value::Number(*x)),
                Json::String(_) => self.r.expr(v, &path).map(parameters::Value::Expr),
                _ => {
                    let what = v.type_name();
                    self.r.push(
                        Problem::new(&path, format!("expected a number or an expression string, found {what}"))
                            .hint("write a number, e.g. 9.81, or an expression of `pi` and earlier parameters, e.g. \"pi/10\""),
                    );
                    None
                }
            };
            let Some(default) = default else { continue };
            let value = match &default {
                parameters::Value::Number(x) => Some(*x),
                parameters::Value::Expr(e) => self.parameter_value(e, &path, &values),
            };
            if let Some(x) = value {
                values.push((name.clone(), x));
                defaults.push(default);
            }
        }
        (values, defaults)
    }

    /// The value of a default expression, with the earlier parameters' values.
    fn parameter_value(&mut self, e: &Expr, path: &str, earlier: &[(String, f64)]) -> Option<f64> {
        let names: Vec<&str> = earlier.iter().map(|(n, _)| n.as_str()).collect();
        let mut ok = true;
        for s in crate::parser::symbols(e) {
            if !names.contains(&s.as_str()) {
                let hint = if names.is_empty() {
                    "a default may use numbers, `pi` and the parameters declared before it (none here)".to_string()
                } else {
                    format!("a default may use numbers, `pi` and the parameters declared before it: {}", list(&names))
                };
                self.r.push(Problem::new(path, format!("`{s}` is not an earlier parameter")).hint(hint));
                ok = false;
            }
        }
        let v = e.eval(&|s| earlier.iter().find(|(n, _)| n == s).map(|(_, x)| *x)).ok().filter(|_| ok)?;
        if !v.is_finite() {
            self.r.push(
                Problem::new(path, format!("`{e}` has no finite value"))
                    .hint("write the default so that it has a finite value"),
            );
            return None;
        }
        Some(v)
    }

    pub(super) fn definitions(&mut self, f: &Fields) {
        let Some(members) = f.get("definitions").and_then(|j| self.r.table(j, "definitions")) else { return };
        for (name, v) in members {
            let path = field_path("definitions", name);
            let Some(e) = self.r.expr(v, &path) else { continue };
            let time = self.time.clone();
            if let Err(ps) = self.table.define(name, &e, &path, &time) {
                self.r.problems.extend(ps);
            }
        }
    }

    pub(super) fn expr_list(&mut self, f: &Fields, field: &str, scope: Scope) -> Vec<Expr> {
        let Some(j) = f.get(field) else { return vec![] };
        let raw = self.r.expr_list(j, field);
        raw.into_iter()
            .filter_map(|(path, e)| match self.table.check(&e, &path, scope) {
                Ok(e) => Some(e),
                Err(ps) => {
                    self.r.problems.extend(ps);
                    None
                }
            })
            .collect()
    }

    pub(super) fn unknown_name(&mut self, path: &str, what: &str, name: &str, known: &[&str]) {
        let p = Problem::new(path, format!("unknown {what} `{name}`"));
        let p = match nearest(name, known.iter().copied()) {
            Some(n) => p.hint(format!("did you mean `{n}`?")),
            None if known.is_empty() => p.hint(format!("the model declares no {what}")),
            None => p.hint(format!(
                "the {} are {}",
                if what == "body" { "bodies".into() } else { format!("{what}s") },
                list(known)
            )),
        };
        self.r.push(p);
    }
}
