//! M and h by recursions over the frame tree and the placement tree (issue 14), in the
//! components of each site's own frame, so that every change of components is one
//! elementary rotation (four products and two sums).
//!
//! h (every model of elementary-rotation frames): the accelerations at q̈ = 0 of the
//! sites, minus gravity, from the origin outwards; the d'Alembert forces m (a − g)
//! summed from the tips inwards over the placement tree (F_s, the force on everything
//! placed from s, s included); their moments c_s × F_s and the bodies' Θ α + ω × Θ ω
//! summed per frame and carried inwards over the frame tree (G_k); then
//! h_i = Σ_k ∂θ_k/∂q_i (G_k)_axis + Σ_s ∂c_s/∂q_i · F_s, which is the virtual work of
//! the same forces through δr = Σ_s (δφ_{K_s} × d_s + A_s δc_s), δφ_K = Σ_k a_k δθ_k.
//!
//! M (composite rigid bodies, where each rotation θ_k that depends on q turns a
//! subtree of the placements rigidly about one site P_k and every offset that depends
//! on q is affine in one coordinate, c_s = a q_i + c₀ with a free of q: a slide, the
//! prismatic joint): the composite inertia (mass, first moment, inertia tensor about
//! P_k) of everything placed from P_k, accumulated from the tips inwards with a
//! rotation and a Steiner shift per site; the force and moment of a unit θ̈_k,
//! f = e_k × h, n = I e_k, and of a unit q̈_i through the slide of s (everything placed
//! from s, s included, about r_s), f = m a, n = h × a; both carried inwards to every
//! rotation l above (n += c × f per placement passed), Mp = (n)_axis of l, and to every
//! slide passed, Mp = a · f; M = Pᵀ Mp P with P_ki = ∂θ_k/∂q_i for a rotation and 1 for
//! the coordinate of a slide. O(n²) entries, where the body-by-body sum
//! Σ m J_Sᵀ J_S + J_Rᵀ Θ J_R has O(n³) terms. Other models keep that sum.

use std::collections::HashMap;

use symbolica::atom::Atom;

use super::{add3, elementary_t, gravity, is_zero3, mat_t_vec, mat_vec, scale3, zero3, Engine, FrameQ, XYZ};
use crate::cas;
use crate::energy;
use crate::kinematics::{Matrix, M3, V3};
use crate::linalg::{cross, dot};
use crate::model::Site;

/// A site of the placement tree.
struct SiteT {
    name: String,
    parent: Option<usize>,
    /// The node whose components the offset is in.
    node: usize,
    c: V3,
    children: Vec<usize>,
    body: Option<usize>,
    /// Whether a mass or an inertia is placed from here (this site included).
    massive: bool,
}

/// The placement tree, in placement order.
pub(super) struct Tree {
    sites: Vec<SiteT>,
    roots: Vec<usize>,
}

impl Tree {
    pub(super) fn new(e: &Engine, frames: &[FrameQ]) -> Tree {
        let m = e.m;
        let index: HashMap<Site, usize> = m.placement_order.iter().enumerate().map(|(i, s)| (*s, i)).collect();
        let mut sites: Vec<SiteT> = Vec::new();
        let mut roots = Vec::new();
        for (i, &site) in m.placement_order.iter().enumerate() {
            let p = m.site_placement(site);
            let parent = p.from.map(|f| index[&f]);
            let body = match site {
                Site::Body(b) => Some(b),
                Site::Point(_) => None,
            };
            let massive = body.is_some_and(|b| {
                !cas::to_atom(&m.bodies[b].mass).is_zero()
                    || (m.bodies[b].frame.is_some() && m.bodies[b].inertia.is_some())
            });
            sites.push(SiteT {
                name: m.site_name(site).to_string(),
                parent,
                node: p.frame.map_or(0, |f| frames[f].node),
                c: p.offset.clone().map(|x| cas::to_atom(&x)),
                children: Vec::new(),
                body,
                massive,
            });
            match parent {
                Some(p) => sites[p].children.push(i),
                None => roots.push(i),
            }
        }
        for i in (0..sites.len()).rev() {
            if sites[i].massive {
                if let Some(p) = sites[i].parent {
                    sites[p].massive = true;
                }
            }
        }
        Tree { sites, roots }
    }

