//! Constrained mechanisms (issue 15, notes 2.2.8): the reduced equations against hand
//! derivations, against Tᵀ M T formed here from a finite-difference constraint
//! Jacobian, against an explicit-position model of the same mechanism, the constraint
//! forces against the full equations, and every constraint error with its JSON path.

mod common;

use std::path::PathBuf;

use common::Rng;
use eomgen::eval::Env;
use eomgen::model::{self, Model};
use eomgen::{cas, constraints::Reduced, Derivation};
use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

fn constrained(name: &str) -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
    model::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn derive(m: Model) -> Derivation {
    eomgen::derive(m, &eomgen::Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn reduced(d: &Derivation) -> &Reduced {
    d.constraints.as_ref().expect("a constrained derivation")
}

fn num_m(env: &Env, m: &[Vec<Atom>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m.first().map_or(0, Vec::len), |i, j| env.num(&m[i][j]))
}

fn num_v(env: &Env, v: &[Atom]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| env.num(x)))
}

/// q̈_i = M_r⁻¹ (Q_r − h_r) at `env`.
fn reduced_accelerations(env: &Env, r: &Reduced) -> DVector<f64> {
    let m = num_m(env, &r.mass_matrix);
    m.lu().solve(&(num_v(env, &r.q) - num_v(env, &r.h))).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn assert_matrix_close(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}");
    for (x, y) in a.iter().zip(b.iter()) {
        assert!(close(*x, *y, 1e-7), "{what}:\n{a}\nvs\n{b}");
    }
}

#[test]
fn rolling_wheel_reduced_equations_are_those_of_the_notes() {
    // Hand derivation (notes 2.104–2.113): with x_dot = -R beta_dot cos(gamma),
    // y_dot = -R beta_dot sin(gamma), T = 1/2 (m R^2 + m R^2/2) beta_dot^2 + 1/2 m R^2/4
    // gamma_dot^2, and T^T M (T_dot q_dot_i) = 0, so beta_ddot = 2 M_beta/(3 m R^2),
    // gamma_ddot = 4 M_gamma/(m R^2).
    let d = derive(constrained("rolling_wheel"));
    let r = reduced(&d);
    assert_eq!(r.independent_velocities, ["beta_dot", "gamma_dot"]);
    let mut rng = Rng::new(7);
    for _ in 0..5 {
        let mut env = Env::defaults(&d.model);
        for n in ["x", "y", "beta", "gamma", "beta_dot", "gamma_dot", "M_beta", "M_gamma", "m", "R"] {
            env.set(n, rng.uniform(0.2, 2.0));
        }
        let (m, rr, g) = (env.get("m").unwrap(), env.get("R").unwrap(), env.get("gamma").unwrap());
        let qdd = reduced_accelerations(&env, r);
        assert!(close(qdd[0], 2.0 * env.get("M_beta").unwrap() / (3.0 * m * rr * rr), 1e-12));
        assert!(close(qdd[1], 4.0 * env.get("M_gamma").unwrap() / (m * rr * rr), 1e-12));
        let t = num_m(&env, &r.t);
        let expect = DMatrix::from_row_slice(4, 2, &[-rr * g.cos(), 0.0, -rr * g.sin(), 0.0, 1.0, 0.0, 0.0, 1.0]);
        assert_matrix_close(&t, &expect, "T");
        assert!(num_v(&env, &r.tau).norm() == 0.0 && num_v(&env, &r.h).norm() < 1e-12);
    }
    let mr: Vec<String> = r.mass_matrix.iter().flatten().map(|a| cas::to_expr(a).to_string()).collect();
    assert_eq!(mr, ["3*R^2*m/2", "0", "0", "R^2*m/4"]);
}

#[test]
fn disc_on_incline_acceleration_and_friction_force() {
    let d = derive(constrained("disc_on_incline"));
    let r = reduced(&d);
    let env = Env::defaults(&d.model);
    let (g, a, rr, m) = (9.81_f64, 0.3_f64, 0.2, 1.5);
    let phi_ddot = reduced_accelerations(&env, r)[0];
    assert!(close(phi_ddot, 2.0 * g * a.sin() / (3.0 * rr), 1e-12), "{phi_ddot}");
    let mut env = env;
    env.set("phi_ddot", phi_ddot);
    assert!(close(env.num(&r.forces[0]), -m * g * a.sin() / 3.0, 1e-12));
}

/// A state on Φ = 0: the independent coordinates drawn, the dependent ones by Newton
/// with a finite-difference Jacobian, from `guess`.
fn consistent_state(d: &Derivation, rng: &mut Rng, fixed: &[(&str, f64)], guess: &[(&str, f64)]) -> Env {
    let r = reduced(d);
    let mut env = Env::defaults(&d.model);
    for (n, v) in fixed.iter().chain(guess) {
        env.set(n, *v);
    }
    for v in &d.kinematics.symbols.qd {
        env.set(v, rng.uniform(-2.0, 2.0));
    }
    let dep: Vec<String> = r.dependent.clone();
    for _ in 0..50 {
        let phi = num_v(&env, &r.holonomic);
        if phi.norm() < 1e-14 {
            break;
        }
        let jac = fd_jacobian(&env, &r.holonomic, &dep);
        let step = jac.lu().solve(&phi).unwrap();
        for (k, n) in dep.iter().enumerate() {
            env.set(n, env.get(n).unwrap() - step[k]);
        }
    }
    assert!(num_v(&env, &r.holonomic).norm() < 1e-12);
    env
}

/// ∂f/∂x by central differences.
fn fd_jacobian(env: &Env, f: &[Atom], xs: &[String]) -> DMatrix<f64> {
    let h = 1e-6;
    let mut out = DMatrix::zeros(f.len(), xs.len());
    for (j, x) in xs.iter().enumerate() {
        let (mut up, mut down) = (env.clone(), env.clone());
        up.set(x, env.get(x).unwrap() + h);
        down.set(x, env.get(x).unwrap() - h);
        for (i, e) in f.iter().enumerate() {
            out[(i, j)] = (up.num(e) - down.num(e)) / (2.0 * h);
        }
    }
    out
}

/// Tᵀ M T with T = [I; −Φ_d⁻¹ Φ_i] from finite differences of Φ (holonomic models
/// whose independent coordinates come first).
fn independent_mass_matrix(d: &Derivation, env: &Env) -> DMatrix<f64> {
    let r = reduced(d);
    let q = &d.kinematics.symbols.q;
    let ind: Vec<String> = r.independent_index.iter().map(|&i| q[i].clone()).collect();
    let phi_i = fd_jacobian(env, &r.holonomic, &ind);
    let phi_d = fd_jacobian(env, &r.holonomic, &r.dependent);
    let lower = -phi_d.lu().solve(&phi_i).unwrap();
    let mut t = DMatrix::zeros(q.len(), ind.len());
    for (c, &i) in r.independent_index.iter().enumerate() {
        t[(i, c)] = 1.0;
    }
    for (k, &dd) in r.dependent_index.iter().enumerate() {
        for c in 0..ind.len() {
            t[(dd, c)] = lower[(k, c)];
        }
    }
    let m = num_m(env, &d.eom.mass_matrix);
    t.transpose() * m * t
}

#[test]
fn four_bar_reduced_mass_matrix_is_t_transpose_m_t() {
    let d = derive(constrained("four_bar"));
    let mut rng = Rng::new(11);
    for _ in 0..6 {
        let th2 = rng.uniform(0.8, 2.2);
        let env = consistent_state(&d, &mut rng, &[("theta2", th2)], &[("theta3", 0.0), ("theta4", 1.57)]);
        let ours = num_m(&env, &reduced(&d).mass_matrix);
        assert_matrix_close(&ours, &independent_mass_matrix(&d, &env), "four-bar M_r");
    }
}

#[test]
fn slider_crank_reduced_mass_matrix_is_t_transpose_m_t() {
    let d = derive(constrained("slider_crank"));
    let mut rng = Rng::new(12);
    for _ in 0..6 {
        let phi = rng.uniform(-3.0, 3.0);
        let env = consistent_state(&d, &mut rng, &[("phi", phi)], &[("psi", 0.0), ("s", 0.35)]);
        let ours = num_m(&env, &reduced(&d).mass_matrix);
        assert_matrix_close(&ours, &independent_mass_matrix(&d, &env), "slider-crank M_r");
    }
}

#[test]
fn slider_crank_constrained_and_explicit_models_agree() {
    let c = derive(constrained("slider_crank"));
    let e = derive(model::from_str(common::SLIDER_CRANK_EXPLICIT).unwrap_or_else(|e| panic!("{e}")));
    let r = reduced(&c);
    let mut rng = Rng::new(13);
    for _ in 0..8 {
        let phi = rng.uniform(-3.1, 3.1);
        let mut env = consistent_state(&c, &mut rng, &[("phi", phi)], &[("psi", 0.0), ("s", 0.35)]);
        for u in ["M", "F"] {
            env.set(u, rng.uniform(-1.0, 1.0));
        }
        let pairs = [(&r.mass_matrix[0][0], &e.eom.mass_matrix[0][0]), (&r.h[0], &e.eom.h[0]), (&r.q[0], &e.eom.q[0])];
        for (what, (a, b)) in ["M_r", "h_r", "Q_r"].iter().zip(pairs) {
            let (x, y) = (env.num(a), env.num(b));
            assert!(close(x, y, 1e-10), "{what} at phi = {phi}: {x} vs {y}");
        }
    }
}

#[test]
fn constraint_forces_satisfy_the_full_equations() {
    // ν comes from the dependent rows of M q̈ + h = Q + Aᵀ ν; the independent rows check it.
    for name in ["four_bar", "slider_crank", "rolling_wheel", "disc_on_incline", "rolling_disc"] {
        let d = derive(constrained(name));
        let r = reduced(&d);
        let s = &d.kinematics.symbols;
        let mut rng = Rng::new(17);
        let mut env = Env::defaults(&d.model);
        for n in s.q.iter().chain(&s.qd).chain(&d.model.inputs) {
            env.set(n, rng.uniform(0.3, 1.2));
        }
        let qdd_i = reduced_accelerations(&env, r);
        let mut full = num_v(&env, &r.bias) + num_m(&env, &r.t) * &qdd_i;
        for (k, &i) in r.independent_index.iter().enumerate() {
            env.set(&s.qdd[i], qdd_i[k]);
            full[i] = qdd_i[k];
        }
        // Dependent velocities on the constraint: q̇ = T q̇_i + τ.
        let qd_i = DVector::from_iterator(qdd_i.len(), r.independent_index.iter().map(|&i| env.get(&s.qd[i]).unwrap()));
        let qd = num_m(&env, &r.t) * qd_i + num_v(&env, &r.tau);
        for (k, v) in s.qd.iter().enumerate() {
            env.set(v, qd[k]);
        }
        let lhs = num_m(&env, &d.eom.mass_matrix) * &full + num_v(&env, &d.eom.h) - num_v(&env, &d.eom.q);
        let nu = num_v(&env, &r.forces);
        let rhs = num_m(&env, &r.jacobian).transpose() * nu;
        for k in 0..s.dof() {
            assert!(close(lhs[k], rhs[k], 1e-9), "{name} row {k}: {lhs} vs {rhs}");
        }
    }
}

