//! Walking the JSON tree with paths, collecting every problem instead of stopping.

use super::json::Json;
use super::problem::{nearest, Problem};
use crate::expr::Expr;
use crate::parser;

/// `a.b`, or `b` at the root.
pub fn field_path(path: &str, field: &str) -> String {
    if path.is_empty() {
        field.to_string()
    } else {
        format!("{path}.{field}")
    }
}

/// `a[i]`.
pub fn index_path(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

/// The members of an object whose fields were checked against a list.
pub struct Fields<'a> {
    members: &'a [(String, Json)],
    path: String,
}

impl<'a> Fields<'a> {
    /// The value of a field, if present.
    pub fn get(&self, name: &str) -> Option<&'a Json> {
        self.members.iter().find(|(k, _)| k == name).map(|(_, v)| v)
    }

    /// The path of a field of this object.
    pub fn path(&self, name: &str) -> String {
        field_path(&self.path, name)
    }
}

/// Collects problems while reading.
#[derive(Default)]
pub struct Reader {
    /// Every problem found so far, in reading order.
    pub problems: Vec<Problem>,
}

impl Reader {
    /// Records a problem.
    pub fn push(&mut self, p: Problem) {
        self.problems.push(p);
    }

    fn type_error(&mut self, j: &Json, path: &str, expected: &str) {
        let mut p = Problem::new(path, format!("expected {expected}, found {}", j.type_name()));
        if expected.starts_with("an expression") && matches!(j, Json::Number(_)) {
            p = p.hint("write expressions as JSON strings, e.g. \"0.5\"");
        }
        self.push(p);
    }

    /// An object with the given fields; unknown fields and missing required ones are problems.
    pub fn object<'a>(&mut self, j: &'a Json, path: &str, fields: &[&str], required: &[&str]) -> Option<Fields<'a>> {
        let Json::Object(members) = j else {
            self.type_error(j, path, "an object");
            return None;
        };
        for (k, _) in members {
            if !fields.contains(&k.as_str()) {
                let mut p = Problem::new(&field_path(path, k), format!("unknown field `{k}`"));
                p = match nearest(k, fields.iter().copied()) {
                    Some(n) => p.hint(format!("did you mean `{n}`?")),
                    None => p.hint(format!("the fields here are {}", list(fields))),
                };
                self.push(p);
            }
        }
        for r in required {
            if !members.iter().any(|(k, _)| k == r) {
                let p = Problem::new(path, format!("missing required field `{r}`"));
                let p = if path.is_empty() { p.hint("every model has `name`, `coordinates` and `bodies`") } else { p };
                self.push(p);
            }
        }
        Some(Fields { members, path: path.to_string() })
    }

    /// The members of an object with free keys (a name table).
    pub fn table<'a>(&mut self, j: &'a Json, path: &str) -> Option<&'a [(String, Json)]> {
        match j {
            Json::Object(m) => Some(m),
            _ => {
                self.type_error(j, path, "an object");
                None
            }
        }
    }

    /// A string.
    pub fn string<'a>(&mut self, j: &'a Json, path: &str) -> Option<&'a str> {
        match j {
            Json::String(s) => Some(s),
            _ => {
                self.type_error(j, path, "a string");
                None
            }
        }
    }

    /// A boolean.
    pub fn boolean(&mut self, j: &Json, path: &str) -> Option<bool> {
        match j {
            Json::Bool(b) => Some(*b),
            _ => {
                self.type_error(j, path, "a boolean");
                None
            }
        }
    }

    /// A finite number.
    pub fn number(&mut self, j: &Json, path: &str) -> Option<f64> {
        match j {
            Json::Number(x) => Some(*x),
            _ => {
                self.type_error(j, path, "a number");
                None
            }
        }
    }

    /// An array, optionally of a fixed length.
    pub fn array<'a>(&mut self, j: &'a Json, path: &str, len: Option<usize>) -> Option<&'a [Json]> {
        let Json::Array(items) = j else {
            let what = len.map_or("an array".to_string(), |n| format!("an array of {n}"));
            self.type_error(j, path, &what);
            return None;
        };
        if let Some(n) = len {
            if items.len() != n {
                self.push(Problem::new(path, format!("expected {n} entries, found {}", items.len())));
                return None;
            }
        }
        Some(items)
    }

    /// An expression string, parsed.
    pub fn expr(&mut self, j: &Json, path: &str) -> Option<Expr> {
        let Json::String(s) = j else {
            self.type_error(j, path, "an expression (a JSON string)");
            return None;
        };
        match parser::parse(s) {
            Ok(e) => Some(e),
            Err(e) => {
                let msg = format!("cannot parse `{s}`: {} (column {})", e.message, e.column);
                self.push(Problem::new(path, msg));
                None
            }
        }
    }

    /// A list of expressions (one expression alone is accepted where the format allows it).
    pub fn expr_list(&mut self, j: &Json, path: &str) -> Vec<(String, Expr)> {
        match j {
            Json::Array(items) => items
                .iter()
                .enumerate()
                .filter_map(|(i, x)| {
                    let p = index_path(path, i);
                    self.expr(x, &p).map(|e| (p, e))
                })
                .collect(),
            _ => self.expr(j, path).map(|e| vec![(path.to_string(), e)]).unwrap_or_default(),
        }
    }

    /// Exactly three expressions (a vector in components).
    pub fn vec3(&mut self, j: &Json, path: &str) -> Option<Vec<(String, Expr)>> {
        let items = self.array(j, path, Some(3))?;
        let out: Vec<_> = items
            .iter()
            .enumerate()
            .filter_map(|(i, x)| {
                let p = index_path(path, i);
                self.expr(x, &p).map(|e| (p, e))
            })
            .collect();
        (out.len() == 3).then_some(out)
    }
}

/// `a`, `b`, `c` as "`a`, `b`, `c`".
pub fn list(names: &[&str]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// Whether `s` matches `[A-Za-z_][A-Za-z0-9_]*`.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