    /// Whether site `s` is placed (through others) from `p` (`None`: the origin), `s ≠ p`.
    fn below(&self, s: usize, p: Option<usize>) -> bool {
        let Some(p) = p else { return true };
        let mut cur = self.sites[s].parent;
        while let Some(x) = cur {
            if x == p {
                return true;
            }
            cur = self.sites[x].parent;
        }
        false
    }
}

impl Engine<'_> {
    /// `v` in the components of node `k`'s parent (`up`) or of `k` from its parent's.
    fn turn(&self, k: usize, v: &V3, up: bool) -> V3 {
        let n = &self.nodes[k];
        let r = elementary_t(n.axis, &n.c, &n.s);
        if up {
            mat_vec(&r, v)
        } else {
            mat_t_vec(&r, v)
        }
    }

    /// The elementary rotations from the components of node `from` to those of `to`:
    /// (node, up) in order, through the last common ancestor.
    fn path(&self, from: usize, to: usize) -> Vec<(usize, bool)> {
        let depth = |mut k: usize| {
            let mut d = 0;
            while k != 0 {
                k = self.nodes[k].parent;
                d += 1;
            }
            d
        };
        let (mut a, mut b) = (from, to);
        let (mut da, mut db) = (depth(a), depth(b));
        let (mut ups, mut downs) = (Vec::new(), Vec::new());
        while da > db {
            ups.push(a);
            a = self.nodes[a].parent;
            da -= 1;
        }
        while db > da {
            downs.push(b);
            b = self.nodes[b].parent;
            db -= 1;
        }
        while a != b {
            ups.push(a);
            a = self.nodes[a].parent;
            downs.push(b);
            b = self.nodes[b].parent;
        }
        ups.into_iter().map(|k| (k, true)).chain(downs.into_iter().rev().map(|k| (k, false))).collect()
    }

    /// `v` from the components of `from` to those of `to`; every step named but the
    /// last, which is named only with `bind_last`.
    fn rotate(&mut self, v: &V3, from: usize, to: usize, name: &str, bind_last: bool) -> V3 {
        let path = self.path(from, to);
        let mut v = v.clone();
        for (i, &(k, up)) in path.iter().enumerate() {
            if is_zero3(&v) {
                break;
            }
            let w = self.turn(k, &v, up);
            v = if i + 1 < path.len() || bind_last {
                let sfx = self.fresh(name);
                self.bind3(w, &format!("{name}{sfx}"))
            } else {
                w
            };
        }
        v
    }

    /// A suffix that makes `base` a name not used before in this derivation: none the
    /// first time, then `_2`, `_3`, … (a trailing `_`, the list's own way out, would
    /// spell the same in LaTeX).
    fn fresh(&mut self, base: &str) -> String {
        let n = self.fresh.entry(base.to_string()).or_insert(0);
        *n += 1;
        if *n == 1 {
            String::new()
        } else {
            format!("_{n}")
        }
    }

    fn bind_m3(&mut self, a: M3, name: &str) -> M3 {
        let mut out: M3 = Default::default();
        for i in 0..3 {
            for j in i..3 {
                let x = self.tape.bind(a[i][j].clone(), &format!("{name}_{}{}", XYZ[i], XYZ[j]));
                out[j][i] = x.clone();
                out[i][j] = x;
            }
        }
        out
    }
}

