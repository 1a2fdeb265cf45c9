//! Properties on randomly generated mechanisms (tests/common/mechanisms.rs: relative
//! joints, parent-chained frames, rheonomic terms, inputs, follower forces, moments in
//! body and inertial components, non-zero and time-varying references), at random
//! parameter values and states. For every one:
//! - M symmetric (on the textbook M = ∂²T/∂q̇², which is not symmetric by construction)
//!   and positive definite; Lagrange = Newton–Euler projection = textbook route;
//! - the energy balance;
//! - Q = the virtual work F·δr + M·δθ, with δr and δθ (the axial vector of δA Aᵀ) by
//!   finite differences of the model's positions and of A_IK;
//! - v, J_rq, ∂r/∂t, a, ω, Kω, ∂ω/∂q̇ and ω̇ against finite differences of r, A and ω;
//! - the linear model (reference, residual, M C G K N F, A, B) against finite
//!   differences of Φ = M q̈ + h − Q at the reference.
//!
//! `EOMGEN_SEED` and `EOMGEN_CASES` choose the mechanisms (default seed 2024, 100 cases);
//! a failure prints the seed, the case and the model.
mod common;

use common::mechanisms;
use common::*;
use eomgen::eval::Env;
use eomgen::expr::Expr;
use eomgen::kinematics::dot;
use eomgen::model::placement::Placement;
use eomgen::model::{Application, Model};
use eomgen::{cas, energy, kinematics, lagrange, Options};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use symbolica::atom::Atom;

/// Tolerances, per entry (see `common::close`).
const EXACT: f64 = 1e-11;
const ENERGY: f64 = 1e-9;
const FD: f64 = 1e-6;

fn ex(a: &Atom) -> Expr {
    cas::to_expr(a)
}

fn mat_ex(m: &[Vec<Atom>]) -> Vec<Vec<Expr>> {
    m.iter().map(|r| r.iter().map(ex).collect()).collect()
}

fn vec_ex(v: &[Atom]) -> Vec<Expr> {
    v.iter().map(ex).collect()
}

fn mass(env: &Env, m: &[Vec<Expr>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m.first().map_or(0, Vec::len), |i, j| value(&m[i][j], env))
}

fn vector(env: &Env, v: &[Expr]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| value(x, env)))
}

fn v3(env: &Env, v: &[Expr]) -> Vector3<f64> {
    Vector3::new(value(&v[0], env), value(&v[1], env), value(&v[2], env))
}

fn m3(env: &Env, a: &[[Expr; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| value(&a[i][j], env))
}

/// The axial vector of the skew part of S.
fn axial(s: &Matrix3<f64>) -> Vector3<f64> {
    let w = (s - s.transpose()) / 2.0;
    Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
}

#[track_caller]
fn entries(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(a.shape(), b.shape(), "{what}: shape");
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert_close(a[(i, j)], b[(i, j)], tol, &format!("{what} [{i}][{j}]\n{a}\n{b}"));
        }
    }
}

#[track_caller]
fn entries_v(a: &DVector<f64>, b: &DVector<f64>, tol: f64, what: &str) {
    for i in 0..a.len() {
        assert_close(a[i], b[i], tol, &format!("{what} [{i}]\n{a}\n{b}"));
    }
}

#[track_caller]
fn entries3(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64, what: &str) {
    for i in 0..3 {
        assert_close(a[i], b[i], tol, &format!("{what} [{i}]: {a:?} vs {b:?}"));
    }
}

/// Positions of placements computed here, numerically: r = r_from + A_IK(in) · offset,
/// with A_IK of the kinematics stage (itself checked against ω and the formulas), not
/// the model's own flattening of placements.
struct Placed {
    frames: Vec<[[Expr; 3]; 3]>,
}

impl Placed {
    fn new(k: &kinematics::Kinematics) -> Placed {
        Placed { frames: k.frames.iter().map(|r| r.a_ik.clone().map(|row| row.map(|x| ex(&x)))).collect() }
    }

    fn at(&self, m: &Model, p: &Placement, env: &Env) -> Vector3<f64> {
        let offset = v3(env, &p.offset);
        let offset = match p.frame {
            Some(f) => m3(env, &self.frames[f]) * offset,
            None => offset,
        };
        match p.from {
            Some(site) => self.at(m, m.site_placement(site), env) + offset,
            None => offset,
        }
    }
}

/// The state moved along its own trajectory by τ: q + q̇τ + q̈τ²/2, q̇ + q̈τ, t + τ.
fn along(m: &Model, env: &Env, tau: f64) -> Env {
    let mut e = env.clone();
    for q in &m.coordinates {
        let (x, v, a) =
            (env.get(q).unwrap(), env.get(&Model::velocity(q)).unwrap(), env.get(&Model::acceleration(q)).unwrap());
        e.set(q, x + v * tau + a * tau * tau / 2.0);
        e.set(&Model::velocity(q), v + a * tau);
    }
    e.set(&m.time, env.get(&m.time).unwrap() + tau);
    e
}

