//! The frequency response (issue 16) against the notes' closed forms (4.4.1–4.4.3) and
//! a direct complex solve with matrices written from the notes (5.3), not derived.

use std::f64::consts::PI;

use eomgen::frf::{self, Excitation, Spec};
use nalgebra::{Complex, DMatrix};

fn derive(json: &str) -> eomgen::Derivation {
    eomgen::derive(eomgen::model::from_str(json).unwrap(), &eomgen::Options::default()).unwrap()
}

fn example(name: &str) -> eomgen::Derivation {
    let p = format!("{}/examples/models/{name}.json", env!("CARGO_MANIFEST_DIR"));
    eomgen::derive(eomgen::model::load(std::path::Path::new(&p)).unwrap(), &eomgen::Options::default()).unwrap()
}

fn response(d: &eomgen::Derivation, e: Excitation, range: &str) -> frf::Frf {
    let spec = Spec::parse(range, false, e.clone()).unwrap();
    frf::compute(&frf::plant(d, &e).unwrap(), &spec.frequencies())
}

// spring_mass_damper.json: m = 2, k = 800, c = 4; outputs position = x, spring_force = k x.
const M: f64 = 2.0;
const K: f64 = 800.0;
const C: f64 = 4.0;

fn omega0() -> f64 {
    (K / M).sqrt()
}

fn damping() -> f64 {
    C / (2.0 * (K * M).sqrt())
}

/// The lag φ of the notes (4.110), in degrees, continuous through resonance.
fn lag_deg(eta: f64, dd: f64) -> f64 {
    (2.0 * dd * eta).atan2(1.0 - eta * eta).to_degrees()
}

#[test]
fn sdof_force_magnitude_and_phase_match_closed_form_at_400_frequencies() {
    let d = example("spring_mass_damper");
    let r = response(&d, Excitation::Force, "0.05:50:400");
    assert_eq!(r.frequencies_hz.len(), 400);
    assert_eq!(r.outputs, ["position", "spring_force"]);
    assert_eq!(r.inputs, ["F"]);
    for (n, f) in r.frequencies_hz.iter().enumerate() {
        let w = 2.0 * PI * f;
        let exact = 1.0 / ((K - M * w * w).powi(2) + (C * w).powi(2)).sqrt();
        let got = r.magnitude[0][0][n];
        assert!((got - exact).abs() <= 1e-10 * exact, "f = {f}: |H| = {got}, closed form {exact}");
        let spring = r.magnitude[1][0][n];
        assert!((spring - K * exact).abs() <= 1e-10 * K * exact);
        // Phase: −φ with tan φ = cΩ / (k − mΩ²).
        let phase = -(C * w).atan2(K - M * w * w).to_degrees();
        assert!((r.phase_deg[0][0][n] - phase).abs() <= 1e-10, "f = {f}: {} vs {phase}", r.phase_deg[0][0][n]);
        let eta = w / omega0();
        assert!((r.phase_deg[0][0][n] + lag_deg(eta, damping())).abs() <= 1e-10);
    }
    // the grid is logarithmic, first and last exactly the bounds
    assert_eq!(r.frequencies_hz[0], 0.05);
    assert_eq!(r.frequencies_hz[399], 50.0);
    let ratio = r.frequencies_hz[1] / r.frequencies_hz[0];
    assert!((r.frequencies_hz[200] / r.frequencies_hz[199] - ratio).abs() < 1e-12);
}

#[test]
fn sdof_peak_is_at_omega0_sqrt_1_minus_2d2() {
    let d = example("spring_mass_damper");
    let r = response(&d, Excitation::Force, "0.5:20:57");
    let dd = damping();
    let expected = omega0() * (1.0 - 2.0 * dd * dd).sqrt() / (2.0 * PI);
    let p: Vec<_> = r.peaks.iter().filter(|p| p.output == 0).collect();
    assert_eq!(p.len(), 1, "{:?}", r.peaks);
    assert!((p[0].frequency_hz - expected).abs() < 1e-7 * expected, "{} vs {expected}", p[0].frequency_hz);
    // C_max = F/k / (2D sqrt(1 − D²)) (4.112), far above the nearest grid value
    let cmax = 1.0 / K / (2.0 * dd * (1.0 - dd * dd).sqrt());
    assert!((p[0].magnitude - cmax).abs() < 1e-10 * cmax);
    let grid_max = r.magnitude[0][0].iter().cloned().fold(0.0, f64::max);
    assert!(p[0].magnitude > grid_max);
}