/// ω and α (bias) of each node that a frame ends on, body components.
fn rates(frames: &[FrameQ]) -> HashMap<usize, (V3, V3)> {
    let mut out: HashMap<usize, (V3, V3)> = frames.iter().map(|f| (f.node, (f.w.clone(), f.alpha.clone()))).collect();
    out.insert(0, (zero3(), zero3()));
    out
}

/// Each site's acceleration at q̈ = 0 minus gravity, in the components of its node:
/// a_s = R a_from + α × c + ω × (ω × c + ċ) + ω × ċ + c̈|q̈=0.
pub(super) fn accelerations(e: &mut Engine, frames: &[FrameQ], t: &Tree) -> Vec<V3> {
    let rates = rates(frames);
    let minus_g: V3 = gravity(e.m).map(|x| -x);
    let s = e.s.clone();
    let mut acc: Vec<V3> = Vec::with_capacity(t.sites.len());
    for st in &t.sites {
        if !st.massive {
            acc.push(zero3());
            continue;
        }
        let (base, from) = match st.parent {
            Some(p) => (acc[p].clone(), t.sites[p].node),
            None => (minus_g.clone(), 0),
        };
        let mut a = e.rotate(&base, from, st.node, &format!("aP_{}", st.name), false);
        let (w, al) = &rates[&st.node];
        let c = &st.c;
        let cd: V3 = c.clone().map(|x| s.dt(&x));
        if !is_zero3(c) || !is_zero3(&cd) {
            let u = e.bind3(add3(&cross(w, c), &cd), &format!("wc_{}", st.name));
            let mut rel = add3(&cross(al, c), &cross(w, &u));
            if !is_zero3(&cd) {
                let cdd: V3 = cd.clone().map(|x| e.bias_rate(&x));
                rel = add3(&add3(&rel, &cross(w, &cd)), &cdd);
            }
            a = add3(&a, &rel);
        }
        acc.push(e.bind3(a, &format!("ak_{}", st.name)));
    }
    acc
}

/// h without the potential and dissipation terms of the model.
pub(super) fn bias_forces(e: &mut Engine, frames: &[FrameQ], t: &Tree, acc: &[V3]) -> Vec<Atom> {
    let m = e.m;
    let s = e.s.clone();
    let f = s.dof();
    let n = t.sites.len();
    let mut force: Vec<V3> = vec![zero3(); n];
    let mut moments: Vec<Vec<V3>> = vec![Vec::new(); e.nodes.len()];
    let mut h: Vec<Vec<Atom>> = vec![Vec::new(); f];
    for i in (0..n).rev() {
        let st = &t.sites[i];
        if !st.massive {
            continue;
        }
        let mut parts = Vec::new();
        if let Some(b) = st.body {
            let mass = cas::to_atom(&m.bodies[b].mass);
            if !mass.is_zero() {
                parts.push(e.bind3(scale3(&acc[i], &mass), &format!("F_{}", st.name)));
            }
        }
        let mut groups: Vec<(usize, Vec<V3>)> = Vec::new();
        for &ch in &st.children {
            if is_zero3(&force[ch]) {
                continue;
            }
            let node = t.sites[ch].node;
            match groups.iter_mut().find(|(k, _)| *k == node) {
                Some((_, vs)) => vs.push(force[ch].clone()),
                None => groups.push((node, vec![force[ch].clone()])),
            }
        }
        for (node, vs) in groups {
            let several = vs.len() > 1;
            let sum = vs.iter().fold(zero3(), |acc, v| add3(&acc, v));
            let sum = if several && node != st.node { e.bind3(sum, &format!("Fg_{}", st.name)) } else { sum };
            parts.push(e.rotate(&sum, node, st.node, &format!("Fr_{}", st.name), false));
        }
        let total = parts.iter().fold(zero3(), |acc, v| add3(&acc, v));
        let total = e.bind3(total, &format!("Fs_{}", st.name));
        if !is_zero3(&st.c) && !is_zero3(&total) {
            moments[st.node].push(cross(&st.c, &total));
        }
        for (col, hc) in h.iter_mut().enumerate() {
            let dc: V3 = st.c.clone().map(|x| cas::d(&x, &s.q[col]));
            if !is_zero3(&dc) {
                hc.push(dot(&dc, &total));
            }
        }
        force[i] = total;
    }
    for (b, body) in m.bodies.iter().enumerate() {
        let (Some(theta), Some(fi)) = (energy::inertia(m, b), body.frame) else { continue };
        let fr = &frames[fi];
        let l = e.bind3(energy::apply(&theta, &fr.w), &format!("L_{}", body.name));
        moments[fr.node].push(add3(&energy::apply(&theta, &fr.alpha), &cross(&fr.w, &l)));
    }
    for k in (1..e.nodes.len()).rev() {
        let parts = std::mem::take(&mut moments[k]);
        if parts.is_empty() {
            continue;
        }
        let sum = parts.iter().fold(zero3(), |acc, v| add3(&acc, v));
        let label = e.nodes[k].label.clone();
        let g = e.bind3(sum, &format!("G_{label}"));
        if is_zero3(&g) {
            continue;
        }
        let tau = g[e.nodes[k].axis.index()].clone();
        for (col, hc) in h.iter_mut().enumerate() {
            let p = cas::d(&e.nodes[k].theta, &s.q[col]);
            if !p.is_zero() {
                hc.push(p * &tau);
            }
        }
        let parent = e.nodes[k].parent;
        if parent != 0 {
            let up = e.turn(k, &g, true);
            moments[parent].push(up);
        }
    }
    h.into_iter().map(|x| cas::expand(&cas::sum(x))).collect()
}