fn shifted(env: &Env, var: &str, h: f64) -> Env {
    let mut e = env.clone();
    e.set(var, env.get(var).unwrap() + h);
    e
}

/// Q against the virtual work of the model's forces, moments and generalized forces:
/// Q_k δq_k = Σ F·δr + Σ M·δθ + Q_direct,k δq_k, where δr and δθ (the axial vector of
/// δA Aᵀ) come from central differences of the model's positions and of A_IK.
fn virtual_work(m: &Model, pl: &Placed, a_ik: &[Option<[[Expr; 3]; 3]>], q: &[Expr], env: &Env) {
    let h = 1e-5;
    for (k, qk) in m.coordinates.iter().enumerate() {
        let (plus, minus) = (shifted(env, qk, h), shifted(env, qk, -h));
        let mut work = 0.0;
        for f in &m.forces {
            let r = match &f.at {
                Application::Body(b) => &m.bodies[*b].position,
                Application::Point(p) => p,
            };
            let dr = (pl.at(m, r, &plus) - pl.at(m, r, &minus)) / (2.0 * h);
            work += v3(env, &f.force).dot(&dr);
        }
        for mo in &m.moments {
            let a = a_ik[mo.body].as_ref().expect("a moment acts on a rigid body");
            let da = (m3(&plus, a) - m3(&minus, a)) / (2.0 * h);
            let a0 = m3(env, a);
            let dtheta = axial(&(da * a0.transpose()));
            let moment = if mo.body_components { a0 * v3(env, &mo.moment) } else { v3(env, &mo.moment) };
            work += moment.dot(&dtheta);
        }
        if let Some(g) = &m.generalized_forces {
            work += value(&g[k], env);
        }
        assert_close(value(&q[k], env), work, FD, &format!("Q[{k}] = virtual work / δq_{k}"));
    }
}

/// Velocities, Jacobians and accelerations of every body against finite differences.
fn kinematics_by_differences(m: &Model, k: &kinematics::Kinematics, pl: &Placed, env: &Env) {
    let h = 1e-5;
    let qd: Vec<String> = m.coordinates.iter().map(|q| Model::velocity(q)).collect();
    for (b, bk) in m.bodies.iter().zip(&k.bodies) {
        let name = &b.name;
        let position = |e: &Env| pl.at(m, &b.position, e);
        let p = &bk.point;
        entries3(&v3(env, &vec_ex(&p.position)), &position(env), EXACT, &format!("{name}: r = r_from + A_IK offset"));
        let (vel, acc, jt) = (vec_ex(&p.velocity), vec_ex(&p.acceleration), vec_ex(&p.jacobian_t));
        let jac = mat_ex(&p.jacobian);
        let (fwd, back) = (along(m, env, h), along(m, env, -h));
        let v_fd = (position(&fwd) - position(&back)) / (2.0 * h);
        entries3(&v3(env, &vel), &v_fd, FD, &format!("{name}: v = dr/dt"));
        let a_fd = (v3(&fwd, &vel) - v3(&back, &vel)) / (2.0 * h);
        entries3(&v3(env, &acc), &a_fd, FD, &format!("{name}: a = dv/dt"));
        let (tp, tm) = (shifted(env, &m.time, h), shifted(env, &m.time, -h));
        let jt_fd = (position(&tp) - position(&tm)) / (2.0 * h);
        entries3(&v3(env, &jt), &jt_fd, FD, &format!("{name}: ∂r/∂t"));
        for (j, q) in m.coordinates.iter().enumerate() {
            let (a, c) = (shifted(env, q, h), shifted(env, q, -h));
            let col = (position(&a) - position(&c)) / (2.0 * h);
            let lib = Vector3::new(value(&jac[0][j], env), value(&jac[1][j], env), value(&jac[2][j], env));
            entries3(&lib, &col, FD, &format!("{name}: J_rq column {j}"));
        }
        let Some(r) = &bk.rotation else { continue };
        let a_ik: [[Expr; 3]; 3] = r.a_ik.clone().map(|row| row.map(|x| ex(&x)));
        let (w, wk, alpha) = (vec_ex(&r.omega), vec_ex(&r.omega_body), vec_ex(&r.angular_acceleration));
        let (jr, jrk) = (mat_ex(&r.jacobian), mat_ex(&r.jacobian_body));
        // I ω̃ = Ȧ_IK A_KI along the trajectory.
        let omega_fd = |e: &Env| -> Vector3<f64> {
            let (f, b) = (along(m, e, h), along(m, e, -h));
            axial(&((m3(&f, &a_ik) - m3(&b, &a_ik)) / (2.0 * h) * m3(e, &a_ik).transpose()))
        };
        let a0 = m3(env, &a_ik);
        let w_fd = omega_fd(env);
        entries3(&v3(env, &w), &w_fd, FD, &format!("{name}: Iω = axial(Ȧ Aᵀ)"));
        entries3(&v3(env, &wk), &(a0.transpose() * w_fd), FD, &format!("{name}: Kω = A_KI Iω"));
        // ω is affine in q̇: its q̇-Jacobian is the difference of ω at q̇ ± e_j.
        for (j, v) in qd.iter().enumerate() {
            let dw = (omega_fd(&shifted(env, v, 0.5)) - omega_fd(&shifted(env, v, -0.5))) / 1.0;
            let lib = Vector3::new(value(&jr[0][j], env), value(&jr[1][j], env), value(&jr[2][j], env));
            entries3(&lib, &dw, FD, &format!("{name}: rotation_jacobian column {j}"));
            let libk = Vector3::new(value(&jrk[0][j], env), value(&jrk[1][j], env), value(&jrk[2][j], env));
            entries3(&libk, &(a0.transpose() * dw), FD, &format!("{name}: rotation_jacobian_body column {j}"));
        }
        let alpha_fd = (v3(&fwd, &w) - v3(&back, &w)) / (2.0 * h);
        entries3(&v3(env, &alpha), &alpha_fd, FD, &format!("{name}: angular_acceleration = dω/dt"));
    }
}

