//! Writing generated files atomically and only when their content changes, so that
//! a failed run never leaves a half-written file and an unchanged output keeps its
//! modification time (build scripts and `make` then see nothing new).

use std::io::Write;
use std::path::Path;

/// What happened to the file.
#[derive(Debug, PartialEq, Eq, Clone, Copy)]
pub enum Written {
    /// The file was created or replaced.
    Changed,
    /// It already had this content and was left alone.
    Unchanged,
}

/// Writes `content` to `path` unless the file already holds it: into a temporary file
/// beside `path`, synced, then renamed over it.
pub fn if_changed(path: &Path, content: &str) -> std::io::Result<Written> {
    if std::fs::read(path).is_ok_and(|old| old == content.as_bytes()) {
        return Ok(Written::Unchanged);
    }
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.eomgen-{}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(content.as_bytes()).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| Written::Changed)
}
