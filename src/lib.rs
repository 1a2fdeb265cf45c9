//! eomgen: symbolic equations of motion from a JSON mechanism model.
//!
//! A model names generalized coordinates, bodies (positions as functions of the
//! coordinates and time, masses, inertia tensors, orientations as elementary rotations),
//! gravity, springs, dampers and applied loads. eomgen derives the kinematics, the
//! energies, Lagrange's equations `M(q) q̈ + h(q, q̇, t) = Q` and the linear model about a
//! reference, and writes them as JSON, as a Rust module (only dependency nalgebra) or as
//! LaTeX. The model format is `docs/MODEL_FORMAT.md` in the package.
//!
//! The pipeline follows the lecture notes *Machine Dynamics and System Dynamics*
//! (chapters 2–5), one module per stage, one type per stage output:
//!
//! [`model`] ([`Model`]) → [`kinematics`] (`Kinematics`: J_rq, K_rq, A_IK, ω) →
//! [`energy`] (`Energies`: T, V, D, Q) → [`lagrange`] (`Eom`: M q̈ + h = Q) →
//! [`linearize`] (`Linearized`: M, C, G, K, N, F, A, B) → [`state_space`] (`Numeric`:
//! poles, modes, discrete time) → [`emit`] (JSON, Rust, LaTeX). [`derive()`] runs them all.
//!
//! # In a build script
//!
//! Generate the Rust module of a model at build time, with the derivation and the
//! emitters only (no command line, plots, integrator or URDF importer):
//!
//! ```toml
//! [build-dependencies]
//! eomgen = { version = "0.1", default-features = false }
//!
//! [dependencies]
//! nalgebra = "0.33"
//! ```
//!
//! ```no_run
//! // build.rs
//! use std::path::{Path, PathBuf};
//!
//! fn main() {
//!     let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
//!     let model = Path::new("models/pendulum.json");
//!     println!("cargo:rerun-if-changed={}", model.display());
//!     let g = eomgen::Generator::new(model).form(eomgen::Form::Expanded);
//!     if let Err(e) = g.emit_rust(&out) {
//!         panic!("eomgen: {e}"); // every problem of the model, with its JSON path
//!     }
//! }
//! ```
//!
//! and in the crate, `mod pendulum { include!(concat!(env!("OUT_DIR"), "/pendulum.rs")); }`
//! gives `pendulum::mass_matrix`, `pendulum::rhs`, `pendulum::Params` and the rest.
//! [`Generator`] also writes the LaTeX and JSON outputs, takes a [`Model`] built in
//! memory, and sets the form and method of the derivation; each output is byte for byte
//! what `eomgen derive` writes, written only when it changes.
//!
//! **One Symbolica process at a time.** Without a licence key Symbolica runs as a
//! restricted instance, limited to one Symbolica thread per user: a second process
//! that uses it while the first runs aborts ("Cannot start another restricted Symbolica
//! thread..."). Two build scripts running eomgen at once (two crates of one workspace
//! built in parallel), or rust-analyzer's build of the script while cargo builds, abort
//! one of them. Build such crates with `cargo build -j 1`, or have one build script
//! generate for all of them, or set a licence key (hobbyist keys are free:
//! <https://symbolica.io/license/>) in the environment as `SYMBOLICA_LICENSE`:
//! [`Generator`] and the CLI pass it to Symbolica first ([`license::from_env`]). Tests
//! that call eomgen need one test thread (`RUST_TEST_THREADS=1`). At its first call
//! Symbolica prints a licence banner on standard output, which cargo keeps in the build
//! script's output.
//!
//! # In memory
//!
//! ```
//! let model = eomgen::model::from_str(r#"{
//!     "name": "pendulum", "coordinates": ["phi"], "parameters": {"m": 1, "l": 1, "g": 9.81},
//!     "bodies": [{"name": "bob", "mass": "m", "position": ["l*sin(phi)", "0", "-l*cos(phi)"]}],
//!     "gravity": ["0", "0", "-g"]
//! }"#).unwrap();
//! let d = eomgen::derive(model, &eomgen::Options::default()).unwrap();
//! // The JSON document, every expression a string in the model's own syntax.
//! let doc = eomgen::emit::json::document(&d);
//! assert_eq!(doc["eom"]["mass_matrix"][0][0], "l^2*m");
//! assert_eq!(doc["eom"]["h"][0], "g*l*m*sin(phi)");
//! ```
//!
//! # Features
//!
//! | feature | what it adds | crates |
//! |---|---|---|
//! | `cli` | the `eomgen` binary, with `plots`, `simulate` and `urdf` | clap |
//! | `plots` | SVG plots of poles, modes, Bode diagrams and trajectories; [`sweep::plot`] | plotters |
//! | `simulate` | `simulate`: the nonlinear equations integrated (Dormand–Prince) | ode_solvers |
//! | `urdf` | `import::urdf`: robots from URDF | urdf-rs, xml-rs |
//!
//! All four are on by default; `default-features = false` leaves the derivation, the
//! numeric analysis, sweeps, the frequency response and the three emitters.
//!
//! # Symbolica
//!
//! eomgen uses [Symbolica](https://symbolica.io) for its computer algebra. Symbolica is
//! source-available, not open source: **eomgen's licence does not include any right to
//! run Symbolica**; Symbolica's own licence governs that, see
//! <https://symbolica.io/license/>.
#![warn(missing_docs)]
// Matrix code indexes rows and columns by number, as the formulas do.
#![allow(clippy::needless_range_loop)]

