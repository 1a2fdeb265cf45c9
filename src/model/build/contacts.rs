//! The contact point of a `rolling` wheel as a point of the model (MODEL_FORMAT,
//! Addition round 3: `"contact": "cF"`).
//!
//! The point is the one of the rolling rows (`constraints::rows`): with the wheel's
//! centre C, its symmetry axis e = A_IK e_axis, rim radius R, tube radius ρ and the
//! plane's unit normal n, s = n·e and u = n − s e: P = C − R u/|u| − ρ n with
//! |u| = √(1 − s²), placed from C with that inertial offset. It is a geometric point:
//! as the wheel rolls it moves along the rim and along the ground. Positions, `coincide` rows and frames of
//! interest read it as such (its velocity is that of the track's point).
//!
//! A force at it (or placed from it) acts on the wheel's material point that is there at
//! that instant, whose velocity is v_C + ω × (P − C), not Ṗ: both routes project it
//! with J_C + J_R × (P − C), so its generalized force is J_Cᵀ F + J_Rᵀ ((P − C) × F).
//! A `velocity` row or a frame of interest's wrench at the contact point would read the
//! geometric point's velocity and is refused.

use super::*;

/// A contact point added to `points`: its index there and its `rolling` entry.
pub(super) struct Contact {
    point: usize,
    rolling: usize,
}

fn member<'a>(j: &'a Json, key: &str) -> Option<&'a Json> {
    match j {
        Json::Object(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
        _ => None,
    }
}

/// The names of `constraints.rolling[i].contact` as written, unchecked.
pub(super) fn names(f: &Fields) -> Vec<String> {
    let Some(Json::Array(items)) = f.get("constraints").and_then(|c| member(c, "rolling")) else { return vec![] };
    items
        .iter()
        .filter_map(|item| match member(item, "contact") {
            Some(Json::String(n)) => Some(n.clone()),
            _ => None,
        })
        .collect()
}

impl Builder {
    /// Adds a point for every `constraints.rolling[i].contact` to `points` (placed at
    /// the wheel's centre until [`Builder::place_contacts`] sets its offset), so that
    /// forces, `coincide` and frames of interest can name it. The rolling entries' own
    /// problems are reported when `constraints` is read; this only reports names taken.
    pub(super) fn contact_points(
        &mut self,
        f: &Fields,
        bodies: &[Body],
        points: &mut Vec<Point>,
        order: &mut Vec<Site>,
    ) -> Vec<Contact> {
        let mut out = Vec::new();
        let Some(Json::Array(items)) = f.get("constraints").and_then(|c| member(c, "rolling")) else { return out };
        for (i, item) in items.iter().enumerate() {
            let Some(Json::String(name)) = member(item, "contact") else { continue };
            let Some(Json::String(wheel)) = member(item, "body") else { continue };
            let Some(body) = bodies.iter().position(|b| &b.name == wheel) else { continue };
            if !is_identifier(name) {
                continue;
            }
            let path = field_path(&index_path("constraints.rolling", i), "contact");
            let taken = if bodies.iter().any(|b| &b.name == name) {
                Some("a body")
            } else if points.iter().any(|p| &p.name == name) {
                Some("a point")
            } else {
                None
            };
            if let Some(what) = taken {
                self.r.push(
                    Problem::new(&path, format!("the contact point `{name}` is named like {what}"))
                        .hint("a contact point's name differs from every body and point name (and from other contact points); rename it"),
                );
                continue;
            }
            points.push(Point { name: name.clone(), position: Placement::at(Site::Body(body)) });
            order.push(Site::Point(points.len() - 1));
            out.push(Contact { point: points.len() - 1, rolling: i });
        }
        out
    }

    /// Gives each contact point its offset from the wheel's centre (the closed form that
    /// the expanded route flattens; the route on intermediates builds the same point on
    /// its named entries), refuses the uses that would read the geometric point's
    /// velocity and drops the contact points nothing reads.
    pub(super) fn place_contacts(&mut self, m: &mut Model, contacts: &[Contact]) {
        let Some(c) = &m.constraints else { return };
        let mut arms: Vec<(usize, Vec3)> = Vec::new();
        for k in contacts {
            let Some(r) = c.rolling.get(k.rolling) else { continue };
            let frame = m.bodies[r.body].frame.expect("validated: a wheel has a frame");
            let arm = contact_offset(&m.rotation(frame), r);
            arms.push((k.point, arm));
        }
        for (i, v) in c.velocity.iter().enumerate() {
            if let Site::Point(p) = v.point {
                if arms.iter().any(|a| a.0 == p) {
                    self.r.push(
                        Problem::new(
                            &format!("constraints.velocity[{i}].point"),
                            format!("`{}` is the contact point of a rolling wheel", m.points[p].name),
                        )
                        .hint("the contact point moves along the rim; the velocity of the wheel's material point there is what `rolling` already holds at zero. Name a point of a body"),
                    );
                }
            }
        }
        for (name, foi) in m.frames_of_interest.iter().map(|f| (&f.name, f)) {
            if let (Site::Point(p), Some(_)) = (foi.point, &foi.wrench) {
                if arms.iter().any(|a| a.0 == p) {
                    self.r.push(
                        Problem::new(
                            &field_path(&field_path("frames_of_interest", name), "wrench"),
                            format!("a wrench at the contact point `{}`", m.points[p].name),
                        )
                        .hint("apply it with `forces` (\"point\": the contact point), which acts on the wheel's material point; a frame of interest's wrench would do work with the geometric point's velocity"),
                    );
                }
            }
        }
        if !self.r.problems.is_empty() {
            return; // the model is not used; indices may not match its points
        }
        for (point, arm) in &arms {
            m.points[*point].position.offset = arm.clone();
        }
        drop_unread(m, contacts.iter().map(|k| k.point).collect());
    }
}

