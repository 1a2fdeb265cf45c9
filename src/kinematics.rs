//! Kinematics (notes ch. 2): Jacobians J_rq (2.11), ∂r/∂t, K_rq with the velocity-square
//! vector q̇_Q (2.15)–(2.17), velocities and accelerations of points; rotation matrices
//! A_IK from elementary rotations (2.29)–(2.40), small angles (2.49), angular
//! velocities in inertial and body components (2.54), (2.71) and rotation Jacobians.
//!
//! Angular velocities are built from the chain of elementary rotations: each rotation
//! rate θ̇ⱼ about its axis e_aⱼ, carried into the inertial frame by the rotations before
//! it and into the body frame by the rotations after it. That gives the compact forms
//! of Table 1 without any trigonometric simplification.
//!
//! The acceleration of a point r(q, t) is the full time derivative
//! a = J_rq q̈ + K_rq q̇_Q + 2 (∂J_rq/∂t) q̇ + ∂²r/∂t².

use symbolica::atom::Atom;

use crate::cas;
use crate::model::{Axis, Body, Frame, Model, Orientation};
use crate::simplify::simplify;

pub use crate::linalg::{dot, mat_mul, mat_vec, tilde, transpose, M3, V3};
/// A matrix of atoms, rows.
pub type Matrix = Vec<Vec<Atom>>;

/// The symbols of the derivation: coordinates, velocities, accelerations, time.
#[derive(Clone, Debug)]
pub struct Symbols {
    /// q
    pub q: Vec<String>,
    /// q̇ (`q_dot`)
    pub qd: Vec<String>,
    /// q̈ (`q_ddot`)
    pub qdd: Vec<String>,
    /// t
    pub t: String,
}

impl Symbols {
    /// The symbols of a model.
    pub fn of(m: &Model) -> Symbols {
        Symbols {
            q: m.coordinates.clone(),
            qd: m.coordinates.iter().map(|q| Model::velocity(q)).collect(),
            qdd: m.coordinates.iter().map(|q| Model::acceleration(q)).collect(),
            t: m.time.clone(),
        }
    }

    /// f, the number of coordinates.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// The total time derivative d/dt of an expression in q, q̇, t.
    pub fn dt(&self, a: &Atom) -> Atom {
        let mut out = cas::d(a, &self.t);
        for k in 0..self.dof() {
            out = out + cas::d(a, &self.q[k]) * cas::var(&self.qd[k]) + cas::d(a, &self.qd[k]) * cas::var(&self.qdd[k]);
        }
        simplify(&out)
    }

    /// The index pairs (i, j), i ≤ j, in the column order of K_rq (2.16).
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let f = self.dof();
        (0..f).flat_map(|i| (i..f).map(move |j| (i, j))).collect()
    }

    /// q̇_Q (2.17): q̇ᵢ q̇ⱼ for i ≤ j, with the factor 2 on mixed products.
    pub fn qdot_quadratic(&self) -> Vec<Atom> {
        self.pairs()
            .into_iter()
            .map(|(i, j)| {
                let p = cas::var(&self.qd[i]) * cas::var(&self.qd[j]);
                if i == j {
                    p
                } else {
                    Atom::num(2) * p
                }
            })
            .collect()
    }

    /// The atoms of q̇.
    pub fn qd_atoms(&self) -> Vec<Atom> {
        self.qd.iter().map(|s| cas::var(s)).collect()
    }

    /// The atoms of q̈.
    pub fn qdd_atoms(&self) -> Vec<Atom> {
        self.qdd.iter().map(|s| cas::var(s)).collect()
    }
}

/// Kinematics of a point r(q, t).
#[derive(Clone, Debug)]
pub struct PointKinematics {
    /// r, inertial components.
    pub position: V3,
    /// J_rq = ∂r/∂q, 3×f.
    pub jacobian: Matrix,
    /// ∂r/∂t.
    pub jacobian_t: V3,
    /// K_rq, 3 × f(f+1)/2 (2.16).
    pub k_matrix: Matrix,
    /// v = J_rq q̇ + ∂r/∂t (2.14).
    pub velocity: V3,
    /// a = J_rq q̈ + K_rq q̇_Q + 2 (∂J_rq/∂t) q̇ + ∂²r/∂t².
    pub acceleration: V3,
}

/// Orientation and angular velocity of a frame.
#[derive(Clone, Debug)]
pub struct Rotation {
    /// A_IK: body to inertial components.
    pub a_ik: M3,
    /// I ω, inertial components.
    pub omega: V3,
    /// K ω, body components.
    pub omega_body: V3,
    /// ∂(I ω)/∂q̇, 3×f.
    pub jacobian: Matrix,
    /// ∂(K ω)/∂q̇, 3×f.
    pub jacobian_body: Matrix,
    /// I ω̇ = d(I ω)/dt (contains q̈).
    pub angular_acceleration: V3,
}

