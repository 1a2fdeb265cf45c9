//! Degenerate mechanics, reported as warnings (normal outcomes, not errors): a mass
//! matrix that is singular at the reference or at sampled states (with the dependent
//! coordinates named), and coordinates that no energy or force depends on.

use nalgebra::DMatrix;
use symbolica::atom::Atom;

use crate::cas;
use crate::energy::Energies;
use crate::eval::Env;
use crate::evaluator::Evaluator;
use crate::intermediates::Tape;
use crate::lagrange::Eom;
use crate::linearize::Linearized;
use crate::model::Model;

/// Every warning about the derived equations.
pub fn check(m: &Model, e: &Energies, eom: &Eom, lin: Option<&Linearized>) -> Vec<String> {
    let mut out = unused_coordinates(m, e, eom);
    out.extend(singular_mass(m, eom, lin));
    out
}

/// [`check`] for a derivation on intermediates: an intermediate counts with the
/// variables it depends on, and M is sampled with the intermediates evaluated.
pub fn check_on(
    m: &Model,
    e: &Energies,
    eom: &Eom,
    lin: Option<&Linearized>,
    tape: &Tape,
    intermediates: &[(String, Atom)],
) -> Vec<String> {
    let all: Vec<&symbolica::atom::Atom> =
        [&e.kinetic, &e.potential, &e.dissipation].into_iter().chain(eom.q.iter()).collect();
    let mut deps = crate::intermediates::tape::Deps::default();
    for a in &all {
        deps.union(&tape.deps_of(a));
    }
    let mut out: Vec<String> = m
        .coordinates
        .iter()
        .filter(|q| {
            let v = Model::velocity(q);
            !deps.contains(tape.var(q)) && !deps.contains(tape.var(&v))
        })
        .map(|q| format!("the coordinate `{q}` appears in no energy and no force: its equation of motion is 0 = 0"))
        .collect();
    out.extend(singular_mass_with(m, eom, lin, intermediates));
    out
}

fn unused_coordinates(m: &Model, e: &Energies, eom: &Eom) -> Vec<String> {
    let all: Vec<&symbolica::atom::Atom> =
        [&e.kinetic, &e.potential, &e.dissipation].into_iter().chain(eom.q.iter()).collect();
    m.coordinates
        .iter()
        .filter(|q| {
            let v = Model::velocity(q);
            !all.iter().any(|a| cas::contains(a, q) || cas::contains(a, &v))
        })
        .map(|q| format!("the coordinate `{q}` appears in no energy and no force: its equation of motion is 0 = 0"))
        .collect()
}

/// The states where M is sampled: the reference (if any) and three fixed states.
fn samples(m: &Model, lin: Option<&Linearized>) -> Vec<(String, Env)> {
    let mut out = Vec::new();
    let base = Env::defaults(m);
    if let Some(l) = lin {
        let mut env = base.clone();
        for (q, r) in m.coordinates.iter().zip(&l.reference) {
            let v = base.num(r);
            env.set(q, v);
        }
        out.push(("at the reference".to_string(), env));
    }
    for (k, s) in [0.37, -0.81, 1.3].iter().enumerate() {
        let mut env = base.clone();
        for (i, q) in m.coordinates.iter().enumerate() {
            env.set(q, s * (1.0 + 0.29 * i as f64));
        }
        out.push((format!("at sample state {}", k + 1), env));
    }
    out
}

fn singular_mass(m: &Model, eom: &Eom, lin: Option<&Linearized>) -> Vec<String> {
    singular_mass_with(m, eom, lin, &[])
}

/// M sampled by the compiled evaluator (its intermediates computed in order).
fn singular_mass_with(m: &Model, eom: &Eom, lin: Option<&Linearized>, intermediates: &[(String, Atom)]) -> Vec<String> {
    let f = m.dof();
    let entries: Vec<Atom> = eom.mass_matrix.iter().flatten().cloned().collect();
    let Ok(ev) = Evaluator::for_model(m, intermediates, &entries) else { return vec![] };
    for (where_, env) in samples(m, lin) {
        let slots: Vec<f64> = ev.layout.names.iter().map(|n| env.get(n).unwrap_or(0.0)).collect();
        let mm = DMatrix::from_row_slice(f, f, &ev.values(&slots));
        if mm.iter().any(|x| !x.is_finite()) {
            continue;
        }
        let sym = (&mm + mm.transpose()) / 2.0;
        let eig = sym.symmetric_eigen();
        let scale = eig.eigenvalues.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let (imin, lmin) =
            eig.eigenvalues
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |acc, (i, x)| if *x < acc.1 { (i, *x) } else { acc });
        if lmin <= 1e-10 * scale.max(f64::MIN_POSITIVE) {
            let v = eig.eigenvectors.column(imin);
            let vmax = v.amax();
            let dependent: Vec<String> = m
                .coordinates
                .iter()
                .zip(v.iter())
                .filter(|(_, x)| x.abs() > 0.1 * vmax)
                .map(|(q, _)| format!("`{q}`"))
                .collect();
            let state: Vec<String> =
                m.coordinates.iter().map(|q| format!("{q} = {:.4}", env.get(q).unwrap_or(f64::NAN))).collect();
            return vec![format!(
                "the mass matrix M is singular {where_} ({}): the coordinates {} are dependent there (M q̈ = Q − h cannot be solved for q̈)",
                state.join(", "),
                dependent.join(", ")
            )];
        }
    }
    vec![]
}
