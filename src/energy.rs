//! Energies and generalized forces (notes ch. 3): kinetic energy T with the rotational
//! part in body components (3.129), potential V from gravity and `potential`, the
//! Rayleigh dissipation function D (3.145), and generalized forces Q by projection
//! with the Jacobians (3.139).
//!
//! T = Σ ½ m v_Sᵀ v_S + ½ Kωᵀ J_S Kω, with the inertia J_S about S in body components.
//! V = −Σ m g·r_S + Σ potential. Q_k = Σ (∂r/∂q_k)ᵀ F + Σ (∂ω/∂q̇_k)ᵀ M + Q_k,direct.

use symbolica::atom::Atom;

use crate::cas;
use crate::kinematics::{self, Kinematics, Rotation, V3};
use crate::linalg::{cross, dot, steiner};
use crate::model::{Application, Model, ReferencePoint};
use crate::simplify::simplify;

/// The energy stage.
#[derive(Clone, Debug)]
pub struct Energies {
    /// T.
    pub kinetic: Atom,
    /// V.
    pub potential: Atom,
    /// D.
    pub dissipation: Atom,
    /// Q, one per coordinate.
    pub generalized_forces: Vec<Atom>,
}

/// Derives T, V, D and Q.
pub fn derive(m: &Model, k: &Kinematics) -> Energies {
    Energies {
        kinetic: kinetic(m, k),
        potential: potential(m, k),
        dissipation: simplify(&sum(m.dissipation.iter().map(cas::to_atom))),
        generalized_forces: generalized_forces(m, k),
    }
}

fn sum(xs: impl Iterator<Item = Atom>) -> Atom {
    xs.fold(Atom::new(), |acc, x| acc + x)
}

/// The inertia tensor J_S of a body as atoms.
pub fn inertia(m: &Model, body: usize) -> Option<[[Atom; 3]; 3]> {
    m.bodies[body].inertia.as_ref().map(|j| j.clone().map(|r| r.map(|x| cas::to_atom(&x))))
}

/// J w for a 3×3 matrix of atoms.
pub fn apply(j: &[[Atom; 3]; 3], w: &V3) -> V3 {
    std::array::from_fn(|i| dot(&j[i], w))
}

fn kinetic(m: &Model, k: &Kinematics) -> Atom {
    // Each body's T is compacted on its own: the expanded sum over all bodies is far
    // larger than the sum of the compacted parts.
    let mut parts = Vec::new();
    for (i, (b, bk)) in m.bodies.iter().zip(&k.bodies).enumerate() {
        let mass = cas::to_atom(&b.mass);
        let t = match (inertia(m, i), &bk.rotation, &b.reference_point) {
            (Some(js), Some(r), Some(rp)) => kinetic_about_reference(k, &mass, &js, r, rp),
            (js, r, _) => {
                let v = &bk.point.velocity;
                let mut t = &mass * dot(v, v) / Atom::num(2);
                if let (Some(j), Some(r)) = (js, r) {
                    let w = &r.omega_body;
                    t += dot(w, &apply(&j, w)) / Atom::num(2);
                }
                t
            }
        };
        parts.push(simplify(&t));
    }
    simplify(&cas::sum(parts))
}

/// T = ½ m v_Aᵀ v_A + m v_Aᵀ (ω × r_AS) + ½ ωᵀ J_A ω (3.127), in body components, with
/// J_A from J_S by Steiner's theorem (3.78).
fn kinetic_about_reference(
    k: &Kinematics,
    mass: &Atom,
    js: &[[Atom; 3]; 3],
    r: &Rotation,
    rp: &ReferencePoint,
) -> Atom {
    let v_a = kinematics::point(&k.symbols, &rp.position.clone().map(|x| cas::to_atom(&x))).velocity;
    let kv_a = kinematics::mat_vec(&kinematics::transpose(&r.a_ik), &v_a);
    let r_as: V3 = rp.offset.clone().map(|x| cas::to_atom(&x));
    let w = &r.omega_body;
    let ja = steiner(js, mass, &r_as);
    dot(&kv_a, &kv_a) * mass / Atom::num(2)
        + mass * dot(&kv_a, &cross(w, &r_as))
        + dot(w, &apply(&ja, w)) / Atom::num(2)
}

