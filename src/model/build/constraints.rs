//! The optional field `constraints` (MODEL_FORMAT "Constraints", notes 2.2.8): the
//! holonomic Φ(q, t) = 0, the nonholonomic Ψ(q, q̇, t) = 0 and the dependent names.
//!
//! What needs the algebra (linearity in the velocities, a regular Jacobian, the
//! reference on Φ = 0) is checked by [`crate::constraints::derive`].

use super::*;

impl Builder {
    pub(super) fn constraints(
        &mut self,
        f: &Fields,
        coordinates: &[String],
        lookup: &Lookup,
        frames: &[&str],
        bodies: &[Body],
    ) -> Option<Constraints> {
        let fields = ["holonomic", "nonholonomic", "coincide", "rolling", "velocity", "dependent"];
        let cf = self.r.object(f.get("constraints")?, "constraints", &fields, &["dependent"])?;
        let holonomic = self.constraint_list(&cf, "holonomic", Scope::Geometry);
        let nonholonomic = self.constraint_list(&cf, "nonholonomic", Scope::Dissipation);
        let coincide = self.each(&cf, "coincide", |b, j, path| b.coincide(j, path, lookup, frames));
        let rolling = self.each(&cf, "rolling", |b, j, path| b.rolling(j, path, bodies));
        let velocity = self.each(&cf, "velocity", |b, j, path| b.velocity_row(j, path, lookup, frames));
        let auto = matches!(cf.get("dependent"), Some(Json::String(_)));
        let dependent = if auto { self.auto(&cf) } else { self.dependent(&cf, coordinates) };
        let dependent = dependent?;
        let (coincide, rolling, velocity) = (coincide?, rolling?, velocity?);
        let nh = holonomic.as_ref()?.len() + coincide.iter().map(|c| c.components.len()).sum::<usize>() + rolling.len();
        let nn = nonholonomic.as_ref()?.len() + 2 * rolling.len() + velocity.len();
        if !auto {
            self.dependent_counts(&dependent, coordinates, nh, nn, rolling.len())?;
        }
        if nh + nn == 0 {
            self.r.push(Problem::new("constraints", "no constraint given").hint("remove `constraints` or add one"));
            return None;
        }
        // As many dependent names as coordinates: the derivation says whether rows are
        // redundant (found by rank) before it reports that no velocity is left.
        let (holonomic, nonholonomic) = (holonomic?, nonholonomic?);
        Some(Constraints { holonomic, nonholonomic, dependent, auto, coincide, rolling, velocity })
    }

    /// `"dependent": "auto"`: no names, the derivation picks them.
    fn auto(&mut self, cf: &Fields) -> Option<Vec<String>> {
        let path = cf.path("dependent");
        let name = self.r.string(cf.get("dependent")?, &path)?;
        if name == "auto" {
            return Some(Vec::new());
        }
        self.r.push(
            Problem::new(&path, format!("`{name}` is neither \"auto\" nor a list of names"))
                .hint("write \"auto\" (eomgen picks the dependent names) or a list such as [\"q3\", \"x_dot\"]"),
        );
        None
    }

    /// Each object of the list `constraints.<field>` read by `one`; `None` if one of
    /// them is invalid.
    fn each<T>(
        &mut self,
        cf: &Fields,
        field: &str,
        mut one: impl FnMut(&mut Builder, &Json, &str) -> Option<T>,
    ) -> Option<Vec<T>> {
        let Some(j) = cf.get(field) else { return Some(vec![]) };
        let path = cf.path(field);
        let items = self.r.array(j, &path, None)?;
        let out: Vec<T> = items.iter().enumerate().filter_map(|(i, x)| one(self, x, &index_path(&path, i))).collect();
        (out.len() == items.len()).then_some(out)
    }

    /// A point or body by name.
    fn site_ref(&mut self, j: &Json, path: &str, lookup: &Lookup) -> Option<Site> {
        let name = self.r.string(j, path)?;
        let site = lookup.site(name);
        if site.is_none() {
            let known: Vec<&str> = lookup.points.iter().chain(lookup.bodies).map(String::as_str).collect();
            self.unknown_name(path, "point or body", name, &known);
        }
        site
    }

    /// An optional frame `in`.
    fn frame_ref(&mut self, f: &Fields, frames: &[&str]) -> Option<Option<usize>> {
        let Some(j) = f.get("in") else { return Some(None) };
        let path = f.path("in");
        let name = self.r.string(j, &path)?;
        match frames.iter().position(|n| *n == name) {
            Some(i) => Some(Some(i)),
            None => {
                self.unknown_name(&path, "frame", name, frames);
                None
            }
        }
    }

