//! The generated Rust of the constrained examples (issue 15): rustfmt fixed points,
//! compiled with clippy `-D warnings`, then simulated for 10 s with the generated `rhs`
//! (z = [q; q̇_i], RK4): energy conservation of a conservative closed loop and of the rolling disc, the
//! holonomic drift |Φ| with `project` and without, the constraint forces against the
//! closed form, and the linear models' A and B against the derivation's numeric section;
//! the Gough–Stewart platform's Φ, A q̇ and energy along a motion and its constraint
//! forces under a static load against a hand force and moment balance.

use std::path::{Path, PathBuf};
use std::process::Command;

fn project_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("constrained-check")
}

/// Shared with tests/rust_codegen.rs, so nalgebra is built once.
fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("generated-check-target")
}

const MODELS: [&str; 5] = ["rolling_wheel", "four_bar", "slider_crank", "disc_on_incline", "rolling_disc"];

/// Modules derived on named intermediates (issue 23 item 5): three examples forced onto
/// that route, and the closed spatial chain of four rods (`generators`), whose Auto form
/// is that route (here without gravity); module name, model.
fn tape_models() -> Vec<(String, eomgen::model::Model)> {
    let mut out = Vec::new();
    for name in ["four_bar", "slider_crank", "rolling_disc"] {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
        out.push((format!("{name}_tape"), eomgen::model::load(&p).unwrap()));
    }
    let mut chain: serde_json::Value = serde_json::from_str(&eomgen::generators::closed_spatial_chain(4)).unwrap();
    // Without gravity the V is not torn down: a smooth motion of the loop, T constant.
    chain.as_object_mut().unwrap().remove("linearize");
    chain["gravity"] = serde_json::json!(["0", "0", "0"]);
    out.push(("closed_chain".to_string(), eomgen::model::from_str(&chain.to_string()).unwrap()));
    // The Whipple bicycle (issue 24), on intermediates by Auto.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/constrained/bicycle.json");
    out.push(("bicycle".to_string(), eomgen::model::load(&p).unwrap()));
    // The Gough–Stewart platform (issue 24): 24 coordinates, 18 rows; its Auto form is
    // that route. Without its linear model (the module is half the size).
    let mut stewart: serde_json::Value = serde_json::from_str(&eomgen::generators::stewart()).unwrap();
    stewart.as_object_mut().unwrap().remove("linearize");
    out.push(("stewart".to_string(), eomgen::model::from_str(&stewart.to_string()).unwrap()));
    out
}

const MAIN: &str = r#"
use nalgebra::SVector;
use constrained_check::*;

/// 10 s of RK4 with dt = 5e-4 from a consistent state; prints the largest |Φ| and
/// |E − E0| (E = T + V) with and without `project` after each step.
macro_rules! simulate {
    ($m:ident, $q0:expr, $qdi0:expr) => {{
        use $m::*;
        let p = Params::default();
        let u = SVector::<f64, NU>::zeros();
        let q0 = project(0.0, &SVector::<f64, NQ>::from_row_slice(&$q0), &p);
        let energy_of = |z: &SVector<f64, NZ>| {
            let q: SVector<f64, NQ> = z.fixed_rows::<NQ>(0).into_owned();
            let qdi: SVector<f64, NI> = z.fixed_rows::<NI>(NQ).into_owned();
            let (t, v) = energy(0.0, &q, &velocities(0.0, &q, &qdi, &p), &p);
            t + v
        };
        for projected in [false, true] {
            let mut z = SVector::<f64, NZ>::zeros();
            z.fixed_rows_mut::<NQ>(0).copy_from(&q0);
            z.fixed_rows_mut::<NI>(NQ).copy_from(&SVector::<f64, NI>::from_row_slice(&$qdi0));
            let e0 = energy_of(&z);
            let (mut drift, mut energy_error) = (0.0_f64, 0.0_f64);
            let dt = 5e-4;
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let k1 = rhs(t, &z, &u, &p);
                let k2 = rhs(t + dt / 2.0, &(z + k1 * (dt / 2.0)), &u, &p);
                let k3 = rhs(t + dt / 2.0, &(z + k2 * (dt / 2.0)), &u, &p);
                let k4 = rhs(t + dt, &(z + k3 * dt), &u, &p);
                z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
                if projected {
                    let q = project(t + dt, &z.fixed_rows::<NQ>(0).into_owned(), &p);
                    z.fixed_rows_mut::<NQ>(0).copy_from(&q);
                }
                let q: SVector<f64, NQ> = z.fixed_rows::<NQ>(0).into_owned();
                drift = drift.max(constraint_residuals(t + dt, &q, &p).norm());
                energy_error = energy_error.max((energy_of(&z) - e0).abs());
            }
            println!("{} projected={projected} drift={drift:e} energy={energy_error:e} e0={e0}", stringify!($m));
        }
    }};
}

