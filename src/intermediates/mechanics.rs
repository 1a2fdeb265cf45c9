//! Kinematics and the projected Newton–Euler equations on the list of intermediates.
//!
//! Frames, one elementary rotation at a time (notes 2.29–2.40): with E the elementary
//! matrix (parent to child components) of angle θ about axis e,
//!
//! - A_IK = A_IP Eᵀ, each entry a named intermediate;
//! - K ω = E P ω_P + e θ̇ (body components) and I ω = I ω_P + A_IP e θ̇;
//! - their q̇-Jacobians column by column the same way (J_R, notes 2.71);
//! - the angular accelerations at q̈ = 0 ("bias"): K α = E P α_P + (E P ω_P) × e θ̇ +
//!   e θ̈|q̈=0 and I α = I α_P + (I ω_P × A_IP e) θ̇ + A_IP e θ̈|q̈=0.
//!
//! Small-angle (notes 2.49) and `matrix` frames enter the same recursion with their
//! own relative matrix and angular velocity, as kinematics.rs defines them:
//! A_PK = I + φ̃ with P ω_rel = φ̇ and K ω_rel = A_PKᵀ φ̇, or the user's A_PK with
//! P ω_rel the axial vector of the skew part of Ȧ_PK A_PKᵀ and K ω_rel = A_PKᵀ P ω_rel
//! (no orthogonality is asked of A_PK, as on the expanded route). Neither satisfies
//! Ȧ_IK = A_IK K ω̃ in general, so for such a frame and every frame below it
//! ("general" frames) what the recursions take from that relation is taken from the
//! definitions instead, by the chain rule through the list ([`Tape::diff`]):
//!
//! - K α and I α: d/dt of K ω and I ω at q̈ = 0;
//! - a point placed in a general frame, r = r_F + d with d = A_IK c: J = J_F + ∂d/∂q,
//!   ∂r/∂t = ∂r_F/∂t + ∂d/∂t and a = a_F + d/dt (J_d q̇ + ∂d/∂t) at q̈ = 0;
//! - the rotational part of h of a body in a general frame by Lagrange's equations
//!   (d/dt ∂T_R/∂q̇ − ∂T_R/∂q, T_R = ½ K ωᵀ Θ K ω), which the projection
//!   J_Rᵀ (Θ K α + K ω × Θ K ω) equals only for exact rotations;
//! - a frame of interest's rotational bias in K components A_IKᵀ I α.
//!
//! A model with such a frame takes the body-by-body M and h below.
//!
//! Points placed as r_P = r_F + A_IK c (notes 2.2.1, the `{"from", "in", "offset"}`
//! placement) with d = A_IK c:
//!
//! - J_P = J_F + I J_R × d + A_IK ∂c/∂q (∂(A_IK c)/∂qⱼ = (I J_R)ⱼ × d + A_IK ∂c/∂qⱼ);
//! - a_P|q̈=0 = a_F + I α × d + I ω × (I ω × d) + 2 I ω × A_IK ċ + A_IK c̈|q̈=0.
//!
//! A point given by its inertial components is the placement from the origin in
//! inertial components (A_IK = I, d = c).
//!
//! Equations of motion (the Newton–Euler route; notes 3.139 with d'Alembert's forces),
//! by the recursions of `mechanics/recursive.rs` whenever every frame is a sequence
//! of elementary rotations:
//!
//! - h by the backward recursion of forces and moments: the sites' accelerations at
//!   q̈ = 0 minus gravity outwards in the components of each placement's own frame,
//!   the forces m (a − g) summed inwards over the placement tree, their moments and the
//!   bodies' Θ α + ω × Θ ω summed inwards over the frame tree, projected on each
//!   rotation's axis (h_i = Σ_k ∂θ_k/∂q_i τ_k + Σ_s ∂c_s/∂q_i · F_s). General: any tree
//!   of frames, any placements, angles and offsets functions of q and t.
//! - M by composite rigid bodies (O(n²) named entries) where each rotation whose angle
//!   depends on q turns everything placed from one site P_k rigidly and each offset
//!   that depends on q is a slide, affine in one coordinate with coefficients free of q
//!   (serial arms, URDF robots, the spatial chain, prismatic joints): the composite
//!   inertia about P_k accumulated tip to base (a rotation and a Steiner shift per
//!   site), then M_kl the moment of the unit motion k carried to rotation l, on l's
//!   axis, or its force on the axis of slide l.
//! - Elsewhere (offsets that depend on q otherwise, e.g. l sin q in inertial
//!   components, or a rotation that turns bodies about different points) M is the
//!   body-by-body sum M = Σ m J_Sᵀ J_S + K J_Rᵀ Θ K J_R of the Jacobians above, O(n³)
//!   terms.
//!
//! Potential and dissipation add ∂V_pot/∂q + ∂D/∂q̇ to h. No product of rotation
//! matrices is expanded.

use symbolica::atom::Atom;

use super::tape::Tape;
use crate::cas;
use crate::energy::{self, Energies};
use crate::expr::Expr;
use crate::kinematics::{
    self, dot, BodyKinematics, FrameOfInterestKinematics, Kinematics, Matrix, PointKinematics, Rotation, Symbols, M3,
    V3,
};
use crate::lagrange::Eom;
use crate::linalg::cross;
use crate::model::{Application, Axis, Model, Orientation, Placement, Site, Vec3};

mod recursive;

