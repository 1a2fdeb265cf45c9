//! `eomgen derive MODEL --emit FORMAT -o FILE`: run the pipeline and write one artifact.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use eomgen::{emit, model, Method, Options};

use super::output::{self, Written};

/// What to emit.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Emit {
    /// The JSON document of MODEL_FORMAT.md (every section that applies).
    Json,
    /// A self-contained Rust module (only dependency: nalgebra) for simulation.
    Rust,
    /// A LaTeX fragment for lecture notes (`--standalone` for a complete document).
    Latex,
}

/// Which derivation route gives M and h.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Route {
    /// Lagrange's equations of the second kind.
    Lagrange,
    /// Newton–Euler equations projected with the Jacobians.
    Projection,
}

/// The form of the derived expressions.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum FormArg {
    /// Named intermediates when a frame is reached through more than 3 elementary
    /// rotations (a spatial chain), else fully expanded.
    Auto,
    /// Fully expanded expressions in the model's symbols.
    Expanded,
    /// Named intermediates (rotation entries, angular velocities, Jacobian columns,
    /// pieces of M and h), each defined in terms of earlier ones.
    Intermediates,
}

/// Arguments of `eomgen derive`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON, format eomgen/1).
    model: PathBuf,
    /// The output format.
    #[arg(long, value_enum, default_value = "json")]
    emit: Emit,
    /// The output file (required: Symbolica's license banner goes to stdout).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Time step Δt: adds the discrete-time matrices A_dis, B_dis.
    #[arg(long)]
    dt: Option<f64>,
    /// Derivation route for M and h.
    #[arg(long, value_enum, default_value = "lagrange")]
    method: Route,
    /// Fully expanded expressions or named intermediates.
    #[arg(long, value_enum, default_value = "auto")]
    form: FormArg,
    /// Linearization reference overriding the model's, as a JSON object, e.g. '{"phi": "0"}'.
    #[arg(long, value_name = "JSON")]
    point: Option<String>,
    /// Also search a static equilibrium (h = Q at rest) by Newton's method from this
    /// start guess, a JSON object, e.g. '{"phi": 2.5}'; adds the `equilibrium` section
    /// (point, residual, poles, stability) to the JSON output.
    #[arg(long, value_name = "JSON")]
    equilibrium: Option<String>,
    /// With `--emit latex`: a complete document rather than a fragment.
    #[arg(long)]
    standalone: bool,
    /// With `--emit latex`: also positions, J_rq, K_rq, velocities and rotations (large).
    #[arg(long)]
    kinematics: bool,
    /// Frequency response at N frequencies from FMIN to FMAX Hz (logarithmic spacing):
    /// adds the `frequency_response` section (JSON), a pgfplots figure (LaTeX) and
    /// `bode.svg` (with `--plots`).
    #[arg(long, value_name = "FMIN:FMAX:N")]
    frf: Option<String>,
    /// With `--frf`: linear rather than logarithmic spacing.
    #[arg(long)]
    frf_linear: bool,
    /// With `--frf`: `force` (the inputs are forces), `unbalance` (each input is an
    /// unbalance m_u e, force m_u e Ω²) or `ground:X0[:V0]` (the parameters X0, V0 are a
    /// ground displacement and its velocity).
    #[arg(long, value_name = "KIND", default_value = "force")]
    frf_excitation: String,
    /// Also write SVG plots into this directory: poles.svg, modes.svg, and bode.svg with `--frf`.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    #[command(flatten)]
    params: super::params::Args,
}

