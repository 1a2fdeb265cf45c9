//! Static equilibria: the torqued pendulum's two equilibria and their poles in closed
//! form, a root check of h − Q independent of the solver, and the errors.
mod common;

use common::*;
use eomgen::eval::Env;
use eomgen::model::Model;
use eomgen::{equilibrium, Derivation, Options};

/// A pendulum (m l² φ̈ + c φ̇ + m g l sin φ = τ + u) held by a constant torque τ.
fn torqued(tau: f64) -> Model {
    model(&format!(
        r#"{{
        "name": "torqued", "coordinates": ["phi"],
        "parameters": {{"m": 2, "l": 0.5, "g": 9.81, "c": 0.3, "tau": {tau}}},
        "inputs": ["u"],
        "bodies": [{{"name": "bob", "mass": "m", "position": ["l*sin(phi)", "0", "-l*cos(phi)"]}}],
        "gravity": ["0", "0", "-g"],
        "dissipation": ["1/2*c*phi_dot^2"],
        "generalized_forces": ["tau + u"]
    }}"#
    ))
}

fn derive(m: Model) -> Derivation {
    eomgen::derive(m, &Options::default()).unwrap()
}

fn find(d: &Derivation, guess: &[f64]) -> Result<equilibrium::Equilibrium, String> {
    equilibrium::find(d, guess).map_err(|e| e.to_string())
}

