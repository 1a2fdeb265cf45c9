//! Parameter sweeps (issue 25) against closed forms worked out here from the mechanics,
//! not from the derivation: the poles of the spring–mass–damper, the flutter load of
//! Ziegler's pendulum, the divergence of the inverted pendulum on springs, the whirl
//! frequencies of a gyroscopic rotor, and branches that keep their mode shapes where
//! two frequencies cross.

use std::f64::consts::PI;

use eomgen::model::parameters::{self, Override};
use eomgen::state_space::numeric::Pole;
use eomgen::sweep::{self, Kind, Range, Sweep};
use eomgen::{Derivation, Options};
use nalgebra::{Complex, DMatrix};

fn example(name: &str) -> Derivation {
    let p = format!("{}/examples/models/{name}.json", env!("CARGO_MANIFEST_DIR"));
    eomgen::derive(eomgen::model::load(std::path::Path::new(&p)).unwrap(), &Options::default()).unwrap()
}

fn constrained(name: &str) -> Derivation {
    let p = format!("{}/examples/constrained/{name}.json", env!("CARGO_MANIFEST_DIR"));
    eomgen::derive(eomgen::model::load(std::path::Path::new(&p)).unwrap(), &Options::default()).unwrap()
}

fn run(d: &Derivation, range: &str) -> Sweep {
    sweep::run(d, &Range::parse(range).unwrap(), &[]).unwrap()
}

fn kinds(s: &Sweep) -> Vec<(Kind, bool)> {
    s.boundaries.iter().map(|b| (b.kind, b.above)).collect()
}

fn sorted(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p
}

#[test]
fn spring_mass_damper_in_c_poles_hopf_and_critical_damping() {
    // m = 2, k = 800: λ = (−c ± √(c² − 4km)) / 2m; critical damping c = 2√(km) = 80.
    let (m, k) = (2.0, 800.0);
    let s = run(&example("spring_mass_damper"), "c=-50:150:81");
    for (i, &c) in s.values.iter().enumerate() {
        let disc = c * c - 4.0 * k * m;
        let exact = if disc < 0.0 {
            let (re, im) = (-c / (2.0 * m), (-disc).sqrt() / (2.0 * m));
            vec![(re, -im), (re, im)]
        } else {
            vec![((-c - disc.sqrt()) / (2.0 * m), 0.0), ((-c + disc.sqrt()) / (2.0 * m), 0.0)]
        };
        let got = sorted(s.poles[i].iter().map(|p| (p.re, p.im)).collect());
        for (g, e) in got.iter().zip(sorted(exact)) {
            let tol = 1e-12 * e.0.hypot(e.1).max(1.0);
            assert!((g.0 - e.0).abs() <= tol && (g.1 - e.1).abs() <= tol, "c = {c}: {g:?} vs {e:?}");
        }
        assert_eq!(s.stable[i], c >= 0.0, "c = {c}");
    }
    // Negative damping below c = 0 (a pair through ±i√(k/m)), overdamped above 80.
    assert_eq!(kinds(&s), vec![(Kind::Flutter, false), (Kind::CriticalDamping, true)]);
    let (hopf, critical) = (s.boundaries[0], s.boundaries[1]);
    assert!(hopf.value.abs() <= 1e-10, "Hopf at c = {}", hopf.value);
    assert!((hopf.pole.im - (k / m).sqrt()).abs() <= 1e-8, "crossing at ω₀: {:?}", hopf.pole);
    let c_cr = 2.0 * (k * m).sqrt();
    assert!((critical.value - c_cr).abs() <= 1e-10, "critical damping at {} (exact {c_cr})", critical.value);
    assert!((critical.pole.re + c_cr / (2.0 * m)).abs() <= 1e-5, "the pair meets at −c/2m: {:?}", critical.pole);
}