// The API: the pipeline's stages (see above for their order), the emitters, the
// numeric analyses and the importers.
pub mod constraints;
pub mod emit;
pub mod energy;
pub mod equilibrium;
pub mod eval;
pub mod evaluator;
pub mod expr;
pub mod frf;
pub mod generator;
pub mod generators;
#[cfg(feature = "urdf")]
pub mod import;
pub mod kinematics;
pub mod lagrange;
pub mod license;
pub mod linearize;
pub mod model;
#[cfg(feature = "simulate")]
pub mod simulate;
pub mod state_space;
pub mod sweep;

// Internals: public for the tests, benches and examples of this repository only; not
// part of the API and not documented.
#[doc(hidden)]
pub mod cas;
#[doc(hidden)]
pub mod diagnostics;
#[doc(hidden)]
pub mod intermediates;
#[doc(hidden)]
pub mod linalg;
#[doc(hidden)]
pub mod parser;
#[cfg(feature = "plots")]
#[doc(hidden)]
pub mod plot;
#[doc(hidden)]
pub mod simplify;
#[doc(hidden)]
pub mod write;

pub use generator::Generator;
/// Whether a derivation keeps named intermediates ([`Options::form`]).
pub use intermediates::Form;
pub use model::{load, LoadError, Model};

use energy::Energies;
use kinematics::Kinematics;
use lagrange::Eom;
use linearize::Linearized;
use state_space::Numeric;

/// How M and h are derived.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Lagrange's equations of the second kind from T, V, D (notes 3.147).
    #[default]
    Lagrange,
    /// Newton–Euler equations projected with the Jacobians (the independent route).
    Projection,
}

/// Options of a derivation.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Lagrange or projection.
    pub method: Method,
    /// A time step for the discrete-time matrices.
    pub dt: Option<f64>,
    /// Fully expanded expressions or named intermediates ([`intermediates::Form`]).
    pub form: intermediates::Form,
    /// Leave out K_rq (`k_matrix`) in the intermediates form, where only the JSON
    /// output and the LaTeX kinematics section read it.
    pub skip_k_matrix: bool,
    /// A start guess for a static equilibrium, one value per coordinate
    /// ([`equilibrium::parse_guess`] reads one): [`derive()`] then searches it by
    /// Newton's method and fills [`Derivation::equilibrium`].
    pub equilibrium: Option<Vec<f64>>,
}

/// Everything derived from a model.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// The validated model.
    pub model: Model,
    /// Kinematics of every body and frame.
    pub kinematics: Kinematics,
    /// T, V, D, Q.
    pub energies: Energies,
    /// M(q) q̈ + h = Q.
    pub eom: Eom,
    /// The linear model, if the model has a `linearize` reference.
    pub linearized: Option<Linearized>,
    /// Numeric analysis of the linear model.
    pub numeric: Option<Numeric>,
    /// Degenerate mechanics found (singular M, unused coordinates).
    pub warnings: Vec<String>,
    /// A static equilibrium, when one was searched for ([`equilibrium::find`]).
    pub equilibrium: Option<equilibrium::Equilibrium>,
    /// The named intermediates that the kinematics, energies and equations of motion
    /// are written in, in order (empty in the expanded form).
    pub intermediates: Vec<(String, symbolica::atom::Atom)>,
    /// The reduced equations of a model with `constraints`.
    pub constraints: Option<constraints::Reduced>,
}