/// The error text of a model that validates but does not derive, or does not validate.
fn error(json: &str) -> String {
    match model::from_str(json) {
        Err(e) => e.to_string(),
        Ok(m) => match eomgen::derive(m, &eomgen::Options::default()) {
            Ok(_) => panic!("the model was accepted"),
            Err(e) => e.to_string(),
        },
    }
}

/// A particle in the plane with the given `constraints` (and more fields).
fn plane(constraints: &str, extra: &str) -> String {
    format!(
        r#"{{"name": "p", "coordinates": ["x", "y"], "parameters": {{"m": 1, "l": 1}},
        "bodies": [{{"name": "b", "mass": "m", "position": ["x", "y", "0"]}}],
        "constraints": {constraints}{extra}}}"#
    )
}

#[test]
fn dependent_count_must_match() {
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["x_dot"]}"#, "")),
        "`<input>` is not a valid eomgen/1 model (1 problem):\n- `constraints.dependent`: 0 coordinates and 1 velocity \
         for 1 holonomic and 0 nonholonomic constraints\n   hint: name one dependent coordinate per holonomic \
         constraint and one dependent velocity `q_dot` per nonholonomic one"
    );
}

#[test]
fn dependent_name_must_be_a_coordinate_or_velocity() {
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["z"]}"#, "")),
        "`<input>` is not a valid eomgen/1 model (1 problem):\n- `constraints.dependent[0]`: `z` is neither a \
         coordinate nor a velocity\n   hint: name a coordinate (for a holonomic constraint) or a velocity `q_dot` \
         (for a nonholonomic one) of `x`, `y`"
    );
}

#[test]
fn nonholonomic_constraint_must_be_linear_in_the_velocities() {
    assert_eq!(
        error(&plane(r#"{"nonholonomic": ["x_dot^2 - y_dot"], "dependent": ["y_dot"]}"#, "")),
        "model `p` is inconsistent:\n- `constraints.nonholonomic[0]`: `x_dot^2 - y_dot` is not linear in the \
         velocities (in `x_dot`)\n   hint: a nonholonomic constraint has the form A(q, t) q̇ + a(q, t) = 0"
    );
}

#[test]
fn jacobian_singular_for_every_state() {
    assert_eq!(
        error(&plane(r#"{"nonholonomic": ["x_dot - l*y"], "dependent": ["y_dot"]}"#, "")),
        "model `p` is inconsistent:\n- `constraints.dependent`: the constraint Jacobian with respect to `y_dot` is \
         singular for every state\n   hint: choose dependent names whose velocities the constraints determine"
    );
}

#[test]
fn jacobian_singular_at_the_reference() {
    // On the circle x² + y² = l² the dependent y is not determined where y = 0.
    let lin = r#", "linearize": {"point": {"x": "l", "y": "0"}}"#;
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["y"]}"#, lin)),
        "model `p` is inconsistent:\n- `constraints.dependent`: the constraint Jacobian with respect to `y` is \
         singular at the linearization reference `linearize.point` (t = 0)\n   hint: choose other dependent \
         names, or a reference away from the singular position"
    );
}

#[test]
fn reference_must_satisfy_the_constraints() {
    let lin = r#", "linearize": {"point": {"x": "0", "y": "1/2"}}"#;
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": ["y"]}"#, lin)),
        "model `p` is inconsistent:\n- `linearize.point`: the reference violates the constraint \
         `constraints.holonomic[0]`: `x^2 + y^2 - l^2` = -0.75 at t = 0, not 0\n   hint: give a reference \
         point (and motion) on which every constraint holds"
    );
}

/// Random constrained mechanisms (tests/common/mechanisms.rs `constrained`): points of
/// chains on lines (also moving ones) and circles, closed chains, velocity constraints,
/// sleighs and rolling discs, each at random consistent states, against quantities
/// formed here from the model's own constraint expressions by finite differences and
/// nalgebra, never from the library's T:
/// - T and τ = [I; −A_d⁻¹ A_i] q̇_i-solution with A = [Φ_q; Ψ_q̇] by differences;
/// - Φ_q T = 0 and Ψ_q̇ T = 0 (library T, differentiated Φ, Ψ);
/// - M_r = Tᵀ M T and Q_r = Tᵀ Q from the unconstrained M, Q and the T formed here;
/// - q̈ = T q̈_i + Ṫ q̇_i + τ̇ (q̈_i from M_r, h_r, Q_r) keeps the constraints at the
///   acceleration level (Φ̈ = 0 and Ψ̇ = 0 by differences along the motion);
/// - λ, μ satisfy M q̈ + h = Q + Φ_qᵀ λ + Ψ_q̇ᵀ μ with the differentiated Φ_q, Ψ_q̇;
/// - the energy balance d(T + V)/dt = q̇ᵀ(Q − ∂D/∂q̇) − νᵀ a of the reduced motion
///   (zero constraint power unless a constraint moves with time).
///
/// `EOMGEN_CASES`/10 mechanisms (default 10, CI 100) from `EOMGEN_SEED` (default 2024).
#[test]
fn random_constrained_mechanisms() {
    let seed = common::mechanisms::seed(2024);
    let count = common::mechanisms::cases(100).div_ceil(10);
    let mut seen = std::collections::BTreeSet::new();
    let mut skipped = 0;
    let mut routes = 0;
    common::mechanisms::for_each_constrained(seed, count, &mut |m, kind, q0| {
        seen.insert(kind.to_string());
        // Both routes for the first 14 (each kind twice): the derivations are the cost.
        if routes < 14 {
            both_routes_agree(m, q0, &format!("{} ({kind})", m.name));
            routes += 1;
        }
        if !check_constrained(m, q0) {
            eprintln!("{}: no state on the constraints away from a singular A_d near q0; skipped", m.name);
            skipped += 1;
        }
    });
    // A random closed chain can be nearly stretched at its q0, where A_d is close to
    // singular: such a mechanism is skipped, but only rarely.
    assert!(
        skipped * 50 <= count,
        "{skipped} of {count} random constrained mechanisms had no usable state (seed {seed})"
    );
    if count >= common::mechanisms::CONSTRAINED_KINDS.len() as u64 {
        let missing: Vec<_> = common::mechanisms::CONSTRAINED_KINDS.iter().filter(|k| !seen.contains(**k)).collect();
        assert!(missing.is_empty(), "no random constrained mechanism of kind {missing:?} (seed {seed})");
    }
}

/// Per-entry tolerance of the difference checks (`common::close`).
const FD: f64 = 1e-6;

fn model_values(env: &Env, v: &[eomgen::expr::Expr]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|e| common::value(e, env)))
}

#[track_caller]
fn entries(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shape");
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            common::assert_close(a[(i, j)], b[(i, j)], tol, &format!("{what} [{i}][{j}]\n{a}\n{b}"));
        }
    }
}

#[track_caller]
fn entries_v(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    for i in 0..a.len() {
        common::assert_close(a[i], b[i], tol, &format!("{what} [{i}]\n{a}\n{b}"));
    }
}

/// A = [Φ_q; Ψ_q̇] and a = [Φ_t; Ψ(q̇ = 0)] of the model's constraint expressions, by
/// central differences (Ψ is affine in q̇: its differences are exact up to rounding).
fn velocity_form(m: &Model, env: &Env) -> (DMatrix<f64>, DVector<f64>) {
    let c = m.constraints.as_ref().unwrap();
    let (nh, f) = (c.holonomic.len(), m.dof());
    let mut a = DMatrix::zeros(nh + c.nonholonomic.len(), f);
    let mut rest = DVector::zeros(nh + c.nonholonomic.len());
    let diff = |e: &Env, v: &str, h: f64, x: &[eomgen::expr::Expr]| {
        let (mut up, mut down) = (e.clone(), e.clone());
        up.set(v, e.get(v).unwrap() + h);
        down.set(v, e.get(v).unwrap() - h);
        (model_values(&up, x) - model_values(&down, x)) / (2.0 * h)
    };
    for (j, q) in m.coordinates.iter().enumerate() {
        if nh > 0 {
            a.view_mut((0, j), (nh, 1)).copy_from(&diff(env, q, 1e-6, &c.holonomic));
        }
        if !c.nonholonomic.is_empty() {
            let col = diff(env, &Model::velocity(q), 0.5, &c.nonholonomic);
            a.view_mut((nh, j), (col.len(), 1)).copy_from(&col);
        }
    }
    if nh > 0 {
        rest.rows_mut(0, nh).copy_from(&diff(env, &m.time, 1e-6, &c.holonomic));
    }
    if !c.nonholonomic.is_empty() {
        let mut still = env.clone();
        for q in &m.coordinates {
            still.set(&Model::velocity(q), 0.0);
        }
        rest.rows_mut(nh, c.nonholonomic.len()).copy_from(&model_values(&still, &c.nonholonomic));
    }
    (a, rest)
}

/// A random state on the constraints: the independent coordinates within `spread` of `q0` (or
/// anywhere without holonomic constraints), the dependent ones by Newton with a
/// difference Jacobian, the velocities q̇_d from A_d q̇_d = −(A_i q̇_i + a) with A by
/// differences. `None` near a singular A_d or when Newton does not converge.
fn random_consistent(m: &Model, r: &Reduced, q0: &[f64], spread: f64, rng: &mut Rng) -> Option<Env> {
    let c = m.constraints.as_ref().unwrap();
    let mut env = Env::defaults(m);
    for (k, q) in m.coordinates.iter().enumerate() {
        let centre = q0.get(k).copied().unwrap_or(0.0);
        env.set(q, centre + rng.uniform(-spread, spread));
    }
    for u in &m.inputs {
        env.set(u, rng.uniform(-1.0, 1.0));
    }
    env.set(&m.time, rng.uniform(0.0, 1.0));
    let hol: Vec<String> = r.dependent.iter().filter(|d| !d.ends_with("_dot")).cloned().collect();
    for d in &hol {
        let i = m.coordinates.iter().position(|q| q == d).unwrap();
        env.set(d, q0[i]);
    }
    for _ in 0..60 {
        let phi = model_values(&env, &c.holonomic);
        if phi.norm() < 1e-14 {
            break;
        }
        let mut jac = DMatrix::zeros(hol.len(), hol.len());
        for (j, d) in hol.iter().enumerate() {
            let (mut up, mut down) = (env.clone(), env.clone());
            up.set(d, env.get(d).unwrap() + 1e-7);
            down.set(d, env.get(d).unwrap() - 1e-7);
            jac.set_column(j, &((model_values(&up, &c.holonomic) - model_values(&down, &c.holonomic)) / 2e-7));
        }
        let step = jac.lu().solve(&phi)?;
        for (k, d) in hol.iter().enumerate() {
            env.set(d, env.get(d).unwrap() - step[k]);
        }
    }
    if model_values(&env, &c.holonomic).norm() > 1e-12 {
        return None;
    }
    let (a, rest) = velocity_form(m, &env);
    let a_d = DMatrix::from_fn(a.nrows(), r.dependent_index.len(), |i, j| a[(i, r.dependent_index[j])]);
    let scale = a.iter().fold(1.0_f64, |s, x| s.max(x.abs()));
    if a_d.determinant().abs() < 0.05 * scale.powi(a.nrows() as i32) {
        return None;
    }
    let mut free = rest.clone();
    for &i in &r.independent_index {
        let v = rng.uniform(-1.5, 1.5);
        env.set(&Model::velocity(&m.coordinates[i]), v);
        free += a.column(i) * v;
    }
    let qd_d = a_d.lu().solve(&(-free))?;
    for (k, &i) in r.dependent_index.iter().enumerate() {
        env.set(&Model::velocity(&m.coordinates[i]), qd_d[k]);
    }
    Some(env)
}

