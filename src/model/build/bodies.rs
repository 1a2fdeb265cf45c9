//! Bodies (mass, position, frame, inertia, reference point), forces and moments.

use super::*;

impl Builder {
    /// The bodies, each with its position as read (resolved later, with the points).
    pub(super) fn bodies(&mut self, f: &Fields, frames: &[&str]) -> (Vec<Body>, Vec<Option<RawPlacement>>) {
        let Some(items) = f.get("bodies").and_then(|j| self.r.array(j, "bodies", None)) else {
            return (vec![], vec![]);
        };
        if items.is_empty() {
            self.r.push(Problem::new("bodies", "a model needs at least one body"));
        }
        let mut out: Vec<Body> = Vec::new();
        let mut raws = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path("bodies", i);
            if let Some((b, raw)) = self.body(item, &path, frames) {
                if out.iter().any(|o| o.name == b.name) {
                    self.r.push(
                        Problem::new(&field_path(&path, "name"), format!("a body named `{}` exists already", b.name))
                            .hint("body names are unique"),
                    );
                }
                out.push(b);
                raws.push(raw);
            }
        }
        (out, raws)
    }

    pub(super) fn body(&mut self, j: &Json, path: &str, frames: &[&str]) -> Option<(Body, Option<RawPlacement>)> {
        let f = self.r.object(
            j,
            path,
            &["name", "mass", "position", "frame", "inertia", "inertia_frame", "reference_point"],
            &["name", "mass", "position"],
        )?;
        let name = f.get("name").and_then(|n| self.r.string(n, &f.path("name")));
        let mass = f.get("mass").and_then(|m| self.ex(m, &f.path("mass"), Scope::Geometry));
        let position = f.get("position").and_then(|p| self.raw_placement(p, &f.path("position"), frames));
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
        let inertia_frame =
            f.get("inertia_frame").and_then(|fr| self.r.string(fr, &f.path("inertia_frame"))).and_then(|fr| {
                let i = frames.iter().position(|n| *n == fr);
                if i.is_none() {
                    self.unknown_name(&f.path("inertia_frame"), "frame", fr, frames);
                }
                i
            });
        if f.get("inertia_frame").is_some() && f.get("inertia").is_none() {
            self.r.push(
                Problem::new(
                    &f.path("inertia_frame"),
                    "an `inertia_frame` needs an `inertia` (the tensor written in it)",
                )
                .hint("add \"inertia\" or remove \"inertia_frame\""),
            );
        }
        let reference_point =
            f.get("reference_point").and_then(|rp| self.reference_point(rp, &f.path("reference_point")));
        if reference_point.is_some() && f.get("inertia").is_none() {
            self.r.push(Problem::new(
                &f.path("reference_point"),
                "a `reference_point` needs a rigid body (`frame` and `inertia`)",
            ));
        }
        let zero = || Expr::int(0);
        let body = Body {
            name: name?.to_string(),
            mass: mass?,
            position: Placement::inertial([zero(), zero(), zero()]),
            frame,
            inertia,
            inertia_frame,
            reference_point,
        };
        Some((body, position))
    }

    /// Each `inertia_frame` must be a constant rotation away from its body's `frame`:
    /// no frame on the path between the two (through their nearest common ancestor)
    /// may turn with a coordinate or with time.
    pub(super) fn check_inertia_frames(&mut self, frames: &[Frame], bodies: &[Body], coordinates: &[String]) {
        for (i, b) in bodies.iter().enumerate() {
            let (Some(k), Some(h)) = (b.frame, b.inertia_frame) else { continue };
            let (below_k, below_h) = frames_between(frames, k, h);
            let moving: Vec<&Frame> = below_k
                .into_iter()
                .chain(below_h)
                .map(|j| &frames[j])
                .filter(|fr| {
                    orientation_exprs(&fr.orientation)
                        .iter()
                        .flat_map(|e| crate::parser::symbols(e))
                        .any(|s| s == self.time || coordinates.contains(&s))
                })
                .collect();
            if let Some(fr) = moving.first() {
                self.r.push(
                    Problem::new(
                        &field_path(&index_path("bodies", i), "inertia_frame"),
                        format!(
                            "frame `{}` is not a constant rotation away from the body's frame `{}`: frame `{}` between them turns with a coordinate or time",
                            frames[h].name, frames[k].name, fr.name
                        ),
                    )
                    .hint("give the inertia in a frame fixed to the body (its `frame` followed or preceded by constant rotations only)"),
                );
            }
        }
    }

    pub(super) fn reference_point(&mut self, j: &Json, path: &str) -> Option<ReferencePoint> {
        let f = self.r.object(j, path, &["position", "offset"], &["position", "offset"])?;
        let position = f.get("position").and_then(|p| self.vec3(p, &f.path("position"), Scope::Geometry));
        let offset = f.get("offset").and_then(|p| self.vec3(p, &f.path("offset"), Scope::Geometry));
        Some(ReferencePoint { position: position?, offset: offset? })
    }

    pub(super) fn inertia(&mut self, j: &Json, path: &str, mass: &Expr) -> Option<[[Expr; 3]; 3]> {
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

    pub(super) fn body_ref(&mut self, f: &Fields, bodies: &[Body]) -> Option<usize> {
        let name = self.r.string(f.get("body")?, &f.path("body"))?;
        let i = bodies.iter().position(|b| b.name == name);
        if i.is_none() {
            let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
            self.unknown_name(&f.path("body"), "body", name, &known);
        }
        i
    }

    pub(super) fn forces(&mut self, f: &Fields, bodies: &[Body], lookup: &Lookup, frames: &[&str]) -> Vec<Force> {
        let Some(items) = f.get("forces").and_then(|j| self.r.array(j, "forces", None)) else { return vec![] };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let path = index_path("forces", i);
            let Some(ff) = self.r.object(item, &path, &["force", "body", "point"], &["force"]) else { continue };
            let force = ff.get("force").and_then(|v| self.vec3(v, &ff.path("force"), Scope::Forcing));
            let at = match (ff.get("body"), ff.get("point")) {
                (Some(_), None) => self.body_ref(&ff, bodies).map(Application::Body),
                (None, Some(p)) => self.force_point(p, &ff.path("point"), lookup, frames).map(Application::Point),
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

    /// A force's `point`: a point's name, 3 inertial expressions or a placement.
    fn force_point(&mut self, j: &Json, path: &str, lookup: &Lookup, frames: &[&str]) -> Option<Placement> {
        if let Json::String(name) = j {
            if let Some(i) = lookup.points.iter().position(|n| n == name) {
                return Some(Placement::at(Site::Point(i)));
            }
            let p = Problem::new(path, format!("unknown point `{name}`"));
            let known: Vec<&str> = lookup.points.iter().map(String::as_str).collect();
            let p = if lookup.bodies.iter().any(|b| b == name) {
                p.hint(format!("`{name}` is a body; use \"body\": \"{name}\" for a force at its centre of mass"))
            } else {
                match nearest(name, known.iter().copied()) {
                    Some(n) => p.hint(format!("did you mean `{n}`?")),
                    None if known.is_empty() => p.hint("the model declares no `points`"),
                    None => p.hint(format!("the points are {}", list(&known))),
                }
            };
            self.r.push(p);
            return None;
        }
        let raw = self.raw_placement(j, path, frames)?;
        self.resolve(raw, lookup)
    }

    pub(super) fn moments(&mut self, f: &Fields, bodies: &[Body]) -> Vec<Moment> {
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
}

fn orientation_exprs(o: &Orientation) -> Vec<&Expr> {
    match o {
        Orientation::Rotations { steps, .. } => steps.iter().map(|(_, e)| e).collect(),
        Orientation::Matrix(rows) => rows.iter().flatten().collect(),
    }
}
