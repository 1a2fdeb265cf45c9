//! Numeric vibration analysis of a linearised mechanical model.
//!
//! The linear model is
//!
//! ```text
//! M Δq̈ + (C + G) Δq̇ + (K + N) Δq = F Δu
//! ```
//!
//! with `f` generalised coordinates and `m` inputs: mass matrix `M`, damping
//! matrix `C`, gyroscopic matrix `G`, stiffness matrix `K`, circulatory
//! matrix `N` (all `f × f`) and input matrix `F` (`f × m`).
//!
//! This module works on plain `nalgebra` matrices of `f64` and provides
//!
//! * [`state_space`]: the first-order form `ż = A z + B u` with
//!   `z = [Δq; Δq̇]` (lecture notes eqs. 3.170–3.172),
//! * [`discretize`]: the zero-order-hold discrete-time matrices
//!   `A_dis = e^{AΔt}`, `B_dis = ∫₀^Δt e^{Aτ} dτ B` (eqs. 3.174–3.177),
//! * [`poles`], [`is_stable`] and [`pole_pairs`]: the eigenvalues of `A`,
//!   the stability verdict and the natural frequencies / damping ratios of
//!   the complex-conjugate pole pairs,
//! * [`modes`] and [`modal_orthogonality`]: the undamped eigenproblem
//!   `K φ = ω² M φ` with mass-normalised mode shapes.
//!
//! All results are deterministic: poles are sorted and snapped (tiny real
//! or imaginary parts become exactly zero, complex poles come in exact
//! conjugate pairs, numerically zero poles of a singular `A` become exactly
//! zero) and mode shapes carry a fixed sign convention.

use std::cmp::Ordering;
use std::f64::consts::PI;
use std::fmt;

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Cholesky, DMatrix, DVector, Schur, SymmetricEigen};

/// Relative tolerance for the symmetry check in [`modes`].
const SYMMETRY_TOL: f64 = 1e-8;
/// Relative size below which the real or imaginary part of a pole is snapped to zero.
const POLE_SNAP_TOL: f64 = 1e-12;
/// Relative distance below which real parts count as equal when sorting poles.
const SORT_CLUSTER_TOL: f64 = 1e-9;
/// Relative real part above which a pole counts as unstable.
const STABILITY_TOL: f64 = 1e-9;
/// Relative size below which an eigenvalue `ω²` counts as a rigid-body mode.
const RIGID_BODY_TOL: f64 = 1e-9;
/// Relative tolerance for ties when choosing the sign of a mode shape.
const SIGN_TIE_TOL: f64 = 1e-9;

/// Error of a numeric vibration analysis.
#[derive(Debug, Clone, PartialEq)]
pub enum NumericError {
    /// A matrix does not have the shape the analysis needs.
    DimensionMismatch {
        /// Name of the offending matrix (`"M"`, `"C"`, …).
        matrix: &'static str,
        /// Expected `(rows, columns)`.
        expected: (usize, usize),
        /// Actual `(rows, columns)`.
        found: (usize, usize),
    },
    /// A matrix contains a NaN or infinite entry.
    NonFinite {
        /// Name of the offending matrix.
        matrix: &'static str,
    },
    /// The mass matrix is (numerically) singular, so the accelerations cannot
    /// be solved for.
    SingularMass,
    /// A matrix that must be symmetric is not, beyond round-off
    /// (relative asymmetry above `1e-8`).
    NotSymmetric {
        /// Name of the offending matrix.
        matrix: &'static str,
    },
    /// The mass matrix is not positive definite (its Cholesky factorisation fails).
    NotPositiveDefinite,
    /// An iterative eigenvalue algorithm did not converge.
    NoConvergence,
}

impl fmt::Display for NumericError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NumericError::DimensionMismatch { matrix, expected, found } => {
                write!(f, "matrix {matrix} is {}x{}, expected {}x{}", found.0, found.1, expected.0, expected.1)
            }
            NumericError::NonFinite { matrix } => {
                write!(f, "matrix {matrix} contains a NaN or infinite entry")
            }
            NumericError::SingularMass => write!(f, "the mass matrix M is singular"),
            NumericError::NotSymmetric { matrix } => write!(f, "matrix {matrix} is not symmetric"),
            NumericError::NotPositiveDefinite => {
                write!(f, "the mass matrix M is not positive definite")
            }
            NumericError::NoConvergence => {
                write!(f, "the eigenvalue iteration did not converge")
            }
        }
    }
}

impl std::error::Error for NumericError {}

/// One eigenvalue `λ = re + i·im` of the system matrix `A` (a system pole).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// Real part of the pole (negative: decaying).
    pub re: f64,
    /// Imaginary part of the pole (damped angular frequency, rad/s).
    pub im: f64,
}

/// Natural frequency and damping ratio of one complex-conjugate pole pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolePair {
    /// Undamped natural frequency `|λ| / 2π` in Hz.
    pub frequency_hz: f64,
    /// Damping ratio (Lehr's damping) `D = −Re λ / |λ|`.
    pub damping_ratio: f64,
}