/// Problems with `reference_point`s: r_S must equal r_A + A_IK K r_AS.
pub fn check_reference_points(m: &Model, k: &Kinematics) -> Vec<crate::model::Problem> {
    let mut out = Vec::new();
    for (i, (b, bk)) in m.bodies.iter().zip(&k.bodies).enumerate() {
        let (Some(rp), Some(r)) = (&b.reference_point, &bk.rotation) else { continue };
        let r_a: V3 = rp.position.clone().map(|x| cas::to_atom(&x));
        let carried = kinematics::mat_vec(&r.a_ik, &rp.offset.clone().map(|x| cas::to_atom(&x)));
        let bad: Vec<usize> =
            (0..3).filter(|&c| !simplify(&(&bk.point.position[c] - &r_a[c] - &carried[c])).is_zero()).collect();
        if !bad.is_empty() {
            out.push(
                crate::model::Problem::new(
                    &format!("bodies[{i}].reference_point"),
                    format!("`position` is not `reference_point.position` + A_IK `offset` (components {bad:?} differ)"),
                )
                .hint("the offset is r_AS in body components; the centre of mass must be at r_A + A_IK r_AS"),
            );
        }
    }
    out
}

fn potential(m: &Model, k: &Kinematics) -> Atom {
    let mut v = sum(m.potential.iter().map(cas::to_atom));
    if let Some(g) = &m.gravity {
        let g: V3 = g.clone().map(|x| cas::to_atom(&x));
        for (b, bk) in m.bodies.iter().zip(&k.bodies) {
            v -= cas::to_atom(&b.mass) * dot(&g, &bk.point.position);
        }
    }
    simplify(&v)
}

/// The wheel of a force placed from a rolling wheel's contact point.
pub(crate) fn contact_wheel(m: &Model, p: &crate::model::Placement) -> Option<usize> {
    match p.from {
        Some(crate::model::Site::Point(c)) => m.contact_of(c).map(|r| r.body),
        _ => None,
    }
}

/// ∂v/∂q̇ of the wheel's material point at `p` (a force at the contact acts on the wheel,
/// whose point there is at rest, not on the contact point moving along the rim):
/// J_C + J_R × (r_p − r_C), 3×f.
fn material_jacobian(
    m: &Model,
    k: &Kinematics,
    wheel: usize,
    p: &crate::model::Placement,
) -> crate::kinematics::Matrix {
    let b = &k.bodies[wheel];
    let r = b.rotation.as_ref().expect("validated: a wheel has a frame");
    let at = m.flatten(p).map(|x| cas::to_atom(&x));
    let arm: V3 = std::array::from_fn(|i| cas::expand(&(&at[i] - &b.point.position[i])));
    let f = k.symbols.dof();
    let mut jac = b.point.jacobian.clone();
    for c in 0..f {
        let w: V3 = std::array::from_fn(|i| r.jacobian[i][c].clone());
        let turn = crate::linalg::cross(&w, &arm);
        for i in 0..3 {
            jac[i][c] = cas::expand(&(&jac[i][c] + &turn[i]));
        }
    }
    jac
}

fn generalized_forces(m: &Model, k: &Kinematics) -> Vec<Atom> {
    let s = &k.symbols;
    let mut q: Vec<Atom> = match &m.generalized_forces {
        Some(g) => g.iter().map(cas::to_atom).collect(),
        None => vec![Atom::new(); s.dof()],
    };
    for f in &m.forces {
        let force: V3 = f.force.clone().map(|x| cas::to_atom(&x));
        let jac = match &f.at {
            Application::Body(b) => k.bodies[*b].point.jacobian.clone(),
            Application::Point(p) => match contact_wheel(m, p) {
                Some(wheel) => material_jacobian(m, k, wheel, p),
                None => kinematics::point(s, &m.flatten(p).map(|x| cas::to_atom(&x))).jacobian,
            },
        };
        for (c, qc) in q.iter_mut().enumerate() {
            *qc = &*qc + (0..3).fold(Atom::new(), |acc, i| acc + &jac[i][c] * &force[i]);
        }
    }
    for mo in &m.moments {
        let moment: V3 = mo.moment.clone().map(|x| cas::to_atom(&x));
        let r = k.bodies[mo.body].rotation.as_ref().expect("validated: a moment's body has a frame");
        let jac = if mo.body_components { &r.jacobian_body } else { &r.jacobian };
        for (c, qc) in q.iter_mut().enumerate() {
            *qc = &*qc + (0..3).fold(Atom::new(), |acc, i| acc + &jac[i][c] * &moment[i]);
        }
    }
    for (foi, fk) in m.frames_of_interest.iter().zip(&k.frames_of_interest) {
        let Some(w) = &foi.wrench else { continue };
        let w: Vec<Atom> = w.iter().map(cas::to_atom).collect();
        for (c, qc) in q.iter_mut().enumerate() {
            *qc = &*qc + (0..6).fold(Atom::new(), |acc, i| acc + &fk.jacobian[i][c] * &w[i]);
        }
    }
    q.iter().map(simplify).collect()
}
