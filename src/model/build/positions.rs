//! Positions: three inertial expressions or a placement `{"from", "in", "offset"}`,
//! the top-level `points`, and their resolution in dependency order (cycles are
//! problems).

use super::*;

/// A position as read, before `from` names are resolved.
pub(super) struct RawPlacement {
    /// The `from` name and the path of the `from` field.
    from: Option<(String, String)>,
    frame: Option<usize>,
    offset: Vec3,
    /// False when `in` names no frame (already reported): `from` is still checked.
    frame_ok: bool,
}

/// What a position field may be, for the messages.
const POSITION_HINT: &str =
    "give 3 expressions in inertial components, e.g. [\"0\", \"0\", \"-l\"], or a placement {\"from\": P, \"in\": K, \"offset\": [x, y, z]}";

impl Builder {
    /// A body's `position`, an entry of `points`, or a force's `point` given as an array
    /// or an object.
    pub(super) fn raw_placement(&mut self, j: &Json, path: &str, frames: &[&str]) -> Option<RawPlacement> {
        match j {
            Json::Array(_) => {
                let offset = self.vec3(j, path, Scope::Geometry)?;
                Some(RawPlacement { from: None, frame: None, offset, frame_ok: true })
            }
            Json::Object(_) => self.placement_object(j, path, frames),
            _ => {
                self.r.push(
                    Problem::new(path, format!("expected 3 expressions or a placement, found {}", j.type_name()))
                        .hint(POSITION_HINT),
                );
                None
            }
        }
    }

    fn placement_object(&mut self, j: &Json, path: &str, frames: &[&str]) -> Option<RawPlacement> {
        let f = self.r.object(j, path, &["from", "in", "offset"], &[])?;
        let from =
            f.get("from").and_then(|x| self.r.string(x, &f.path("from"))).map(|n| (n.to_string(), f.path("from")));
        let mut frame_ok = true;
        let frame = f.get("in").and_then(|x| self.r.string(x, &f.path("in"))).and_then(|fr| {
            let i = frames.iter().position(|n| *n == fr);
            if i.is_none() {
                self.unknown_name(&f.path("in"), "frame", fr, frames);
                frame_ok = false;
            }
            i
        });
        let offset = match f.get("offset") {
            None => {
                self.r.push(
                    Problem::new(path, "a placement needs an `offset`")
                        .hint("add \"offset\": [x, y, z], the components in the frame `in` (inertial without `in`)"),
                );
                None
            }
            Some(o) => self.offset(o, &f.path("offset")),
        };
        let frame_ok = frame_ok && (frame.is_some() || f.get("in").is_none());
        Some(RawPlacement { from, frame, offset: offset?, frame_ok })
    }

    fn offset(&mut self, j: &Json, path: &str) -> Option<Vec3> {
        let hint = "an offset is 3 expressions, the components in the frame `in`, e.g. [\"0\", \"0\", \"-l\"]";
        match j {
            Json::Array(items) if items.len() == 3 => self.vec3(j, path, Scope::Geometry),
            Json::Array(items) => {
                self.r.push(Problem::new(path, format!("expected 3 expressions, found {}", items.len())).hint(hint));
                None
            }
            _ => {
                self.r.push(Problem::new(path, format!("expected 3 expressions, found {}", j.type_name())).hint(hint));
                None
            }
        }
    }

    /// The top-level `points`, read (not yet resolved).
    pub(super) fn points(&mut self, f: &Fields, frames: &[&str]) -> Vec<(String, Option<RawPlacement>)> {
        let Some(members) = f.get("points").and_then(|j| self.r.table(j, "points")) else { return vec![] };
        let mut out = Vec::new();
        for (name, v) in members {
            let path = field_path("points", name);
            if !is_identifier(name) {
                self.r.push(
                    Problem::new(&path, format!("`{name}` is not an identifier"))
                        .hint("point names match [A-Za-z_][A-Za-z0-9_]*"),
                );
            }
            let raw = self.raw_placement(v, &path, frames);
            out.push((name.clone(), raw));
        }
        out
    }

