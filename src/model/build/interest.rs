//! `frames_of_interest` and `limits` (MODEL_FORMAT "Addition (round 3)").

use super::*;

/// What a limit entry may hold.
const LIMIT_FIELDS: [&str; 4] = ["lower", "upper", "velocity", "effort"];

impl Builder {
    /// `frames_of_interest`: each a frame and a point (or body), optionally a wrench.
    pub(super) fn frames_of_interest(&mut self, f: &Fields, frames: &[&str], lookup: &Lookup) -> Vec<FrameOfInterest> {
        let Some(members) = f.get("frames_of_interest").and_then(|j| self.r.table(j, "frames_of_interest")) else {
            return vec![];
        };
        let mut out = Vec::new();
        for (name, v) in members {
            let path = field_path("frames_of_interest", name);
            if !is_identifier(name) {
                self.r.push(
                    Problem::new(&path, format!("`{name}` is not an identifier"))
                        .hint("name a frame of interest with letters, digits and `_`, e.g. `tool`"),
                );
            }
            let Some(ff) = self.r.object(v, &path, &["frame", "point", "wrench"], &["frame", "point"]) else {
                continue;
            };
            let frame = ff.get("frame").and_then(|x| self.r.string(x, &ff.path("frame"))).and_then(|fr| {
                let i = frames.iter().position(|n| *n == fr);
                if i.is_none() {
                    self.unknown_name(&ff.path("frame"), "frame", fr, frames);
                }
                i
            });
            let point = ff.get("point").and_then(|x| self.r.string(x, &ff.path("point"))).and_then(|p| {
                let s = lookup.site(p);
                if s.is_none() {
                    let known: Vec<&str> = lookup.points.iter().chain(lookup.bodies).map(String::as_str).collect();
                    self.unknown_name(&ff.path("point"), "point or body", p, &known);
                }
                s
            });
            let wrench = ff.get("wrench").and_then(|w| self.wrench(w, &ff.path("wrench")));
            let wrench_ok = ff.get("wrench").is_none() || wrench.is_some();
            if let (Some(frame), Some(point), true) = (frame, point, wrench_ok) {
                out.push(FrameOfInterest { name: name.clone(), frame, point, wrench });
            }
        }
        out
    }

    /// A wrench: six expressions, force then moment, inertial components.
    fn wrench(&mut self, j: &Json, path: &str) -> Option<[Expr; 6]> {
        let hint = "a wrench is 6 expressions, the force then the moment in inertial components, e.g. [\"fx\", \"fy\", \"fz\", \"mx\", \"my\", \"mz\"]";
        let items = match j {
            Json::Array(items) if items.len() == 6 => items,
            Json::Array(items) => {
                self.r.push(Problem::new(path, format!("expected 6 expressions, found {}", items.len())).hint(hint));
                return None;
            }
            _ => {
                self.r.push(Problem::new(path, format!("expected 6 expressions, found {}", j.type_name())).hint(hint));
                return None;
            }
        };
        let v: Vec<Expr> =
            items.iter().enumerate().filter_map(|(i, x)| self.ex(x, &index_path(path, i), Scope::Forcing)).collect();
        v.try_into().ok()
    }

    /// `limits`: per coordinate, each of lower, upper, velocity, effort optional.
    pub(super) fn limits(&mut self, f: &Fields, coordinates: &[String]) -> Vec<Limit> {
        let Some(members) = f.get("limits").and_then(|j| self.r.table(j, "limits")) else { return vec![] };
        let known: Vec<&str> = coordinates.iter().map(String::as_str).collect();
        let mut out = Vec::new();
        for (q, v) in members {
            let path = field_path("limits", q);
            let Some(coordinate) = coordinates.iter().position(|c| c == q) else {
                self.unknown_name(&path, "coordinate", q, &known);
                continue;
            };
            let Some(lf) = self.r.object(v, &path, &LIMIT_FIELDS, &[]) else { continue };
            let get = |b: &mut Builder, k: &str| lf.get(k).and_then(|x| b.ex(x, &lf.path(k), Scope::Constant));
            let (lower, upper) = (get(self, "lower"), get(self, "upper"));
            let (velocity, effort) = (get(self, "velocity"), get(self, "effort"));
            out.push(Limit { coordinate, lower, upper, velocity, effort });
        }
        out
    }
}