/// The derivation on intermediates.
pub struct Output {
    /// The intermediates.
    pub tape: Tape,
    /// Kinematics, in intermediates.
    pub kinematics: Kinematics,
    /// T, V, D, Q, in intermediates.
    pub energies: Energies,
    /// M, h, Q, in intermediates.
    pub eom: Eom,
    /// Of each point of `points`, then of each body's centre of mass: r, the columns
    /// ∂r/∂q_j and ∂r/∂t (for the constraints stated geometrically).
    pub sites: Vec<(V3, Vec<V3>, V3)>,
    /// Of each frame: A_IK, the columns ∂(I ω)/∂q̇_j and I ω at q̇ = 0.
    pub frames: Vec<(M3, Vec<V3>, V3)>,
}

/// A frame's quantities.
#[derive(Clone)]
struct FrameQ {
    name: String,
    a: M3,
    w: V3,
    w_i: V3,
    jr: Vec<V3>,
    jr_i: Vec<V3>,
    wt: V3,
    wt_i: V3,
    alpha: V3,
    alpha_i: V3,
    /// The node of [`Engine::nodes`] whose components `w` and `alpha` are in.
    node: usize,
    /// Whether this frame or one above it is a small-angle or `matrix` frame: then
    /// Ȧ_IK = A_IK K ω̃ need not hold, and what depends on A_IK is differentiated
    /// through the list instead.
    general: bool,
}

/// One elementary rotation of the frame tree: the child's components from the parent
/// node's by `theta` about `axis`, with cosine `c` and sine `s` (named entries).
struct Node {
    parent: usize,
    axis: Axis,
    c: Atom,
    s: Atom,
    theta: Atom,
    label: String,
}

/// A point's quantities (inertial components).
#[derive(Clone)]
struct PointQ {
    r: V3,
    j: Vec<V3>,
    jt: V3,
    a: V3,
}

const XYZ: [&str; 3] = ["x", "y", "z"];

fn zero3() -> V3 {
    [Atom::new(), Atom::new(), Atom::new()]
}

fn is_zero3(v: &V3) -> bool {
    v.iter().all(Atom::is_zero)
}

fn add3(a: &V3, b: &V3) -> V3 {
    std::array::from_fn(|i| &a[i] + &b[i])
}

fn scale3(a: &V3, s: &Atom) -> V3 {
    std::array::from_fn(|i| &a[i] * s)
}

fn mat_vec(a: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| dot(&a[i], v))
}

fn mat_t_vec(a: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| (0..3).fold(Atom::new(), |acc, k| acc + &a[k][i] * &v[k]))
}

struct Engine<'a> {
    m: &'a Model,
    s: Symbols,
    tape: Tape,
    zero_qdd: Vec<(String, Atom)>,
    /// The frame tree, one node per elementary rotation; node 0 is the inertial frame.
    nodes: Vec<Node>,
    /// Whether every frame is a sequence of elementary rotations (then the recursions
    /// apply).
    elementary: bool,
    /// How often each base name of the recursions was asked for.
    fresh: std::collections::HashMap<String, usize>,
}

