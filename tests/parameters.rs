//! Parameter values (issue 25): overrides and defaults written as expressions. Every
//! override path against the model file edited by hand: the JSON document (numeric
//! section included), the frequency response, the equilibrium and the simulation.

use eomgen::model::parameters::{self, Override, Value};
use eomgen::{frf, Derivation, Model, Options};

fn text(name: &str) -> String {
    let p = format!("{}/examples/models/{name}.json", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(p).unwrap()
}

fn model(json: &str) -> Model {
    eomgen::model::from_str(json).unwrap()
}

fn derive(m: Model) -> Derivation {
    eomgen::derive(m, &Options::default()).unwrap()
}

fn set(name: &str, value: &str) -> Override {
    parameters::parse_assignment(&format!("{name}={value}")).unwrap()
}

fn response(d: &Derivation) -> frf::Frf {
    frf::compute(&frf::plant(d, &frf::Excitation::Force).unwrap(), &[0.5, 1.0, 2.0, 3.183, 5.0, 10.0])
}

fn assert_close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1.0), "{what}: {a} vs {b}");
}

/// The override and the edited file give the same document and frequency response.
fn same_as_edited(overridden: &Derivation, edited: &Derivation) {
    let a = eomgen::emit::json::document(overridden);
    let b = eomgen::emit::json::document(edited);
    assert_eq!(a["parameters"], b["parameters"]);
    let (na, nb) = (a["numeric"].to_string(), b["numeric"].to_string());
    let va: Vec<f64> = numbers(&a["numeric"]);
    let vb: Vec<f64> = numbers(&b["numeric"]);
    assert_eq!(va.len(), vb.len(), "{na}\n{nb}");
    for (x, y) in va.iter().zip(&vb) {
        assert_close(*x, *y, "numeric section");
    }
    let (ra, rb) = (response(overridden), response(edited));
    for (x, y) in ra.magnitude.iter().flatten().flatten().zip(rb.magnitude.iter().flatten().flatten()) {
        assert_close(*x, *y, "|H|");
    }
    for (x, y) in ra.phase_deg.iter().flatten().flatten().zip(rb.phase_deg.iter().flatten().flatten()) {
        assert_close(*x, *y, "phase");
    }
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Number(x) => vec![x.as_f64().unwrap()],
        serde_json::Value::Array(a) => a.iter().flat_map(numbers).collect(),
        serde_json::Value::Object(o) => o.values().flat_map(numbers).collect(),
        _ => vec![],
    }
}

#[test]
fn a_number_override_equals_the_edited_file() {
    let smd = text("spring_mass_damper");
    let o = model(&smd).with_overrides(&[set("k", "250"), set("c", "3.5")]).unwrap();
    assert_eq!(o.parameters, vec![("m".into(), 2.0), ("k".into(), 250.0), ("c".into(), 3.5)]);
    let edited = smd.replace("\"k\": 800.0", "\"k\": 250").replace("\"c\": 4.0", "\"c\": 3.5");
    let (d, e) = (derive(o), derive(model(&edited)));
    same_as_edited(&d, &e);
    // The numbers really changed: ω₀ = √(k/m).
    let f0 = d.numeric.as_ref().unwrap().pairs[0].frequency_hz;
    let d0 = d.numeric.as_ref().unwrap().pairs[0].damping_ratio;
    assert_close(
        f0 * 2.0 * std::f64::consts::PI,
        (250.0f64 / 2.0 - (3.5f64 / 4.0).powi(2)).sqrt().hypot(3.5 / 4.0),
        "ω₀",
    );
    assert_close(d0, 3.5 / (2.0 * (250.0f64 * 2.0).sqrt()), "D");
}

#[test]
fn an_expression_override_of_other_parameters_and_pi() {
    let zp = text("ziegler_pendulum");
    // P = 3/2 k / l, with the overridden k: later flags win, order of names is free.
    let o = model(&zp).with_overrides(&[set("P", "3/2*k/l"), set("k", "8"), set("l", "sqrt(pi)/2")]).unwrap();
    let l = std::f64::consts::PI.sqrt() / 2.0;
    let edited = zp
        .replace("\"k\": 10.0", "\"k\": 8")
        .replace("\"P\": 5.0", &format!("\"P\": {:?}", 1.5 * 8.0 / l))
        .replace("\"l\": 1.0", &format!("\"l\": {l:?}"));
    same_as_edited(&derive(o), &derive(model(&edited)));
}

