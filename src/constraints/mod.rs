//! Holonomic and nonholonomic constraints (notes 2.2.8): the velocity transform, the
//! reduced equations of motion and the constraint forces.
//!
//! All constraints are taken in velocity form A(q, t) q̇ + a(q, t) = 0: a holonomic
//! Φ(q, t) = 0 contributes the row Φ_q and a = Φ_t (its time derivative), a
//! nonholonomic Ψ(q, q̇, t) = 0, linear in q̇, the row Ψ_q̇ and a = Ψ at q̇ = 0. With the
//! columns of the dependent velocities A_d (square, regular) and the others A_i,
//! q̇_d = −A_d⁻¹ (A_i q̇_i + a), that is q̇ = T q̇_i + τ (the notes' 2.113 for the rolling
//! wheel). Projecting M q̈ + h = Q + Aᵀ ν onto the independent velocities (Maggi, Kane)
//! with q̈ = T q̈_i + Ṫ q̇_i + τ̇ gives
//!
//! M_r q̈_i + h_r = Q_r,  M_r = Tᵀ M T,  h_r = Tᵀ (h + M (Ṫ q̇_i + τ̇)),  Q_r = Tᵀ Q,
//!
//! every dependent velocity replaced by T q̇_i + τ. The multipliers ν = (λ, μ) follow
//! from the dependent rows, A_dᵀ ν = (M q̈ + h − Q)_d.
//!
//! Before the reduction, `rank` checks A for rows that are combinations of others on
//! Φ = 0 (an error naming them) and picks the dependent names of `"dependent": "auto"`
//! by a column-pivoted elimination of A; both routes share it (`dependent_names`).

pub(crate) mod rank;
pub(crate) mod rows;

use symbolica::atom::Atom;

use crate::cas;
use crate::eval::Env;
use crate::kinematics::{Kinematics, Matrix, Symbols};
use crate::lagrange::Eom;
use crate::model::{Model, Problem};
use crate::simplify::simplify;

/// The constrained equations of motion.
#[derive(Clone, Debug)]
pub struct Reduced {
    /// Φ(q, t).
    pub holonomic: Vec<Atom>,
    /// Ψ(q, q̇, t).
    pub nonholonomic: Vec<Atom>,
    /// The dependent names, as in the model (or as `"dependent": "auto"` chose them:
    /// coordinates, then velocities, each in coordinate order).
    pub dependent: Vec<String>,
    /// Where `"auto"` chose the dependent names (`None` for names in the model).
    pub choice: Option<String>,
    /// Indices (into the coordinates) of the dependent velocities.
    pub dependent_index: Vec<usize>,
    /// Indices of the dependent coordinates, the names of `dependent` that are
    /// coordinates (one per holonomic constraint), in the order written.
    pub holonomic_dependent: Vec<usize>,
    /// Indices of the independent velocities q̇_i.
    pub independent_index: Vec<usize>,
    /// Names of q̇_i.
    pub independent_velocities: Vec<String>,
    /// A = [Φ_q; Ψ_q̇], one row per constraint.
    pub jacobian: Matrix,
    /// Φ_q alone, the holonomic rows (for Newton's method on Φ = 0).
    pub holonomic_jacobian: Matrix,
    /// T(q, t), f × f_i.
    pub t: Matrix,
    /// τ(q, t).
    pub tau: Vec<Atom>,
    /// Ṫ q̇_i + τ̇, dependent velocities replaced.
    pub bias: Vec<Atom>,
    /// M_r = Tᵀ M T.
    pub mass_matrix: Matrix,
    /// h_r.
    pub h: Vec<Atom>,
    /// Q_r.
    pub q: Vec<Atom>,
    /// λ then μ, functions of q, q̇_i, q̈_i, t, u.
    pub forces: Vec<Atom>,
}

/// The constraint expressions with their JSON paths.
fn paths(m: &Model) -> Vec<String> {
    let c = m.constraints.as_ref().expect("a constrained model");
    let h = (0..c.holonomic.len()).map(|i| format!("constraints.holonomic[{i}]"));
    h.chain((0..c.nonholonomic.len()).map(|i| format!("constraints.nonholonomic[{i}]"))).collect()
}