/// Runs the derivation and writes the output.
pub fn run(args: &Args) -> ExitCode {
    if let Some(dt) = args.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        eprintln!("error: `--dt {dt}` must be a positive number of seconds");
        return ExitCode::from(2);
    }
    let frf_spec = match args.frf.as_deref().map(|r| {
        eomgen::frf::Excitation::parse(&args.frf_excitation)
            .and_then(|e| eomgen::frf::Spec::parse(r, args.frf_linear, e))
    }) {
        None => None,
        Some(Ok(s)) => Some(s),
        Some(Err(e)) => {
            eprintln!("error: --frf: {e}");
            return ExitCode::from(2);
        }
    };
    let loaded = match &args.point {
        None => model::load(&args.model),
        Some(p) => model::load_with_point(&args.model, p),
    };
    let m = match loaded.map_err(|e| e.to_string()).and_then(|m| args.params.apply(m)) {
        Ok(m) => m,
        Err(e) => return super::fail(&e),
    };
    let guess = match args.equilibrium.as_deref().map(|g| eomgen::equilibrium::parse_guess(&m, g)).transpose() {
        Ok(g) => g,
        Err(e) => return super::fail(&format!("--equilibrium: {e}")),
    };
    let options = Options {
        equilibrium: guess,
        method: match args.method {
            Route::Lagrange => Method::Lagrange,
            Route::Projection => Method::Projection,
        },
        dt: args.dt,
        form: match args.form {
            FormArg::Auto => eomgen::intermediates::Form::Auto,
            FormArg::Expanded => eomgen::intermediates::Form::Expanded,
            FormArg::Intermediates => eomgen::intermediates::Form::Intermediates,
        },
        // K_rq is read only by the JSON output and the LaTeX kinematics section.
        skip_k_matrix: matches!(args.emit, Emit::Rust) || (matches!(args.emit, Emit::Latex) && !args.kinematics),
    };
    let start = Instant::now();
    let name = m.name.clone();
    let progress = &mut |stage: &str| eprintln!("[{:>6.2} s] {name}: {stage}", start.elapsed().as_secs_f64());
    let d = match eomgen::derive_with_progress(m, &options, progress) {
        Ok(d) => d,
        Err(eomgen::DeriveError::Equilibrium(e)) => return super::fail(&format!("--equilibrium: {e}")),
        Err(e) => return super::fail(&e),
    };
    super::notes(&d);
    for w in d
        .warnings
        .iter()
        .chain(d.linearized.iter().flat_map(|l| &l.warnings))
        .chain(d.numeric.iter().flat_map(|n| &n.warnings))
    {
        eprintln!("warning: {w}");
    }
    let frf = match &frf_spec {
        None => None,
        Some(spec) => {
            progress("frequency response");
            match eomgen::frf::plant(&d, &spec.excitation) {
                Ok(p) => Some(eomgen::frf::compute(&p, &spec.frequencies())),
                Err(e) => return super::fail(&format!("--frf: {e}")),
            }
        }
    };
    if let Some(dir) = &args.plots {
        if let Err(e) = eomgen::plot::derivation_plots(dir, &d, frf.as_ref()) {
            return super::fail(&e);
        }
        eprintln!("wrote plots into `{}`", dir.display());
    }
    let text = match args.emit {
        Emit::Json => match &frf {
            None => emit::json::to_string(&d),
            Some(r) => {
                let mut doc = emit::json::document(&d);
                doc["frequency_response"] = eomgen::emit::json::frequency_response(r);
                let mut s = serde_json::to_string_pretty(&doc).expect("a JSON value always serialises");
                s.push('\n');
                s
            }
        },
        Emit::Rust => emit::rust::module(&emit::ir::doc_for(&d, emit::ir::Reader::Rust), env!("CARGO_PKG_VERSION")),
        Emit::Latex => {
            let opts = emit::latex::LatexOptions { standalone: args.standalone, kinematics: args.kinematics };
            let tex = emit::latex::latex(&emit::ir::doc(&d), &opts);
            match &frf {
                Some(r) => eomgen::frf::add_latex_figure(&tex, r),
                None => tex,
            }
        }
    };
    match output::write(&args.output, &text, &args.model) {
        Ok(Written::Changed) => eprintln!("wrote `{}`", args.output.display()),
        Ok(Written::Unchanged) => eprintln!("`{}` is up to date", args.output.display()),
        Err(e) => return super::fail(&e),
    }
    ExitCode::SUCCESS
}