#[test]
fn unbalance_gives_v3() {
    let d = example("spring_mass_damper");
    let r = response(&d, Excitation::Unbalance, "0.1:30:400");
    let dd = damping();
    for (n, f) in r.frequencies_hz.iter().enumerate() {
        let eta = 2.0 * PI * f / omega0();
        let v3 = eta * eta / ((1.0 - eta * eta).powi(2) + 4.0 * dd * dd * eta * eta).sqrt();
        // x̂ = (m_u e / m) V3 (4.116): per unit unbalance, m |H| = V3
        let got = M * r.magnitude[0][0][n];
        assert!((got - v3).abs() <= 1e-10 * v3, "η = {eta}: {got} vs {v3}");
        assert!((r.phase_deg[0][0][n] + lag_deg(eta, dd)).abs() <= 1e-9);
    }
    // the peak of V3 lies at η = 1/sqrt(1 − 2D²)
    let p = r.peaks.iter().find(|p| p.output == 0).unwrap();
    let expected = omega0() / (1.0 - 2.0 * dd * dd).sqrt() / (2.0 * PI);
    assert!((p.frequency_hz - expected).abs() < 1e-7 * expected);
}

/// The SDOF oscillator on a moving support x0 (4.119: spring only; 4.123: spring and damper).
fn ground_model(damper_on_ground: bool) -> String {
    let dissipation = if damper_on_ground { "1/2*c*(x_dot - v0)^2" } else { "1/2*c*x_dot^2" };
    format!(
        r#"{{"name": "ground", "coordinates": ["x"],
        "parameters": {{"m": 2, "k": 800, "c": 4, "x0": 0, "v0": 0}},
        "bodies": [{{"name": "mass", "mass": "m", "position": ["x", "0", "0"]}}],
        "potential": "1/2*k*(x - x0)^2", "dissipation": "{dissipation}",
        "linearize": {{"point": {{"x": "0"}}}}}}"#
    )
}

#[test]
fn ground_motion_gives_v1_and_v2() {
    let dd = damping();
    let case1 = derive(&ground_model(false));
    let r1 = response(&case1, Excitation::Ground { displacement: "x0".into(), rate: None }, "0.1:30:400");
    let case2 = derive(&ground_model(true));
    let r2 = response(&case2, Excitation::Ground { displacement: "x0".into(), rate: Some("v0".into()) }, "0.1:30:400");
    assert_eq!(r1.inputs, ["x0"]);
    for (n, f) in r1.frequencies_hz.iter().enumerate() {
        let eta = 2.0 * PI * f / omega0();
        let den = ((1.0 - eta * eta).powi(2) + 4.0 * dd * dd * eta * eta).sqrt();
        let v1 = 1.0 / den;
        let v2 = (1.0 + 4.0 * dd * dd * eta * eta).sqrt() / den;
        assert!((r1.magnitude[0][0][n] - v1).abs() <= 1e-10 * v1, "η = {eta}");
        assert!((r1.phase_deg[0][0][n] + lag_deg(eta, dd)).abs() <= 1e-9);
        assert!((r2.magnitude[0][0][n] - v2).abs() <= 1e-10 * v2, "η = {eta}");
        // tan φ = 2Dη³ / (1 − η² + 4D²η²) (4.125)
        let lag2 = (2.0 * dd * eta.powi(3)).atan2(1.0 - eta * eta + 4.0 * dd * dd * eta * eta).to_degrees();
        assert!((r2.phase_deg[0][0][n] + lag2).abs() <= 1e-9, "η = {eta}: {} vs {lag2}", r2.phase_deg[0][0][n]);
    }
}

#[test]
fn ground_motion_needs_a_parameter() {
    let d = derive(&ground_model(true));
    let e = frf::plant(&d, &Excitation::Ground { displacement: "y0".into(), rate: None }).unwrap_err().to_string();
    assert!(e.contains("`y0` is not a parameter") && e.contains("x0"), "{e}");
}

/// The three-mass chain of notes eq. 5.3 with the parameters of three_mass_chain.json.
fn chain_matrices() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (m1, m2, m3, k1, k2, k3, c1) = (1.0, 2.0, 1.5, 1000.0, 500.0, 800.0, 5.0);
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![m1, m2, m3]));
    let k = DMatrix::from_row_slice(3, 3, &[k1 + k2 + k3, -k2, -k3, -k2, k2, 0.0, -k3, 0.0, k3]);
    let mut c = DMatrix::zeros(3, 3);
    c[(0, 0)] = c1;
    (m, c, k)
}

