//! The sweep as CSV: one row per value, the branches in columns.

use super::Sweep;

impl Sweep {
    /// `NAME,stable,re_1,im_1,…`: the swept value, 1 or 0, and each branch's pole.
    pub fn csv(&self) -> String {
        let mut s = self.parameter.clone();
        s.push_str(",stable");
        for b in 1..=self.branches.len() {
            s.push_str(&format!(",re_{b},im_{b}"));
        }
        s.push('\n');
        for (i, x) in self.values.iter().enumerate() {
            s.push_str(&format!("{x:e},{}", u8::from(self.stable[i])));
            for b in &self.branches {
                s.push_str(&format!(",{:e},{:e}", zero(b[i].re), zero(b[i].im)));
            }
            s.push('\n');
        }
        s
    }
}

/// −0.0 prints as 0.
fn zero(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}