impl Engine<'_> {
    fn bind3(&mut self, v: V3, name: &str) -> V3 {
        let [a, b, c] = v;
        [self.bind(a, name, 0), self.bind(b, name, 1), self.bind(c, name, 2)]
    }

    fn bind(&mut self, a: Atom, name: &str, i: usize) -> Atom {
        self.tape.bind(a, &format!("{name}_{}", XYZ[i]))
    }

    /// d/dt at q̈ = 0 of a model expression (no intermediates in it).
    fn bias_rate(&self, a: &Atom) -> Atom {
        cas::subs(&self.s.dt(a), &self.zero_qdd)
    }

    fn inertial(&self) -> FrameQ {
        let f = self.s.dof();
        FrameQ {
            name: String::new(),
            a: kinematics::identity(),
            w: zero3(),
            w_i: zero3(),
            jr: vec![zero3(); f],
            jr_i: vec![zero3(); f],
            wt: zero3(),
            wt_i: zero3(),
            alpha: zero3(),
            alpha_i: zero3(),
            node: 0,
            general: false,
        }
    }

    /// d/dt at q̈ = 0 of an atom in the model's symbols and the entries, through the
    /// list: Σₖ ∂a/∂qₖ q̇ₖ + ∂a/∂t.
    fn rate(&mut self, a: &Atom) -> Atom {
        let s = self.s.clone();
        let mut terms: Vec<Atom> =
            s.q.iter()
                .zip(&s.qd)
                .map(|(q, v)| {
                    let i = self.tape.var(q);
                    self.tape.diff(a, i) * cas::var(v)
                })
                .collect();
        let t = self.tape.var(&s.t);
        terms.push(self.tape.diff(a, t));
        cas::expand(&cas::sum(terms))
    }

    fn rate3(&mut self, v: &V3) -> V3 {
        let [a, b, c] = v;
        [self.rate(a), self.rate(b), self.rate(c)]
    }

    /// The frame after one relative rotation A_PK with relative angular velocity
    /// `wp` (P components) and `wk` (K components), both model expressions; `general`
    /// for a frame at or below a small-angle or `matrix` frame.
    fn step(&mut self, p: &FrameQ, a_pk: &M3, wp: &V3, wk: &V3, name: &str, general: bool) -> FrameQ {
        let s = self.s.clone();
        let f = s.dof();
        let a: M3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| (0..3).fold(Atom::new(), |acc, k| acc + &p.a[i][k] * &a_pk[k][j]))
        });
        let a: M3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| self.tape.bind(a[i][j].clone(), &format!("A_{name}_{}{}", i + 1, j + 1)))
        });
        // ω relative, in inertial components: A_IP wp.
        let rel_i = mat_vec(&p.a, wp);
        let carried = mat_t_vec(a_pk, &p.w);
        let carried = self.bind3(carried, &format!("wP_{name}"));
        let w = self.bind3(add3(&carried, wk), &format!("w_{name}"));
        let w_i = self.bind3(add3(&p.w_i, &rel_i), &format!("wI_{name}"));
        let zero_qd: Vec<(String, Atom)> = s.qd.iter().map(|v| (v.clone(), Atom::new())).collect();
        let mut jr = Vec::with_capacity(f);
        let mut jr_i = Vec::with_capacity(f);
        for c in 0..f {
            let dk: V3 = std::array::from_fn(|x| cas::d(&wk[x], &s.qd[c]));
            let dp: V3 = std::array::from_fn(|x| cas::d(&wp[x], &s.qd[c]));
            let body = add3(&mat_t_vec(a_pk, &p.jr[c]), &dk);
            let q = &s.q[c];
            jr.push(self.bind3(body, &format!("JR_{name}_{q}")));
            let inertial = add3(&p.jr_i[c], &mat_vec(&p.a, &dp));
            jr_i.push(self.bind3(inertial, &format!("JRI_{name}_{q}")));
        }
        let wk_t: V3 = wk.clone().map(|x| cas::subs(&x, &zero_qd));
        let wp_t: V3 = wp.clone().map(|x| cas::subs(&x, &zero_qd));
        let wt = self.bind3(add3(&mat_t_vec(a_pk, &p.wt), &wk_t), &format!("wt_{name}"));
        let wt_i = self.bind3(add3(&p.wt_i, &mat_vec(&p.a, &wp_t)), &format!("wtI_{name}"));
        let (alpha, alpha_i) = if general {
            // The definitions of kinematics.rs: K α and I α the time derivatives of K ω
            // and I ω (at q̈ = 0), taken through the list.
            let (alpha, alpha_i) = (self.rate3(&w), self.rate3(&w_i));
            (alpha, alpha_i)
        } else {
            // K α = A_PKᵀ α_P + (A_PKᵀ ω_P) × ω_rel + ω̇_rel; I α = I α_P + I ω_P × (A_IP wp) + A_IP ẇp.
            let wk_dot: V3 = wk.clone().map(|x| self.bias_rate(&x));
            let wp_dot: V3 = wp.clone().map(|x| self.bias_rate(&x));
            let alpha = add3(&add3(&mat_t_vec(a_pk, &p.alpha), &cross(&carried, wk)), &wk_dot);
            let alpha_i = add3(&add3(&p.alpha_i, &cross(&p.w_i, &rel_i)), &mat_vec(&p.a, &wp_dot));
            (alpha, alpha_i)
        };
        let alpha = self.bind3(alpha, &format!("al_{name}"));
        let alpha_i = self.bind3(alpha_i, &format!("alI_{name}"));
        FrameQ { name: name.to_string(), a, w, w_i, jr, jr_i, wt, wt_i, alpha, alpha_i, node: p.node, general }
    }

    fn frame(&mut self, parent: &FrameQ, name: &str, o: &Orientation) -> FrameQ {
        match o {
            Orientation::Rotations { steps, small_angles: false } => {
                let mut cur = parent.clone();
                for (k, (axis, angle)) in steps.iter().enumerate() {
                    let theta = cas::to_atom(angle);
                    if theta.is_zero() {
                        continue;
                    }
                    // cos(-x) = cos x and sin(-x) = -sin x share the entries of x.
                    let (arg, flip) = cas::unsigned(&theta);
                    let tag = match cas::to_expr(&arg) {
                        Expr::Sym(q) => q,
                        _ => format!("{name}_{}", k + 1),
                    };
                    let c = self.tape.bind(cas::cos(&arg), &format!("c_{tag}"));
                    let sn = self.tape.bind(cas::sin(&arg), &format!("s_{tag}"));
                    let sn = if flip { -sn } else { sn };
                    let a_pk = elementary_t(*axis, &c, &sn);
                    let e: V3 = std::array::from_fn(|i| Atom::num(i64::from(i == axis.index())));
                    let rate = self.s.dt(&theta);
                    let wk = scale3(&e, &rate);
                    let label = if k + 1 == steps.len() { name.to_string() } else { format!("{name}{}", k + 1) };
                    let parent = cur.node;
                    let general = cur.general;
                    cur = self.step(&cur, &a_pk, &wk.clone(), &wk, &label, general);
                    self.nodes.push(Node { parent, axis: *axis, c, s: sn, theta, label });
                    cur.node = self.nodes.len() - 1;
                }
                cur.name = name.to_string();
                cur
            }
            other => {
                let (a_pk, wp, wk) = kinematics::relative(&self.s, other);
                self.elementary = false;
                self.step(parent, &a_pk, &wp, &wk, name, true)
            }
        }
    }

    /// A placement I r = I r_from + A_IK c; inertial components are the placement
    /// from the origin in inertial components.
    fn place(&mut self, p: &Placement, frames: &[FrameQ], sites: &Sites, name: &str) -> PointQ {
        let base = p.from.map(|site| sites.get(site).clone());
        let inertial = self.inertial();
        let fr = p.frame.map_or(&inertial, |i| &frames[i]).clone();
        self.relative(base, &fr, &p.offset, name)
    }

    fn relative(&mut self, base: Option<PointQ>, fr: &FrameQ, offset: &Vec3, name: &str) -> PointQ {
        let s = self.s.clone();
        let f = s.dof();
        let base = base.unwrap_or_else(|| PointQ { r: zero3(), j: vec![zero3(); f], jt: zero3(), a: zero3() });
        let c: V3 = offset.clone().map(|x| cas::to_atom(&x));
        let d = self.bind3(mat_vec(&fr.a, &c), &format!("d_{name}"));
        let r = self.bind3(add3(&base.r, &d), &format!("r_{name}"));
        if fr.general {
            return self.relative_general(base, &d, r, name);
        }
        let mut j = Vec::with_capacity(f);
        for col in 0..f {
            let dc: V3 = c.clone().map(|x| cas::d(&x, &s.q[col]));
            let mut e = add3(&base.j[col], &cross(&fr.jr_i[col], &d));
            if !is_zero3(&dc) {
                e = add3(&e, &mat_vec(&fr.a, &dc));
            }
            j.push(self.bind3(e, &format!("J_{name}_{}", s.q[col])));
        }
        let ct: V3 = c.clone().map(|x| cas::d(&x, &s.t));
        let jt = add3(&add3(&base.jt, &cross(&fr.wt_i, &d)), &mat_vec(&fr.a, &ct));
        let jt = self.bind3(jt, &format!("vt_{name}"));
        let cd: V3 = c.clone().map(|x| s.dt(&x));
        let cdd: V3 = c.clone().map(|x| self.bias_rate(&s.dt(&x)));
        let wd = self.bind3(cross(&fr.w_i, &d), &format!("wd_{name}"));
        let mut a = add3(&add3(&base.a, &cross(&fr.alpha_i, &d)), &cross(&fr.w_i, &wd));
        if !is_zero3(&cd) {
            let acd = mat_vec(&fr.a, &cd);
            a = add3(&add3(&a, &scale3(&cross(&fr.w_i, &acd), &Atom::num(2))), &mat_vec(&fr.a, &cdd));
        }
        let a = self.bind3(a, &format!("aS_{name}"));
        PointQ { r, j, jt, a }
    }

    /// The contact point P = C + arm(e) of the rolling wheel of point `p`, e = A_IK
    /// e_axis, on the list: the arm's entries are those of the rolling rows
    /// (`constraints::rows`), P's own (geometric) velocity and bias by the list's chain
    /// rule.
    fn contact(&mut self, p: usize, frames: &[FrameQ], sites: &Sites) -> PointQ {
        let m = self.m;
        let r = m.contact_of(p).expect("a contact point");
        let name = m.points[p].name.clone();
        let centre = sites.get(Site::Body(r.body)).clone();
        let fr = &frames[m.bodies[r.body].frame.expect("validated: a wheel has a frame")];
        let arm = self.contact_arm(r, fr);
        let s = self.s.clone();
        let f = s.dof();
        let position = self.bind3(add3(&centre.r, &arm), &format!("r_{name}"));
        let mut j = Vec::with_capacity(f);
        let mut rate: V3 = zero3();
        for col in 0..f {
            let v = self.tape.var(&s.q[col]);
            let da: V3 = std::array::from_fn(|k| self.tape.diff(&arm[k], v));
            rate = add3(&rate, &scale3(&da, &cas::var(&s.qd[col])));
            j.push(self.bind3(add3(&centre.j[col], &da), &format!("J_{name}_{}", s.q[col])));
        }
        let tv = self.tape.var(&s.t);
        let dat: V3 = std::array::from_fn(|k| self.tape.diff(&arm[k], tv));
        rate = add3(&rate, &dat);
        let jt = self.bind3(add3(&centre.jt, &dat), &format!("vt_{name}"));
        // d/dt of the arm's rate at q̈ = 0 (its entries hold q and t only).
        let bias: V3 = std::array::from_fn(|k| {
            let mut terms = vec![self.tape.diff(&rate[k], tv)];
            for col in 0..f {
                let v = self.tape.var(&s.q[col]);
                terms.push(self.tape.diff(&rate[k], v) * cas::var(&s.qd[col]));
            }
            cas::sum(terms)
        });
        let a = self.bind3(add3(&centre.a, &bias), &format!("aS_{name}"));
        PointQ { r: position, j, jt, a }
    }

    /// P − C = −R u/|u| − ρ n, u = n − s e, s = n·e, inertial components, named as the
    /// rolling rows name them.
    fn contact_arm(&mut self, r: &crate::model::Rolling, fr: &FrameQ) -> V3 {
        use symbolica::atom::AtomCore;
        let body = &self.m.bodies[r.body].name;
        let n = crate::constraints::rows::unit_normal(r);
        let e: V3 = std::array::from_fn(|i| fr.a[i][r.axis.index()].clone());
        let sn = self.tape.bind(cas::expand(&dot(&n, &e)), &format!("s_{body}"));
        let width = self.tape.bind((Atom::num(1) - &sn * &sn).pow(Atom::num((1, 2))), &format!("w_{body}"));
        let (radius, tube) = (cas::to_atom(&r.radius), cas::to_atom(&r.tube));
        let inv_width = Atom::num(1) / &width;
        std::array::from_fn(|k| {
            let u = &n[k] - &sn * &e[k];
            let x = -(&radius * &inv_width * &u) - &tube * &n[k];
            self.tape.bind(cas::expand(&x), &format!("P{}_{body}", XYZ[k]))
        })
    }

    /// The wheel's material point at a force's placement from a contact point:
    /// the point's position, with the Jacobian J_C + J_R × (r − r_C) of the point fixed
    /// in the wheel that is there (it does not move along the rim).
    fn material(&mut self, p: &Placement, frames: &[FrameQ], sites: &Sites, name: &str) -> PointQ {
        let m = self.m;
        let Some(Site::Point(c)) = p.from else { unreachable!("a placement from a contact point") };
        let wheel = m.contact_of(c).expect("a contact point").body;
        let at = if p.offset.iter().all(Expr::is_zero) {
            sites.get(Site::Point(c)).clone()
        } else {
            self.place(p, frames, sites, name)
        };
        let centre = sites.get(Site::Body(wheel)).clone();
        let fr = &frames[m.bodies[wheel].frame.expect("validated: a wheel has a frame")];
        let d: V3 = std::array::from_fn(|k| &at.r[k] - &centre.r[k]);
        let f = self.s.dof();
        let j = (0..f).map(|col| add3(&centre.j[col], &cross(&fr.jr_i[col], &d))).collect();
        let jt = add3(&centre.jt, &cross(&fr.wt_i, &d));
        PointQ { r: at.r, j, jt, a: zero3() }
    }
}

