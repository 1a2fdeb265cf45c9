//! Eigenvalues into branches by continuity.
//!
//! Sorting the poles at each value would swap two modes where their frequencies cross.
//! Instead each branch is predicted from its last two values (linear extrapolation; at
//! the first step from a probe a thousandth of a step away) and the poles of the next
//! value are assigned to the predictions by the assignment of least total squared
//! distance (the Hungarian method). Lines that cross keep their identity, because the
//! prediction of each lies beyond the crossing on its own line.

use crate::state_space::numeric::Pole;

/// `branches[b][i]`: the pole of branch b at `values[i]`. Branch b starts at the b-th
/// pole of `poles[0]`; `probe` are the poles at `at`, a little after `values[0]`.
pub fn branches(values: &[f64], poles: &[Vec<Pole>], probe: &[Pole], at: f64) -> Vec<Vec<Pole>> {
    let n = poles.first().map_or(0, Vec::len);
    let mut out: Vec<Vec<Pole>> = (0..n).map(|b| vec![poles[0][b]]).collect();
    if values.len() < 2 || n == 0 {
        return out;
    }
    // The slope at the start, from the probe.
    let near = assign(&poles[0], probe);
    let h0 = at - values[0];
    let slope: Vec<(f64, f64)> = (0..n)
        .map(|b| {
            let (p, q) = (poles[0][b], probe[near[b]]);
            ((q.re - p.re) / h0, (q.im - p.im) / h0)
        })
        .collect();
    for i in 1..values.len() {
        let h = values[i] - values[i - 1];
        let predicted: Vec<Pole> = (0..n)
            .map(|b| {
                let last = out[b][i - 1];
                if i == 1 {
                    Pole { re: last.re + slope[b].0 * h, im: last.im + slope[b].1 * h }
                } else {
                    let before = out[b][i - 2];
                    let r = h / (values[i - 1] - values[i - 2]);
                    Pole { re: last.re + r * (last.re - before.re), im: last.im + r * (last.im - before.im) }
                }
            })
            .collect();
        let a = assign(&predicted, &poles[i]);
        for b in 0..n {
            out[b].push(poles[i][a[b]]);
        }
    }
    out
}

fn distance2(a: Pole, b: Pole) -> f64 {
    let d = (a.re - b.re).powi(2) + (a.im - b.im).powi(2);
    if d.is_finite() {
        d
    } else {
        f64::MAX / 4.0
    }
}

/// `a[b]`: the index in `to` assigned to `from[b]`, minimising the total squared
/// distance (Hungarian method, O(n³)); ties go to the lower index.
pub fn assign(from: &[Pole], to: &[Pole]) -> Vec<usize> {
    let n = from.len();
    let cost = |i: usize, j: usize| distance2(from[i], to[j]);
    // Potentials u (rows), v (columns); way[j] the previous column on the path; p[j]
    // the row matched to column j (1-based, 0 = none), as in the classic formulation.
    let inf = f64::INFINITY;
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let (mut p, mut way) = (vec![0usize; n + 1], vec![0usize; n + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let (mut delta, mut j1) = (inf, 0);
            for j in 1..=n {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut a = vec![0; n];
    for j in 1..=n {
        if p[j] > 0 {
            a[p[j] - 1] = j - 1;
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pole(re: f64, im: f64) -> Pole {
        Pole { re, im }
    }

    #[test]
    fn the_assignment_minimises_the_total_not_each_distance() {
        // Greedy nearest takes from[0] → to[0] (0.1 away), leaving from[1] → to[1] (1.9):
        // total 0.01 + 3.61 = 3.62 against 0.81 + 0.81 = 1.62 for the swap.
        let from = [pole(0.0, 0.0), pole(1.0, 0.0)];
        let to = [pole(0.1, 0.0), pole(-0.9, 0.0)];
        assert_eq!(assign(&from, &to), vec![1, 0]);
        assert_eq!(assign(&to, &to), vec![0, 1]);
    }

    #[test]
    fn crossing_lines_keep_their_identity() {
        // Two branches ω = x and ω = 1 (imaginary parts) crossing at x = 1.05, between
        // grid points; sorted they would swap.
        let values: Vec<f64> = (0..21).map(|i| 0.1 * i as f64).collect();
        let at = |x: f64| {
            let mut p = vec![pole(0.0, x), pole(0.0, 1.05)];
            p.sort_by(|a, b| a.im.total_cmp(&b.im));
            p
        };
        let poles: Vec<Vec<Pole>> = values.iter().map(|&x| at(x)).collect();
        let b = branches(&values, &poles, &at(1e-4), 1e-4);
        for (i, &x) in values.iter().enumerate() {
            assert!((b[0][i].im - x).abs() < 1e-12, "branch 0 follows ω = x at {x}");
            assert!((b[1][i].im - 1.05).abs() < 1e-12, "branch 1 stays at 1.05");
        }
    }
}
