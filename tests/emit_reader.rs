//! The document built for one emitter (`emit::ir::doc_for`, issue 23 benchmarks):
//! the Rust module written from `Reader::Rust` equals the one written from the full
//! document, byte for byte, on expanded, rotating, time-variant, constrained and
//! nonholonomic examples; the fields the Rust emitter does not read are left empty;
//! and the memoised presentation equals `simplify::present` of each atom taken
//! afresh (M symmetric, so half of its entries come from the memo).

use std::path::Path;

use eomgen::emit::ir::{doc, doc_for, Reader};

const MODELS: [&str; 5] = [
    "models/double_pendulum",
    "models/cuboid_cardan",
    "models/ground_excitation",
    "constrained/four_bar",
    "constrained/rolling_disc",
];

fn derived(name: &str) -> eomgen::Derivation {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/{name}.json"));
    eomgen::derive(eomgen::model::load(&p).unwrap(), &eomgen::Options::default()).unwrap()
}

#[test]
fn the_rust_reader_writes_the_same_module_and_presents_only_what_it_reads() {
    for name in MODELS {
        let d = derived(name);
        let (full, rust) = (doc(&d), doc_for(&d, Reader::Rust));
        assert_eq!(eomgen::emit::rust::module(&rust, "t"), eomgen::emit::rust::module(&full, "t"), "{name}");
        assert!(rust.qdot_quadratic.is_empty() && !full.qdot_quadratic.is_empty(), "{name}: q̇_Q");
        for (b, f) in rust.bodies.iter().zip(&full.bodies) {
            assert!(b.k_matrix.is_empty() && b.velocity.is_empty() && b.acceleration.is_empty(), "{name}");
            assert!(b.rotation.is_none() && b.angular_velocity.is_none() && b.rotation_jacobian_body.is_none());
            assert_eq!((&b.position, &b.jacobian), (&f.position, &f.jacobian), "{name}: what Rust reads");
        }
        if let (Some(l), Some(fl)) = (&rust.linear, &full.linear) {
            assert!(l.a.is_none() && l.b.is_none() && l.residual.is_empty() && l.c_meas.is_empty(), "{name}");
            assert_eq!((&l.m, &l.k, &l.f), (&fl.m, &fl.k, &fl.f), "{name}: linear coefficients");
        }
    }
}

#[test]
fn memoised_presentation_equals_presentation_afresh() {
    for name in ["models/double_pendulum", "models/cuboid_cardan"] {
        let d = derived(name);
        let full = doc(&d);
        for (row, atoms) in full.mass_matrix.iter().zip(&d.eom.mass_matrix) {
            for (e, a) in row.iter().zip(atoms) {
                assert_eq!(e, &eomgen::simplify::present(a), "{name}: M");
            }
        }
        for (e, a) in full.h.iter().zip(&d.eom.h) {
            assert_eq!(e, &eomgen::simplify::present(a), "{name}: h");
        }
        for (b, bk) in full.bodies.iter().zip(&d.kinematics.bodies) {
            for (row, atoms) in b.jacobian.iter().zip(&bk.point.jacobian) {
                for (e, a) in row.iter().zip(atoms) {
                    assert_eq!(e, &eomgen::simplify::present(a), "{name}: J_rq");
                }
            }
        }
    }
}
