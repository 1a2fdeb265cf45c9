//! Stability boundaries and critical damping along a sweep, refined on the parameter.
//!
//! Between two neighbouring values whose stability verdict differs (notes' rule: no pole
//! with positive real part, [`crate::state_space::numeric::is_stable`]) the boundary is the zero of
//! g(p) = max Re λ over the poles λ ≠ 0 (rigid-body poles, exactly 0, never cross). It
//! is found by bisection, first against the stability tolerance 1e-9·max(1, |λ|): that is
//! the boundary where the poles leave the imaginary axis like √(p − p*) (two poles of an
//! undamped system meeting there), and lies above the rounding of a nearly double
//! eigenvalue. Where g instead grows linearly (a simple pole crossing with a speed, as
//! with damping), the bisection is repeated against 0 from just beyond that point. The pole that crosses names the kind: real, a divergence
//! (through λ = 0, det A = 0); complex, flutter (a Hopf point: a pair through ±iω).
//!
//! A pair turns real (critical damping) where the number of complex poles changes; the
//! point is found by bisection on that number. Where a pair meets on the real axis at
//! λ = 0 it is the divergence itself and is not reported again.

use super::{Error, Study};
use crate::state_space::numeric::Pole;

/// The kind of a point of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A real pole through 0 (static instability, buckling).
    Divergence,
    /// A complex pair through the imaginary axis (dynamic instability, Hopf point).
    Flutter,
    /// A complex pair turns into two real poles (or two real poles into a pair).
    CriticalDamping,
}

impl Kind {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Divergence => "divergence",
            Kind::Flutter => "flutter",
            Kind::CriticalDamping => "critical_damping",
        }
    }
}

/// A point of the sweep where the poles change qualitatively.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boundary {
    /// The parameter value, refined to 1e-13 relative (or where bisection stalls).
    pub value: f64,
    /// What happens there.
    pub kind: Kind,
    /// The pole that crosses (Im ≥ 0) just on the unstable side, or the real value at
    /// which the pair meets.
    pub pole: Pole,
    /// Divergence and flutter: unstable above `value` (else below). Critical damping:
    /// the poles are real above `value` (else below).
    pub above: bool,
}

/// Relative width of the bracket at which bisection stops.
const WIDTH: f64 = 1e-13;
/// The stability tolerance of [`crate::state_space::numeric::is_stable`].
const STABILITY_TOL: f64 = 1e-9;

/// Every boundary along `values`, in order of value.
pub fn find(
    study: &mut Study,
    values: &[f64],
    branches: &[Vec<Pole>],
    stable: &[bool],
) -> Result<Vec<Boundary>, Error> {
    let mut out = Vec::new();
    let complex = |i: usize| branches.iter().filter(|b| b[i].im != 0.0).count();
    for i in 0..values.len().saturating_sub(1) {
        let at = |k: usize| branches.iter().map(|b| b[k]).collect::<Vec<_>>();
        if stable[i] != stable[i + 1] && finite(&at(i)) && finite(&at(i + 1)) {
            out.push(stability(study, (values[i], &at(i)), (values[i + 1], &at(i + 1)), stable[i])?);
        }
        if complex(i) != complex(i + 1) {
            if let Some(b) = critical(study, (values[i], complex(i)), (values[i + 1], complex(i + 1)), &at(i))? {
                out.push(b);
            }
        }
    }
    // A pair meeting at the origin is the divergence found there, not critical damping.
    let divergences: Vec<f64> = out.iter().filter(|b| b.kind == Kind::Divergence).map(|b| b.value).collect();
    out.retain(|b| {
        b.kind != Kind::CriticalDamping
            || !divergences.iter().any(|&v| (v - b.value).abs() <= 1e-8 * v.abs().max(b.value.abs()).max(1.0))
    });
    out.sort_by(|a, b| a.value.total_cmp(&b.value).then((a.kind as u8).cmp(&(b.kind as u8))));
    Ok(out)
}

fn finite(p: &[Pole]) -> bool {
    p.iter().all(|x| x.re.is_finite() && x.im.is_finite())
}

fn scale(p: &[Pole]) -> f64 {
    p.iter().map(|x| x.re.hypot(x.im)).fold(1.0, f64::max)
}

