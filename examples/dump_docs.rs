//! Writes the emitter input (`emit::ir::Doc`) of every example model as JSON into a
//! directory, for developing emitters without the computer algebra.
fn main() {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "target/docs".into()));
    std::fs::create_dir_all(&out).unwrap();
    let mut files: Vec<_> = std::fs::read_dir("examples/models").unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    for f in files {
        let m = eomgen::model::load(&f).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
        let doc = eomgen::emit::ir::doc(&d);
        let path = out.join(f.file_name().unwrap());
        std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
        eprintln!("wrote {}", path.display());
    }
}