/// Undamped natural frequencies and mass-normalised mode shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Natural frequencies `ω / 2π` in Hz, ascending in `ω²`.
    ///
    /// A rigid-body mode has frequency exactly `0`; a mode with `ω² < 0`
    /// (statically unstable, e.g. an inverted pendulum) is reported as the
    /// negative number `−sqrt(−ω²) / 2π`.
    pub frequencies_hz: Vec<f64>,
    /// Mode shapes `Φ`: column `j` is the mode of `frequencies_hz[j]`, row `i`
    /// is coordinate `i`. Mass-normalised (`ΦᵀMΦ = I`); the component of
    /// largest magnitude of each column is positive (ties: the first).
    pub shapes: DMatrix<f64>,
}

fn check_shape(matrix: &'static str, a: &DMatrix<f64>, rows: usize, cols: usize) -> Result<(), NumericError> {
    if a.nrows() != rows || a.ncols() != cols {
        return Err(NumericError::DimensionMismatch { matrix, expected: (rows, cols), found: (a.nrows(), a.ncols()) });
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(NumericError::NonFinite { matrix });
    }
    Ok(())
}

/// Builds the continuous-time state-space model `ż = A z + B u` with
/// `z = [Δq; Δq̇]` from the linear model `M Δq̈ + (C+G) Δq̇ + (K+N) Δq = F Δu`:
///
/// ```text
/// A = [      0          I     ]      B = [   0   ]
///     [ −M⁻¹(K+N)  −M⁻¹(C+G) ]          [ M⁻¹F  ]
/// ```
///
/// `m`, `c`, `g`, `k`, `n` must be `f × f` and `f` must be `f × m`; the result
/// is `A` (`2f × 2f`) and `B` (`2f × m`). `M⁻¹` is applied by an LU solve;
/// the inverse is never formed.
///
/// # Errors
///
/// [`NumericError::DimensionMismatch`] for inconsistent shapes,
/// [`NumericError::NonFinite`] for NaN/infinite entries and
/// [`NumericError::SingularMass`] if `M` is (numerically) singular, i.e. an
/// LU pivot is not larger than `f·ε·max|Mᵢⱼ|`.
pub fn state_space(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    g: &DMatrix<f64>,
    k: &DMatrix<f64>,
    n: &DMatrix<f64>,
    f: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), NumericError> {
    let dof = m.nrows();
    let inputs = f.ncols();
    check_shape("M", m, dof, dof)?;
    check_shape("C", c, dof, dof)?;
    check_shape("G", g, dof, dof)?;
    check_shape("K", k, dof, dof)?;
    check_shape("N", n, dof, dof)?;
    check_shape("F", f, dof, inputs)?;

    let mut a = DMatrix::zeros(2 * dof, 2 * dof);
    let mut b = DMatrix::zeros(2 * dof, inputs);
    if dof == 0 {
        return Ok((a, b));
    }

    let lu = m.clone().lu();
    let scale = m.amax();
    let pivot_tol = dof as f64 * f64::EPSILON * scale;
    if scale == 0.0 || lu.u().diagonal().iter().any(|p| p.abs() <= pivot_tol) {
        return Err(NumericError::SingularMass);
    }

    // One solve for all right-hand sides: M [X | Y | Z] = [K+N | C+G | F].
    let mut rhs = DMatrix::zeros(dof, 2 * dof + inputs);
    rhs.columns_mut(0, dof).copy_from(&(k + n));
    rhs.columns_mut(dof, dof).copy_from(&(c + g));
    rhs.columns_mut(2 * dof, inputs).copy_from(f);
    let sol = lu.solve(&rhs).ok_or(NumericError::SingularMass)?;
    if sol.iter().any(|x| !x.is_finite()) {
        return Err(NumericError::SingularMass);
    }

    a.view_mut((0, dof), (dof, dof)).copy_from(&DMatrix::identity(dof, dof));
    a.view_mut((dof, 0), (dof, dof)).copy_from(&(-sol.columns(0, dof)));
    a.view_mut((dof, dof), (dof, dof)).copy_from(&(-sol.columns(dof, dof)));
    b.view_mut((dof, 0), (dof, inputs)).copy_from(&sol.columns(2 * dof, inputs));
    Ok((a, b))
}

/// Discretises `ż = A z + B u` for a sampling interval `dt` with `u` held
/// constant between samples (zero-order hold):
/// `z(k+1) = A_dis z(k) + B_dis u(k)` with
///
/// ```text
/// A_dis = e^{A Δt},   B_dis = ∫₀^Δt e^{A τ} dτ · B.
/// ```
///
/// Both come from one matrix exponential of the augmented matrix
/// `[[A, B], [0, 0]]·Δt` (top-left block `A_dis`, top-right block `B_dis`),
/// which is exact also for singular `A` (e.g. a free mass). Returns
/// `(A_dis, B_dis)`; non-finite input gives NaN matrices.
///
/// # Panics
///
/// If `a` is not square or `b` does not have as many rows as `a`.
pub fn discretize(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let m = b.ncols();
    assert_eq!(a.ncols(), n, "discretize: A must be square");
    assert_eq!(b.nrows(), n, "discretize: B must have as many rows as A");
    if !dt.is_finite() || a.iter().chain(b.iter()).any(|x| !x.is_finite()) {
        return (DMatrix::from_element(n, n, f64::NAN), DMatrix::from_element(n, m, f64::NAN));
    }
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = if n + m == 0 { aug } else { aug.exp() };
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned())
}