/// Derives the reduced equations; `None` for a model without constraints.
pub fn derive(m: &Model, k: &Kinematics, eom: &Eom) -> Result<Option<Reduced>, Vec<Problem>> {
    let Some(c) = &m.constraints else { return Ok(None) };
    let s = &k.symbols;
    let holonomic: Vec<Atom> = c.holonomic.iter().map(cas::to_atom).collect();
    let nonholonomic: Vec<Atom> = c.nonholonomic.iter().map(cas::to_atom).collect();
    let problems = nonlinear(s, &nonholonomic, &c.nonholonomic);
    if !problems.is_empty() {
        return Err(problems);
    }
    let generated = rows::rows(m, s, &mut Closed { m, k });
    let mut holonomic = holonomic;
    let mut nonholonomic = nonholonomic;
    let phi: Vec<Atom> = generated.holonomic.iter().map(|(x, _)| simplify(x)).collect();
    let zero = vanishing_rows(m, s, &[], &phi);
    let vanishing: Vec<String> = zero.iter().map(|&i| generated.holonomic[i].1.clone()).collect();
    holonomic.extend(phi.iter().enumerate().filter(|(i, _)| !zero.contains(i)).map(|(_, x)| x.clone()));
    let paths: Vec<String> = generated.holonomic.iter().map(|(_, p)| p.clone()).collect();
    let at_reference: Vec<Atom> = generated.holonomic.iter().map(|(x, _)| x.clone()).collect();
    let velocity_rows: Vec<Atom> = generated.nonholonomic.iter().map(|(r, _)| rows::psi(s, r)).collect();
    let mut problems = Vec::new();
    if !c.auto {
        let (_, _, holonomic_dependent) = indices(s, &c.dependent);
        problems = check_counts(m, holonomic.len(), &holonomic_dependent, &vanishing);
    }
    problems.extend(check_generated_reference(m, &[], &at_reference, &paths));
    let psi_paths: Vec<String> = generated.nonholonomic.iter().map(|(_, p)| p.clone()).collect();
    problems.extend(check_generated_reference(m, &[], &velocity_rows, &psi_paths));
    if !problems.is_empty() {
        return Err(problems);
    }
    let psi: Vec<Atom> = nonholonomic.iter().chain(&velocity_rows).cloned().collect();
    let (dependent, choice) = dependent_names(m, &[], &holonomic, &psi, &zero)?;
    let (dependent_index, independent_index, holonomic_dependent) = indices(s, &dependent);
    let (mut jacobian, mut a) = velocity_form(s, &holonomic, &nonholonomic);
    for ((row, rest), _) in &generated.nonholonomic {
        jacobian.push(row.iter().map(simplify).collect());
        a.push(simplify(rest));
    }
    nonholonomic.extend(velocity_rows.iter().map(simplify));
    let a_d: Matrix = jacobian.iter().map(|r| dependent_index.iter().map(|&j| r[j].clone()).collect()).collect();
    check_regular(m, &dependent, &a_d)?;
    let inv = inverse(&a_d).ok_or_else(|| vec![singular_everywhere(&dependent)])?;
    let (t, tau) = transform(&jacobian, &a, &inv, &dependent_index, &independent_index);
    let r = Reduction::new(s, &t, &tau, &dependent_index, &independent_index);
    let bias = r.bias(s);
    let (mass_matrix, h, q) = r.project(eom, &bias);
    let forces = r.forces(s, eom, &bias, &inv);
    Ok(Some(Reduced {
        holonomic_jacobian: jacobian[..holonomic.len()].to_vec(),
        holonomic,
        nonholonomic,
        dependent,
        choice,
        holonomic_dependent,
        independent_velocities: independent_index.iter().map(|&i| s.qd[i].clone()).collect(),
        dependent_index,
        independent_index,
        jacobian,
        t,
        tau,
        bias,
        mass_matrix,
        h,
        q,
        forces,
    }))
}