/// The flutter load of Ziegler's pendulum from the 2×2 characteristic polynomial,
/// written from the mechanics: links l, joint mass m1, tip mass m2, springs k at the
/// base and the joint, follower load P along link 2; absolute angles from the vertical.
/// M = l² [[m1 + m2, m2], [m2, m2]], K + N = [[2k − Pl, Pl − k], [−k, k]] (the follower
/// load's Q₁ = −Pl sin(φ2 − φ1)). With s = λ², det(s M + K + N) = a s² + b(P) s + c,
/// b linear in P; the two frequencies meet (flutter) where b = 2√(ac).
fn ziegler_flutter_load(m1: f64, m2: f64, l: f64, k: f64) -> f64 {
    let mm = [[(m1 + m2) * l * l, m2 * l * l], [m2 * l * l, m2 * l * l]];
    let kk = |p: f64| [[2.0 * k - p * l, p * l - k], [-k, k]];
    let b = |p: f64| {
        let kp = kk(p);
        mm[0][0] * kp[1][1] + mm[1][1] * kp[0][0] - mm[0][1] * kp[1][0] - mm[1][0] * kp[0][1]
    };
    let a = mm[0][0] * mm[1][1] - mm[0][1] * mm[1][0];
    let c = {
        let k0 = kk(0.0);
        k0[0][0] * k0[1][1] - k0[0][1] * k0[1][0]
    };
    let (b0, b1) = (b(0.0), b(1.0) - b(0.0));
    (2.0 * (a * c).sqrt() - b0) / b1
}