fn check(m: &Model) {
    let k = kinematics::derive(m);
    let e = energy::derive(m, &k);
    let eom = lagrange::derive(m, &k, &e);
    let proj = lagrange::project(m, &k, &e);
    let book = lagrange_from_t(&k, &e);
    let s = &k.symbols;
    let qd = s.qd_atoms();
    let pt: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.kinetic, v)).collect();
    let jacobi = dot(&qd, &pt) - &e.kinetic + &e.potential;
    let de = ex(&s.dt(&jacobi));
    let dd: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.dissipation, v)).collect();
    let power = ex(&(dot(&eom.q, &qd) - dot(&qd, &dd) - cas::d(&(&e.kinetic - &e.potential), &s.t)));
    let (ml, hl_, ql) = (mat_ex(&eom.mass_matrix), vec_ex(&eom.h), vec_ex(&eom.q));
    let (mp, hp_) = (mat_ex(&proj.mass_matrix), vec_ex(&proj.h));
    let (mb, hb_) = (mat_ex(&book.mass_matrix), vec_ex(&book.h));
    let a_ik: Vec<Option<[[Expr; 3]; 3]>> =
        k.bodies.iter().map(|b| b.rotation.as_ref().map(|r| r.a_ik.clone().map(|row| row.map(|x| ex(&x))))).collect();
    let placed = Placed::new(&k);
    let mut rng = Rng::new(99);
    for _ in 0..4 {
        let mut env = random_state(m, &mut rng);
        random_parameters(m, &mut env, &mut rng);
        let mm = mass(&env, &ml);
        let mbk = mass(&env, &mb);
        entries(&mbk, &mbk.transpose(), EXACT, "∂²T/∂q̇² symmetric");
        assert!(mm.clone().cholesky().is_some(), "M positive definite\n{mm}");
        entries(&mm, &mass(&env, &mp), EXACT, "M Lagrange = projection");
        entries(&mm, &mbk, EXACT, "M = ∂²T/∂q̇²");
        let hl = vector(&env, &hl_);
        entries_v(&hl, &vector(&env, &hp_), EXACT, "h Lagrange = projection");
        entries_v(&hl, &vector(&env, &hb_), EXACT, "h = textbook Lagrange");
        virtual_work(m, &placed, &a_ik, &ql, &env);
        kinematics_by_differences(m, &k, &placed, &env);
        let qdd = mm.lu().solve(&(vector(&env, &ql) - hl)).unwrap();
        for (q, a) in m.coordinates.iter().zip(qdd.iter()) {
            env.set(&Model::acceleration(q), *a);
        }
        assert_close(value(&de, &env), value(&power, &env), ENERGY, "energy balance");
    }
    linear_model(m, &ml, &hl_, &ql, &mut rng);
}

