//! The small vector algebra of the stages, on expressions: Σ aᵢ bᵢ, a × b, the
//! cross-product matrix, 3 × 3 products and Steiner's theorem. Kinematics, energies
//! and the equations of motion all use it; keeping it here keeps those stage modules
//! free of imports of each other for arithmetic.

use symbolica::atom::Atom;

use crate::simplify::simplify;

/// A column of three expressions.
pub type V3 = [Atom; 3];
/// A 3 × 3 matrix of expressions, rows.
pub type M3 = [[Atom; 3]; 3];

/// Σ aᵢ bᵢ.
pub fn dot(a: &[Atom], b: &[Atom]) -> Atom {
    a.iter().zip(b).fold(Atom::new(), |acc, (x, y)| acc + x * y)
}

/// a × b.
pub fn cross(a: &V3, b: &V3) -> V3 {
    [&a[1] * &b[2] - &a[2] * &b[1], &a[2] * &b[0] - &a[0] * &b[2], &a[0] * &b[1] - &a[1] * &b[0]]
}

/// φ̃, the cross-product matrix: φ̃ x = φ × x.
pub fn tilde(p: &V3) -> M3 {
    let z = Atom::new();
    [[z.clone(), -&p[2], p[1].clone()], [p[2].clone(), z.clone(), -&p[0]], [-&p[1], p[0].clone(), z]]
}

/// A B, simplified.
pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| simplify(&(0..3).fold(Atom::new(), |acc, k| acc + &a[i][k] * &b[k][j])))
    })
}

/// Aᵀ.
pub fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i].clone()))
}

/// A v, simplified.
pub fn mat_vec(a: &M3, v: &V3) -> V3 {
    std::array::from_fn(|i| simplify(&(0..3).fold(Atom::new(), |acc, k| acc + &a[i][k] * &v[k])))
}

/// J_A = J_S + m (r_ASᵀ r_AS E − r_AS r_ASᵀ) (3.78).
pub fn steiner(js: &M3, mass: &Atom, r: &V3) -> M3 {
    let rr = dot(r, r);
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let delta = if i == j { rr.clone() } else { Atom::new() };
            simplify(&(&js[i][j] + mass * (delta - &r[i] * &r[j])))
        })
    })
}
