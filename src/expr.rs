//! A small, printer-friendly expression tree.
//!
//! The derivation works on Symbolica atoms; the emitters (JSON, Rust, LaTeX) work on
//! this tree, converted once from an atom. Keeping the printers on a plain enum keeps
//! them independent of the computer algebra and easy to pin with one-line tests.

/// A symbolic expression.
///
/// Invariants (kept by the converter, assumed by the printers):
/// - `Num(n, d)`: `d > 0`, `gcd(n, d) == 1`;
/// - `Add` and `Mul` have at least two operands; a product carries at most one
///   numeric factor, and it comes first;
/// - a quotient is a `Mul` with a `Pow(x, Num(-k, 1))` factor; a square root is
///   `Pow(x, Num(1, 2))`;
/// - function names are `sin`, `cos`, `tan`, `exp`, `log`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Expr {
    /// The rational number `n/d`.
    Num(i128, i128),
    /// A named symbol: a coordinate (`phi1`), velocity (`phi1_dot`), parameter, input or time.
    Sym(String),
    /// A sum of two or more terms.
    Add(Vec<Expr>),
    /// A product of two or more factors.
    Mul(Vec<Expr>),
    /// `base ^ exponent`.
    Pow(Box<Expr>, Box<Expr>),
    /// A function application, e.g. `sin(x)`.
    Fun(String, Vec<Expr>),
}

impl Expr {
    /// The integer `n`.
    pub fn int(n: i128) -> Expr {
        Expr::Num(n, 1)
    }

    /// A symbol with the given name.
    pub fn sym(name: &str) -> Expr {
        Expr::Sym(name.to_string())
    }

    /// Whether this is the number zero.
    pub fn is_zero(&self) -> bool {
        matches!(self, Expr::Num(0, _))
    }

    /// Whether this is a negative number, or a product whose numeric factor is negative.
    pub fn is_negative(&self) -> bool {
        match self {
            Expr::Num(n, _) => *n < 0,
            Expr::Mul(fs) => matches!(fs.first(), Some(Expr::Num(n, _)) if *n < 0),
            _ => false,
        }
    }
}

impl Expr {
    /// Evaluates numerically; `env` gives each symbol's value (`None`: unknown symbol).
    pub fn eval(&self, env: &dyn Fn(&str) -> Option<f64>) -> Result<f64, String> {
        Ok(match self {
            Expr::Num(n, d) => *n as f64 / *d as f64,
            Expr::Sym(s) => env(s).ok_or_else(|| format!("no value for `{s}`"))?,
            Expr::Add(xs) => xs.iter().map(|x| x.eval(env)).sum::<Result<f64, String>>()?,
            Expr::Mul(xs) => xs.iter().map(|x| x.eval(env)).product::<Result<f64, String>>()?,
            Expr::Pow(b, e) => {
                let base = b.eval(env)?;
                match **e {
                    Expr::Num(n, 1) if n.abs() < i32::MAX as i128 => base.powi(n as i32),
                    Expr::Num(1, 2) => base.sqrt(),
                    _ => base.powf(e.eval(env)?),
                }
            }
            Expr::Fun(f, xs) => {
                let x = xs[0].eval(env)?;
                match f.as_str() {
                    "sin" => x.sin(),
                    "cos" => x.cos(),
                    "tan" => x.tan(),
                    "exp" => x.exp(),
                    "log" => x.ln(),
                    other => return Err(format!("unknown function `{other}`")),
                }
            }
        })
    }
}
