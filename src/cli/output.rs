//! Writing generated files: never over the model file, atomically and only when the
//! content changes ([`eomgen::write::if_changed`]).

use std::path::Path;

pub use eomgen::write::Written;

/// Writes `content` to `path` atomically; refuses to overwrite `model`.
pub fn write(path: &Path, content: &str, model: &Path) -> Result<Written, String> {
    if same_file(path, model) {
        return Err(format!(
            "refusing to overwrite the model file `{}`\n  hint: choose another output path with `-o`",
            path.display()
        ));
    }
    eomgen::write::if_changed(path, content).map_err(|e| {
        format!("cannot write `{}`: {e}\n  hint: check that the directory exists and is writable", path.display())
    })
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
