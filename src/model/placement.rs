//! Positions given relative to other positions (MODEL_FORMAT "Points and relative
//! positions"): I r = I r_P + A_IK · K r_offset (notes 2.2.1).
//!
//! The model keeps every position in this structured form ([`Placement`]: the base
//! point P, the frame K of the offset, the offset), resolved so that a position comes
//! after the one it is placed from ([`Model::placement_order`]). The fully flattened
//! inertial components follow on demand from [`Model::flatten`]: they are built as
//! expression trees here and expanded by the derivation, so a large spatial mechanism
//! never pays for them unless its derivation asks.

use super::{Axis, Frame, Model, Orientation, Vec3};
use crate::expr::Expr;

/// A named position a placement may start from: a point of `points` or a body's centre
/// of mass S.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Site {
    /// Index into [`Model::points`].
    Point(usize),
    /// Index into [`Model::bodies`] (its centre of mass).
    Body(usize),
}

/// A position in structured form: I r = I r_from + A_IK(frame) · K offset.
///
/// Three inertial expressions `[x, y, z]` in the file are the placement with neither
/// `from` nor `in`.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The base point P; `None` is the inertial origin.
    pub from: Option<Site>,
    /// Index into [`Model::frames`] of the frame K whose components the offset is in;
    /// `None` is inertial components.
    pub frame: Option<usize>,
    /// K r_offset (definitions substituted).
    pub offset: Vec3,
}

impl Placement {
    /// The position with inertial components `r`.
    pub fn inertial(r: Vec3) -> Placement {
        Placement { from: None, frame: None, offset: r }
    }

    /// The named position itself (zero offset).
    pub fn at(site: Site) -> Placement {
        Placement { from: Some(site), frame: None, offset: [Expr::int(0), Expr::int(0), Expr::int(0)] }
    }
}

/// A named point of the top-level `points` (a joint, an attachment point).
#[derive(Clone, Debug)]
pub struct Point {
    /// Its name (an identifier, distinct from every body name).
    pub name: String,
    /// Where it is.
    pub position: Placement,
}

impl Model {
    /// The name of a site (point or body).
    pub fn site_name(&self, s: Site) -> &str {
        match s {
            Site::Point(i) => &self.points[i].name,
            Site::Body(i) => &self.bodies[i].name,
        }
    }

    /// The `rolling` entry whose contact point (`contact`) is the point `p`.
    pub fn contact_of(&self, p: usize) -> Option<&super::Rolling> {
        let name = &self.points[p].name;
        self.constraints.as_ref()?.rolling.iter().find(|r| r.contact.as_deref() == Some(name.as_str()))
    }

    /// The placement of a site.
    pub fn site_placement(&self, s: Site) -> &Placement {
        match s {
            Site::Point(i) => &self.points[i].position,
            Site::Body(i) => &self.bodies[i].position,
        }
    }

    /// The inertial components of a placement, with every base point and rotation
    /// written out (unexpanded): I r_P + A_IK K r_offset.
    pub fn flatten(&self, p: &Placement) -> Vec3 {
        let offset = match p.frame {
            None => p.offset.clone(),
            Some(k) => {
                let a = self.rotation(k);
                std::array::from_fn(|i| sum((0..3).map(|j| prod(&a[i][j], &p.offset[j])).collect()))
            }
        };
        match p.from {
            None => offset,
            Some(s) => {
                let base = self.flatten(self.site_placement(s));
                std::array::from_fn(|i| sum(vec![base[i].clone(), offset[i].clone()]))
            }
        }
    }

    /// The inertial position of a site, flattened.
    pub fn site_position(&self, s: Site) -> Vec3 {
        self.flatten(self.site_placement(s))
    }