/// The state moved along its motion by τ: q + q̇τ + q̈τ²/2, q̇ + q̈τ, t + τ.
fn along(m: &Model, env: &Env, tau: f64) -> Env {
    let mut e = env.clone();
    for q in &m.coordinates {
        let (v, a) = (env.get(&Model::velocity(q)).unwrap(), env.get(&Model::acceleration(q)).unwrap());
        e.set(q, env.get(q).unwrap() + v * tau + a * tau * tau / 2.0);
        e.set(&Model::velocity(q), v + a * tau);
    }
    e.set(&m.time, env.get(&m.time).unwrap() + tau);
    e
}

/// Checks `m` at up to three consistent states; false if none was found (the random
/// states start within 0.4 of `q0` and close in on it, where the constraints hold).
fn check_constrained(m: &Model, q0: &[f64]) -> bool {
    let d = derive(m.clone());
    let r = reduced(&d);
    let c = m.constraints.as_ref().unwrap();
    let f = m.dof();
    let s = &d.kinematics.symbols;
    // The energy balance below takes E = T + V, for kinematics without explicit time.
    let explicit_time = !cas::d(&d.energies.kinetic, &s.t).is_zero();
    let dd: Vec<Atom> = s.qd.iter().map(|v| cas::d(&d.energies.dissipation, v)).collect();
    let energy = &d.energies.kinetic + &d.energies.potential;
    let mut rng = Rng::new(5);
    let mut states = 0;
    for attempt in 0..40 {
        if states == 3 {
            break;
        }
        let spread = 0.4 * (1.0 - attempt as f64 / 40.0);
        let Some(mut env) = random_consistent(m, r, q0, spread, &mut rng) else { continue };
        states += 1;
        let (a, rest) = velocity_form(m, &env);
        // T formed here: the independent columns of the identity, the dependent rows
        // −A_d⁻¹ A_i; τ = −A_d⁻¹ a.
        let a_d = DMatrix::from_fn(a.nrows(), r.dependent_index.len(), |i, j| a[(i, r.dependent_index[j])]);
        let a_i = DMatrix::from_fn(a.nrows(), r.independent_index.len(), |i, j| a[(i, r.independent_index[j])]);
        let lu = a_d.lu();
        let (lower, tau_d) = (-lu.solve(&a_i).unwrap(), -lu.solve(&rest).unwrap());
        let fi = r.independent_index.len();
        let mut t = DMatrix::zeros(f, fi);
        let mut tau = DVector::zeros(f);
        for (col, &i) in r.independent_index.iter().enumerate() {
            t[(i, col)] = 1.0;
        }
        for (k, &dep) in r.dependent_index.iter().enumerate() {
            t.set_row(dep, &lower.row(k));
            tau[dep] = tau_d[k];
        }
        let t_lib = num_m(&env, &r.t);
        entries(&t_lib, &t, FD, "T = [I; −A_d⁻¹ A_i]");
        entries_v(&num_v(&env, &r.tau), &tau, FD, "τ = −A_d⁻¹ a");
        entries(&(&a * &t_lib), &DMatrix::zeros(a.nrows(), fi), FD, "Φ_q T = 0, Ψ_q̇ T = 0");
        let mm = num_m(&env, &d.eom.mass_matrix);
        entries(&num_m(&env, &r.mass_matrix), &(t.transpose() * &mm * &t), FD, "M_r = Tᵀ M T");
        let q_full = num_v(&env, &d.eom.q);
        entries_v(&num_v(&env, &r.q), &(t.transpose() * &q_full), FD, "Q_r = Tᵀ Q");
        // Ṫ q̇_i + τ̇ against central differences of T q̇_i + τ along q̇ (q̈ does not
        // enter: T and τ depend on q and t only).
        let qd_i = DVector::from_iterator(fi, r.independent_index.iter().map(|&i| env.get(&s.qd[i]).unwrap()));
        let moved = |tau_s: f64| {
            let mut e = env.clone();
            for (q, v) in s.q.iter().zip(&s.qd) {
                e.set(q, env.get(q).unwrap() + env.get(v).unwrap() * tau_s);
            }
            e.set(&m.time, env.get(&m.time).unwrap() + tau_s);
            num_m(&e, &r.t) * &qd_i + num_v(&e, &r.tau)
        };
        let bias_fd = (moved(1e-5) - moved(-1e-5)) / 2e-5;
        entries_v(&num_v(&env, &r.bias), &bias_fd, FD, "Ṫ q̇_i + τ̇ = d(T q̇_i + τ)/dt");
        // The reduced motion: q̈_i, then q̈ = T q̈_i + Ṫ q̇_i + τ̇ (the library's bias).
        let qdd_i = reduced_accelerations(&env, r);
        let qdd = &t_lib * &qdd_i + num_v(&env, &r.bias);
        for (k, q) in m.coordinates.iter().enumerate() {
            env.set(&Model::acceleration(q), qdd[k]);
        }
        // The constraints at the acceleration level, along the motion, by fourth-order
        // stencils (q̈ can be large where a constraint turns the motion).
        let stencils = |tau_s: f64| {
            let at = |k: f64| along(m, &env, k * tau_s);
            let (f2, f1, b1, b2) = (at(2.0), at(1.0), at(-1.0), at(-2.0));
            let d1 = move |x: &dyn Fn(&Env) -> DVector<f64>| {
                (-x(&f2) + 8.0 * x(&f1) - 8.0 * x(&b1) + x(&b2)) / (12.0 * tau_s)
            };
            let (f2, f1, b1, b2) = (at(2.0), at(1.0), at(-1.0), at(-2.0));
            let e0 = env.clone();
            let d2 = move |x: &dyn Fn(&Env) -> DVector<f64>| {
                (-x(&f2) + 16.0 * x(&f1) - 30.0 * x(&e0) + 16.0 * x(&b1) - x(&b2)) / (12.0 * tau_s * tau_s)
            };
            (d1, d2)
        };
        let (d1, _) = stencils(1e-4);
        let (_, d2) = stencils(3e-4);
        let phi_dd = d2(&|e| model_values(e, &c.holonomic));
        let psi_d = d1(&|e| model_values(e, &c.nonholonomic));
        for (k, x) in phi_dd.iter().chain(psi_d.iter()).enumerate() {
            common::assert_close(*x, 0.0, 1e-6, &format!("constraint {k} at the acceleration level"));
        }
        // λ, μ in the full equations, with A formed here.
        let nu = num_v(&env, &r.forces);
        let lhs = &mm * &qdd + num_v(&env, &d.eom.h) - &q_full;
        entries_v(&lhs, &(a.transpose() * &nu), FD, "M q̈ + h − Q = Φ_qᵀ λ + Ψ_q̇ᵀ μ");
        // The energy balance of the reduced motion.
        if !explicit_time {
            let qd = DVector::from_iterator(f, s.qd.iter().map(|v| env.get(v).unwrap()));
            let power = qd.dot(&(&q_full - num_v(&env, &dd))) - nu.dot(&rest);
            let de = d1(&|e| DVector::from_element(1, e.num(&energy)))[0];
            common::assert_close(de, power, 1e-6, "d(T + V)/dt = q̇ᵀ(Q − ∂D/∂q̇) − νᵀ a");
        }
    }
    states > 0
}

// Linearization in the independent coordinates and velocities (issue 15).

/// The example `name` as JSON with `edit` applied, derived.
fn derive_edited(name: &str, edit: &dyn Fn(&mut serde_json::Value)) -> Derivation {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    edit(&mut v);
    derive(model::from_str(&v.to_string()).unwrap_or_else(|e| panic!("{e}")))
}

fn linear(d: &Derivation) -> &eomgen::linearize::Linearized {
    d.linearized.as_ref().expect("a linearized derivation")
}

/// Random positive parameters (within a factor of two of the defaults) and t.
fn random_env(m: &Model, rng: &mut Rng) -> Env {
    let mut env = Env::defaults(m);
    for (p, v) in &m.parameters {
        env.set(p, v * rng.uniform(0.5, 2.0));
    }
    env.set(&m.time, rng.uniform(-1.0, 1.0));
    env
}

