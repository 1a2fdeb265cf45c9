//! From the JSON tree to a validated [`Model`]: every field of MODEL_FORMAT.md, every
//! problem collected with its path.

use super::inertia;
use super::json::Json;
use super::problem::{nearest, Problem};
use super::read::{field_path, index_path, is_identifier, list, Fields, Reader};
use super::symbols::{Kind, Scope, SymbolTable};
use super::*;

const FIELDS: [&str; 19] = [
    "format",
    "name",
    "description",
    "time",
    "coordinates",
    "parameters",
    "inputs",
    "definitions",
    "frames",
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
];

struct Builder {
    r: Reader,
    table: SymbolTable,
    time: String,
}

/// Validates a parsed model; all problems or the model.
pub fn build(j: &Json) -> Result<Model, Vec<Problem>> {
    let mut b = Builder { r: Reader::default(), table: SymbolTable::default(), time: "t".into() };
    let model = b.root(j);
    match model {
        Some(m) if b.r.problems.is_empty() => Ok(m),
        _ => Err(b.r.problems),
    }
}

impl Builder {
    fn root(&mut self, j: &Json) -> Option<Model> {
        let f = self.r.object(j, "", &FIELDS, &["name", "coordinates", "bodies"])?;
        self.format(&f);
        let name = self.model_name(&f);
        let description = f.get("description").and_then(|d| self.r.string(d, "description")).unwrap_or("").to_string();
        self.declare_time(&f);
        let coordinates = self.coordinates(&f);
        let parameters = self.parameters(&f);
        let inputs = self.names(&f, "inputs", Kind::Input);
        self.definitions(&f);
        let frames = self.frames(&f);
        let frame_names: Vec<&str> = frames.iter().map(|fr| fr.name.as_str()).collect();
        let bodies = self.bodies(&f, &frame_names);
        let gravity = f.get("gravity").and_then(|g| self.vec3(g, "gravity", Scope::Constant));
        let potential = self.expr_list(&f, "potential", Scope::Geometry);
        let dissipation = self.expr_list(&f, "dissipation", Scope::Dissipation);
        let forces = self.forces(&f, &bodies);
        let moments = self.moments(&f, &bodies);
        let generalized_forces = self.generalized_forces(&f, coordinates.len());
        let linearize = self.linearize(&f, &coordinates, &inputs);
        let outputs = self.outputs(&f);
        let latex = self.latex(&f);
        Some(Model {
            name: name?,
            description,
            time: self.time.clone(),
            coordinates,
            parameters,
            inputs,
            frames,
            bodies,
            gravity,
            potential,
            dissipation,
            forces,
            moments,
            generalized_forces,
            linearize,
            outputs,
            latex,
        })
    }

    fn ex(&mut self, j: &Json, path: &str, scope: Scope) -> Option<Expr> {
        let e = self.r.expr(j, path)?;
        match self.table.check(&e, path, scope) {
            Ok(e) => Some(e),
            Err(ps) => {
                self.r.problems.extend(ps);
                None
            }
        }
    }

    fn vec3(&mut self, j: &Json, path: &str, scope: Scope) -> Option<Vec3> {
        let items = self.r.array(j, path, Some(3))?;
        let v: Vec<Expr> =
            items.iter().enumerate().filter_map(|(i, x)| self.ex(x, &index_path(path, i), scope)).collect();
        v.try_into().ok()
    }

    fn format(&mut self, f: &Fields) {
        if let Some(v) = f.get("format").and_then(|v| self.r.string(v, "format")) {
            if v != "eomgen/1" {
                self.r.push(
                    Problem::new("format", format!("unsupported format `{v}`")).hint("this eomgen reads `eomgen/1`"),
                );
            }
        }
    }

    fn model_name(&mut self, f: &Fields) -> Option<String> {
        let n = self.r.string(f.get("name")?, "name")?;
        if !is_identifier(n) {
            self.r.push(
                Problem::new("name", format!("`{n}` is not an identifier"))
                    .hint("use letters, digits and `_`, not starting with a digit, e.g. `double_pendulum`"),
            );
        }
        Some(n.to_string())
    }