/// The dependent names, from the model or chosen for `"dependent": "auto"` (with where
/// they were chosen), after the check that no row of A = [Φ_q; Ψ_q̇] is redundant
/// ([`rank`]); `phi` and `psi` are every row, written in `entries`, and `vanishing` the
/// generated holonomic rows left out.
pub(crate) fn dependent_names(
    m: &Model,
    entries: &[(String, Atom)],
    phi: &[Atom],
    psi: &[Atom],
    vanishing: &[usize],
) -> Result<(Vec<String>, Option<String>), Vec<Problem>> {
    let c = m.constraints.as_ref().expect("a constrained model");
    let numeric = rank::Numeric::new(m, entries, phi, psi).map_err(|p| vec![p])?;
    let redundant = numeric.redundant(m, &rank::labels(m, vanishing));
    if !redundant.is_empty() {
        return Err(redundant);
    }
    if !c.auto && c.dependent.len() >= m.dof() {
        let p = Problem::new("constraints.dependent", "every velocity is dependent: no independent one is left")
            .hint("a constrained model needs more coordinates than constraints");
        return Err(vec![p]);
    }
    if !c.auto {
        return Ok((c.dependent.clone(), None));
    }
    let choice = numeric.choose(m)?;
    Ok((choice.names, Some(choice.at)))
}

/// The closed-form kinematics of the expanded route, for [`rows::rows`].
struct Closed<'a> {
    m: &'a Model,
    k: &'a Kinematics,
}

fn columns(j: &Matrix) -> Vec<crate::kinematics::V3> {
    let f = j.first().map_or(0, Vec::len);
    (0..f).map(|c| [j[0][c].clone(), j[1][c].clone(), j[2][c].clone()]).collect()
}

impl rows::Geometry for Closed<'_> {
    fn point(
        &mut self,
        site: crate::model::Site,
    ) -> (crate::kinematics::V3, Vec<crate::kinematics::V3>, crate::kinematics::V3) {
        let s = &self.k.symbols;
        match site {
            crate::model::Site::Body(i) => {
                let p = &self.k.bodies[i].point;
                (p.position.clone(), columns(&p.jacobian), p.jacobian_t.clone())
            }
            crate::model::Site::Point(i) => {
                let r = self.m.flatten(&self.m.points[i].position).map(|e| cas::expand(&cas::to_atom(&e)));
                let j = s.q.iter().map(|q| r.clone().map(|x| simplify(&cas::d(&x, q)))).collect();
                let jt = r.clone().map(|x| simplify(&cas::d(&x, &s.t)));
                (r, j, jt)
            }
        }
    }

    fn frame(&mut self, frame: usize) -> (crate::kinematics::M3, Vec<crate::kinematics::V3>, crate::kinematics::V3) {
        let s = &self.k.symbols;
        let r = &self.k.frames[frame];
        let zero: Vec<(String, Atom)> = s.qd.iter().map(|v| (v.clone(), Atom::new())).collect();
        (r.a_ik.clone(), columns(&r.jacobian), r.omega.clone().map(|w| simplify(&cas::subs(&w, &zero))))
    }

    fn name(&mut self, a: Atom, _name: &str) -> Atom {
        simplify(&a)
    }
}

/// One dependent coordinate per holonomic row that remains, the rows of `rolling`
/// that hold identically (`vanishing`: an upright wheel whose height is no coordinate)
/// left out.
pub(crate) fn check_counts(m: &Model, rows: usize, dependent: &[usize], vanishing: &[String]) -> Vec<Problem> {
    if rows == dependent.len() {
        return Vec::new();
    }
    let why = if vanishing.is_empty() {
        String::new()
    } else {
        format!(
            " (the rows {} hold identically and are left out)",
            vanishing.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ")
        )
    };
    let _ = m;
    vec![Problem::new(
        "constraints.dependent",
        format!("{} dependent coordinates for {rows} holonomic rows{why}", dependent.len()),
    )
    .hint("name one dependent coordinate per holonomic row that constrains the coordinates")]
}

