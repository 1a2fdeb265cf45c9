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

/// A spatial chain of three rods on a base spinning at Om t: K1 = z(Om t) x(a1), K2 a
/// small-angle joint (x a2, y b2), K3 a Rodrigues `matrix` joint by a3 about
/// u = (sin lam, 0, cos lam); asymmetric inertias, an offset depending on a
/// coordinate, springs, a damper, a force at a point, a moment in body components and
/// a frame of interest with a wrench. Its rotation depth is 8, so `--form auto`
/// derives it on intermediates.
#[allow(dead_code)]
pub fn small_angle_matrix_chain() -> String {
    let (cd, sd, s, c) = ("cos(a3)", "sin(a3)", "sin(lam)", "cos(lam)");
    format!(
        r#"{{"name": "small_matrix_chain", "coordinates": ["a1", "a2", "b2", "a3"],
  "parameters": {{"l": 0.4, "m": 1.2, "J1": 0.02, "J2": 0.03, "J3": 0.015, "lam": 0.3, "Om": 0.7, "k": 30,
                 "c": 0.4, "e": 0.05, "g": 9.81}},
  "inputs": ["F", "Mz"],
  "frames": {{
    "K1": {{"rotation": [["z", "Om*t"], ["x", "a1"]]}},
    "K2": {{"parent": "K1", "rotation": [["x", "a2"], ["y", "b2"]], "small_angles": true}},
    "K3": {{"parent": "K2", "matrix": [["{cd} + (1 - {cd})*{s}^2", "-{sd}*{c}", "(1 - {cd})*{s}*{c}"],
                                     ["{sd}*{c}", "{cd}", "-{sd}*{s}"],
                                     ["(1 - {cd})*{s}*{c}", "{sd}*{s}", "{cd} + (1 - {cd})*{c}^2"]]}}
  }},
  "points": {{
    "joint1": {{"in": "K1", "offset": ["0", "0", "-l"]}},
    "joint2": {{"from": "joint1", "in": "K2", "offset": ["0", "e*sin(a3)", "-l"]}},
    "tip": {{"from": "joint2", "in": "K3", "offset": ["e", "0", "-l"]}}
  }},
  "bodies": [
    {{"name": "rod1", "mass": "m", "position": {{"in": "K1", "offset": ["0", "0", "-l/2"]}}, "frame": "K1",
      "inertia": {{"rod": {{"length": "l", "axis": "z"}}}}}},
    {{"name": "rod2", "mass": "m", "position": {{"from": "joint1", "in": "K2", "offset": ["0", "0", "-l/2"]}},
      "frame": "K2", "inertia": ["J1", "J2", "J3"]}},
    {{"name": "rod3", "mass": "m", "position": {{"from": "joint2", "in": "K3", "offset": ["e", "0", "-l/2"]}},
      "frame": "K3", "inertia": ["J2", "J3", "J1"]}}
  ],
  "gravity": ["0", "0", "-g"],
  "potential": ["1/2*k*(a1^2 + a2^2 + b2^2 + a3^2)"],
  "dissipation": ["1/2*c*(a2_dot^2 + a3_dot^2)"],
  "forces": [{{"force": ["F", "0", "0"], "point": "tip"}}],
  "moments": [{{"body": "rod3", "moment": ["0", "0", "Mz"], "components": "body"}}],
  "frames_of_interest": {{"tool": {{"frame": "K3", "point": "tip", "wrench": ["0", "F", "0", "0", "0", "Mz"]}}}},
  "linearize": {{"point": {{"a1": "0", "a2": "0", "b2": "0", "a3": "0"}}}}
}}"#
    )
}

/// The slider-crank with the single coordinate phi and the loop solved in closed form.
pub const SLIDER_CRANK_EXPLICIT: &str = r#"{
  "name": "slider_crank_explicit",
  "coordinates": ["phi"],
  "parameters": {"r": 0.1, "l": 0.3, "m1": 0.5, "m2": 0.8, "m3": 1.2},
  "inputs": ["M", "F"],
  "definitions": {"sp": "r*sin(phi)/l", "cp": "sqrt(1 - (r*sin(phi)/l)^2)"},
  "frames": {
    "crank": {"rotation": [["z", "phi"]]},
    "rod": {"matrix": [["cp", "sp", "0"], ["-sp", "cp", "0"], ["0", "0", "1"]]}
  },
  "bodies": [
    {"name": "crank", "mass": "m1", "position": ["r/2*cos(phi)", "r/2*sin(phi)", "0"], "frame": "crank",
     "inertia": {"rod": {"length": "r", "axis": "x"}}},
    {"name": "rod", "mass": "m2", "position": ["r*cos(phi) + l/2*cp", "r*sin(phi)/2", "0"], "frame": "rod",
     "inertia": {"rod": {"length": "l", "axis": "x"}}},
    {"name": "slider", "mass": "m3", "position": ["r*cos(phi) + l*cp", "0", "0"]}
  ],
  "forces": [{"force": ["F", "0", "0"], "point": ["r*cos(phi) + l*cp", "0", "0"]}],
  "generalized_forces": ["M"]
}"#;

/// A body on a small-angle frame x(a) y(b), springs on both angles, linearized at 0.
pub const SMALL_ANGLES: &str = r#"{"name": "small", "coordinates": ["a", "b"], "parameters": {"m": 2, "l": 0.5, "k": 40, "g": 9.81},
        "frames": {"K": {"rotation": [["x","a"],["y","b"]], "small_angles": true}},
        "bodies": [{"name": "b", "mass": "m", "position": ["l*b", "-l*a", "-l"], "frame": "K", "inertia": ["0.1","0.2","0.3"]}],
        "gravity": ["0", "0", "-g"], "potential": ["1/2*k*(a^2 + b^2)"],
        "linearize": {"point": {"a": "0", "b": "0"}}}"#;

/// A body in a `matrix` frame (a rotation about z by alpha) on a spring, sliding in z.
pub const MATRIX_FRAME: &str = r#"{"name": "matrix", "coordinates": ["alpha", "z"], "parameters": {"k": 10, "c": 3},
        "frames": {"K": {"matrix": [["cos(alpha)","-sin(alpha)","0"],["sin(alpha)","cos(alpha)","0"],["0","0","1"]]}},
        "bodies": [{"name": "b", "mass": "1", "position": ["0.2*cos(alpha)","0.2*sin(alpha)","z"], "frame": "K", "inertia": ["1","2","3"]}],
        "potential": ["1/2*k*alpha^2 + 1/2*c*z^2"],
        "linearize": {"point": {"alpha": "0", "z": "0"}}}"#;