#[test]
fn ziegler_pendulum_flutters_at_the_closed_form_load() {
    // The classic mass ratio m1 = 2 m2 gives the textbook (7/2 − √2) k/l.
    assert!((ziegler_flutter_load(2.0, 1.0, 1.0, 1.0) - (3.5 - 2f64.sqrt())).abs() < 1e-14);
    // The example: m1 = m2 = m = 1, l = 1, k = 10: P_cr = 2 k / l = 20.
    let p_cr = ziegler_flutter_load(1.0, 1.0, 1.0, 10.0);
    assert!((p_cr - 20.0).abs() < 1e-12);
    let s = run(&example("ziegler_pendulum"), "P=0:30:61");
    assert_eq!(kinds(&s), vec![(Kind::Flutter, true)]);
    let b = s.boundaries[0];
    assert!((b.value - p_cr).abs() <= 1e-9, "flutter at P = {} (closed form {p_cr})", b.value);
    // The frequencies meet at s = −b/2a = −k/(m l²)·... : λ = ±i√(k/m)/l for equal masses.
    assert!((b.pole.im - 10f64.sqrt()).abs() <= 1e-4, "{:?}", b.pole);
    // The same with the mass ratio 2 : 1 written into the model.
    let text = std::fs::read_to_string(format!("{}/examples/models/ziegler_pendulum.json", env!("CARGO_MANIFEST_DIR")))
        .unwrap()
        .replace(r#"{"name": "m1", "mass": "m""#, r#"{"name": "m1", "mass": "2*m""#);
    let d = eomgen::derive(eomgen::model::from_str(&text).unwrap(), &Options::default()).unwrap();
    let s = run(&d, "P=0:30:61");
    assert_eq!(kinds(&s), vec![(Kind::Flutter, true)]);
    let p_cr = (3.5 - 2f64.sqrt()) * 10.0;
    assert!((s.boundaries[0].value - p_cr).abs() <= 1e-9, "{} vs {p_cr}", s.boundaries[0].value);
}

#[test]
fn inverted_pendulum_on_springs_diverges_at_the_closed_form_stiffness() {
    // K = 2 k h² − m g l (notes 5.2) vanishes at k = m g l / (2 h²); stable above.
    let (m, g, l, h) = (1.0, 9.81, 1.0, 0.8);
    let k_cr = m * g * l / (2.0 * h * h);
    let s = run(&example("inverted_pendulum_springs"), "k=0:20:41");
    assert_eq!(kinds(&s), vec![(Kind::Divergence, false)]);
    assert!((s.boundaries[0].value - k_cr).abs() <= 1e-10, "{} vs {k_cr}", s.boundaries[0].value);
    // The same boundary from above, the range descending.
    let s = run(&example("inverted_pendulum_springs"), "k=20:0:41");
    assert_eq!(kinds(&s), vec![(Kind::Divergence, false)]);
    assert!((s.boundaries[0].value - k_cr).abs() <= 1e-10);
    // Damped, a real pole crosses 0 with a speed (not like a square root): the same k.
    let text = std::fs::read_to_string(format!(
        "{}/examples/models/inverted_pendulum_springs.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#""linearize": {"#, r#""dissipation": "1/2*0.3*phi_dot^2", "linearize": {"#);
    let d = eomgen::derive(eomgen::model::from_str(&text).unwrap(), &Options::default()).unwrap();
    let s = run(&d, "k=0:20:37");
    assert_eq!(kinds(&s)[0], (Kind::Divergence, false), "{:?}", s.boundaries);
    assert!((s.boundaries[0].value - k_cr).abs() <= 1e-10, "damped: {} vs {k_cr}", s.boundaries[0].value);
}

const ROTOR: &str = r#"{
    "name": "gyroscopic_rotor",
    "description": "A disc (polar inertia Jp = m r^2/2, transverse Jt = m r^2/4) on tilt springs k about x and y, spinning at Omega about its axis z through a torsionally elastic drive k_phi.",
    "coordinates": ["beta", "gamma", "phi"],
    "parameters": {"m": 5.0, "r": 0.15, "k": 2000.0, "k_phi": 400.0, "Omega": 0.0},
    "frames": {"disc": {"rotation": [["x", "beta"], ["y", "gamma"], ["z", "phi"]]}},
    "bodies": [{"name": "disc", "mass": "m", "position": ["0", "0", "0"], "frame": "disc",
                "inertia": {"disc": {"radius": "r", "axis": "z"}}}],
    "potential": ["1/2*k*beta^2", "1/2*k*gamma^2", "1/2*k_phi*(phi - Omega*t)^2"],
    "linearize": {"point": {"beta": "0", "gamma": "0", "phi": "Omega*t"}}
}"#;

/// Forward and backward whirl of the tilt modes: Jt ω² ∓ Jp Ω ω − k = 0, and the
/// spin mode √(k_φ/Jp), in rad/s.
fn whirl(omega: f64) -> (f64, f64, f64) {
    let (m, r, k, k_phi) = (5.0, 0.15, 2000.0, 400.0);
    let (jp, jt) = (m * r * r / 2.0, m * r * r / 4.0);
    let root = (jp * jp * omega * omega + 4.0 * jt * k).sqrt();
    ((jp * omega + root) / (2.0 * jt), (-jp * omega + root) / (2.0 * jt), (k_phi / jp).sqrt())
}

fn rotor() -> Derivation {
    eomgen::derive(eomgen::model::from_str(ROTOR).unwrap(), &Options::default()).unwrap()
}

/// The branch (among those with Im > 0 at the end) ending nearest `im`.
fn branch_ending_at(s: &Sweep, im: f64) -> usize {
    let last = s.values.len() - 1;
    (0..s.branches.len())
        .filter(|&b| s.branches[b][last].im > 0.0)
        .min_by(|&a, &b| (s.branches[a][last].im - im).abs().total_cmp(&(s.branches[b][last].im - im).abs()))
        .unwrap()
}

#[test]
fn campbell_diagram_of_a_gyroscopic_rotor_forward_and_backward_whirl() {
    let s = run(&rotor(), "Omega=0:1000:101");
    let last = *s.values.last().unwrap();
    let (wf, wb, ws) = whirl(last);
    let (forward, backward, spin) = (branch_ending_at(&s, wf), branch_ending_at(&s, wb), branch_ending_at(&s, ws));
    assert!(forward != backward && backward != spin && spin != forward);
    for (i, &x) in s.values.iter().enumerate() {
        let (wf, wb, ws) = whirl(x);
        for (b, w, what) in [(forward, wf, "forward"), (backward, wb, "backward"), (spin, ws, "spin")] {
            let p = s.branches[b][i];
            let f = p.re.hypot(p.im) / (2.0 * PI);
            assert!(
                (f - w / (2.0 * PI)).abs() <= 1e-10 * f.max(1.0),
                "{what} whirl at Ω = {x}: {f} Hz vs {}",
                w / (2.0 * PI)
            );
            assert!(p.re.abs() <= 1e-9 * p.im.abs(), "undamped");
        }
    }
    assert!(s.stable.iter().all(|&x| x) && s.boundaries.is_empty());
}

/// The mode shape (position part of the eigenvector of A) of the pole `p`.
fn shape(a: &DMatrix<f64>, p: Pole) -> Vec<f64> {
    let n = a.nrows();
    let lambda = Complex::new(p.re, p.im);
    let m = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(a[(i, j)], 0.0) - if i == j { lambda } else { Complex::new(0.0, 0.0) }
    });
    let svd = m.svd(false, true);
    let v_t = svd.v_t.unwrap();
    let k = (0..n).min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j])).unwrap();
    let v: Vec<f64> = (0..n / 2).map(|i| v_t[(k, i)].norm()).collect();
    let big = v.iter().cloned().fold(0.0, f64::max);
    v.iter().map(|x| x / big).collect()
}