/// Problems of a linearization reference that violates a generated row at t = 0;
/// `entries` are the named intermediates the rows are written in.
pub(crate) fn check_generated_reference(
    m: &Model,
    entries: &[(String, Atom)],
    rows: &[Atom],
    paths: &[String],
) -> Vec<Problem> {
    let Some(env) = reference_env(m) else { return vec![] };
    if rows.is_empty() {
        return vec![];
    }
    let Ok(ev) = crate::evaluator::Evaluator::for_model(m, entries, rows) else { return vec![] };
    let values = ev.values(&slots(&ev.layout, m, &env));
    values
        .iter()
        .zip(paths)
        .filter(|(v, _)| v.is_nan() || v.abs() > 1e-9)
        .map(|(v, path)| {
            Problem::new(
                "linearize.point",
                format!("the reference violates the constraint `{path}`: its value is {v} at t = 0, not 0"),
            )
            .hint("give a reference point (and motion) on which every constraint holds")
        })
        .collect()
}

/// The generated holonomic rows that vanish, with their gradients, at every sample
/// state near q = 0 (an upright wheel's contact when its height is no coordinate; a
/// leaning disc's, √(1 − sin²) = cos, for leans below a right angle).
pub(crate) fn vanishing_rows(m: &Model, s: &Symbols, entries: &[(String, Atom)], phi: &[Atom]) -> Vec<usize> {
    if phi.is_empty() {
        return Vec::new();
    }
    let Ok(ev) = crate::evaluator::Evaluator::for_model(m, entries, phi) else { return Vec::new() };
    let wrt: Vec<usize> = (0..s.dof()).map(|j| ev.layout.q(j)).chain([ev.layout.t()]).collect();
    let mut zero = vec![true; phi.len()];
    for env in small_states(m) {
        let (v, jac) = ev.jacobian(&slots(&ev.layout, m, &env), &wrt);
        for (i, z) in zero.iter_mut().enumerate() {
            let grad = &jac[i * wrt.len()..(i + 1) * wrt.len()];
            *z &= v[i].abs() < 1e-12 && grad.iter().all(|g| g.abs() < 1e-12);
        }
    }
    (0..phi.len()).filter(|&i| zero[i]).collect()
}

/// Pseudo-random fixed states with every coordinate in [−0.5, 0.5], t in [0, 1].
fn small_states(m: &Model) -> Vec<Env> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    (0..4)
        .map(|_| {
            let mut env = Env::defaults(m);
            for name in m.coordinates.iter().chain(std::iter::once(&m.time)) {
                x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                env.set(name, if *name == m.time { u } else { u - 0.5 });
            }
            env
        })
        .collect()
}

/// Slot values of a state of [`sample_states`] or [`reference_env`].
pub(crate) fn slots(layout: &crate::evaluator::Layout, m: &Model, env: &Env) -> Vec<f64> {
    let mut v = layout.defaults(m);
    let velocities = m.coordinates.iter().map(|q| Model::velocity(q));
    for name in m.coordinates.iter().cloned().chain(velocities).chain([m.time.clone()]) {
        if let (Some(i), Some(x)) = (layout.slot(&name), env.get(&name)) {
            v[i] = x;
        }
    }
    v
}

/// The indices of the dependent velocities, of the independent velocities and of the
/// dependent coordinates, from the dependent names.
pub(crate) fn indices(s: &Symbols, dependent: &[String]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let dependent_index: Vec<usize> =
        dependent.iter().map(|d| s.q.iter().position(|q| q == d.strip_suffix("_dot").unwrap_or(d)).unwrap()).collect();
    let independent_index: Vec<usize> = (0..s.dof()).filter(|i| !dependent_index.contains(i)).collect();
    let holonomic_dependent: Vec<usize> = dependent.iter().filter_map(|d| s.q.iter().position(|q| q == d)).collect();
    (dependent_index, independent_index, holonomic_dependent)
}