#[test]
fn mdof_chain_equals_direct_complex_solve_and_peaks_at_damped_frequencies() {
    let d = example("three_mass_chain");
    let r = response(&d, Excitation::Force, "1:20:600");
    assert_eq!(r.outputs, ["x3", "ground_force", "a1"]);
    assert_eq!(r.inputs, ["F1", "F2", "F3"]);
    let (m, c, k) = chain_matrices();
    for (n, f) in r.frequencies_hz.iter().enumerate() {
        let w = 2.0 * PI * f;
        let z = DMatrix::from_fn(3, 3, |i, j| Complex::new(k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)]));
        let x = z.lu().solve(&DMatrix::<Complex<f64>>::identity(3, 3)).unwrap();
        let iw = Complex::new(0.0, w);
        for i in 0..3 {
            let ys = [x[(2, i)], (iw * 5.0 + 1000.0) * x[(0, i)], iw * iw * x[(0, i)]];
            for (o, y) in ys.iter().enumerate() {
                let got = r.magnitude[o][i][n];
                assert!(
                    (got - y.norm()).abs() <= 1e-10 * y.norm(),
                    "f = {f}, output {o}, input {i}: {got} vs {}",
                    y.norm()
                );
                let phase = r.phase_deg[o][i][n].to_radians();
                let unit = Complex::new(phase.cos(), phase.sin());
                assert!((unit - y / y.norm()).norm() <= 1e-10, "f = {f}, output {o}, input {i}: phase");
            }
        }
    }
    // Every curve peaks once per mode, near the damped natural frequency |Im λ| / 2π
    // (within the half-power half-width D·f: non-proportional damping and the
    // neighbouring modes shift a peak by O(D²) of f), and exactly at the maximum of the
    // direct solve above: a golden-section search on its values, to 1e-8.
    let y_of = |o: usize, i: usize, f: f64| -> f64 {
        let w = 2.0 * PI * f;
        let z = DMatrix::from_fn(3, 3, |i, j| Complex::new(k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)]));
        let mut e = DMatrix::<Complex<f64>>::zeros(3, 1);
        e[i] = Complex::new(1.0, 0.0);
        let x = z.lu().solve(&e).unwrap();
        let iw = Complex::new(0.0, w);
        [x[2], (iw * 5.0 + 1000.0) * x[0], iw * iw * x[0]][o].norm()
    };
    let ratio = grid_ratio(&r);
    let n = d.numeric.as_ref().unwrap();
    let mut modes: Vec<(f64, f64)> =
        n.poles.iter().filter(|p| p.im > 0.0).map(|p| (p.im / (2.0 * PI), -p.re / p.re.hypot(p.im))).collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(modes.len(), 3);
    for o in 0..3 {
        for i in 0..3 {
            let peaks: Vec<f64> =
                r.peaks.iter().filter(|p| p.output == o && p.input == i).map(|p| p.frequency_hz).collect();
            assert_eq!(peaks.len(), 3, "output {o}, input {i}: {peaks:?}");
            for (p, (fd, dd)) in peaks.iter().zip(&modes) {
                assert!(
                    (p - fd).abs() < dd * fd,
                    "output {o}, input {i}: peak {p} Hz vs damped natural frequency {fd} Hz"
                );
                let golden = golden_max(|f| y_of(o, i, f), p / ratio, p * ratio);
                assert!(
                    (p - golden).abs() <= 1e-8 * golden,
                    "output {o}, input {i}: peak {p} Hz vs golden section {golden} Hz"
                );
            }
        }
    }
    // the lightly damped second mode (D = 0.005) to 0.1 %
    let x3_f3: Vec<f64> = r.peaks.iter().filter(|p| p.output == 0 && p.input == 2).map(|p| p.frequency_hz).collect();
    assert!((x3_f3[1] - modes[1].0).abs() < 1e-3 * modes[1].0);
}

