//! Generates the Rust module of every fixture doc, compiles them all in one small
//! cargo project (nalgebra only, one shared target dir), and checks them: clippy with
//! `-D warnings`, rustfmt fixed point, values against `Expr::eval`, energy balance
//! under RK4, and the linear model against finite differences of `rhs`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use eomgen::emit::ir::Doc;
use eomgen::emit::rust::module;
use eomgen::expr::Expr;
use nalgebra::{DMatrix, DVector};

/// The generated check project and its target dir, inside cargo's test scratch space.
fn project_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("generated-check")
}

fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("generated-check-target")
}

fn docs() -> Vec<Doc> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let mut docs: Vec<Doc> = paths
        .iter()
        .map(|p| {
            let m = eomgen::model::load(p).unwrap();
            eomgen::emit::ir::doc(&eomgen::derive(m, &eomgen::Options::default()).unwrap())
        })
        .collect();
    let by_name = |n: &str| docs.iter().find(|d| d.name == n).unwrap().clone();
    let mut tv = by_name("ground_excitation");
    tv.name = "time_variant_flag".into();
    tv.linear.as_mut().unwrap().time_variant = true;
    let mut zero = by_name("circular_particle");
    zero.name = "zero_defaults".into();
    zero.parameters.iter_mut().for_each(|(_, v)| *v = 0.0);
    let extra = [
        renamed_chain(by_name("three_mass_chain")),
        bare(by_name("spring_mass_damper")),
        tv,
        zero,
        array_edge(by_name("spring_mass_damper")),
    ];
    docs.extend(extra);
    // A spatial chain on named intermediates (issue 14): `let` lines shared by M and h.
    let chain = eomgen::model::from_str(&eomgen::generators::spatial_chain(2)).unwrap();
    let options = eomgen::Options { form: eomgen::intermediates::Form::Intermediates, ..Default::default() };
    let d = eomgen::derive(chain, &options).unwrap();
    assert!(!d.intermediates.is_empty());
    docs.push(eomgen::emit::ir::doc(&d));
    // The 7-joint arm (intermediates, 85 parameters): long filled arrays, whose lines
    // rustfmt ends at 99 columns (a 100-column line broke `rustfmt --check`).
    let arm = eomgen::model::from_str(&eomgen::generators::arm(7)).unwrap();
    docs.push(eomgen::emit::ir::doc(&eomgen::derive(arm, &options).unwrap()));
    docs
}

/// `e` with symbols mapped by `f`.
fn map_expr(e: &Expr, f: &dyn Fn(&str) -> Expr) -> Expr {
    match e {
        Expr::Num(..) | Expr::Pi => e.clone(),
        Expr::Sym(s) => f(s),
        Expr::Add(xs) => Expr::Add(xs.iter().map(|x| map_expr(x, f)).collect()),
        Expr::Mul(xs) => Expr::Mul(xs.iter().map(|x| map_expr(x, f)).collect()),
        Expr::Pow(b, x) => Expr::Pow(Box::new(map_expr(b, f)), Box::new(map_expr(x, f))),
        Expr::Fun(g, xs) => Expr::Fun(*g, xs.iter().map(|x| map_expr(x, f)).collect()),
    }
}

/// Every expression of `doc` that the emitter reads, mapped by `f`.
fn map_doc(mut doc: Doc, f: &dyn Fn(&str) -> Expr) -> Doc {
    let v = |xs: &mut Vec<Expr>| xs.iter_mut().for_each(|x| *x = map_expr(x, f));
    let m = |xs: &mut Vec<Vec<Expr>>| xs.iter_mut().flatten().for_each(|x| *x = map_expr(x, f));
    for e in [&mut doc.kinetic, &mut doc.potential, &mut doc.dissipation] {
        *e = map_expr(e, f);
    }
    m(&mut doc.mass_matrix);
    v(&mut doc.h);
    v(&mut doc.generalized_forces);
    for b in &mut doc.bodies {
        v(&mut b.position);
        m(&mut b.jacobian);
    }
    if let Some(l) = &mut doc.linear {
        for x in [&mut l.m, &mut l.c, &mut l.g, &mut l.k, &mut l.n, &mut l.f] {
            m(x);
        }
        v(&mut l.reference);
        v(&mut l.residual);
    }
    doc
}

