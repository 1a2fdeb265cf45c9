//! The Carvallo–Whipple bicycle (examples/constrained/bicycle.json, issue 24): a steered,
//! leaning front wheel and a rear wheel rolling on the ground, 8 coordinates, one
//! holonomic contact row and four no-slip rows, stated with `rolling`, the fork's inertia
//! with `inertia_frame`. Checked against three independent references:
//! - the published linear benchmark (Meijaard, Papadopoulos, Ruina, Schwab 2007, Proc. R.
//!   Soc. A 463, eqs. A21–A24): the roll–steer block of eomgen's linear model about
//!   steady straight running equals M, v C1 and g K0 + v² K2 to the published 14 digits,
//!   and the weave and capsize speeds from `sweep` equal the published 4.292382536 m/s
//!   and 6.024262015 m/s;
//! - SymPy's KanesMethod on the same mechanism (its own kinematics and rolling
//!   conditions; tests/data/sympy_bicycle.json, written by
//!   benches/constraints/sympy_bicycle.py): the reduced accelerations at random
//!   consistent states and random parameters;
//! - central differences of the reduced equations on the constraint manifold for the
//!   whole linear state matrix A (the positions x, y, ψ, θ_R, θ_F included), and a
//!   simulation: self-stable at 5 m/s, the weave growing at 3 m/s, the constraints held.

mod common;

use std::path::PathBuf;

use eomgen::evaluator::Evaluator;
use eomgen::Derivation;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use symbolica::atom::Atom;

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn bicycle() -> eomgen::model::Model {
    eomgen::model::load(&path("examples/constrained/bicycle.json")).unwrap_or_else(|e| panic!("{e}"))
}

fn derive(m: eomgen::model::Model) -> Derivation {
    eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The published benchmark matrices (Meijaard et al. 2007, A21–A24), q = [φ, δ].
const M0: [[f64; 2]; 2] = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]];
const C1: [[f64; 2]; 2] = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]];
const K0: [[f64; 2]; 2] = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]];
const K2: [[f64; 2]; 2] = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]];

fn flat(ms: &[&Vec<Vec<Atom>>]) -> Vec<Atom> {
    ms.iter().flat_map(|m| m.iter().flatten().cloned()).collect()
}

#[test]
fn the_roll_steer_block_is_the_published_benchmark() {
    let d = derive(bicycle());
    assert!(!d.intermediates.is_empty(), "derived on named intermediates");
    let l = d.linearized.as_ref().expect("linearized");
    let cl = l.constrained.as_ref().expect("constrained");
    assert_eq!(cl.velocities, ["phi_dot", "thR_dot", "delta_dot"]);
    assert_eq!(cl.positions, ["x", "y", "psi", "phi", "thR", "delta", "thF"]);
    let (fi, fs) = (3, 7);
    let ev = Evaluator::new(&d, &flat(&[&l.m, &l.c, &l.g, &l.k, &l.n])).unwrap();
    let g = 9.81;
    for v in [0.5, 2.0, 5.0, 8.0] {
        let mut slots = ev.layout.defaults(&d.model);
        slots[ev.layout.slot("v").unwrap()] = v;
        let out = ev.values(&slots);
        let at = |block: usize, i: usize, j: usize, cols: usize| {
            let start = [0, fi * fi, 2 * fi * fi, 3 * fi * fi, 3 * fi * fi + fi * fs][block];
            out[start + i * cols + j]
        };
        let (rows, vcols, pcols) = ([0, 2], [0, 2], [3, 5]);
        for a in 0..2 {
            for b in 0..2 {
                let (i, jv, jp) = (rows[a], vcols[b], pcols[b]);
                let m = at(0, i, jv, fi);
                let cg = at(1, i, jv, fi) + at(2, i, jv, fi);
                let kn = at(3, i, jp, fs) + at(4, i, jp, fs);
                let close = |x: f64, y: f64| (x - y).abs() <= 1e-11 * (1.0 + y.abs());
                assert!(close(m, M0[a][b]), "v = {v}: M[{a}][{b}] = {m:e}, published {:e}", M0[a][b]);
                assert!(
                    close(cg, v * C1[a][b]),
                    "v = {v}: (C+G)[{a}][{b}] = {cg:e}, published v C1 {:e}",
                    v * C1[a][b]
                );
                let k = g * K0[a][b] + v * v * K2[a][b];
                assert!(close(kn, k), "v = {v}: (K+N)[{a}][{b}] = {kn:e}, published g K0 + v² K2 {k:e}");
            }
            // The lean and steer rows do not see x, y, ψ, the wheel angles or the rear
            // wheel's rate.
            for j in [0, 1, 2, 4, 6] {
                assert!((at(3, rows[a], j, fs) + at(4, rows[a], j, fs)).abs() < 1e-12, "v = {v}: K+N column {j}");
            }
            assert!(at(0, rows[a], 1, fi).abs() < 1e-12, "v = {v}: M couples the rear wheel");
        }
    }
}