#[test]
fn solve_per_frequency_equals_state_space_form() {
    // H = C_meas (iΩ − A)⁻¹ B + D_meas with the numeric A, B: the state-space route.
    let d = example("ground_excitation");
    let p = frf::plant(&d, &Excitation::Force).unwrap();
    let (a, b) = d.numeric.as_ref().unwrap().state_space.clone().unwrap();
    let cm = DMatrix::from_fn(p.cq.nrows(), 4, |i, j| if j < 2 { p.cq[(i, j)] } else { p.cv[(i, j - 2)] });
    for f in [0.3, 1.7, 4.2, 9.9] {
        let w = 2.0 * PI * f;
        let h = p.response(w).unwrap();
        let za = DMatrix::from_fn(4, 4, |i, j| Complex::new(-a[(i, j)], if i == j { w } else { 0.0 }));
        let bc = b.map(|x| Complex::new(x, 0.0));
        let x = za.lu().solve(&bc).unwrap();
        let y = cm.map(|x| Complex::new(x, 0.0)) * x + p.d0.map(|x| Complex::new(x, 0.0));
        // Per entry (the suite's rule): |H_ij − y_ij| ≤ 1e-10 · max(1, |H_ij|, |y_ij|).
        for (a, b) in h.iter().zip(y.iter()) {
            assert!((a - b).norm() <= 1e-10 * 1f64.max(a.norm()).max(b.norm()), "f = {f}: {a} vs {b}");
        }
    }
}

#[test]
fn spec_parsing() {
    let s = Spec::parse("1:100:3", false, Excitation::Force).unwrap();
    let f = s.frequencies();
    assert_eq!(f.len(), 3);
    assert!((f[1] - 10.0).abs() < 1e-12);
    let s = Spec::parse("0:10:11", true, Excitation::Force).unwrap();
    assert_eq!(s.frequencies()[3], 3.0);
    for bad in ["1:100", "a:1:3", "10:1:5", "0:10:5", "1:10:1"] {
        assert!(Spec::parse(bad, false, Excitation::Force).is_err(), "{bad}");
    }
    assert_eq!(
        Excitation::parse("ground:x0:v0").unwrap(),
        Excitation::Ground { displacement: "x0".into(), rate: Some("v0".into()) }
    );
    assert!(Excitation::parse("wind").unwrap_err().to_string().contains("hint"));
}

#[test]
fn pgfplots_figure_compiles() {
    let d = example("three_mass_chain");
    let r = response(&d, Excitation::Force, "1:20:200");
    let doc = eomgen::emit::ir::doc(&d);
    let opts = eomgen::emit::latex::LatexOptions { standalone: true, kinematics: false };
    let tex = frf::add_latex_figure(&eomgen::emit::latex::latex(&doc, &opts), &r);
    assert!(tex.contains("\\usepackage{pgfplots}") && tex.contains("\\begin{loglogaxis}"));
    assert!(tex.find("\\end{loglogaxis}").unwrap() < tex.find("\\end{document}").unwrap());
    let fragment = frf::add_latex_figure(&eomgen::emit::latex::latex(&doc, &Default::default()), &r);
    assert!(fragment.contains("needs \\usepackage{pgfplots}") && !fragment.contains("\\documentclass"));
    let ok = std::process::Command::new("pdflatex").arg("--version").output().is_ok_and(|o| o.status.success());
    assert!(ok || std::env::var_os("CI").is_none(), "pdflatex is required on CI");
    if !ok {
        eprintln!("note: pdflatex not found; the pgfplots compile check is skipped");
        return;
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("frf_latex");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("chain.tex"), &tex).unwrap();
    let out = std::process::Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error", "chain.tex"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "pdflatex failed:\n{}", String::from_utf8_lossy(&out.stdout));
    assert!(dir.join("chain.pdf").exists());
}

/// H of the three-mass chain by a dense complex solve of (iΩ I − A) x = B with A, B of
/// the derivation and C_meas, D_meas written from the model's outputs (x3, the ground
/// force k1 x1 + c1 ẋ1, the acceleration a1 of mass 1, which feeds F1 through).
fn chain_state_space_response(d: &eomgen::Derivation, w: f64) -> DMatrix<Complex<f64>> {
    let (m1, k1, k2, k3, c1) = (1.0, 1000.0, 500.0, 800.0, 5.0);
    let (a, b) = d.numeric.as_ref().unwrap().state_space.clone().unwrap();
    #[rustfmt::skip]
    let cm = DMatrix::from_row_slice(3, 6, &[
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        k1, 0.0, 0.0, c1, 0.0, 0.0,
        -(k1 + k2 + k3) / m1, k2 / m1, k3 / m1, -c1 / m1, 0.0, 0.0,
    ]);
    let mut dm = DMatrix::zeros(3, 3);
    dm[(2, 0)] = 1.0 / m1;
    let z = DMatrix::from_fn(6, 6, |i, j| Complex::new(-a[(i, j)], if i == j { w } else { 0.0 }));
    let bc = b.map(|v| Complex::new(v, 0.0));
    let lu = z.clone().lu();
    let mut x = lu.solve(&bc).unwrap();
    // One step of iterative refinement: the plain LU of iΩ I − A errs relative to the
    // largest entry of a column (x3 / F2 at 29 Hz by 2e-10 of itself, 1e-4 of x1 / F1).
    let residual = &bc - &z * &x;
    x += lu.solve(&residual).unwrap();
    cm.map(|v| Complex::new(v, 0.0)) * x + dm.map(|v| Complex::new(v, 0.0))
}