    /// Resolves the `from` names of points and bodies, orders them (every position after
    /// the one it is placed from) and reports cycles.
    pub(super) fn resolve_positions(
        &mut self,
        points: Vec<(String, Option<RawPlacement>)>,
        bodies: &mut [Body],
        raw_bodies: Vec<Option<RawPlacement>>,
    ) -> (Vec<Point>, Vec<Site>) {
        let body_names: Vec<String> = bodies.iter().map(|b| b.name.clone()).collect();
        for (name, _) in &points {
            if body_names.contains(name) {
                self.r.push(
                    Problem::new(&field_path("points", name), format!("the point `{name}` is named like a body"))
                        .hint("point names differ from body names (a body's name already stands for its centre of mass); rename the point"),
                );
            }
        }
        let point_names: Vec<String> = points.iter().map(|(n, _)| n.clone()).collect();
        let lookup = Lookup { points: &point_names, bodies: &body_names };
        let mut sites: Vec<(Site, Option<Placement>, Option<Site>)> = Vec::new();
        for (i, (_, raw)) in points.into_iter().enumerate() {
            let p = raw.and_then(|r| self.resolve(r, &lookup));
            let from = p.as_ref().and_then(|p| p.from);
            sites.push((Site::Point(i), p, from));
        }
        for (i, raw) in raw_bodies.into_iter().enumerate() {
            let p = raw.and_then(|r| self.resolve(r, &lookup));
            let from = p.as_ref().and_then(|p| p.from);
            sites.push((Site::Body(i), p, from));
        }
        let order = self.order_sites(&sites, &lookup);
        let mut out_points = Vec::new();
        for (site, p, _) in sites {
            let Some(p) = p else { continue };
            match site {
                Site::Point(i) => out_points.push(Point { name: point_names[i].clone(), position: p }),
                Site::Body(i) => bodies[i].position = p,
            }
        }
        (out_points, order)
    }

    /// A raw placement with its `from` name looked up.
    pub(super) fn resolve(&mut self, r: RawPlacement, lookup: &Lookup) -> Option<Placement> {
        let from = match r.from {
            None => None,
            Some((name, path)) => match lookup.site(&name) {
                Some(s) => Some(s),
                None => {
                    self.unknown_site(&path, &name, lookup);
                    return None;
                }
            },
        };
        r.frame_ok.then_some(Placement { from, frame: r.frame, offset: r.offset })
    }

    fn unknown_site(&mut self, path: &str, name: &str, lookup: &Lookup) {
        if self.contact_names.iter().any(|n| n == name) {
            self.r.push(
                Problem::new(path, format!("`{name}` is the contact point of a rolling wheel, which no position is placed from"))
                    .hint("the contact point moves along the rim; place the position from the wheel's body or from a point of the wheel"),
            );
            return;
        }
        let known: Vec<&str> = lookup.points.iter().chain(lookup.bodies).map(String::as_str).collect();
        let p = Problem::new(path, format!("unknown point or body `{name}`"));
        let p = match nearest(name, known.iter().copied()) {
            Some(n) => p.hint(format!("did you mean `{n}`?")),
            None => p.hint(format!(
                "`from` names a point of `points` or a body (its centre of mass); they are {}",
                list(&known)
            )),
        };
        self.r.push(p);
    }

    /// Sites in dependency order; a cycle is a problem naming the whole cycle.
    fn order_sites(&mut self, sites: &[(Site, Option<Placement>, Option<Site>)], lookup: &Lookup) -> Vec<Site> {
        let index = |s: Site| match s {
            Site::Point(i) => i,
            Site::Body(i) => lookup.points.len() + i,
        };
        let name = |s: Site| match s {
            Site::Point(i) => lookup.points[i].clone(),
            Site::Body(i) => lookup.bodies[i].clone(),
        };
        let from_path = |s: Site| match s {
            Site::Point(i) => field_path(&field_path("points", &lookup.points[i]), "from"),
            Site::Body(i) => format!("bodies[{i}].position.from"),
        };
        let mut order: Vec<Site> = Vec::new();
        let mut in_cycle: Vec<Site> = Vec::new();
        for &(start, _, _) in sites {
            let mut chain = vec![start];
            let mut cur = start;
            let mut cyclic = false;
            while let Some(next) = sites.get(index(cur)).and_then(|s| s.2) {
                if let Some(k) = chain.iter().position(|&c| c == next) {
                    cyclic = true;
                    if !in_cycle.contains(&next) {
                        let cycle = &chain[k..];
                        in_cycle.extend_from_slice(cycle);
                        let mut names: Vec<String> = cycle.iter().map(|&s| name(s)).collect();
                        names.push(name(next));
                        self.r.push(
                            Problem::new(
                                &from_path(cycle[0]),
                                format!("positions refer to each other in a cycle: {}", names.join(" -> ")),
                            )
                            .hint("a chain of `from` must end at a position without `from` (placed from the inertial origin)"),
                        );
                    }
                    break;
                }
                chain.push(next);
                cur = next;
            }
            if cyclic {
                continue;
            }
            for &s in chain.iter().rev() {
                if !order.contains(&s) {
                    order.push(s);
                }
            }
        }
        order
    }
}

/// The names a `from` may refer to.
pub(super) struct Lookup<'a> {
    pub(super) points: &'a [String],
    pub(super) bodies: &'a [String],
}

impl Lookup<'_> {
    /// The site of a name: a point first (names are distinct when valid), then a body.
    pub(super) fn site(&self, name: &str) -> Option<Site> {
        if let Some(i) = self.points.iter().position(|n| n == name) {
            return Some(Site::Point(i));
        }
        self.bodies.iter().position(|n| n == name).map(Site::Body)
    }
}