/// three_mass_chain with names that collide after sanitising, keywords, reserved
/// argument names, a time called `tau` and a parameter that looks like a temporary.
fn renamed_chain(doc: Doc) -> Doc {
    let map: HashMap<&str, &str> = [
        ("t", "tau"),
        ("x1", "q"),
        ("x2", "type"),
        ("x3", "Out"),
        ("x1_dot", "q_dot"),
        ("x2_dot", "type_dot"),
        ("x3_dot", "Out_dot"),
        ("m1", "M"),
        ("m2", "m"),
        ("m3", "p"),
        ("k1", "t"),
        ("k2", "x0"),
        ("k3", "self"),
        ("c1", "L0"),
        ("F1", "u"),
        ("F2", "F2"),
        ("F3", "f2"),
    ]
    .into_iter()
    .collect();
    let r = |s: &String| map[s.as_str()].to_string();
    let mut doc = map_doc(doc, &|s| Expr::sym(map[s]));
    doc.name = "renamed_chain".into();
    doc.time = r(&doc.time);
    for names in [&mut doc.coordinates, &mut doc.velocities, &mut doc.inputs] {
        *names = names.iter().map(r).collect();
    }
    doc.parameters = doc.parameters.iter().map(|(n, v)| (r(n), *v)).collect();
    #[allow(clippy::approx_constant)] // on purpose: the generated code must not trip the lint
    let near_pi = 3.1416;
    doc.parameters[0].1 = near_pi;
    doc
}

/// Synthetic docs whose default parameters make M singular (compile-only).
const NO_DYNAMICS: &[&str] = &["zero_defaults"];

/// spring_mass_damper with numbers for its parameters and without bodies
/// (NP = 0, NBODIES = 0).
fn bare(doc: Doc) -> Doc {
    let values: HashMap<&str, Expr> =
        [("m", Expr::int(2)), ("k", Expr::int(8)), ("c", Expr::Num(1, 2))].into_iter().collect();
    let mut doc = map_doc(doc, &|s| values.get(s).cloned().unwrap_or_else(|| Expr::sym(s)));
    doc.name = "bare_oscillator".into();
    doc.description.clear();
    doc.parameters.clear();
    doc.bodies.clear();
    doc
}

/// spring_mass_damper with extra parameters such that `Params::to_array`'s literal is
/// 62 characters, whose items are 60: the widest that rustfmt keeps on one line (it
/// applies `array_width` to the items without the brackets; the emitter once broke it).
fn array_edge(mut doc: Doc) -> Doc {
    doc.name = "array_edge".into();
    let width = |d: &Doc| d.parameters.iter().map(|(n, _)| format!("self.{n}")).collect::<Vec<_>>().join(", ").len();
    let mut i = 0;
    // Each `pN` adds 9 characters, the last parameter `p` + padding 8 + its length.
    while width(&doc) + 9 <= 52 {
        doc.parameters.push((format!("p{i}"), 1.0));
        i += 1;
    }
    let pad = 52 - width(&doc);
    doc.parameters.push((format!("p{}", "x".repeat(pad)), 1.0));
    assert_eq!(width(&doc), 60);
    doc
}