#[test]
fn lu_route_equals_dense_state_space_solve_at_every_frequency() {
    let d = example("three_mass_chain");
    let r = response(&d, Excitation::Force, "0.5:40:300");
    for (n, f) in r.frequencies_hz.iter().enumerate() {
        let y = chain_state_space_response(&d, 2.0 * PI * f);
        for o in 0..3 {
            for i in 0..3 {
                let (mag, ph) = (r.magnitude[o][i][n], r.phase_deg[o][i][n].to_radians());
                let got = Complex::new(mag * ph.cos(), mag * ph.sin());
                let want = y[(o, i)];
                assert!((got - want).norm() <= 1e-10 * want.norm(), "f = {f}, output {o}, input {i}: {got} vs {want}");
            }
        }
    }
}

/// A 20-mass chain as a numeric plant, with non-trivial outputs: the 20 displacements,
/// a spring force, a damper force and a feedthrough.
fn numeric_chain(n: usize) -> frf::Plant {
    let m = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 + 0.1 * (i + 1) as f64 } else { 0.0 });
    let band = |s: f64| {
        DMatrix::from_fn(n, n, |i, j| match (i as i64 - j as i64).abs() {
            0 if i + 1 < n => 2.0 * s,
            0 => s,
            1 => -s,
            _ => 0.0,
        })
    };
    let (k, c) = (band(1000.0), band(0.5));
    let mut f = DMatrix::zeros(n, 1);
    f[0] = 1.0;
    let no = n + 2;
    let mut cq = DMatrix::zeros(no, n);
    let mut cv = DMatrix::zeros(no, n);
    let mut dm = DMatrix::zeros(no, 1);
    for i in 0..n {
        cq[(i, i)] = 1.0;
    }
    (cq[(n, 0)], cq[(n, 1)]) = (1000.0, -1000.0);
    (cv[(n + 1, 0)], cv[(n + 1, 1)]) = (0.5, -0.5);
    dm[(n + 1, 0)] = 0.25;
    let outputs = (0..no).map(|i| format!("y{i}")).collect();
    frf::Plant::new(m, c, k, f, cq, cv, dm, vec!["F".into()], outputs)
}

#[test]
fn lu_route_equals_dense_route_on_a_20_mass_chain() {
    let p = numeric_chain(20);
    let f = Spec::parse("0.1:20:400", false, Excitation::Force).unwrap().frequencies();
    let (fast, dense) = (frf::compute(&p, &f), frf::compute_dense(&p, &f));
    for o in 0..p.outputs.len() {
        for (n, fr) in f.iter().enumerate() {
            let (a, b) = (fast.magnitude[o][0][n], dense.magnitude[o][0][n]);
            assert!((a - b).abs() <= 1e-10 * b, "output {o}, f = {fr}: {a} vs {b}");
            let (a, b) = (fast.phase_deg[o][0][n], dense.phase_deg[o][0][n]);
            assert!((a - b).abs() <= 1e-8, "output {o}, f = {fr}: phase {a} vs {b}");
        }
    }
    assert_eq!(fast.peaks.len(), dense.peaks.len());
    assert!(fast.peaks.len() > 200, "{}", fast.peaks.len());
    // The dense route refines by values of |H| alone, so its maximiser is known only to
    // where |H| changes by rounding: (κ/2) δ² ≈ 1e-16 for a relative offset δ and the
    // relative curvature κ = −f² |H|'' / |H|. Nearly flat curves (the damper force plus
    // the feedthrough, κ ≈ 1e-5) thus leave δ up to ~1e-5; the sharp resonances 1e-8.
    let mut worst = (0.0f64, 0.0f64);
    for (a, b) in fast.peaks.iter().zip(&dense.peaks) {
        assert_eq!((a.output, a.input), (b.output, b.input));
        let hm = |f: f64| p.response(2.0 * PI * f).unwrap()[(a.output, 0)].norm();
        let (f0, h) = (a.frequency_hz, 1e-4 * a.frequency_hz);
        let kappa = -(hm(f0 + h) - 2.0 * hm(f0) + hm(f0 - h)) / (h * h) * f0 * f0 / a.magnitude;
        let delta = (a.frequency_hz - b.frequency_hz).abs() / b.frequency_hz;
        assert!(
            delta <= 1e-8 || 0.5 * kappa.abs() * delta * delta <= 1e-14,
            "output {}: peak {} Hz vs {} Hz (κ = {kappa:e})",
            a.output,
            a.frequency_hz,
            b.frequency_hz
        );
        // and the Newton maximum is at least as high as the dense route's
        assert!(a.magnitude >= b.magnitude * (1.0 - 1e-13), "output {}: {} < {}", a.output, a.magnitude, b.magnitude);
        worst.0 = worst.0.max(delta);
        worst.1 = worst.1.max((a.magnitude - b.magnitude).abs() / b.magnitude);
    }
    eprintln!("peaks: worst relative frequency difference {:e}, magnitude {:e}", worst.0, worst.1);
    assert!(worst.1 <= 1e-12, "{worst:?}");
}