#[test]
fn rolling_wheel_on_a_straight_line() {
    // The example's reference, rolling along x at the rate Omega: x = -R Omega t,
    // beta = Omega t, y = gamma = 0.
    // Δx' = -R Δbeta', Δy' = -R Omega Δgamma (the heading turns the velocity), the
    // reduced equations are those of the notes: M = diag(3/2 m R², m R²/4), no stiffness.
    let d = derive(constrained("rolling_wheel"));
    let l = linear(&d);
    let cl = l.constrained.as_ref().expect("constrained");
    assert_eq!(cl.positions, ["x", "y", "beta", "gamma"]);
    assert_eq!(cl.velocities, ["beta_dot", "gamma_dot"]);
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let mut rng = Rng::new(31);
    for _ in 0..4 {
        let env = random_env(&d.model, &mut rng);
        let (m, r, omega) = (env.get("m").unwrap(), env.get("R").unwrap(), env.get("Omega").unwrap());
        let mass = DMatrix::from_row_slice(2, 2, &[1.5 * m * r * r, 0.0, 0.0, m * r * r / 4.0]);
        assert_matrix_close(&num_m(&env, &l.m), &mass, "M");
        for (what, x) in [("C", &l.c), ("G", &l.g), ("K", &l.k), ("N", &l.n)] {
            assert!(num_m(&env, x).iter().all(|e| e.abs() < 1e-14), "{what} = {}", num_m(&env, x));
        }
        assert_eq!(num_m(&env, &l.k).shape(), (2, 4));
        assert_matrix_close(&num_m(&env, &l.f), &DMatrix::identity(2, 2), "F");
        let ts = DMatrix::from_row_slice(4, 2, &[-r, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
        assert_matrix_close(&num_m(&env, &cl.velocity_map), &ts, "T_s");
        let mut e = DMatrix::zeros(4, 4);
        e[(1, 3)] = -r * omega;
        assert_matrix_close(&num_m(&env, &cl.position_rates), &e, "E");
        let mut a = DMatrix::zeros(6, 6);
        a.view_mut((0, 0), (4, 4)).copy_from(&e);
        a.view_mut((0, 4), (4, 2)).copy_from(&ts);
        assert_matrix_close(&num_m(&env, l.a.as_ref().expect("symbolic A")), &a, "A");
        let mut b = DMatrix::zeros(6, 2);
        b[(4, 0)] = 2.0 / (3.0 * m * r * r);
        b[(5, 1)] = 4.0 / (m * r * r);
        assert_matrix_close(&num_m(&env, l.b.as_ref().expect("symbolic B")), &b, "B");
    }
    let n = d.numeric.as_ref().unwrap();
    assert_eq!(n.state_space.as_ref().unwrap().0.shape(), (6, 6));
    assert!(n.poles.iter().all(|p| p.re.abs() < 1e-12 && p.im.abs() < 1e-12));
    assert!(n.modes.is_none() && n.warnings.iter().any(|w| w.contains("nonholonomic")), "{:?}", n.warnings);
}

/// The holonomic-dependent coordinates for the independent coordinates already in
/// `env`, by Newton's method on Φ = 0.
fn complete(env: &mut Env, r: &Reduced) {
    let dep: Vec<String> = r.dependent.iter().filter(|d| !d.ends_with("_dot")).cloned().collect();
    for _ in 0..50 {
        let phi = num_v(env, &r.holonomic);
        if phi.norm() < 1e-15 {
            break;
        }
        let step = fd_jacobian(env, &r.holonomic, &dep).lu().solve(&phi).unwrap();
        for (k, n) in dep.iter().enumerate() {
            env.set(n, env.get(n).unwrap() - step[k]);
        }
    }
}

/// ∂f/∂x by central differences on the constraint manifold: `f` evaluated after the
/// dependent coordinates are completed.
fn manifold_jacobian(env: &Env, r: &Reduced, xs: &[String], f: &dyn Fn(&Env) -> DVector<f64>) -> DMatrix<f64> {
    let h = 1e-6;
    let rows = f(env).len();
    let mut out = DMatrix::zeros(rows, xs.len());
    for (j, x) in xs.iter().enumerate() {
        let (mut up, mut down) = (env.clone(), env.clone());
        up.set(x, env.get(x).unwrap() + h);
        down.set(x, env.get(x).unwrap() - h);
        complete(&mut up, r);
        complete(&mut down, r);
        out.set_column(j, &((f(&up) - f(&down)) / (2.0 * h)));
    }
    out
}

/// Each example linearized about a reference through a random consistent state moving
/// with consistent velocities, against central differences of the reduced equations
/// and of the velocity transform on Φ = 0 (the dependent coordinates by Newton).
#[test]
fn constrained_linear_models_equal_finite_differences_of_the_reduced_equations() {
    type Values<'a> = &'a [(&'a str, f64)];
    let cases: [(&str, Values, Values); 4] = [
        ("four_bar", &[("theta2", 1.3)], &[("theta3", 0.0), ("theta4", 1.57)]),
        ("slider_crank", &[("phi", 0.7)], &[("psi", 0.0), ("s", 0.35)]),
        ("rolling_wheel", &[("x", 0.2), ("y", -0.4), ("beta", 0.9), ("gamma", 0.6)], &[]),
        ("disc_on_incline", &[], &[]),
    ];
    let mut rng = Rng::new(37);
    for (name, fixed, guess) in cases {
        let base = derive(constrained(name));
        let state = consistent_state(&base, &mut rng, fixed, guess);
        assert!(check_linear(&base, &state, &mut rng, 1e-7), "{name}");
    }
}

/// The model of `base` linearized about q_r(t) = q + q̇ t through `state` (moved to
/// t = 0 and onto Φ = 0 there, q̇ = T q̇_i + τ) with random reference inputs: M, C + G,
/// K + N, F, E, T_s, W and A against central differences on the constraint manifold.
/// False if Newton finds no such state at t = 0.
fn check_linear(base: &Derivation, state: &Env, rng: &mut Rng, tol: f64) -> bool {
    let name = &base.model.name;
    let s = &base.kinematics.symbols;
    let r0 = reduced(base);
    let mut state = state.clone();
    state.set(&s.t, 0.0);
    complete(&mut state, r0);
    if num_v(&state, &r0.holonomic).norm() > 1e-12 {
        return false;
    }
    let qdi0 = DVector::from_iterator(
        r0.independent_index.len(),
        r0.independent_index.iter().map(|&i| state.get(&s.qd[i]).unwrap()),
    );
    let qd = num_m(&state, &r0.t) * qdi0 + num_v(&state, &r0.tau);
    let parse = |text: String| eomgen::parser::parse(&text).unwrap_or_else(|e| panic!("{text}: {e:?}"));
    let point =
        s.q.iter().enumerate().map(|(k, q)| parse(format!("({:?}) + ({:?})*{}", state.get(q).unwrap(), qd[k], s.t)));
    let inputs = base.model.inputs.iter().map(|_| parse(format!("({:?})", rng.uniform(-1.0, 1.0))));
    let mut m = base.model.clone();
    m.linearize = Some(eomgen::model::Linearize { point: point.collect(), inputs: inputs.collect() });
    let reference: Vec<String> = m.linearize.as_ref().unwrap().point.iter().map(ToString::to_string).collect();
    let inputs: Vec<String> = m.linearize.as_ref().unwrap().inputs.iter().map(ToString::to_string).collect();
    let d = derive(m);
    let (r, l) = (reduced(&d), linear(&d));
    let cl = l.constrained.as_ref().expect("constrained");
    let mut env = Env::defaults(&d.model);
    env.set(&s.t, 0.0);
    for (k, q) in s.q.iter().enumerate() {
        env.set(q, state.get(q).unwrap());
        env.set(&s.qd[k], qd[k]);
    }
    for (u, e) in d.model.inputs.iter().zip(&l.reference_inputs) {
        env.set(u, env.num(e));
    }
    let qdd_names: Vec<String> = r.independent_index.iter().map(|&i| s.qdd[i].clone()).collect();
    let residual = |e: &Env| {
        let qdd = DVector::from_iterator(qdd_names.len(), qdd_names.iter().map(|n| e.get(n).unwrap()));
        num_m(e, &r.mass_matrix) * qdd + num_v(e, &r.h) - num_v(e, &r.q)
    };
    let rates = |e: &Env| {
        let qdi = DVector::from_iterator(
            r.independent_index.len(),
            r.independent_index.iter().map(|&i| e.get(&s.qd[i]).unwrap()),
        );
        let all = num_m(e, &r.t) * qdi + num_v(e, &r.tau);
        DVector::from_iterator(
            cl.positions.len(),
            cl.positions.iter().map(|p| all[s.q.iter().position(|q| q == p).unwrap()]),
        )
    };
    let coords = |e: &Env| DVector::from_iterator(s.q.len(), s.q.iter().map(|q| e.get(q).unwrap()));
    let kn = manifold_jacobian(&env, r, &cl.positions, &residual);
    let cg = manifold_jacobian(&env, r, &cl.velocities, &residual);
    let f = -manifold_jacobian(&env, r, &d.model.inputs, &residual);
    let e = manifold_jacobian(&env, r, &cl.positions, &rates);
    let ts = manifold_jacobian(&env, r, &cl.velocities, &rates);
    let w = manifold_jacobian(&env, r, &cl.positions, &coords);
    let at = |x: &[Vec<Atom>]| num_m(&env, x);
    let check = |a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str| {
        assert_eq!(a.shape(), b.shape(), "{name} {what}");
        for (x, y) in a.iter().zip(b.iter()) {
            assert!(close(*x, *y, tol), "{name} {what} at q_r = {reference:?}, u_r = {inputs:?}:\n{a}\nvs\n{b}");
        }
    };
    let mm = at(&l.m);
    check(&mm, &num_m(&env, &r.mass_matrix), "M");
    check(&(at(&l.k) + at(&l.n)), &kn, "K + N");
    check(&(at(&l.c) + at(&l.g)), &cg, "C + G");
    if !d.model.inputs.is_empty() {
        check(&at(&l.f), &f, "F");
    }
    check(&at(&cl.position_rates), &e, "E");
    check(&at(&cl.velocity_map), &ts, "T_s");
    check(&at(&cl.tangent), &w, "W");
    // The numeric state space from these pieces (parameter defaults, t = 0).
    let (fs, fi) = (cl.positions.len(), cl.velocities.len());
    let minv = mm.clone().try_inverse().unwrap();
    let mut a = DMatrix::zeros(fs + fi, fs + fi);
    a.view_mut((0, 0), (fs, fs)).copy_from(&e);
    a.view_mut((0, fs), (fs, fi)).copy_from(&ts);
    a.view_mut((fs, 0), (fi, fs)).copy_from(&(-&minv * &kn));
    a.view_mut((fs, fs), (fi, fi)).copy_from(&(-&minv * &cg));
    let (na, _) = d.numeric.as_ref().unwrap().state_space.as_ref().expect("numeric A");
    check(na, &a, "A");
    if let Some(sa) = &l.a {
        check(&at(sa), &a, "symbolic A");
    }
    true
}

/// The slider-crank with its loop as constraints and with the loop solved (one
/// coordinate), linearized about the same motion: equal linear models.
#[test]
fn slider_crank_constrained_and_explicit_linear_models_agree() {
    let lin = |point: serde_json::Value| serde_json::json!({"point": point, "inputs": {"M": "0.3", "F": "-0.7"}});
    let c = derive_edited("slider_crank", &|v| {
        v["parameters"]["Omega"] = serde_json::json!(3.0);
        v["linearize"] = lin(serde_json::json!({
            "phi": "Omega*t",
            "psi": "asin(r*sin(Omega*t)/l)",
            "s": "r*cos(Omega*t) + sqrt(l^2 - r^2*sin(Omega*t)^2)"
        }));
    });
    let mut v: serde_json::Value = serde_json::from_str(common::SLIDER_CRANK_EXPLICIT).unwrap();
    v["parameters"]["Omega"] = serde_json::json!(3.0);
    v["linearize"] = lin(serde_json::json!({"phi": "Omega*t"}));
    let e = derive(model::from_str(&v.to_string()).unwrap_or_else(|e| panic!("{e}")));
    let (lc, le) = (linear(&c), linear(&e));
    assert!(lc.time_variant && le.time_variant);
    let mut rng = Rng::new(41);
    for _ in 0..6 {
        let env = random_env(&c.model, &mut rng);
        for (what, a, b) in [
            ("M", &lc.m, &le.m),
            ("C", &lc.c, &le.c),
            ("G", &lc.g, &le.g),
            ("K", &lc.k, &le.k),
            ("N", &lc.n, &le.n),
            ("F", &lc.f, &le.f),
        ] {
            let (x, y) = (num_m(&env, a), num_m(&env, b));
            assert!(close(x[(0, 0)], y[(0, 0)], 1e-9), "{what}: {x} vs {y}");
        }
        assert!(close(env.num(&lc.residual[0]), env.num(&le.residual[0]), 1e-9), "residual");
    }
}

#[test]
fn linearization_needs_a_regular_holonomic_jacobian_in_the_dependent_coordinates() {
    // Φ = x fixes x, yet y is named: the velocity transform exists (ẏ is fixed by Ψ,
    // ẋ by Φ), the tangent of Φ = 0 in y does not.
    let e = error(
        r#"{"name": "p", "coordinates": ["x", "y", "z"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["x", "y", "z"]}],
        "constraints": {"holonomic": ["x"], "nonholonomic": ["y_dot - z_dot"], "dependent": ["y", "x_dot"]},
        "linearize": {"point": {"x": "0", "y": "0", "z": "0"}}}"#,
    );
    assert!(
        e.contains("`constraints.dependent`: the holonomic constraints' Jacobian with respect to the dependent coordinates `y` is singular at the linearization reference"),
        "{e}"
    );
}

/// `constraints.dependent` may list the names in any order: a particle on the surface
/// x = l sin z with the velocity constraint ẏ = z ż gives the same reduced equations,
/// the same holonomic-dependent coordinate (for `project`) and the same linear model
/// with x (a coordinate) named first or last.
#[test]
fn dependent_names_may_come_in_any_order() {
    let model = |dependent: &str| {
        derive(
            model::from_str(&format!(
                r#"{{"name": "p", "coordinates": ["x", "y", "z"], "parameters": {{"m": 1.3, "l": 0.7, "g": 9.81}},
                "bodies": [{{"name": "b", "mass": "m", "position": ["x", "y", "z"]}}], "gravity": ["-g", "0", "-g/2"],
                "constraints": {{"holonomic": ["x - l*sin(z)"], "nonholonomic": ["y_dot - z*z_dot"], "dependent": {dependent}}},
                "linearize": {{"point": {{"x": "l*sin(1/2)", "y": "0", "z": "1/2"}}}}}}"#
            ))
            .unwrap_or_else(|e| panic!("{e}")),
        )
    };
    let (a, b) = (model(r#"["x", "y_dot"]"#), model(r#"["y_dot", "x"]"#));
    let (ia, ib) = (eomgen::emit::ir::doc(&a), eomgen::emit::ir::doc(&b));
    let (ca, cb) = (ia.constraints.as_ref().unwrap(), ib.constraints.as_ref().unwrap());
    assert_eq!(ca.holonomic_dependent, [0]);
    assert_eq!(cb.holonomic_dependent, [0]);
    let (la, lb) = (linear(&a), linear(&b));
    assert_eq!(la.constrained.as_ref().unwrap().positions, ["y", "z"]);
    assert_eq!(lb.constrained.as_ref().unwrap().positions, ["y", "z"]);
    let mut rng = Rng::new(43);
    for _ in 0..3 {
        let mut env = random_env(&a.model, &mut rng);
        for n in ["x", "y", "z", "z_dot"] {
            env.set(n, rng.uniform(-1.0, 1.0));
        }
        let (ra, rb) = (reduced(&a), reduced(&b));
        for (what, x, y) in [("M_r", &ra.mass_matrix, &rb.mass_matrix), ("K", &la.k, &lb.k), ("C", &la.c, &lb.c)] {
            assert_matrix_close(&num_m(&env, x), &num_m(&env, y), what);
        }
        assert!(close(env.num(&ra.h[0]), env.num(&rb.h[0]), 1e-12), "h_r");
    }
    // K is not trivial: gravity along x acts through the surface.
    assert!(num_m(&Env::defaults(&a.model), &la.k).iter().any(|x| x.abs() > 0.1));
}

/// Everything of the reduction as one list: A, T, τ, the bias, M_r, h_r, Q_r, ν.
fn reduction_outputs(r: &Reduced) -> Vec<Atom> {
    let mut out: Vec<Atom> = r.jacobian.iter().flatten().cloned().collect();
    out.extend(r.t.iter().flatten().cloned());
    out.extend(r.tau.iter().cloned());
    out.extend(r.bias.iter().cloned());
    out.extend(r.mass_matrix.iter().flatten().cloned());
    out.extend(r.h.iter().cloned());
    out.extend(r.q.iter().cloned());
    out.extend(r.forces.iter().cloned());
    out
}

/// The linear model's matrices as one list (expressions in t and the parameters).
fn linear_outputs(d: &Derivation) -> Vec<Atom> {
    let Some(l) = &d.linearized else { return Vec::new() };
    let mut out = Vec::new();
    for m in [&l.m, &l.c, &l.g, &l.k, &l.n, &l.f, &l.c_meas, &l.d_meas] {
        out.extend(m.iter().flatten().cloned());
    }
    for m in [&l.a, &l.b].into_iter().flatten() {
        out.extend(m.iter().flatten().cloned());
    }
    if let Some(c) = &l.constrained {
        for m in [&c.tangent, &c.velocity_map, &c.position_rates] {
            out.extend(m.iter().flatten().cloned());
        }
    }
    out
}

/// The reduction by numeric elimination on named intermediates (`--form
/// intermediates`) equals the closed forms of the expanded route (issue 24: adj/det of
/// A_d, Ṫ by differentiation) at random states near `q0` (every slot random: the
/// identities hold off the constraint manifold too), 1e-8 relative (states near a
/// singular A_d lose digits in both); and so do the
/// linear models.
fn both_routes_agree(m: &Model, q0: &[f64], what: &str) {
    both_routes_agree_to(m, q0, what, 1e-8);
}

/// [`both_routes_agree`] to `tol`.
fn both_routes_agree_to(m: &Model, q0: &[f64], what: &str, tol: f64) {
    use eomgen::evaluator::Evaluator;
    let expanded = eomgen::derive(m.clone(), &eomgen::Options { form: eomgen::Form::Expanded, ..Default::default() })
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let options = eomgen::Options { form: eomgen::Form::Intermediates, ..Default::default() };
    let tape = eomgen::derive(m.clone(), &options).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(!tape.intermediates.is_empty(), "{what}: not derived on intermediates");
    let (re, rt) = (reduced(&expanded), reduced(&tape));
    let ee = Evaluator::new(&expanded, &reduction_outputs(re)).unwrap();
    let et = Evaluator::new(&tape, &reduction_outputs(rt)).unwrap();
    let mut rng = Rng::new(0x5eed ^ m.coordinates.len() as u64);
    let layout = &ee.layout;
    for _ in 0..3 {
        let mut slots = layout.defaults(m);
        for i in 0..m.coordinates.len() {
            slots[layout.q(i)] = q0.get(i).copied().unwrap_or(0.0) + 0.05 * rng.uniform(-1.0, 1.0);
            slots[layout.qd(i)] = rng.uniform(-1.0, 1.0);
            slots[layout.qdd(i)] = rng.uniform(-1.0, 1.0);
        }
        for k in 0..m.inputs.len() {
            slots[layout.u(k)] = rng.uniform(-1.0, 1.0);
        }
        slots[layout.t()] = rng.uniform(0.0, 1.0);
        let (a, b) = (ee.values(&slots), et.values(&slots));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(close(*x, *y, tol), "{what}: reduction output {i}: expanded {x}, intermediates {y}");
        }
    }
    let (le, lt) = (linear_outputs(&expanded), linear_outputs(&tape));
    assert_eq!(le.len(), lt.len(), "{what}: linear models");
    if !le.is_empty() {
        let slots = layout.defaults(m);
        let a = Evaluator::new(&expanded, &le).unwrap().values(&slots);
        let b = Evaluator::new(&tape, &lt).unwrap().values(&slots);
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(close(*x, *y, tol.min(1e-9)), "{what}: linear model entry {i}: expanded {x}, intermediates {y}");
        }
    }
}

#[test]
fn every_constrained_example_on_intermediates_equals_its_closed_forms() {
    for name in ["rolling_wheel", "rolling_disc", "disc_on_incline", "four_bar", "slider_crank"] {
        let m = constrained(name);
        let q0: Vec<f64> = m
            .linearize
            .as_ref()
            .map(|l| l.point.iter().map(|e| common::value(e, &Env::defaults(&m))).collect())
            .unwrap_or_default();
        both_routes_agree_to(&m, &q0, name, 1e-12);
    }
}

/// A `matrix` joint (about z by a1) carrying a small-angle joint (x a2, y b2), the tip
/// held on a plane of the small-angle frame (a `coincide` in K2 components with a
/// point of K1): the reduction on intermediates equals the closed forms (issue 23,
/// item 1).
#[test]
fn small_angle_and_matrix_frames_constrained_on_intermediates_equal_their_closed_forms() {
    let m = model::from_str(
        r#"{"name": "small_matrix_pinned", "coordinates": ["a1", "a2", "b2"],
      "parameters": {"l": 0.4, "m": 1.2, "J1": 0.02, "J2": 0.03, "J3": 0.015, "k": 30, "e": 0.05, "g": 9.81},
      "frames": {
        "K1": {"matrix": [["cos(a1)", "-sin(a1)", "0"], ["sin(a1)", "cos(a1)", "0"], ["0", "0", "1"]]},
        "K2": {"parent": "K1", "rotation": [["x", "a2"], ["y", "b2"]], "small_angles": true}
      },
      "points": {
        "joint1": {"in": "K1", "offset": ["e", "0", "-l"]},
        "tip": {"from": "joint1", "in": "K2", "offset": ["e", "0", "-l"]},
        "anchor": {"in": "K1", "offset": ["2*e", "0", "-2*l"]}
      },
      "bodies": [
        {"name": "rod1", "mass": "m", "position": {"in": "K1", "offset": ["e", "0", "-l/2"]}, "frame": "K1",
         "inertia": ["J1", "J2", "J3"]},
        {"name": "rod2", "mass": "m", "position": {"from": "joint1", "in": "K2", "offset": ["0", "e", "-l/2"]},
         "frame": "K2", "inertia": ["J2", "J3", "J1"]}
      ],
      "gravity": ["0", "0", "-g"],
      "potential": ["1/2*k*(a1^2 + a2^2 + b2^2)"],
      "constraints": {"coincide": [{"a": "tip", "b": "anchor", "in": "K2", "components": ["x"]}], "dependent": ["b2"]},
      "linearize": {"point": {"a1": "0", "a2": "0", "b2": "0"}}}"#,
    )
    .unwrap();
    both_routes_agree_to(&m, &[0.0; 3], "small-angle and matrix frames, constrained", 1e-10);
}