/// A composite rigid body about a point: mass, first moment h = Σ m ρ and inertia
/// tensor I = Σ (Θ − m ρ̃ ρ̃), in the components of `node`.
#[derive(Clone)]
struct Comp {
    node: usize,
    m: Atom,
    h: V3,
    i: M3,
}

impl Comp {
    fn is_zero(&self) -> bool {
        self.m.is_zero() && is_zero3(&self.h) && self.i.iter().all(is_zero3)
    }
}

/// The composite in the components of `to`: h' = R h, I' = R I Rᵀ per elementary step.
fn comp_turn(e: &mut Engine, c: &Comp, to: usize, name: &str) -> Comp {
    let mut h = c.h.clone();
    let mut i = c.i.clone();
    for (k, up) in e.path(c.node, to) {
        let n = &e.nodes[k];
        let r = elementary_t(n.axis, &n.c, &n.s);
        let r: M3 = if up { r } else { std::array::from_fn(|a| std::array::from_fn(|b| r[b][a].clone())) };
        let sfx = e.fresh(&format!("turn {name}"));
        h = e.bind3(mat_vec(&r, &h), &format!("ht_{name}{sfx}"));
        let x: M3 = std::array::from_fn(|a| {
            std::array::from_fn(|b| (0..3).fold(Atom::new(), |acc, k| acc + &r[a][k] * &i[k][b]))
        });
        let mut xb: M3 = Default::default();
        for a in 0..3 {
            for b in 0..3 {
                xb[a][b] = e.tape.bind(x[a][b].clone(), &format!("Xt_{name}{sfx}_{}{}", XYZ[a], XYZ[b]));
            }
        }
        let turned: M3 = std::array::from_fn(|a| {
            std::array::from_fn(|b| (0..3).fold(Atom::new(), |acc, k| acc + &xb[a][k] * &r[b][k]))
        });
        i = e.bind_m3(turned, &format!("It_{name}{sfx}"));
    }
    Comp { node: to, m: c.m.clone(), h, i }
}

