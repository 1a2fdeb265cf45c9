//! Constraints stated geometrically (MODEL_FORMAT, Addition round 3): the rows Φ and
//! Ψ that `coincide`, `rolling` and `velocity` stand for, built from the kinematics of
//! either route ([`Geometry`]: closed forms, or named intermediates).
//!
//! - `coincide`: Φ = (A_IKᵀ (r_a − r_b))_c for each chosen component c (A_IK = I for
//!   inertial components).
//! - `velocity`: Ψ = v_P · (A_IK d), with v_P = J_P q̇ + ∂r_P/∂t.
//! - `rolling` of a wheel with centre C, symmetry axis e = A_IK e_axis, rim radius R and
//!   tube radius ρ on the plane n·r = h (n unit): with s = n·e and u = n − s e (n's part
//!   in the wheel's plane, |u| = √(1 − s²)), the lowest point of the rim is
//!   C − R u/|u| and the contact point P = C − R u/|u| − ρ n. One holonomic row, the
//!   contact on the plane: n·C − R √(1 − s²) − ρ − h = 0; two nonholonomic rows, no
//!   slip of the wheel's material point at P along t₁ = e × n/|e × n| (the heading)
//!   and t₂ = n × t₁: (v_C + ω × (P − C))·t_k = 0.
//!
//! Nonholonomic rows come as (A row, a) directly, the coefficient of each velocity and
//! the rest, so that no route has to separate a velocity-linear expression.

use symbolica::atom::{Atom, AtomCore};

use crate::cas;
use crate::kinematics::{Symbols, M3, V3};
use crate::linalg::{cross, dot};
use crate::model::{Model, Site, Target};

/// What the rows need from a route's kinematics.
pub(crate) trait Geometry {
    /// r of a site (inertial components), its Jacobian columns ∂r/∂q_j and ∂r/∂t.
    fn point(&mut self, site: Site) -> (V3, Vec<V3>, V3);
    /// A_IK of a frame, the columns ∂(I ω)/∂q̇_j and I ω at q̇ = 0.
    fn frame(&mut self, frame: usize) -> (M3, Vec<V3>, V3);
    /// An intermediate quantity, named on the intermediates route.
    fn name(&mut self, a: Atom, name: &str) -> Atom;
}

/// The rows of the geometric constraints, with their JSON paths.
pub(crate) struct Rows {
    /// Φ, holonomic.
    pub holonomic: Vec<(Atom, String)>,
    /// (∂Ψ/∂q̇, Ψ at q̇ = 0), nonholonomic.
    pub nonholonomic: Vec<((Vec<Atom>, Atom), String)>,
}

fn column(a: &M3, c: usize) -> V3 {
    [a[0][c].clone(), a[1][c].clone(), a[2][c].clone()]
}

fn sub3(a: &V3, b: &V3) -> V3 {
    [&a[0] - &b[0], &a[1] - &b[1], &a[2] - &b[2]]
}

fn scale3(k: &Atom, a: &V3) -> V3 {
    [k * &a[0], k * &a[1], k * &a[2]]
}

/// The rows of `coincide`, `rolling` and `velocity` of `m`, in that order.
pub(crate) fn rows(m: &Model, s: &Symbols, g: &mut dyn Geometry) -> Rows {
    let mut out = Rows { holonomic: Vec::new(), nonholonomic: Vec::new() };
    let Some(c) = &m.constraints else { return out };
    let f = s.dof();
    for (i, co) in c.coincide.iter().enumerate() {
        let (ra, _, _) = g.point(co.a);
        let rb = match &co.b {
            Target::Site(site) => g.point(*site).0,
            Target::Position(p) => p.clone().map(|e| cas::to_atom(&e)),
        };
        let d = sub3(&ra, &rb);
        let a = co.frame.map(|k| g.frame(k).0);
        for (n, &comp) in co.components.iter().enumerate() {
            let phi = match &a {
                None => d[comp].clone(),
                Some(a) => dot(&column(a, comp), &d),
            };
            out.holonomic.push((cas::expand(&phi), format!("constraints.coincide[{i}].components[{n}]")));
        }
    }
    for (i, r) in c.rolling.iter().enumerate() {
        let path = format!("constraints.rolling[{i}]");
        let body = &m.bodies[r.body];
        let frame = body.frame.expect("validated: a wheel has a frame");
        let (centre, jc, jtc) = g.point(Site::Body(r.body));
        let (a, jw, wt) = g.frame(frame);
        let n = unit_normal(r);
        let e = column(&a, r.axis.index());
        let sn = g.name(cas::expand(&dot(&n, &e)), &format!("s_{}", body.name));
        let width = g.name((Atom::num(1) - &sn * &sn).pow(Atom::num((1, 2))), &format!("w_{}", body.name));
        let (radius, tube, height) = (cas::to_atom(&r.radius), cas::to_atom(&r.tube), cas::to_atom(&r.height));
        let phi = dot(&n, &centre) - &radius * &width - &tube - &height;
        out.holonomic.push((cas::expand(&phi), format!("{path} (contact on the plane)")));
        // P − C = −R u/|u| − ρ n, u = n − s e.
        let inv_width = Atom::num(1) / &width;
        let u = sub3(&n, &scale3(&sn, &e));
        let arm: V3 = std::array::from_fn(|k| {
            let x = -(&radius * &inv_width * &u[k]) - &tube * &n[k];
            g.name(cas::expand(&x), &format!("P{}_{}", ["x", "y", "z"][k], body.name))
        });
        let heading = scale3(&inv_width, &cross(&e, &n));
        let t1: V3 = std::array::from_fn(|k| {
            g.name(cas::expand(&heading[k]), &format!("t1{}_{}", ["x", "y", "z"][k], body.name))
        });
        let t2 = cross(&n, &t1);
        for (k, t) in [t1, t2].iter().enumerate() {
            let coefficients: Vec<Atom> =
                (0..f).map(|j| cas::expand(&dot(&(sub3(&jc[j], &cross(&arm, &jw[j]))), t))).collect();
            let rest = cas::expand(&dot(&sub3(&jtc, &cross(&arm, &wt)), t));
            out.nonholonomic.push(((coefficients, rest), format!("{path} (no slip along t{})", k + 1)));
        }
    }
    for (i, v) in c.velocity.iter().enumerate() {
        let (_, j, jt) = g.point(v.point);
        let d: V3 = v.direction.clone().map(|e| cas::to_atom(&e));
        let d = match v.frame {
            None => d,
            Some(k) => crate::linalg::mat_vec(&g.frame(k).0, &d),
        };
        let coefficients: Vec<Atom> = (0..f).map(|c| cas::expand(&dot(&j[c], &d))).collect();
        out.nonholonomic.push(((coefficients, cas::expand(&dot(&jt, &d))), format!("constraints.velocity[{i}]")));
    }
    out
}

/// The plane's normal of a rolling wheel, made unit.
pub(crate) fn unit_normal(r: &crate::model::Rolling) -> V3 {
    let normal: V3 = r.normal.clone().map(|e| cas::to_atom(&e));
    let length = dot(&normal, &normal);
    if length == Atom::num(1) {
        normal
    } else {
        let inv = length.pow(Atom::num((-1, 2)));
        scale3(&inv, &normal)
    }
}

/// Ψ = A q̇ + a of a nonholonomic row.
pub(crate) fn psi(s: &Symbols, row: &(Vec<Atom>, Atom)) -> Atom {
    let terms = row.0.iter().zip(&s.qd).map(|(x, v)| x * cas::var(v));
    cas::sum(terms.chain(std::iter::once(row.1.clone())).collect())
}
