//! Parameter values: the defaults of the model file (numbers, or expressions of `pi`
//! and earlier parameters, MODEL_FORMAT "Addition (round 3)") and the overrides of the
//! command line (`--param NAME=VALUE`, `--params FILE.json`).
//!
//! The derivation stays symbolic in every parameter; only the numeric results (the
//! numeric section, poles, modes, frequency response, equilibrium, simulation, sweep)
//! use values. [`Model::with_overrides`] resolves them once: each parameter's value is
//! its override, else its default, and an expression is evaluated with the resolved
//! values of the parameters it names, so a default `"l2": "2*l1"` follows an override
//! of `l1`.

use std::path::Path;

use super::json::{self, Json};
use super::problem::nearest;
use super::read::list;
use super::Model;
use crate::expr::Expr;
use crate::parser;

/// A parameter's value as written: a default in the model file or an override.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A JSON number.
    Number(f64),
    /// An expression of numbers, `pi` and parameters (a default: earlier ones only).
    Expr(Expr),
}

/// A value given for a parameter: where it comes from (for messages), the name and an
/// expression of numbers, `pi` and parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// `--param` or the file it was read from.
    pub origin: String,
    /// The parameter.
    pub name: String,
    /// Its value.
    pub value: Value,
}

/// Why parameter values cannot be set.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// `--param` without `=`.
    #[error("--param `{0}` is not NAME=VALUE\n  hint: write e.g. `--param k=250` or `--param l2=2*l1`")]
    Syntax(String),
    /// A value that does not parse.
    #[error("{origin} `{name}`: cannot parse `{text}`: {message}\n  hint: a value is a number or an expression of numbers, `pi` and parameters, e.g. `2*l1`")]
    Parse {
        /// `--param` or the file.
        origin: String,
        /// The parameter.
        name: String,
        /// The value as given.
        text: String,
        /// The parser's message.
        message: String,
    },
    /// A name that is not one of the model's parameters.
    #[error("{origin}: `{name}` is not a parameter of model `{model}`{what}\n  hint: {hint}")]
    NotAParameter {
        /// `--param` or the file.
        origin: String,
        /// The name given.
        name: String,
        /// What it is instead, if it is another name of the model (` (it is a coordinate)`).
        what: String,
        /// The model.
        model: String,
        /// The parameters, or a nearby name.
        hint: String,
    },
    /// A value naming a symbol that is not a parameter.
    #[error("{origin} `{name}`: `{symbol}` is not a parameter\n  hint: a value may use numbers, `pi` and the parameters {parameters}")]
    UnknownSymbol {
        /// `--param` or the file.
        origin: String,
        /// The parameter being set.
        name: String,
        /// The offending symbol.
        symbol: String,
        /// The parameters, listed.
        parameters: String,
    },
    /// Values that refer to each other in a cycle.
    #[error("the parameter values refer to each other in a cycle: {0}\n  hint: give one of them a number")]
    Cycle(String),
    /// A value that is not a finite number.
    #[error("parameter `{name}` has no finite value (`{value}`)\n  hint: check the value given for it (or the values it uses) for a division by zero or the like")]
    NotFinite {
        /// The parameter.
        name: String,
        /// The value found, printed.
        value: f64,
    },
    /// A parameter file that cannot be read or is not an object of values.
    #[error("--params `{path}`: {message}\n  hint: the file is a JSON object name → number or expression string, e.g. {{\"k\": 250, \"l2\": \"2*l1\"}}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Parses `NAME=VALUE` (of `--param`).
pub fn parse_assignment(s: &str) -> Result<Override, Error> {
    let Some((name, text)) = s.split_once('=') else {
        return Err(Error::Syntax(s.to_string()));
    };
    let (name, text) = (name.trim(), text.trim());
    if name.is_empty() || text.is_empty() {
        return Err(Error::Syntax(s.to_string()));
    }
    value("--param", name, text)
}

fn value(origin: &str, name: &str, text: &str) -> Result<Override, Error> {
    if let Some(x) = text.parse::<f64>().ok().filter(|x| x.is_finite()) {
        return Ok(Override { origin: origin.to_string(), name: name.to_string(), value: Value::Number(x) });
    }
    let value = parser::parse(text).map_err(|e| Error::Parse {
        origin: origin.to_string(),
        name: name.to_string(),
        text: text.to_string(),
        message: format!("{} (column {})", e.message, e.column),
    })?;
    Ok(Override { origin: origin.to_string(), name: name.to_string(), value: Value::Expr(value) })
}

