//! Eigenvalues of A: poles, sorted and snapped, the stability verdict and the pole pairs.

use std::cmp::Ordering;

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{DMatrix, DVector, Schur};

use super::*;

/// Eigenvalue of the real Schur form: a real eigenvalue or a complex pair
/// `re ± i·im` with `im > 0`.
#[derive(Debug, Clone, Copy)]
pub(super) enum Eig {
    Real(f64),
    Pair(f64, f64),
}

impl Eig {
    pub(super) fn modulus(self) -> f64 {
        match self {
            Eig::Real(re) => re.abs(),
            Eig::Pair(re, im) => re.hypot(im),
        }
    }

    pub(super) fn count(self) -> usize {
        match self {
            Eig::Real(_) => 1,
            Eig::Pair(..) => 2,
        }
    }
}

/// Eigenvalues of `a` from nalgebra's real Schur decomposition, with
/// bounded iterations and fallbacks (shift, orthogonal scrambling) for the
/// rare matrices on which the unshifted Francis iteration stalls.
pub(super) fn schur_eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Eig>> {
    let n = a.nrows();
    let max_niter = 100 * n + 100;
    let scale = a.amax();

    let attempt = |m: DMatrix<f64>, shift: f64| -> Option<Vec<Eig>> {
        let schur = Schur::try_new(m, f64::EPSILON, max_niter)?;
        let raw = schur.complex_eigenvalues();
        let mut out = Vec::with_capacity(n);
        let mut i = 0;
        while i < n {
            let z = raw[i];
            if z.re.is_nan() || z.im.is_nan() {
                return None;
            }
            if z.im == 0.0 {
                out.push(Eig::Real(z.re - shift));
                i += 1;
            } else if i + 1 < n && raw[i + 1].im != 0.0 {
                // nalgebra returns a complex pair as two consecutive
                // conjugates; average them so the pair is exactly conjugate.
                let w = raw[i + 1];
                let re = 0.5 * (z.re + w.re) - shift;
                let im = 0.5 * (z.im.abs() + w.im.abs());
                out.push(Eig::Pair(re, im));
                i += 2;
            } else {
                out.push(Eig::Pair(z.re - shift, z.im.abs()));
                i += 1;
            }
        }
        Some(out)
    };

    if let Some(e) = attempt(a.clone(), 0.0) {
        return Some(e);
    }
    // Fallback 1: a shift breaks the symmetry that makes the iteration stall
    // (e.g. on cyclic permutation-like matrices, whose shifts are all zero).
    let shift = 0.618_033_988_749_895 * scale;
    let shifted = a + DMatrix::identity(n, n) * shift;
    if let Some(e) = attempt(shifted, shift) {
        return Some(e);
    }
    // Fallback 2: an orthogonal similarity H A H with a fixed Householder
    // reflection H = I − 2vvᵀ/vᵀv, which changes the Hessenberg form.
    let v = DVector::from_fn(n, |i, _| 1.0 + (i as f64 + 1.0).sqrt());
    let h = DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / v.norm_squared());
    attempt(&h * a * &h, 0.0)
}

/// Algebraic multiplicity of the eigenvalue 0 of `a` and the size of its
/// largest Jordan block, from the numerical ranks of `a, a², …` (their rank
/// decreases until it reaches `n − multiplicity`).
pub(super) fn zero_eigenvalue_multiplicity(a: &DMatrix<f64>) -> (usize, usize) {
    let n = a.nrows();
    let tol = n as f64 * f64::EPSILON;
    let mut power = a.clone();
    let mut prev_rank = n;
    let mut index = 0;
    for k in 1..=n {
        let max = power.amax();
        if max == 0.0 {
            return (n, k);
        }
        power /= max;
        let Some(svd) = power.clone().try_svd(false, false, f64::EPSILON, 100 * n + 100) else {
            return (n - prev_rank, index);
        };
        let sigma_max = svd.singular_values.max();
        let rank = svd.singular_values.iter().filter(|&&s| s > tol * sigma_max).count();
        if rank == prev_rank {
            break;
        }
        prev_rank = rank;
        index = k;
        power = &power * a;
    }
    (n - prev_rank, index)
}

pub(super) fn cmp_pole(a: &Pole, b: &Pole) -> Ordering {
    a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im))
}

/// Sorts by real part, then imaginary part, where real parts that differ by
/// at most `tol` count as equal: after an exact sort by real part, runs of
/// neighbours closer than `tol` form a cluster that is ordered by imaginary
/// part. Round-off in otherwise equal real parts then cannot reorder poles.
pub(super) fn sort_poles(poles: &mut [Pole], tol: f64) {
    poles.sort_by(cmp_pole);
    let mut start = 0;
    while start < poles.len() {
        let mut end = start + 1;
        while end < poles.len() && poles[end].re - poles[end - 1].re <= tol {
            end += 1;
        }
        poles[start..end].sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
        start = end;
    }
}

