//! The command line, run as a child process. This test binary never calls Symbolica
//! itself: a restricted Symbolica instance allows one process per user, so the CLI
//! children must be the only ones.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn eomgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eomgen")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn example(name: &str) -> String {
    format!("{}/examples/models/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eomgen-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn help_and_version() {
    for args in [&["--help"][..], &["--version"], &["check", "--help"], &["derive", "--help"]] {
        let o = eomgen(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    assert!(String::from_utf8_lossy(&eomgen(&["--version"]).stdout).starts_with("eomgen "));
    let help = String::from_utf8_lossy(&eomgen(&["derive", "--help"]).stdout).into_owned();
    assert!(help.contains("--emit") && help.contains("--dt") && help.contains("--output"));
}

#[test]
fn usage_errors_exit_2() {
    assert_eq!(eomgen(&[]).status.code(), Some(2));
    assert_eq!(eomgen(&["check"]).status.code(), Some(2));
    assert_eq!(eomgen(&["derive", &example("double_pendulum")]).status.code(), Some(2), "-o is required");
    assert_eq!(eomgen(&["frobnicate"]).status.code(), Some(2));
    let o = eomgen(&["derive", &example("double_pendulum"), "-o", "/tmp/x.json", "--dt", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`--dt 0` must be a positive number"));
}

#[test]
fn check_accepts_every_example() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let files = |d: &Path| std::fs::read_dir(d).unwrap().map(|f| f.unwrap().path()).collect::<Vec<_>>();
    let models = files(&dir).into_iter().chain(files(&dir.join("../constrained")));
    for p in models.filter(|p| p.extension().is_some_and(|x| x == "json")) {
        let o = eomgen(&["check", p.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {}", p.display(), stderr(&o));
        assert!(stderr(&o).contains(": valid"));
    }
}

#[test]
fn check_reports_all_problems_with_exit_1() {
    let d = temp_dir("bad");
    let p = d.join("bad.json");
    std::fs::write(
        &p,
        r#"{"name": "a", "coordinates": ["x"], "bodies": [{"name": "b", "mass": "m", "position": ["x", "y", "0"]}]}"#,
    )
    .unwrap();
    let o = eomgen(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("(2 problems)"), "{e}");
    assert!(e.contains("- `bodies[0].mass`: unknown symbol `m`"), "{e}");
    assert!(e.contains("- `bodies[0].position[1]`: unknown symbol `y`"), "{e}");
    let o = eomgen(&["check", "no/such/file.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: cannot read `no/such/file.json`: No such file or directory (os error 2)\n");
}

fn derive_json(name: &str, out: &Path, extra: &[&str]) -> serde_json::Value {
    let ex = example(name);
    let mut args = vec!["derive", &ex, "--emit", "json", "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = eomgen(&args);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn derive_writes_the_sections_that_apply() {
    let d = temp_dir("sections");
    let dp = derive_json("double_pendulum", &d.join("dp.json"), &[]);
    assert_eq!(dp["format"], "eomgen/1");
    assert_eq!(dp["coordinates"], serde_json::json!(["phi1", "phi2"]));
    for key in ["kinematics", "energy", "eom", "linearized", "numeric"] {
        assert!(dp.get(key).is_some(), "missing {key}");
    }
    assert!(dp["kinematics"]["bodies"]["mass1"].get("rotation").is_none(), "a particle has no rotation keys");
    let sp = derive_json("spherical_pendulum_lt", &d.join("sp.json"), &[]);
    assert!(sp.get("linearized").is_none() && sp.get("numeric").is_none(), "no linearize, no such sections");
    let roll = derive_json("rotating_roll", &d.join("roll.json"), &[]);
    assert!(roll["kinematics"]["bodies"]["roll"].get("rotation_jacobian").is_some());
}

#[test]
fn derive_options_dt_and_point() {
    let d = temp_dir("options");
    let j = derive_json("spring_mass_damper", &d.join("smd.json"), &["--dt", "0.01"]);
    assert_eq!(j["numeric"]["dt"], 0.01);
    assert_eq!(j["numeric"]["A_dis"].as_array().unwrap().len(), 2);
    let up = derive_json("cart_pole", &d.join("up.json"), &[]);
    assert_eq!(up["numeric"]["stable"], false);
    let down = derive_json("cart_pole", &d.join("down.json"), &["--point", r#"{"x": "0", "phi": "pi"}"#]);
    assert_eq!(down["numeric"]["stable"], true);
    let o = eomgen(&[
        "derive",
        &example("cart_pole"),
        "-o",
        d.join("bad.json").to_str().unwrap(),
        "--point",
        r#"{"x": "q"}"#,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`linearize.point.x`: unknown symbol `q`"), "{}", stderr(&o));
}

#[test]
fn derive_is_deterministic_and_writes_only_when_changed() {
    let d = temp_dir("determinism");
    let (a, b) = (d.join("a.json"), d.join("b.json"));
    derive_json("rotating_roll", &a, &[]);
    derive_json("rotating_roll", &b, &[]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let o = eomgen(&["derive", &example("rotating_roll"), "-o", a.to_str().unwrap()]);
    assert!(stderr(&o).contains("is up to date"), "{}", stderr(&o));
}

#[test]
fn failures_leave_no_partial_file_and_never_touch_the_model() {
    let d = temp_dir("failures");
    let bad = d.join("bad.json");
    std::fs::write(&bad, r#"{"name": "a"}"#).unwrap();
    let out = d.join("out.json");
    assert_eq!(eomgen(&["derive", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]).status.code(), Some(1));
    assert!(!out.exists(), "no output after a model error");
    let model = d.join("model.json");
    std::fs::copy(example("spring_mass_damper"), &model).unwrap();
    let before = std::fs::read(&model).unwrap();
    let o = eomgen(&["derive", model.to_str().unwrap(), "-o", model.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("refusing to overwrite the model file"));
    assert_eq!(std::fs::read(&model).unwrap(), before);
    let o = eomgen(&["derive", model.to_str().unwrap(), "-o", "/nonexistent-dir/out.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot write `/nonexistent-dir/out.json`"), "{}", stderr(&o));
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn derive_reports_progress_on_stderr() {
    let d = temp_dir("progress");
    let o = eomgen(&["derive", &example("double_pendulum"), "-o", d.join("x.json").to_str().unwrap()]);
    let e = stderr(&o);
    for stage in [
        "kinematics",
        "kinematics: body mass1",
        "kinematics: body mass2",
        "energies",
        "equations of motion",
        "linearization",
        "state space",
    ] {
        assert!(e.contains(&format!("double_pendulum: {stage}")), "{e}");
    }
}

#[test]
fn derive_emits_rust_and_latex() {
    let d = temp_dir("emit");
    let rs = d.join("dp.rs");
    let o = eomgen(&["derive", &example("double_pendulum"), "--emit", "rust", "-o", rs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let code = std::fs::read_to_string(&rs).unwrap();
    assert!(code.starts_with("// @generated by eomgen"), "{}", &code[..80]);
    assert!(code.contains("pub fn rhs(") && code.contains("pub fn linear("));
    let tex = d.join("dp.tex");
    let o = eomgen(&["derive", &example("double_pendulum"), "--emit", "latex", "-o", tex.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fragment = std::fs::read_to_string(&tex).unwrap();
    assert!(fragment.starts_with("% @generated by eomgen") && !fragment.contains("\\documentclass"));
    let o = eomgen(&[
        "derive",
        &example("double_pendulum"),
        "--emit",
        "latex",
        "--standalone",
        "-o",
        tex.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let doc = std::fs::read_to_string(&tex).unwrap();
    assert!(doc.contains("\\documentclass") && doc.contains(fragment.lines().nth(5).unwrap()));
}

#[test]
fn derive_finds_a_static_equilibrium_or_fails_without_output() {
    let dir = temp_dir("equilibrium");
    let out = dir.join("out.json");
    let doc = derive_json("inverted_pendulum_springs", &out, &["--equilibrium", r#"{"phi": 0.05}"#]);
    let e = &doc["equilibrium"];
    assert_eq!(e["point"]["phi"], serde_json::json!(0.0), "{e}");
    assert_eq!(e["stable"], serde_json::json!(true));
    let bad = dir.join("bad.json");
    let o = eomgen(&["derive", &example("inverted_pendulum_springs"), "-o"]);
    assert_eq!(o.status.code(), Some(2));
    let o = eomgen(&[
        "derive",
        &example("inverted_pendulum_springs"),
        "-o",
        bad.to_str().unwrap(),
        "--equilibrium",
        r#"{"x": 1}"#,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("error: --equilibrium: `x` is not a coordinate"), "{}", stderr(&o));
    assert!(!bad.exists());
}

#[test]
fn an_undefined_expression_is_reported_once_by_eomgen_not_by_symbolica() {
    let dir = temp_dir("undefined");
    let model = dir.join("m.json");
    std::fs::write(
        &model,
        r#"{"name": "u", "coordinates": ["x"], "parameters": {"m": 1},
            "bodies": [{"name": "p", "mass": "m", "position": ["x", "0", "0"]}],
            "potential": ["1/(x - x)"]}"#,
    )
    .unwrap();
    let o = eomgen(&["derive", model.to_str().unwrap(), "-o", dir.join("out.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("potential[0]") && err.contains("is undefined"), "{err}");
    // Symbolica's default log subscriber would write a WARN line to standard output.
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("WARN") && !err.contains("WARN"), "{out}{err}");
}

#[test]
fn derive_frf_adds_the_section_and_plots() {
    let dir = temp_dir("frf");
    let out = dir.join("smd.json");
    let plots = dir.join("plots");
    let o = eomgen(&[
        "derive",
        &example("spring_mass_damper"),
        "-o",
        out.to_str().unwrap(),
        "--frf",
        "0.1:100:50",
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let r = v["frequency_response"].as_object().unwrap();
    let keys: Vec<&str> = r.keys().map(String::as_str).collect();
    assert_eq!(keys, ["frequencies_hz", "inputs", "outputs", "magnitude", "phase_deg", "peaks"]);
    assert_eq!(r["frequencies_hz"].as_array().unwrap().len(), 50);
    assert_eq!(r["magnitude"][1][0].as_array().unwrap().len(), 50);
    assert_eq!(r["peaks"][0]["output"], "position");
    for f in ["poles.svg", "modes.svg", "bode.svg"] {
        let svg = std::fs::read_to_string(plots.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(svg.starts_with("<svg") && svg.contains("<polyline"), "{f}");
    }
    let tex = dir.join("smd.tex");
    let o = eomgen(&[
        "derive",
        &example("spring_mass_damper"),
        "--emit",
        "latex",
        "-o",
        tex.to_str().unwrap(),
        "--frf",
        "0.1:100:50",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&tex).unwrap().contains("\\begin{loglogaxis}"));
    let o = eomgen(&["derive", &example("spring_mass_damper"), "-o", out.to_str().unwrap(), "--frf", "100:1:5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--frf: `100:1:5`"), "{}", stderr(&o));
    let o = eomgen(&[
        "derive",
        &example("spring_mass_damper"),
        "-o",
        out.to_str().unwrap(),
        "--frf",
        "1:10:5",
        "--frf-excitation",
        "ground:x0",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`x0` is not a parameter"), "{}", stderr(&o));
}

#[test]
fn simulate_writes_csv_plot_and_energy_report() {
    let dir = temp_dir("simulate");
    let csv = dir.join("traj.csv");
    let svg = dir.join("traj.svg");
    let o = eomgen(&[
        "simulate",
        &example("double_pendulum"),
        "-o",
        csv.to_str().unwrap(),
        "--t-end",
        "2",
        "--dt-out",
        "0.05",
        "--initial",
        r#"{"phi1": 0.5, "phi2_dot": 1}"#,
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("energy drift: E(end) − E(0) = "), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,phi1,phi2,phi1_dot,phi2_dot,T,V,E"));
    let first: Vec<f64> = lines.next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(&first[..5], &[0.0, 0.5, 0.0, 0.0, 1.0]);
    assert_eq!(text.lines().count(), 42);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("time t / s"));
    // bad --initial / --inputs: the path, exit 1, no file
    let bad = dir.join("bad.csv");
    for (flag, value, expect) in [
        ("--initial", r#"{"phi3": 1}"#, "--initial.phi3: `phi3` is not a coordinate or velocity"),
        ("--inputs", r#"{"tau": "sin(3*t)"}"#, "--inputs.tau: `tau` is not an input"),
        ("--initial", "{", "--initial: not JSON"),
    ] {
        let o = eomgen(&["simulate", &example("double_pendulum"), "-o", bad.to_str().unwrap(), flag, value]);
        assert_eq!(o.status.code(), Some(1), "{flag} {value}");
        assert!(stderr(&o).contains(expect), "{}", stderr(&o));
        assert!(!bad.exists());
    }
    let o = eomgen(&["simulate", &example("double_pendulum"), "-o", bad.to_str().unwrap(), "--t-end", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}

/// The issue 23 paths as a new user takes them: the rolling wheel simulated rolls
/// (x moves, x_dot = −R β̇ cos γ, μ columns, max |Ψ| reported); the UR5 imported
/// from URDF simulates and rests from a guess.
#[test]
fn simulate_and_equilibrium_of_constrained_models_and_robots() {
    let dir = temp_dir("compose");
    let csv = dir.join("rw.csv");
    let rw = format!("{}/examples/constrained/rolling_wheel.json", env!("CARGO_MANIFEST_DIR"));
    let o = eomgen(&[
        "simulate",
        &rw,
        "-o",
        csv.to_str().unwrap(),
        "--t-end",
        "1",
        "--dt-out",
        "0.1",
        "--initial",
        r#"{"beta_dot": 2.0}"#,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("constraints: max |Φ| = 0.000e0"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next(), Some("t,x,y,beta,gamma,x_dot,y_dot,beta_dot,gamma_dot,mu_1,mu_2,T,V,E"));
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert!((last[1] + 0.3 * 2.0).abs() < 1e-9, "x(1 s) = {}", last[1]);
    assert!((last[5] + 0.3 * 2.0).abs() < 1e-12, "x_dot = {}", last[5]);

    let ur5 = dir.join("ur5.json");
    let urdf = format!("{}/tests/data/ur5_robot.urdf", env!("CARGO_MANIFEST_DIR"));
    let o = eomgen(&["import", "urdf", &urdf, "-o", ur5.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = eomgen(&["simulate", ur5.to_str().unwrap(), "-o", dir.join("ur5.csv").to_str().unwrap(), "--t-end", "0.5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = dir.join("e.json");
    let o = eomgen(&[
        "derive",
        ur5.to_str().unwrap(),
        "-o",
        e.to_str().unwrap(),
        "--equilibrium",
        r#"{"shoulder_lift_joint": -1.5}"#,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&e).unwrap()).unwrap();
    let r = doc["equilibrium"]["residual"].as_f64().unwrap();
    assert!(r < 1e-8, "residual {r}");
    assert!(doc["equilibrium"]["free_directions"].as_u64().unwrap() >= 1);
}

/// `eomgen import urdf` then `eomgen derive --emit rust` on the UR5 (the README robot
/// tutorial's first two steps, issue 17); `--angles-as-written` keeps 1.57079632679; a
/// malformed file fails with exit 1 and the XML line and column.
#[test]
fn import_urdf_then_derive_rust() {
    let dir = temp_dir("urdf");
    let urdf = format!("{}/tests/data/ur5_robot.urdf", env!("CARGO_MANIFEST_DIR"));
    let json = dir.join("ur5.json");
    let o = eomgen(&["import", "urdf", &urdf, "-o", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("note: ignored (they carry no dynamics)"), "{}", stderr(&o));
    let model = std::fs::read_to_string(&json).unwrap();
    assert!(model.contains("\"pi/2\"") && !model.contains("1.57079632679"));
    let rs = dir.join("ur5.rs");
    let o = eomgen(&["derive", json.to_str().unwrap(), "--emit", "rust", "-o", rs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&rs).unwrap().contains("pub fn rhs("));

    let o = eomgen(&["import", "urdf", &urdf, "-o", json.to_str().unwrap(), "--angles-as-written"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&json).unwrap().contains("1.57079632679"));

    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n").unwrap();
    let o = eomgen(&["import", "urdf", bad.to_str().unwrap(), "-o", dir.join("bad.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is not well-formed XML: Unexpected closing tag: robot != link at line 3 column 8"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("bad.json").exists());
}

#[test]
fn param_overrides_equal_the_edited_model_file() {
    let d = temp_dir("params");
    let edited = std::fs::read_to_string(example("spring_mass_damper"))
        .unwrap()
        .replace("\"k\": 800.0", "\"k\": 250")
        .replace("\"c\": 4.0", "\"c\": 2.5");
    let edited_path = d.join("smd_edited.json");
    std::fs::write(&edited_path, edited).unwrap();
    let (a, b, c) = (d.join("a.json"), d.join("b.json"), d.join("c.json"));
    derive_json("spring_mass_damper", &a, &["--param", "k=250", "--param", "c=k/100", "--frf", "1:10:5"]);
    let o = eomgen(&["derive", edited_path.to_str().unwrap(), "-o", b.to_str().unwrap(), "--frf", "1:10:5"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&a).unwrap(), std::fs::read_to_string(&b).unwrap());
    let file = d.join("p.json");
    std::fs::write(&file, r#"{"k": 250, "c": 9}"#).unwrap();
    let csv = |model: &str, out: &Path, extra: &[&str]| {
        let mut args =
            vec!["simulate", model, "-o", out.to_str().unwrap(), "--t-end", "0.5", "--initial", r#"{"x": 0.1}"#];
        args.extend_from_slice(extra);
        let o = eomgen(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(out).unwrap()
    };
    let sa = csv(&example("spring_mass_damper"), &c, &["--params", file.to_str().unwrap(), "--param", "c=2.5"]);
    let sb = csv(edited_path.to_str().unwrap(), &d.join("d.csv"), &[]);
    assert_eq!(sa, sb);
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&a).unwrap()).unwrap();
    assert_eq!(j["parameters"], serde_json::json!({"m": 2.0, "k": 250.0, "c": 2.5}));
}

#[test]
fn bad_param_flags_exit_1_with_the_parameters_listed() {
    let d = temp_dir("bad-params");
    let out = d.join("out.json");
    let run = |extra: &[&str]| {
        let ex = example("spring_mass_damper");
        let mut args = vec!["derive", &ex, "-o", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        eomgen(&args)
    };
    let o = run(&["--param", "x=1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: --param: `x` is not a parameter of model `spring_mass_damper` (it is a coordinate)\n  hint: the parameters are `m`, `k`, `c`\n"
    );
    let o = run(&["--param", "k=1:2:3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("a range START:STOP:N is for `eomgen sweep`"), "{}", stderr(&o));
    let o = run(&["--params", "no/such.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: --params `no/such.json`: cannot read it"), "{}", stderr(&o));
    assert!(!out.exists(), "no output after a failure");
}

#[test]
fn sweep_writes_json_and_csv_and_rejects_bad_ranges() {
    let d = temp_dir("sweep");
    let (json, csv) = (d.join("s.json"), d.join("s.csv"));
    let run = |extra: &[&str]| {
        let ex = example("ziegler_pendulum");
        let mut args = vec!["sweep", &ex, "-o", json.to_str().unwrap()];
        args.extend_from_slice(extra);
        eomgen(&args)
    };
    let o = run(&["--param", "P=0:30:31", "--param", "m=1", "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("flutter: P = 20.0000000000\n"), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["parameter"], "P");
    assert_eq!(j["values"].as_array().unwrap().len(), 31);
    assert_eq!(j["poles"][0].as_array().unwrap().len(), 4);
    assert_eq!(j["branches"].as_array().unwrap().len(), 4);
    assert_eq!(j["boundaries"][0]["kind"], "flutter");
    assert_eq!(j["boundaries"][0]["unstable"], "above");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("P,stable,re_1,im_1,re_2,im_2,re_3,im_3,re_4,im_4\n0e0,1,"), "{text}");
    assert_eq!(text.lines().count(), 32);
    let first = std::fs::read(&json).unwrap();
    assert!(run(&["--param", "P=0:30:31", "--param", "m=1"]).status.success());
    assert_eq!(std::fs::read(&json).unwrap(), first, "deterministic");
    std::fs::remove_file(&json).unwrap();
    for (args, code, message) in [
        (&["--param", "P=0:30"][..], 2, "error: --param `P=0:30` is not a sweep range"),
        (&["--param", "m=1"], 2, "error: no parameter to sweep"),
        (&["--param", "P=0:1:3", "--param", "k=0:1:3"], 2, "error: more than one range (P, k)"),
        (&["--param", "q=0:1:3"], 1, "error: --param: `q` is not a parameter of model `ziegler_pendulum`"),
        (&["--param", "P=0:1:3", "--param", "P=2"], 1, "error: `P` is swept and also given a value"),
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with(message), "{args:?}: {}", stderr(&o));
        assert!(!json.exists(), "no output after a failure");
    }
    let o = eomgen(&["sweep", &example("spherical_pendulum_lt"), "-o", json.to_str().unwrap(), "--param", "g=1:2:3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: a sweep needs a linear model"), "{}", stderr(&o));
}

/// `"dependent": "auto"`: the choice as a note on stderr (derive and simulate) and in
/// the JSON `constraints` section.
#[test]
fn auto_dependents_are_reported() {
    let dir = temp_dir("auto");
    let source = format!("{}/examples/constrained/slider_crank.json", env!("CARGO_MANIFEST_DIR"));
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(source).unwrap()).unwrap();
    j["constraints"]["dependent"] = serde_json::json!("auto");
    let model = dir.join("auto.json");
    std::fs::write(&model, j.to_string()).unwrap();
    let note = "note: `constraints.dependent` \"auto\" chose `psi`, `s` (a pivoted LU of the constraint Jacobian at the linearization reference)";
    let out = dir.join("out.json");
    let o = eomgen(&["derive", model.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success() && stderr(&o).contains(note), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(doc["constraints"]["dependent"], serde_json::json!(["psi", "s"]));
    assert_eq!(doc["constraints"]["dependent_chosen_at"], "the linearization reference");
    let csv = dir.join("run.csv");
    let o = eomgen(&["simulate", model.to_str().unwrap(), "--t-end", "0.05", "-o", csv.to_str().unwrap()]);
    assert!(o.status.success() && stderr(&o).contains(note), "{}", stderr(&o));
}

/// `EOMGEN_EVALUATOR`: a misspelt backend stops the command with the three names;
/// `simulate` with native code (the default) and with the interpreter writes the same
/// CSV byte for byte, and its report says which code ran.
#[test]
fn eomgen_evaluator_chooses_the_code_and_a_bad_value_is_refused() {
    let run = |backend: &str, args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_eomgen")).env("EOMGEN_EVALUATOR", backend).args(args).output().unwrap()
    };
    let dir = temp_dir("evaluator");
    let csv = |b: &str| dir.join(format!("{b}.csv")).to_str().unwrap().to_string();
    let model = example("double_pendulum");
    let o = run("jit", &["simulate", &model, "-o", &csv("jit")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(
        "error: `EOMGEN_EVALUATOR` is `jit`, not a backend\nhint: set it to `auto` (the default), `native` or `interpreter`, or unset it"
    ));
    let initial = r#"{"phi1": 0.5}"#;
    for b in ["auto", "interpreter"] {
        let o = run(b, &["simulate", &model, "-o", &csv(b), "--t-end", "2", "--initial", initial]);
        assert!(o.status.success(), "{b}: {}", stderr(&o));
        let said = if b == "auto" { "; native code, translated in" } else { "; interpreted)" };
        assert!(cfg!(not(feature = "jit")) || stderr(&o).contains(said), "{b}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read(csv("auto")).unwrap(), std::fs::read(csv("interpreter")).unwrap());
}