impl Engine<'_> {
    /// The placement r = r_F + d, d = A_IK c, in a frame at or below a small-angle or
    /// `matrix` frame: the definitions of kinematics.rs (J = ∂r/∂q, ∂r/∂t and
    /// a = d/dt v at q̈ = 0) with the derivatives of d taken through the list, since
    /// ∂(A_IK c)/∂qⱼ = (I J_R)ⱼ × d + A_IK ∂c/∂qⱼ needs an orthogonal A_IK whose Ȧ
    /// is I ω̃ A_IK.
    fn relative_general(&mut self, base: PointQ, d: &V3, r: V3, name: &str) -> PointQ {
        let s = self.s.clone();
        let mut j = Vec::with_capacity(s.dof());
        let mut v: V3 = zero3();
        for (col, (q, qd)) in s.q.iter().zip(&s.qd).enumerate() {
            let i = self.tape.var(q);
            let jd: V3 = std::array::from_fn(|x| self.tape.diff(&d[x], i));
            v = add3(&v, &scale3(&jd, &cas::var(qd)));
            j.push(self.bind3(add3(&base.j[col], &jd), &format!("J_{name}_{q}")));
        }
        let t = self.tape.var(&s.t);
        let jtd: V3 = std::array::from_fn(|x| self.tape.diff(&d[x], t));
        let jt = self.bind3(add3(&base.jt, &jtd), &format!("vt_{name}"));
        let vd = self.bind3(add3(&v, &jtd), &format!("vd_{name}"));
        let ad = self.rate3(&vd);
        let a = self.bind3(add3(&base.a, &ad), &format!("aS_{name}"));
        PointQ { r, j, jt, a }
    }
}

