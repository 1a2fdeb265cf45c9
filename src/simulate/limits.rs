//! Where a trajectory leaves the model's `limits` (MODEL_FORMAT "Addition (round 3)").

use super::Trajectory;
use crate::Derivation;

/// One warning per coordinate and kind (position, velocity): the first time the
/// trajectory leaves the limit, linear between the output times around the crossing.
/// Effort limits are kept in the model, not checked.
pub fn limit_warnings(d: &Derivation, traj: &Trajectory) -> Vec<String> {
    let m = &d.model;
    let value = |e: &Option<crate::expr::Expr>| -> Option<f64> {
        let env =
            |s: &str| if s == m.time { Some(0.0) } else { m.parameters.iter().find(|(n, _)| n == s).map(|(_, x)| *x) };
        e.as_ref().and_then(|e| e.eval(&env).ok())
    };
    let f = m.coordinates.len();
    let mut out = Vec::new();
    for l in &m.limits {
        let q = &m.coordinates[l.coordinate];
        let (lower, upper) = (value(&l.lower), value(&l.upper));
        if lower.is_some() || upper.is_some() {
            let (lo, hi) = (lower.unwrap_or(f64::NEG_INFINITY), upper.unwrap_or(f64::INFINITY));
            if let Some(t) = leaves(traj, l.coordinate, |x| x.clamp(lo, hi)) {
                out.push(format!("`{q}` leaves its position limits [{}, {}] at t = {t:.4} s", num(lo), num(hi)));
            }
        }
        if let Some(v) = value(&l.velocity) {
            if let Some(t) = leaves(traj, f + l.coordinate, |x| x.clamp(-v, v)) {
                out.push(format!("`{q}` leaves its velocity limit |{q}_dot| <= {} at t = {t:.4} s", num(v)));
            }
        }
    }
    out
}

/// The first time state component `i` is outside the interval whose `clamp` is given,
/// linear between the output times before and after.
fn leaves(traj: &Trajectory, i: usize, clamp: impl Fn(f64) -> f64) -> Option<f64> {
    let x: Vec<f64> = traj.states.iter().map(|z| z[i]).collect();
    let k = x.iter().position(|&v| clamp(v) != v)?;
    if k == 0 {
        return Some(traj.t[0]);
    }
    let (a, b) = (x[k - 1], x[k]);
    let bound = clamp(b);
    let s = if b == a { 1.0 } else { ((bound - a) / (b - a)).clamp(0.0, 1.0) };
    Some(traj.t[k - 1] + s * (traj.t[k] - traj.t[k - 1]))
}

/// A bound as printed: shortest round-trip digits.
fn num(x: f64) -> String {
    format!("{x}")
}