/// The three-mass chain of notes 5.3 with Rayleigh damping C = αM + βK (dampers to the
/// ground and parallel to the springs), so that the undamped modes φ_k decouple it
/// (notes ch. 5). The single input u acts as the force M Σ_k φ_k u, and the outputs are
/// the modal coordinates η_k = φ_kᵀ M x, then x1, x2, x3: with mass-normalised φ,
/// η_k / u = 1 / (ω_k² − Ω² + 2 i D_k ω_k Ω) exactly, one mode alone (notes 4.4.1).
fn rayleigh_chain(alpha: f64, beta: f64) -> (String, DMatrix<f64>) {
    let (m, _, k) = chain_matrices();
    let mh = m.map(|v| if v > 0.0 { 1.0 / v.sqrt() } else { 0.0 });
    let e = (&mh * k * &mh).symmetric_eigen();
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|a, b| e.eigenvalues[*a].total_cmp(&e.eigenvalues[*b]));
    let phi = DMatrix::from_fn(3, 3, |j, q| (&mh * &e.eigenvectors)[(j, order[q])]);
    let g = &m * phi.column_sum();
    let force = |j: usize| format!(r#"{{"force": ["{:.17}*u", "0", "0"], "body": "mass{}"}}"#, g[j], j + 1);
    let eta = |q: usize| {
        let terms: Vec<String> = (0..3).map(|j| format!("{:.17}*x{}", m[(j, j)] * phi[(j, q)], j + 1)).collect();
        format!(r#""eta{}": "{}""#, q + 1, terms.join(" + "))
    };
    let json = format!(
        r#"{{"name": "rayleigh_chain", "coordinates": ["x1", "x2", "x3"],
        "parameters": {{"m1": 1, "m2": 2, "m3": 1.5, "k1": 1000, "k2": 500, "k3": 800, "alpha": {alpha}, "beta": {beta}}},
        "inputs": ["u"],
        "bodies": [{{"name": "mass1", "mass": "m1", "position": ["x1", "0", "0"]}},
                   {{"name": "mass2", "mass": "m2", "position": ["x2", "0", "0"]}},
                   {{"name": "mass3", "mass": "m3", "position": ["x3", "0", "0"]}}],
        "potential": ["1/2*k1*x1^2", "1/2*k2*(x2 - x1)^2", "1/2*k3*(x3 - x1)^2"],
        "dissipation": ["1/2*alpha*(m1*x1_dot^2 + m2*x2_dot^2 + m3*x3_dot^2)",
                        "1/2*beta*(k1*x1_dot^2 + k2*(x2_dot - x1_dot)^2 + k3*(x3_dot - x1_dot)^2)"],
        "forces": [{}, {}, {}],
        "linearize": {{"point": {{"x1": "0", "x2": "0", "x3": "0"}}}},
        "outputs": {{{}, {}, {}, "x1": "x1", "x2": "x2", "x3": "x3"}}}}"#,
        force(0),
        force(1),
        force(2),
        eta(0),
        eta(1),
        eta(2)
    );
    (json, phi)
}

/// (ω_k, D_k) from the derivation's poles λ = −D ω ± i ω sqrt(1 − D²), ascending.
fn modes_from_poles(d: &eomgen::Derivation) -> Vec<(f64, f64)> {
    let n = d.numeric.as_ref().unwrap();
    let mut modes: Vec<(f64, f64)> =
        n.poles.iter().filter(|p| p.im > 0.0).map(|p| (p.re.hypot(p.im), -p.re / p.re.hypot(p.im))).collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    modes
}

