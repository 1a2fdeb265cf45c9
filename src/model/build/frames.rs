//! Frames: elementary rotations, small angles, matrices, and their parent order.

use super::*;

impl Builder {
    pub(super) fn frames(&mut self, f: &Fields) -> Vec<Frame> {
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

    pub(super) fn orientation(&mut self, ff: &Fields, path: &str) -> Option<Orientation> {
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

    pub(super) fn rotation(&mut self, j: &Json, path: &str, small_angles: bool) -> Option<Orientation> {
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

    pub(super) fn matrix(&mut self, j: &Json, path: &str) -> Option<[[Expr; 3]; 3]> {
        let rows = self.r.array(j, path, Some(3))?;
        let rows: Vec<Vec3> = rows
            .iter()
            .enumerate()
            .filter_map(|(i, row)| self.vec3(row, &index_path(path, i), Scope::Geometry))
            .collect();
        rows.try_into().ok()
    }

    /// Parents before children; a cycle is a problem.
    pub(super) fn order_frames(
        &mut self,
        read: Vec<(String, Option<String>, Option<Orientation>)>,
        names: &[&str],
    ) -> Vec<Frame> {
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
}
