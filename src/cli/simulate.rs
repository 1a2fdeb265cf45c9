//! `eomgen simulate MODEL -o traj.csv`: integrate the nonlinear equations of motion
//! in-process and write the trajectory as CSV (and optionally an SVG plot).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use eomgen::{model, simulate, Options};

use super::output::{self, Written};

/// Arguments of `eomgen simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON, format eomgen/1).
    model: PathBuf,
    /// The CSV file to write: `t,<coordinates>,<velocities>,T,V,E` (a constrained model
    /// adds its constraint forces `lambda_1`, …, `mu_1`, … before T).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// End time in s.
    #[arg(long, default_value_t = 10.0)]
    t_end: f64,
    /// Output interval in s.
    #[arg(long, default_value_t = 0.01)]
    dt_out: f64,
    /// Initial values of coordinates and velocities as a JSON object, e.g. '{"phi1": 0.1, "phi1_dot": 0}'; the rest start at 0. Of a constrained model the independent ones suffice: the dependent coordinates are solved from the constraints (a given value is the start), the dependent velocities follow.
    #[arg(long, value_name = "JSON")]
    initial: Option<String>,
    /// Inputs as functions of t (and parameters, coordinates, velocities), a JSON object, e.g. '{"tau": "sin(3*t)"}'; the rest are 0.
    #[arg(long, value_name = "JSON")]
    inputs: Option<String>,
    /// Relative tolerance of the adaptive integrator.
    #[arg(long, default_value_t = 1e-8)]
    rtol: f64,
    /// Absolute tolerance of the adaptive integrator.
    #[arg(long, default_value_t = 1e-10)]
    atol: f64,
    /// Also draw the coordinates against time into this SVG file.
    #[arg(long, value_name = "SVG")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    params: super::params::Args,
}

fn positive(name: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!("`{name} {x}` must be a positive number"))
    }
}

/// Runs the simulation and writes the outputs.
pub fn run(args: &Args) -> ExitCode {
    for (n, x) in [("--t-end", args.t_end), ("--dt-out", args.dt_out), ("--rtol", args.rtol), ("--atol", args.atol)] {
        if let Err(e) = positive(n, x) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    let m = match model::load(&args.model).map_err(|e| e.to_string()).and_then(|m| args.params.apply(m)) {
        Ok(m) => m,
        Err(e) => return super::fail(&e),
    };
    let (initial, given) = match simulate::parse_initial_given(&m, args.initial.as_deref()) {
        Ok(z) => z,
        Err(e) => return super::fail(&e),
    };
    let inputs = match simulate::parse_inputs(&m, args.inputs.as_deref()) {
        Ok(u) => u,
        Err(e) => return super::fail(&e),
    };
    let start = Instant::now();
    let name = m.name.clone();
    let progress = &mut |stage: &str| eprintln!("[{:>6.2} s] {name}: {stage}", start.elapsed().as_secs_f64());
    let d = match eomgen::derive_with_progress(m, &Options::default(), progress) {
        Ok(d) => d,
        Err(e) => return super::fail(&e),
    };
    super::notes(&d);
    // A constrained model starts on its constraints: dependent coordinates solved, the
    // dependent velocities from the independent ones.
    let initial = match simulate::consistent_initial(&d, &initial, &given) {
        Ok((z, notes)) => {
            for n in notes {
                eprintln!("initial: {n}");
            }
            z
        }
        Err(e) => return super::fail(&e),
    };
    progress("simulation");
    let o =
        simulate::Options { t_end: args.t_end, dt_out: args.dt_out, rtol: args.rtol, atol: args.atol, initial, inputs };
    let mut last = Instant::now();
    let t_end = args.t_end;
    let mut tick = |t: f64| {
        if last.elapsed().as_secs_f64() >= 1.0 {
            last = Instant::now();
            eprintln!(
                "[{:>6.2} s] t = {t:.4} s of {t_end} s ({:.0} %)",
                start.elapsed().as_secs_f64(),
                100.0 * t / t_end
            );
        }
    };
    let integration = Instant::now();
    let traj = match simulate::run(&d, &o, &mut tick) {
        Ok(t) => t,
        Err(e) => return super::fail(&e),
    };
    let seconds = integration.elapsed().as_secs_f64();
    eprint!("{}", traj.report());
    for w in simulate::limit_warnings(&d, &traj) {
        eprintln!("warning: {w}");
    }
    let code = match traj.native {
        Some(t) => format!("native code, translated in {:.1} ms", 1e3 * t.as_secs_f64()),
        None => "interpreted".to_string(),
    };
    eprintln!(
        "integration: {seconds:.3} s, {:.3} µs per rhs evaluation (compiled evaluator of {} instructions, outputs included; {code})",
        1e6 * seconds / f64::from(traj.steps.2.max(1)),
        traj.instructions.0
    );
    match output::write(&args.output, &traj.csv(), &args.model) {
        Ok(Written::Changed) => eprintln!("wrote `{}`", args.output.display()),
        Ok(Written::Unchanged) => eprintln!("`{}` is up to date", args.output.display()),
        Err(e) => return super::fail(&e),
    }
    if let Some(p) = &args.plot {
        let f = traj.coordinates.len();
        let cols: Vec<Vec<f64>> = (0..f).map(|i| traj.states.iter().map(|z| z[i]).collect()).collect();
        let svg = match eomgen::plot::time_svg(&traj.t, &traj.coordinates, &cols, &d.model.name) {
            Ok(s) => s,
            Err(e) => return super::fail(&e),
        };
        match output::write(p, &svg, &args.model) {
            Ok(_) => eprintln!("wrote `{}`", p.display()),
            Err(e) => return super::fail(&e),
        }
    }
    ExitCode::SUCCESS
}
