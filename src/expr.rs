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
/// - a function has as many arguments as its [`Func::arity`].
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum Expr {
    /// The rational number `n/d`.
    Num(i128, i128),
    /// A named symbol: a coordinate (`phi1`), velocity (`phi1_dot`), parameter, input or time.
    Sym(String),
    /// The constant π, exact. (After `Sym` so that sums read `x + pi/2`.)
    Pi,
    /// A sum of two or more terms.
    Add(Vec<Expr>),
    /// A product of two or more factors.
    Mul(Vec<Expr>),
    /// `base ^ exponent`.
    Pow(Box<Expr>, Box<Expr>),
    /// A function application, e.g. `sin(x)`, `atan2(y, x)`.
    Fun(Func, Vec<Expr>),
}

/// The functions of the expression language (MODEL_FORMAT "Expressions"); `sqrt` is
/// not one of them: it is the power `x^(1/2)`. The variants are in alphabetical order
/// of their names, so that sorting by them sorts as the names do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Func {
    /// |x|
    Abs,
    /// arccos x, in [0, π]
    Acos,
    /// arcsin x, in [−π/2, π/2]
    Asin,
    /// atan2(y, x): the angle of the point (x, y), in (−π, π]
    Atan2,
    /// cos x
    Cos,
    /// eˣ
    Exp,
    /// ln x (the natural logarithm)
    Log,
    /// sign x: −1, 0 or 1
    Sign,
    /// sin x
    Sin,
    /// tan x
    Tan,
}

impl Func {
    /// Every function, in the order the documentation lists them.
    pub const ALL: [Func; 10] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Exp,
        Func::Log,
        Func::Asin,
        Func::Acos,
        Func::Atan2,
        Func::Abs,
        Func::Sign,
    ];

    /// The name in the model syntax.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Log => "log",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan2 => "atan2",
            Func::Abs => "abs",
            Func::Sign => "sign",
        }
    }

    /// The function of a name in the model syntax.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The number of arguments.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 => 2,
            _ => 1,
        }
    }

    /// The value at `args` (of length [`Func::arity`]); `sign(0) = 0`.
    pub fn eval(self, args: &[f64]) -> f64 {
        let x = args[0];
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Log => x.ln(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan2 => x.atan2(args[1]),
            Func::Abs => x.abs(),
            Func::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }
}

impl std::fmt::Display for Func {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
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

/// Why an expression has no numeric value.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EvalError {
    /// A symbol without a value.
    #[error("no value for `{0}`")]
    Unbound(String),
    /// A function applied to the wrong number of arguments.
    #[error("`{function}` takes {expected} argument(s), found {found}")]
    Arity {
        /// The function.
        function: Func,
        /// Its arity.
        expected: usize,
        /// The arguments given.
        found: usize,
    },
}

impl Expr {
    /// Evaluates numerically; `env` gives each symbol's value (`None`: unknown symbol).
    pub fn eval(&self, env: &dyn Fn(&str) -> Option<f64>) -> Result<f64, EvalError> {
        Ok(match self {
            Expr::Num(n, d) => *n as f64 / *d as f64,
            Expr::Pi => std::f64::consts::PI,
            Expr::Sym(s) => env(s).ok_or_else(|| EvalError::Unbound(s.clone()))?,
            Expr::Add(xs) => xs.iter().map(|x| x.eval(env)).sum::<Result<f64, EvalError>>()?,
            Expr::Mul(xs) => xs.iter().map(|x| x.eval(env)).product::<Result<f64, EvalError>>()?,
            Expr::Pow(b, e) => {
                let base = b.eval(env)?;
                match **e {
                    Expr::Num(n, 1) if n.abs() < i32::MAX as i128 => base.powi(n as i32),
                    Expr::Num(1, 2) => base.sqrt(),
                    _ => base.powf(e.eval(env)?),
                }
            }
            Expr::Fun(f, xs) => {
                let args = xs.iter().map(|x| x.eval(env)).collect::<Result<Vec<f64>, EvalError>>()?;
                if args.len() != f.arity() {
                    return Err(EvalError::Arity { function: *f, expected: f.arity(), found: args.len() });
                }
                f.eval(&args)
            }
        })
    }
}

impl Expr {
    /// The reading order of factors in a product: numbers, symbols, functions, sums,
    /// velocities, accelerations.
    pub fn factor_rank(&self) -> u8 {
        match self {
            Expr::Num(..) | Expr::Pi => 0,
            Expr::Sym(s) if s.ends_with("_ddot") => 5,
            Expr::Sym(s) if s.ends_with("_dot") => 4,
            Expr::Sym(_) => 1,
            Expr::Pow(b, _) => b.factor_rank(),
            Expr::Fun(..) => 2,
            Expr::Add(_) | Expr::Mul(_) => 3,
        }
    }

    /// Whether a velocity or acceleration symbol occurs.
    pub fn has_rate(&self) -> bool {
        match self {
            Expr::Num(..) | Expr::Pi => false,
            Expr::Sym(s) => s.ends_with("_dot") || s.ends_with("_ddot"),
            Expr::Add(xs) | Expr::Mul(xs) | Expr::Fun(_, xs) => xs.iter().any(Expr::has_rate),
            Expr::Pow(b, e) => b.has_rate() || e.has_rate(),
        }
    }