#[test]
fn branches_keep_their_mode_where_frequencies_cross() {
    // The backward whirl falls through the spin mode's frequency at
    // Ω = (ω₀² − ω_φ²)/(2 ω_φ) ≈ 379.6 rad/s (ω₀ = √(k/Jt)); sorted by size the two
    // would swap there. Each branch keeps its shape: the spin mode is φ alone, the
    // whirl β and γ alone.
    let d = rotor();
    let s = run(&d, "Omega=0:1000:101");
    let mut study = sweep::Study::new(&d, "Omega", &[]).unwrap();
    let (_, wb, ws) = whirl(1000.0);
    let (backward, spin) = (branch_ending_at(&s, wb), branch_ending_at(&s, ws));
    let (_, wb0, ws0) = whirl(0.0);
    assert!(s.branches[backward][0].im > s.branches[spin][0].im && wb0 > ws0, "the whirl starts above");
    assert!(s.branches[backward][100].im < s.branches[spin][100].im, "and ends below");
    for (i, &x) in s.values.iter().enumerate().step_by(5) {
        let a = study.state_matrix(x).unwrap();
        let sp = shape(&a, s.branches[spin][i]);
        assert!(sp[2] == 1.0 && sp[0] < 1e-6 && sp[1] < 1e-6, "spin branch at Ω = {x}: {sp:?}");
        let wh = shape(&a, s.branches[backward][i]);
        assert!(wh[2] < 1e-6 && wh[0] > 0.1 && wh[1] > 0.1, "whirl branch at Ω = {x}: {wh:?}");
    }
}

#[test]
fn a_sweep_point_equals_the_numeric_section_with_the_override() {
    // A rolling reference (the rolling wheel's Ω, a constrained model) and a rotating one
    // (the rotating roll's spin) are swept like any parameter.
    for (d, range, name) in [
        (constrained("rolling_wheel"), "Omega=-3:5:5", "Omega"),
        (example("rotating_roll"), "Omega_x=0:400:5", "Omega_x"),
    ] {
        let s = run(&d, range);
        for (i, &x) in s.values.iter().enumerate() {
            let o = [parameters::parse_assignment(&format!("{name}={x}")).unwrap()];
            let m = d.model.clone().with_overrides(&o).unwrap();
            let e = eomgen::derive(m, &Options::default()).unwrap();
            let n = e.numeric.unwrap();
            assert_eq!(s.poles[i], n.poles, "{name} = {x}");
            assert_eq!(s.stable[i], n.stable);
            assert_eq!(s.pairs[i], n.pairs);
        }
    }
}

