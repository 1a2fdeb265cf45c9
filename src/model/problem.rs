//! Problems found in a model: where (a JSON path), what, and how to fix it.

use std::fmt;

/// One problem in a model file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// JSON path of the offending field, e.g. `bodies[1].position[2]`; empty for the root.
    pub path: String,
    /// What is wrong, one line, no trailing period.
    pub message: String,
    /// How to fix it, if there is something useful to say.
    pub hint: Option<String>,
}

impl Problem {
    /// A problem at `path`.
    pub fn new(path: &str, message: impl Into<String>) -> Problem {
        Problem { path: path.to_string(), message: message.into(), hint: None }
    }

    /// The same problem with a hint line.
    pub fn hint(mut self, hint: impl Into<String>) -> Problem {
        self.hint = Some(hint.into());
        self
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)?;
        } else {
            write!(f, "`{}`: {}", self.path, self.message)?;
        }
        if let Some(h) = &self.hint {
            write!(f, "\n  hint: {h}")?;
        }
        Ok(())
    }
}

/// The known name closest to `name` (edit distance at most 3 and less than its length).
pub fn nearest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    known
        .into_iter()
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d < name.chars().count() && *d <= (name.chars().count() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut prev = row[0];
        row[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let next = (row[j] + 1).min(row[j - 1] + 1).min(prev + cost);
            prev = row[j];
            row[j] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_field() {
        assert_eq!(nearest("coordinate", ["coordinates", "bodies"]), Some("coordinates"));
        assert_eq!(nearest("masss", ["mass", "name"]), Some("mass"));
        assert_eq!(nearest("zzzzzz", ["mass", "name"]), None);
        assert_eq!(nearest("x", ["m"]), None);
        assert_eq!(nearest("phi", ["psi"]), Some("psi"));
    }

    #[test]
    fn display_with_hint() {
        let p = Problem::new("bodies[0].mass", "unknown symbol `M`").hint("declare it");
        assert_eq!(p.to_string(), "`bodies[0].mass`: unknown symbol `M`\n  hint: declare it");
    }
}
