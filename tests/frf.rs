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
    let e = frf::plant(&d, &Excitation::Ground { displacement: "y0".into(), rate: None }).unwrap_err();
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
    // every curve peaks once per mode, at the damped natural frequency |Im λ| / 2π to
    // within the mode's half-power half-width D·f (non-proportional damping and the
    // neighbouring modes shift a peak by a fraction of that)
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
    assert!(Excitation::parse("wind").unwrap_err().contains("hint"));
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