/// Eᵀ (child to parent components) of the elementary rotation with cosine `c` and sine `s`.
fn elementary_t(axis: Axis, c: &Atom, s: &Atom) -> M3 {
    let (o, z) = (Atom::num(1), Atom::new());
    let ms = -s;
    match axis {
        Axis::X => [[o, z.clone(), z.clone()], [z.clone(), c.clone(), ms], [z, s.clone(), c.clone()]],
        Axis::Y => [[c.clone(), z.clone(), s.clone()], [z.clone(), o, z.clone()], [ms, z, c.clone()]],
        Axis::Z => [[c.clone(), ms, z.clone()], [s.clone(), c.clone(), z.clone()], [z.clone(), z, o]],
    }
}

fn v3_dot_col(j: &[V3], c: usize, v: &V3) -> Atom {
    dot(&j[c], v)
}

/// Derives kinematics, energies and equations of motion on intermediates; with
/// `k_matrix`, also K_rq (by differentiating the Jacobians through the list).
pub fn derive(m: &Model, k_matrix: bool) -> Output {
    let s = Symbols::of(m);
    let f = s.dof();
    let mut taken: Vec<String> = m.parameters.iter().map(|(n, _)| n.clone()).collect();
    taken.extend(m.inputs.iter().cloned());
    taken.extend(m.bodies.iter().map(|b| b.name.clone()));
    taken.extend(m.frames.iter().map(|fr| fr.name.clone()));
    taken.extend(m.points.iter().map(|p| p.name.clone()));
    taken.extend(m.latex.iter().map(|(n, _)| n.clone()));
    let zero_qdd = s.qdd.iter().map(|a| (a.clone(), Atom::new())).collect();
    let root_node =
        Node { parent: 0, axis: Axis::X, c: Atom::num(1), s: Atom::new(), theta: Atom::new(), label: "I".to_string() };
    let mut e = Engine {
        m,
        s: s.clone(),
        tape: Tape::new(&s, taken),
        zero_qdd,
        nodes: vec![root_node],
        elementary: true,
        fresh: Default::default(),
    };
    let root = e.inertial();
    let mut frames: Vec<FrameQ> = Vec::new();
    for fr in &m.frames {
        let parent = fr.parent.map_or(root.clone(), |p| frames[p].clone());
        let q = e.frame(&parent, &fr.name, &fr.orientation);
        frames.push(q);
    }
    // Points and bodies, each after the one it is placed from.
    let mut sites = Sites { points: vec![None; m.points.len()], bodies: vec![None; m.bodies.len()] };
    for &site in &m.placement_order {
        let name = m.site_name(site).to_string();
        let q = match site {
            Site::Point(i) if m.contact_of(i).is_some() => e.contact(i, &frames, &sites),
            _ => e.place(m.site_placement(site), &frames, &sites, &name),
        };
        match site {
            Site::Point(i) => sites.points[i] = Some(q),
            Site::Body(i) => sites.bodies[i] = Some(q),
        }
    }
    let bodies: Vec<PointQ> = sites.bodies.iter().map(|b| b.clone().expect("every body is placed")).collect();
    let eom_parts = if e.elementary {
        let tree = recursive::Tree::new(&e, &frames);
        let acc = recursive::accelerations(&mut e, &frames, &tree);
        let h = recursive::bias_forces(&mut e, &frames, &tree, &acc);
        let mass = match recursive::mass_matrix(&mut e, &frames, &tree) {
            Some(mass) => mass,
            None => equations(&mut e, &frames, &bodies, false).0,
        };
        (mass, h)
    } else {
        equations(&mut e, &frames, &bodies, true)
    };
    let force_points: Vec<Option<PointQ>> = m
        .forces
        .iter()
        .enumerate()
        .map(|(i, force)| match &force.at {
            Application::Body(_) => None,
            Application::Point(p) if crate::energy::contact_wheel(m, p).is_some() => {
                Some(e.material(p, &frames, &sites, &format!("F{}", i + 1)))
            }
            Application::Point(Placement { from: Some(site), frame: _, offset })
                if offset.iter().all(Expr::is_zero) =>
            {
                Some(sites.get(*site).clone())
            }
            Application::Point(p) => Some(e.place(p, &frames, &sites, &format!("F{}", i + 1))),
        })
        .collect();
    let fois: Vec<FrameOfInterestKinematics> =
        m.frames_of_interest.iter().map(|foi| frame_of_interest(&mut e, foi, &frames, &sites)).collect();
    let mut qv = generalized_forces(&e, &frames, &bodies, &force_points);
    wrenches(m, &fois, &mut qv);
    let mut kin = kinematics_of(&mut e, &frames, &bodies, k_matrix);
    kin.frames_of_interest = fois;
    let (t, v) = energies(&e, &frames, &bodies);
    let dissipation = cas::expand(&cas::sum(m.dissipation.iter().map(cas::to_atom).collect()));
    let energies = Energies { kinetic: t, potential: v, dissipation, generalized_forces: qv.clone() };
    let (mass_matrix, h) = eom_parts;
    let v_pot = cas::sum(m.potential.iter().map(cas::to_atom).collect());
    let h = (0..f)
        .map(|i| {
            let extra = cas::d(&v_pot, &s.q[i]) + cas::d(&energies.dissipation, &s.qd[i]);
            cas::expand(&(&h[i] + extra))
        })
        .collect();
    let tape = e.tape;
    let site_kinematics = sites.points.iter().chain(&sites.bodies).map(|p| {
        let p = p.as_ref().expect("every position is placed");
        (p.r.clone(), p.j.clone(), p.jt.clone())
    });
    let frame_kinematics = frames.iter().map(|fr| (fr.a.clone(), fr.jr_i.clone(), fr.wt_i.clone())).collect();
    Output {
        tape,
        kinematics: kin,
        eom: Eom { mass_matrix, h, q: qv },
        energies,
        sites: site_kinematics.collect(),
        frames: frame_kinematics,
    }
}