/// Writes `text` to `path` unless it holds it already (keeps cargo's cache warm).
fn write_if_changed(path: &Path, text: &str) {
    eomgen::write::if_changed(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

const CHECKER: &str = r#"//! Numeric checks of the generated modules; driven by the scratch tests.
use eomgen_check as gen;

macro_rules! call_linear {
    ($g:ident, $t:ident, $p:ident) => {
        $g::linear($p)
    };
    ($g:ident, $t:ident, $p:ident, time) => {
        $g::linear($t, $p)
    };
}

fn print(name: &str, xs: Vec<f64>) {
    let xs: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    println!("{name} {}", xs.join(" "));
}

macro_rules! vector {
    ($n:expr, $xs:expr) => {
        SVector::<f64, { $n }>::from_column_slice($xs)
    };
}

macro_rules! model {
    ($m:ident) => {
        mod $m {
            use super::{gen::$m as g, print};
            use nalgebra::SVector;

            type Z = SVector<f64, { g::NZ }>;

            pub fn eval(a: &[f64]) {
                let (nq, nu, np) = (g::NQ, g::NU, g::NP);
                let t = a[0];
                let q = vector!(g::NQ, &a[1..1 + nq]);
                let qd = vector!(g::NQ, &a[1 + nq..1 + 2 * nq]);
                let u = vector!(g::NU, &a[1 + 2 * nq..1 + 2 * nq + nu]);
                let p = g::Params::from_array(a[1 + 2 * nq + nu..1 + 2 * nq + nu + np].try_into().unwrap());
                assert_eq!(p.to_array().as_slice(), &a[1 + 2 * nq + nu..]);
                let m = g::mass_matrix(t, &q, &p);
                print("mass_matrix", (0..nq).flat_map(|i| (0..nq).map(move |j| m[(i, j)])).collect());
                print("h", g::h(t, &q, &qd, &p).iter().copied().collect());
                print("generalized_forces", g::generalized_forces(t, &q, &qd, &u, &p).iter().copied().collect());
                let (kin, pot) = g::energy(t, &q, &qd, &p);
                print("kinetic", vec![kin]);
                print("potential", vec![pot]);
                print("dissipation", vec![g::dissipation(t, &q, &qd, &p)]);
                print("positions", g::positions(t, &q, &p).iter().flat_map(|r| r.iter().copied()).collect());
                let js = g::jacobians(t, &q, &p);
                print("jacobians", js.iter().flat_map(|j| (0..3).flat_map(move |i| (0..nq).map(move |k| j[(i, k)]))).collect());
                let mut z = Z::zeros();
                z.fixed_rows_mut::<{ g::NQ }>(0).copy_from(&q);
                z.fixed_rows_mut::<{ g::NQ }>(g::NQ).copy_from(&qd);
                print("rhs", g::rhs(t, &z, &u, &p).iter().copied().collect());
                super::linear_eval::$m(t, &p);
            }

            /// RK4 with u = 0 and the default parameters from t = 0: E(0), E(end), the
            /// dissipated work W = ∫ 2D dt by the same quadrature, max |E(t) + W(t) − E(0)|.
            pub fn energy(a: &[f64]) {
                let (dt, steps) = (a[0], a[1] as usize);
                let p = g::Params::default();
                let u = SVector::<f64, { g::NU }>::zeros();
                let nq = g::NQ;
                let split = |z: &Z| (vector!(g::NQ, &z.as_slice()[..nq]), vector!(g::NQ, &z.as_slice()[nq..]));
                let e = |t: f64, z: &Z| {
                    let (q, qd) = split(z);
                    let (k, v) = g::energy(t, &q, &qd, &p);
                    k + v
                };
                let d2 = |t: f64, z: &Z| {
                    let (q, qd) = split(z);
                    2.0 * g::dissipation(t, &q, &qd, &p)
                };
                let mut z = Z::from_column_slice(&a[2..]);
                let e0 = e(0.0, &z);
                let (mut w, mut dev) = (0.0_f64, 0.0_f64);
                for k in 0..steps {
                    let t = k as f64 * dt;
                    let k1 = g::rhs(t, &z, &u, &p);
                    let z2b = z + k1 * (dt / 2.0);
                    let k2 = g::rhs(t + dt / 2.0, &z2b, &u, &p);
                    let z3 = z + k2 * (dt / 2.0);
                    let k3 = g::rhs(t + dt / 2.0, &z3, &u, &p);
                    let z4 = z + k3 * dt;
                    let k4 = g::rhs(t + dt, &z4, &u, &p);
                    w += dt / 6.0 * (d2(t, &z) + 2.0 * d2(t + dt / 2.0, &z2b) + 2.0 * d2(t + dt / 2.0, &z3) + d2(t + dt, &z4));
                    z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
                    dev = dev.max((e(t + dt, &z) + w - e0).abs());
                }
                print("energy", vec![e0, e(steps as f64 * dt, &z), w, dev]);
            }
        }
    };
}

macro_rules! linear {
    ($m:ident $(, $time:ident)?) => {
        pub mod $m {
            use super::super::{gen::$m as g, print};

            pub fn $m(t: f64, p: &g::Params) {
                let nq = g::NQ;
                let lin = call_linear!(g, t, p $(, $time)?);
                let rows = |m: &dyn Fn(usize, usize) -> f64, r: usize, c: usize| -> Vec<f64> {
                    (0..r).flat_map(|i| (0..c).map(move |j| m(i, j))).collect()
                };
                print("linear_m", rows(&|i, j| lin.m[(i, j)], nq, nq));
                print("linear_c", rows(&|i, j| lin.c[(i, j)], nq, nq));
                print("linear_g", rows(&|i, j| lin.g[(i, j)], nq, nq));
                print("linear_k", rows(&|i, j| lin.k[(i, j)], nq, nq));
                print("linear_n", rows(&|i, j| lin.n[(i, j)], nq, nq));
                print("linear_f", rows(&|i, j| lin.f[(i, j)], nq, g::NF));
                print("reference", g::reference(t, p).iter().copied().collect());
                print("reference_inputs", g::reference_inputs(t, p).iter().copied().collect());
            }
        }
    };
}

macro_rules! finite_differences {
    ($m:ident) => {
        pub mod $m {
            use super::super::{gen::$m as g, print};
            use nalgebra::SVector;

            /// A and B of `linear` and by central differences of `rhs` about the
            /// reference (t = 0, q̇ = 0, u = 0, default parameters).
            pub fn run() {
                let p = g::Params::default();
                let lin = g::linear(&p);
                let mut z = SVector::<f64, { g::NZ }>::zeros();
                z.fixed_rows_mut::<{ g::NQ }>(0).copy_from(&g::reference(0.0, &p));
                let u = SVector::<f64, { g::NU }>::zeros();
                let delta = 1e-6;
                let mut a_fd = Vec::new();
                let mut cols = Vec::new();
                for j in 0..g::NZ {
                    let mut e = SVector::<f64, { g::NZ }>::zeros();
                    e[j] = delta;
                    cols.push((g::rhs(0.0, &(z + e), &u, &p) - g::rhs(0.0, &(z - e), &u, &p)) / (2.0 * delta));
                }
                for i in 0..g::NZ {
                    for col in &cols {
                        a_fd.push(col[i]);
                    }
                }
                let mut bcols = Vec::new();
                for j in 0..g::NU {
                    let mut e = SVector::<f64, { g::NU }>::zeros();
                    e[j] = delta;
                    bcols.push((g::rhs(0.0, &z, &(u + e), &p) - g::rhs(0.0, &z, &(u - e), &p)) / (2.0 * delta));
                }
                let b_fd: Vec<f64> = (0..g::NZ).flat_map(|i| bcols.iter().map(move |c| c[i])).collect();
                print("a", (0..g::NZ).flat_map(|i| (0..g::NZ).map(move |j| lin.a[(i, j)])).collect());
                print("a_fd", a_fd);
                print("b", (0..g::NZ).flat_map(|i| (0..g::NF).map(move |j| lin.b[(i, j)])).collect());
                print("b_fd", b_fd);
            }
        }
    };
}
"#;

/// The generated project, built once.
struct Project {
    docs: Vec<Doc>,
    binary: PathBuf,
}

fn project() -> &'static Project {
    static P: OnceLock<Project> = OnceLock::new();
    P.get_or_init(build)
}

fn build() -> Project {
    let docs = docs();
    let src = project_dir().join("src");
    std::fs::create_dir_all(&src).unwrap();
    write_if_changed(
        &project_dir().join("Cargo.toml"),
        "[package]\nname = \"eomgen_check\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
         [dependencies]\nnalgebra = \"0.33\"\n\n[workspace]\n",
    );
    // rustfmt's defaults for the generated code, not this crate's rustfmt.toml above it.
    write_if_changed(&project_dir().join("rustfmt.toml"), "# defaults\n");
    let mut lib = String::from("//! The generated modules.\n#![deny(missing_docs)]\n");
    let mut main = String::from(CHECKER);
    let mut dispatch = String::new();
    main.push_str("mod linear_eval {\n");
    for doc in &docs {
        write_if_changed(&src.join(format!("{}.rs", doc.name)), &module(doc, "test"));
        lib.push_str(&format!("/// `{0}`.\npub mod {0} {{\n    include!(\"{0}.rs\");\n}}\n", doc.name));
        match &doc.linear {
            Some(l) => {
                main.push_str(&format!("    linear!({}{});\n", doc.name, if l.time_variant { ", time" } else { "" }))
            }
            None => {
                main.push_str(&format!("    pub fn {}(_: f64, _: &super::gen::{}::Params) {{}}\n", doc.name, doc.name))
            }
        }
    }
    main.push_str("    pub use self::{");
    main.push_str(
        &docs.iter().filter(|d| d.linear.is_some()).map(|d| format!("{0}::{0}", d.name)).collect::<Vec<_>>().join(", "),
    );
    main.push_str("};\n}\nmod fd {\n");
    for doc in docs.iter().filter(|d| d.linear.as_ref().is_some_and(|l| !l.time_variant)) {
        main.push_str(&format!("    finite_differences!({});\n", doc.name));
    }
    main.push_str("}\n");
    for doc in &docs {
        main.push_str(&format!("model!({});\n", doc.name));
        let fd = if doc.linear.as_ref().is_some_and(|l| !l.time_variant) {
            format!("fd::{}::run()", doc.name)
        } else {
            "panic!(\"no linear model\")".into()
        };
        dispatch.push_str(&format!(
            "        (\"eval\", \"{0}\") => {0}::eval(&a),\n        (\"energy\", \"{0}\") => {0}::energy(&a),\n        (\"linear\", \"{0}\") => {fd},\n",
            doc.name
        ));
    }
    main.push_str(&format!(
        "fn main() {{\n    let args: Vec<String> = std::env::args().collect();\n    let a: Vec<f64> = args[3..].iter().map(|x| x.parse().unwrap()).collect();\n    match (args[1].as_str(), args[2].as_str()) {{\n{dispatch}        _ => panic!(\"bad arguments\"),\n    }}\n}}\n"
    ));
    write_if_changed(&src.join("lib.rs"), &lib);
    write_if_changed(&src.join("main.rs"), &main);
    let out = Command::new("cargo")
        .args(["build", "--offline", "--quiet"])
        .env("CARGO_TARGET_DIR", target_dir())
        .current_dir(project_dir())
        .output()
        .unwrap();
    assert!(out.status.success(), "cargo build:\n{}", String::from_utf8_lossy(&out.stderr));
    Project { docs, binary: target_dir().join("debug/eomgen_check") }
}

/// Runs the checker and parses its `name values…` lines.
fn run(cmd: &str, model: &str, args: &[f64]) -> HashMap<String, Vec<f64>> {
    let p = project();
    let out = Command::new(&p.binary).args([cmd, model]).args(args.iter().map(|x| format!("{x:?}"))).output().unwrap();
    assert!(out.status.success(), "{cmd} {model}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace();
            let name = it.next().unwrap().to_string();
            (name, it.map(|x| x.parse().unwrap()).collect())
        })
        .collect()
}