/// For build scripts: derives a model file with the default options and writes its
/// Rust module to `out_dir/<model name>.rs` (only when the content changes), prost-build
/// style; `Generator::new(model_file).emit_rust(out_dir)` with more options.
///
/// ```no_run
/// // build.rs
/// let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap());
/// eomgen::generate_rust(std::path::Path::new("models/pendulum.json"), &out).unwrap();
/// println!("cargo:rerun-if-changed=models/pendulum.json");
/// // lib.rs: include!(concat!(env!("OUT_DIR"), "/pendulum.rs"));
/// ```
pub fn generate_rust(model_file: &std::path::Path, out_dir: &std::path::Path) -> Result<std::path::PathBuf, Error> {
    Generator::new(model_file).emit_rust(out_dir)
}

/// Why [`derive()`] failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum DeriveError {
    /// A model that validates but cannot be derived as written.
    #[error("model `{model}` is inconsistent:{}", model::bullets(problems))]
    Inconsistent {
        /// The model's name.
        model: String,
        /// What is inconsistent, with JSON paths.
        problems: Vec<model::Problem>,
    },
    /// No static equilibrium from the guess of [`Options::equilibrium`].
    #[error("no static equilibrium: {0}")]
    Equilibrium(#[from] equilibrium::Error),
}