/// The points and bodies placed so far.
struct Sites {
    points: Vec<Option<PointQ>>,
    bodies: Vec<Option<PointQ>>,
}

impl Sites {
    fn get(&self, s: Site) -> &PointQ {
        let p = match s {
            Site::Point(i) => &self.points[i],
            Site::Body(i) => &self.bodies[i],
        };
        p.as_ref().expect("validated: a position comes after the one it is placed from")
    }
}

fn gravity(m: &Model) -> V3 {
    m.gravity.as_ref().map_or_else(zero3, |g| g.clone().map(|x| cas::to_atom(&x)))
}

/// The rotational part of h of a body in a frame at or below a small-angle or `matrix`
/// frame, by Lagrange's equations as on the expanded route: with T_R = ½ Kωᵀ Θ Kω,
/// hⱼ += d/dt (∂T_R/∂q̇ⱼ) − ∂T_R/∂qⱼ = d/dt (J_Rⱼ · Θ Kω) − ∂T_R/∂qⱼ at q̈ = 0, through
/// the list. (The projection J_Rⱼ · (Θ Kα + Kω × Θ Kω) equals it only where the
/// relation J̇_Rⱼ − ∂Kω/∂qⱼ = J_Rⱼ × Kω of exact rotations holds; a small-angle frame's
/// does not, notes 2.49.)
fn rotational_lagrange(e: &mut Engine, fr: &FrameQ, theta: &M3, body: &str, h: &mut [Vec<Atom>]) {
    let tw = energy::apply(theta, &fr.w);
    let tw = e.bind3(tw, &format!("L_{body}"));
    let t_rot = e.tape.bind(dot(&fr.w, &tw) / Atom::num(2), &format!("TR_{body}"));
    let q = e.s.q.clone();
    for (j, qj) in q.iter().enumerate() {
        let p = dot(&fr.jr[j], &tw);
        let p = e.tape.bind(p, &format!("pR_{body}_{qj}"));
        let pd = e.rate(&p);
        let i = e.tape.var(qj);
        let dq = e.tape.diff(&t_rot, i);
        h[j].push(pd - dq);
    }
}

