//! Outputs are byte-identical whatever else the process did before. Symbolica orders
//! operands by the creation order of symbols; eomgen puts its own canonical order on
//! every output. This binary first runs the CLI on every example (fresh processes),
//! and only after those children have exited derives the same models in-process,
//! after creating all their symbols in reverse order.

use std::process::Command;

const FORMATS: [(&str, &str); 3] = [("json", "json"), ("rust", "rs"), ("latex", "tex")];

fn example_files() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let mut v: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn outputs_do_not_depend_on_symbol_creation_order_or_process() {
    let dir = std::env::temp_dir().join(format!("eomgen-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut expected = Vec::new();
    for file in example_files() {
        for (emit, ext) in FORMATS {
            let out = dir.join(format!("{}.{ext}", file.file_stem().unwrap().to_string_lossy()));
            let o = Command::new(env!("CARGO_BIN_EXE_eomgen"))
                .args(["derive", file.to_str().unwrap(), "--emit", emit, "-o", out.to_str().unwrap()])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            expected.push((file.clone(), emit, std::fs::read_to_string(&out).unwrap()));
        }
    }
    // Now in this process: every name of every model created in reverse order first.
    let models: Vec<_> = example_files().iter().map(|f| eomgen::model::load(f).unwrap()).collect();
    let mut names: Vec<String> = models
        .iter()
        .flat_map(|m| {
            let mut v: Vec<String> =
                m.coordinates.iter().flat_map(|q| [q.clone(), format!("{q}_dot"), format!("{q}_ddot")]).collect();
            v.extend(m.parameters.iter().map(|(p, _)| p.clone()));
            v.extend(m.inputs.iter().cloned());
            v
        })
        .collect();
    names.sort();
    for n in names.iter().rev() {
        let _ = eomgen::cas::var(n);
    }
    for (file, emit, text) in expected {
        let m = eomgen::model::load(&file).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
        let doc = eomgen::emit::ir::doc(&d);
        let again = match emit {
            "json" => eomgen::emit::json::to_string(&d),
            "rust" => eomgen::emit::rust::module(&doc, env!("CARGO_PKG_VERSION")),
            _ => eomgen::emit::latex::latex(&doc, &eomgen::emit::latex::LatexOptions::default()),
        };
        if again != text {
            let mine = dir.join(format!("in-process-{}.{emit}", file.file_stem().unwrap().to_string_lossy()));
            std::fs::write(&mine, &again).unwrap();
            panic!("{} --emit {emit}: the in-process output {} differs from the CLI's", file.display(), mine.display());
        }
    }
}