/// Removes the contact points that nothing names (no force, `coincide`, `velocity` or
/// frame of interest), so that a derivation does not carry their kinematics; the others
/// are renumbered. Contact points come last in `points`, and no other position is placed
/// from them.
fn drop_unread(m: &mut Model, contacts: Vec<usize>) {
    let Some(first) = contacts.first().copied() else { return };
    let mut read = vec![false; m.points.len()];
    let mut mark = |s: &Site| {
        if let Site::Point(p) = s {
            read[*p] = true;
        }
    };
    if let Some(c) = &m.constraints {
        for co in &c.coincide {
            mark(&co.a);
            if let Target::Site(b) = &co.b {
                mark(b);
            }
        }
        c.velocity.iter().for_each(|v| mark(&v.point));
    }
    m.frames_of_interest.iter().for_each(|f| mark(&f.point));
    for f in &m.forces {
        if let Application::Point(Placement { from: Some(site), .. }) = &f.at {
            mark(site);
        }
    }
    let mut new_index: Vec<Option<usize>> = (0..m.points.len()).map(Some).collect();
    let mut kept = first;
    for p in first..m.points.len() {
        new_index[p] = read[p].then(|| {
            kept += 1;
            kept - 1
        });
    }
    let renumber = |s: &mut Site| {
        if let Site::Point(p) = s {
            *p = new_index[*p].expect("a point that is read is kept");
        }
    };
    if let Some(c) = &mut m.constraints {
        for co in &mut c.coincide {
            renumber(&mut co.a);
            if let Target::Site(b) = &mut co.b {
                renumber(b);
            }
        }
        c.velocity.iter_mut().for_each(|v| renumber(&mut v.point));
    }
    m.frames_of_interest.iter_mut().for_each(|f| renumber(&mut f.point));
    for f in &mut m.forces {
        if let Application::Point(Placement { from: Some(site), .. }) = &mut f.at {
            renumber(site);
        }
    }
    m.placement_order.retain(|s| !matches!(s, Site::Point(p) if new_index[*p].is_none()));
    m.placement_order.iter_mut().for_each(renumber);
    let mut k = 0;
    m.points.retain(|_| {
        k += 1;
        new_index[k - 1].is_some()
    });
}

/// P − C = −R u/|u| − ρ n with u = n − (n·e) e (n made unit), inertial components.
fn contact_offset(a: &[[Expr; 3]; 3], r: &Rolling) -> Vec3 {
    let axis = r.axis.index();
    let e: Vec3 = std::array::from_fn(|i| a[i][axis].clone());
    let squares: Vec<Expr> = r.normal.iter().map(|x| mul(vec![x.clone(), x.clone()])).collect();
    let unit = crate::cas::expand(&crate::cas::to_atom(&add(squares.clone()))) == symbolica::atom::Atom::num(1);
    let n: Vec3 = if unit {
        r.normal.clone()
    } else {
        let inv = Expr::Pow(Box::new(add(squares)), Box::new(Expr::Num(-1, 2)));
        std::array::from_fn(|i| mul(vec![r.normal[i].clone(), inv.clone()]))
    };
    let s = add((0..3).map(|i| mul(vec![n[i].clone(), e[i].clone()])).collect());
    let width2 = add(vec![Expr::int(1), mul(vec![Expr::int(-1), s.clone(), s.clone()])]);
    let inv_width = Expr::Pow(Box::new(width2), Box::new(Expr::Num(-1, 2)));
    std::array::from_fn(|i| {
        let u = add(vec![n[i].clone(), mul(vec![Expr::int(-1), s.clone(), e[i].clone()])]);
        add(vec![
            mul(vec![Expr::int(-1), r.radius.clone(), inv_width.clone(), u]),
            mul(vec![Expr::int(-1), r.tube.clone(), n[i].clone()]),
        ])
    })
}

fn add(terms: Vec<Expr>) -> Expr {
    Expr::Add(terms)
}

fn mul(factors: Vec<Expr>) -> Expr {
    Expr::Mul(factors)
}