/// The pole of largest real part among those ≠ 0 (the first of equals; Im ≥ 0 of a pair).
fn leading(p: &[Pole]) -> Option<Pole> {
    p.iter().filter(|x| x.re != 0.0 || x.im != 0.0).fold(None, |best: Option<Pole>, &x| match best {
        Some(b) if b.re > x.re || (b.re == x.re && b.im >= x.im) => Some(b),
        _ => Some(x),
    })
}

/// The refined boundary between a stable and an unstable value.
fn stability(study: &mut Study, a: (f64, &[Pole]), b: (f64, &[Pole]), stable_at_a: bool) -> Result<Boundary, Error> {
    let tol = STABILITY_TOL * scale(a.1).max(scale(b.1));
    let (stable_end, unstable_end) = if stable_at_a { (a.0, b.0) } else { (b.0, a.0) };
    let first = leading(if stable_at_a { b.1 } else { a.1 }).unwrap_or(Pole { re: 0.0, im: 0.0 });
    let mut found = bisect(study, stable_end, unstable_end, tol, first)?;
    // A transversal crossing (g linear on the unstable side, 4 times at 4 times the
    // distance; 2 times for the square root of poles meeting on the axis) is located
    // again against 0, from a point just on its unstable side.
    let t = 1e-3 * (unstable_end - stable_end);
    let g1 = g(&study.poles(found.0 + t)?);
    let g4 = g(&study.poles(found.0 + 4.0 * t)?);
    if g1 > 0.0 && g4 > 3.0 * g1 {
        found = bisect(study, stable_end, found.0 + t, 0.0, found.1)?;
    }
    let kind = if found.1.im == 0.0 { Kind::Divergence } else { Kind::Flutter };
    let pole = Pole { re: found.1.re, im: found.1.im.abs() };
    Ok(Boundary { value: found.0, kind, pole, above: stable_at_a == (a.0 < b.0) })
}

/// The largest real part of the poles ≠ 0.
fn g(p: &[Pole]) -> f64 {
    leading(p).map_or(f64::NEG_INFINITY, |x| x.re)
}

/// Bisection between `stable` (g ≤ threshold) and `unstable` (g > threshold): the
/// point and the leading pole at the last unstable point.
fn bisect(study: &mut Study, stable: f64, unstable: f64, threshold: f64, pole: Pole) -> Result<(f64, Pole), Error> {
    let (mut s, mut u, mut pole) = (stable, unstable, pole);
    while (u - s).abs() > WIDTH * s.abs().max(u.abs()).max(1.0) {
        let mid = 0.5 * (s + u);
        if mid == s || mid == u {
            break;
        }
        let poles = study.poles(mid)?;
        if g(&poles) > threshold {
            u = mid;
            pole = leading(&poles).unwrap_or(pole);
        } else {
            s = mid;
        }
    }
    Ok((0.5 * (s + u), pole))
}

/// Bisection on the number of complex poles between `a` and `b`; `None` when the pair
/// meets at λ = 0.
fn critical(study: &mut Study, a: (f64, usize), b: (f64, usize), poles_a: &[Pole]) -> Result<Option<Boundary>, Error> {
    let count = |p: &[Pole]| p.iter().filter(|x| x.im != 0.0).count();
    let (mut lo, mut hi) = (a.0, b.0);
    let mut near: Vec<Pole> = poles_a.to_vec();
    while (hi - lo).abs() > WIDTH * lo.abs().max(hi.abs()).max(1.0) {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        let poles = study.poles(mid)?;
        if count(&poles) == a.1 {
            lo = mid;
        } else {
            hi = mid;
        }
        near = poles;
    }
    // The pair: the complex poles closest to the real axis just on their side.
    let pair = near
        .iter()
        .filter(|x| x.im > 0.0)
        .fold(None, |best: Option<Pole>, &x| match best {
            Some(p) if p.im <= x.im => Some(p),
            _ => Some(x),
        })
        .or_else(|| near.iter().copied().filter(|x| x.im == 0.0).min_by(|x, y| x.re.abs().total_cmp(&y.re.abs())));
    let Some(meet) = pair else { return Ok(None) };
    let s = scale(&near);
    if meet.re.hypot(meet.im) <= 1e-6 * s {
        return Ok(None);
    }
    let real_above = (b.1 < a.1) == (a.0 < b.0);
    Ok(Some(Boundary {
        value: 0.5 * (lo + hi),
        kind: Kind::CriticalDamping,
        pole: Pole { re: meet.re, im: 0.0 },
        above: real_above,
    }))
}
