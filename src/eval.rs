//! Numerical evaluation of derived expressions at a state: parameter values, q, q̇,
//! q̈, inputs and time.

use std::collections::BTreeMap;

use symbolica::atom::Atom;

use crate::cas;
use crate::model::Model;

/// Values of symbols.
#[derive(Clone, Debug, Default)]
pub struct Env(pub BTreeMap<String, f64>);

impl Env {
    /// The model's parameter defaults, every coordinate, velocity, acceleration and
    /// input 0, and t = 0.
    pub fn defaults(m: &Model) -> Env {
        let mut env = Env::default();
        for (p, v) in &m.parameters {
            env.set(p, *v);
        }
        for q in &m.coordinates {
            env.set(q, 0.0);
            env.set(&Model::velocity(q), 0.0);
            env.set(&Model::acceleration(q), 0.0);
        }
        for u in &m.inputs {
            env.set(u, 0.0);
        }
        env.set(&m.time, 0.0);
        env
    }

    /// Sets a value.
    pub fn set(&mut self, name: &str, v: f64) {
        self.0.insert(name.to_string(), v);
    }

    /// A value.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.get(name).copied()
    }

    /// Evaluates an atom; an error names a symbol without a value.
    pub fn eval(&self, a: &Atom) -> Result<f64, crate::expr::EvalError> {
        cas::to_expr(a).eval(&|s| self.get(s))
    }

    /// Evaluates an atom; NaN where it cannot be evaluated.
    pub fn num(&self, a: &Atom) -> f64 {
        self.eval(a).unwrap_or(f64::NAN)
    }
}