#[test]
fn parameters_that_follow_the_swept_one_and_fixed_ones() {
    // Ziegler with P = 3/2·k/l fixed through an expression, k swept: P follows k.
    let d = example("ziegler_pendulum");
    let follow = [parameters::parse_assignment("P=3/2*k/l").unwrap()];
    let s = sweep::run(&d, &Range::parse("k=5:15:3").unwrap(), &follow).unwrap();
    let study = sweep::Study::new(&d, "k", &follow).unwrap();
    assert_eq!(study.parameters(8.0).unwrap(), vec![1.0, 1.0, 8.0, 12.0]);
    // P/k = 3/2 < 2: stable all along.
    assert!(s.stable.iter().all(|&x| x));
    let err = |r: &str, o: &[Override]| sweep::run(&d, &Range::parse(r).unwrap(), o).unwrap_err().to_string();
    assert_eq!(
        err("q=0:1:3", &[]),
        "--param: `q` is not a parameter of model `ziegler_pendulum`\n  hint: the parameters are `m`, `l`, `k`, `P`"
    );
    assert_eq!(
        err("P=0:1:3", &[parameters::parse_assignment("P=2").unwrap()]),
        "`P` is swept and also given a value\n  hint: leave out `--param P=...` (or its entry in --params)"
    );
    assert_eq!(
        err("m=-1:1:3", &[]),
        "at m = 0: no state space form: the mass matrix M is singular\n  hint: choose a range where the mass matrix is regular"
    );
    for bad in ["k=1:2", "k=1:2:1", "k=1:1:5", "k=a:2:5", "=1:2:3"] {
        assert_eq!(
            Range::parse(bad).unwrap_err().to_string(),
            format!("--param `{bad}` is not a sweep range\n  hint: write NAME=START:STOP:N with N ≥ 2 and START ≠ STOP, e.g. `--param c=0:100:201`")
        );
    }
    let json = eomgen::emit::json::sweep(&s, "ziegler_pendulum");
    for key in
        ["parameter", "values", "poles", "branches", "boundaries", "stable", "natural_frequencies_hz", "damping_ratios"]
    {
        assert!(json.get(key).is_some(), "{key}");
    }
    assert_eq!(json["parameters"]["P"], 7.5);
}

fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not well-formed XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let polyline = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| n.attribute("points").unwrap_or("").split_whitespace().count())
        .max()
        .unwrap_or(0);
    assert!(polyline >= 20, "a data curve: {polyline} points");
    doc.descendants().filter(|n| n.has_tag_name("text")).map(|n| n.text().unwrap_or("").trim().to_string()).collect()
}

#[test]
fn pictures_svg_and_pgfplots() {
    let s = run(&example("ziegler_pendulum"), "P=0:30:61");
    let poles = sweep::plot::poles_svg(&s, "ziegler").unwrap();
    let t = svg_texts(&poles);
    for l in ["Re λ / (1/s)", "Im λ / (rad/s)", "parameter P", "stable (no pole with Re λ > 0)", "flutter 20.000000"]
    {
        assert!(t.iter().any(|x| x.contains(l)), "no `{l}` in {t:?}");
    }
    assert_eq!(sweep::plot::stable_ranges(&s).len(), 1);
    assert!((sweep::plot::stable_ranges(&s)[0].1 - 20.0).abs() < 1e-9, "shaded up to the boundary");
    let locus = sweep::plot::root_locus_svg(&s, "ziegler").unwrap();
    assert!(svg_texts(&locus).iter().any(|x| x.contains("P = 30")));
    let rotor = run(&rotor(), "Omega=0:1000:51");
    let campbell = sweep::plot::campbell_svg(&rotor, "rotor", true).unwrap();
    let t = svg_texts(&campbell);
    for l in ["natural frequency |λ|/2π / Hz", "f = 1·Omega/2π", "parameter Omega"] {
        assert!(t.iter().any(|x| x.contains(l)), "no `{l}` in {t:?}");
    }
    assert_eq!(sweep::plot::campbell_svg(&rotor, "rotor", true).unwrap(), campbell, "deterministic");
    let tex = sweep::plot::latex_document(&s, "ziegler_pendulum", false);
    assert_eq!(tex.matches("\\begin{axis}").count(), 4);
    assert!(tex.contains("\\texttt{flutter} at 20.0000000000"), "the boundary in the caption");
    let campbell_tex = sweep::plot::latex_figures(&rotor, true);
    assert!(campbell_tex.contains("{1*x/(2*pi)}") && !campbell_tex.contains("documentclass"));
    let ok = std::process::Command::new("pdflatex").arg("--version").output().is_ok_and(|o| o.status.success());
    assert!(ok || std::env::var_os("CI").is_none(), "pdflatex is required on CI");
    if !ok {
        eprintln!("note: pdflatex not found; the pgfplots compile check is skipped");
        return;
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("sweep_latex");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in [("ziegler", tex), ("rotor", sweep::plot::latex_document(&rotor, "rotor", true))] {
        std::fs::write(dir.join(format!("{name}.tex")), &text).unwrap();
        let out = std::process::Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error", &format!("{name}.tex")])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "pdflatex failed:\n{}", String::from_utf8_lossy(&out.stdout));
    }
}