/// M and (with `with_h`) h without the potential and dissipation terms of the model,
/// body by body.
fn equations(e: &mut Engine, frames: &[FrameQ], bodies: &[PointQ], with_h: bool) -> (Matrix, Vec<Atom>) {
    let m = e.m;
    let f = e.s.dof();
    let g = gravity(m);
    let mut mm: Vec<Vec<Vec<Atom>>> = vec![vec![Vec::new(); f]; f];
    let mut h: Vec<Vec<Atom>> = vec![Vec::new(); f];
    for (b, (body, p)) in m.bodies.iter().zip(bodies).enumerate() {
        let mass = cas::to_atom(&body.mass);
        if !mass.is_zero() {
            let cols: Vec<usize> = (0..f).filter(|&c| !is_zero3(&p.j[c])).collect();
            let force: V3 = std::array::from_fn(|x| &mass * (&p.a[x] - &g[x]));
            let force = if with_h { e.bind3(force, &format!("F_{}", body.name)) } else { zero3() };
            for (ai, &a) in cols.iter().enumerate() {
                for &c in &cols[ai..] {
                    mm[a][c].push(&mass * dot(&p.j[a], &p.j[c]));
                }
                h[a].push(v3_dot_col(&p.j, a, &force));
            }
        }
        let (Some(theta), Some(fi)) = (energy::inertia(m, b), body.frame) else { continue };
        let fr = &frames[fi];
        let cols: Vec<usize> = (0..f).filter(|&c| !is_zero3(&fr.jr[c])).collect();
        if with_h && fr.general {
            rotational_lagrange(e, fr, &theta, &body.name, &mut h);
        }
        let tau = if with_h && !fr.general {
            let tw = energy::apply(&theta, &fr.w);
            let tw = e.bind3(tw, &format!("L_{}", body.name));
            let tau = add3(&energy::apply(&theta, &fr.alpha), &cross(&fr.w, &tw));
            e.bind3(tau, &format!("T_{}", body.name))
        } else {
            zero3()
        };
        let tj: Vec<V3> = cols
            .iter()
            .map(|&c| {
                let v = energy::apply(&theta, &fr.jr[c]);
                e.bind3(v, &format!("TJ_{}_{}", body.name, e.s.q[c]))
            })
            .collect();
        for (ai, &a) in cols.iter().enumerate() {
            for (ci, &c) in cols.iter().enumerate().skip(ai) {
                mm[a][c].push(dot(&fr.jr[a], &tj[ci]));
            }
            h[a].push(dot(&fr.jr[a], &tau));
        }
    }
    let mut out = vec![vec![Atom::new(); f]; f];
    for a in 0..f {
        for c in a..f {
            let x = cas::expand(&cas::sum(std::mem::take(&mut mm[a][c])));
            out[c][a] = x.clone();
            out[a][c] = x;
        }
    }
    (out, h.into_iter().map(|x| cas::expand(&cas::sum(x))).collect())
}

fn generalized_forces(e: &Engine, frames: &[FrameQ], bodies: &[PointQ], at: &[Option<PointQ>]) -> Vec<Atom> {
    let m = e.m;
    let f = e.s.dof();
    let mut q: Vec<Vec<Atom>> = match &m.generalized_forces {
        Some(g) => g.iter().map(|x| vec![cas::to_atom(x)]).collect(),
        None => vec![Vec::new(); f],
    };
    for (force, p) in m.forces.iter().zip(at) {
        let fv: V3 = force.force.clone().map(|x| cas::to_atom(&x));
        let p = match (p, &force.at) {
            (Some(p), _) => p,
            (None, Application::Body(b)) => &bodies[*b],
            (None, Application::Point(_)) => unreachable!("a force at a point has its place"),
        };
        for (c, qc) in q.iter_mut().enumerate() {
            qc.push(dot(&p.j[c], &fv));
        }
    }
    for mo in &m.moments {
        let mv: V3 = mo.moment.clone().map(|x| cas::to_atom(&x));
        let fi = m.bodies[mo.body].frame.expect("validated: a moment's body has a frame");
        let jr = if mo.body_components { &frames[fi].jr } else { &frames[fi].jr_i };
        for (c, qc) in q.iter_mut().enumerate() {
            qc.push(dot(&jr[c], &mv));
        }
    }
    q.into_iter().map(|x| cas::expand(&cas::sum(x))).collect()
}

fn energies(e: &Engine, frames: &[FrameQ], bodies: &[PointQ]) -> (Atom, Atom) {
    let m = e.m;
    let s = &e.s;
    let g = gravity(m);
    let qd = s.qd_atoms();
    let mut t = Vec::new();
    let mut v: Vec<Atom> = m.potential.iter().map(cas::to_atom).collect();
    for (b, (body, p)) in m.bodies.iter().zip(bodies).enumerate() {
        let mass = cas::to_atom(&body.mass);
        let vel = velocity(&p.j, &p.jt, &qd);
        t.push(&mass * dot(&vel, &vel) / Atom::num(2));
        v.push(-(&mass * dot(&g, &p.r)));
        if let (Some(theta), Some(fi)) = (energy::inertia(m, b), body.frame) {
            let w = &frames[fi].w;
            t.push(dot(w, &energy::apply(&theta, w)) / Atom::num(2));
        }
    }
    (cas::expand(&cas::sum(t)), cas::expand(&cas::sum(v)))
}

