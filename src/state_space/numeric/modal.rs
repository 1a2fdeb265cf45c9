//! The undamped eigenproblem K φ = ω² M φ: frequencies and mass-normalised modes.

use nalgebra::{Cholesky, DMatrix, SymmetricEigen};

use super::*;

/// Symmetric part `(A + Aᵀ)/2`, or [`NumericError::NotSymmetric`] if the
/// asymmetry exceeds round-off (`max|Aᵢⱼ − Aⱼᵢ| > 1e-8·max|Aᵢⱼ|`).
pub(super) fn symmetric_part(matrix: &'static str, a: &DMatrix<f64>) -> Result<DMatrix<f64>, NumericError> {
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