macro_rules! linear {
    ($m:ident $(, $t:expr)?) => {{
        use $m::*;
        let lin = linear($($t,)? &Params::default());
        let all: Vec<String> = lin.a.iter().chain(lin.b.iter()).map(|x| format!("{x:e}")).collect();
        println!("{} linear {}", stringify!($m), all.join(" "));
    }};
}

/// The Gough–Stewart platform: 2 s of free motion (no gravity, no force; RK4, dt = 4e-3)
/// from 1e-7 off Φ = 0, with and without `project`: the largest |Φ|, |A q̇| (the velocity-level constraints,
/// q̇ = T q̇_i + τ) and |E − E0|; then a static load: massless legs, the plate's weight at
/// a pose off the symmetric one, the leg forces f from the 6 × 6 balance of forces and
/// moments on the plate solved here (each leg a two-force member along its axis e_i), the
/// actuators set to f: q̈_i must vanish and λ of leg i (its tip's `coincide` rows, the
/// force of the plate on the leg) must be −f_i e_i.
fn stewart_checks() {
    use nalgebra::{Matrix3, SMatrix, Vector3};
    use stewart::*;
    let param = |p: &Params, name: &str| p.to_array()[PARAMETERS.iter().position(|n| *n == name).unwrap()];
    let home = |p: &Params| {
        let mut q = SVector::<f64, NQ>::zeros();
        q[2] = p.h0;
        for i in 0..6 {
            q[8 + 3 * i] = param(p, &format!("L0{}", i + 1));
        }
        q
    };
    let mut p = Params::default();
    p.g = 0.0;
    let u = SVector::<f64, NU>::zeros();
    let mut q0 = home(&p);
    q0[0] = 0.02;
    q0[3] = 0.05;
    q0[5] = -0.04;
    // Started 1e-7 off Φ = 0 (in s1): without `project` the offset stays, with it the
    // first step puts the legs back.
    let mut q0 = project(0.0, &q0, &p);
    q0[8] += 1e-7;
    let qdi0 = SVector::<f64, NI>::from_row_slice(&[0.05, -0.1, 0.075, 0.25, -0.15, 0.2]);
    let energy_of = |z: &SVector<f64, NZ>| {
        let q: SVector<f64, NQ> = z.fixed_rows::<NQ>(0).into_owned();
        let qdi: SVector<f64, NI> = z.fixed_rows::<NI>(NQ).into_owned();
        let (t, v) = energy(0.0, &q, &velocities(0.0, &q, &qdi, &p), &p);
        t + v
    };
    for projected in [false, true] {
        let mut z = SVector::<f64, NZ>::zeros();
        z.fixed_rows_mut::<NQ>(0).copy_from(&q0);
        z.fixed_rows_mut::<NI>(NQ).copy_from(&qdi0);
        let e0 = energy_of(&z);
        let (mut drift, mut velocity, mut energy_error) = (0.0_f64, 0.0_f64, 0.0_f64);
        let dt = 4e-3;
        for k in 0..500 {
            let t = k as f64 * dt;
            let k1 = rhs(t, &z, &u, &p);
            let k2 = rhs(t + dt / 2.0, &(z + k1 * (dt / 2.0)), &u, &p);
            let k3 = rhs(t + dt / 2.0, &(z + k2 * (dt / 2.0)), &u, &p);
            let k4 = rhs(t + dt, &(z + k3 * dt), &u, &p);
            z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            if projected {
                let q = project(t + dt, &z.fixed_rows::<NQ>(0).into_owned(), &p);
                z.fixed_rows_mut::<NQ>(0).copy_from(&q);
            }
            let q: SVector<f64, NQ> = z.fixed_rows::<NQ>(0).into_owned();
            let qdi: SVector<f64, NI> = z.fixed_rows::<NI>(NQ).into_owned();
            drift = drift.max(constraint_residuals(t + dt, &q, &p).norm());
            velocity = velocity.max((constraint_matrix(t + dt, &q, &p) * velocities(t + dt, &q, &qdi, &p)).norm());
            energy_error = energy_error.max((energy_of(&z) - e0).abs());
        }
        println!("stewart projected={projected} drift={drift:e} velocity={velocity:e} energy={energy_error:e} e0={e0}");
    }
    let mut p = Params::default();
    p.mc = 0.0;
    p.mp = 0.0;
    let mut q = home(&p);
    for (i, dq) in [0.03, -0.02, 0.04, 0.06, -0.05, 0.08].iter().enumerate() {
        q[i] += dq;
    }
    let q = project(0.0, &q, &p);
    let (sa, ca) = q[3].sin_cos();
    let (sb, cb) = q[4].sin_cos();
    let (sg, cg) = q[5].sin_cos();
    let rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca)
        * Matrix3::new(cb, 0.0, sb, 0.0, 1.0, 0.0, -sb, 0.0, cb)
        * Matrix3::new(cg, -sg, 0.0, sg, cg, 0.0, 0.0, 0.0, 1.0);
    let centre = Vector3::new(q[0], q[1], q[2]);
    let mut balance = SMatrix::<f64, 6, 6>::zeros();
    let mut axes = Vec::new();
    for i in 1..=6 {
        let base = Vector3::new(param(&p, &format!("bx{i}")), param(&p, &format!("by{i}")), 0.0);
        let arm = rotation * Vector3::new(param(&p, &format!("px{i}")), param(&p, &format!("py{i}")), 0.0);
        let e = (centre + arm - base).normalize();
        balance.fixed_view_mut::<3, 1>(0, i - 1).copy_from(&e);
        balance.fixed_view_mut::<3, 1>(3, i - 1).copy_from(&arm.cross(&e));
        axes.push(e);
    }
    let load = SVector::<f64, 6>::new(0.0, 0.0, p.m_p * p.g, 0.0, 0.0, 0.0);
    let f = balance.lu().solve(&load).unwrap();
    let u = SVector::<f64, NU>::from_iterator(f.iter().copied());
    let mut z = SVector::<f64, NZ>::zeros();
    z.fixed_rows_mut::<NQ>(0).copy_from(&q);
    let acceleration = rhs(0.0, &z, &u, &p).fixed_rows::<NI>(NQ).norm();
    let lambda = constraint_forces(0.0, &q, &SVector::zeros(), &u, &p);
    let error = (0..6).map(|i| (lambda.fixed_rows::<3>(3 * i) + axes[i] * f[i]).norm()).fold(0.0, f64::max);
    let spread = f.max() - f.min();
    println!("stewart statics acceleration={acceleration:e} lambda={error:e} force={} spread={spread:e}", f.norm());
}

