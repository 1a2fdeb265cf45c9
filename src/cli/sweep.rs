//! `eomgen sweep MODEL --param NAME=START:STOP:N -o sweep.json`: the poles of the linear
//! model along a parameter range, their branches, the stability boundaries.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use eomgen::{model, sweep, Options};

use super::output::{self, Written};

/// Arguments of `eomgen sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON, format eomgen/1), with a `linearize` reference.
    model: PathBuf,
    /// The JSON file to write: parameter, values, poles, branches, boundaries, ...
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Also write the branches as CSV: `NAME,stable,re_1,im_1,…`.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Linearization reference overriding the model's, as a JSON object, e.g. '{"phi": "0"}'.
    #[arg(long, value_name = "JSON")]
    point: Option<String>,
    /// The swept parameter as `--param NAME=START:STOP:N` (exactly one); other
    /// `--param NAME=VALUE` flags and --params fix the remaining parameters.
    #[command(flatten)]
    params: super::params::Args,
}

/// Runs the sweep and writes the outputs.
pub fn run(args: &Args) -> ExitCode {
    let ranges: Vec<&String> = args.params.param.iter().filter(|a| super::params::is_range(a)).collect();
    let range = match ranges.as_slice() {
        [one] => match sweep::Range::parse(one) {
            Ok(r) => r,
            Err(e) => return usage(&e),
        },
        [] => return usage(&sweep::Error::Ranges("no parameter to sweep".into())),
        more => {
            let names: Vec<&str> = more.iter().map(|a| a.split_once('=').map_or(a.as_str(), |(n, _)| n)).collect();
            return usage(&sweep::Error::Ranges(format!("more than one range ({})", names.join(", "))));
        }
    };
    let overrides = match args.params.overrides(true) {
        Ok(o) => o,
        Err(e) => return super::fail(&e),
    };
    let loaded = match &args.point {
        None => model::load(&args.model),
        Some(p) => model::load_with_point(&args.model, p),
    };
    let m = match loaded.map_err(|e| e.to_string()).and_then(|m| {
        sweep::check(&m, &range, &overrides).map_err(|e| e.to_string())?;
        m.with_overrides(&overrides).map_err(|e| e.to_string())
    }) {
        Ok(m) => m,
        Err(e) => return super::fail(&e),
    };
    let start = Instant::now();
    let name = m.name.clone();
    let progress = &mut |stage: &str| eprintln!("[{:>6.2} s] {name}: {stage}", start.elapsed().as_secs_f64());
    let d = match eomgen::derive_with_progress(m, &Options::default(), progress) {
        Ok(d) => d,
        Err(e) => return super::fail(&e),
    };
    progress(&format!("sweep of `{}` over {} values", range.name, range.n));
    let clock = Instant::now();
    let s = match sweep::run(&d, &range, &overrides) {
        Ok(s) => s,
        Err(e) => return super::fail(&e),
    };
    eprintln!(
        "sweep: {:.3} s for {} values ({:.1} µs per value, boundaries refined included)",
        clock.elapsed().as_secs_f64(),
        range.n,
        1e6 * clock.elapsed().as_secs_f64() / range.n as f64
    );
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    for b in &s.boundaries {
        eprintln!("{}: {} = {:.10}", b.kind.name(), range.name, b.value);
    }
    let mut text = serde_json::to_string_pretty(&eomgen::emit::json::sweep(&s, &d.model.name))
        .expect("a JSON value always serialises");
    text.push('\n');
    let mut files = vec![(&args.output, text)];
    if let Some(csv) = &args.csv {
        files.push((csv, s.csv()));
    }
    for (path, content) in files {
        match output::write(path, &content, &args.model) {
            Ok(Written::Changed) => eprintln!("wrote `{}`", path.display()),
            Ok(Written::Unchanged) => eprintln!("`{}` is up to date", path.display()),
            Err(e) => return super::fail(&e),
        }
    }
    ExitCode::SUCCESS
}

fn usage(e: &sweep::Error) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}
