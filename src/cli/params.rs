//! `--param NAME=VALUE` and `--params FILE.json`, shared by `derive`, `simulate` and
//! `sweep`: parameter values other than the model file's defaults.

use std::path::PathBuf;

use eomgen::model::parameters::{self, Override};
use eomgen::Model;

/// The parameter flags.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Args {
    /// Set a parameter: NAME=VALUE, VALUE a number or an expression of numbers, `pi` and
    /// parameters (e.g. `--param k=250`, `--param l2=2*l1`); repeatable, after --params.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub param: Vec<String>,
    /// Parameter values from a JSON object name → number or expression string, e.g.
    /// {"k": 250, "l2": "2*l1"}.
    #[arg(long = "params", value_name = "FILE.json")]
    pub params: Option<PathBuf>,
}

/// A `--param` value of the form START:STOP:N (a sweep range).
pub fn is_range(assignment: &str) -> bool {
    assignment.split_once('=').is_some_and(|(_, v)| v.contains(':'))
}

impl Args {
    /// The overrides, file first, then each `--param` in order (later ones win).
    /// `ranges` says whether START:STOP:N values are left out (for `sweep`) or refused.
    pub fn overrides(&self, ranges: bool) -> Result<Vec<Override>, String> {
        let mut out = match &self.params {
            Some(p) => parameters::read_file(p).map_err(|e| e.to_string())?,
            None => Vec::new(),
        };
        for a in &self.param {
            if is_range(a) {
                if ranges {
                    continue;
                }
                return Err(format!(
                    "--param `{a}`: a range START:STOP:N is for `eomgen sweep`\n  hint: give one value here, e.g. `--param {}=1.5`",
                    a.split_once('=').map_or("k", |(n, _)| n.trim())
                ));
            }
            out.push(parameters::parse_assignment(a).map_err(|e| e.to_string())?);
        }
        Ok(out)
    }

    /// The model with the overrides applied (unchanged without flags).
    pub fn apply(&self, m: Model) -> Result<Model, String> {
        let o = self.overrides(false)?;
        if o.is_empty() {
            return Ok(m);
        }
        m.with_overrides(&o).map_err(|e| e.to_string())
    }
}
