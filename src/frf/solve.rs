//! The per-frequency solves of the frequency response, without inverting a matrix and
//! without allocating per frequency.
//!
//! Each frequency is one LU factorization (partial pivoting) of the dynamic stiffness
//! Z(Ω) = K + N − Ω² M + iΩ (C + G) of the n coordinates, half the size of iΩ I − A, and
//! one solve Z X = F₀ + iΩ F₁ for all inputs at once; H = (C_q + iΩ C_q̇) X + D_meas.
//!
//! A peak of a curve |H_oi| is refined by Newton's method on d|H_oi|²/dΩ = 0. The same
//! factorization gives the derivatives of x = Z⁻¹ F:
//!
//! Z x' = F' − Z' x,  Z x'' = −2 Z' x' − Z'' x,  Z' = −2Ω M + i C,  Z'' = −2 M,
//!
//! so each step costs one factorization and three triangular solves, and the peak is
//! found to rounding error in a few steps (typically three; one factorization of the
//! grid frequency, then two more).
//!
//! Why not Laub's method (one Hessenberg reduction of A, then O(n²) per frequency): its
//! errors are relative to the largest response, not to each entry. On the 20-mass chain
//! the far mass answers a force on the first one with |H| ≈ 6e-33 at 20 Hz, which the
//! Hessenberg route returned as 6e-20, and the noise made spurious peaks (521 instead of
//! 350). The dense solve in the coordinates keeps such small entries to full relative
//! accuracy.

use nalgebra::Complex;

use super::Plant;

type C64 = Complex<f64>;

/// Evaluates H(iΩ) of one plant, frequency after frequency, in a workspace of its own.
pub(super) struct Solver<'a> {
    plant: &'a Plant,
    /// Only the reference route ([`Plant::response`]) and its refinement.
    dense: bool,
    n: usize,
    /// The LU factors of Z(Ω), row-major n × n, and the row interchanges.
    z: Vec<C64>,
    piv: Vec<usize>,
    /// Right-hand sides, then solutions: n × inputs (row-major), and x, x', x''.
    x: Vec<C64>,
    d: [Vec<C64>; 3],
}

/// |H|² and its first two derivatives in Ω, each divided by |H|² (so nothing under- or
/// overflows).
pub(super) struct Slope {
    pub(super) magnitude: f64,
    pub(super) first: f64,
    pub(super) second: f64,
}

