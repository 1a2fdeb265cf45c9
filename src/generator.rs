//! The builder for build scripts: a model (a file or a [`Model`] built in memory), the
//! options of a derivation, and one call per output.
//!
//! ```no_run
//! // build.rs
//! use eomgen::{Form, Generator, Method};
//!
//! fn main() -> Result<(), eomgen::Error> {
//!     let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
//!     let model = std::path::Path::new("models/pendulum.json");
//!     println!("cargo:rerun-if-changed={}", model.display());
//!     let g = Generator::new(model).form(Form::Expanded).method(Method::Lagrange);
//!     g.emit_rust(&out)?; // OUT_DIR/pendulum.rs
//!     g.emit_latex(&out)?; // OUT_DIR/pendulum.tex
//!     Ok(())
//! }
//! ```
//!
//! Each output is the same file, byte for byte, that `eomgen derive --emit ...` writes
//! with the same options; it is written atomically and only when its content changes
//! ([`crate::generate_rust`] does the same), so an unchanged model leaves the file's
//! modification time alone. The model is derived at the first `emit_*` call and the
//! derivation reused by the next ones that need the same of it: the Rust output and a
//! LaTeX fragment leave out K_rq, which the JSON output and the LaTeX kinematics read,
//! as the CLI does, so mixing the two kinds derives twice.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use crate::emit::latex::LatexOptions;
use crate::{derive, emit, model, write, Derivation, Error, Form, Method, Model, Options};

/// Where a [`Generator`] takes its model from.
#[derive(Clone, Debug)]
pub enum Source {
    /// A model file (JSON, format eomgen/1), read at the first `emit_*` call.
    File(PathBuf),
    /// A model already read or built in memory.
    Model(Box<Model>),
}

impl From<&Path> for Source {
    fn from(p: &Path) -> Source {
        Source::File(p.to_path_buf())
    }
}

impl From<PathBuf> for Source {
    fn from(p: PathBuf) -> Source {
        Source::File(p)
    }
}

impl From<&PathBuf> for Source {
    fn from(p: &PathBuf) -> Source {
        Source::File(p.clone())
    }
}

impl From<Model> for Source {
    fn from(m: Model) -> Source {
        Source::Model(Box::new(m))
    }
}

/// A derivation to emit: `Generator::new(model).form(..).method(..).emit_rust(out_dir)?`.
///
/// The options are those of `eomgen derive`: [`form`](Generator::form) (`--form`),
/// [`method`](Generator::method) (`--method`), [`dt`](Generator::dt) (`--dt`) and, for
/// the LaTeX output, [`standalone`](Generator::standalone) (`--standalone`) and
/// [`kinematics`](Generator::kinematics) (`--kinematics`). Each `emit_*` writes
/// `out_dir/<model name>.<ext>` and returns that path.
#[derive(Debug)]
pub struct Generator {
    source: Source,
    options: Options,
    latex: LatexOptions,
    /// The derivation of the first `emit_*` call, and whether it kept K_rq.
    derived: RefCell<Option<(bool, Derivation)>>,
}

impl Generator {
    /// A generator for a model file or a [`Model`], with the default options (the
    /// CLI's: `--form auto --method lagrange`, no `--dt`, a LaTeX fragment).
    pub fn new(model: impl Into<Source>) -> Generator {
        Generator {
            source: model.into(),
            options: Options::default(),
            latex: LatexOptions::default(),
            derived: RefCell::new(None),
        }
    }

    /// Fully expanded expressions, named intermediates, or the choice by the model
    /// ([`Form::Auto`], the default).
    pub fn form(mut self, form: Form) -> Generator {
        self.options.form = form;
        self.changed()
    }

    /// Lagrange's equations (the default) or the Newton–Euler projection for M and h.
    pub fn method(mut self, method: Method) -> Generator {
        self.options.method = method;
        self.changed()
    }

    /// A time step for the discrete-time matrices A_dis, B_dis of the JSON output (of a
    /// model with a `linearize` reference).
    pub fn dt(mut self, dt: f64) -> Generator {
        self.options.dt = Some(dt);
        self.changed()
    }

    /// The LaTeX output as a complete document rather than a fragment for `\input`.
    pub fn standalone(mut self, yes: bool) -> Generator {
        self.latex.standalone = yes;
        self
    }

    /// The LaTeX output with the kinematics of every body (positions, J_rq, K_rq, ...).
    pub fn kinematics(mut self, yes: bool) -> Generator {
        self.latex.kinematics = yes;
        self
    }

    /// Derives the model and writes its Rust module (only dependency nalgebra) to
    /// `out_dir/<model name>.rs`, as `eomgen derive --emit rust` does.
    pub fn emit_rust(&self, out_dir: &Path) -> Result<PathBuf, Error> {
        self.emit(out_dir, "rs", false, |d| {
            emit::rust::module(&emit::ir::doc_for(d, emit::ir::Reader::Rust), env!("CARGO_PKG_VERSION"))
        })
    }

    /// Derives the model and writes its LaTeX (a fragment, or a document with
    /// [`standalone`](Generator::standalone)) to `out_dir/<model name>.tex`, as
    /// `eomgen derive --emit latex` does.
    pub fn emit_latex(&self, out_dir: &Path) -> Result<PathBuf, Error> {
        self.emit(out_dir, "tex", self.latex.kinematics, |d| emit::latex::latex(&emit::ir::doc(d), &self.latex))
    }

    /// Derives the model and writes the JSON document of `docs/MODEL_FORMAT.md` to
    /// `out_dir/<model name>.json`, as `eomgen derive --emit json` does.
    pub fn emit_json(&self, out_dir: &Path) -> Result<PathBuf, Error> {
        self.emit(out_dir, "json", true, emit::json::to_string)
    }

    /// The derivation behind the outputs (with K_rq), for what the emitters do not
    /// cover: its [`warnings`](Derivation::warnings) (a singular M, unused
    /// coordinates), the numeric analysis, the frequency response ([`crate::frf`]).
    pub fn derivation(&self) -> Result<Derivation, Error> {
        self.with_derivation(true, |d| d.clone())
    }

    /// A changed option: the cached derivation no longer applies.
    fn changed(self) -> Generator {
        self.derived.replace(None);
        self
    }

    fn emit(
        &self,
        out_dir: &Path,
        ext: &str,
        k_matrix: bool,
        text: impl Fn(&Derivation) -> String,
    ) -> Result<PathBuf, Error> {
        let (name, code) = self.with_derivation(k_matrix, |d| (d.model.name.clone(), text(d)))?;
        let path = out_dir.join(format!("{name}.{ext}"));
        write::if_changed(&path, &code).map_err(|source| Error::Write { path: path.clone(), source })?;
        Ok(path)
    }

    /// Runs `f` on the derivation, derived now unless the last one was derived alike:
    /// K_rq (read only by the JSON output and the LaTeX kinematics) is left out when not
    /// needed, as the CLI does.
    fn with_derivation<T>(&self, k_matrix: bool, f: impl FnOnce(&Derivation) -> T) -> Result<T, Error> {
        let fits = matches!(&*self.derived.borrow(), Some((kept, _)) if *kept == k_matrix);
        if !fits {
            crate::license::from_env()?;
            let m = match &self.source {
                Source::File(p) => model::load(p)?,
                Source::Model(m) => (**m).clone(),
            };
            let options = Options { skip_k_matrix: !k_matrix, ..self.options.clone() };
            self.derived.replace(Some((k_matrix, derive(m, &options)?)));
        }
        let cache = self.derived.borrow();
        Ok(f(&cache.as_ref().expect("derived above").1))
    }
}