/// All eigenvalues (poles) of the system matrix `a`, sorted by real part,
/// then by imaginary part (ascending); real parts within `1e-9·max|λ|` of
/// each other count as equal for the sort, so that round-off cannot swap
/// e.g. a real pole and a complex pair with the same real part.
///
/// The matrix is balanced (exact power-of-two diagonal scaling) and reduced
/// to real Schur form with nalgebra. To make the output deterministic:
///
/// * complex poles come in exact conjugate pairs `re ± i·im`;
/// * with `scale = max|λ|`, an imaginary part `|im| < 1e-12·scale` becomes
///   exactly 0 (two real poles) and a real part `|re| < 1e-12·scale`
///   becomes exactly 0;
/// * if `a` is singular, as many poles as the algebraic multiplicity of the
///   eigenvalue 0 (from the numerical ranks of `a, a², …`) are set exactly
///   to 0. This matters for rigid-body modes, whose undamped double pole at
///   0 (a Jordan block) is otherwise only found to about `√ε·‖A‖`;
/// * `-0.0` is normalised to `0.0`.
///
/// A matrix with a NaN or infinite entry gives NaN poles, and so would a
/// failure of the (iteration-bounded) Schur decomposition after its
/// fallbacks (a shifted and an orthogonally transformed matrix); such a
/// failure has not been observed on mechanical system matrices.
///
/// # Panics
///
/// If `a` is not square.
pub fn poles(a: &DMatrix<f64>) -> Vec<Pole> {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "poles: A must be square");
    if n == 0 {
        return Vec::new();
    }
    let nan = vec![Pole { re: f64::NAN, im: f64::NAN }; n];
    if a.iter().any(|x| !x.is_finite()) {
        return nan;
    }
    if a.amax() == 0.0 {
        return vec![Pole { re: 0.0, im: 0.0 }; n];
    }

    let mut balanced = a.clone();
    balance_parlett_reinsch(&mut balanced);

    let Some(mut eigs) = schur_eigenvalues(&balanced) else {
        return nan;
    };

    // Exact zeros for a singular A.
    let (zero_mult, zero_index) = zero_eigenvalue_multiplicity(&balanced);
    if zero_mult > 0 {
        let norm = balanced.norm();
        let radius = 100.0 * f64::EPSILON.powf(1.0 / zero_index.max(1) as f64) * norm;
        let mut order: Vec<usize> = (0..eigs.len()).collect();
        order.sort_by(|&i, &j| eigs[i].modulus().total_cmp(&eigs[j].modulus()).then(i.cmp(&j)));
        let mut snapped = 0;
        for i in order {
            if snapped >= zero_mult {
                break;
            }
            let e = eigs[i];
            if e.modulus() > radius || snapped + e.count() > zero_mult + 1 {
                break;
            }
            snapped += e.count();
            eigs[i] = match e {
                Eig::Real(_) => Eig::Real(0.0),
                Eig::Pair(..) => Eig::Pair(0.0, 0.0),
            };
        }
    }

    let scale = eigs.iter().map(|e| e.modulus()).fold(0.0, f64::max);
    let tol = POLE_SNAP_TOL * scale;
    let snap = |x: f64| if x.abs() < tol || x == 0.0 { 0.0 } else { x };

    let mut out = Vec::with_capacity(n);
    for e in eigs {
        match e {
            Eig::Real(re) => out.push(Pole { re: snap(re), im: 0.0 }),
            Eig::Pair(re, im) => {
                let re = snap(re);
                let im = snap(im);
                out.push(Pole { re, im });
                out.push(Pole { re, im: if im == 0.0 { 0.0 } else { -im } });
            }
        }
    }
    sort_poles(&mut out, SORT_CLUSTER_TOL * scale);
    out
}

/// `true` if no pole has a positive real part.
///
/// A pole counts as unstable if `re > 1e-9·max(1, max|λ|)` (or if it is
/// NaN); poles on the imaginary axis, including rigid-body poles at 0, count
/// as stable.
pub fn is_stable(poles: &[Pole]) -> bool {
    let scale = poles.iter().map(|p| p.re.hypot(p.im)).fold(1.0, f64::max);
    let tol = STABILITY_TOL * scale;
    poles.iter().all(|p| p.re.is_finite() && p.im.is_finite() && p.re <= tol)
}

/// Natural frequency and damping ratio of each complex-conjugate pole pair.
///
/// One entry per pole with `im > 0` (its conjugate is not counted again):
/// `frequency_hz = |λ| / 2π`, `damping_ratio = −Re λ / |λ|`. Real poles give
/// no entry. Sorted by ascending frequency, then damping ratio.
pub fn pole_pairs(poles: &[Pole]) -> Vec<PolePair> {
    let mut out: Vec<PolePair> = poles
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| {
            let omega = p.re.hypot(p.im);
            PolePair { frequency_hz: omega / (2.0 * PI), damping_ratio: -p.re / omega }
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz).then(a.damping_ratio.total_cmp(&b.damping_ratio)));
    out
}