/// Reads `--params FILE.json`: an object name → number or expression string.
pub fn read_file(path: &Path) -> Result<Vec<Override>, Error> {
    let shown = path.display().to_string();
    let fail = |message: String| Error::File { path: shown.clone(), message };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let j = json::parse(&text)
        .map_err(|e| fail(format!("not valid JSON: {} at line {} column {}", e.message, e.line, e.column)))?;
    let Json::Object(members) = j else {
        return Err(fail(format!("expected an object, found {}", j.type_name())));
    };
    members
        .iter()
        .map(|(name, v)| match v {
            Json::Number(x) => {
                Ok(Override { origin: format!("--params {shown}"), name: name.clone(), value: Value::Number(*x) })
            }
            Json::String(s) => value(&format!("--params {shown}"), name, s),
            other => {
                Err(fail(format!("`{name}`: expected a number or an expression string, found {}", other.type_name())))
            }
        })
        .collect()
}

/// The value of every parameter, in model order: overrides first, then the defaults.
pub fn resolve(m: &Model, overrides: &[Override], fixed: &[(usize, f64)]) -> Result<Vec<f64>, Error> {
    check_names(m, overrides)?;
    let n = m.parameters.len();
    let given = |i: usize| overrides.iter().rev().find(|o| o.name == m.parameters[i].0);
    let mut values: Vec<Option<f64>> = vec![None; n];
    for &(i, x) in fixed {
        values[i] = Some(x);
    }
    let mut stack = Vec::new();
    for i in 0..n {
        resolve_one(m, i, &given, &mut values, &mut stack)?;
    }
    Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

fn resolve_one<'a>(
    m: &Model,
    i: usize,
    given: &dyn Fn(usize) -> Option<&'a Override>,
    values: &mut Vec<Option<f64>>,
    stack: &mut Vec<usize>,
) -> Result<f64, Error> {
    if let Some(v) = values[i] {
        return Ok(v);
    }
    let name = &m.parameters[i].0;
    if let Some(k) = stack.iter().position(|&j| j == i) {
        let mut cycle: Vec<&str> = stack[k..].iter().map(|&j| m.parameters[j].0.as_str()).collect();
        cycle.push(name);
        return Err(Error::Cycle(cycle.join(" -> ")));
    }
    let (value, origin) = match given(i) {
        Some(o) => (&o.value, o.origin.clone()),
        None => (&m.parameter_defaults[i], "parameters".to_string()),
    };
    let expr = match value {
        Value::Number(x) => {
            values[i] = Some(*x);
            return Ok(*x);
        }
        Value::Expr(e) => e.clone(),
    };
    stack.push(i);
    for s in parser::symbols(&expr) {
        let Some(j) = m.parameters.iter().position(|(p, _)| *p == s) else {
            let names: Vec<&str> = m.parameters.iter().map(|(p, _)| p.as_str()).collect();
            return Err(Error::UnknownSymbol { origin, name: name.clone(), symbol: s, parameters: list(&names) });
        };
        resolve_one(m, j, given, values, stack)?;
    }
    stack.pop();
    let v = expr.eval(&|s| m.parameters.iter().position(|(p, _)| p == s).and_then(|j| values[j])).unwrap_or(f64::NAN);
    if !v.is_finite() {
        return Err(Error::NotFinite { name: name.clone(), value: v });
    }
    values[i] = Some(v);
    Ok(v)
}

/// Every overridden name must be a parameter.
fn check_names(m: &Model, overrides: &[Override]) -> Result<(), Error> {
    let names: Vec<&str> = m.parameters.iter().map(|(p, _)| p.as_str()).collect();
    for o in overrides {
        if names.contains(&o.name.as_str()) {
            continue;
        }
        let velocity = m.coordinates.iter().any(|q| Model::velocity(q) == o.name);
        let what = if m.coordinates.contains(&o.name) {
            " (it is a coordinate)"
        } else if velocity {
            " (it is a velocity)"
        } else if m.inputs.contains(&o.name) {
            " (it is an input)"
        } else if m.time == o.name {
            " (it is the time symbol)"
        } else {
            ""
        };
        let hint = match nearest(&o.name, names.iter().copied()) {
            Some(n) if what.is_empty() => format!("did you mean `{n}`? the parameters are {}", list(&names)),
            _ if names.is_empty() => "the model declares no parameters".to_string(),
            _ => format!("the parameters are {}", list(&names)),
        };
        return Err(Error::NotAParameter {
            origin: o.origin.clone(),
            name: o.name.clone(),
            what: what.to_string(),
            model: m.name.clone(),
            hint,
        });
    }
    Ok(())
}

impl Model {
    /// The model with its parameter values set from `overrides` (later ones win) and
    /// the defaults; what it derives is unchanged, every numeric result uses the
    /// values.
    pub fn with_overrides(mut self, overrides: &[Override]) -> Result<Model, Error> {
        let values = resolve(&self, overrides, &[])?;
        for ((_, v), x) in self.parameters.iter_mut().zip(values) {
            *v = x;
        }
        Ok(self)
    }
}