fn main() {
    simulate!(four_bar, [1.0, 0.5, 1.6], [3.0]);
    simulate!(slider_crank, [0.4, 0.1, 0.35], [5.0]);
    simulate!(disc_on_incline, [0.0, 0.0], [1.0]);
    // Leaning 0.3 rad, spinning fast enough to stay up: rolling is workless, T + V constant.
    simulate!(rolling_disc, [0.0, 0.0, 0.0, 0.3, 0.0], [0.5, 0.0, 6.0]);
    {
        use disc_on_incline::*;
        let p = Params::default();
        let nu = constraint_forces(0.0, &SVector::zeros(), &SVector::zeros(), &SVector::zeros(), &p);
        println!("disc_on_incline lambda={:e}", nu[0] + p.m * p.g * p.alpha.sin() / 3.0);
    }
    {
        use rolling_wheel::*;
        let p = Params::default();
        let z = SVector::<f64, NZ>::from_row_slice(&[0.1, 0.2, 0.3, 0.4, 1.5, -0.5]);
        let u = SVector::<f64, NU>::from_row_slice(&[0.7, 0.2]);
        let zd = rhs(0.0, &z, &u, &p);
        let r2 = p.r * p.r;
        let err = (zd[4] - 2.0 * 0.7 / (3.0 * p.m * r2)).abs() + (zd[5] - 4.0 * 0.2 / (p.m * r2)).abs()
            + (zd[0] + p.r * 1.5 * 0.4_f64.cos()).abs() + (zd[1] + p.r * 1.5 * 0.4_f64.sin()).abs();
        println!("rolling_wheel closed_form={err:e}");
    }
    // The same on named intermediates, and the closed spatial chain (V-shaped, moving
    // slowly: with these dependent names it meets a dead centre, det A_d = 0, after 12 s).
    simulate!(four_bar_tape, [1.0, 0.5, 1.6], [3.0]);
    simulate!(slider_crank_tape, [0.4, 0.1, 0.35], [5.0]);
    simulate!(rolling_disc_tape, [0.0, 0.0, 0.0, 0.3, 0.0], [0.5, 0.0, 6.0]);
    simulate!(closed_chain, [0.0, 0.3, 0.0, 0.0, 0.0, -0.6, 0.0, 0.0], [0.02, -0.01, 0.01, 0.02, -0.004]);
    // The bicycle at 5 m/s (thR_dot = -v/rR) with a roll-rate kick: self-stable, T + V kept.
    simulate!(bicycle, [0.0; 8], [0.5, -5.0 / 0.3, 0.0]);
    stewart_checks();
    // The linear models (column-major A then B).
    linear!(rolling_wheel);
    linear!(slider_crank);
    linear!(slider_crank_tape);
    // Its reference moves with t (x = v t, the wheel angles): `linear` takes t.
    linear!(bicycle, 0.0);
}
"#;