/// Kinematics of a body: its centre of mass, and its frame if it has one.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// The body's name.
    pub name: String,
    /// Of the centre of mass S.
    pub point: PointKinematics,
    /// Of its frame.
    pub rotation: Option<Rotation>,
}

/// The kinematics stage: every body, frame and force application point.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// The symbols.
    pub symbols: Symbols,
    /// q̇_Q.
    pub qdot_quadratic: Vec<Atom>,
    /// One per body, in model order.
    pub bodies: Vec<BodyKinematics>,
    /// One per frame, in [`Model::frames`] order.
    pub frames: Vec<Rotation>,
    /// One per frame of interest, in [`Model::frames_of_interest`] order.
    pub frames_of_interest: Vec<FrameOfInterestKinematics>,
}

/// The pose, Jacobians and bias accelerations of a frame of interest (its point P and
/// frame K): rows 0–2 translational (∂v_P/∂q̇), rows 3–5 rotational (∂ω/∂q̇).
#[derive(Clone, Debug)]
pub struct FrameOfInterestKinematics {
    /// The name.
    pub name: String,
    /// r_P, inertial components.
    pub position: V3,
    /// A_IK.
    pub rotation: M3,
    /// [J_P; J_R], 6×f, inertial components.
    pub jacobian: Matrix,
    /// The same in K components: [A_IKᵀ J_P; K J_R].
    pub jacobian_body: Matrix,
    /// [a_P; ω̇] at q̈ = 0 (J̇ q̇ for a scleronomic model), inertial components.
    pub bias: Vec<Atom>,
    /// The same in K components.
    pub bias_body: Vec<Atom>,
}

/// Derives the kinematics of a model.
pub fn derive(m: &Model) -> Kinematics {
    derive_with_progress(m, &mut |_| {})
}

/// [`derive()`], telling `progress` about each frame and body as it starts.
pub fn derive_with_progress(m: &Model, progress: &mut dyn FnMut(&str)) -> Kinematics {
    let s = Symbols::of(m);
    let mut frames: Vec<Rotation> = Vec::new();
    for f in &m.frames {
        progress(&format!("frame {}", f.name));
        let r = frame(&s, f, f.parent.map(|p| &frames[p]));
        frames.push(r);
    }
    let bodies = m
        .bodies
        .iter()
        .map(|b| {
            progress(&format!("body {}", b.name));
            body(&s, m, b, &frames)
        })
        .collect();
    let frames_of_interest = m.frames_of_interest.iter().map(|foi| frame_of_interest(&s, m, foi, &frames)).collect();
    Kinematics { qdot_quadratic: s.qdot_quadratic(), symbols: s, bodies, frames, frames_of_interest }
}

/// A frame of interest on the expanded route: the point's kinematics and the frame's.
fn frame_of_interest(
    s: &Symbols,
    m: &Model,
    foi: &crate::model::FrameOfInterest,
    frames: &[Rotation],
) -> FrameOfInterestKinematics {
    let p = point(s, &m.flatten(m.site_placement(foi.point)).map(|e| cas::to_atom(&e)));
    let r = &frames[foi.frame];
    let zero_qdd: Vec<(String, Atom)> = s.qdd.iter().map(|a| (a.clone(), Atom::new())).collect();
    let at_rest = |x: &Atom| simplify(&cas::subs(x, &zero_qdd));
    let a_p: V3 = p.acceleration.clone().map(|x| at_rest(&x));
    let alpha: V3 = r.angular_acceleration.clone().map(|x| at_rest(&x));
    let at = transpose(&r.a_ik);
    let body = |v: &V3| mat_vec(&at, v).map(|x| simplify(&x));
    let column = |m: &Matrix, c: usize| -> V3 { std::array::from_fn(|i| m[i][c].clone()) };
    let f = s.dof();
    let jp_body: Vec<V3> = (0..f).map(|c| body(&column(&p.jacobian, c))).collect();
    let mut jacobian = p.jacobian.clone();
    jacobian.extend(r.jacobian.iter().cloned());
    let mut jacobian_body: Matrix = (0..3).map(|i| jp_body.iter().map(|col| col[i].clone()).collect()).collect();
    jacobian_body.extend(r.jacobian_body.iter().cloned());
    FrameOfInterestKinematics {
        name: foi.name.clone(),
        position: p.position.clone(),
        rotation: r.a_ik.clone(),
        jacobian,
        jacobian_body,
        bias: a_p.iter().chain(&alpha).cloned().collect(),
        bias_body: body(&a_p).into_iter().chain(body(&alpha)).collect(),
    }
}