/// Why [`generate_rust`] or an output of [`Generator`] failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The model file could not be read or is not a valid model.
    #[error(transparent)]
    Load(#[from] model::LoadError),
    /// The model validates but cannot be derived.
    #[error(transparent)]
    Derive(#[from] DeriveError),
    /// Symbolica refused the licence key in `SYMBOLICA_LICENSE`.
    #[error(transparent)]
    License(#[from] license::LicenseError),
    /// An output file could not be written.
    #[error("cannot write `{}`: {source}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
}

/// Model expressions that are undefined for every value, such as `1/(x - x)`.
fn undefined_expressions(m: &Model) -> Vec<model::Problem> {
    let mut all: Vec<(String, &expr::Expr)> = Vec::new();
    for (i, b) in m.bodies.iter().enumerate() {
        all.push((format!("bodies[{i}].mass"), &b.mass));
        all.extend(b.position.offset.iter().enumerate().map(|(c, e)| (format!("bodies[{i}].position[{c}]"), e)));
    }
    all.extend(m.potential.iter().enumerate().map(|(i, e)| (format!("potential[{i}]"), e)));
    all.extend(m.dissipation.iter().enumerate().map(|(i, e)| (format!("dissipation[{i}]"), e)));
    for (i, f) in m.forces.iter().enumerate() {
        all.extend(f.force.iter().enumerate().map(|(c, e)| (format!("forces[{i}].force[{c}]"), e)));
    }
    if let Some(g) = &m.generalized_forces {
        all.extend(g.iter().enumerate().map(|(i, e)| (format!("generalized_forces[{i}]"), e)));
    }
    if let Some(l) = &m.linearize {
        all.extend(l.point.iter().zip(&m.coordinates).map(|(e, q)| (format!("linearize.point.{q}"), e)));
    }
    all.into_iter()
        .filter(|(_, e)| !cas::is_finite(&cas::to_atom(e)))
        .map(|(path, e)| {
            model::Problem::new(&path, format!("`{e}` is undefined (a division by zero or the like)"))
                .hint("write the expression so that it has a finite value")
        })
        .collect()
}

/// Runs the whole pipeline.
pub fn derive(model: Model, options: &Options) -> Result<Derivation, DeriveError> {
    derive_with_progress(model, options, &mut |_| {})
}

/// [`derive()`], telling `progress` the name of each stage as it starts (the CLI prints
/// them with their times).
pub fn derive_with_progress(
    model: Model,
    options: &Options,
    progress: &mut dyn FnMut(&str),
) -> Result<Derivation, DeriveError> {
    let mut model = model;
    kinematics::inertia_in_body_frames(&mut model);
    let undefined = undefined_expressions(&model);
    if !undefined.is_empty() {
        return Err(DeriveError::Inconsistent { model: model.name.clone(), problems: undefined });
    }
    let mut d = if intermediates::uses_intermediates(options.form, &model) {
        derive_on_intermediates(model, options, progress)?
    } else {
        derive_expanded(model, options, progress)?
    };
    if let Some(guess) = &options.equilibrium {
        progress("static equilibrium");
        d.equilibrium = Some(equilibrium::find(&d, guess)?);
    }
    Ok(d)
}

/// [`derive()`] with every expression fully expanded.
fn derive_expanded(model: Model, options: &Options, progress: &mut dyn FnMut(&str)) -> Result<Derivation, DeriveError> {
    progress("kinematics");
    let kinematics = kinematics::derive_with_progress(&model, &mut |what| progress(&format!("kinematics: {what}")));
    let problems = energy::check_reference_points(&model, &kinematics);
    if !problems.is_empty() {
        return Err(DeriveError::Inconsistent { model: model.name.clone(), problems });
    }
    progress("energies");
    let energies = energy::derive(&model, &kinematics);
    progress("equations of motion");
    let eom = match options.method {
        Method::Lagrange => lagrange::derive(&model, &kinematics, &energies),
        Method::Projection => lagrange::project(&model, &kinematics, &energies),
    };
    let constrained = constraints::check_reference(&model);
    if !constrained.is_empty() {
        return Err(DeriveError::Inconsistent { model: model.name.clone(), problems: constrained });
    }
    if model.constraints.is_some() {
        progress("constraints");
    }
    let reduced = constraints::derive(&model, &kinematics, &eom)
        .map_err(|problems| DeriveError::Inconsistent { model: model.name.clone(), problems })?;
    let linearized = match (&model.linearize, &reduced) {
        (None, _) => None,
        (Some(lin), None) => {
            progress("linearization");
            Some(linearize::derive(&model, &kinematics, &eom, lin))
        }
        (Some(lin), Some(r)) => {
            progress("linearization");
            let l = linearize::constrained::derive(&model, &kinematics, r, lin)
                .map_err(|problems| DeriveError::Inconsistent { model: model.name.clone(), problems })?;
            Some(l)
        }
    };
    let numeric = linearized.as_ref().map(|l| {
        progress("state space");
        state_space::derive(&model, l, options.dt)
    });
    let warnings = diagnostics::check(&model, &energies, &eom, linearized.as_ref());
    Ok(Derivation {
        model,
        kinematics,
        energies,
        eom,
        linearized,
        numeric,
        warnings,
        equilibrium: None,
        intermediates: Vec::new(),
        constraints: reduced,
    })
}

/// [`derive()`] in the form of [`intermediates`]: M and h by projection on the list.
fn derive_on_intermediates(
    model: Model,
    options: &Options,
    progress: &mut dyn FnMut(&str),
) -> Result<Derivation, DeriveError> {
    progress("kinematics and equations of motion on intermediates");
    let mut out = intermediates::mechanics::derive(&model, !options.skip_k_matrix);
    let inconsistent = |problems| DeriveError::Inconsistent { model: model.name.clone(), problems };
    let constrained = constraints::check_reference(&model);
    if !constrained.is_empty() {
        return Err(inconsistent(constrained));
    }
    if model.constraints.is_some() {
        progress("constraints");
    }
    let s = out.kinematics.symbols.clone();
    let reduced = intermediates::constrained::derive(&model, &mut out).map_err(inconsistent)?;
    // The entries a constrained linear model is written in (its reference's values).
    let mut reference_entries = Vec::new();
    let linearized = match (&model.linearize, &reduced) {
        (None, _) => None,
        (Some(lin), None) => {
            progress("linearization");
            Some(intermediates::linear::derive(&model, &out.tape, &out.kinematics, &out.eom, lin))
        }
        (Some(lin), Some(r)) => {
            progress("linearization");
            let (l, named) = intermediates::linear::constrained(&model, &out.tape, &s, r, lin).map_err(inconsistent)?;
            reference_entries = named.entries().map(|(n, d)| (n.to_string(), d.clone())).collect();
            Some(l)
        }
    };
    // Only a constrained linear model is written in entries; the others are closed forms
    // in the parameters and t (compiling the whole list for them is what costs).
    let on_entries = !reference_entries.is_empty();
    let intermediates: Vec<(String, symbolica::atom::Atom)> =
        out.tape.entries().map(|(n, d)| (n.to_string(), d.clone())).chain(reference_entries).collect();
    let numeric = linearized.as_ref().map(|l| {
        progress("state space");
        let named: &[(String, symbolica::atom::Atom)] = if on_entries { &intermediates } else { &[] };
        state_space::derive_on(&model, named, l, options.dt)
    });
    let warnings =
        diagnostics::check_on(&model, &out.energies, &out.eom, linearized.as_ref(), &out.tape, &intermediates);
    Ok(Derivation {
        model,
        kinematics: out.kinematics,
        energies: out.energies,
        eom: out.eom,
        linearized,
        numeric,
        warnings,
        equilibrium: None,
        intermediates,
        constraints: reduced,
    })
}