fn write_if_changed(path: &Path, text: &str) {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    std::fs::write(path, text).unwrap();
}

fn build() -> String {
    let src = project_dir().join("src");
    std::fs::create_dir_all(&src).unwrap();
    write_if_changed(
        &project_dir().join("Cargo.toml"),
        "[package]\nname = \"constrained_check\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\nnalgebra = \"0.33\"\n\n[workspace]\n",
    );
    let mut lib = String::from("//! The generated modules.\n#![deny(missing_docs)]\n");
    for name in MODELS {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
        let m = eomgen::model::load(&p).unwrap();
        let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
        let code = eomgen::emit::rust::module(&eomgen::emit::ir::doc(&d), "test");
        write_if_changed(&src.join(format!("{name}.rs")), &code);
        lib.push_str(&format!("/// `{name}`.\npub mod {name} {{\n    include!(\"{name}.rs\");\n}}\n"));
    }
    for (name, m) in tape_models() {
        let options = eomgen::Options { form: eomgen::Form::Intermediates, ..Default::default() };
        let d = eomgen::derive(m, &options).unwrap();
        assert!(!d.intermediates.is_empty(), "{name}: on intermediates");
        let code = eomgen::emit::rust::module(&eomgen::emit::ir::doc(&d), "test");
        write_if_changed(&src.join(format!("{name}.rs")), &code);
        lib.push_str(&format!("/// `{name}`.\npub mod {name} {{\n    include!(\"{name}.rs\");\n}}\n"));
    }
    write_if_changed(&src.join("lib.rs"), &lib);
    write_if_changed(&src.join("main.rs"), MAIN);
    let cargo = |args: &[&str]| {
        let out = Command::new("cargo")
            .args(args)
            .env("CARGO_TARGET_DIR", target_dir())
            .current_dir(project_dir())
            .output()
            .unwrap();
        assert!(out.status.success(), "cargo {args:?}:\n{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    // Every module a rustfmt fixed point (rustfmt's defaults, as for the other modules).
    write_if_changed(&project_dir().join("rustfmt.toml"), "# defaults\n");
    let tape_names: Vec<String> = tape_models().into_iter().map(|(n, _)| n).collect();
    for name in MODELS.iter().map(|n| n.to_string()).chain(tape_names) {
        let file = src.join(format!("{name}.rs"));
        let out = Command::new("rustfmt").args(["--edition", "2021", "--check"]).arg(&file).output().unwrap();
        assert!(out.status.success(), "rustfmt --check {name}:\n{}", String::from_utf8_lossy(&out.stdout));
    }
    cargo(&["clippy", "--offline", "--quiet", "--lib", "--", "-D", "warnings"]);
    cargo(&["run", "--offline", "--quiet", "--release"])
}

fn value(out: &str, line: &str, key: &str) -> f64 {
    let l = out.lines().find(|l| l.starts_with(line)).unwrap_or_else(|| panic!("no `{line}` in\n{out}"));
    let v = l.split_whitespace().find_map(|w| w.strip_prefix(&format!("{key}="))).unwrap();
    v.parse().unwrap()
}

#[test]
fn generated_constrained_models_simulate_and_conserve() {
    let out = build();
    eprintln!("{out}");
    for m in ["four_bar", "slider_crank", "disc_on_incline"] {
        let free = format!("{m} projected=false");
        let proj = format!("{m} projected=true");
        assert!(value(&out, &proj, "drift") < 1e-8, "{out}");
        assert!(value(&out, &proj, "energy") < 1e-8, "{out}");
        assert!(value(&out, &free, "energy") < 1e-6, "{out}");
        // Reported: without projection the loop drifts, but stays small over 10 s.
        assert!(value(&out, &free, "drift").is_finite(), "{out}");
    }
    // On named intermediates (numeric elimination of A_d) the same, and the closed
    // spatial chain keeps its loop and its energy.
    for m in ["four_bar_tape", "slider_crank_tape", "closed_chain", "bicycle"] {
        let proj = format!("{m} projected=true");
        assert!(value(&out, &proj, "drift") < 1e-8, "{out}");
        assert!(value(&out, &format!("{m} projected=false"), "energy") < 1e-6, "{out}");
    }
    assert!(value(&out, "rolling_disc_tape projected=false", "energy") < 1e-8, "{out}");
    // The loop moves freely (no gravity, no force): T is constant to rounding.
    let e0 = value(&out, "closed_chain projected=false", "e0");
    assert!(value(&out, "closed_chain projected=false", "energy") < 1e-10 * e0, "{out}");
    // The bicycle: conservative (the rolling constraints do no work).
    let e0 = value(&out, "bicycle projected=false", "e0");
    assert!(value(&out, "bicycle projected=true", "energy") < 1e-9 * e0.abs(), "{out}");
    // SymPy's rolling disc: nonholonomic only, so no drift; the energy is kept by RK4.
    assert!(value(&out, "rolling_disc projected=false", "energy") < 1e-8, "{out}");
    assert!(value(&out, "rolling_disc projected=true", "drift") == 0.0, "{out}");
    assert!(value(&out, "disc_on_incline lambda", "lambda") < 1e-12, "{out}");
    assert!(value(&out, "rolling_wheel closed_form", "closed_form") < 1e-12, "{out}");
    // The Gough–Stewart platform: Φ = 0 and A q̇ = 0 kept along the motion with
    // `project`, T constant (no gravity, no force); at a static load the hand leg forces
    // hold the plate and are the constraint forces.
    let e0 = value(&out, "stewart projected=true", "e0");
    assert!(value(&out, "stewart projected=true", "drift") < 1e-10, "{out}");
    assert!(value(&out, "stewart projected=true", "velocity") < 1e-10, "{out}");
    assert!(value(&out, "stewart projected=false", "velocity") < 1e-10, "{out}");
    assert!(value(&out, "stewart projected=false", "energy") < 1e-9 * e0, "{out}");
    let free = value(&out, "stewart projected=false", "drift");
    assert!((1e-8..1e-6).contains(&free), "{out}");
    let force = value(&out, "stewart statics", "force");
    assert!(value(&out, "stewart statics", "acceleration") < 1e-9, "{out}");
    assert!(value(&out, "stewart statics", "lambda") < 1e-10 * force, "{out}");
    // Off the symmetric pose the legs carry different forces (the check is not void).
    assert!(value(&out, "stewart statics", "spread") > 1e-3 * force, "{out}");
    // The generated linear models: A and B equal the derivation's numeric section.
    for (name, file) in [
        ("rolling_wheel", "rolling_wheel"),
        ("slider_crank", "slider_crank"),
        ("slider_crank_tape", "slider_crank"),
        ("bicycle", "bicycle"),
    ] {
        let line = out.lines().find(|l| l.starts_with(&format!("{name} linear "))).expect("a linear line");
        let got: Vec<f64> = line.split_whitespace().skip(2).map(|w| w.parse().unwrap()).collect();
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{file}.json"));
        let d = eomgen::derive(eomgen::model::load(&p).unwrap(), &eomgen::Options::default()).unwrap();
        let (a, b) = d.numeric.as_ref().unwrap().state_space.as_ref().unwrap();
        let want: Vec<f64> = a.iter().chain(b.iter()).copied().collect();
        assert_eq!(got.len(), want.len(), "{name}: {line}");
        for (x, y) in got.iter().zip(&want) {
            assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{name}: {x} vs {y}");
        }
    }
}