fn body(s: &Symbols, m: &Model, b: &Body, frames: &[Rotation]) -> BodyKinematics {
    BodyKinematics {
        name: b.name.clone(),
        point: point(s, &m.flatten(&b.position).map(|e| cas::to_atom(&e))),
        rotation: b.frame.map(|f| frames[f].clone()),
    }
}

/// The kinematics of a point given by its inertial position.
pub fn point(s: &Symbols, r: &V3) -> PointKinematics {
    let position = r.clone().map(|x| simplify(&x));
    let jacobian: Matrix = position
        .iter()
        .map(|x| {
            let deps = cas::depends_on(x, &s.q);
            (0..s.q.len())
                .map(|j| if deps.contains(&j) { simplify(&cas::d(x, &s.q[j])) } else { Atom::new() })
                .collect()
        })
        .collect();
    let jacobian_t = position.clone().map(|x| simplify(&cas::d(&x, &s.t)));
    // ∂J_i/∂q_j is taken only where the entry J_i contains q_j (else it is zero): a
    // chain's entries each hold few coordinates, and K_rq has f(f+1)/2 columns.
    let k_matrix: Matrix = jacobian
        .iter()
        .map(|row| {
            let deps: Vec<Vec<usize>> = row.iter().map(|x| cas::depends_on(x, &s.q)).collect();
            let entry = |i: usize, j: usize| {
                if deps[i].contains(&j) {
                    simplify(&cas::d(&row[i], &s.q[j]))
                } else {
                    Atom::new()
                }
            };
            s.pairs().into_iter().map(|(i, j)| entry(i, j)).collect()
        })
        .collect();
    let qd = s.qd_atoms();
    let velocity: V3 = std::array::from_fn(|i| simplify(&(dot(&jacobian[i], &qd) + &jacobian_t[i])));
    let qq = s.qdot_quadratic();
    let acceleration: V3 = std::array::from_fn(|i| {
        let jt_qd: Atom = jacobian[i].iter().zip(&qd).fold(Atom::new(), |acc, (j, v)| acc + cas::d(j, &s.t) * v);
        simplify(
            &(dot(&jacobian[i], &s.qdd_atoms())
                + dot(&k_matrix[i], &qq)
                + Atom::num(2) * jt_qd
                + cas::d(&jacobian_t[i], &s.t)),
        )
    });
    PointKinematics { position, jacobian, jacobian_t, k_matrix, velocity, acceleration }
}

/// The elementary rotation matrix (2.29)–(2.31): components in the rotated frame
/// from components in the frame before the rotation.
pub fn elementary(axis: Axis, angle: &Atom) -> M3 {
    let (c, s) = (cas::cos(angle), cas::sin(angle));
    let (o, z) = (Atom::num(1), Atom::new());
    let ms = -&s;
    match axis {
        Axis::X => [[o, z.clone(), z.clone()], [z.clone(), c.clone(), s], [z, ms, c]],
        Axis::Y => [[c.clone(), z.clone(), ms], [z.clone(), o, z.clone()], [s, z, c]],
        Axis::Z => [[c.clone(), s, z.clone()], [ms, c, z.clone()], [z.clone(), z, o]],
    }
}

/// The identity matrix.
pub fn identity() -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| Atom::num(i64::from(i == j))))
}

fn unit(axis: Axis) -> V3 {
    std::array::from_fn(|i| Atom::num(i64::from(i == axis.index())))
}

fn add3(a: &V3, b: &V3) -> V3 {
    std::array::from_fn(|i| simplify(&(&a[i] + &b[i])))
}

/// The axial vector of the skew-symmetric part of W.
pub fn axial(w: &M3) -> V3 {
    let half = |a: &Atom, b: &Atom| simplify(&((a - b) / Atom::num(2)));
    [half(&w[2][1], &w[1][2]), half(&w[0][2], &w[2][0]), half(&w[1][0], &w[0][1])]
}