/// `sweep` over the speed finds the benchmark's weave (a Hopf point: flutter) and
/// capsize (a real pole through 0: divergence) speeds.
#[test]
fn sweep_finds_the_published_weave_and_capsize_speeds() {
    let d = derive(bicycle());
    let range = eomgen::sweep::Range::parse("v=0.5:10:40").unwrap();
    let s = eomgen::sweep::run(&d, &range, &[]).unwrap_or_else(|e| panic!("{e}"));
    let found = |kind: eomgen::sweep::boundary::Kind| -> Vec<f64> {
        s.boundaries.iter().filter(|b| b.kind == kind).map(|b| b.value).collect()
    };
    let flutter = found(eomgen::sweep::boundary::Kind::Flutter);
    let divergence = found(eomgen::sweep::boundary::Kind::Divergence);
    assert_eq!(flutter.len(), 1, "{:?}", s.boundaries);
    assert_eq!(divergence.len(), 1, "{:?}", s.boundaries);
    assert!((flutter[0] - 4.292382536).abs() < 1e-8, "weave speed {}", flutter[0]);
    assert!((divergence[0] - 6.024262015).abs() < 1e-8, "capsize speed {}", divergence[0]);
    let stable = eomgen::sweep::plot::stable_ranges(&s);
    assert_eq!(stable.len(), 1, "{stable:?}");
}