/// The composite about r_c moved to r_p = r_c − d (d in the composite's components):
/// h' = h + m d, I' = I − h̃ d̃ − d̃ h̃ − m d̃ d̃.
fn comp_shift(e: &mut Engine, c: &Comp, d: &V3, name: &str) -> Comp {
    if is_zero3(d) {
        return c.clone();
    }
    let sfx = e.fresh(&format!("shift {name}"));
    let h2 = e.bind3(add3(&c.h, &scale3(d, &c.m)), &format!("hs_{name}{sfx}"));
    let i: M3 = std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            if a == b {
                (0..3).filter(|&j| j != a).fold(c.i[a][a].clone(), |acc, j| acc + &d[j] * (&c.h[j] + &h2[j]))
            } else {
                &c.i[a][b] - &d[a] * &h2[b] - &c.h[a] * &d[b]
            }
        })
    });
    let i = e.bind_m3(i, &format!("Is_{name}{sfx}"));
    Comp { node: c.node, m: c.m.clone(), h: h2, i }
}

/// The sum of composites about the same point, in the components of the first.
fn comp_sum(e: &mut Engine, parts: Vec<Comp>, name: &str) -> Option<Comp> {
    let mut parts: Vec<Comp> = parts.into_iter().filter(|c| !c.is_zero()).collect();
    if parts.len() <= 1 {
        return parts.pop();
    }
    let node = parts[0].node;
    let turned: Vec<Comp> = parts.iter().map(|c| comp_turn(e, c, node, name)).collect();
    let sfx = e.fresh(&format!("sum {name}"));
    let m = e.tape.bind(cas::sum(turned.iter().map(|c| c.m.clone()).collect()), &format!("mc_{name}{sfx}"));
    let h = turned.iter().fold(zero3(), |acc, c| add3(&acc, &c.h));
    let h = e.bind3(h, &format!("hc_{name}{sfx}"));
    let i: M3 =
        std::array::from_fn(|a| std::array::from_fn(|b| cas::sum(turned.iter().map(|c| c.i[a][b].clone()).collect())));
    let i = e.bind_m3(i, &format!("Ic_{name}{sfx}"));
    Some(Comp { node, m, h, i })
}

struct Composites {
    full: HashMap<usize, Option<Comp>>,
    below: HashMap<Option<usize>, Option<Comp>>,
}

impl Composites {
    /// A body's own mass and inertia tensor about its centre of mass (with
    /// `inertia_only`, the tensor alone).
    fn own(e: &Engine, frames: &[FrameQ], t: &Tree, s: usize, inertia_only: bool) -> Option<Comp> {
        let b = t.sites[s].body?;
        let body = &e.m.bodies[b];
        let mass = if inertia_only { Atom::new() } else { cas::to_atom(&body.mass) };
        let (node, i) = match (energy::inertia(e.m, b), body.frame) {
            (Some(theta), Some(fi)) => (frames[fi].node, theta),
            _ => (t.sites[s].node, Default::default()),
        };
        let c = Comp { node, m: mass, h: zero3(), i };
        (!c.is_zero()).then_some(c)
    }

    /// Everything placed from `p` (`None`: the origin), `p` itself left out, about r_p.
    fn below(&mut self, e: &mut Engine, frames: &[FrameQ], t: &Tree, p: Option<usize>) -> Option<Comp> {
        if let Some(c) = self.below.get(&p) {
            return c.clone();
        }
        let children = p.map_or(&t.roots, |p| &t.sites[p].children);
        let mut parts = Vec::new();
        for &ch in children {
            if !t.sites[ch].massive {
                continue;
            }
            let Some(x) = self.full(e, frames, t, ch) else { continue };
            let name = &t.sites[ch].name;
            let x = comp_turn(e, &x, t.sites[ch].node, name);
            parts.push(comp_shift(e, &x, &t.sites[ch].c, name));
        }
        let name = p.map_or("O".to_string(), |p| format!("b{}", t.sites[p].name));
        let c = comp_sum(e, parts, &name);
        self.below.insert(p, c.clone());
        c
    }