#[test]
fn a_parameter_file_and_then_flags() {
    let dir = std::env::temp_dir().join(format!("eomgen-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("p.json");
    std::fs::write(&file, r#"{"k": 250, "c": "k/100", "m": 3}"#).unwrap();
    let mut o = parameters::read_file(&file).unwrap();
    o.push(set("m", "4"));
    let m = model(&text("spring_mass_damper")).with_overrides(&o).unwrap();
    assert_eq!(m.parameters, vec![("m".into(), 4.0), ("k".into(), 250.0), ("c".into(), 2.5)]);
    let edited = text("spring_mass_damper")
        .replace("\"k\": 800.0", "\"k\": 250")
        .replace("\"c\": 4.0", "\"c\": 2.5")
        .replace("\"m\": 2.0", "\"m\": 4");
    same_as_edited(&derive(m), &derive(model(&edited)));
}

const EXPRESSION_DEFAULTS: &str = r#"{
    "name": "tilted_double_pendulum",
    "coordinates": ["phi1", "phi2"],
    "parameters": {"m1": 1.0, "m2": "m1/2", "l1": 0.75, "l2": "2*l1", "lam": "pi/10", "g": 9.81, "c": 0.2},
    "bodies": [
        {"name": "a", "mass": "m1", "position": ["l1*sin(phi1)", "0", "-l1*cos(phi1)"]},
        {"name": "b", "mass": "m2", "position": ["l1*sin(phi1) + l2*sin(phi2)", "0", "-l1*cos(phi1) - l2*cos(phi2)"]}
    ],
    "gravity": ["g*sin(lam)", "0", "-g*cos(lam)"],
    "dissipation": "1/2*c*(phi1_dot^2 + phi2_dot^2)",
    "linearize": {"point": {"phi1": "lam", "phi2": "lam"}}
}"#;

#[test]
fn defaults_as_expressions_stay_symbolic_and_take_their_values() {
    let m = model(EXPRESSION_DEFAULTS);
    let lam = std::f64::consts::PI / 10.0;
    assert_eq!(m.parameters[1], ("m2".into(), 0.5));
    assert_eq!(m.parameters[3], ("l2".into(), 1.5));
    assert_close(m.parameters[4].1, lam, "pi/10");
    assert_eq!(m.parameter_defaults[4], Value::Expr(eomgen::parser::parse("pi/10").unwrap()));
    let d = derive(m);
    // Symbolic in l2 (not 2*l1 substituted): M₂₂ = l2² m2.
    assert_eq!(eomgen::cas::to_expr(&d.eom.mass_matrix[1][1]).to_string(), "l2^2*m2");
    // The tilted gravity makes the reference phi = lam an equilibrium.
    let n = d.numeric.as_ref().unwrap();
    let edited = EXPRESSION_DEFAULTS
        .replace("\"m2\": \"m1/2\"", "\"m2\": 0.5")
        .replace("\"l2\": \"2*l1\"", "\"l2\": 1.5")
        .replace("\"lam\": \"pi/10\"", &format!("\"lam\": {lam:?}"));
    let e = derive(model(&edited));
    same_as_edited(&d, &e);
    assert!(n.stable);
    // A default that is an expression follows an override of what it uses.
    let o = model(EXPRESSION_DEFAULTS).with_overrides(&[set("l1", "2"), set("m1", "3")]).unwrap();
    assert_eq!((o.parameters[1].1, o.parameters[3].1), (1.5, 4.0));
    // ... unless it is overridden itself.
    let o = model(EXPRESSION_DEFAULTS).with_overrides(&[set("l1", "2"), set("l2", "1")]).unwrap();
    assert_eq!(o.parameters[3].1, 1.0);
}

#[test]
fn equilibrium_and_simulation_use_the_overrides() {
    let dp = text("double_pendulum");
    let edited = dp.replace("\"l2\": 1.0", "\"l2\": 0.6").replace("\"g\": 9.81", "\"g\": 3.7");
    let o = derive(model(&dp).with_overrides(&[set("l2", "0.6"), set("g", "3.7")]).unwrap());
    let e = derive(model(&edited));
    let (qo, qe) =
        (eomgen::equilibrium::find(&o, &[3.0, 3.0]).unwrap(), eomgen::equilibrium::find(&e, &[3.0, 3.0]).unwrap());
    assert_eq!(qo.point, qe.point);
    let opts = eomgen::simulate::Options {
        t_end: 1.0,
        dt_out: 0.1,
        rtol: 1e-10,
        atol: 1e-12,
        initial: vec![0.5, -0.3, 0.0, 0.0],
        inputs: vec![],
    };
    let (to, te) = (
        eomgen::simulate::run(&o, &opts, &mut |_| {}).unwrap(),
        eomgen::simulate::run(&e, &opts, &mut |_| {}).unwrap(),
    );
    assert_eq!(to.csv(), te.csv());
    let default = derive(model(&dp));
    let td = eomgen::simulate::run(&default, &opts, &mut |_| {}).unwrap();
    assert_ne!(td.csv(), to.csv(), "the override must change the motion");
}

#[test]
fn bad_overrides_name_the_parameter_and_list_the_parameters() {
    let m = || model(&text("spring_mass_damper"));
    let err = |o: &[Override]| m().with_overrides(o).unwrap_err().to_string();
    assert_eq!(
        err(&[set("kk", "1")]),
        "--param: `kk` is not a parameter of model `spring_mass_damper`\n  hint: did you mean `k`? the parameters are `m`, `k`, `c`"
    );
    assert_eq!(
        err(&[set("x", "1")]),
        "--param: `x` is not a parameter of model `spring_mass_damper` (it is a coordinate)\n  hint: the parameters are `m`, `k`, `c`"
    );
    assert_eq!(
        err(&[set("F", "1")]),
        "--param: `F` is not a parameter of model `spring_mass_damper` (it is an input)\n  hint: the parameters are `m`, `k`, `c`"
    );
    assert_eq!(
        err(&[set("k", "2*x")]),
        "--param `k`: `x` is not a parameter\n  hint: a value may use numbers, `pi` and the parameters `m`, `k`, `c`"
    );
    assert_eq!(
        err(&[set("k", "c"), set("c", "2*k")]),
        "the parameter values refer to each other in a cycle: k -> c -> k\n  hint: give one of them a number"
    );
    assert_eq!(
        err(&[set("k", "1/(m - 2)")]),
        "parameter `k` has no finite value (`inf`)\n  hint: check the value given for it (or the values it uses) for a division by zero or the like"
    );
    assert_eq!(
        parameters::parse_assignment("k").unwrap_err().to_string(),
        "--param `k` is not NAME=VALUE\n  hint: write e.g. `--param k=250` or `--param l2=2*l1`"
    );
    assert_eq!(
        parameters::parse_assignment("k=2*").unwrap_err().to_string(),
        "--param `k`: cannot parse `2*`: the expression ends where an operand was expected (column 3)\n  hint: a value is a number or an expression of numbers, `pi` and parameters, e.g. `2*l1`"
    );
    let dir = std::env::temp_dir().join(format!("eomgen-params-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("p.json");
    std::fs::write(&file, r#"{"k": [1]}"#).unwrap();
    let e = parameters::read_file(&file).unwrap_err().to_string();
    assert!(e.ends_with(": `k`: expected a number or an expression string, found an array\n  hint: the file is a JSON object name → number or expression string, e.g. {\"k\": 250, \"l2\": \"2*l1\"}"), "{e}");
    std::fs::write(&file, r#"{"kk": 1}"#).unwrap();
    let o = parameters::read_file(&file).unwrap();
    let e = m().with_overrides(&o).unwrap_err().to_string();
    assert!(e.starts_with("--params ") && e.contains("`kk` is not a parameter of model"), "{e}");
}

#[test]
fn bad_defaults_are_model_problems_with_their_path() {
    let e = eomgen::model::from_str(
        r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": "2*k", "k": "1/0", "c": true, "d": "x"},
            "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "`<input>` is not a valid eomgen/1 model (4 problems):\n\
         - `parameters.m`: `k` is not an earlier parameter\n   hint: a default may use numbers, `pi` and the parameters declared before it (none here)\n\
         - `parameters.k`: `1/0` has no finite value\n   hint: write the default so that it has a finite value\n\
         - `parameters.c`: expected a number or an expression string, found a boolean\n   hint: write a number, e.g. 9.81, or an expression of `pi` and earlier parameters, e.g. \"pi/10\"\n\
         - `parameters.d`: `x` is not an earlier parameter\n   hint: a default may use numbers, `pi` and the parameters declared before it (none here)"
    );
}