    /// A_IK of a frame as expressions: the parent chain and the elementary rotations
    /// multiplied out (unexpanded).
    pub fn rotation(&self, frame: usize) -> [[Expr; 3]; 3] {
        let f: &Frame = &self.frames[frame];
        let a_pk = relative(&f.orientation);
        match f.parent {
            None => a_pk,
            Some(p) => mat_mul(&self.rotation(p), &a_pk),
        }
    }
}

/// A_PK of an orientation.
fn relative(o: &Orientation) -> [[Expr; 3]; 3] {
    match o {
        Orientation::Rotations { steps, small_angles: false } => {
            steps.iter().fold(identity(), |a, (axis, x)| mat_mul(&a, &elementary_transposed(*axis, x)))
        }
        Orientation::Rotations { steps, small_angles: true } => {
            let mut phi: [Vec<Expr>; 3] = Default::default();
            for (axis, x) in steps {
                phi[axis.index()].push(x.clone());
            }
            let [p0, p1, p2] = phi.map(sum);
            let one = Expr::int(1);
            let z = Expr::int(0);
            [[one.clone(), p2.negated(), p1.clone()], [p2, one.clone(), p0.negated()], [p1.negated(), p0, one]]
                .map(|r| r.map(|x| if x.is_zero() { z.clone() } else { x }))
        }
        Orientation::Matrix(rows) => rows.clone(),
    }
}

/// The transpose of the elementary matrix (2.29)–(2.31): components before the
/// rotation from components after it.
fn elementary_transposed(axis: Axis, angle: &Expr) -> [[Expr; 3]; 3] {
    let c = Expr::Fun(crate::expr::Func::Cos, vec![angle.clone()]);
    let s = Expr::Fun(crate::expr::Func::Sin, vec![angle.clone()]);
    let ms = s.negated();
    let (o, z) = (Expr::int(1), Expr::int(0));
    match axis {
        Axis::X => [[o, z.clone(), z.clone()], [z.clone(), c.clone(), ms], [z, s, c]],
        Axis::Y => [[c.clone(), z.clone(), s], [z.clone(), o, z.clone()], [ms, z, c]],
        Axis::Z => [[c.clone(), ms, z.clone()], [s, c, z.clone()], [z.clone(), z, o]],
    }
}

fn identity() -> [[Expr; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| Expr::int(i128::from(i == j))))
}

fn mat_mul(a: &[[Expr; 3]; 3], b: &[[Expr; 3]; 3]) -> [[Expr; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| sum((0..3).map(|k| prod(&a[i][k], &b[k][j])).collect())))
}

/// A sum without zero terms, nested sums flattened.
fn sum(terms: Vec<Expr>) -> Expr {
    let mut out = Vec::new();
    for t in terms {
        match t {
            Expr::Add(ts) => out.extend(ts),
            t if t.is_zero() => {}
            t => out.push(t),
        }
    }
    match out.len() {
        0 => Expr::int(0),
        1 => out.pop().expect("one term"),
        _ => Expr::Add(out),
    }
}

/// A product without unit factors, numeric factors combined and first.
fn prod(a: &Expr, b: &Expr) -> Expr {
    if a.is_zero() || b.is_zero() {
        return Expr::int(0);
    }
    let (mut n, mut d) = (1i128, 1i128);
    let mut factors = Vec::new();
    for x in [a, b] {
        let xs = match x {
            Expr::Mul(fs) => fs.as_slice(),
            other => std::slice::from_ref(other),
        };
        for f in xs {
            match f {
                Expr::Num(p, q) => {
                    (n, d) = (n * p, d * q);
                    let g = gcd(n.abs(), d);
                    (n, d) = (n / g, d / g);
                }
                f => factors.push(f.clone()),
            }
        }
    }
    if n != 1 || d != 1 {
        factors.insert(0, Expr::Num(n, d));
    }
    match factors.len() {
        0 => Expr::int(1),
        1 => factors.pop().expect("one factor"),
        _ => Expr::Mul(factors),
    }
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 {
        a.max(1)
    } else {
        gcd(b, a % b)
    }
}