/// The example `name` with its `constraints` replaced by `geometric`, and `points` added.
fn restated(name: &str, points: serde_json::Value, geometric: serde_json::Value) -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    j["name"] = serde_json::json!(format!("{name}_restated"));
    if let Some(extra) = points.as_object() {
        let points = j.as_object_mut().unwrap().entry("points").or_insert(serde_json::json!({}));
        for (k, v) in extra {
            points[k] = v.clone();
        }
    }
    j["constraints"] = geometric;
    model::from_str(&j.to_string()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// T, τ, the bias, M_r, h_r, Q_r and the generalized constraint force Aᵀν: what does
/// not depend on how the rows are written (rows that differ by a regular combination
/// give other A and ν, the same Aᵀν).
fn row_independent_outputs(r: &Reduced) -> Vec<Atom> {
    let mut out: Vec<Atom> = r.t.iter().flatten().cloned().collect();
    out.extend(r.tau.iter().cloned());
    out.extend(r.bias.iter().cloned());
    out.extend(r.mass_matrix.iter().flatten().cloned());
    out.extend(r.h.iter().cloned());
    out.extend(r.q.iter().cloned());
    let f = r.t.len();
    for j in 0..f {
        out.push(cas::sum(r.jacobian.iter().zip(&r.forces).map(|(row, nu)| &row[j] * nu).collect()));
    }
    out
}

/// `geometric` (on both routes) against `strings` (expanded) at random states near q0.
fn same_constrained_motion(strings: &Model, geometric: &Model, q0: &[f64]) {
    use eomgen::evaluator::Evaluator;
    let what = &geometric.name;
    let reference = derive(strings.clone());
    let expected = Evaluator::new(&reference, &row_independent_outputs(reduced(&reference))).unwrap();
    for form in [eomgen::Form::Expanded, eomgen::Form::Intermediates] {
        let d = eomgen::derive(geometric.clone(), &eomgen::Options { form, ..Default::default() })
            .unwrap_or_else(|e| panic!("{what} ({form:?}): {e}"));
        let got = Evaluator::new(&d, &row_independent_outputs(reduced(&d))).unwrap();
        let layout = &expected.layout;
        let mut rng = Rng::new(7);
        for _ in 0..4 {
            let mut slots = layout.defaults(strings);
            for i in 0..strings.coordinates.len() {
                slots[layout.q(i)] = q0[i] + 0.3 * rng.uniform(-1.0, 1.0);
                slots[layout.qd(i)] = rng.uniform(-1.0, 1.0);
                slots[layout.qdd(i)] = rng.uniform(-1.0, 1.0);
            }
            for k in 0..strings.inputs.len() {
                slots[layout.u(k)] = rng.uniform(-1.0, 1.0);
            }
            let (a, b) = (expected.values(&slots), got.values(&slots));
            assert_eq!(a.len(), b.len(), "{what} ({form:?})");
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(close(*x, *y, 1e-10), "{what} ({form:?}): output {i}: strings {x}, geometric {y}");
            }
        }
    }
}