/// The maximiser of `h` on [a, b] by golden-section search on values alone, an
/// independent check of the library's Newton refinement. Its error is where h changes by
/// rounding: δ ≈ sqrt(2ε/κ) ≈ 2e-10 for a resonance of D = 0.02 (κ ≈ 1/D²).
fn golden_max(h: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut hc, mut hd) = (h(c), h(d));
    while b - a > 1e-14 * b {
        if hc > hd {
            (b, d, hd) = (d, c, hc);
            c = b - r * (b - a);
            hc = h(c);
        } else {
            (a, c, hc) = (c, d, hd);
            d = a + r * (b - a);
            hd = h(d);
        }
    }
    0.5 * (a + b)
}

/// The grid's ratio of neighbouring frequencies, `FMIN:FMAX:N` logarithmic.
fn grid_ratio(r: &frf::Frf) -> f64 {
    r.frequencies_hz[1] / r.frequencies_hz[0]
}

#[test]
fn mdof_peaks_at_the_damped_natural_frequencies() {
    let (alpha, beta) = (0.4, 4e-4);
    let (json, phi) = rayleigh_chain(alpha, beta);
    let d = derive(&json);
    // ω_k and D_k from the eigenvalues of the derivation's state matrix
    let modes = modes_from_poles(&d);
    assert_eq!(modes.len(), 3);
    let r = response(&d, Excitation::Force, "1:20:150");
    let peaks = |o: usize| -> Vec<f64> { r.peaks.iter().filter(|p| p.output == o).map(|p| p.frequency_hz).collect() };
    // The direct solve of the chain written here (notes 5.3, C = αM + βK), input M Σ φ_k.
    let (m, _, k) = chain_matrices();
    let c = &m * alpha + &k * beta;
    let g = &m * phi.column_sum();
    let x_of = |f: f64| -> nalgebra::DVector<Complex<f64>> {
        let w = 2.0 * PI * f;
        let z = DMatrix::from_fn(3, 3, |i, j| Complex::new(k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)]));
        z.lu().solve(&g.map(|v| Complex::new(v, 0.0))).unwrap()
    };
    let eta_of = |q: usize, f: f64| -> f64 {
        let x = x_of(f);
        (0..3).map(|j| x[j] * (m[(j, j)] * phi[(j, q)])).sum::<Complex<f64>>().norm()
    };
    let ratio = grid_ratio(&r);
    // The modal coordinate η_k is the single-mode oscillator: its one peak lies at
    // ω_k sqrt(1 − 2 D_k²) (4.4.1), below ω_d = ω_k sqrt(1 − D_k²) by D_k²/2 to first
    // order; to 2e-8, and to the golden-section maximum of the direct solve to 1e-8.
    for (q, (w, dd)) in modes.iter().enumerate() {
        let p = peaks(q);
        let exact = w * (1.0 - 2.0 * dd * dd).sqrt() / (2.0 * PI);
        assert_eq!(p.len(), 1, "eta{}: {p:?}", q + 1);
        assert!((p[0] - exact).abs() <= 2e-8 * exact, "eta{}: peak {} Hz vs {exact} Hz", q + 1, p[0]);
        let golden = golden_max(|f| eta_of(q, f), p[0] / ratio, p[0] * ratio);
        assert!((p[0] - golden).abs() <= 1e-8 * golden, "eta{}: peak {} Hz vs golden section {golden} Hz", q + 1, p[0]);
    }
    // A displacement x_j = Σ_k φ_jk η_k sees every mode. Near mode k the others add a
    // nearly constant background b_k = Σ_{l≠k} φ_jl / (ω_l² − ω_k²); with a_k = φ_jk and
    // β = ω_k² b_k / a_k, maximising |a_k / (ω_k² − Ω² + 2iD_kω_kΩ) + b_k| gives, to
    // second order in D_k, f_peak = f_d (1 − (1/2 + 2β) D_k²), f_d = ω_k sqrt(1 − D_k²) / 2π.
    // The terms left out are relative (2βD_k)² (≤ 2 % here) and the damping of the
    // other modes: 5 % of the shift. Sharp: the golden-section maximum, to 1e-8.
    for j in 0..3 {
        let all = peaks(3 + j);
        // two antiresonances between modes 2 and 3 can make a fourth, flat local maximum
        assert!(all.len() >= 3, "x{}: {all:?}", j + 1);
        for (kk, (w, dd)) in modes.iter().enumerate() {
            let fd = w * (1.0 - dd * dd).sqrt() / (2.0 * PI);
            let p = *all.iter().min_by(|a, b| (*a - fd).abs().total_cmp(&(*b - fd).abs())).unwrap();
            let background: f64 = (0..3).filter(|l| *l != kk).map(|l| phi[(j, l)] / (modes[l].0.powi(2) - w * w)).sum();
            let beta = w * w * background / phi[(j, kk)];
            let shift = (0.5 + 2.0 * beta) * dd * dd;
            let got = 1.0 - p / fd;
            assert!(
                (got - shift).abs() <= 0.05 * shift.abs(),
                "x{}, mode {}: peak {p} Hz, f_d = {fd} Hz: shift {got:e}, predicted (1/2 + 2β) D² = {shift:e}",
                j + 1,
                kk + 1
            );
            let golden = golden_max(|f| x_of(f)[j].norm(), p / ratio, p * ratio);
            assert!(
                (p - golden).abs() <= 1e-8 * golden,
                "x{}, mode {}: peak {p} Hz vs golden section {golden} Hz",
                j + 1,
                kk + 1
            );
        }
    }
}