fn velocity(j: &[V3], jt: &V3, qd: &[Atom]) -> V3 {
    std::array::from_fn(|x| j.iter().zip(qd).fold(jt[x].clone(), |acc, (c, v)| acc + &c[x] * v))
}

fn to_matrix(cols: &[V3]) -> Matrix {
    (0..3).map(|x| cols.iter().map(|c| c[x].clone()).collect()).collect()
}

fn kinematics_of(e: &mut Engine, frames: &[FrameQ], bodies: &[PointQ], k_matrix: bool) -> Kinematics {
    let s = e.s.clone();
    let qd = s.qd_atoms();
    let qdd = s.qdd_atoms();
    let rotation = |fr: &FrameQ| Rotation {
        a_ik: fr.a.clone(),
        omega: fr.w_i.clone(),
        omega_body: fr.w.clone(),
        jacobian: to_matrix(&fr.jr_i),
        jacobian_body: to_matrix(&fr.jr),
        angular_acceleration: std::array::from_fn(|x| {
            fr.jr_i.iter().zip(&qdd).fold(fr.alpha_i[x].clone(), |acc, (c, v)| acc + &c[x] * v)
        }),
    };
    let frames_out: Vec<Rotation> = frames.iter().map(rotation).collect();
    let pairs = s.pairs();
    let mut out = Vec::new();
    for (b, p) in e.m.bodies.iter().zip(bodies) {
        let k = if k_matrix {
            (0..3)
                .map(|x| {
                    pairs
                        .iter()
                        .map(|&(i, j)| {
                            let v = e.tape.var(&s.q[j]);
                            e.tape.diff(&p.j[i][x], v)
                        })
                        .collect()
                })
                .collect()
        } else {
            vec![Vec::new(); 3]
        };
        let point = PointKinematics {
            position: p.r.clone(),
            jacobian: to_matrix(&p.j),
            jacobian_t: p.jt.clone(),
            k_matrix: k,
            velocity: velocity(&p.j, &p.jt, &qd),
            acceleration: std::array::from_fn(|x| {
                p.j.iter().zip(&qdd).fold(p.a[x].clone(), |acc, (c, v)| acc + &c[x] * v)
            }),
        };
        out.push(BodyKinematics { name: b.name.clone(), point, rotation: b.frame.map(|fi| frames_out[fi].clone()) });
    }
    Kinematics {
        qdot_quadratic: s.qdot_quadratic(),
        symbols: s,
        bodies: out,
        frames: frames_out,
        frames_of_interest: Vec::new(),
    }
}

/// A frame of interest from the list: the point's position, Jacobian columns and
/// acceleration at q̈ = 0, the frame's A_IK, rotation Jacobians and angular
/// acceleration at q̈ = 0; the translational parts in K components as further entries.
fn frame_of_interest(
    e: &mut Engine,
    foi: &crate::model::FrameOfInterest,
    frames: &[FrameQ],
    sites: &Sites,
) -> FrameOfInterestKinematics {
    let p = sites.get(foi.point).clone();
    let fr = &frames[foi.frame];
    let name = &foi.name;
    let q = e.s.q.clone();
    let jp_body: Vec<V3> =
        p.j.iter().zip(&q).map(|(col, qc)| e.bind3(mat_t_vec(&fr.a, col), &format!("Jb_{name}_{qc}"))).collect();
    let a_body = e.bind3(mat_t_vec(&fr.a, &p.a), &format!("ab_{name}"));
    // kinematics.rs writes A_IKᵀ I α, which is K α only where Ȧ_IK = A_IK K ω̃.
    let alpha_body =
        if fr.general { e.bind3(mat_t_vec(&fr.a, &fr.alpha_i), &format!("alb_{name}")) } else { fr.alpha.clone() };
    let stack = |top: &[V3], bottom: &[V3]| -> Matrix {
        let mut m = to_matrix(top);
        m.extend(to_matrix(bottom));
        m
    };
    FrameOfInterestKinematics {
        name: name.clone(),
        position: p.r.clone(),
        rotation: fr.a.clone(),
        jacobian: stack(&p.j, &fr.jr_i),
        jacobian_body: stack(&jp_body, &fr.jr),
        bias: p.a.iter().chain(&fr.alpha_i).cloned().collect(),
        bias_body: a_body.iter().chain(&alpha_body).cloned().collect(),
    }
}

/// Q += Jᵀ w for each frame of interest with a wrench.
fn wrenches(m: &Model, fois: &[FrameOfInterestKinematics], q: &mut [Atom]) {
    for (foi, fk) in m.frames_of_interest.iter().zip(fois) {
        let Some(w) = &foi.wrench else { continue };
        let w: Vec<Atom> = w.iter().map(cas::to_atom).collect();
        for (c, qc) in q.iter_mut().enumerate() {
            let extra = (0..6).fold(Atom::new(), |acc, i| acc + &fk.jacobian[i][c] * &w[i]);
            *qc = cas::expand(&(&*qc + extra));
        }
    }
}