/// Issue 24: the notes' rolling wheel and SymPy's rolling disc with `rolling`, the
/// four-bar and the slider-crank with `coincide`, against their string forms. The
/// wheel's and the disc's contact rows hold identically (their heights are no
/// coordinates) and are left out.
#[test]
fn constraints_stated_geometrically_equal_their_string_forms() {
    let none = serde_json::json!({});
    let wheel = restated(
        "rolling_wheel",
        none.clone(),
        serde_json::json!({"rolling": [{"body": "wheel", "axis": "y", "radius": "R"}], "dependent": ["x_dot", "y_dot"]}),
    );
    same_constrained_motion(&constrained("rolling_wheel"), &wheel, &[0.1, -0.2, 0.3, 0.4]);
    let disc = restated(
        "rolling_disc",
        none.clone(),
        serde_json::json!({"rolling": [{"body": "disc", "axis": "y", "radius": "r"}], "dependent": ["x_dot", "y_dot"]}),
    );
    same_constrained_motion(&constrained("rolling_disc"), &disc, &[0.1, -0.2, 0.3, 0.2, 0.5]);
    let four_bar = restated(
        "four_bar",
        serde_json::json!({
            "coupler_end": {"from": "coupler", "in": "coupler", "offset": ["l3/2", "0", "0"]},
            "rocker_end": {"from": "rocker", "in": "rocker", "offset": ["l4/2", "0", "0"]}
        }),
        serde_json::json!({"coincide": [{"a": "coupler_end", "b": "rocker_end", "components": ["x", "y"]}], "dependent": ["theta3", "theta4"]}),
    );
    same_constrained_motion(&constrained("four_bar"), &four_bar, &[1.0, 0.4, 1.5]);
    let slider_crank = restated(
        "slider_crank",
        serde_json::json!({"rod_end": {"from": "rod", "in": "rod", "offset": ["l/2", "0", "0"]}}),
        serde_json::json!({"coincide": [{"a": "rod_end", "b": "slider", "components": ["x", "y"]}], "dependent": ["psi", "s"]}),
    );
    same_constrained_motion(&constrained("slider_crank"), &slider_crank, &[1.0, 0.3, 0.35]);
}

