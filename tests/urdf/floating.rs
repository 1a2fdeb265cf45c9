//! The made-up quadruped of tests/data/quadruped.urdf (written for this repository,
//! CC0) imported with `--floating-base` and a wrench on `fl_foot`, against Pinocchio's
//! free-flyer model at 20 random states (tests/data/quadruped_pinocchio.json, written
//! by `benches/pinocchio_urdf.py tests/data/quadruped.urdf --floating fl_foot,hr_foot`).
//!
//! eomgen's coordinates are the trunk's position p (inertial components), its z-y-x
//! angles (ψ yaw, θ pitch, φ roll: R = Rz(ψ) Ry(θ) Rx(φ)) and the 12 joints; Pinocchio's
//! velocity is v = T(q) q̇ with the trunk's block
//!
//!   v_lin = Rᵀ ṗ,   ω = E(θ, φ) (ψ̇, θ̇, φ̇),
//!   E = [[−sin θ, 0, 1], [cos θ sin φ, cos φ, 0], [cos θ cos φ, −sin φ, 0]]
//!
//! (body components) and the identity for the joints. So M q̈ + h = Q in eomgen's
//! coordinates is Tᵀ (M_pin (T q̈ + Ṫ q̇) + nle) = Tᵀ τ: M = Tᵀ M_pin T and
//! h = Tᵀ (nle + M_pin Ṫ q̇), with Ṫ q̇ = (−ω × v_lin, Ė (ψ̇, θ̇, φ̇), 0). Both maps are
//! written here, independently of the bench script's.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::*;

const TOL: f64 = 1e-10;

struct Derived {
    m: Model,
    d: eomgen::Derivation,
}

fn quadruped() -> Derived {
    let options = urdf::Options { floating_base: true, wrenches: vec!["fl_foot".into()], ..Default::default() };
    let i = urdf::import_file_with(&data("quadruped.urdf"), &options).unwrap_or_else(|e| panic!("{e}"));
    let m = model::from_str(&i.json).unwrap_or_else(|e| panic!("{e}\n{}", i.json));
    let d = eomgen::derive(m.clone(), &eomgen::Options { form: Form::Intermediates, ..Default::default() }).unwrap();
    Derived { m, d }
}

/// R = Rz(ψ) Ry(θ) Rx(φ), E, and Ė (ψ̇, θ̇, φ̇) at zero angle accelerations.
fn zyx(a: [f64; 3], r: [f64; 3]) -> (Matrix3<f64>, Matrix3<f64>, Vector3<f64>) {
    let ([yaw, pitch, roll], [dy, dp, dr]) = (a, r);
    let (cz, sz, cy, sy, cx, sx) = (yaw.cos(), yaw.sin(), pitch.cos(), pitch.sin(), roll.cos(), roll.sin());
    let rz = Matrix3::new(cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0);
    let ry = Matrix3::new(cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx);
    let e = Matrix3::new(-sy, 0.0, 1.0, cy * sx, cx, 0.0, cy * cx, -sx, 0.0);
    // d/dt of E (ψ̇, θ̇, φ̇) with ψ̈ = θ̈ = φ̈ = 0.
    let e_dot_rates = Vector3::new(
        -dy * dp * cy,
        -dp * dr * sx + dy * (-dp * sy * sx + dr * cy * cx),
        -dp * dr * cx + dy * (-dp * sy * cx - dr * cy * sx),
    );
    (rz * ry * rx, e, e_dot_rates)
}

/// T (f × f) and Ṫ q̇ at a state of eomgen's coordinates.
fn velocity_map(q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let f = q.len();
    let (r, e, e_dot) = zyx([q[3], q[4], q[5]], [qd[3], qd[4], qd[5]]);
    let mut t = DMatrix::identity(f, f);
    t.view_mut((0, 0), (3, 3)).copy_from(&r.transpose());
    t.view_mut((3, 3), (3, 3)).copy_from(&e);
    let v_lin = r.transpose() * Vector3::new(qd[0], qd[1], qd[2]);
    let w = e * Vector3::new(qd[3], qd[4], qd[5]);
    let mut td = DVector::zeros(f);
    td.rows_mut(0, 3).copy_from(&(-w.cross(&v_lin)));
    td.rows_mut(3, 3).copy_from(&e_dot);
    (t, td)
}

fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(floats).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> f64 {
    assert_eq!(a.shape(), b.shape(), "{what}");
    let mut worst = 0f64;
    for (x, y) in a.iter().zip(b.iter()) {
        let d = (x - y).abs() / y.abs().max(1.0);
        worst = worst.max(d);
        assert!(d <= TOL, "{what}: {x} vs Pinocchio's {y}\nours {a:.6}\nPinocchio {b:.6}");
    }
    worst
}

/// The environment of one stored state, every intermediate evaluated in order.
fn env_at(dv: &Derived, s: &serde_json::Value, inputs: &[(String, f64)]) -> Env {
    let mut env = Env::defaults(&dv.m);
    for (i, q) in dv.m.coordinates.iter().enumerate() {
        env.set(q, s["q"][i].as_f64().unwrap());
        env.set(&Model::velocity(q), s["v"][i].as_f64().unwrap());
    }
    for (u, x) in inputs {
        env.set(u, *x);
    }
    for (name, a) in &dv.d.intermediates {
        let v = env.num(a);
        env.set(name, v);
    }
    env
}

fn eval_matrix(env: &Env, m: &[Vec<symbolica::atom::Atom>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m[0].len(), |i, j| env.num(&m[i][j]))
}

fn eval_vector(env: &Env, v: &[symbolica::atom::Atom]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|a| env.num(a)))
}

fn reference() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(data("quadruped_pinocchio.json")).unwrap()).unwrap()
}