/// The library route: `Options::equilibrium` makes `derive` search and fill it, with
/// the same result as the search on its own; a failed search is a typed error.
#[test]
fn derive_fills_the_equilibrium_of_its_options() {
    let tau = 0.5 * 2.0 * 9.81 * 0.5;
    let options = Options { equilibrium: Some(vec![3.0]), ..Options::default() };
    let d = eomgen::derive(torqued(tau), &options).unwrap();
    let e = d.equilibrium.as_ref().expect("derive fills the equilibrium");
    assert_close(e.point[0], 5.0 * std::f64::consts::PI / 6.0, 1e-11, "φ* = 5π/6");
    assert_eq!(e.point, find(&derive(torqued(tau)), &[3.0]).unwrap().point);
    let wrong = Options { equilibrium: Some(vec![0.1, 0.2]), ..Options::default() };
    match eomgen::derive(torqued(tau), &wrong) {
        Err(eomgen::DeriveError::Equilibrium(equilibrium::Error::GuessLength { expected: 1, found: 2 })) => {}
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn the_torqued_pendulum_has_a_stable_and_an_unstable_equilibrium() {
    let (m, l, g, c) = (2.0, 0.5, 9.81, 0.3);
    let tau = 0.5 * m * g * l;
    let d = derive(torqued(tau));
    let low = find(&d, &[0.1]).unwrap();
    let high = find(&d, &[3.0]).unwrap();
    // m g l sin φ = τ: φ = asin(1/2) = π/6 and 5π/6.
    assert_close(low.point[0], std::f64::consts::FRAC_PI_6, 1e-14, "lower equilibrium");
    assert_close(high.point[0], 5.0 * std::f64::consts::FRAC_PI_6, 1e-14, "upper equilibrium");
    assert!(low.residual < 1e-12 && high.residual < 1e-12);
    assert_eq!((low.stable, high.stable), (Some(true), Some(false)));
    // Poles of m l² s² + c s + m g l cos φ = 0.
    let (j, k) = (m * l * l, m * g * l * low.point[0].cos());
    let (re, im) = (-c / (2.0 * j), (k / j - (c / (2.0 * j)).powi(2)).sqrt());
    let mut poles: Vec<(f64, f64)> = low.poles.iter().map(|p| (p.re, p.im)).collect();
    poles.sort_by(|a, b| a.1.total_cmp(&b.1));
    for ((a, b), want) in poles.iter().zip([(re, -im), (re, im)]) {
        assert_close(*a, want.0, 1e-12, "pole real part");
        assert_close(*b, want.1, 1e-12, "pole imaginary part");
    }
    // At the upper one, k < 0: one real pole on either side of the imaginary axis.
    let kh = m * g * l * high.point[0].cos();
    let disc = ((c / j).powi(2) - 4.0 * kh / j).sqrt();
    let mut re_h: Vec<f64> = high.poles.iter().map(|p| p.re).collect();
    re_h.sort_by(f64::total_cmp);
    assert_close(re_h[0], (-c / j - disc) / 2.0, 1e-12, "unstable pole pair");
    assert_close(re_h[1], (-c / j + disc) / 2.0, 1e-12, "unstable pole pair");
}

/// A double pendulum held away from hanging by constant torques and a spring between
/// the links: its equilibrium is nowhere near q = 0.
fn torqued_double() -> Model {
    model(
        r#"{"name": "torqued_double", "coordinates": ["a", "b"],
        "parameters": {"m1": 1.3, "m2": 0.7, "l1": 0.8, "l2": 0.6, "g": 9.81, "k": 2.5, "t1": 4.0, "t2": -1.5},
        "bodies": [{"name": "p1", "mass": "m1", "position": ["l1*sin(a)", "0", "-l1*cos(a)"]},
                   {"name": "p2", "mass": "m2", "position": ["l1*sin(a) + l2*sin(b)", "0", "-l1*cos(a) - l2*cos(b)"]}],
        "gravity": ["0", "0", "-g"], "potential": ["1/2*k*(b - a)^2"],
        "generalized_forces": ["t1 - t2", "t2"]}"#,
    )
}

#[test]
fn every_equilibrium_found_is_a_root_of_the_equations_of_motion() {
    // Checked by evaluating M q̈ + h − Q at rest directly, not through the solver.
    let cases = [
        (example("double_pendulum"), vec![0.4, -0.3], false),
        (example("inverted_pendulum_springs"), vec![0.05], false),
        (torqued(0.3 * 2.0 * 9.81 * 0.5), vec![0.1], true),
        (torqued_double(), vec![0.3, 0.3], true),
    ];
    for (m, guess, away) in cases {
        let name = m.name.clone();
        let d = derive(m);
        let e = find(&d, &guess).unwrap_or_else(|err| panic!("{name}: {err}"));
        let mut env = Env::defaults(&d.model);
        for (q, x) in d.model.coordinates.iter().zip(&e.point) {
            env.set(q, *x);
        }
        for (h, q) in d.eom.h.iter().zip(&d.eom.q) {
            assert!(env.num(&(h - q)).abs() < 1e-10, "{name}: not at rest at {:?}", e.point);
        }
        // The examples hang at rest at q = 0; the torqued ones are held away from it.
        if away {
            assert!(e.point.iter().all(|x| x.abs() > 0.1), "{name}: {:?}", e.point);
        } else {
            assert!(e.point.iter().all(|x| x.abs() < 1e-12), "{name}: {:?}", e.point);
        }
        assert_eq!(e.stable, Some(true), "{name}");
    }
    // The single torqued pendulum in closed form: m g l sin φ = τ.
    let d = derive(torqued(0.3 * 2.0 * 9.81 * 0.5));
    assert_close(find(&d, &[0.1]).unwrap().point[0], 0.3f64.asin(), 1e-11, "asin(τ/mgl)");
}

#[test]
fn a_guess_at_an_equilibrium_takes_no_step() {
    let d = derive(example("inverted_pendulum_springs"));
    let e = find(&d, &[0.0]).unwrap();
    assert_eq!((e.steps, e.point[0]), (0, 0.0));
}

#[test]
fn no_equilibrium_and_a_singular_stiffness_are_errors_with_the_state() {
    // τ > m g l: gravity cannot hold the torque anywhere; Newton ends where the
    // residual is least, at φ = π/2, and says so.
    let d = derive(torqued(20.0));
    let err = find(&d, &[0.3]).unwrap_err();
    assert!(
        err.starts_with("Newton's method stalled at phi = 1.5708") || err.starts_with("no static equilibrium reached"),
        "{err}"
    );
    // A coordinate nothing holds: every y is an equilibrium, none is isolated. The
    // least-norm Newton step moves across that line only: the nearest equilibrium, one
    // free direction.
    let d = derive(model(
        r#"{"name": "free", "coordinates": ["x", "y"], "parameters": {"m": 1, "k": 4},
            "bodies": [{"name": "p", "mass": "m", "position": ["x", "y", "0"]}],
            "potential": ["1/2*k*x^2"]}"#,
    ));
    let e = find(&d, &[0.3, 1.0]).unwrap();
    assert_eq!(e.point, vec![0.0, 1.0]);
    assert_eq!(e.free, 1);
    // Nothing holds anything and something pushes: no equilibrium, and the error says
    // that h − Q along x is the same everywhere (issue 26; before, a singular stiffness).
    let d = derive(model(
        r#"{"name": "pushed", "coordinates": ["x"], "parameters": {"m": 1},
            "bodies": [{"name": "p", "mass": "m", "position": ["x", "0", "0"]}],
            "generalized_forces": ["1"]}"#,
    ));
    let err = find(&d, &[0.3]).unwrap_err();
    assert_eq!(
        err,
        "h − Q along `x` is -1.000000e0 at rest wherever the coordinates are (the guess and four positions about it): nothing balances it, so there is no static equilibrium (as for a free-floating body under gravity)"
    );
    // τ = m g l at φ = π/2: a degenerate equilibrium (a zero pole) is still found.
    let d = derive(torqued(2.0 * 9.81 * 0.5));
    let e = find(&d, &[std::f64::consts::FRAC_PI_2]).unwrap();
    assert!(e.poles.iter().any(|p| p.re.abs() < 1e-9 && p.im == 0.0), "{:?}", e.poles);
}

#[test]
fn guesses_are_checked_by_name_and_value() {
    let m = torqued(1.0);
    assert_eq!(equilibrium::parse_guess(&m, r#"{"phi": "l*2"}"#), Ok(vec![1.0]));
    assert_eq!(equilibrium::parse_guess(&m, r#"{}"#), Ok(vec![0.0]));
    let errs = [
        (r#"{"psi": 1}"#, "`psi` is not a coordinate (the coordinates are phi)"),
        (r#"[1]"#, "must be a JSON object of coordinates"),
        (r#"{"phi": true}"#, "`phi`: true is neither a number nor an expression string"),
        (r#"{"phi": "phi_dot"}"#, "`phi`: no value for `phi_dot` (a guess may use the parameters only)"),
        (r#"{"phi": "1 +"}"#, "`phi`: `1 +` at column"),
        (r#"{"phi": 1"#, "is not JSON"),
    ];
    for (text, want) in errs {
        let err = equilibrium::parse_guess(&m, text).unwrap_err().to_string();
        assert!(err.contains(want), "{text}: {err}");
    }
}
