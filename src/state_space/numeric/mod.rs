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

mod modal;
mod spectrum;
#[cfg(test)]
mod tests;

use std::f64::consts::PI;
use std::fmt;

use nalgebra::DMatrix;

pub use modal::{modal_orthogonality, modes};
pub use spectrum::{is_stable, pole_pairs, poles};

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
    check_shape("K", k, dof, dof)?;
    constrained_state_space(m, c, g, k, n, f, &DMatrix::zeros(dof, dof), &DMatrix::identity(dof, dof))
}

/// The state-space model of a constrained linear model (see
/// [`crate::linearize::constrained`]) with `z = [Δq_s; Δq̇_i]`:
///
/// ```text
/// A = [      E          T_s    ]      B = [   0   ]
///     [ −M⁻¹(K+N)  −M⁻¹(C+G) ]          [ M⁻¹F  ]
/// ```
///
/// `m`, `c`, `g` are `f_i × f_i`, `k`, `n` are `f_i × f_s`, `e` is `f_s × f_s` and
/// `ts` is `f_s × f_i`. Errors as [`state_space`].
#[allow(clippy::too_many_arguments)]
pub fn constrained_state_space(
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    g: &DMatrix<f64>,
    k: &DMatrix<f64>,
    n: &DMatrix<f64>,
    f: &DMatrix<f64>,
    e: &DMatrix<f64>,
    ts: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), NumericError> {
    let dof = m.nrows();
    let fs = e.nrows();
    let inputs = f.ncols();
    check_shape("M", m, dof, dof)?;
    check_shape("C", c, dof, dof)?;
    check_shape("G", g, dof, dof)?;
    check_shape("K", k, dof, fs)?;
    check_shape("N", n, dof, fs)?;
    check_shape("F", f, dof, inputs)?;
    check_shape("E", e, fs, fs)?;
    check_shape("T_s", ts, fs, dof)?;
    let mut a = DMatrix::zeros(fs + dof, fs + dof);
    let mut b = DMatrix::zeros(fs + dof, inputs);
    a.view_mut((0, 0), (fs, fs)).copy_from(e);
    a.view_mut((0, fs), (fs, dof)).copy_from(ts);
    if dof == 0 {
        return Ok((a, b));
    }
    let lu = m.clone().lu();
    let scale = m.amax();
    let pivot_tol = dof as f64 * f64::EPSILON * scale;
    if scale == 0.0 || lu.u().diagonal().iter().any(|p| p.abs() <= pivot_tol) {
        return Err(NumericError::SingularMass);
    }
    let mut rhs = DMatrix::zeros(dof, fs + dof + inputs);
    rhs.columns_mut(0, fs).copy_from(&(k + n));
    rhs.columns_mut(fs, dof).copy_from(&(c + g));
    rhs.columns_mut(fs + dof, inputs).copy_from(f);
    let sol = lu.solve(&rhs).ok_or(NumericError::SingularMass)?;
    if sol.iter().any(|x| !x.is_finite()) {
        return Err(NumericError::SingularMass);
    }
    a.view_mut((fs, 0), (dof, fs)).copy_from(&(-sol.columns(0, fs)));
    a.view_mut((fs, fs), (dof, dof)).copy_from(&(-sol.columns(fs, dof)));
    b.view_mut((fs, 0), (dof, inputs)).copy_from(&sol.columns(fs + dof, inputs));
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