/// The nonholonomic constraints that are not linear in the velocities.
pub(crate) fn nonlinear(s: &Symbols, psi: &[Atom], written: &[crate::expr::Expr]) -> Vec<Problem> {
    let mut out = Vec::new();
    for (i, e) in psi.iter().enumerate() {
        let bad = s.qd.iter().find(|v| s.qd.iter().any(|w| !simplify(&cas::d(&cas::d(e, v), w)).is_zero()));
        if let Some(v) = bad {
            out.push(
                Problem::new(
                    &format!("constraints.nonholonomic[{i}]"),
                    format!("`{}` is not linear in the velocities (in `{v}`)", written[i]),
                )
                .hint("a nonholonomic constraint has the form A(q, t) q̇ + a(q, t) = 0"),
            );
        }
    }
    out
}

/// A = [Φ_q; Ψ_q̇] and a = [Φ_t; Ψ(q̇ = 0)].
pub(crate) fn velocity_form(s: &Symbols, phi: &[Atom], psi: &[Atom]) -> (Matrix, Vec<Atom>) {
    let zero: Vec<(String, Atom)> = s.qd.iter().map(|v| (v.clone(), Atom::new())).collect();
    let mut rows: Matrix = phi.iter().map(|e| s.q.iter().map(|q| simplify(&cas::d(e, q))).collect()).collect();
    rows.extend(psi.iter().map(|e| s.qd.iter().map(|v| simplify(&cas::d(e, v))).collect::<Vec<_>>()));
    let mut a: Vec<Atom> = phi.iter().map(|e| simplify(&cas::d(e, &s.t))).collect();
    a.extend(psi.iter().map(|e| simplify(&cas::subs(e, &zero))));
    (rows, a)
}

/// Pseudo-random but fixed states (coordinates and time) with the default parameters.
pub(crate) fn sample_states(m: &Model) -> Vec<Env> {
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..4)
        .map(|_| {
            let mut env = Env::defaults(m);
            for name in m.coordinates.iter().chain(std::iter::once(&m.time)) {
                x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                env.set(name, 0.3 + 1.7 * ((x >> 11) as f64 / (1u64 << 53) as f64));
            }
            env
        })
        .collect()
}

pub(crate) fn singular_everywhere(dependent: &[String]) -> Problem {
    Problem::new(
        "constraints.dependent",
        format!(
            "the constraint Jacobian with respect to {} is singular for every state",
            dependent.iter().map(|d| format!("`{d}`")).collect::<Vec<_>>().join(", ")
        ),
    )
    .hint("choose dependent names whose velocities the constraints determine")
}

/// The Jacobian in the dependent names is regular at sample states and at the reference.
fn check_regular(m: &Model, dependent: &[String], a_d: &Matrix) -> Result<(), Vec<Problem>> {
    let det = determinant(a_d);
    let size = |env: &Env| env.num(&det).abs();
    if sample_states(m).iter().all(|env| size(env) < 1e-12) {
        return Err(vec![singular_everywhere(dependent)]);
    }
    let Some(env) = reference_env(m) else { return Ok(()) };
    if size(&env) < 1e-12 || size(&env).is_nan() {
        return Err(vec![singular_at_reference(dependent)]);
    }
    Ok(())
}

pub(crate) fn singular_at_reference(dependent: &[String]) -> Problem {
    Problem::new(
        "constraints.dependent",
        format!(
            "the constraint Jacobian with respect to {} is singular at the linearization reference `linearize.point` (t = 0)",
            dependent.iter().map(|d| format!("`{d}`")).collect::<Vec<_>>().join(", ")
        ),
    )
    .hint("choose other dependent names, or a reference away from the singular position")
}

/// The values at the linearization reference at t = 0 (coordinates and velocities).
pub(crate) fn reference_env(m: &Model) -> Option<Env> {
    let lin = m.linearize.as_ref()?;
    let mut env = Env::defaults(m);
    for (q, e) in m.coordinates.iter().zip(&lin.point) {
        let a = cas::to_atom(e);
        env.set(q, env.num(&a));
        env.set(&Model::velocity(q), env.num(&cas::d(&a, &m.time)));
    }
    Some(env)
}