    /// Everything placed from site `s`, `s` included, about r_s.
    fn full(&mut self, e: &mut Engine, frames: &[FrameQ], t: &Tree, s: usize) -> Option<Comp> {
        if let Some(c) = self.full.get(&s) {
            return c.clone();
        }
        let mut parts: Vec<Comp> = self.below(e, frames, t, Some(s)).into_iter().collect();
        parts.extend(Self::own(e, frames, t, s, false));
        let c = comp_sum(e, parts, &t.sites[s].name.clone());
        self.full.insert(s, c.clone());
        c
    }
}

/// What composite rigid bodies need of the structure: the pivot of each rotation that
/// depends on q, and the sites whose offset slides along an axis.
struct Joints {
    /// Per node: (P_k, whether P_k is a rigid body turned by θ_k itself).
    pivots: HashMap<usize, (Option<usize>, bool)>,
    /// Per site that something massive is placed from: (i, a) where its offset slides,
    /// c = a q_i + c₀ with a = ∂c/∂q_i free of q, in the offset's components (a
    /// prismatic joint: everything placed from the site, the site included, moves by
    /// A a δq_i).
    slides: Vec<Option<(usize, V3)>>,
}

/// The [`Joints`], or `None` when some rotation does not turn a subtree rigidly about
/// one site, or the offset of a site that something massive is placed from depends on
/// more than one coordinate or not affinely on one.
fn joints(e: &Engine, frames: &[FrameQ], t: &Tree) -> Option<Joints> {
    let s = &e.s;
    let n = t.sites.len();
    let mut slides = vec![None; n];
    // A site that nothing massive is placed from does not enter M, whatever its offset.
    for (i, st) in t.sites.iter().enumerate().filter(|(_, st)| st.massive) {
        let cols: Vec<usize> = (0..s.dof()).filter(|&c| st.c.iter().any(|x| !cas::d(x, &s.q[c]).is_zero())).collect();
        match cols[..] {
            [] => {}
            [col] => {
                let a: V3 = st.c.clone().map(|x| cas::d(&x, &s.q[col]));
                if a.iter().any(|x| s.q.iter().any(|q| !cas::d(x, q).is_zero())) {
                    return None;
                }
                slides[i] = Some((col, a));
            }
            _ => return None,
        }
    }
    let desc = |mut node: usize, k: usize| loop {
        if node == k {
            return true;
        }
        if node == 0 {
            return false;
        }
        node = e.nodes[node].parent;
    };
    // Rigid bodies: (site, node of their frame).
    let rigid: Vec<(usize, usize)> = (0..n)
        .filter_map(|i| {
            let b = t.sites[i].body?;
            let body = &e.m.bodies[b];
            match (energy::inertia(e.m, b), body.frame) {
                (Some(_), Some(fi)) => Some((i, frames[fi].node)),
                _ => None,
            }
        })
        .collect();
    let mut out = HashMap::new();
    for k in 1..e.nodes.len() {
        if s.q.iter().all(|q| cas::d(&e.nodes[k].theta, q).is_zero()) {
            continue;
        }
        let moved = |i: usize| t.sites[i].massive && !is_zero3(&t.sites[i].c) && desc(t.sites[i].node, k);
        let mut top: Option<Option<usize>> = None;
        for i in (0..n).filter(|&i| moved(i)) {
            let mut cur = Some(i);
            while let Some(x) = cur {
                if !moved(x) {
                    break;
                }
                cur = t.sites[x].parent;
            }
            match top {
                None => top = Some(cur),
                Some(p) if p != cur => return None,
                _ => {}
            }
        }
        let turned: Vec<usize> = rigid.iter().filter(|(_, node)| desc(*node, k)).map(|(i, _)| *i).collect();
        let pivot = match top {
            Some(p) => p,
            None if turned.is_empty() => continue,
            None if turned.len() == 1 => Some(turned[0]),
            None => return None,
        };
        for i in 0..n {
            let below = t.below(i, pivot);
            if below && t.sites[i].massive && !is_zero3(&t.sites[i].c) && !moved(i) {
                return None;
            }
            if let Some(&(_, node)) = rigid.iter().find(|(r, _)| *r == i) {
                let fd = desc(node, k);
                if (below && !fd) || (fd && !below && Some(i) != pivot) {
                    return None;
                }
            }
        }
        let own = pivot.is_some_and(|p| rigid.iter().any(|&(r, node)| r == p && desc(node, k)));
        out.insert(k, (pivot, own));
    }
    // Nesting: the pivot of the nearest rotation above is the same site or one that
    // this pivot is placed from.
    for (&k, &(p, _)) in &out {
        let mut l = e.nodes[k].parent;
        while l != 0 && !out.contains_key(&l) {
            l = e.nodes[l].parent;
        }
        if let Some(&(pl, _)) = out.get(&l) {
            if p != pl && !p.is_some_and(|p| t.below(p, pl)) {
                return None;
            }
        }
    }
    Some(Joints { pivots: out, slides })
}

