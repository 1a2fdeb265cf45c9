//! Test support: example models, deterministic random states, numeric comparison.
#![allow(dead_code)]

pub mod latex_eval;
pub mod mechanisms;

use std::path::PathBuf;

use eomgen::eval::Env;
use eomgen::model::{self, Model};

/// Every example model, by file stem.
pub fn examples() -> Vec<(String, Model)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), model::load(&p).unwrap()))
        .collect()
}

/// One example model.
pub fn example(name: &str) -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/models/{name}.json"));
    model::load(&p).unwrap()
}

/// A model from inline JSON.
pub fn model(json: &str) -> Model {
    model::from_str(json).unwrap_or_else(|e| panic!("{e}"))
}

/// A small deterministic generator (xorshift64*).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * x
    }
}

/// A random state: defaults for parameters, q in [-1, 1], q̇ in [-1, 1], q̈ in [-1, 1],
/// inputs in [-1, 1], t in [0, 1].
pub fn random_state(m: &Model, rng: &mut Rng) -> Env {
    let mut env = Env::defaults(m);
    for q in &m.coordinates {
        env.set(q, rng.uniform(-1.0, 1.0));
        env.set(&Model::velocity(q), rng.uniform(-1.0, 1.0));
        env.set(&Model::acceleration(q), rng.uniform(-1.0, 1.0));
    }
    for u in &m.inputs {
        env.set(u, rng.uniform(-1.0, 1.0));
    }
    env.set(&m.time, rng.uniform(0.0, 1.0));
    env
}

/// Random parameter values: each default scaled by a factor in [0.5, 1.5], so that no
/// parameter sits at its default (a default of 1 hides a wrong power of it).
pub fn random_parameters(m: &Model, env: &mut Env, rng: &mut Rng) {
    for (p, v) in &m.parameters {
        env.set(p, v * rng.uniform(0.5, 1.5));
    }
}

/// A model expression at a state.
pub fn value(e: &eomgen::expr::Expr, env: &Env) -> f64 {
    e.eval(&|s| env.get(s)).unwrap_or_else(|err| panic!("`{e}`: {err}"))
}

/// The tolerance of every numeric comparison in the suite, per entry: |a − b| ≤ tol ·
/// max(1, |a|, |b|), i.e. relative for entries above 1 in magnitude and absolute below.
/// Never relative to the largest entry of a vector or matrix.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(close(a, b, tol), "{what}: {a} vs {b} (diff {:e})", (a - b).abs());
}

/// Lagrange's equations the textbook way, as an independent route for the tests: p =
/// ∂T/∂q̇ and M = ∂p/∂q̇ of the whole T, h = Σⱼ (∂p/∂qⱼ) q̇ⱼ + ∂p/∂t − ∂T/∂q + ∂V/∂q +
/// ∂D/∂q̇. (The library takes the q̇-derivatives of T in closed form instead.)
#[allow(dead_code)]
pub fn lagrange_from_t(k: &eomgen::kinematics::Kinematics, e: &eomgen::energy::Energies) -> eomgen::lagrange::Eom {
    use eomgen::cas;
    use eomgen::simplify::simplify;
    let s = &k.symbols;
    let p: Vec<_> = s.qd.iter().map(|v| simplify(&cas::d(&e.kinetic, v))).collect();
    let mass_matrix = p.iter().map(|pk| s.qd.iter().map(|v| simplify(&cas::d(pk, v))).collect()).collect();
    let h = (0..s.dof())
        .map(|c| {
            let mut x = cas::d(&p[c], &s.t);
            for j in 0..s.dof() {
                x += cas::d(&p[c], &s.q[j]) * cas::var(&s.qd[j]);
            }
            x = x - cas::d(&e.kinetic, &s.q[c]) + cas::d(&e.potential, &s.q[c]) + cas::d(&e.dissipation, &s.qd[c]);
            simplify(&x)
        })
        .collect();
    eomgen::lagrange::Eom { mass_matrix, h, q: e.generalized_forces.clone() }
}