/// Problems of a linearization reference that violates Φ = 0 (or Ψ = 0) at t = 0.
pub fn check_reference(m: &Model) -> Vec<Problem> {
    let (Some(c), Some(env)) = (&m.constraints, reference_env(m)) else { return vec![] };
    let all = c.holonomic.iter().chain(&c.nonholonomic);
    all.zip(paths(m))
        .filter_map(|(e, path)| {
            let v = env.num(&cas::to_atom(e));
            (v.is_nan() || v.abs() > 1e-9).then(|| {
                Problem::new(
                    "linearize.point",
                    format!("the reference violates the constraint `{path}`: `{e}` = {v} at t = 0, not 0"),
                )
                .hint("give a reference point (and motion) on which every constraint holds")
            })
        })
        .collect()
}

/// det(A) by expansion along the first row (the constraint count is small).
pub(crate) fn determinant(a: &Matrix) -> Atom {
    let n = a.len();
    if n == 1 {
        return a[0][0].clone();
    }
    let mut terms = Vec::new();
    for j in 0..n {
        if a[0][j].is_zero() {
            continue;
        }
        let minor: Matrix = a[1..]
            .iter()
            .map(|r| r.iter().enumerate().filter(|(c, _)| *c != j).map(|(_, x)| x.clone()).collect())
            .collect();
        let sign = if j.is_multiple_of(2) { Atom::num(1) } else { Atom::num(-1) };
        terms.push(sign * &a[0][j] * determinant(&minor));
    }
    simplify(&cas::sum(terms))
}

/// A⁻¹ = adj(A)/det(A), one common denominator (a pivoting elimination would divide
/// by entries that vanish at regular states); `None` if det(A) is identically zero.
pub(crate) fn inverse(a: &Matrix) -> Option<Matrix> {
    let n = a.len();
    let det = determinant(a);
    if det.is_zero() {
        return None;
    }
    let minor = |i: usize, j: usize| -> Matrix {
        a.iter()
            .enumerate()
            .filter(|(r, _)| *r != i)
            .map(|(_, row)| row.iter().enumerate().filter(|(c, _)| *c != j).map(|(_, x)| x.clone()).collect())
            .collect()
    };
    let cofactor = |i: usize, j: usize| -> Atom {
        if n == 1 {
            return Atom::num(1);
        }
        let d = determinant(&minor(i, j));
        if (i + j).is_multiple_of(2) {
            d
        } else {
            -d
        }
    };
    Some((0..n).map(|i| (0..n).map(|j| cofactor(j, i) / &det).collect()).collect())
}

/// Trigonometric simplification, then cancellation of common factors.
fn tidy(a: &Atom) -> Atom {
    cas::cancel(&simplify(a))
}

/// T (f × f_i) and τ from A, a and A_d⁻¹.
fn transform(jac: &Matrix, a: &[Atom], inv: &Matrix, dep: &[usize], ind: &[usize]) -> (Matrix, Vec<Atom>) {
    let f = dep.len() + ind.len();
    let mut t = vec![vec![Atom::new(); ind.len()]; f];
    let mut tau = vec![Atom::new(); f];
    for (c, &i) in ind.iter().enumerate() {
        t[i][c] = Atom::num(1);
    }
    for (r, &d) in dep.iter().enumerate() {
        for (c, &i) in ind.iter().enumerate() {
            let terms = (0..dep.len()).map(|k| -(&inv[r][k] * &jac[k][i])).collect();
            t[d][c] = tidy(&cas::sum(terms));
        }
        tau[d] = tidy(&cas::sum((0..dep.len()).map(|k| -(&inv[r][k] * &a[k])).collect()));
    }
    (t, tau)
}

/// The substitution q̇ = T q̇_i + τ and the projection with T.
struct Reduction<'a> {
    t: &'a Matrix,
    tau: &'a [Atom],
    dep: &'a [usize],
    /// (dependent velocity, its expression in q̇_i).
    velocity: Vec<(String, Atom)>,
}