    fn declare_time(&mut self, f: &Fields) {
        if let Some(t) = f.get("time").and_then(|t| self.r.string(t, "time")) {
            self.time = t.to_string();
        }
        let time = self.time.clone();
        if let Err(p) = self.table.declare(&time, Kind::Time, "time", &time) {
            self.r.push(p);
        }
    }

    fn declare(&mut self, name: &str, kind: Kind, path: &str) {
        let time = self.time.clone();
        if let Err(p) = self.table.declare(name, kind, path, &time) {
            self.r.push(p);
        }
    }

    fn names(&mut self, f: &Fields, field: &str, kind: Kind) -> Vec<String> {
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

    fn coordinates(&mut self, f: &Fields) -> Vec<String> {
        let qs = self.names(f, "coordinates", Kind::Coordinate);
        if matches!(f.get("coordinates"), Some(Json::Array(a)) if a.is_empty()) {
            self.r.push(Problem::new("coordinates", "a model needs at least one coordinate"));
        }
        qs
    }

    fn parameters(&mut self, f: &Fields) -> Vec<(String, f64)> {
        let Some(members) = f.get("parameters").and_then(|j| self.r.table(j, "parameters")) else { return vec![] };
        let mut out = Vec::new();
        for (name, v) in members {
            let path = field_path("parameters", name);
            self.declare(name, Kind::Parameter, &path);
            if let Some(x) = self.r.number(v, &path) {
                out.push((name.clone(), x));
            }
        }
        out
    }

    fn definitions(&mut self, f: &Fields) {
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

    fn expr_list(&mut self, f: &Fields, field: &str, scope: Scope) -> Vec<Expr> {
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

    fn frames(&mut self, f: &Fields) -> Vec<Frame> {
        let Some(members) = f.get("frames").and_then(|j| self.r.table(j, "frames")) else { return vec![] };
        let names: Vec<&str> = members.iter().map(|(k, _)| k.as_str()).collect();
        let mut read: Vec<(String, Option<String>, Option<Orientation>)> = Vec::new();
        for (name, v) in members {
            let path = field_path("frames", name);
            read.push((name.clone(), None, None));
            let Some(ff) = self.r.object(v, &path, &["rotation", "matrix", "parent", "small_angles"], &[]) else {
                continue;
            };
            let parent = ff.get("parent").and_then(|p| self.r.string(p, &ff.path("parent"))).map(String::from);
            if let Some(p) = &parent {
                if !names.contains(&p.as_str()) {
                    self.unknown_name(&ff.path("parent"), "frame", p, &names);
                }
            }
            let orientation = self.orientation(&ff, &path);
            *read.last_mut().unwrap() = (name.clone(), parent, orientation);
        }
        self.order_frames(read, &names)
    }

    fn orientation(&mut self, ff: &Fields, path: &str) -> Option<Orientation> {
        let small = ff.get("small_angles").and_then(|s| self.r.boolean(s, &ff.path("small_angles"))).unwrap_or(false);
        match (ff.get("rotation"), ff.get("matrix")) {
            (Some(rot), None) => self.rotation(rot, &ff.path("rotation"), small),
            (None, Some(m)) => {
                if ff.get("small_angles").is_some() {
                    self.r.push(Problem::new(
                        &ff.path("small_angles"),
                        "`small_angles` applies to `rotation` frames only",
                    ));
                }
                self.matrix(m, &ff.path("matrix")).map(Orientation::Matrix)
            }
            (Some(_), Some(_)) => {
                self.r.push(Problem::new(path, "a frame has either `rotation` or `matrix`, not both"));
                None
            }
            (None, None) => {
                self.r.push(
                    Problem::new(path, "a frame needs `rotation` or `matrix`")
                        .hint("e.g. \"rotation\": [[\"z\", \"phi\"]]"),
                );
                None
            }
        }
    }

    fn rotation(&mut self, j: &Json, path: &str, small_angles: bool) -> Option<Orientation> {
        let items = self.r.array(j, path, None)?;
        let mut steps = Vec::new();
        for (i, step) in items.iter().enumerate() {
            let sp = index_path(path, i);
            let Some(pair) = self.r.array(step, &sp, Some(2)) else { continue };
            let axis = inertia::axis_index(&mut self.r, &pair[0], &index_path(&sp, 0));
            let angle = self.ex(&pair[1], &index_path(&sp, 1), Scope::Geometry);
            if let (Some(a), Some(e)) = (axis, angle) {
                steps.push((Axis::from_index(a), e));
            }
        }
        (steps.len() == items.len()).then_some(Orientation::Rotations { steps, small_angles })
    }

    fn matrix(&mut self, j: &Json, path: &str) -> Option<[[Expr; 3]; 3]> {
        let rows = self.r.array(j, path, Some(3))?;
        let rows: Vec<Vec3> = rows
            .iter()
            .enumerate()
            .filter_map(|(i, row)| self.vec3(row, &index_path(path, i), Scope::Geometry))
            .collect();
        rows.try_into().ok()
    }

    /// Parents before children; a cycle is a problem.
    fn order_frames(&mut self, read: Vec<(String, Option<String>, Option<Orientation>)>, names: &[&str]) -> Vec<Frame> {
        let mut order: Vec<usize> = Vec::new();
        for start in 0..read.len() {
            let mut chain = vec![start];
            let mut cur = start;
            while let Some(p) = read[cur].1.as_deref().and_then(|p| names.iter().position(|n| *n == p)) {
                if chain.contains(&p) {
                    let mut cyc: Vec<&str> = chain.iter().map(|&i| read[i].0.as_str()).collect();
                    cyc.push(read[p].0.as_str());
                    self.r.push(
                        Problem::new(
                            &format!("frames.{}.parent", read[start].0),
                            format!("the parent chain is cyclic: {}", cyc.join(" → ")),
                        )
                        .hint("a chain of parents must end at the inertial frame (a frame without `parent`)"),
                    );
                    return Vec::new();
                }
                chain.push(p);
                cur = p;
            }
            for &i in chain.iter().rev() {
                if !order.contains(&i) {
                    order.push(i);
                }
            }
        }
        let mut frames = Vec::new();
        for &i in &order {
            let (name, parent, orientation) = &read[i];
            let Some(orientation) = orientation.clone() else { continue };
            let parent = parent.as_deref().and_then(|p| frames.iter().position(|f: &Frame| f.name == p));
            frames.push(Frame { name: name.clone(), parent, orientation });
        }
        frames
    }

    fn unknown_name(&mut self, path: &str, what: &str, name: &str, known: &[&str]) {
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

    fn bodies(&mut self, f: &Fields, frames: &[&str]) -> Vec<Body> {
        let Some(items) = f.get("bodies").and_then(|j| self.r.array(j, "bodies", None)) else { return vec![] };
        if items.is_empty() {
            self.r.push(Problem::new("bodies", "a model needs at least one body"));
        }
        let mut out: Vec<Body> = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path("bodies", i);
            if let Some(b) = self.body(item, &path, frames) {
                if out.iter().any(|o| o.name == b.name) {
                    self.r.push(
                        Problem::new(&field_path(&path, "name"), format!("a body named `{}` exists already", b.name))
                            .hint("body names are unique"),
                    );
                }
                out.push(b);
            }
        }
        out
    }

    fn body(&mut self, j: &Json, path: &str, frames: &[&str]) -> Option<Body> {
        let f = self.r.object(
            j,
            path,
            &["name", "mass", "position", "frame", "inertia", "reference_point"],
            &["name", "mass", "position"],
        )?;
        let name = f.get("name").and_then(|n| self.r.string(n, &f.path("name")));
        let mass = f.get("mass").and_then(|m| self.ex(m, &f.path("mass"), Scope::Geometry));
        let position = f.get("position").and_then(|p| self.vec3(p, &f.path("position"), Scope::Geometry));
        let frame = f.get("frame").and_then(|fr| self.r.string(fr, &f.path("frame"))).and_then(|fr| {
            let i = frames.iter().position(|n| *n == fr);
            if i.is_none() {
                self.unknown_name(&f.path("frame"), "frame", fr, frames);
            }
            i
        });
        let inertia = match (f.get("inertia"), &mass) {
            (Some(jj), Some(m)) => {
                if f.get("frame").is_none() {
                    self.r.push(
                        Problem::new(path, "a body with `inertia` needs a `frame`")
                            .hint("add \"frame\": \"<name>\" naming one of `frames`, which gives its orientation"),
                    );
                }
                self.inertia(jj, &f.path("inertia"), m)
            }
            _ => None,
        };
        let reference_point =
            f.get("reference_point").and_then(|rp| self.reference_point(rp, &f.path("reference_point")));
        if reference_point.is_some() && f.get("inertia").is_none() {
            self.r.push(Problem::new(
                &f.path("reference_point"),
                "a `reference_point` needs a rigid body (`frame` and `inertia`)",
            ));
        }
        Some(Body { name: name?.to_string(), mass: mass?, position: position?, frame, inertia, reference_point })
    }

    fn reference_point(&mut self, j: &Json, path: &str) -> Option<ReferencePoint> {
        let f = self.r.object(j, path, &["position", "offset"], &["position", "offset"])?;
        let position = f.get("position").and_then(|p| self.vec3(p, &f.path("position"), Scope::Geometry));
        let offset = f.get("offset").and_then(|p| self.vec3(p, &f.path("offset"), Scope::Geometry));
        Some(ReferencePoint { position: position?, offset: offset? })
    }

    fn inertia(&mut self, j: &Json, path: &str, mass: &Expr) -> Option<[[Expr; 3]; 3]> {
        let raw = inertia::read(&mut self.r, j, path, mass)?;
        let checked: Vec<Expr> = raw
            .into_iter()
            .filter_map(|(p, e)| match self.table.check(&e, &p, Scope::Geometry) {
                Ok(e) => Some(e),
                Err(ps) => {
                    self.r.problems.extend(ps);
                    None
                }
            })
            .collect();
        let rows: Vec<[Expr; 3]> = checked.chunks(3).filter_map(|c| c.to_vec().try_into().ok()).collect();
        rows.try_into().ok()
    }

    fn body_ref(&mut self, f: &Fields, bodies: &[Body]) -> Option<usize> {
        let name = self.r.string(f.get("body")?, &f.path("body"))?;
        let i = bodies.iter().position(|b| b.name == name);
        if i.is_none() {
            let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
            self.unknown_name(&f.path("body"), "body", name, &known);
        }
        i
    }

    fn forces(&mut self, f: &Fields, bodies: &[Body]) -> Vec<Force> {
        let Some(items) = f.get("forces").and_then(|j| self.r.array(j, "forces", None)) else { return vec![] };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path("forces", i);
            let Some(ff) = self.r.object(item, &path, &["force", "body", "point"], &["force"]) else { continue };
            let force = ff.get("force").and_then(|v| self.vec3(v, &ff.path("force"), Scope::Forcing));
            let at = match (ff.get("body"), ff.get("point")) {
                (Some(_), None) => self.body_ref(&ff, bodies).map(Application::Body),
                (None, Some(p)) => self.vec3(p, &ff.path("point"), Scope::Geometry).map(Application::Point),
                (b, _) => {
                    let which = if b.is_some() { "both `body` and `point`" } else { "neither `body` nor `point`" };
                    self.r.push(
                        Problem::new(&path, format!("a force acts at a body or at a point; this one has {which}"))
                            .hint("give exactly one of \"body\": \"<name>\" and \"point\": [x, y, z]"),
                    );
                    None
                }
            };
            if let (Some(force), Some(at)) = (force, at) {
                out.push(Force { force, at });
            }
        }
        out
    }

    fn moments(&mut self, f: &Fields, bodies: &[Body]) -> Vec<Moment> {
        let Some(items) = f.get("moments").and_then(|j| self.r.array(j, "moments", None)) else { return vec![] };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path("moments", i);
            let Some(ff) = self.r.object(item, &path, &["moment", "body", "components"], &["moment", "body"]) else {
                continue;
            };
            let moment = ff.get("moment").and_then(|v| self.vec3(v, &ff.path("moment"), Scope::Forcing));
            let body = self.body_ref(&ff, bodies);
            if let Some(b) = body.filter(|&b| bodies[b].frame.is_none()) {
                self.r.push(
                    Problem::new(
                        &ff.path("body"),
                        format!("the body `{}` has no frame, so a moment cannot act on it", bodies[b].name),
                    )
                    .hint("give the body a `frame` (and usually an `inertia`)"),
                );
            }
            let body_components = match ff.get("components").and_then(|c| self.r.string(c, &ff.path("components"))) {
                None | Some("inertial") => Some(false),
                Some("body") => Some(true),
                Some(other) => {
                    self.r.push(
                        Problem::new(&ff.path("components"), format!("unknown components `{other}`"))
                            .hint("use `inertial` or `body`"),
                    );
                    None
                }
            };
            if let (Some(moment), Some(body), Some(body_components)) = (moment, body, body_components) {
                out.push(Moment { moment, body, body_components });
            }
        }
        out
    }

    fn generalized_forces(&mut self, f: &Fields, dof: usize) -> Option<Vec<Expr>> {
        let items = self.r.array(f.get("generalized_forces")?, "generalized_forces", None)?;
        if items.len() != dof {
            self.r.push(Problem::new(
                "generalized_forces",
                format!("expected {dof} entries (one per coordinate), found {}", items.len()),
            ));
            return None;
        }
        let v: Vec<Expr> = items
            .iter()
            .enumerate()
            .filter_map(|(i, x)| self.ex(x, &index_path("generalized_forces", i), Scope::Forcing))
            .collect();
        (v.len() == dof).then_some(v)
    }

    fn linearize(&mut self, f: &Fields, coordinates: &[String], inputs: &[String]) -> Option<Linearize> {
        let lf = self.r.object(f.get("linearize")?, "linearize", &["point", "inputs"], &["point"])?;
        let point = self.reference(&lf, "point", coordinates, "coordinate", true)?;
        let inputs = match lf.get("inputs") {
            None => vec![Expr::int(0); inputs.len()],
            Some(_) => self.reference(&lf, "inputs", inputs, "input", false)?,
        };
        Some(Linearize { point, inputs })
    }

    fn reference(&mut self, lf: &Fields, field: &str, names: &[String], what: &str, all: bool) -> Option<Vec<Expr>> {
        let path = lf.path(field);
        let members = self.r.table(lf.get(field)?, &path)?;
        let known: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut values: Vec<Option<Expr>> = vec![None; names.len()];
        let mut ok = true;
        for (k, v) in members {
            let p = field_path(&path, k);
            match names.iter().position(|n| n == k) {
                None => {
                    self.unknown_name(&p, what, k, &known);
                    ok = false;
                }
                Some(i) => {
                    values[i] = self.ex(v, &p, Scope::Constant);
                    ok &= values[i].is_some();
                }
            }
        }
        let missing: Vec<&str> = names
            .iter()
            .zip(&values)
            .filter(|(_, v)| v.is_none())
            .map(|(n, _)| n.as_str())
            .filter(|n| !members.iter().any(|(k, _)| k == n))
            .collect();
        if all && !missing.is_empty() {
            self.r.push(
                Problem::new(&path, format!("missing reference value for {}", list(&missing)))
                    .hint("give every coordinate's reference value, e.g. \"phi\": \"0\""),
            );
            return None;
        }
        ok.then(|| values.into_iter().map(|v| v.unwrap_or(Expr::int(0))).collect())
    }

    fn outputs(&mut self, f: &Fields) -> Vec<(String, Expr)> {
        let Some(members) = f.get("outputs").and_then(|j| self.r.table(j, "outputs")) else { return vec![] };
        let mut out = Vec::new();
        for (name, v) in members {
            let path = field_path("outputs", name);
            if !is_identifier(name) {
                self.r.push(
                    Problem::new(&path, format!("`{name}` is not an identifier"))
                        .hint("output names match [A-Za-z_][A-Za-z0-9_]*"),
                );
            }
            if let Some(e) = self.ex(v, &path, Scope::Forcing) {
                out.push((name.clone(), e));
            }
        }
        out
    }

    fn latex(&mut self, f: &Fields) -> Vec<(String, String)> {
        let Some(members) = f.get("latex").and_then(|j| self.r.table(j, "latex")) else { return vec![] };
        let mut out = Vec::new();
        for (name, v) in members {
            if let Some(s) = self.r.string(v, &field_path("latex", name)) {
                out.push((name.clone(), s.to_string()));
            }
        }
        out
    }
}