/// A unit motion of the composite recursion: θ̈_k = 1 of a node, or q̈_i = 1 through the
/// slide of a site.
#[derive(Clone, Copy)]
enum Unit {
    Turn(usize),
    Slide(usize),
}

/// The force f and the moment n (about r_piv, in the components of node `cur`) of a unit
/// motion carried inwards: to every rotation l from node `l` towards the origin that
/// has a pivot (n += c × f per placement passed on the way to P_l; Mp = (n)_axis of l)
/// and to every slide passed (Mp = a · f), then on to the slides above the last
/// rotation (f alone). `skip`: the slide of the unit itself.
#[allow(clippy::too_many_arguments)]
fn carry(
    e: &mut Engine,
    t: &Tree,
    j: &Joints,
    label: &str,
    (mut fv, mut nv): (V3, V3),
    (mut cur, mut piv, mut l): (usize, Option<usize>, usize),
    skip: Option<usize>,
    out: &mut dyn FnMut(Unit, Atom),
) {
    while l != 0 {
        if let Some(&(pl, _)) = j.pivots.get(&l) {
            let ll = e.nodes[l].label.clone();
            while piv != pl {
                let st = piv.expect("nested pivots");
                let node = t.sites[st].node;
                let name = format!("{label}_{}", t.sites[st].name);
                fv = e.rotate(&fv, cur, node, &format!("f{name}"), true);
                nv = e.rotate(&nv, cur, node, &format!("n{name}"), true);
                if let (Some((_, a)), false) = (&j.slides[st], skip == Some(st)) {
                    out(Unit::Slide(st), dot(a, &fv));
                }
                let shifted = add3(&nv, &cross(&t.sites[st].c, &fv));
                let sfx = e.fresh(&format!("n{name}"));
                nv = e.bind3(shifted, &format!("n{name}{sfx}"));
                cur = node;
                piv = t.sites[st].parent;
            }
            fv = e.rotate(&fv, cur, l, &format!("f{label}_{ll}"), true);
            nv = e.rotate(&nv, cur, l, &format!("n{label}_{ll}"), true);
            cur = l;
            out(Unit::Turn(l), nv[e.nodes[l].axis.index()].clone());
        }
        l = e.nodes[l].parent;
    }
    while let Some(st) = piv {
        if let (Some((_, a)), false) = (&j.slides[st], skip == Some(st)) {
            let node = t.sites[st].node;
            fv = e.rotate(&fv, cur, node, &format!("f{label}_{}", t.sites[st].name), true);
            cur = node;
            out(Unit::Slide(st), dot(a, &fv));
        }
        piv = t.sites[st].parent;
    }
}

