//! `eomgen check MODEL`: validate and summarise.

use std::path::PathBuf;
use std::process::ExitCode;

use eomgen::model::{self, Model, Orientation};

/// Arguments of `eomgen check`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON, format eomgen/1).
    model: PathBuf,
}

/// Validates the model; prints a summary to stderr.
pub fn run(args: &Args) -> ExitCode {
    match model::load(&args.model) {
        Ok(m) => {
            eprintln!("{}", summary(&m));
            ExitCode::SUCCESS
        }
        Err(e) => super::fail(&e),
    }
}

fn summary(m: &Model) -> String {
    let rigid = m.bodies.iter().filter(|b| b.inertia.is_some()).count();
    let mut lines = vec![
        format!("model `{}`: valid", m.name),
        format!("  coordinates (f = {}): {}", m.dof(), m.coordinates.join(", ")),
        format!("  bodies: {} ({} rigid, {} particles)", m.bodies.len(), rigid, m.bodies.len() - rigid),
    ];
    if !m.frames.is_empty() {
        let kinds: Vec<String> = m
            .frames
            .iter()
            .map(|f| match &f.orientation {
                Orientation::Rotations { steps, small_angles } => {
                    let axes: String = steps.iter().map(|(a, _)| ["x", "y", "z"][a.index()]).collect();
                    format!("{} ({axes}{})", f.name, if *small_angles { ", small angles" } else { "" })
                }
                Orientation::Matrix(_) => format!("{} (matrix)", f.name),
            })
            .collect();
        lines.push(format!("  frames: {}", kinds.join(", ")));
    }
    let mut terms = Vec::new();
    if m.gravity.is_some() {
        terms.push("gravity".to_string());
    }
    if !m.potential.is_empty() {
        terms.push(format!("potential ({})", m.potential.len()));
    }
    if !m.dissipation.is_empty() {
        terms.push(format!("dissipation ({})", m.dissipation.len()));
    }
    if !m.forces.is_empty() {
        terms.push(format!("forces ({})", m.forces.len()));
    }
    if !m.moments.is_empty() {
        terms.push(format!("moments ({})", m.moments.len()));
    }
    if m.generalized_forces.is_some() {
        terms.push("generalized forces".to_string());
    }
    lines.push(format!("  terms: {}", if terms.is_empty() { "none".into() } else { terms.join(", ") }));
    if !m.inputs.is_empty() {
        lines.push(format!("  inputs: {}", m.inputs.join(", ")));
    }
    if m.linearize.is_some() {
        lines.push("  linearize: reference given".into());
    }
    if !m.outputs.is_empty() {
        lines.push(format!("  outputs: {}", m.outputs.len()));
    }
    lines.join("\n")
}