/// A deterministic pseudo-random number in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn flat(m: &[Vec<Expr>]) -> Vec<&Expr> {
    m.iter().flatten().collect()
}

fn eval(e: &Expr, env: &HashMap<&str, f64>) -> f64 {
    e.eval(&|s| env.get(s).copied()).unwrap()
}

/// Whether any expression that `rhs`/`energy` reads mentions the time.
fn rheonomic(doc: &Doc) -> bool {
    fn has(e: &Expr, t: &str) -> bool {
        match e {
            Expr::Num(..) | Expr::Pi => false,
            Expr::Sym(s) => s == t,
            Expr::Add(v) | Expr::Mul(v) | Expr::Fun(_, v) => v.iter().any(|x| has(x, t)),
            Expr::Pow(b, x) => has(b, t) || has(x, t),
        }
    }
    let t = doc.time.as_str();
    doc.mass_matrix.iter().flatten().chain(&doc.h).chain(&doc.generalized_forces).any(|e| has(e, t))
        || [&doc.kinetic, &doc.potential, &doc.dissipation].iter().any(|e| has(e, t))
}

#[test]
fn modules_pass_clippy() {
    project();
    let out = Command::new("cargo")
        .args(["clippy", "--offline", "--quiet", "--lib", "--", "-D", "warnings"])
        .env("CARGO_TARGET_DIR", target_dir())
        .current_dir(project_dir())
        .output()
        .unwrap();
    assert!(out.status.success(), "clippy:\n{}", String::from_utf8_lossy(&out.stderr));
    // plain rustc with -D warnings on the library (the generated code) alone
    let out = Command::new("cargo")
        .args(["rustc", "--offline", "--quiet", "--lib", "--", "-D", "warnings"])
        .env("CARGO_TARGET_DIR", target_dir())
        .current_dir(project_dir())
        .output()
        .unwrap();
    assert!(out.status.success(), "rustc:\n{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn modules_are_rustfmt_fixed_points() {
    let p = project();
    for doc in &p.docs {
        let file = project_dir().join("src").join(format!("{}.rs", doc.name));
        let out = Command::new("rustfmt").args(["--edition", "2021", "--check"]).arg(&file).output().unwrap();
        assert!(out.status.success(), "rustfmt --check {}:\n{}", doc.name, String::from_utf8_lossy(&out.stdout));
    }
}

#[test]
fn output_is_deterministic() {
    for doc in docs() {
        assert_eq!(module(&doc, "v"), module(&doc, "v"));
    }
}

#[test]
fn values_match_eval() {
    let p = project();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut worst = (0.0_f64, String::new());
    for doc in &p.docs {
        let nq = doc.coordinates.len();
        for _ in 0..4 {
            let t = 1.0 + rng.next();
            let q: Vec<f64> = (0..nq).map(|_| rng.next()).collect();
            let qd: Vec<f64> = (0..nq).map(|_| rng.next()).collect();
            let u: Vec<f64> = doc.inputs.iter().map(|_| rng.next()).collect();
            let par: Vec<f64> = doc
                .parameters
                .iter()
                .map(|(_, v)| if *v == 0.0 { 1.0 } else { *v } * (1.0 + 0.2 * rng.next()))
                .collect();
            let mut env: HashMap<&str, f64> = HashMap::new();
            env.insert(&doc.time, t);
            for (names, vals) in [(&doc.coordinates, &q), (&doc.velocities, &qd), (&doc.inputs, &u)] {
                env.extend(names.iter().map(|s| s.as_str()).zip(vals.iter().copied()));
            }
            env.extend(doc.parameters.iter().map(|(n, _)| n.as_str()).zip(par.iter().copied()));
            for (n, def) in &doc.intermediates {
                let v = eval(def, &env);
                env.insert(n, v);
            }
            let args: Vec<f64> = [vec![t], q.clone(), qd.clone(), u.clone(), par.clone()].concat();
            let got = run("eval", &doc.name, &args);
            let ev = |es: &[&Expr]| es.iter().map(|e| eval(e, &env)).collect::<Vec<f64>>();
            let mut want: Vec<(&str, Vec<f64>)> = vec![
                ("mass_matrix", ev(&flat(&doc.mass_matrix))),
                ("h", ev(&doc.h.iter().collect::<Vec<_>>())),
                ("generalized_forces", ev(&doc.generalized_forces.iter().collect::<Vec<_>>())),
                ("kinetic", ev(&[&doc.kinetic])),
                ("potential", ev(&[&doc.potential])),
                ("dissipation", ev(&[&doc.dissipation])),
                ("positions", ev(&doc.bodies.iter().flat_map(|b| &b.position).collect::<Vec<_>>())),
                ("jacobians", ev(&doc.bodies.iter().flat_map(|b| b.jacobian.iter().flatten()).collect::<Vec<_>>())),
            ];
            let m = DMatrix::from_row_slice(nq, nq, &want[0].1);
            let rhs = DVector::from_vec(want[2].1.iter().zip(&want[1].1).map(|(a, b)| a - b).collect());
            let qdd = m.lu().solve(&rhs).unwrap();
            want.push(("rhs", [qd.clone(), qdd.iter().copied().collect()].concat()));
            if let Some(l) = &doc.linear {
                for (name, mat) in [("linear_m", &l.m), ("linear_c", &l.c), ("linear_g", &l.g), ("linear_k", &l.k)] {
                    want.push((name, ev(&flat(mat))));
                }
                want.push(("linear_n", ev(&flat(&l.n))));
                want.push(("linear_f", ev(&flat(&l.f))));
                want.push(("reference", ev(&l.reference.iter().collect::<Vec<_>>())));
                want.push(("reference_inputs", ev(&l.reference_inputs.iter().collect::<Vec<_>>())));
            }
            for (name, w) in want {
                let g = &got[name];
                assert_eq!(g.len(), w.len(), "{} {name}", doc.name);
                // Per entry, |a − b| ≤ tol · max(1, |a|, |b|) (as `common::close`), never
                // relative to the vector's largest entry.
                let tol = if name == "rhs" { 1e-10 } else { 1e-12 };
                for (a, b) in g.iter().zip(&w) {
                    let err = (a - b).abs() / 1f64.max(a.abs()).max(b.abs());
                    assert!(err <= tol, "{} {name}: {g:?} vs {w:?}", doc.name);
                    if err > worst.0 {
                        worst = (err, format!("{} {name}", doc.name));
                    }
                }
            }
        }
    }
    eprintln!("values: worst per-entry difference {:.2e} ({})", worst.0, worst.1);
}

#[test]
fn energy_balance() {
    let p = project();
    for doc in &p.docs {
        if NO_DYNAMICS.contains(&doc.name.as_str()) {
            continue;
        }
        // The arm, released from the state below, flails chaotically with light links:
        // RK4 at the step chosen here does not resolve it to 1e-9 over 10 s (2.8e-4).
        // spatial_chain_2 checks the intermediates form's energy balance.
        if doc.name == "arm_7" {
            eprintln!("energy {:>26}: skipped (fast chaotic motion; see spatial_chain_2)", doc.name);
            continue;
        }
        if rheonomic(doc) {
            eprintln!("energy {:>26}: skipped (rheonomic)", doc.name);
            continue;
        }
        // Q at u = 0 must vanish for T + V + W to be conserved.
        let env: HashMap<&str, f64> = doc
            .parameters
            .iter()
            .map(|(n, v)| (n.as_str(), *v))
            .chain(doc.coordinates.iter().chain(&doc.velocities).chain(&doc.inputs).map(|n| (n.as_str(), 0.0)))
            .chain([(doc.time.as_str(), 0.0)])
            .collect();
        let mut env2 = env.clone();
        for (i, n) in doc.coordinates.iter().chain(&doc.velocities).enumerate() {
            env2.insert(n, 0.37 + 0.11 * i as f64);
        }
        if doc.generalized_forces.iter().any(|e| eval(e, &env2) != 0.0) {
            eprintln!("energy {:>26}: skipped (non-conservative Q)", doc.name);
            continue;
        }
        let nq = doc.coordinates.len();
        let z0: Vec<f64> = (0..nq).map(|i| 0.5 - 0.2 * i as f64).chain((0..nq).map(|i| 0.3 + 0.1 * i as f64)).collect();
        // RK4's energy error per unit time is O((|λ| dt)^4): |λ| dt ≤ 0.005 with the
        // fastest pole λ of the linear model makes it ~1e-12 of E, well inside 1e-9.
        let fastest =
            doc.numeric.as_ref().map_or(1.0, |n| n.poles.iter().map(|&(re, im)| re.hypot(im)).fold(1.0, f64::max));
        let dt = (0.005 / fastest).min(1e-3);
        let steps = (10.0 / dt).round();
        let dt = 10.0 / steps;
        let r = &run("energy", &doc.name, &[[dt, steps].as_slice(), &z0].concat())["energy"];
        let (e0, e1, w, dev) = (r[0], r[1], r[2], r[3]);
        let scale = e0.abs().max(w.abs());
        eprintln!(
            "energy {:>26}: dt = {dt:.1e}, E0 = {e0:.6}, ΔE = {:+.3e}, W = ∫2D dt = {w:.6e}, |ΔE + W|/E0 = {:.2e}, max over t {:.2e}",
            doc.name,
            e1 - e0,
            (e1 - e0 + w).abs() / scale,
            dev / scale
        );
        assert!(dev <= 1e-9 * scale, "{}: energy balance off by {dev:e}", doc.name);
    }
}

#[test]
fn linear_matches_finite_differences() {
    let p = project();
    for doc in &p.docs {
        let Some(l) = &doc.linear else { continue };
        if l.time_variant || NO_DYNAMICS.contains(&doc.name.as_str()) {
            continue;
        }
        let r = run("linear", &doc.name, &[]);
        let env: HashMap<&str, f64> =
            doc.parameters.iter().map(|(n, v)| (n.as_str(), *v)).chain([(doc.time.as_str(), 0.0)]).collect();
        let constant_reference = l.reference.iter().all(|e| {
            let mut e2 = env.clone();
            e2.insert(&doc.time, 1.0);
            eval(e, &env) == eval(e, &e2)
        });
        let residual: f64 = l.residual.iter().map(|e| eval(e, &env).abs()).fold(0.0, f64::max);
        // The largest per-entry error |a − b| / max(1, |a|, |b|), not relative to max|A|.
        let diff = |a: &[f64], b: &[f64]| {
            a.iter().zip(b).map(|(x, y)| (x - y).abs() / 1f64.max(x.abs()).max(y.abs())).fold(0.0, f64::max)
        };
        let da = diff(&r["a"], &r["a_fd"]);
        let db = if doc.inputs.is_empty() { 0.0 } else { diff(&r["b"], &r["b_fd"]) };
        eprintln!(
            "linear {:>26}: max per-entry |A − A_fd| = {da:.2e}, B: {db:.2e} (reference constant: {constant_reference}, residual {residual:.2e})",
            doc.name
        );
        // The Jacobian of rhs is A only about an equilibrium (zero residual) or for a
        // constant M; rotating_roll's reference is a motion that does not solve the EOM.
        if constant_reference && residual == 0.0
            || doc.mass_matrix.iter().flatten().all(|e| matches!(e, Expr::Num(..) | Expr::Sym(_)))
        {
            assert!(da <= 1e-8 && db <= 1e-8, "{}: A {da:e}, B {db:e}", doc.name);
        }
    }
}

#[test]
fn generated_code_of_two_small_models_matches_its_snapshots() {
    for name in ["spring_mass_damper", "double_pendulum"] {
        let doc = project().docs.iter().find(|d| d.name == name).unwrap();
        insta::assert_snapshot!(format!("rust_{name}"), module(doc, "test"));
    }
}