/// M by composite rigid bodies, or `None` where [`joints`] finds no structure for them.
///
/// A slide of site s (offset c_s = a q_i + c₀): the composite of everything placed from
/// s, s included, about r_s (mass m, first moment h) answers q̈_i = 1 with f = m a and
/// n = h × a; Mp = a · f for itself, and f, n carried inwards like a rotation's. A
/// rotation's f, n are projected on every slide they pass (the slide moves all of the
/// rotation's subtree).
pub(super) fn mass_matrix(e: &mut Engine, frames: &[FrameQ], t: &Tree) -> Option<Matrix> {
    let j = joints(e, frames, t)?;
    let s = e.s.clone();
    let f = s.dof();
    let turn_cols: Vec<Vec<(usize, Atom)>> = e
        .nodes
        .iter()
        .map(|nd| (0..f).filter_map(|c| Some((c, cas::d(&nd.theta, &s.q[c]))).filter(|(_, d)| !d.is_zero())).collect())
        .collect();
    let slide_cols: Vec<Vec<(usize, Atom)>> =
        j.slides.iter().map(|x| x.iter().map(|(c, _)| (*c, Atom::num(1))).collect()).collect();
    let pcol = |u: Unit| match u {
        Unit::Turn(k) => &turn_cols[k],
        Unit::Slide(st) => &slide_cols[st],
    };
    let mut mm: Vec<Vec<Vec<Atom>>> = vec![vec![Vec::new(); f]; f];
    // Mp_kl, l = k or l an ancestor of k, into M = Pᵀ Mp P (both halves for l ≠ k).
    let mut add = |pk: &[(usize, Atom)], pl: &[(usize, Atom)], v: &Atom, same: bool| {
        for (i, xk) in pk {
            for (j, xl) in pl {
                let x = xk * xl * v;
                if !same {
                    mm[*j][*i].push(x.clone());
                }
                mm[*i][*j].push(x);
            }
        }
    };
    let mut comps = Composites { full: HashMap::new(), below: HashMap::new() };
    for k in 1..e.nodes.len() {
        let Some(&(p, own)) = j.pivots.get(&k) else { continue };
        let mut parts: Vec<Comp> = comps.below(e, frames, t, p).into_iter().collect();
        if own {
            parts.extend(Composites::own(e, frames, t, p.expect("a turned body"), true));
        }
        let label = e.nodes[k].label.clone();
        let Some(c) = comp_sum(e, parts, &format!("P{label}")) else { continue };
        let c = comp_turn(e, &c, k, &format!("P{label}"));
        let ax = e.nodes[k].axis.index();
        let unit: V3 = std::array::from_fn(|i| Atom::num(i64::from(i == ax)));
        let (fv, nv) = (cross(&unit, &c.h), std::array::from_fn(|i| c.i[i][ax].clone()));
        add(&turn_cols[k], &turn_cols[k], &nv[ax], true);
        let parent = e.nodes[k].parent;
        carry(e, t, &j, &label, (fv, nv), (k, p, parent), None, &mut |u, v| add(&turn_cols[k], pcol(u), &v, false));
    }
    for st in 0..t.sites.len() {
        let Some((_, a)) = &j.slides[st] else { continue };
        let Some(c) = comps.full(e, frames, t, st) else { continue };
        let (node, label) = (t.sites[st].node, t.sites[st].name.clone());
        let h = e.rotate(&c.h, c.node, node, &format!("h{label}"), true);
        let fv = e.bind3(scale3(a, &c.m), &format!("f{label}"));
        let nv = e.bind3(cross(&h, a), &format!("n{label}"));
        add(&slide_cols[st], &slide_cols[st], &dot(a, &fv), true);
        carry(e, t, &j, &label, (fv, nv), (node, Some(st), node), Some(st), &mut |u, v| {
            add(&slide_cols[st], pcol(u), &v, false)
        });
    }
    Some(mm.into_iter().map(|row| row.into_iter().map(|x| cas::expand(&cas::sum(x))).collect()).collect())
}