    /// `{"a": P, "b": Q | [x, y, z], "in": K, "components": ["x", "y"]}`.
    fn coincide(&mut self, j: &Json, path: &str, lookup: &Lookup, frames: &[&str]) -> Option<Coincide> {
        let f = self.r.object(j, path, &["a", "b", "in", "components"], &["a", "b"])?;
        let a = self.site_ref(f.get("a")?, &f.path("a"), lookup);
        let b = match f.get("b")? {
            Json::Array(_) => self.vec3(f.get("b")?, &f.path("b"), Scope::Geometry).map(Target::Position),
            other => self.site_ref(other, &f.path("b"), lookup).map(Target::Site),
        };
        let frame = self.frame_ref(&f, frames);
        let components = match f.get("components") {
            None => Some(vec![0, 1, 2]),
            Some(c) => self.components(c, &f.path("components")),
        };
        Some(Coincide { a: a?, b: b?, frame: frame?, components: components? })
    }

    /// `["x", "z"]`: distinct axis names, at least one.
    fn components(&mut self, j: &Json, path: &str) -> Option<Vec<usize>> {
        let items = self.r.array(j, path, None)?;
        if items.is_empty() {
            self.r.push(Problem::new(path, "no component given").hint("name one or more of \"x\", \"y\", \"z\""));
            return None;
        }
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let p = index_path(path, i);
            let axis = self.axis(item, &p)?;
            if out.contains(&axis.index()) {
                self.r.push(Problem::new(&p, format!("component `{}` is named twice", ["x", "y", "z"][axis.index()])));
                return None;
            }
            out.push(axis.index());
        }
        Some(out)
    }

    /// "x", "y" or "z".
    fn axis(&mut self, j: &Json, path: &str) -> Option<Axis> {
        let name = self.r.string(j, path)?;
        match name {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            _ => {
                self.r.push(Problem::new(path, format!("`{name}` is not an axis")).hint("write \"x\", \"y\" or \"z\""));
                None
            }
        }
    }

    /// `{"body", "axis", "radius", "tube", "plane": {"normal", "height"}, "contact"}`.
    fn rolling(&mut self, j: &Json, path: &str, bodies: &[Body]) -> Option<Rolling> {
        let fields = ["body", "axis", "radius", "tube", "plane", "contact"];
        let f = self.r.object(j, path, &fields, &["body", "axis", "radius"])?;
        let body = (|| {
            let p = f.path("body");
            let name = self.r.string(f.get("body")?, &p)?;
            let Some(i) = bodies.iter().position(|b| b.name == name) else {
                let known: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
                self.unknown_name(&p, "body", name, &known);
                return None;
            };
            if bodies[i].frame.is_none() {
                self.r.push(
                    Problem::new(&p, format!("the wheel `{name}` has no `frame`"))
                        .hint("give the body a `frame` whose axis `axis` is the wheel's symmetry axis"),
                );
                return None;
            }
            Some(i)
        })();
        let axis = self.axis(f.get("axis")?, &f.path("axis"));
        let radius = self.ex(f.get("radius")?, &f.path("radius"), Scope::Constant);
        let tube = match f.get("tube") {
            None => Some(Expr::int(0)),
            Some(t) => self.ex(t, &f.path("tube"), Scope::Constant),
        };
        let (normal, height) = match f.get("plane") {
            None => (Some([Expr::int(0), Expr::int(0), Expr::int(1)]), Some(Expr::int(0))),
            Some(p) => {
                let pp = f.path("plane");
                let pf = self.r.object(p, &pp, &["normal", "height"], &[])?;
                let normal = match pf.get("normal") {
                    None => Some([Expr::int(0), Expr::int(0), Expr::int(1)]),
                    Some(n) => self.vec3(n, &pf.path("normal"), Scope::Constant).filter(|v| {
                        let zero = v.iter().all(Expr::is_zero);
                        if zero {
                            self.r.push(
                                Problem::new(&pf.path("normal"), "the plane's normal is the zero vector")
                                    .hint("give the direction normal to the plane, e.g. [\"0\", \"0\", \"1\"]"),
                            );
                        }
                        !zero
                    }),
                };
                let height = match pf.get("height") {
                    None => Some(Expr::int(0)),
                    Some(h) => self.ex(h, &pf.path("height"), Scope::Constant),
                };
                (normal, height)
            }
        };
        let contact = match f.get("contact") {
            None => Some(None),
            Some(c) => {
                let p = f.path("contact");
                self.r.string(c, &p).and_then(|n| {
                    if crate::model::read::is_identifier(n) {
                        Some(Some(n.to_string()))
                    } else {
                        self.r.push(Problem::new(&p, format!("`{n}` is not a name")).hint("a name is an identifier"));
                        None
                    }
                })
            }
        };
        Some(Rolling {
            body: body?,
            axis: axis?,
            radius: radius?,
            tube: tube?,
            normal: normal?,
            height: height?,
            contact: contact?,
        })
    }

    /// `{"point": P, "direction": [x, y, z], "in": K}`.
    fn velocity_row(&mut self, j: &Json, path: &str, lookup: &Lookup, frames: &[&str]) -> Option<VelocityConstraint> {
        let f = self.r.object(j, path, &["point", "direction", "in"], &["point", "direction"])?;
        let point = self.site_ref(f.get("point")?, &f.path("point"), lookup);
        let direction = self.vec3(f.get("direction")?, &f.path("direction"), Scope::Geometry);
        let frame = self.frame_ref(&f, frames);
        Some(VelocityConstraint { point: point?, direction: direction?, frame: frame? })
    }

    /// The expressions of `constraints.<field>`; `None` if one of them is invalid.
    fn constraint_list(&mut self, cf: &Fields, field: &str, scope: Scope) -> Option<Vec<Expr>> {
        let Some(j) = cf.get(field) else { return Some(vec![]) };
        let path = cf.path(field);
        let items = self.r.array(j, &path, None)?;
        let out: Vec<Expr> =
            items.iter().enumerate().filter_map(|(i, x)| self.ex(x, &index_path(&path, i), scope)).collect();
        (out.len() == items.len()).then_some(out)
    }

    /// `constraints.dependent`: each a coordinate or the velocity of one, no repeats.
    fn dependent(&mut self, cf: &Fields, coordinates: &[String]) -> Option<Vec<String>> {
        let path = cf.path("dependent");
        let j = cf.get("dependent")?;
        if !matches!(j, Json::Array(_)) {
            self.r.push(
                Problem::new(&path, format!("expected a list of names or \"auto\", found {}", j.type_name()))
                    .hint("write \"auto\" (eomgen picks the dependent names) or a list such as [\"q3\", \"x_dot\"]"),
            );
            return None;
        }
        let items = self.r.array(j, &path, None)?;
        let mut out = Vec::new();
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            let p = index_path(&path, i);
            let Some(n) = self.r.string(item, &p) else {
                ok = false;
                continue;
            };
            let base = n.strip_suffix("_dot").unwrap_or(n);
            if !coordinates.iter().any(|q| q == base) {
                let known: Vec<String> =
                    coordinates.iter().cloned().chain(coordinates.iter().map(|q| Model::velocity(q))).collect();
                let known: Vec<&str> = known.iter().map(String::as_str).collect();
                let p = Problem::new(&p, format!("`{n}` is neither a coordinate nor a velocity"));
                self.r.push(match nearest(n, known.iter().copied()) {
                    Some(k) => p.hint(format!("did you mean `{k}`?")),
                    None => p.hint(format!(
                        "name a coordinate (for a holonomic constraint) or a velocity `q_dot` (for a nonholonomic one) of {}",
                        list(&known[..coordinates.len()])
                    )),
                });
                ok = false;
            } else if out.iter().any(|d: &String| d.strip_suffix("_dot").unwrap_or(d) == base) {
                self.r.push(
                    Problem::new(&p, format!("`{base}` is named dependent twice"))
                        .hint("a holonomic dependent coordinate's velocity is dependent already"),
                );
                ok = false;
            }
            out.push(n.to_string());
        }
        ok.then_some(out)
    }

    /// One dependent coordinate per holonomic constraint, one velocity per nonholonomic one.
    ///
    /// The contact row of a `rolling` wheel holds identically when the wheel's height
    /// is no coordinate (an upright wheel on the plane, notes 2.104): up to `rolling`
    /// fewer dependent coordinates are accepted here, and the derivation checks the
    /// count of the rows that remain.
    fn dependent_counts(
        &mut self,
        dependent: &[String],
        coordinates: &[String],
        nh: usize,
        nn: usize,
        rolling: usize,
    ) -> Option<()> {
        let nq = dependent.iter().filter(|d| coordinates.contains(d)).count();
        let nv = dependent.len() - nq;
        if nq <= nh && nq + rolling >= nh && nv == nn {
            return Some(());
        }
        let count = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        self.r.push(
            Problem::new(
                "constraints.dependent",
                format!(
                    "{} and {} for {} holonomic and {} nonholonomic constraint{}",
                    count(nq, "coordinate", "coordinates"),
                    count(nv, "velocity", "velocities"),
                    nh,
                    nn,
                    if nn == 1 { "" } else { "s" }
                ),
            )
            .hint("name one dependent coordinate per holonomic constraint and one dependent velocity `q_dot` per nonholonomic one"),
        );
        None
    }
}