/// The linear model against finite differences of Φ = M q̈ + h − Q at the reference
/// q_r(t₀), q̇_r, q̈_r, u_r, at random parameters and a random time t₀.
fn linear_model(m: &Model, ml: &[Vec<Expr>], hl: &[Expr], ql: &[Expr], rng: &mut Rng) {
    let d = eomgen::derive(m.clone(), &Options::default()).unwrap();
    let l = d.linearized.as_ref().unwrap();
    let lin = m.linearize.as_ref().unwrap();
    let f = m.dof();
    let mut env = Env::defaults(m);
    random_parameters(m, &mut env, rng);
    env.set(&m.time, rng.uniform(0.0, 1.0));
    for (i, q) in m.coordinates.iter().enumerate() {
        let r = cas::to_atom(&lin.point[i]);
        let rd = cas::d(&r, &m.time);
        let rdd = cas::d(&rd, &m.time);
        env.set(q, value(&lin.point[i], &env));
        env.set(&Model::velocity(q), env.num(&rd));
        env.set(&Model::acceleration(q), env.num(&rdd));
        assert_close(env.num(&l.reference[i]), env.get(q).unwrap(), EXACT, "reference");
    }
    for (i, u) in m.inputs.iter().enumerate() {
        env.set(u, value(&lin.inputs[i], &env));
        assert_close(env.num(&l.reference_inputs[i]), env.get(u).unwrap(), EXACT, "reference_inputs");
    }
    let phi = |env: &Env| -> DVector<f64> {
        let qdd = DVector::from_iterator(f, m.coordinates.iter().map(|q| env.get(&Model::acceleration(q)).unwrap()));
        mass(env, ml) * qdd + vector(env, hl) - vector(env, ql)
    };
    let num = |x: &[Vec<Atom>]| DMatrix::from_fn(x.len(), x.first().map_or(0, Vec::len), |i, j| env.num(&x[i][j]));
    let residual = DVector::from_iterator(f, l.residual.iter().map(|x| env.num(x)));
    entries_v(&residual, &phi(&env), EXACT, "residual = Φ at the reference");
    let h = 1e-6;
    let diff = |var: &str| (phi(&shifted(&env, var, h)) - phi(&shifted(&env, var, -h))) / (2.0 * h);
    let (mut kn, mut cg) = (DMatrix::zeros(f, f), DMatrix::zeros(f, f));
    for (j, q) in m.coordinates.iter().enumerate() {
        kn.set_column(j, &diff(q));
        cg.set_column(j, &diff(&Model::velocity(q)));
    }
    let (mm, c, g, kk, n, ff) = (num(&l.m), num(&l.c), num(&l.g), num(&l.k), num(&l.n), num(&l.f));
    entries(&mm, &mass(&env, ml), EXACT, "linear M = M(q_r)");
    entries(&(&kk + &n), &kn, FD, "K + N = ∂Φ/∂q");
    entries(&(&c + &g), &cg, FD, "C + G = ∂Φ/∂q̇");
    entries(&c, &c.transpose(), EXACT, "C symmetric");
    entries(&kk, &kk.transpose(), EXACT, "K symmetric");
    entries(&g, &(-g.transpose()), EXACT, "G skew");
    entries(&n, &(-n.transpose()), EXACT, "N skew");
    let fd_f = if m.inputs.is_empty() {
        DMatrix::identity(f, f)
    } else {
        let mut x = DMatrix::zeros(f, m.inputs.len());
        for (j, u) in m.inputs.iter().enumerate() {
            x.set_column(j, &-diff(u));
        }
        x
    };
    entries(&ff, &fd_f, FD, "F = ∂Q/∂u");
    // A = [0 E; −M⁻¹(K+N) −M⁻¹(C+G)], B = [0; M⁻¹F] from the differences.
    let minv = mm.clone().try_inverse().unwrap();
    let mut a = DMatrix::zeros(2 * f, 2 * f);
    a.view_mut((0, f), (f, f)).copy_from(&DMatrix::identity(f, f));
    a.view_mut((f, 0), (f, f)).copy_from(&(-&minv * &kn));
    a.view_mut((f, f), (f, f)).copy_from(&(-&minv * &cg));
    let mut b = DMatrix::zeros(2 * f, fd_f.ncols());
    b.view_mut((f, 0), (f, fd_f.ncols())).copy_from(&(&minv * &fd_f));
    // (The symbolic A and B are left out when M⁻¹ is too long to print.)
    if let (Some(la), Some(lb)) = (&l.a, &l.b) {
        entries(&num(la), &a, FD, "A");
        entries(&num(lb), &b, FD, "B");
    }
}

#[test]
fn random_mechanisms_satisfy_the_mechanics() {
    mechanisms::for_each(mechanisms::seed(2024), mechanisms::cases(100), &mut check);
}

#[test]
fn the_random_mechanisms_have_every_kind_of_feature() {
    let seed = mechanisms::seed(2024);
    for (kind, n) in mechanisms::coverage(seed, mechanisms::cases(100)) {
        assert!(n > 0, "no mechanism with a {kind} (seed {seed})");
    }
}
