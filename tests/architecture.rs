//! The stage modules form a pipeline (model → kinematics → energy → lagrange →
//! linearize → state_space → emit): no module imports one that imports it back,
//! directly or through others, and the stage modules write no JSON (that is the
//! emitters' job, in `emit`). The check reads `src/` as text; it needs no Symbolica.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module → the top-level modules its code names as `crate::<module>`.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(&src).unwrap();
            let top = rel.iter().next().unwrap().to_string_lossy().trim_end_matches(".rs").to_string();
            // The crate root, the builder for build scripts (a driver like `derive` in
            // the root) and the binary sit above the stages.
            if top == "lib" || top == "generator" || top == "main" || top == "cli" {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for line in text.lines() {
                let code = line.split("//").next().unwrap();
                for (i, _) in code.match_indices("crate::") {
                    let name: String =
                        code[i + 7..].chars().take_while(|c| c.is_ascii_lowercase() || *c == '_').collect();
                    if !name.is_empty() && name != top {
                        out.entry(top.clone()).or_default().insert(name);
                    }
                }
            }
        }
    }
    out
}

/// A path a → … → a through the import graph, if there is one.
fn cycle_through(g: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    let mut stack = vec![(start.to_string(), vec![start.to_string()])];
    let mut seen = BTreeSet::new();
    while let Some((m, path)) = stack.pop() {
        for next in g.get(&m).into_iter().flatten() {
            if next == start {
                let mut p = path.clone();
                p.push(next.clone());
                return Some(p);
            }
            if seen.insert(next.clone()) {
                let mut p = path.clone();
                p.push(next.clone());
                stack.push((next.clone(), p));
            }
        }
    }
    None
}

#[test]
fn no_module_imports_itself_back() {
    let g = imports();
    assert!(g.contains_key("kinematics") && g["lagrange"].contains("energy"), "the scan found the imports: {g:?}");
    let cycles: Vec<String> = g.keys().filter_map(|m| cycle_through(&g, m)).map(|p| p.join(" → ")).collect();
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn only_the_emitters_write_json() {
    let g = imports();
    let writers: Vec<&String> =
        g.iter().filter(|(m, deps)| *m != "emit" && deps.contains("emit")).map(|(m, _)| m).collect();
    assert!(writers.is_empty(), "stage modules that import `emit`: {writers:?}");
}
