//! Writing generated files: atomically (a temporary file beside the target, then a
//! rename), never over the model file, and only when the content changes.

use std::io::Write;
use std::path::Path;

/// What happened to the output file.
#[derive(Debug, PartialEq, Eq)]
pub enum Written {
    /// The file was created or replaced.
    Changed,
    /// It already had this content.
    Unchanged,
}

/// Writes `content` to `path` atomically; refuses to overwrite `model`.
pub fn write(path: &Path, content: &str, model: &Path) -> Result<Written, String> {
    if same_file(path, model) {
        return Err(format!(
            "refusing to overwrite the model file `{}`\n  hint: choose another output path with `-o`",
            path.display()
        ));
    }
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(Written::Unchanged);
    }
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.eomgen-{}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(content.as_bytes()).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    result.map(|()| Written::Changed).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write `{}`: {e}\n  hint: check that the directory exists and is writable", path.display())
    })
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