/// Eigenvalue of the real Schur form: a real eigenvalue or a complex pair
/// `re ± i·im` with `im > 0`.
#[derive(Debug, Clone, Copy)]
enum Eig {
    Real(f64),
    Pair(f64, f64),
}

impl Eig {
    fn modulus(self) -> f64 {
        match self {
            Eig::Real(re) => re.abs(),
            Eig::Pair(re, im) => re.hypot(im),
        }
    }

    fn count(self) -> usize {
        match self {
            Eig::Real(_) => 1,
            Eig::Pair(..) => 2,
        }
    }
}

/// Eigenvalues of `a` from nalgebra's real Schur decomposition, with
/// bounded iterations and fallbacks (shift, orthogonal scrambling) for the
/// rare matrices on which the unshifted Francis iteration stalls.
fn schur_eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Eig>> {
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
fn zero_eigenvalue_multiplicity(a: &DMatrix<f64>) -> (usize, usize) {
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

fn cmp_pole(a: &Pole, b: &Pole) -> Ordering {
    a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im))
}

/// Sorts by real part, then imaginary part, where real parts that differ by
/// at most `tol` count as equal: after an exact sort by real part, runs of
/// neighbours closer than `tol` form a cluster that is ordered by imaginary
/// part. Round-off in otherwise equal real parts then cannot reorder poles.
fn sort_poles(poles: &mut [Pole], tol: f64) {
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

/// Symmetric part `(A + Aᵀ)/2`, or [`NumericError::NotSymmetric`] if the
/// asymmetry exceeds round-off (`max|Aᵢⱼ − Aⱼᵢ| > 1e-8·max|Aᵢⱼ|`).
fn symmetric_part(matrix: &'static str, a: &DMatrix<f64>) -> Result<DMatrix<f64>, NumericError> {
    let asym = (a - a.transpose()).amax();
    if asym > SYMMETRY_TOL * a.amax() {
        return Err(NumericError::NotSymmetric { matrix });
    }
    Ok((a + a.transpose()) * 0.5)
}

/// Undamped natural frequencies and mode shapes: `K φ = ω² M φ`.
///
/// `M` must be symmetric positive definite and `K` symmetric (both are
/// replaced by their symmetric parts, so round-off asymmetry is harmless).
/// Method: Cholesky `M = L Lᵀ`, symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`
/// (triangular solves, no inverse), `φ = L⁻ᵀ ψ`.
///
/// Modes are sorted by ascending `ω²` and mass-normalised (`φᵀMφ = 1`);
/// the component of largest magnitude of each mode is positive (components
/// within `1e-9` relative of the largest count as ties; the first wins).
/// `|ω²| ≤ 1e-9·max|ω²|` is a rigid-body mode with frequency exactly 0;
/// `ω² < 0` (statically unstable) is reported as `−sqrt(−ω²)/2π`.
/// Repeated frequencies have no unique mode shapes; any orthonormal basis
/// of the eigenspace may be returned.
///
/// # Errors
///
/// [`NumericError::DimensionMismatch`], [`NumericError::NonFinite`],
/// [`NumericError::NotSymmetric`] (asymmetry above `1e-8` relative),
/// [`NumericError::NotPositiveDefinite`] if the Cholesky factorisation of `M`
/// fails and [`NumericError::NoConvergence`] if the symmetric eigensolver
/// does not converge.
pub fn modes(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Modes, NumericError> {
    let dof = m.nrows();
    check_shape("M", m, dof, dof)?;
    check_shape("K", k, dof, dof)?;
    let ms = symmetric_part("M", m)?;
    let ks = symmetric_part("K", k)?;
    if dof == 0 {
        return Ok(Modes { frequencies_hz: Vec::new(), shapes: DMatrix::zeros(0, 0) });
    }

    let chol = Cholesky::new(ms.clone()).ok_or(NumericError::NotPositiveDefinite)?;
    let l = chol.l();
    // Y = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ for symmetric K.
    let x = l.solve_lower_triangular(&ks).ok_or(NumericError::NotPositiveDefinite)?;
    let y = l.solve_lower_triangular(&x.transpose()).ok_or(NumericError::NotPositiveDefinite)?;
    let y = (&y + y.transpose()) * 0.5;

    let eig = SymmetricEigen::try_new(y, f64::EPSILON, 100 * dof + 100).ok_or(NumericError::NoConvergence)?;
    let mut order: Vec<usize> = (0..dof).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]).then(i.cmp(&j)));

    let mut psi = DMatrix::zeros(dof, dof);
    for (col, &i) in order.iter().enumerate() {
        psi.set_column(col, &eig.eigenvectors.column(i));
    }
    let mut shapes = l.tr_solve_lower_triangular(&psi).ok_or(NumericError::NotPositiveDefinite)?;

    for j in 0..dof {
        let mut phi = shapes.column(j).into_owned();
        let modal_mass = (phi.transpose() * &ms * &phi)[(0, 0)];
        phi /= modal_mass.sqrt();
        let largest = phi.amax();
        if let Some(lead) = phi.iter().find(|x| x.abs() >= largest * (1.0 - SIGN_TIE_TOL)) {
            if *lead < 0.0 {
                phi.neg_mut();
            }
        }
        // Normalise -0.0 so that printed shapes are deterministic.
        phi.apply(|x| {
            if *x == 0.0 {
                *x = 0.0;
            }
        });
        shapes.set_column(j, &phi);
    }

    let omega2: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let max_abs = omega2.iter().map(|w| w.abs()).fold(0.0, f64::max);
    let frequencies_hz = omega2
        .iter()
        .map(|&w2| {
            if w2.abs() <= RIGID_BODY_TOL * max_abs || !w2.is_normal() {
                0.0
            } else if w2 > 0.0 {
                w2.sqrt() / (2.0 * PI)
            } else {
                -(-w2).sqrt() / (2.0 * PI)
            }
        })
        .collect();

    Ok(Modes { frequencies_hz, shapes })
}

