//! Command-line interface: one file per subcommand, each returning an exit status.
//! Data goes to files (`-o`), messages to stderr; exit 1 for model errors, 2 for usage.

mod check;
mod derive;
mod import;
mod output;
mod params;
mod simulate;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Symbolic equations of motion from a JSON mechanism model (format eomgen/1).
#[derive(Parser)]
#[command(name = "eomgen", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a model and print a short summary of it.
    Check(check::Args),
    /// Derive kinematics, energies, equations of motion and the linear model; write them with `-o`.
    Derive(derive::Args),
    /// Convert a robot description (URDF) into an eomgen/1 model; write it with `-o`.
    Import(import::Args),
    /// Integrate the nonlinear equations of motion and write the trajectory as CSV with `-o`.
    Simulate(simulate::Args),
    /// Sweep a parameter: poles, branches and stability boundaries of the linear model along a range; write them with `-o`.
    Sweep(sweep::Args),
}

/// Parses the command line and runs the subcommand.
pub fn run() -> ExitCode {
    // Symbolica's own log lines (e.g. "Created infinity" for a division by zero in a
    // model, on standard output) would repeat, less clearly, what eomgen reports with
    // the JSON path.
    symbolica::GLOBAL_SETTINGS.initialize_tracing.store(false, std::sync::atomic::Ordering::Relaxed);
    if let Err(e) = license() {
        return fail(&e);
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    // A misspelt backend stops every command here, before any work (the library takes
    // `auto` for it).
    if let Err(e) = eomgen::evaluator::Backend::from_env() {
        return fail(&e);
    }
    match cli.command {
        Command::Check(a) => check::run(&a),
        Command::Derive(a) => derive::run(&a),
        Command::Import(a) => import::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Sweep(a) => sweep::run(&a),
    }
}

/// Prints an error (with its hint lines) to stderr and gives exit status 1.
pub fn fail(message: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(1)
}

/// Notes of a derivation for stderr: the dependent names that `"dependent": "auto"` chose.
pub fn notes(d: &eomgen::Derivation) {
    let Some(r) = &d.constraints else { return };
    if let Some(at) = &r.choice {
        let names: Vec<String> = r.dependent.iter().map(|n| format!("`{n}`")).collect();
        eprintln!(
            "note: `constraints.dependent` \"auto\" chose {} (a pivoted LU of the constraint Jacobian at {at})",
            names.join(", ")
        );
    }
}

/// Registers a Symbolica license key from `SYMBOLICA_LICENSE`, if set, before any other
/// Symbolica call (a licensed instance lifts the one-process-per-user limit).
fn license() -> Result<(), eomgen::license::LicenseError> {
    eomgen::license::from_env().map(|_| ())
}