    /// The canonical order of a product's factors (numbers first) and of a sum's terms
    /// (terms without velocities first, then by their factors, the coefficient last), so
    /// that outputs do not depend on the computer algebra's internal order.
    pub fn canonical_order(&mut self) {
        match self {
            Expr::Mul(fs) => {
                let base = |e: &Expr| -> Expr {
                    match e {
                        Expr::Pow(b, _) => (**b).clone(),
                        other => other.clone(),
                    }
                };
                fs.sort_by_cached_key(|f| (f.factor_rank(), base(f), f.clone()));
                normalize_signs(fs);
                if fs.len() == 1 {
                    *self = fs.pop().expect("one factor");
                }
            }
            Expr::Add(ts) => ts.sort_by_cached_key(|t| {
                let (coef, rest): (Vec<Expr>, Vec<Expr>) = match t {
                    Expr::Mul(fs) => fs.iter().cloned().partition(|f| matches!(f, Expr::Num(..))),
                    Expr::Num(..) => (vec![t.clone()], vec![]),
                    other => (vec![], vec![other.clone()]),
                };
                (t.has_rate(), rest, coef)
            }),
            _ => {}
        }
    }
}

/// Makes the first term of every sum factor (and of every odd power of a sum)
/// non-negative, moving the signs into the numeric coefficient: `k*(-x1 + x2)` and
/// `-k*(x1 - x2)` both become `-k*(x1 - x2)`, whichever form the factorisation chose.
fn normalize_signs(fs: &mut Vec<Expr>) {
    let mut flips = 0;
    for f in fs.iter_mut() {
        let (sum, odd) = match f {
            Expr::Add(_) => (f, true),
            Expr::Pow(b, e) => match (&mut **b, &**e) {
                (Expr::Add(_), Expr::Num(k, 1)) => {
                    let odd = k % 2 != 0;
                    (&mut **b, odd)
                }
                _ => continue,
            },
            _ => continue,
        };
        let Expr::Add(ts) = sum else { continue };
        if ts.first().is_some_and(Expr::is_negative) {
            for t in ts.iter_mut() {
                *t = negate(t);
            }
            if odd {
                flips += 1;
            }
        }
    }
    if flips % 2 == 1 {
        match fs.first_mut() {
            Some(Expr::Num(n, _)) => *n = -*n,
            _ => fs.insert(0, Expr::int(-1)),
        }
        if matches!(fs.first(), Some(Expr::Num(1, 1))) && fs.len() > 1 {
            fs.remove(0);
        }
    }
}

impl Expr {
    /// For a factor with a negative numeric exponent, the factor it puts in the
    /// denominator of a printed fraction: `x^-1` → `x`, `x^-k` → `x^k` (shared by the
    /// printers).
    pub fn reciprocal(&self) -> Option<Expr> {
        match self {
            Expr::Pow(b, x) => match **x {
                Expr::Num(-1, 1) => Some((**b).clone()),
                Expr::Num(n, d) if n < 0 => Some(Expr::Pow(b.clone(), Box::new(Expr::Num(n.checked_neg()?, d)))),
                _ => None,
            },
            _ => None,
        }
    }

    /// −self, keeping the invariants (a sum is negated term by term).
    pub fn negated(&self) -> Expr {
        match self {
            Expr::Add(ts) => Expr::Add(ts.iter().map(negate).collect()),
            t => negate(t),
        }
    }
}

/// −t for one term of a sum.
fn negate(t: &Expr) -> Expr {
    match t {
        Expr::Num(n, d) => Expr::Num(-n, *d),
        Expr::Mul(fs) => {
            let mut fs = fs.clone();
            match fs.first_mut() {
                Some(Expr::Num(n, _)) => *n = -*n,
                _ => fs.insert(0, Expr::int(-1)),
            }
            if matches!(fs.first(), Some(Expr::Num(1, 1))) {
                fs.remove(0);
            }
            if fs.len() == 1 {
                fs.pop().unwrap()
            } else {
                Expr::Mul(fs)
            }
        }
        other => Expr::Mul(vec![Expr::int(-1), other.clone()]),
    }
}

/// Short constructors for the printers' unit tests.
#[cfg(test)]
pub(crate) mod build {
    use super::Expr;

    pub fn s(name: &str) -> Expr {
        Expr::sym(name)
    }
    pub fn n(k: i128) -> Expr {
        Expr::int(k)
    }
    pub fn r(p: i128, q: i128) -> Expr {
        Expr::Num(p, q)
    }
    pub fn add(v: Vec<Expr>) -> Expr {
        Expr::Add(v)
    }
    pub fn mul(v: Vec<Expr>) -> Expr {
        Expr::Mul(v)
    }
    pub fn pow(b: Expr, x: Expr) -> Expr {
        Expr::Pow(Box::new(b), Box::new(x))
    }
    pub fn fun(f: &str, a: Expr) -> Expr {
        Expr::Fun(super::Func::from_name(f).expect("a function name"), vec![a])
    }
    pub fn fun2(f: &str, a: Expr, b: Expr) -> Expr {
        Expr::Fun(super::Func::from_name(f).expect("a function name"), vec![a, b])
    }
    pub fn neg(e: Expr) -> Expr {
        mul(vec![n(-1), e])
    }
}