/// (A_PK, ω relative to the parent in P components, the same in K components).
pub(crate) fn relative(s: &Symbols, o: &Orientation) -> (M3, V3, V3) {
    match o {
        Orientation::Rotations { steps, small_angles: false } => {
            let e: Vec<M3> = steps.iter().map(|(a, x)| elementary(*a, &cas::to_atom(x))).collect();
            let rates: Vec<Atom> = steps.iter().map(|(_, x)| s.dt(&cas::to_atom(x))).collect();
            let mut a_pk = identity();
            let mut omega_p = zero3();
            for (j, (axis, _)) in steps.iter().enumerate() {
                let carried = mat_vec(&a_pk, &unit(*axis));
                omega_p = add3(&omega_p, &carried.map(|x| &x * &rates[j]));
                a_pk = mat_mul(&a_pk, &transpose(&e[j]));
            }
            let mut omega_k = zero3();
            let mut after = identity();
            for (j, (axis, _)) in steps.iter().enumerate().rev() {
                let carried = mat_vec(&after, &unit(*axis));
                omega_k = add3(&omega_k, &carried.map(|x| &x * &rates[j]));
                after = mat_mul(&after, &e[j]);
            }
            (a_pk, omega_p, omega_k)
        }
        Orientation::Rotations { steps, small_angles: true } => {
            let mut phi = zero3();
            let mut rate = zero3();
            for (axis, x) in steps {
                let x = cas::to_atom(x);
                phi[axis.index()] = simplify(&(&phi[axis.index()] + &x));
                rate[axis.index()] = simplify(&(&rate[axis.index()] + s.dt(&x)));
            }
            let a_pk = add_m(&identity(), &tilde(&phi));
            let omega_k = mat_vec(&transpose(&a_pk), &rate);
            (a_pk, rate, omega_k)
        }
        Orientation::Matrix(rows) => {
            let a_pk: M3 = rows.clone().map(|r| r.map(|x| simplify(&cas::to_atom(&x))));
            let a_dot: M3 = a_pk.clone().map(|r| r.map(|x| s.dt(&x)));
            let omega_p = axial(&mat_mul(&a_dot, &transpose(&a_pk)));
            let omega_k = mat_vec(&transpose(&a_pk), &omega_p);
            (a_pk, omega_p, omega_k)
        }
    }
}

fn zero3() -> V3 {
    [Atom::new(), Atom::new(), Atom::new()]
}

fn add_m(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| simplify(&(&a[i][j] + &b[i][j]))))
}

fn frame(s: &Symbols, f: &Frame, parent: Option<&Rotation>) -> Rotation {
    let (a_pk, omega_rel_p, omega_rel_k) = relative(s, &f.orientation);
    let (a_ik, omega, omega_body) = match parent {
        None => (a_pk, omega_rel_p, omega_rel_k),
        Some(p) => {
            let a_ik = mat_mul(&p.a_ik, &a_pk);
            let omega = add3(&p.omega, &mat_vec(&p.a_ik, &omega_rel_p));
            let omega_body = add3(&mat_vec(&transpose(&a_pk), &p.omega_body), &omega_rel_k);
            (a_ik, omega, omega_body)
        }
    };
    let jac = |w: &V3| -> Matrix { w.iter().map(|x| s.qd.iter().map(|v| simplify(&cas::d(x, v))).collect()).collect() };
    Rotation {
        jacobian: jac(&omega),
        jacobian_body: jac(&omega_body),
        angular_acceleration: omega.clone().map(|x| s.dt(&x)),
        a_ik,
        omega,
        omega_body,
    }
}

/// Turns every inertia written in an `inertia_frame` H into the components of the
/// body's frame K: I_K = A_KH I_H A_KHᵀ, A_KH = A_CKᵀ A_CH through the frames' nearest
/// common ancestor C (the builder has checked that no frame between them moves).
pub fn inertia_in_body_frames(m: &mut Model) {
    let s = Symbols::of(m);
    let down_from_common = |a: usize, b: usize| -> (M3, M3) {
        let (below_a, below_b) = crate::model::frames_between(&m.frames, a, b);
        let rotation = |chain: &[usize]| {
            chain.iter().rev().fold(identity(), |acc, &k| mat_mul(&acc, &relative(&s, &m.frames[k].orientation).0))
        };
        (rotation(&below_a), rotation(&below_b))
    };
    let mut updates = Vec::new();
    for (i, b) in m.bodies.iter().enumerate() {
        let (Some(k), Some(h), Some(inertia)) = (b.frame, b.inertia_frame, &b.inertia) else { continue };
        let (a_ck, a_ch) = down_from_common(k, h);
        let a_kh = mat_mul(&transpose(&a_ck), &a_ch);
        let i_h: M3 = inertia.clone().map(|r| r.map(|x| cas::to_atom(&x)));
        let i_k = mat_mul(&mat_mul(&a_kh, &i_h), &transpose(&a_kh));
        updates.push((i, i_k.map(|r| r.map(|x| cas::to_expr(&simplify(&x))))));
    }
    for (i, i_k) in updates {
        m.bodies[i].inertia = Some(i_k);
        m.bodies[i].inertia_frame = None;
    }
}