#[test]
fn quadruped_m_h_frames_and_wrench_match_pinocchio() {
    let dv = quadruped();
    let reference = reference();
    let joints: Vec<String> =
        reference["joints"].as_array().unwrap().iter().map(|j| urdf::identifier(j.as_str().unwrap())).collect();
    assert_eq!(dv.m.coordinates[6..], joints[..], "the joints in Pinocchio's order");
    let states = reference["states"].as_array().unwrap();
    assert_eq!(states.len(), 20);
    let k = &dv.d.kinematics;
    let (mut worst_eom, mut worst_frames) = (0f64, 0f64);
    for s in states {
        let env = env_at(&dv, s, &[]);
        let (q, qd) = (floats(&s["q"]), floats(&s["v"]));
        let (t, td) = velocity_map(&q, &qd);
        let v = t.clone() * DVector::from_vec(qd.clone());
        worst_eom =
            worst_eom.max(close(&DMatrix::from_column_slice(v.len(), 1, v.as_slice()), &column(&s["pin_v"]), "T q̇"));
        let (m_pin, nle) = (matrix(&s["M"]), column(&s["nle"]));
        let m_ours = eval_matrix(&env, &dv.d.eom.mass_matrix);
        worst_eom = worst_eom.max(close(&m_ours, &(t.transpose() * &m_pin * &t), "M = Tᵀ M_pin T"));
        let h_ours = DMatrix::from_column_slice(q.len(), 1, eval_vector(&env, &dv.d.eom.h).as_slice());
        let h_ref = t.transpose() * (nle + &m_pin * DMatrix::from_column_slice(q.len(), 1, td.as_slice()));
        worst_eom = worst_eom.max(close(&h_ours, &h_ref, "h = Tᵀ (nle + M_pin Ṫ q̇)"));
        for fk in &k.frames_of_interest {
            let Some(r) = s["frames"].get(&fk.name) else { continue };
            let what = |x: &str| format!("{} {x}", fk.name);
            let p = column(&r["position"]);
            worst_frames = worst_frames.max(close(
                &eval_matrix(&env, &fk.position.clone().map(|a| vec![a])),
                &p,
                &what("position"),
            ));
            let a_ik: Vec<Vec<symbolica::atom::Atom>> = fk.rotation.iter().map(|row| row.to_vec()).collect();
            let rot = eval_matrix(&env, &a_ik);
            worst_frames = worst_frames.max(close(&rot, &matrix(&r["rotation"]), &what("A_IK")));
            // WORLD: the spatial velocity at the world origin; the frame's point moves with
            // v_P = v_O + ω × r_P.
            let jw = matrix(&r["jacobian_world"]);
            let mut j_point = jw.clone();
            let pv = Vector3::new(p[0], p[1], p[2]);
            for c in 0..jw.ncols() {
                let (lin, ang) = (
                    Vector3::new(jw[(0, c)], jw[(1, c)], jw[(2, c)]),
                    Vector3::new(jw[(3, c)], jw[(4, c)], jw[(5, c)]),
                );
                j_point.view_mut((0, c), (3, 1)).copy_from(&(lin + ang.cross(&pv)));
            }
            let j_ours = eval_matrix(&env, &fk.jacobian);
            worst_frames = worst_frames.max(close(&j_ours, &(&j_point * &t), &what("jacobian vs WORLD")));
            let jl = matrix(&r["jacobian_local"]);
            let jb_ours = eval_matrix(&env, &fk.jacobian_body);
            worst_frames = worst_frames.max(close(&jb_ours, &(&jl * &t), &what("jacobian_body vs LOCAL")));
            // Classical accelerations at Pinocchio's a = 0; eomgen's q̈ = 0 is a = Ṫ q̇.
            let td_col = DMatrix::from_column_slice(td.len(), 1, td.as_slice());
            let b_ref = column(&r["acceleration_world_aligned"]) + &j_point * &td_col;
            let b = DMatrix::from_column_slice(6, 1, eval_vector(&env, &fk.bias).as_slice());
            worst_frames = worst_frames.max(close(&b, &b_ref, &what("bias vs LOCAL_WORLD_ALIGNED")));
            let bb_ref = column(&r["acceleration_local"]) + &jl * &td_col;
            let bb = DMatrix::from_column_slice(6, 1, eval_vector(&env, &fk.bias_body).as_slice());
            worst_frames = worst_frames.max(close(&bb, &bb_ref, &what("bias_body vs LOCAL")));
        }
        // The wrench: Δq̈ from M Δq̈ = Q(w) − Q(0) = Jᵀ w; Pinocchio's Δa = T Δq̈.
        let w = floats(&s["wrench"]["w"]);
        let names = ["fx", "fy", "fz", "mx", "my", "mz"].map(|c| format!("{c}_fl_foot"));
        let inputs: Vec<(String, f64)> = names.iter().cloned().zip(w).collect();
        let with = env_at(&dv, s, &inputs);
        let dq = eval_vector(&with, &dv.d.eom.q) - eval_vector(&env, &dv.d.eom.q);
        let dqdd = m_ours.clone().lu().solve(&dq).unwrap();
        let da = t * dqdd;
        worst_eom = worst_eom.max(close(
            &DMatrix::from_column_slice(da.len(), 1, da.as_slice()),
            &column(&s["wrench"]["delta_a"]),
            "wrench: T Δq̈ vs aba(fext) − aba",
        ));
    }
    eprintln!(
        "quadruped vs Pinocchio: M, h, wrench {worst_eom:.1e}; frames {worst_frames:.1e} (relative to max(1, |x|))"
    );
}

fn column(v: &serde_json::Value) -> DMatrix<f64> {
    let x = floats(v);
    DMatrix::from_column_slice(x.len(), 1, &x)
}
