//! Benchmarks of issue 16: the frequency response of an n-mass chain (n = 20) at 1,000
//! frequencies, peaks refined, and the simulation of the planar 10-link pendulum for
//! 10 s (compiling the evaluator included). The `_dense` FRF benchmarks time the
//! reference route, `frf::compute_dense`. The derivations (Symbolica) are set up
//! outside the timed part. `cargo bench --bench vibration`; BENCHMARKS.md has the table.

use divan::Bencher;
use eomgen::{frf, simulate};

fn main() {
    divan::main();
}

/// n masses on a line, springs and dampers between neighbours and from mass 1 to the
/// ground, a force F on mass 1; `all` outputs every coordinate, else the last mass.
fn chain(n: usize, all: bool) -> eomgen::Derivation {
    let mut params = serde_json::Map::new();
    for i in 1..=n {
        params.insert(format!("m{i}"), serde_json::json!(1.0 + 0.1 * i as f64));
        params.insert(format!("k{i}"), serde_json::json!(1000.0));
        params.insert(format!("c{i}"), serde_json::json!(0.5));
    }
    let q: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let bodies: Vec<_> =
        (1..=n).map(|i| serde_json::json!({"name": format!("mass{i}"), "mass": format!("m{i}"), "position": [format!("x{i}"), "0", "0"]})).collect();
    let rel = |i: usize, s: &str| if i == 1 { format!("x1{s}") } else { format!("(x{i}{s} - x{}{s})", i - 1) };
    let potential: Vec<String> = (1..=n).map(|i| format!("1/2*k{i}*{}^2", rel(i, ""))).collect();
    let dissipation: Vec<String> = (1..=n).map(|i| format!("1/2*c{i}*{}^2", rel(i, "_dot"))).collect();
    let point: serde_json::Map<String, serde_json::Value> =
        q.iter().map(|x| (x.clone(), serde_json::json!("0"))).collect();
    let mut model = serde_json::json!({
        "name": format!("chain_{n}"), "coordinates": q, "parameters": params, "inputs": ["F"],
        "bodies": bodies, "potential": potential, "dissipation": dissipation,
        "forces": [{"force": ["F", "0", "0"], "body": "mass1"}],
        "linearize": {"point": point},
    });
    if !all {
        model["outputs"] = serde_json::json!({ format!("x{n}"): format!("x{n}") });
    }
    let m = eomgen::model::from_str(&model.to_string()).unwrap();
    eomgen::derive(m, &eomgen::Options::default()).unwrap()
}

fn frf_bench(b: Bencher, all: bool, dense: bool) {
    let d = chain(20, all);
    let plant = frf::plant(&d, &frf::Excitation::Force).unwrap();
    let f = frf::Spec::parse("0.1:20:1000", false, frf::Excitation::Force).unwrap().frequencies();
    if dense {
        b.bench(|| frf::compute_dense(&plant, &f));
    } else {
        b.bench(|| frf::compute(&plant, &f));
    }
}

#[divan::bench(sample_count = 20)]
fn frf_chain_20_one_output(b: Bencher) {
    frf_bench(b, false, false);
}

#[divan::bench(sample_count = 20)]
fn frf_chain_20_all_coordinates(b: Bencher) {
    frf_bench(b, true, false);
}

/// The reference route (the implementation before this one): nalgebra's LU of the
/// 20 × 20 dynamic stiffness at every frequency and every refinement step.
#[divan::bench(sample_count = 5)]
fn frf_chain_20_one_output_dense(b: Bencher) {
    frf_bench(b, false, true);
}

#[divan::bench(sample_count = 5)]
fn frf_chain_20_all_coordinates_dense(b: Bencher) {
    frf_bench(b, true, true);
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn simulate_pendulum_10_for_10_s(b: Bencher) {
    let m = eomgen::model::from_str(&eomgen::generators::planar_pendulum(10)).unwrap();
    let d = eomgen::derive(m, &eomgen::Options::default()).unwrap();
    let o = simulate::Options {
        t_end: 10.0,
        dt_out: 0.01,
        rtol: 1e-8,
        atol: 1e-10,
        initial: [vec![0.3; 10], vec![0.0; 10]].concat(),
        inputs: vec![],
    };
    b.bench(|| simulate::run(&d, &o, &mut |_| {}).unwrap());
}