impl<'a> Reduction<'a> {
    fn new(s: &Symbols, t: &'a Matrix, tau: &'a [Atom], dep: &'a [usize], ind: &[usize]) -> Reduction<'a> {
        let qdi: Vec<Atom> = ind.iter().map(|&i| cas::var(&s.qd[i])).collect();
        let velocity = dep
            .iter()
            .map(|&d| {
                let terms = t[d].iter().zip(&qdi).map(|(x, v)| x * v).chain(std::iter::once(tau[d].clone())).collect();
                (s.qd[d].clone(), cas::sum(terms))
            })
            .collect();
        Reduction { t, tau, dep, velocity }
    }

    /// An expression with every dependent velocity replaced.
    fn sub(&self, a: &Atom) -> Atom {
        cas::subs(a, &self.velocity)
    }

    /// Ṫ q̇_i + τ̇, dependent velocities replaced.
    fn bias(&self, s: &Symbols) -> Vec<Atom> {
        let ind: Vec<usize> = (0..s.dof()).filter(|i| !self.dep.contains(i)).collect();
        (0..s.dof())
            .map(|k| {
                if !self.dep.contains(&k) {
                    return Atom::new();
                }
                let mut terms: Vec<Atom> =
                    ind.iter().enumerate().map(|(c, &i)| s.dt(&self.t[k][c]) * cas::var(&s.qd[i])).collect();
                terms.push(s.dt(&self.tau[k]));
                tidy(&self.sub(&cas::sum(terms)))
            })
            .collect()
    }

    /// Tᵀ v.
    fn t_transpose(&self, v: &[Atom]) -> Vec<Atom> {
        let fi = self.t.first().map_or(0, Vec::len);
        (0..fi).map(|c| tidy(&cas::sum(v.iter().zip(self.t).map(|(x, row)| x * &row[c]).collect()))).collect()
    }

    /// M_r, h_r, Q_r.
    fn project(&self, eom: &Eom, bias: &[Atom]) -> (Matrix, Vec<Atom>, Vec<Atom>) {
        let f = self.t.len();
        let fi = self.t.first().map_or(0, Vec::len);
        let mt: Matrix = (0..f)
            .map(|r| {
                (0..fi).map(|c| cas::sum((0..f).map(|k| &eom.mass_matrix[r][k] * &self.t[k][c]).collect())).collect()
            })
            .collect();
        let mr: Matrix =
            (0..fi).map(|c| self.t_transpose(&mt.iter().map(|r| r[c].clone()).collect::<Vec<_>>())).collect();
        let mr: Matrix = (0..fi).map(|i| (0..fi).map(|j| mr[j][i].clone()).collect()).collect();
        let hb: Vec<Atom> = (0..f)
            .map(|r| self.sub(&eom.h[r]) + cas::sum((0..f).map(|k| &eom.mass_matrix[r][k] * &bias[k]).collect()))
            .collect();
        let q: Vec<Atom> = eom.q.iter().map(|x| self.sub(x)).collect();
        (mr, self.t_transpose(&hb), self.t_transpose(&q))
    }

    /// ν = A_d⁻ᵀ (M q̈ + h − Q)_d with q̈ = T q̈_i + bias.
    fn forces(&self, s: &Symbols, eom: &Eom, bias: &[Atom], inv: &Matrix) -> Vec<Atom> {
        let f = s.dof();
        let ind: Vec<usize> = (0..f).filter(|i| !self.dep.contains(i)).collect();
        let qdd: Vec<Atom> = (0..f)
            .map(|k| {
                let terms = ind.iter().enumerate().map(|(c, &i)| &self.t[k][c] * cas::var(&s.qdd[i])).collect();
                cas::sum(terms) + &bias[k]
            })
            .collect();
        let r: Vec<Atom> = self
            .dep
            .iter()
            .map(|&d| {
                let mq = cas::sum((0..f).map(|k| &eom.mass_matrix[d][k] * &qdd[k]).collect());
                mq + self.sub(&eom.h[d]) - self.sub(&eom.q[d])
            })
            .collect();
        (0..self.dep.len())
            .map(|j| tidy(&cas::sum((0..self.dep.len()).map(|k| &inv[k][j] * &r[k]).collect())))
            .collect()
    }
}