impl<'a> Solver<'a> {
    pub(super) fn new(plant: &'a Plant) -> Solver<'a> {
        let (n, ni) = (plant.m.nrows(), plant.f0.ncols());
        let zero = C64::default();
        Solver {
            plant,
            dense: false,
            n,
            z: vec![zero; n * n],
            piv: vec![0; n],
            x: vec![zero; n * ni],
            d: [vec![zero; n], vec![zero; n], vec![zero; n]],
        }
    }

    /// The reference route only: the dense solve of [`Plant::response`], refined by
    /// parabolic interpolation.
    pub(super) fn dense(plant: &'a Plant) -> Solver<'a> {
        Solver { dense: true, ..Solver::new(plant) }
    }

    pub(super) fn plant(&self) -> &'a Plant {
        self.plant
    }

    pub(super) fn is_dense(&self) -> bool {
        self.dense
    }

    /// H(iΩ) into `h` (row-major outputs × inputs); false where Z(Ω) is singular.
    pub(super) fn all(&mut self, omega: f64, h: &mut [C64]) -> bool {
        let p = self.plant;
        let ni = p.f0.ncols();
        if self.dense {
            let Some(r) = p.response(omega) else { return false };
            for (o, row) in h.chunks_mut(ni).enumerate() {
                row.iter_mut().enumerate().for_each(|(i, v)| *v = r[(o, i)]);
            }
            return true;
        }
        if !self.factor(omega) {
            return false;
        }
        for r in 0..self.n {
            for i in 0..ni {
                self.x[r * ni + i] = C64::new(p.f0[(r, i)], omega * p.f1[(r, i)]);
            }
        }
        let mut x = std::mem::take(&mut self.x);
        self.solve(&mut x, ni);
        let io = C64::new(0.0, omega);
        let scale = omega.powi(p.power);
        for (o, row) in h.chunks_mut(ni).enumerate() {
            for (i, v) in row.iter_mut().enumerate() {
                let mut acc = C64::new(p.d0[(o, i)], 0.0) + io * p.d1[(o, i)];
                for j in 0..self.n {
                    acc += (io * p.cv[(o, j)] + p.cq[(o, j)]) * x[j * ni + i];
                }
                *v = acc * scale;
            }
        }
        self.x = x;
        h.iter().all(|v| v.re.is_finite() && v.im.is_finite())
    }

    /// |H_oi| at Ω (∞ where singular), by the route of this solver.
    pub(super) fn magnitude(&mut self, omega: f64, o: usize, i: usize) -> f64 {
        if self.dense {
            return self.plant.response(omega).map_or(f64::INFINITY, |h| h[(o, i)].norm());
        }
        self.slope(omega, o, i).map_or(f64::INFINITY, |s| s.magnitude)
    }

    /// |H_oi| and the scaled derivatives of |H_oi|² at Ω; `None` where singular.
    pub(super) fn slope(&mut self, omega: f64, o: usize, i: usize) -> Option<Slope> {
        let p = self.plant;
        let n = self.n;
        if !self.factor(omega) {
            return None;
        }
        let [mut x, mut x1, mut x2] = std::mem::take(&mut self.d);
        let i_ = C64::new(0.0, 1.0);
        for r in 0..n {
            x[r] = C64::new(p.f0[(r, i)], omega * p.f1[(r, i)]);
        }
        self.solve(&mut x, 1);
        // x' = Z⁻¹ (i F₁ − Z' x), Z' = −2Ω M + i C
        for r in 0..n {
            let mut acc = i_ * p.f1[(r, i)];
            for j in 0..n {
                acc -= C64::new(-2.0 * omega * p.m[(r, j)], p.c[(r, j)]) * x[j];
            }
            x1[r] = acc;
        }
        self.solve(&mut x1, 1);
        // x'' = Z⁻¹ (−2 Z' x' + 2 M x)
        for r in 0..n {
            let mut acc = C64::default();
            for j in 0..n {
                acc += C64::new(-2.0 * omega * p.m[(r, j)], p.c[(r, j)]) * x1[j] * -2.0 + x[j] * (2.0 * p.m[(r, j)]);
            }
            x2[r] = acc;
        }
        self.solve(&mut x2, 1);
        // u = D₀ + iΩ D₁ + (C_q + iΩ C_q̇) x, and its derivatives
        let io = i_ * omega;
        let (mut u, mut u1, mut u2) =
            (C64::new(p.d0[(o, i)], 0.0) + io * p.d1[(o, i)], i_ * p.d1[(o, i)], C64::default());
        for j in 0..n {
            let (cq, cv) = (p.cq[(o, j)], p.cv[(o, j)]);
            let row = io * cv + cq;
            u += row * x[j];
            u1 += i_ * cv * x[j] + row * x1[j];
            u2 += i_ * cv * x1[j] * 2.0 + row * x2[j];
        }
        self.d = [x, x1, x2];
        // y = u Ω^p
        let pw = p.power as f64;
        let (mut y, mut y1, mut y2) = (u, u1, u2);
        if p.power != 0 {
            let s = omega.powi(p.power);
            y = u * s;
            y1 = u1 * s + u * (pw * s / omega);
            y2 = u2 * s + u1 * (2.0 * pw * s / omega) + u * (pw * (pw - 1.0) * s / (omega * omega));
        }
        let mag = y.norm();
        if !(mag.is_finite() && y1.re.is_finite() && y1.im.is_finite() && y2.re.is_finite() && y2.im.is_finite()) {
            return None;
        }
        if mag == 0.0 {
            return Some(Slope { magnitude: 0.0, first: 0.0, second: 0.0 });
        }
        let (yh, y1h, y2h) = (y / mag, y1 / mag, y2 / mag);
        let first = 2.0 * (yh.conj() * y1h).re;
        let second = 2.0 * (y1h.norm_sqr() + (yh.conj() * y2h).re);
        Some(Slope { magnitude: mag, first, second })
    }

    /// LU factorization of Z(Ω) with partial pivoting, in place; false if singular.
    fn factor(&mut self, omega: f64) -> bool {
        let (p, n) = (self.plant, self.n);
        let w2 = omega * omega;
        for r in 0..n {
            for c in 0..n {
                self.z[r * n + c] = C64::new(p.k[(r, c)] - w2 * p.m[(r, c)], omega * p.c[(r, c)]);
            }
        }
        let z = &mut self.z;
        for k in 0..n {
            let mut best = k;
            for r in k + 1..n {
                if z[r * n + k].norm_sqr() > z[best * n + k].norm_sqr() {
                    best = r;
                }
            }
            self.piv[k] = best;
            if best != k {
                for c in 0..n {
                    z.swap(k * n + c, best * n + c);
                }
            }
            let pivot = z[k * n + k];
            if pivot == C64::default() || !(pivot.re.is_finite() && pivot.im.is_finite()) {
                return false;
            }
            let inv = pivot.inv();
            let (top, rest) = z.split_at_mut((k + 1) * n);
            let row_k = &top[k * n..];
            for row in rest.chunks_mut(n) {
                let l = row[k] * inv;
                row[k] = l;
                if l != C64::default() {
                    for c in k + 1..n {
                        row[c] -= l * row_k[c];
                    }
                }
            }
        }
        true
    }

    /// Solves Z W = b in place with the factors (b: n × nr, row-major).
    fn solve(&self, b: &mut [C64], nr: usize) {
        let (n, z) = (self.n, &self.z);
        for k in 0..n {
            let q = self.piv[k];
            if q != k {
                for j in 0..nr {
                    b.swap(k * nr + j, q * nr + j);
                }
            }
        }
        for r in 1..n {
            for c in 0..r {
                let l = z[r * n + c];
                if l != C64::default() {
                    for j in 0..nr {
                        let v = b[c * nr + j];
                        b[r * nr + j] -= l * v;
                    }
                }
            }
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                let u = z[r * n + c];
                for j in 0..nr {
                    let v = b[c * nr + j];
                    b[r * nr + j] -= u * v;
                }
            }
            let inv = z[r * n + r].inv();
            for j in 0..nr {
                b[r * nr + j] *= inv;
            }
        }
    }
}