/// Modal mass and stiffness matrices `(ΦᵀMΦ, ΦᵀKΦ)` of the mode shapes
/// `shapes` (columns are modes). For the shapes from [`modes`] these are `I`
/// and `diag(ω²)` up to round-off.
///
/// # Panics
///
/// If the dimensions of `m`, `k` and `shapes` do not fit together.
pub fn modal_orthogonality(m: &DMatrix<f64>, k: &DMatrix<f64>, shapes: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let pt = shapes.transpose();
    (&pt * m * shapes, &pt * k * shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, data)
    }

    fn zeros(n: usize) -> DMatrix<f64> {
        DMatrix::zeros(n, n)
    }

    fn rel_err(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    /// State-space matrix of `M q̈ + C q̇ + K q = 0` (no G, N, one dummy input).
    fn system(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
        let n = m.nrows();
        state_space(m, c, &zeros(n), k, &zeros(n), &DMatrix::zeros(n, 1)).unwrap().0
    }

    /// Classical RK4 for ż = A z + B u with constant u.
    fn rk4(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        z0: &DVector<f64>,
        u: &DVector<f64>,
        dt: f64,
        steps: usize,
    ) -> DVector<f64> {
        let h = dt / steps as f64;
        let bu = b * u;
        let rhs = |z: &DVector<f64>| a * z + &bu;
        let mut z = z0.clone();
        for _ in 0..steps {
            let k1 = rhs(&z);
            let k2 = rhs(&(&z + &k1 * (h / 2.0)));
            let k3 = rhs(&(&z + &k2 * (h / 2.0)));
            let k4 = rhs(&(&z + &k3 * h));
            z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        z
    }

    /// Compares (A_dis, B_dis) column by column with RK4 (unit initial
    /// states with u = 0, unit inputs from rest), relative to the column norm.
    fn assert_discretize_matches_rk4(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) {
        let (ad, bd) = discretize(a, b, dt);
        let n = a.nrows();
        let m = b.ncols();
        let steps = 4000;
        for j in 0..n {
            let mut z0 = DVector::zeros(n);
            z0[j] = 1.0;
            let z = rk4(a, b, &z0, &DVector::zeros(m), dt, steps);
            let err = (&z - ad.column(j)).norm() / z.norm();
            assert!(err < 1e-9, "A_dis column {j}: relative error {err:e}");
        }
        for j in 0..m {
            let mut u = DVector::zeros(m);
            u[j] = 1.0;
            let z = rk4(a, b, &DVector::zeros(n), &u, dt, steps);
            let err = (&z - bd.column(j)).norm() / z.norm();
            assert!(err < 1e-9, "B_dis column {j}: relative error {err:e}");
        }
    }

    #[test]
    fn state_space_blocks_match_explicit_formula() {
        let m = mat(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let c = mat(2, 2, &[0.3, -0.1, -0.1, 0.2]);
        let g = mat(2, 2, &[0.0, 0.7, -0.7, 0.0]);
        let k = mat(2, 2, &[40.0, -10.0, -10.0, 20.0]);
        let n = mat(2, 2, &[0.0, 1.5, -1.5, 0.0]);
        let f = mat(2, 3, &[1.0, 0.0, 2.0, 0.0, 1.0, -1.0]);
        let (a, b) = state_space(&m, &c, &g, &k, &n, &f).unwrap();
        assert_eq!(a.shape(), (4, 4));
        assert_eq!(b.shape(), (4, 3));
        let minv = m.clone().try_inverse().unwrap();
        let lower_left = -&minv * (&k + &n);
        let lower_right = -&minv * (&c + &g);
        let input = &minv * &f;
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(a[(i, j)], 0.0);
                assert_eq!(a[(i, 2 + j)], if i == j { 1.0 } else { 0.0 });
                assert!((a[(2 + i, j)] - lower_left[(i, j)]).abs() < 1e-13);
                assert!((a[(2 + i, 2 + j)] - lower_right[(i, j)]).abs() < 1e-13);
            }
            for j in 0..3 {
                assert_eq!(b[(i, j)], 0.0);
                assert!((b[(2 + i, j)] - input[(i, j)]).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn state_space_rejects_singular_mass_and_bad_shapes() {
        let m = mat(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let z = zeros(2);
        let f = DMatrix::zeros(2, 1);
        assert_eq!(state_space(&m, &z, &z, &z, &z, &f), Err(NumericError::SingularMass));
        // Round-off singular: rank one up to 1e-17.
        let m = mat(2, 2, &[1.0, 0.1, 0.1, 0.01 + 1e-18]);
        assert_eq!(state_space(&m, &z, &z, &z, &z, &f), Err(NumericError::SingularMass));
        let err = state_space(&DMatrix::identity(2, 2), &zeros(3), &z, &z, &z, &f).unwrap_err();
        assert_eq!(err, NumericError::DimensionMismatch { matrix: "C", expected: (2, 2), found: (3, 3) });
        assert_eq!(err.to_string(), "matrix C is 3x3, expected 2x2");
        let mut k = zeros(2);
        k[(0, 1)] = f64::NAN;
        assert_eq!(
            state_space(&DMatrix::identity(2, 2), &z, &z, &k, &z, &f),
            Err(NumericError::NonFinite { matrix: "K" })
        );
    }

    #[test]
    fn sdof_pole_pair_gives_natural_frequency_and_damping_ratio() {
        let (m, c, k) = (2.5, 1.2, 400.0);
        let a = system(&mat(1, 1, &[m]), &mat(1, 1, &[c]), &mat(1, 1, &[k]));
        let p = poles(&a);
        assert_eq!(p.len(), 2);
        // Exact conjugates, negative imaginary part first.
        assert_eq!(p[0].re, p[1].re);
        assert_eq!(p[0].im, -p[1].im);
        assert!(p[1].im > 0.0);
        assert!(rel_err(p[0].re, -c / (2.0 * m)) < 1e-12);
        let pairs = pole_pairs(&p);
        assert_eq!(pairs.len(), 1);
        let f_expected = (k / m).sqrt() / (2.0 * PI);
        let d_expected = c / (2.0 * (k * m).sqrt());
        assert!(rel_err(pairs[0].frequency_hz, f_expected) < 1e-12);
        assert!(rel_err(pairs[0].damping_ratio, d_expected) < 1e-12);
        assert!(is_stable(&p));
    }

    #[test]
    fn overdamped_sdof_has_two_real_poles_and_no_pair() {
        // m s² + c s + k = 0 with c² > 4mk: s = (−c ± sqrt(c² − 4mk)) / 2m.
        let (m, c, k) = (1.0, 10.0, 9.0);
        let p = poles(&system(&mat(1, 1, &[m]), &mat(1, 1, &[c]), &mat(1, 1, &[k])));
        assert_eq!(p.iter().map(|p| p.im).collect::<Vec<_>>(), vec![0.0, 0.0]);
        assert!(rel_err(p[0].re, -9.0) < 1e-13);
        assert!(rel_err(p[1].re, -1.0) < 1e-13);
        assert!(pole_pairs(&p).is_empty());
        assert!(is_stable(&p));
    }

    #[test]
    fn undamped_two_dof_chain_matches_analytic_frequencies() {
        // wall –k1– m1 –k2– m2 –k3– wall
        let (m1, m2, k1, k2, k3) = (1.5, 0.5, 300.0, 120.0, 80.0);
        let m = mat(2, 2, &[m1, 0.0, 0.0, m2]);
        let k = mat(2, 2, &[k1 + k2, -k2, -k2, k2 + k3]);
        // det(K − ω²M) = 0: a ω⁴ − b ω² + c = 0.
        let qa = m1 * m2;
        let qb = (k1 + k2) * m2 + (k2 + k3) * m1;
        let qc = (k1 + k2) * (k2 + k3) - k2 * k2;
        let disc = (qb * qb - 4.0 * qa * qc).sqrt();
        let w2 = [(qb - disc) / (2.0 * qa), (qb + disc) / (2.0 * qa)];
        let expected: Vec<f64> = w2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect();

        let md = modes(&m, &k).unwrap();
        for (got, want) in md.frequencies_hz.iter().zip(&expected) {
            assert!(rel_err(*got, *want) < 1e-12, "{got} vs {want}");
        }
        // Lower mode in phase, upper mode in antiphase.
        assert!(md.shapes[(0, 0)] * md.shapes[(1, 0)] > 0.0);
        assert!(md.shapes[(0, 1)] * md.shapes[(1, 1)] < 0.0);

        let p = poles(&system(&m, &zeros(2), &k));
        assert!(p.iter().all(|p| p.re == 0.0), "undamped poles {p:?}");
        let pairs = pole_pairs(&p);
        assert_eq!(pairs.len(), 2);
        for (pair, want) in pairs.iter().zip(&expected) {
            assert!(rel_err(pair.frequency_hz, *want) < 1e-12);
            assert_eq!(pair.damping_ratio, 0.0);
        }
        assert!(is_stable(&p));
    }

    #[test]
    fn free_free_two_masses_have_a_rigid_body_mode() {
        let (m1, m2, k) = (2.0, 3.0, 50.0);
        let m = mat(2, 2, &[m1, 0.0, 0.0, m2]);
        let kk = mat(2, 2, &[k, -k, -k, k]);
        let md = modes(&m, &kk).unwrap();
        assert_eq!(md.frequencies_hz[0], 0.0);
        let f1 = (k * (1.0 / m1 + 1.0 / m2)).sqrt() / (2.0 * PI);
        assert!(rel_err(md.frequencies_hz[1], f1) < 1e-12);
        // Rigid-body shape: both masses move together, φᵀMφ = 1.
        let rigid = 1.0 / (m1 + m2).sqrt();
        assert!(rel_err(md.shapes[(0, 0)], rigid) < 1e-12);
        assert!(rel_err(md.shapes[(1, 0)], rigid) < 1e-12);
        // Elastic mode: momentum-free, m1 φ1 + m2 φ2 = 0.
        assert!((m1 * md.shapes[(0, 1)] + m2 * md.shapes[(1, 1)]).abs() < 1e-12);

        // The state-space matrix has a double pole at 0 (Jordan block):
        // it comes out exactly 0 and counts as stable.
        let p = poles(&system(&m, &zeros(2), &kk));
        assert_eq!(p.iter().filter(|p| p.re == 0.0 && p.im == 0.0).count(), 2);
        assert!(is_stable(&p));
        let pairs = pole_pairs(&p);
        assert_eq!(pairs.len(), 1);
        assert!(rel_err(pairs[0].frequency_hz, f1) < 1e-12);
    }

    #[test]
    fn free_chain_poles_snap_jordan_zero_exactly() {
        // Without snapping, nalgebra finds the defective double pole at 0
        // only to ~1e-8, with a spurious positive real part.
        let n = 8;
        let mut k = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            k[(i, i)] += 1.0;
            k[(i + 1, i + 1)] += 1.0;
            k[(i, i + 1)] -= 1.0;
            k[(i + 1, i)] -= 1.0;
        }
        let p = poles(&system(&DMatrix::identity(n, n), &zeros(n), &k));
        assert_eq!(p.iter().filter(|p| p.re == 0.0 && p.im == 0.0).count(), 2);
        assert!(p.iter().all(|p| p.re == 0.0));
        assert!(is_stable(&p));
        // Free-free unit chain: ω_j = 2 sin(jπ / 2n).
        let pairs = pole_pairs(&p);
        assert_eq!(pairs.len(), n - 1);
        for (j, pair) in pairs.iter().enumerate() {
            let w = 2.0 * ((j + 1) as f64 * PI / (2.0 * n as f64)).sin();
            assert!(rel_err(pair.frequency_hz * 2.0 * PI, w) < 1e-12);
        }
    }

    #[test]
    fn inverted_pendulum_is_unstable_with_negative_frequency() {
        // m l² θ̈ + c θ̇ − m g l θ = 0
        let (mass, l, grav, c) = (0.8, 0.6, 9.81, 0.05);
        let m = mat(1, 1, &[mass * l * l]);
        let k = mat(1, 1, &[-mass * grav * l]);
        let p = poles(&system(&m, &mat(1, 1, &[c]), &k));
        assert!(!is_stable(&p));
        assert!(p.iter().all(|p| p.im == 0.0));
        assert!(pole_pairs(&p).is_empty());
        // Undamped: λ = ±sqrt(g/l).
        let p0 = poles(&system(&m, &zeros(1), &k));
        assert!(rel_err(p0[1].re, (grav / l).sqrt()) < 1e-12);
        assert!(rel_err(p0[0].re, -(grav / l).sqrt()) < 1e-12);
        assert!(!is_stable(&p0));
        let md = modes(&m, &k).unwrap();
        let expected = -(grav / l).sqrt() / (2.0 * PI);
        assert!(rel_err(md.frequencies_hz[0], expected) < 1e-12);
    }

    #[test]
    fn modal_orthogonality_gives_identity_and_diagonal_stiffness() {
        // Coupled (non-diagonal) mass matrix, as for a double pendulum.
        let m = mat(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let k = mat(3, 3, &[900.0, -300.0, 0.0, -300.0, 500.0, -200.0, 0.0, -200.0, 200.0]);
        let md = modes(&m, &k).unwrap();
        let (mm, kk) = modal_orthogonality(&m, &k, &md.shapes);
        let kmax = kk.amax();
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((mm[(i, j)] - id).abs() < 1e-12, "PhiT M Phi = {mm}");
                if i != j {
                    assert!(kk[(i, j)].abs() < 1e-12 * kmax, "PhiT K Phi = {kk}");
                }
            }
            let w = 2.0 * PI * md.frequencies_hz[i];
            assert!(rel_err(kk[(i, i)], w * w) < 1e-12);
            // Residual K φ − ω² M φ.
            let phi = md.shapes.column(i);
            let res = (&k * phi - &m * phi * (w * w)).norm();
            assert!(res < 1e-11 * kmax);
            // Sign convention: largest-magnitude component positive.
            let lead = phi.iter().copied().max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap();
            assert!(lead > 0.0);
        }
        assert!(md.frequencies_hz.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn modes_reject_invalid_matrices() {
        let k = mat(2, 2, &[2.0, -1.0, -1.0, 2.0]);
        let indefinite = mat(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(modes(&indefinite, &k), Err(NumericError::NotPositiveDefinite));
        let asym = mat(2, 2, &[2.0, -1.0, 0.0, 2.0]);
        assert_eq!(modes(&DMatrix::identity(2, 2), &asym), Err(NumericError::NotSymmetric { matrix: "K" }));
        // Round-off asymmetry is accepted (symmetric part used).
        let nearly = mat(2, 2, &[2.0, -1.0, -1.0 + 1e-15, 2.0]);
        let md = modes(&DMatrix::identity(2, 2), &nearly).unwrap();
        assert!(rel_err(md.frequencies_hz[0], 1.0 / (2.0 * PI)) < 1e-12);
        assert!(rel_err(md.frequencies_hz[1], 3f64.sqrt() / (2.0 * PI)) < 1e-12);
        assert!(matches!(
            modes(&DMatrix::identity(2, 2), &zeros(3)),
            Err(NumericError::DimensionMismatch { matrix: "K", .. })
        ));
    }

    #[test]
    fn antisymmetric_mode_sign_tie_picks_first_component() {
        // Symmetric 2-mass chain: the antiphase mode is (a, −a); the tie
        // goes to the first component, which is made positive.
        let m = DMatrix::identity(2, 2);
        let k = mat(2, 2, &[2.0, -1.0, -1.0, 2.0]);
        let md = modes(&m, &k).unwrap();
        let a = 0.5f64.sqrt();
        assert!((md.shapes[(0, 0)] - a).abs() < 1e-15 && (md.shapes[(1, 0)] - a).abs() < 1e-15);
        assert!((md.shapes[(0, 1)] - a).abs() < 1e-15 && (md.shapes[(1, 1)] + a).abs() < 1e-15);
    }

    #[test]
    fn discretize_matches_rk4_for_damped_two_dof() {
        let m = mat(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let c = mat(2, 2, &[0.4, -0.1, -0.1, 0.3]);
        let k = mat(2, 2, &[60.0, -20.0, -20.0, 30.0]);
        let f = mat(2, 2, &[1.0, 0.0, -0.5, 2.0]);
        let (a, b) = state_space(&m, &c, &zeros(2), &k, &zeros(2), &f).unwrap();
        assert_discretize_matches_rk4(&a, &b, 0.05);
        assert_discretize_matches_rk4(&a, &b, 0.7);
    }

    #[test]
    fn discretize_is_exact_for_singular_free_mass() {
        let (mass, dt) = (3.0, 0.25);
        let a = mat(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = mat(2, 1, &[0.0, 1.0 / mass]);
        let (ad, bd) = discretize(&a, &b, dt);
        let ad_expected = mat(2, 2, &[1.0, dt, 0.0, 1.0]);
        assert!((&ad - ad_expected).amax() < 1e-15);
        assert!(rel_err(bd[(0, 0)], dt * dt / (2.0 * mass)) < 1e-14);
        assert!(rel_err(bd[(1, 0)], dt / mass) < 1e-14);
        assert_discretize_matches_rk4(&a, &b, dt);
    }

    #[test]
    fn discretize_undamped_oscillator_is_a_rotation() {
        // A = [[0, 1], [−ω², 0]]: e^{AΔt} = [[cos, sin/ω], [−ω sin, cos]].
        let (w, dt) = (7.0, 0.3);
        let a = mat(2, 2, &[0.0, 1.0, -w * w, 0.0]);
        let b = mat(2, 1, &[0.0, 1.0]);
        let (ad, bd) = discretize(&a, &b, dt);
        let (s, co) = (w * dt).sin_cos();
        let expected = mat(2, 2, &[co, s / w, -w * s, co]);
        assert!((&ad - expected).amax() < 1e-14);
        // B_dis = ∫ e^{Aτ} dτ [0; 1] = [(1 − cos)/ω²; sin/ω].
        assert!(rel_err(bd[(0, 0)], (1.0 - co) / (w * w)) < 1e-13);
        assert!(rel_err(bd[(1, 0)], s / w) < 1e-13);
    }

    #[test]
    fn gyroscopic_system_has_purely_imaginary_poles() {
        // q̈ + G q̇ + K q = 0, G skew: det(λ²I + λG + K) = λ⁴ + (k1+k2+g²)λ² + k1k2.
        let (k1, k2, gy) = (4.0, 9.0, 1.5);
        let m = DMatrix::identity(2, 2);
        let g = mat(2, 2, &[0.0, gy, -gy, 0.0]);
        let k = mat(2, 2, &[k1, 0.0, 0.0, k2]);
        let (a, _) = state_space(&m, &zeros(2), &g, &k, &zeros(2), &DMatrix::zeros(2, 1)).unwrap();
        let p = poles(&a);
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|p| p.re == 0.0 && p.im != 0.0), "{p:?}");
        assert!(is_stable(&p));
        let s = k1 + k2 + gy * gy;
        let d = (s * s - 4.0 * k1 * k2).sqrt();
        let w = [((s - d) / 2.0).sqrt(), ((s + d) / 2.0).sqrt()];
        let pairs = pole_pairs(&p);
        for (pair, w) in pairs.iter().zip(w) {
            assert!(rel_err(pair.frequency_hz * 2.0 * PI, w) < 1e-12);
            assert_eq!(pair.damping_ratio, 0.0);
        }
        // Sorted: same real part, ascending imaginary part.
        assert_eq!(p[0].im, -w_max(&p));
        assert_eq!(p[3].im, w_max(&p));
    }

    fn w_max(p: &[Pole]) -> f64 {
        p.iter().map(|p| p.im).fold(f64::MIN, f64::max)
    }

    #[test]
    fn circulatory_follower_force_destabilises() {
        // Ziegler-type: undamped with circulatory N beyond flutter → a pole
        // with positive real part (flutter instability).
        let m = DMatrix::identity(2, 2);
        let k = mat(2, 2, &[2.0, -1.0, -1.0, 1.0]);
        let n = mat(2, 2, &[0.0, 3.0, -3.0, 0.0]);
        let (a, _) = state_space(&m, &zeros(2), &zeros(2), &k, &n, &DMatrix::zeros(2, 1)).unwrap();
        let p = poles(&a);
        // λ⁴ + 3λ² + (1 + 9) = 0 → λ² = (−3 ± i·sqrt(31))/2: complex, so
        // two poles have Re λ > 0.
        assert_eq!(p.iter().filter(|p| p.re > 0.0).count(), 2);
        assert!(!is_stable(&p));
        let product: f64 = p.iter().map(|p| p.re.hypot(p.im)).product();
        assert!(rel_err(product, 10.0) < 1e-12);
    }

    #[test]
    fn pole_sorting_is_deterministic_and_conjugates_exact() {
        // Block diagonal with known eigenvalues, hidden by a permutation.
        let blocks = mat(
            5,
            5,
            &[
                -1.0, 2.0, 0.0, 0.0, 0.0, //
                -2.0, -1.0, 0.0, 0.0, 0.0, //
                0.0, 0.0, 3.0, 0.0, 0.0, //
                0.0, 0.0, 0.0, -1.0, 0.0, //
                0.0, 0.0, 0.0, 0.0, -5.0,
            ],
        );
        let expected = [
            Pole { re: -5.0, im: 0.0 },
            Pole { re: -1.0, im: -2.0 },
            Pole { re: -1.0, im: 0.0 },
            Pole { re: -1.0, im: 2.0 },
            Pole { re: 3.0, im: 0.0 },
        ];
        let perm = [3usize, 0, 4, 2, 1];
        let mut pm = DMatrix::zeros(5, 5);
        for (i, &j) in perm.iter().enumerate() {
            pm[(i, j)] = 1.0;
        }
        let a = &pm * &blocks * pm.transpose();
        let p1 = poles(&blocks);
        let p2 = poles(&a);
        // Same order for both, although the permuted matrix gives real parts
        // that differ in the last bits (-1 vs -1.0000000000000002).
        for p in [&p1, &p2] {
            for (got, want) in p.iter().zip(&expected) {
                assert!((got.re - want.re).abs() < 1e-14 && (got.im - want.im).abs() < 1e-14, "{p:?}");
            }
            assert_eq!(p[1].re, p[3].re);
            assert_eq!(p[1].im, -p[3].im);
        }
        // Bitwise repeatable.
        assert_eq!(poles(&a), p2);
        assert!(!is_stable(&p1));
        let pairs = pole_pairs(&p1);
        assert_eq!(pairs.len(), 1);
        assert!(rel_err(pairs[0].damping_ratio, 1.0 / 5f64.sqrt()) < 1e-14);
    }

    #[test]
    fn poles_survive_matrices_that_stall_plain_schur() {
        // Cyclic 6×6 companion-like matrix: nalgebra's unshifted Francis
        // iteration stalls on it; λ⁶ = 1.7.
        let n = 6;
        let mut a = DMatrix::zeros(n, n);
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        a[(0, n - 1)] = 1.7;
        let p = poles(&a);
        let r = 1.7f64.powf(1.0 / 6.0);
        assert_eq!(p.len(), 6);
        for pole in &p {
            assert!(rel_err(pole.re.hypot(pole.im), r) < 1e-12);
        }
        assert!(rel_err(p[5].re, r) < 1e-12 && p[5].im == 0.0);
        assert!(rel_err(p[0].re, -r) < 1e-12 && p[0].im == 0.0);
    }

    #[test]
    fn stability_tolerance_and_edge_cases() {
        let on_axis = [Pole { re: 0.0, im: -3.0 }, Pole { re: 0.0, im: 3.0 }];
        assert!(is_stable(&on_axis));
        assert!(is_stable(&[Pole { re: 5e-10, im: 0.0 }]));
        assert!(!is_stable(&[Pole { re: 2e-9, im: 0.0 }]));
        // Relative to max|λ| = 1e3: 5e-7 is noise, 2e-6 is not.
        assert!(is_stable(&[Pole { re: 5e-7, im: 1e3 }]));
        assert!(!is_stable(&[Pole { re: 2e-6, im: 1e3 }]));
        assert!(!is_stable(&[Pole { re: f64::NAN, im: 0.0 }]));
        assert!(is_stable(&[]));
        assert!(!is_stable(&[Pole { re: f64::INFINITY, im: 0.0 }]));
        assert_eq!(poles(&DMatrix::zeros(3, 3)), vec![Pole { re: 0.0, im: 0.0 }; 3]);
        assert_eq!(poles(&mat(1, 1, &[-4.0])), vec![Pole { re: -4.0, im: 0.0 }]);
        assert!(poles(&DMatrix::zeros(0, 0)).is_empty());
        let mut bad = DMatrix::identity(2, 2);
        bad[(0, 1)] = f64::INFINITY;
        assert!(poles(&bad).iter().all(|p| p.re.is_nan()));
        assert!(!is_stable(&poles(&bad)));
    }
}