/// A Chaplygin sleigh: the knife edge at `a` ahead of the centre along the body's x
/// axis slides only along that axis, as `velocity` and as the string
/// −ẋ sin θ + ẏ cos θ + a θ̇ = 0.
#[test]
fn a_velocity_constraint_equals_its_string_form() {
    let sleigh = |constraints: &str| {
        common::model(&format!(
            r#"{{"name": "sleigh", "coordinates": ["x", "y", "theta"],
                "parameters": {{"m": 2.0, "J": 0.3, "a": 0.4, "k": 1.5}}, "inputs": ["F"],
                "frames": {{"K": {{"rotation": [["z", "theta"]]}}}},
                "points": {{"edge": {{"from": "body", "in": "K", "offset": ["a", "0", "0"]}}}},
                "bodies": [{{"name": "body", "mass": "m", "position": ["x", "y", "0"], "frame": "K",
                             "inertia": [["J", "0", "0"], ["0", "J", "0"], ["0", "0", "J"]]}}],
                "potential": ["1/2*k*(x^2 + y^2)"],
                "forces": [{{"force": ["F*cos(theta)", "F*sin(theta)", "0"], "body": "body"}}],
                "constraints": {constraints}}}"#
        ))
    };
    let strings =
        sleigh(r#"{"nonholonomic": ["-x_dot*sin(theta) + y_dot*cos(theta) + a*theta_dot"], "dependent": ["y_dot"]}"#);
    let geometric =
        sleigh(r#"{"velocity": [{"point": "edge", "direction": ["0", "1", "0"], "in": "K"}], "dependent": ["y_dot"]}"#);
    same_constrained_motion(&strings, &geometric, &[0.3, -0.2, 0.7]);
}

/// A spatial closed loop: two rods with Cardan joints whose tip is pinned (three
/// `coincide` rows): the numeric elimination on intermediates against the expanded
/// closed forms (longer chains exhaust the expanded route's memory, which is the point
/// of the other route).
#[test]
fn a_spatial_closed_loop_on_intermediates_equals_its_closed_forms() {
    let mut chain: serde_json::Value = serde_json::from_str(&eomgen::generators::spatial_chain(2)).unwrap();
    chain.as_object_mut().unwrap().remove("linearize");
    chain["points"]["joint2"] = serde_json::json!({"from": "joint1", "in": "K2", "offset": ["0", "0", "-l2"]});
    chain["constraints"] = serde_json::json!({
        "coincide": [{"a": "joint2", "b": ["0.2", "0.1", "-0.6"]}],
        "dependent": ["a2", "b2", "b1"],
    });
    let m = model::from_str(&chain.to_string()).unwrap();
    both_routes_agree(&m, &[0.3, 0.2, -0.4, 0.5], "closed spatial loop");
}

/// Bad geometric constraints: each error names its field and says what to write.
#[test]
fn geometric_constraint_errors_name_their_fields() {
    let e = error(&plane(
        r#"{"coincide": [{"a": "bb", "b": ["0", "0", "0"], "components": ["x"]}], "dependent": ["x"]}"#,
        "",
    ));
    assert!(e.contains("`constraints.coincide[0].a`") && e.contains("`bb`") && e.contains("`b`"), "{e}");
    let e = error(&plane(
        r#"{"coincide": [{"a": "b", "b": ["0", "0", "0"], "components": ["x", "w"]}], "dependent": ["x", "y"]}"#,
        "",
    ));
    assert!(e.contains("`constraints.coincide[0].components[1]`: `w` is not an axis"), "{e}");
    let e = error(&plane(
        r#"{"coincide": [{"a": "b", "b": ["0", "0", "0"], "components": ["x", "x"]}], "dependent": ["x", "y"]}"#,
        "",
    ));
    assert!(e.contains("`constraints.coincide[0].components[1]`: component `x` is named twice"), "{e}");
    let e =
        error(&plane(r#"{"coincide": [{"a": "b", "b": ["0", "0", "0"], "in": "K"}], "dependent": ["x", "y"]}"#, ""));
    assert!(e.contains("`constraints.coincide[0].in`") && e.contains("`K`"), "{e}");
    let e = error(&plane(
        r#"{"rolling": [{"body": "b", "axis": "y", "radius": "l"}], "dependent": ["x_dot", "y_dot"]}"#,
        "",
    ));
    assert!(e.contains("`constraints.rolling[0].body`: the wheel `b` has no `frame`"), "{e}");
    let wheel = r#"{"rolling": [{"body": "b", "axis": "y", "radius": "l", "plane": {"normal": ["0", "0", "0"]}}], "dependent": ["x_dot", "y_dot"]}"#;
    let e = error(&plane(wheel, ""));
    assert!(e.contains("`constraints.rolling[0].plane.normal`: the plane's normal is the zero vector"), "{e}");
    let e = error(&plane(r#"{"velocity": [{"point": "b"}], "dependent": ["x_dot"]}"#, ""));
    assert!(e.contains("`constraints.velocity[0]`") && e.contains("direction"), "{e}");
    // Counts: a coincide row per component.
    let e = error(&plane(
        r#"{"coincide": [{"a": "b", "b": ["l", "0", "0"], "components": ["x", "y"]}], "dependent": ["x"]}"#,
        "",
    ));
    assert!(e.contains("`constraints.dependent`: 1 coordinate and 0 velocities for 2 holonomic"), "{e}");
    // A reference off the generated row.
    let e = error(&plane(
        r#"{"coincide": [{"a": "b", "b": ["l", "0", "0"], "components": ["x"]}], "dependent": ["x"]}"#,
        r#", "linearize": {"point": {"x": "0", "y": "0"}}"#,
    ));
    assert!(
        e.contains("`linearize.point`: the reference violates the constraint `constraints.coincide[0].components[0]`"),
        "{e}"
    );
}

/// Composition: `--equilibrium` of a closed loop reduced on intermediates finds the
/// point and poles of the closed forms (the four-bar hanging under gravity).
#[test]
fn equilibrium_of_a_loop_on_intermediates_equals_the_closed_forms() {
    let found = |form| {
        let options = eomgen::Options { form, equilibrium: Some(vec![1.2, 0.5, 1.7]), ..Default::default() };
        let d = eomgen::derive(constrained("four_bar"), &options).unwrap_or_else(|e| panic!("{form:?}: {e}"));
        d.equilibrium.expect("an equilibrium")
    };
    let (e, i) = (found(eomgen::Form::Expanded), found(eomgen::Form::Intermediates));
    assert!(e.residual < 1e-9 && i.residual < 1e-9);
    for (x, y) in e.point.iter().zip(&i.point) {
        assert!(close(*x, *y, 1e-9), "point {:?} vs {:?}", e.point, i.point);
    }
    assert!(!e.poles.is_empty());
    assert_eq!(e.poles.len(), i.poles.len());
    for (x, y) in e.poles.iter().zip(&i.poles) {
        assert!(close(x.re, y.re, 1e-7) && close(x.im, y.im, 1e-7), "poles {:?} vs {:?}", e.poles, i.poles);
    }
}

// ---- `"dependent": "auto"` and redundant rows (issue 24, items 2 and 3) ----

/// The example `name` as JSON, edited by `edit`.
fn edited(name: &str, edit: &dyn Fn(&mut serde_json::Value)) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("examples/constrained/{name}.json"));
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    edit(&mut j);
    j.to_string()
}

fn with_dependent(name: &str, dependent: serde_json::Value) -> Model {
    model::from_str(&edited(name, &|j| j["constraints"]["dependent"] = dependent.clone())).unwrap()
}

/// Every acceleration q̈ = T q̈_i + (Ṫ q̇_i + τ̇), q̈_i from the reduced equations.
fn full_accelerations(env: &Env, r: &Reduced) -> DVector<f64> {
    num_m(env, &r.t) * reduced_accelerations(env, r) + num_v(env, &r.bias)
}

/// |det A_d| relative to the size of A's entries at `env`.
fn relative_det(env: &Env, r: &Reduced) -> f64 {
    let a = num_m(env, &r.jacobian);
    let a_d = DMatrix::from_fn(a.nrows(), r.dependent_index.len(), |i, j| a[(i, r.dependent_index[j])]);
    let scale = a.iter().fold(1e-300_f64, |s, x| s.max(x.abs()));
    a_d.determinant().abs() / scale.powi(a.nrows() as i32)
}

/// `"dependent": "auto"` picks names that make A_d regular and give every coordinate
/// the accelerations of the hand-named models (the example's names and, for the loops,
/// another regular choice), at random states on the constraints.
#[test]
fn auto_dependents_reproduce_the_named_reductions() {
    /// The example, the names `"auto"` picks, another regular choice, a point on Φ = 0.
    type Case<'a> = (&'a str, &'a [&'a str], &'a [&'a str], &'a [f64]);
    let cases: [Case; 4] = [
        ("four_bar", &["theta3", "theta4"], &["theta2", "theta4"], &[1.0, 0.4, 1.5]),
        ("slider_crank", &["psi", "s"], &["phi", "psi"], &[1.0, 0.3, 0.35]),
        ("rolling_disc", &["x_dot", "y_dot"], &["x_dot", "q3_dot"], &[0.1, -0.2, 0.3, 0.2, 0.5]),
        ("rolling_wheel", &["x_dot", "y_dot"], &["x_dot", "y_dot"], &[0.1, -0.2, 0.3, 0.4]),
    ];
    let mut rng = Rng::new(24);
    for (name, chosen, other, q0) in cases {
        let auto = derive(with_dependent(name, serde_json::json!("auto")));
        let ra = reduced(&auto);
        assert_eq!(ra.dependent, chosen, "{name}");
        assert!(ra.choice.is_some(), "{name}");
        let named = derive(constrained(name));
        let mut other_model = with_dependent(name, serde_json::json!(other));
        other_model.linearize = None;
        let other = derive(other_model);
        let mut checked = 0;
        for _ in 0..20 {
            let Some(mut env) = random_consistent(&named.model, reduced(&named), q0, 0.3, &mut rng) else { continue };
            for u in &named.model.inputs {
                env.set(u, rng.uniform(-1.0, 1.0));
            }
            assert!(relative_det(&env, ra) > 1e-3, "{name}: A_d of the chosen names is singular");
            let expected = full_accelerations(&env, reduced(&named));
            for (what, r) in [("auto", ra), ("other names", reduced(&other))] {
                let got = full_accelerations(&env, r);
                for (x, y) in got.iter().zip(expected.iter()) {
                    assert!(close(*x, *y, 1e-9), "{name} ({what}): q̈ {got} vs {expected}");
                }
            }
            checked += 1;
            if checked == 3 {
                break;
            }
        }
        assert_eq!(checked, 3, "{name}: consistent states");
    }
}

/// Both routes choose the same names and reduce alike (the four-bar, chosen at a sample
/// state: A vanishes in one row at q = 0; the slider-crank at its reference).
#[test]
fn auto_dependents_on_intermediates_equal_the_closed_forms() {
    for (name, q0) in [("four_bar", vec![]), ("slider_crank", vec![1.047, 0.3, 0.35])] {
        let m = with_dependent(name, serde_json::json!("auto"));
        let tape =
            eomgen::derive(m.clone(), &eomgen::Options { form: eomgen::Form::Intermediates, ..Default::default() })
                .unwrap_or_else(|e| panic!("{e}"));
        let expanded = derive(m.clone());
        assert_eq!(reduced(&tape).dependent, reduced(&expanded).dependent, "{name}");
        assert_eq!(reduced(&tape).choice, reduced(&expanded).choice, "{name}");
        both_routes_agree(&m, &q0, name);
    }
    let m = with_dependent("slider_crank", serde_json::json!("auto"));
    assert_eq!(reduced(&derive(m)).choice.as_deref(), Some("the linearization reference"));
    // A `rolling` wheel whose contact row holds identically: one dependent fewer, and
    // the motion of the string form (T compared: the same names) on both routes.
    let wheel = restated(
        "rolling_wheel",
        serde_json::json!({}),
        serde_json::json!({"rolling": [{"body": "wheel", "axis": "y", "radius": "R"}], "dependent": "auto"}),
    );
    same_constrained_motion(&constrained("rolling_wheel"), &wheel, &[0.1, -0.2, 0.3, 0.4]);
}

/// Composition: the four-bar with `"auto"` simulates along the hand-named model's
/// trajectory and `--equilibrium` finds its point.
#[test]
fn auto_dependents_through_simulate_and_equilibrium() {
    use eomgen::simulate;
    let auto = with_dependent("four_bar", serde_json::json!("auto"));
    let run = |m: Model| {
        let d = derive(m);
        let text = r#"{"theta2": 1.0, "theta3": 0.5, "theta4": 1.5, "theta2_dot": 3.0}"#;
        let (z, given) = simulate::parse_initial_given(&d.model, Some(text)).unwrap();
        let (z0, _) = simulate::consistent_initial(&d, &z, &given).unwrap();
        let o = simulate::Options { t_end: 0.2, dt_out: 0.1, rtol: 1e-11, atol: 1e-12, initial: z0, inputs: vec![] };
        simulate::run(&d, &o, &mut |_| {}).unwrap().states
    };
    let (a, b) = (run(auto.clone()), run(constrained("four_bar")));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
        assert!(close(*x, *y, 1e-8), "simulate: {a:?} vs {b:?}");
    }
    let found = |m: Model| {
        let options = eomgen::Options { equilibrium: Some(vec![1.2, 0.5, 1.7]), ..Default::default() };
        eomgen::derive(m, &options).unwrap_or_else(|e| panic!("{e}")).equilibrium.expect("an equilibrium")
    };
    let (e, n) = (found(auto), found(constrained("four_bar")));
    assert!(e.residual < 1e-9);
    for (x, y) in e.point.iter().zip(&n.point) {
        assert!(close(*x, *y, 1e-9), "equilibrium {:?} vs {:?}", e.point, n.point);
    }
}

/// The error of a model on both routes (the same text).
fn error_on_both_routes(m: &Model) -> String {
    let on = |form| match eomgen::derive(m.clone(), &eomgen::Options { form, ..Default::default() }) {
        Ok(_) => panic!("the model was accepted ({form:?})"),
        Err(e) => e.to_string(),
    };
    let e = on(eomgen::Form::Expanded);
    assert_eq!(e, on(eomgen::Form::Intermediates));
    e
}

