//! Unit tests of the numeric analysis.

use nalgebra::DVector;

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
fn rk4(a: &DMatrix<f64>, b: &DMatrix<f64>, z0: &DVector<f64>, u: &DVector<f64>, dt: f64, steps: usize) -> DVector<f64> {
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
    assert_eq!(state_space(&DMatrix::identity(2, 2), &z, &z, &k, &z, &f), Err(NumericError::NonFinite { matrix: "K" }));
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