/// The largest difference of the reduced accelerations q̈_i = M_r⁻¹(Q_r − h_r) from
/// SymPy's at the fixture's states, the number of states, and the largest |Φ|, |Ψ| of
/// the model's constraints there.
fn worst_difference(m: eomgen::model::Model) -> (f64, usize, f64) {
    let d = derive(m);
    let r = d.constraints.as_ref().expect("constrained");
    assert_eq!(r.independent_velocities, ["phi_dot", "thR_dot", "delta_dot"]);
    let n = r.independent_velocities.len();
    let mut exprs = flat(&[&r.mass_matrix]);
    exprs.extend(r.h.iter().cloned());
    exprs.extend(r.q.iter().cloned());
    exprs.extend(r.holonomic.iter().cloned());
    exprs.extend(r.nonholonomic.iter().cloned());
    let ev = Evaluator::new(&d, &exprs).unwrap();
    let text = std::fs::read_to_string(path("tests/data/sympy_bicycle.json")).unwrap();
    let fx: Value = serde_json::from_str(&text).unwrap();
    let names: Vec<&str> = fx["accelerations"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(names, ["phi_ddot", "thR_ddot", "delta_ddot"]);
    let states = fx["states"].as_array().unwrap();
    assert!(states.len() >= 10, "{} states", states.len());
    let (mut worst, mut residual) = (0f64, 0f64);
    for st in states {
        let mut slots = ev.layout.defaults(&d.model);
        for (k, v) in st["values"].as_object().unwrap() {
            slots[ev.layout.slot(k).unwrap_or_else(|| panic!("no slot {k}"))] = v.as_f64().unwrap();
        }
        let out = ev.values(&slots);
        residual = out[n * n + 2 * n..].iter().fold(residual, |r, x| r.max(x.abs()));
        let m = DMatrix::from_row_slice(n, n, &out[..n * n]);
        let rhs = DVector::from_fn(n, |i, _| out[n * n + n + i] - out[n * n + i]);
        let ours = m.lu().solve(&rhs).expect("M_r regular");
        let theirs: Vec<f64> = st["accelerations"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        for (a, b) in ours.iter().zip(&theirs) {
            worst = worst.max((a - b).abs() / 1f64.max(a.abs()).max(b.abs()));
        }
    }
    (worst, states.len(), residual)
}

#[test]
fn reduced_equations_agree_with_sympy_kanes_method() {
    let (worst, n, residual) = worst_difference(bicycle());
    println!("max difference {worst:e} over {n} states");
    assert!(n >= 10, "{n} states");
    // The fixture's states are on eomgen's constraints too (Φ and Ψ to rounding).
    assert!(residual < 1e-12, "|Φ|, |Ψ| up to {residual:e}");
    assert!(worst <= 1e-10, "max difference {worst:e}");
}

/// The comparison has teeth: the fork's inertia read in F's axes instead of H's or the
/// steer torque's reaction left out of the frame give accelerations far from SymPy's;
/// the front wheel rolling about its radial axis, constraints that SymPy's states
/// violate.
#[test]
fn a_wrong_inertia_frame_wheel_axis_or_reaction_is_caught() {
    let text = std::fs::read_to_string(path("examples/constrained/bicycle.json")).unwrap();
    for (from, to) in [
        (r#", "inertia_frame": "H""#, ""),
        (r#"{"body": "front_wheel", "axis": "y""#, r#"{"body": "front_wheel", "axis": "x""#),
        (
            r#"{"body": "frame", "moment": ["-T_delta*sin(lam)", "0", "-T_delta*cos(lam)"], "components": "body"}"#,
            r#"{"body": "frame", "moment": ["0", "0", "0"]}"#,
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let mut m = eomgen::model::from_str(&text.replace(from, to)).unwrap_or_else(|e| panic!("{e}"));
        m.linearize = None; // a wheel on its side violates the reference; not the point here
        let (worst, _, residual) = worst_difference(m);
        assert!(worst > 1e-6 || residual > 1e-6, "{to}: max difference only {worst:e}, residual {residual:e}");
    }
}

/// The numeric A of steady running at 5 m/s (state [q_s; q̇_i]) equals central
/// differences of the compiled reduced equations (`simulate`'s right-hand side), each
/// perturbed state moved back onto Φ = 0 by Newton (θ solved), 1e-6.
#[test]
fn the_state_matrix_equals_central_differences_on_the_manifold() {
    use eomgen::simulate::{consistent_initial, Simulator};
    let d = derive(bicycle());
    let (a, _) = d.numeric.as_ref().and_then(|n| n.state_space.clone()).expect("a state space");
    let cl = d.linearized.as_ref().unwrap().constrained.as_ref().unwrap();
    let names = &d.model.coordinates;
    let f = names.len();
    let pos: Vec<usize> = cl.positions.iter().map(|p| names.iter().position(|q| q == p).unwrap()).collect();
    let r = d.constraints.as_ref().unwrap();
    let ind = r.independent_index.clone();
    let (ns, fi) = (pos.len(), ind.len());
    assert_eq!(a.shape(), (ns + fi, ns + fi));
    let sim = Simulator::new(&d, &[]).unwrap();
    let (v, rr) = (5.0, 0.3);
    // The reference at t = 0: every coordinate 0, rolling forward at v.
    let mut qdi0 = vec![0.0; fi];
    qdi0[ind.iter().position(|&i| names[i] == "thR").unwrap()] = -v / rr;
    let rate = |dq: &[f64], dqdi: &[f64]| -> DVector<f64> {
        let mut z = vec![0.0; 2 * f];
        let mut given = vec![false; 2 * f];
        for (k, &i) in pos.iter().enumerate() {
            z[i] = dq[k];
            given[i] = true;
        }
        for (k, &i) in ind.iter().enumerate() {
            z[f + i] = qdi0[k] + dqdi[k];
            given[f + i] = true;
        }
        let (z, _) = consistent_initial(&d, &z, &given).unwrap_or_else(|e| panic!("{e}"));
        let mut w: Vec<f64> = z[..f].to_vec();
        w.extend(ind.iter().map(|&i| z[f + i]));
        w.extend([0.0, 0.0]);
        let mut dz = vec![0.0; w.len()];
        sim.derivative(0.0, &w, &mut dz);
        DVector::from_iterator(ns + fi, pos.iter().map(|&i| dz[i]).chain((0..fi).map(|k| dz[f + k])))
    };
    let h = 1e-5;
    let mut worst = 0f64;
    for j in 0..ns + fi {
        let step = |s: f64| {
            let mut dq = vec![0.0; ns];
            let mut dqdi = vec![0.0; fi];
            if j < ns {
                dq[j] = s;
            } else {
                dqdi[j - ns] = s;
            }
            rate(&dq, &dqdi)
        };
        let col = (step(h) - step(-h)) / (2.0 * h);
        for i in 0..ns + fi {
            let err = (col[i] - a[(i, j)]).abs() / (1.0 + a[(i, j)].abs());
            worst = worst.max(err);
            assert!(err < 1e-6, "A[{i}][{j}] = {:e}, central differences {:e}", a[(i, j)], col[i]);
        }
    }
    println!("A vs central differences: max relative difference {worst:e}");
}

/// `simulate` of the reduced equations: a small roll disturbance dies out at 5 m/s
/// (inside the self-stable range) and grows at 3 m/s (the weave is unstable below
/// 4.29 m/s); along both runs the constraints hold and the bicycle rolls forward at v.
#[test]
fn simulate_is_self_stable_at_5_m_per_s_and_weaves_at_3() {
    for (v, stable) in [(5.0, true), (3.0, false)] {
        let mut m = bicycle();
        m = m
            .with_overrides(&[eomgen::model::parameters::Override {
                origin: "test".into(),
                name: "v".into(),
                value: eomgen::model::parameters::Value::Number(v),
            }])
            .unwrap();
        let d = derive(m);
        let f = d.model.coordinates.len();
        let idx = |n: &str| d.model.coordinates.iter().position(|q| q == n).unwrap();
        let mut initial = vec![0.0; 2 * f];
        let mut given = vec![false; 2 * f];
        initial[f + idx("thR")] = -v / 0.3;
        initial[f + idx("phi")] = if stable { 0.5 } else { 0.05 };
        for i in [idx("phi"), idx("thR"), idx("delta")] {
            given[f + i] = true;
        }
        let (initial, _) = eomgen::simulate::consistent_initial(&d, &initial, &given).unwrap();
        let o = eomgen::simulate::Options {
            t_end: if stable { 10.0 } else { 4.0 },
            dt_out: 0.05,
            rtol: 1e-9,
            atol: 1e-11,
            initial,
            inputs: vec![],
        };
        let tr = eomgen::simulate::run(&d, &o, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        let c = tr.constraints.expect("a constraint report");
        assert!(c.holonomic < 1e-10 && c.nonholonomic < 1e-9, "v = {v}: {c:?}");
        let roll = |k: usize| tr.states[k][idx("phi")].abs().max(tr.states[k][idx("delta")].abs());
        let late = (tr.t.len() - 10..tr.t.len()).map(roll).fold(0.0, f64::max);
        let first = (0..10).map(roll).fold(0.0, f64::max);
        if stable {
            assert!(late < 0.1 * first, "v = {v}: roll/steer {first:e} → {late:e}");
        } else {
            assert!(late > 2.0 * first, "v = {v}: roll/steer {first:e} → {late:e}");
        }
        // Forward at v: x advanced by about v t (the steering wobble turns it little
        // while stable).
        let x = tr.states.last().unwrap()[idx("x")];
        if stable {
            assert!((x - 10.0 * v).abs() < 0.05 * 10.0 * v, "v = {v}: x = {x}");
        }
    }
}

/// `--frf` of a nonholonomic model (the first-order route, H = C_z (iΩI − A)⁻¹ B): from
/// the roll and steer torques to the roll and steer angles it equals the benchmark's
/// transfer matrix (g K0 + v² K2 − Ω² M + iΩ v C1)⁻¹ from the published matrices, at
/// v = 5 m/s over 0.05–20 Hz (1e-10 per entry, relative to the largest in its row).
#[test]
fn the_frequency_response_equals_the_benchmark_transfer_matrix() {
    use nalgebra::Complex;
    let d = derive(bicycle());
    let plant = eomgen::frf::plant(&d, &eomgen::frf::Excitation::Force).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(plant.inputs, ["T_phi", "T_delta"]);
    let rows: Vec<usize> =
        ["phi", "delta"].iter().map(|n| plant.outputs.iter().position(|o| o == n).expect("an output")).collect();
    let (v, g) = (5.0, 9.81);
    for k in 0..40 {
        let hz = 0.05 * (400f64).powf(k as f64 / 39.0);
        let omega = 2.0 * std::f64::consts::PI * hz;
        let ours = plant.response(omega).expect("regular");
        let z = nalgebra::Matrix2::from_fn(|i, j| {
            Complex::new(g * K0[i][j] + v * v * K2[i][j] - omega * omega * M0[i][j], omega * v * C1[i][j])
        });
        let h = z.try_inverse().expect("regular");
        for (a, &r) in rows.iter().enumerate() {
            let scale = (0..2).map(|b| h[(a, b)].norm()).fold(0.0, f64::max);
            for b in 0..2 {
                let err = (ours[(r, b)] - h[(a, b)]).norm() / scale;
                assert!(err < 1e-10, "{hz} Hz: H[{a}][{b}] = {}, benchmark {}", ours[(r, b)], h[(a, b)]);
            }
        }
    }
}

/// The contact points are points of the model (issue 24): the front one lies on the
/// ground, on the rim (|P − C| = r_F) and in the wheel's plane ((P − C)·e_y = 0) at
/// consistent states; and a force there acts on the wheel's material point at the
/// contact, which does not move (no slip, contact kept): it does no virtual work on any
/// admissible motion, so its reduced generalized forces vanish, while the same force at
/// the front hub drives the bicycle. The force at the moving contact point itself
/// (∂P/∂q) would decelerate a rolling wheel.
#[test]
fn a_force_at_a_contact_point_does_no_work_on_the_rolling_bicycle() {
    let with_force = |at: &str| {
        let mut j: Value =
            serde_json::from_str(&std::fs::read_to_string(path("examples/constrained/bicycle.json")).unwrap()).unwrap();
        j["inputs"].as_array_mut().unwrap().extend(["Fx", "Fy", "Fz"].map(Value::from));
        j["forces"] = serde_json::json!([{"force": ["Fx", "Fy", "Fz"], "point": at}]);
        j["frames_of_interest"] = serde_json::json!({
            "ground": {"frame": "W", "point": "front_ground"}, "hub": {"frame": "W", "point": "front_hub"}
        });
        j.as_object_mut().unwrap().remove("linearize");
        derive(eomgen::model::from_str(&j.to_string()).unwrap_or_else(|e| panic!("{e}")))
    };
    let (contact, hub) = (with_force("front_ground"), with_force("front_hub"));
    let mut rng_state = 0x2545F4914F6CDD1Du64;
    let mut uniform = |lo: f64, hi: f64| {
        rng_state ^= rng_state << 13;
        rng_state ^= rng_state >> 7;
        rng_state ^= rng_state << 17;
        lo + (hi - lo) * (rng_state >> 11) as f64 / (1u64 << 53) as f64
    };
    let d = &contact;
    let f = d.model.coordinates.len();
    let idx = |n: &str| d.model.coordinates.iter().position(|q| q == n).unwrap();
    let r = d.constraints.as_ref().unwrap();
    let mut outputs: Vec<Atom> = Vec::new();
    for foi in &d.kinematics.frames_of_interest {
        outputs.extend(foi.position.iter().cloned());
        outputs.extend((0..3).map(|i| foi.rotation[i][1].clone()));
    }
    outputs.extend(r.q.iter().cloned());
    let at_contact = Evaluator::new(d, &outputs).unwrap();
    let at_hub = Evaluator::new(&hub, &hub.constraints.as_ref().unwrap().q).unwrap();
    let layout = &at_contact.layout;
    let mut largest_hub = 0f64;
    for _ in 0..4 {
        let mut z = vec![0.0; 2 * f];
        let mut given = vec![false; 2 * f];
        for (n, lo, hi) in
            [("x", -2.0, 2.0), ("y", -2.0, 2.0), ("psi", -3.0, 3.0), ("phi", -0.4, 0.4), ("delta", -0.6, 0.6)]
        {
            z[idx(n)] = uniform(lo, hi);
            given[idx(n)] = true;
        }
        for n in ["thR", "thF"] {
            z[idx(n)] = uniform(-3.0, 3.0);
            given[idx(n)] = true;
        }
        for &i in &r.independent_index {
            z[f + i] = uniform(-2.0, 2.0);
            given[f + i] = true;
        }
        let (z, _) = eomgen::simulate::consistent_initial(d, &z, &given).unwrap_or_else(|e| panic!("{e}"));
        let mut slots = layout.defaults(&d.model);
        for i in 0..f {
            slots[layout.q(i)] = z[i];
            slots[layout.qd(i)] = z[f + i];
        }
        for k in 0..d.model.inputs.len() {
            slots[layout.u(k)] = uniform(-50.0, 50.0);
        }
        let v = at_contact.values(&slots);
        let (p, e, c) = (
            DVector::from_column_slice(&v[0..3]),
            DVector::from_column_slice(&v[3..6]),
            DVector::from_column_slice(&v[6..9]),
        );
        let arm = &p - &c;
        assert!(p[2].abs() < 1e-12, "the contact point is {p}, off the ground");
        assert!((arm.norm() - 0.35).abs() < 1e-12 && arm.dot(&e).abs() < 1e-12, "P − C = {arm}, axis {e}");
        // The inputs' own terms: the torques T_phi, T_delta, with F set to zero.
        let mut no_force = slots.clone();
        for n in ["Fx", "Fy", "Fz"] {
            no_force[layout.slot(n).unwrap()] = 0.0;
        }
        let v0 = at_contact.values(&no_force);
        for k in 12..v.len() {
            assert!(
                (v[k] - v0[k]).abs() < 1e-9,
                "Q_r[{}] changes by {:e} with a force at the contact",
                k - 12,
                v[k] - v0[k]
            );
        }
        let (h, h0) = (at_hub.values(&slots), at_hub.values(&no_force));
        largest_hub = h.iter().zip(&h0).map(|(a, b)| (a - b).abs()).fold(largest_hub, f64::max);
    }
    assert!(largest_hub > 1.0, "the same force at the hub drives the bicycle: {largest_hub}");
    // Through `simulate`: a time-varying force at the front contact leaves the motion as
    // it is without it (rolling at 5 m/s with a roll disturbance).
    let idx = |n: &str| d.model.coordinates.iter().position(|q| q == n).unwrap();
    let mut z = vec![0.0; 2 * f];
    let mut given = vec![false; 2 * f];
    z[f + idx("thR")] = -5.0 / 0.3;
    z[f + idx("phi")] = 0.3;
    for n in ["thR", "phi", "delta"] {
        given[f + idx(n)] = true;
    }
    let (initial, _) = eomgen::simulate::consistent_initial(d, &z, &given).unwrap();
    let run = |inputs: Option<&str>| {
        let inputs = eomgen::simulate::parse_inputs(&d.model, inputs).unwrap();
        let o = eomgen::simulate::Options {
            t_end: 2.0,
            dt_out: 0.1,
            rtol: 1e-10,
            atol: 1e-12,
            initial: initial.clone(),
            inputs,
        };
        eomgen::simulate::run(d, &o, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
    };
    let (free, forced) = (run(None), run(Some(r#"{"Fx": "30", "Fy": "20*sin(3*t)", "Fz": "-40"}"#)));
    assert!(forced.states.last().unwrap()[idx("x")] > 9.0, "it rolls forward");
    for (a, b) in free.states.iter().flatten().zip(forced.states.iter().flatten()) {
        assert!((a - b).abs() < 1e-8 * (1.0 + a.abs()), "simulate: {a} without, {b} with the force at the contact");
    }
}