/// Rows that are combinations of others on Φ = 0 are named, with the rows they combine:
/// a duplicated loop row, a coincidence restated in a rotated frame (a combination on
/// Φ = 0 only), a no-slip row restated as a string, and (names given) a holonomic row
/// that a nonholonomic one repeats.
#[test]
fn redundant_rows_are_named_with_their_combination() {
    let duplicated = model::from_str(&edited("four_bar", &|j| {
        let row = j["constraints"]["holonomic"][0].clone();
        j["constraints"]["holonomic"].as_array_mut().unwrap().push(row);
        j["constraints"]["dependent"] = serde_json::json!("auto");
    }))
    .unwrap();
    assert_eq!(
        error_on_both_routes(&duplicated),
        "model `four_bar` is inconsistent:\n- `constraints`: the row `constraints.holonomic[2]` is a combination of \
         `constraints.holonomic[0]` at every sample state on Φ = 0 (the constraint Jacobian has rank 2 for 3 rows): \
         the rows are redundant\n   hint: remove one of them: a redundant row constrains nothing more (name one \
         dependent fewer)"
    );
    // Named by hand (every coordinate, as the count asks): the same error, not "every
    // velocity is dependent".
    let mut named = duplicated.clone();
    named.constraints.as_mut().unwrap().auto = false;
    named.constraints.as_mut().unwrap().dependent = vec!["theta2".into(), "theta3".into(), "theta4".into()];
    assert_eq!(error_on_both_routes(&named), error_on_both_routes(&duplicated));
    let e = error(&plane(r#"{"holonomic": ["x - l", "y"], "dependent": ["x", "y"]}"#, ""));
    assert!(e.contains("`constraints.dependent`: every velocity is dependent: no independent one is left"), "{e}");
    let rotated = restated(
        "four_bar",
        serde_json::json!({
            "coupler_end": {"from": "coupler", "in": "coupler", "offset": ["l3/2", "0", "0"]},
            "rocker_end": {"from": "rocker", "in": "rocker", "offset": ["l4/2", "0", "0"]}
        }),
        serde_json::json!({"coincide": [
            {"a": "coupler_end", "b": "rocker_end", "components": ["x", "y"]},
            {"a": "coupler_end", "b": "rocker_end", "in": "crank", "components": ["y"]}
        ], "dependent": "auto"}),
    );
    let e = error_on_both_routes(&rotated);
    assert!(
        e.contains(
            "- `constraints`: the row `constraints.coincide[1]` component `y` is a combination of \
             `constraints.coincide[0]` component `x`, `constraints.coincide[0]` component `y` at every sample state"
        ),
        "{e}"
    );
    let wheel = restated(
        "rolling_wheel",
        serde_json::json!({}),
        serde_json::json!({"nonholonomic": ["x_dot + R*beta_dot*cos(gamma)"],
                           "rolling": [{"body": "wheel", "axis": "y", "radius": "R"}], "dependent": "auto"}),
    );
    let e = error_on_both_routes(&wheel);
    assert!(
        e.contains(
            "the row `constraints.rolling[0]` (no slip along t2) is a combination of `constraints.nonholonomic[0]`, \
             `constraints.rolling[0]` (no slip along t1) at every sample state on Φ = 0 (the constraint Jacobian has \
             rank 2 for 3 rows)"
        ),
        "{e}"
    );
    let space = |constraints: &str| {
        common::model(&format!(
            r#"{{"name": "p", "coordinates": ["x", "y", "z"], "parameters": {{"m": 1, "l": 1}},
                "bodies": [{{"name": "b", "mass": "m", "position": ["x", "y", "z"]}}], "constraints": {constraints}}}"#
        ))
    };
    let e = error_on_both_routes(&space(
        r#"{"holonomic": ["x - y"], "nonholonomic": ["l*x_dot - l*y_dot"], "dependent": ["x", "z_dot"]}"#,
    ));
    assert!(e.contains("the row `constraints.nonholonomic[0]` is a combination of `constraints.holonomic[0]`"), "{e}");
    // A regular A whose chosen A_d is singular keeps its own error.
    let e = error_on_both_routes(&space(r#"{"holonomic": ["x - y"], "dependent": ["z"]}"#));
    assert!(e.contains("the constraint Jacobian with respect to `z` is singular for every state"), "{e}");
}

#[test]
fn dependent_must_be_auto_or_a_list() {
    let hint = "   hint: write \"auto\" (eomgen picks the dependent names) or a list such as [\"q3\", \"x_dot\"]";
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": "automatic"}"#, "")),
        format!(
            "`<input>` is not a valid eomgen/1 model (1 problem):\n- `constraints.dependent`: `automatic` is neither \
             \"auto\" nor a list of names\n{hint}"
        )
    );
    assert_eq!(
        error(&plane(r#"{"holonomic": ["x^2 + y^2 - l^2"], "dependent": 2}"#, "")),
        format!(
            "`<input>` is not a valid eomgen/1 model (1 problem):\n- `constraints.dependent`: expected a list of names \
             or \"auto\", found a number\n{hint}"
        )
    );
    // As many independent rows as coordinates leave nothing to move.
    let e = error(&plane(r#"{"holonomic": ["x - l", "y"], "dependent": "auto"}"#, ""));
    assert!(e.contains("`constraints.dependent`: the 2 constraint rows leave no independent velocity"), "{e}");
}

/// SymPy's rolling disc with `rolling` and its contact point named `cP` (issue 24):
/// a force [Fx, Fy, Fz] at cP and a frame of interest there.
fn disc_with_contact(force_at: serde_json::Value, wheel_point: Option<[f64; 3]>) -> Model {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/constrained/rolling_disc.json");
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    j["inputs"] = serde_json::json!(["Fx", "Fy", "Fz"]);
    j["constraints"] = serde_json::json!({
        "rolling": [{"body": "disc", "axis": "y", "radius": "r", "contact": "cP"}], "dependent": ["x_dot", "y_dot"]
    });
    j["frames_of_interest"] = serde_json::json!({"ground": {"frame": "L", "point": "cP"}});
    if let Some(o) = wheel_point {
        let offset: Vec<String> = o.iter().map(|x| format!("{x:.17e}")).collect();
        j["points"]["fixed_in_disc"] = serde_json::json!({"from": "disc", "in": "R", "offset": offset});
    }
    j["forces"] = serde_json::json!([{"force": ["Fx", "Fy", "Fz"], "point": force_at}]);
    model::from_str(&j.to_string()).unwrap_or_else(|e| panic!("{e}"))
}

/// R = z(q1) x(q2) y(q3) of the disc, A_IR, by hand.
fn disc_rotation(q1: f64, q2: f64, q3: f64) -> nalgebra::Matrix3<f64> {
    use nalgebra::{Rotation3, Vector3};
    let z = Rotation3::from_axis_angle(&Vector3::z_axis(), q1);
    let x = Rotation3::from_axis_angle(&Vector3::x_axis(), q2);
    let y = Rotation3::from_axis_angle(&Vector3::y_axis(), q3);
    (z * x * y).into_inner()
}

/// The contact point of a `rolling` wheel is a point of the model: on SymPy's rolling
/// disc it is (x, y, 0) at every state (the disc is placed from it by hand), on both
/// routes; a force there does the virtual work of the disc's material point at the
/// contact (v_S + ω × (P − S)), not of the moving contact point: its generalized forces
/// equal those of the same force at a point fixed in the disc that is at the contact at
/// that state (placed by hand from the description's r_S and A_IR).
#[test]
fn the_contact_point_is_a_point_of_the_model_and_forces_act_on_the_wheel_there() {
    use eomgen::evaluator::Evaluator;
    let mut rng = Rng::new(24);
    for _ in 0..3 {
        let (x, y, q1, q2, q3) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.2, 1.2),
            rng.uniform(-3.0, 3.0),
        );
        let r = 0.5;
        let centre = nalgebra::Vector3::new(x + r * q1.sin() * q2.sin(), y - r * q1.cos() * q2.sin(), r * q2.cos());
        let arm = disc_rotation(q1, q2, q3).transpose() * (nalgebra::Vector3::new(x, y, 0.0) - centre);
        let fixed = eomgen::derive(
            disc_with_contact(serde_json::json!("fixed_in_disc"), Some([arm[0], arm[1], arm[2]])),
            &Default::default(),
        )
        .unwrap();
        let expected = Evaluator::new(&fixed, &fixed.eom.q).unwrap();
        for form in [eomgen::Form::Expanded, eomgen::Form::Intermediates] {
            let d = eomgen::derive(
                disc_with_contact(serde_json::json!("cP"), None),
                &eomgen::Options { form, ..Default::default() },
            )
            .unwrap();
            let foi = &d.kinematics.frames_of_interest[0];
            let mut outputs: Vec<Atom> = foi.position.to_vec();
            outputs.extend(d.eom.q.iter().cloned());
            let got = Evaluator::new(&d, &outputs).unwrap();
            let layout = &got.layout;
            let mut slots = layout.defaults(&d.model);
            for (i, v) in [x, y, q1, q2, q3].into_iter().enumerate() {
                slots[layout.q(i)] = v;
                slots[layout.qd(i)] = rng.uniform(-1.0, 1.0);
            }
            for k in 0..3 {
                slots[layout.u(k)] = rng.uniform(-2.0, 2.0);
            }
            let v = got.values(&slots);
            for (k, want) in [x, y, 0.0].into_iter().enumerate() {
                assert!(close(v[k], want, 1e-12), "{form:?}: contact component {k}: {} against {want}", v[k]);
            }
            let q = expected.values(&slots);
            for (k, (a, b)) in v[3..].iter().zip(&q).enumerate() {
                assert!(
                    close(*a, *b, 1e-12),
                    "{form:?}: Q[{k}] with the force at cP {a}, at the disc's point there {b}"
                );
            }
        }
    }
}

/// What reads the contact point's own velocity is refused, each at its field.
#[test]
fn contact_point_errors_name_their_fields() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/constrained/rolling_disc.json");
    let base: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let with = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut j = base.clone();
        j["constraints"] = serde_json::json!({
            "rolling": [{"body": "disc", "axis": "y", "radius": "r", "contact": "cP"}], "dependent": ["x_dot", "y_dot"]
        });
        edit(&mut j);
        model::from_str(&j.to_string()).map(|_| ()).unwrap_err().to_string()
    };
    let e = with(&|j| j["constraints"]["rolling"][0]["contact"] = serde_json::json!("contact"));
    assert!(e.contains("`constraints.rolling[0].contact`: the contact point `contact` is named like a point"), "{e}");
    let e = with(&|j| j["constraints"]["rolling"][0]["contact"] = serde_json::json!("disc"));
    assert!(e.contains("`constraints.rolling[0].contact`: the contact point `disc` is named like a body"), "{e}");
    let e = with(&|j| {
        j["constraints"]["velocity"] = serde_json::json!([{"point": "cP", "direction": ["1", "0", "0"]}]);
        j["constraints"]["dependent"] = serde_json::json!(["x_dot", "y_dot", "q1_dot"]);
    });
    assert!(e.contains("`constraints.velocity[0].point`: `cP` is the contact point of a rolling wheel"), "{e}");
    let e = with(&|j| {
        j["frames_of_interest"] =
            serde_json::json!({"ground": {"frame": "L", "point": "cP", "wrench": ["1", "0", "0", "0", "0", "0"]}})
    });
    assert!(e.contains("`frames_of_interest.ground.wrench`: a wrench at the contact point `cP`"), "{e}");
    let e = with(&|j| j["points"]["above"] = serde_json::json!({"from": "cP", "offset": ["0", "0", "1"]}));
    assert!(
        e.contains(
            "`points.above.from`: `cP` is the contact point of a rolling wheel, which no position is placed from"
        ),
        "{e}"
    );
}

/// Issue 24's gap: with nonholonomic rows the tangent W = −Φ_{q,d}⁻¹ Φ_{q,s} at the
/// reference came by adj/det; beyond two holonomic dependent coordinates it is
/// eliminated on named entries. A Chaplygin sleigh (knife edge) carrying three sliders
/// held by three coupled holonomic rows, linearized at rest: the linear model on
/// intermediates equals the expanded route's (adj/det) in value.
#[test]
fn a_tangent_beyond_two_dependent_coordinates_is_eliminated_on_entries() {
    let m = common::model(
        r#"{"name": "sleigh_with_sliders", "coordinates": ["x", "y", "th", "a", "b", "c"],
            "parameters": {"m": 2.0, "J": 0.3, "L": 0.4, "k": 1.5, "ma": 0.7, "mb": 0.5, "mc": 0.9,
                           "p1": 0.3, "p2": 0.2, "p3": 0.1},
            "inputs": ["F"],
            "frames": {"K": {"rotation": [["z", "th"]]}},
            "points": {"edge": {"from": "body", "in": "K", "offset": ["L", "0", "0"]}},
            "bodies": [{"name": "body", "mass": "m", "position": ["x", "y", "0"], "frame": "K",
                        "inertia": [["J", "0", "0"], ["0", "J", "0"], ["0", "0", "J"]]},
                       {"name": "pa", "mass": "ma", "position": ["a", "0", "1"]},
                       {"name": "pb", "mass": "mb", "position": ["0", "b", "1"]},
                       {"name": "pc", "mass": "mc", "position": ["c", "c", "2"]}],
            "potential": ["1/2*k*(x^2 + 2*y^2 + 3*th^2 + a^2 + b^2 + c^2)"],
            "forces": [{"force": ["F*cos(th)", "F*sin(th)", "0"], "body": "body"}],
            "constraints": {"holonomic": ["a + p1*sin(b) - x", "b + p2*sin(c) - y", "c + p3*sin(a) - th"],
                            "velocity": [{"point": "edge", "direction": ["0", "1", "0"], "in": "K"}],
                            "dependent": ["a", "b", "c", "y_dot"]},
            "linearize": {"point": {"x": "0", "y": "0", "th": "0", "a": "0", "b": "0", "c": "0"}}}"#,
    );
    let d = eomgen::derive(m.clone(), &eomgen::Options { form: eomgen::Form::Intermediates, ..Default::default() })
        .unwrap();
    let w = &d.linearized.as_ref().unwrap().constrained.as_ref().unwrap().tangent;
    let named = |x: &Atom| d.intermediates.iter().any(|(n, _)| cas::contains(x, n));
    assert!(w.iter().flatten().any(named), "W is written in named entries");
    both_routes_agree_to(&m, &[0.1, 0.05, 0.2, 0.0, 0.0, 0.0], "sleigh with sliders", 1e-10);
}
