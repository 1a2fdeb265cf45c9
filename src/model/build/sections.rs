//! Generalized forces, the linearization reference, outputs and LaTeX names.

use super::*;

impl Builder {
    pub(super) fn generalized_forces(&mut self, f: &Fields, dof: usize) -> Option<Vec<Expr>> {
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

    pub(super) fn linearize(&mut self, f: &Fields, coordinates: &[String], inputs: &[String]) -> Option<Linearize> {
        let lf = self.r.object(f.get("linearize")?, "linearize", &["point", "inputs"], &["point"])?;
        let point = self.reference(&lf, "point", coordinates, "coordinate", true)?;
        let inputs = match lf.get("inputs") {
            None => vec![Expr::int(0); inputs.len()],
            Some(_) => self.reference(&lf, "inputs", inputs, "input", false)?,
        };
        Some(Linearize { point, inputs })
    }

    pub(super) fn reference(
        &mut self,
        lf: &Fields,
        field: &str,
        names: &[String],
        what: &str,
        all: bool,
    ) -> Option<Vec<Expr>> {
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

    pub(super) fn outputs(&mut self, f: &Fields) -> Vec<(String, Expr)> {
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

    pub(super) fn latex(&mut self, f: &Fields) -> Vec<(String, String)> {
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