/// A damped pendulum of length l in the coordinates x, y with the holonomic constraint
/// x² + y² = l² (y dependent), and the same pendulum in x alone (y = −√(l² − x²)):
/// linearized hanging, both respond alike; the peak is near √(g/l).
#[test]
fn a_constrained_pendulum_responds_as_its_explicit_form() {
    let common =
        r#""parameters": {"m": 1.5, "l": 0.8, "g": 9.81, "d": 0.4}, "inputs": ["F"], "gravity": ["0", "-g", "0"]"#;
    let constrained = derive(&format!(
        r#"{{"name": "c", "coordinates": ["x", "y"], {common},
        "bodies": [{{"name": "b", "mass": "m", "position": ["x", "y", "0"]}}],
        "dissipation": "d/2*(x_dot^2 + y_dot^2)", "generalized_forces": ["F", "0"],
        "constraints": {{"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["y"]}},
        "linearize": {{"point": {{"x": "0", "y": "-l"}}}}}}"#
    ));
    let explicit = derive(&format!(
        r#"{{"name": "e", "coordinates": ["x"], {common},
        "bodies": [{{"name": "b", "mass": "m", "position": ["x", "-sqrt(l^2 - x^2)", "0"]}}],
        "dissipation": "d/2*(x_dot^2 + (x*x_dot/sqrt(l^2 - x^2))^2)", "generalized_forces": ["F"],
        "linearize": {{"point": {{"x": "0"}}}}}}"#
    ));
    let (a, b) =
        (response(&constrained, Excitation::Force, "0.05:5:200"), response(&explicit, Excitation::Force, "0.05:5:200"));
    assert_eq!(a.outputs, ["x"]);
    for (x, y) in a.magnitude[0][0].iter().zip(&b.magnitude[0][0]) {
        assert!((x - y).abs() <= 1e-12 * y.abs(), "{x} vs {y}");
    }
    for (x, y) in a.phase_deg[0][0].iter().zip(&b.phase_deg[0][0]) {
        assert!((x - y).abs() <= 1e-9, "{x} vs {y}");
    }
    let peak = a.peaks.first().expect("a resonance").frequency_hz;
    let w0 = (9.81f64 / 0.8).sqrt();
    assert!((peak * 2.0 * PI - w0).abs() < 0.01 * w0, "peak {peak} Hz");
}

/// A nonholonomic model's first-order plant (tests/composition.rs checks its values
/// against the second-order equations): the grid route and the dense route agree.
#[test]
fn a_nonholonomic_model_has_a_first_order_frequency_response() {
    let p = format!("{}/examples/constrained/rolling_wheel.json", env!("CARGO_MANIFEST_DIR"));
    let d =
        eomgen::derive(eomgen::model::load(std::path::Path::new(&p)).unwrap(), &eomgen::Options::default()).unwrap();
    let plant = frf::plant(&d, &Excitation::Force).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(plant.inputs, ["M_beta", "M_gamma"]);
    let freqs: Vec<f64> = (1..=30).map(|k| 0.1 * k as f64).collect();
    let (a, b) = (frf::compute(&plant, &freqs), frf::compute_dense(&plant, &freqs));
    for (x, y) in a.magnitude.iter().flatten().flatten().zip(b.magnitude.iter().flatten().flatten()) {
        assert!((x - y).abs() <= 1e-10 * (1.0 + y.abs()), "{x} vs {y}");
    }
}
