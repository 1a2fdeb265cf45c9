//! LaTeX printer for [`Expr`], in the notation of the lecture notes.
//!
//! The output is math-mode LaTeX (no surrounding `$`). Conventions:
//!
//! - **Symbols** go through the model's override table first; names it does not
//!   know are rendered by [`latex_symbol`]: Greek names become letters
//!   (`phi1` → `\varphi_{1}`, `Omega` → `\Omega`), trailing digits and `_x` parts
//!   become subscripts (`l_AB` → `l_{AB}`), `_dot` / `_ddot` become accents
//!   (`phi1_dot` → `\dot{\varphi}_{1}`), multi-letter bases are `\mathit{..}`.
//! - **Sums** keep the order of their terms; a negative term is written ` - t`,
//!   never `+ -t`; a leading negative term as `-t`.
//! - **Products** are ordered (stably) as: numbers, plain symbols (parameters and
//!   coordinates), functions, other factors (parenthesised sums), velocities
//!   (`*_dot`), accelerations (`*_ddot`): `m_{2} l_{1} \sin(\varphi_{1}) \dot{\varphi}_{1}^{2}`.
//!   Factors are juxtaposed with a space; `\cdot` is used instead when the next
//!   factor starts with a digit (`2 \cdot 3^{x}`).
//! - **Quotients**: a product is printed as one fraction `\frac{num}{den}`, the
//!   sign in front. Factors with a negative numeric exponent go to the denominator
//!   (`a b^{-1} c d^{-1}` → `\frac{a c}{b d}`), and so does the denominator of a
//!   rational coefficient: `(1/2) m l^2` → `\frac{m l^{2}}{2}`,
//!   `(-3/4) a/b` → `-\frac{3 a}{4 b}`, `1/2` → `\frac{1}{2}`, `x^{-1}` → `\frac{1}{x}`.
//! - **Powers** are `base^{exponent}` with the exponent always in braces and printed
//!   as a full expression (`x^{a + b}`, `x^{\frac{3}{2}}`, `x^{-a}`). The exponent
//!   `1/2` is `\sqrt{x}` (so `x^{-1/2}` is `\frac{1}{\sqrt{x}}`). A base that is not a
//!   symbol or a non-negative integer is parenthesised: `(a + b)^{2}`, `(-x)^{2}`
//!   (whereas `-(x^2)` is `-x^{2}`), `(x^{2})^{3}`, `\left(\frac{a}{b}\right)^{2}`.
//!   A positive integer power of a named function is written on the function name:
//!   `\sin^{2}(x)` (never `\sin^{-1}`: negative powers are fractions, `\frac{1}{\sin(x)}`).
//! - **Functions**: `\sin`, `\cos`, `\tan`, `\ln` (for `log`), `\sinh`, `\cosh`,
//!   `\tanh`, `\arcsin`, `\arccos`, `\arctan`, anything else `\operatorname{name}`;
//!   the argument always in parentheses: `\sin(\varphi_{1})`, `\cos(a + b)`.
//!   `exp(x)` is `e^{x}` (its powers are parenthesised: `(e^{x})^{2}`).
//! - **Parentheses** are plain `( )`, or `\left( \right)` when the enclosed text
//!   contains a `\frac`.

use crate::emit::notation::{self, Notation};
use crate::expr::{Expr, Func};

/// Prints `e` as math-mode LaTeX.
///
/// `names` is the model's override table: it is asked for every symbol, and its
/// answer is used verbatim; when it returns `None` the symbol is printed by
/// [`latex_symbol`]. See the module documentation for the conventions.
pub fn latex(e: &Expr, names: &dyn Fn(&str) -> Option<String>) -> String {
    Printer { names }.top(e)
}

/// The default LaTeX rendering of a symbol name.
///
/// - a trailing `_ddot` / `_dot` becomes `\ddot{..}` / `\dot{..}` over the base
///   (the subscript stays outside the accent): `phi1_dot` → `\dot{\varphi}_{1}`,
///   `x_ddot` → `\ddot{x}`;
/// - the base is split at its first `_`; the rest (its own `_` separated parts
///   joined by `,`) is the subscript: `l_AB` → `l_{AB}`, `k_1` → `k_{1}`,
///   `x_1_2` → `x_{1,2}`; trailing digits of the head are a subscript too:
///   `m12` → `m_{12}`, `L0` → `L_{0}`, `m1_a` → `m_{1,a}`;
/// - a head (or subscript part) that is a Greek name becomes the letter:
///   `alpha` → `\alpha`, with `epsilon` → `\varepsilon`, `theta` → `\vartheta`,
///   `phi` → `\varphi`; capitalised `Gamma`, `Delta`, `Theta`, `Lambda`, `Xi`,
///   `Pi`, `Sigma`, `Upsilon`, `Phi`, `Psi`, `Omega` → `\Gamma`, ...;
/// - any other head is printed as is if it is one character, as `\mathit{..}`
///   otherwise: `dL` → `\mathit{dL}`;
/// - LaTeX special characters are escaped.
pub fn latex_symbol(name: &str) -> String {
    let (base, accent) = match name.strip_suffix("_ddot") {
        Some(b) if !b.is_empty() => (b, Some("\\ddot")),
        _ => match name.strip_suffix("_dot") {
            Some(b) if !b.is_empty() => (b, Some("\\dot")),
            _ => (name, None),
        },
    };
    let (head, mut subs): (&str, Vec<&str>) = match base.split_once('_') {
        Some((h, rest)) if !h.is_empty() => (h, rest.split('_').filter(|p| !p.is_empty()).collect()),
        _ => (base, Vec::new()),
    };
    let stem = head.trim_end_matches(|c: char| c.is_ascii_digit());
    let head = if !stem.is_empty() && stem.len() < head.len() {
        subs.insert(0, &head[stem.len()..]);
        stem
    } else {
        head
    };
    let head = match greek(head) {
        Some(g) => g.to_string(),
        None if head.chars().count() == 1 => escape(head),
        None => format!("\\mathit{{{}}}", escape(head)),
    };
    let mut out = match accent {
        Some(a) => format!("{a}{{{head}}}"),
        None => head,
    };
    if !subs.is_empty() {
        let parts: Vec<String> = subs.iter().map(|p| greek(p).map_or_else(|| escape(p), str::to_string)).collect();
        out.push_str("_{");
        out.push_str(&parts.join(","));
        out.push('}');
    }
    out
}

/// The Greek letters once, for names and for text: the letter, its LaTeX in the
/// lecture notes' variants (ε, ϑ, φ), and the names a model spells it with.
const GREEK: [(char, &str, &[&str]); 51] = [
    ('α', "\\alpha", &["alpha"]),
    ('β', "\\beta", &["beta"]),
    ('γ', "\\gamma", &["gamma"]),
    ('δ', "\\delta", &["delta"]),
    ('ε', "\\varepsilon", &["epsilon", "varepsilon"]),
    ('ζ', "\\zeta", &["zeta"]),
    ('η', "\\eta", &["eta"]),
    ('θ', "\\vartheta", &["theta", "vartheta"]),
    ('ι', "\\iota", &["iota"]),
    ('κ', "\\kappa", &["kappa"]),
    ('λ', "\\lambda", &["lambda"]),
    ('μ', "\\mu", &["mu"]),
    ('ν', "\\nu", &["nu"]),
    ('ξ', "\\xi", &["xi"]),
    ('ο', "o", &[]),
    ('π', "\\pi", &["pi"]),
    ('ρ', "\\rho", &["rho"]),
    ('ς', "\\varsigma", &[]),
    ('σ', "\\sigma", &["sigma"]),
    ('τ', "\\tau", &["tau"]),
    ('υ', "\\upsilon", &["upsilon"]),
    ('φ', "\\varphi", &["phi", "varphi"]),
    ('χ', "\\chi", &["chi"]),
    ('ψ', "\\psi", &["psi"]),
    ('ω', "\\omega", &["omega"]),
    ('Α', "A", &[]),
    ('Β', "B", &[]),
    ('Γ', "\\Gamma", &["Gamma"]),
    ('Δ', "\\Delta", &["Delta"]),
    ('Ε', "E", &[]),
    ('Ζ', "Z", &[]),
    ('Η', "H", &[]),
    ('Θ', "\\Theta", &["Theta"]),
    ('Ι', "I", &[]),
    ('Κ', "K", &[]),
    ('Λ', "\\Lambda", &["Lambda"]),
    ('Μ', "M", &[]),
    ('Ν', "N", &[]),
    ('Ξ', "\\Xi", &["Xi"]),
    ('Ο', "O", &[]),
    ('Π', "\\Pi", &["Pi"]),
    ('Ρ', "P", &[]),
    ('Σ', "\\Sigma", &["Sigma"]),
    ('Τ', "T", &[]),
    ('Υ', "\\Upsilon", &["Upsilon"]),
    ('Φ', "\\Phi", &["Phi"]),
    ('Χ', "X", &[]),
    ('Ψ', "\\Psi", &["Psi"]),
    ('Ω', "\\Omega", &["Omega"]),
    ('ϕ', "\\phi", &[]),
    ('ϑ', "\\vartheta", &[]),
];

/// The LaTeX letter for a Greek name (`phi`, `varphi`, `Omega`).
fn greek(name: &str) -> Option<&'static str> {
    GREEK.iter().find(|(_, _, names)| names.contains(&name)).map(|(_, l, _)| *l)
}

/// The LaTeX of a Greek letter in text (`ω` → `\omega`; `Α` → `A`).
pub(super) fn greek_letter(c: char) -> Option<&'static str> {
    GREEK.iter().find(|(g, _, _)| *g == c).map(|(_, l, _)| *l)
}

/// Escapes the characters that are special in LaTeX math mode.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '#' | '$' | '%' | '&' | '{' | '}' | '_' => {
                out.push('\\');
                out.push(c);
            }
            '\\' => out.push_str("\\backslash{}"),
            '^' => out.push_str("\\hat{}"),
            '~' => out.push_str("\\sim{}"),
            _ => out.push(c),
        }
    }
    out
}

/// Joins printed factors with a space, or `\cdot` before a leading digit.
fn juxtapose(items: &[String]) -> String {
    let mut out = String::new();
    for (i, s) in items.iter().enumerate() {
        if i > 0 {
            out.push_str(if s.starts_with(|c: char| c.is_ascii_digit()) { " \\cdot " } else { " " });
        }
        out.push_str(s);
    }
    out
}

/// The printer, carrying the override table.
struct Printer<'a> {
    names: &'a dyn Fn(&str) -> Option<String>,
}

impl Printer<'_> {
    /// Any expression, needing no parentheses around it.
    fn top(&self, e: &Expr) -> String {
        notation::top(self, e)
    }

    /// The product `(p/q) * factors`, as juxtaposition or one fraction.
    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String {
        let mut num: Vec<&Expr> = Vec::new();
        let mut den: Vec<Expr> = Vec::new();
        for f in factors {
            match f.reciprocal() {
                Some(d) => den.push(d),
                None => num.push(f),
            }
        }
        num.sort_by_key(|f| f.factor_rank());
        den.sort_by_key(Expr::factor_rank);
        if q == 1 && den.is_empty() {
            return self.factors(p, &num, false);
        }
        let den: Vec<&Expr> = den.iter().collect();
        format!("\\frac{{{}}}{{{}}}", self.factors(p, &num, true), self.factors(q, &den, true))
    }

    /// `c * factors` juxtaposed (`c` omitted when 1); inside a fraction a lone
    /// factor needs no parentheses.
    fn factors(&self, c: u128, factors: &[&Expr], in_frac: bool) -> String {
        if c == 1 {
            match factors {
                [] => return "1".to_string(),
                [f] if in_frac => return self.top(f),
                _ => {}
            }
        }
        let mut items = Vec::with_capacity(factors.len() + 1);
        if c != 1 {
            items.push(c.to_string());
        }
        items.extend(factors.iter().map(|f| self.factor(f)));
        juxtapose(&items)
    }

    /// A factor of a product: an atom, a power, a function, or parenthesised.
    fn factor(&self, e: &Expr) -> String {
        match e {
            Expr::Sym(s) => self.symbol(s),
            Expr::Num(n, 1) if *n >= 0 => n.to_string(),
            Expr::Pow(b, x) if !matches!(**x, Expr::Num(n, _) if n < 0) => self.power(b, x),
            Expr::Fun(f, args) => self.function(*f, args, None),
            Expr::Pi => "\\pi".to_string(),
            _ => self.paren(&self.top(e)),
        }
    }

    /// `b^x` for an exponent that is not a negative number.
    fn power(&self, b: &Expr, x: &Expr) -> String {
        match (b, x) {
            (_, Expr::Num(1, 2)) => format!("\\sqrt{{{}}}", self.top(b)),
            (Expr::Fun(f, args), Expr::Num(k, 1)) if *k > 0 && *f != Func::Exp => self.function(*f, args, Some(*k)),
            _ => format!("{}^{{{}}}", self.base(b), self.top(x)),
        }
    }

    /// The base of a power: a symbol or a non-negative integer, else parenthesised.
    fn base(&self, e: &Expr) -> String {
        match e {
            Expr::Sym(s) => {
                let t = self.symbol(s);
                if t.contains('^') || t.contains('\'') {
                    format!("{{{t}}}")
                } else {
                    t
                }
            }
            Expr::Num(n, 1) if *n >= 0 => n.to_string(),
            Expr::Pi => "\\pi".to_string(),
            _ => self.paren(&self.top(e)),
        }
    }

    /// A function application, optionally raised to a positive integer power
    /// written on the function name.
    fn function(&self, f: Func, args: &[Expr], power: Option<i128>) -> String {
        let arg = args.iter().map(|a| self.top(a)).collect::<Vec<_>>().join(", ");
        let name = match f {
            Func::Exp if power.is_none() => return format!("e^{{{arg}}}"),
            Func::Abs => {
                let bars = format!("\\left|{arg}\\right|");
                return match power {
                    Some(k) => format!("{bars}^{{{k}}}"),
                    None => bars,
                };
            }
            Func::Sin | Func::Cos | Func::Tan | Func::Exp => format!("\\{f}"),
            Func::Log => "\\ln".to_string(),
            Func::Asin => "\\arcsin".to_string(),
            Func::Acos => "\\arccos".to_string(),
            Func::Atan2 | Func::Sign => format!("\\operatorname{{{f}}}"),
        };
        match power {
            Some(k) => format!("{name}^{{{k}}}{}", self.paren(&arg)),
            None => format!("{name}{}", self.paren(&arg)),
        }
    }

    /// A symbol: the override, else the default rule.
    fn symbol(&self, s: &str) -> String {
        (self.names)(s).unwrap_or_else(|| latex_symbol(s))
    }

    /// Parentheses, sized with `\left \right` around fractions.
    fn paren(&self, s: &str) -> String {
        if s.contains("\\frac") {
            format!("\\left({s}\\right)")
        } else {
            format!("({s})")
        }
    }
}

impl Notation for Printer<'_> {
    fn zero(&self) -> String {
        "0".to_string()
    }

    fn product(&self, p: u128, q: u128, factors: &[Expr]) -> String {
        Printer::product(self, p, q, factors)
    }

    fn factor(&self, e: &Expr) -> String {
        Printer::factor(self, e)
    }

    /// Parentheses, sized with `\left \right` around fractions.
    fn paren(&self, s: &str) -> String {
        Printer::paren(self, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::expr::build::*;

    macro_rules! check {
        ($e:expr, $want:expr) => {
            assert_eq!(latex(&$e, &|_| None), $want)
        };
    }
    macro_rules! sym {
        ($name:expr, $want:expr) => {
            assert_eq!(latex_symbol($name), $want)
        };
    }

    #[test]
    fn symbols() {
        sym!("x", "x");
        sym!("phi1", "\\varphi_{1}");
        sym!("phi1_dot", "\\dot{\\varphi}_{1}");
        sym!("theta2_ddot", "\\ddot{\\vartheta}_{2}");
        sym!("x_ddot", "\\ddot{x}");
        sym!("x_dot", "\\dot{x}");
        sym!("l_AB", "l_{AB}");
        sym!("m12", "m_{12}");
        sym!("k_1", "k_{1}");
        sym!("L0", "L_{0}");
        sym!("dL", "\\mathit{dL}");
        sym!("dL_dot", "\\dot{\\mathit{dL}}");
        sym!("Omega", "\\Omega");
        sym!("omega0", "\\omega_{0}");
        sym!("epsilon", "\\varepsilon");
        sym!("alpha", "\\alpha");
        sym!("x_alpha", "x_{\\alpha}");
        sym!("m1_a", "m_{1,a}");
        sym!("x_1_2", "x_{1,2}");
        sym!("phi_1_dot", "\\dot{\\varphi}_{1}");
        sym!("_dot", "\\mathit{\\_dot}");
        sym!("a#b", "\\mathit{a\\#b}");
    }

    #[test]
    fn numbers() {
        check!(n(0), "0");
        check!(n(1), "1");
        check!(n(-1), "-1");
        check!(n(42), "42");
        check!(r(1, 2), "\\frac{1}{2}");
        check!(r(-3, 4), "-\\frac{3}{4}");
        check!(mul(vec![n(2), n(3)]), "2 \\cdot 3");
        check!(mul(vec![n(2), pow(n(3), s("x"))]), "2 \\cdot 3^{x}");
    }

    #[test]
    fn signs() {
        check!(neg(s("x")), "-x");
        check!(neg(neg(s("x"))), "-(-x)");
        check!(neg(pow(s("x"), n(2))), "-x^{2}");
        check!(pow(neg(s("x")), n(2)), "(-x)^{2}");
        check!(pow(n(-2), n(2)), "(-2)^{2}");
        check!(add(vec![neg(s("a")), s("b")]), "-a + b");
        check!(add(vec![s("a"), mul(vec![n(-2), s("b")])]), "a - 2 b");
        check!(add(vec![s("a"), n(-3)]), "a - 3");
        check!(add(vec![s("a"), neg(add(vec![s("b"), s("c")]))]), "a - (b + c)");
        check!(neg(add(vec![s("a"), s("b")])), "-(a + b)");
        check!(add(vec![s("a"), add(vec![s("b"), s("c")])]), "a + (b + c)");
        check!(mul(vec![s("a"), neg(s("b"))]), "a (-b)");
    }

    #[test]
    fn powers() {
        check!(pow(add(vec![s("a"), s("b")]), n(2)), "(a + b)^{2}");
        check!(pow(s("x"), n(-1)), "\\frac{1}{x}");
        check!(pow(s("x"), n(-2)), "\\frac{1}{x^{2}}");
        check!(pow(s("x"), add(vec![s("a"), s("b")])), "x^{a + b}");
        check!(pow(s("x"), neg(s("a"))), "x^{-a}");
        check!(pow(s("x"), r(3, 2)), "x^{\\frac{3}{2}}");
        check!(pow(pow(s("x"), n(2)), n(3)), "(x^{2})^{3}");
        check!(pow(add(vec![s("a"), s("b")]), r(1, 2)), "\\sqrt{a + b}");
        check!(pow(s("x"), r(-1, 2)), "\\frac{1}{\\sqrt{x}}");
        check!(pow(pow(s("x"), r(1, 2)), n(3)), "(\\sqrt{x})^{3}");
        check!(pow(r(1, 2), s("x")), "\\left(\\frac{1}{2}\\right)^{x}");
        check!(pow(mul(vec![s("a"), pow(s("b"), n(-1))]), n(2)), "\\left(\\frac{a}{b}\\right)^{2}");
        check!(pow(mul(vec![s("a"), s("b")]), n(2)), "(a b)^{2}");
        check!(pow(s("phi1_dot"), n(2)), "\\dot{\\varphi}_{1}^{2}");
    }

    #[test]
    fn quotients() {
        check!(mul(vec![r(1, 2), s("m"), pow(s("l"), n(2))]), "\\frac{m l^{2}}{2}");
        check!(mul(vec![r(-3, 4), s("a"), pow(s("b"), n(-1))]), "-\\frac{3 a}{4 b}");
        check!(mul(vec![s("a"), pow(s("b"), n(-1)), s("c"), pow(s("d"), n(-1))]), "\\frac{a c}{b d}");
        check!(mul(vec![s("a"), pow(add(vec![s("b"), s("c")]), n(-1))]), "\\frac{a}{b + c}");
        check!(mul(vec![s("a"), pow(s("b"), n(-1)), pow(add(vec![s("c"), s("d")]), n(-1))]), "\\frac{a}{b (c + d)}");
        check!(mul(vec![add(vec![s("a"), s("b")]), pow(s("c"), n(-1))]), "\\frac{a + b}{c}");
        check!(neg(mul(vec![s("a"), pow(s("b"), n(-1))])), "-\\left(\\frac{a}{b}\\right)");
        check!(mul(vec![n(-1), s("a"), pow(s("b"), n(-1))]), "-\\frac{a}{b}");
        check!(mul(vec![n(2), pow(s("x"), n(-3))]), "\\frac{2}{x^{3}}");
        check!(pow(fun("sin", s("x")), n(-1)), "\\frac{1}{\\sin(x)}");
        check!(pow(fun("cos", s("x")), n(-2)), "\\frac{1}{\\cos^{2}(x)}");
        check!(
            add(vec![mul(vec![r(1, 2), s("m"), pow(s("v"), n(2))]), mul(vec![n(-1), s("m"), s("g"), s("h")])]),
            "\\frac{m v^{2}}{2} - m g h"
        );
    }

    #[test]
    fn functions() {
        check!(fun("sin", add(vec![s("a"), s("b")])), "\\sin(a + b)");
        check!(pow(fun("sin", s("x")), n(2)), "\\sin^{2}(x)");
        check!(pow(fun("sin", s("x")), s("a")), "(\\sin(x))^{a}");
        check!(fun("cos", s("phi1")), "\\cos(\\varphi_{1})");
        check!(fun("tan", neg(s("x"))), "\\tan(-x)");
        check!(fun("log", s("x")), "\\ln(x)");
        check!(pow(fun("log", s("x")), n(3)), "\\ln^{3}(x)");
        check!(fun("exp", neg(s("x"))), "e^{-x}");
        check!(pow(fun("exp", s("x")), n(2)), "(e^{x})^{2}");
        check!(fun("sin", mul(vec![s("a"), pow(s("b"), n(-1))])), "\\sin\\left(\\frac{a}{b}\\right)");
        check!(fun("asin", s("x")), "\\arcsin(x)");
        check!(fun("acos", s("x")), "\\arccos(x)");
        check!(fun2("atan2", s("y"), neg(s("x"))), "\\operatorname{atan2}(y, -x)");
        check!(fun("abs", add(vec![s("a"), neg(s("b"))])), "\\left|a - b\\right|");
        check!(pow(fun("abs", s("x")), n(2)), "\\left|x\\right|^{2}");
        check!(fun("sign", s("x")), "\\operatorname{sign}(x)");
        check!(mul(vec![n(2), Expr::Pi, s("l")]), "2 \\pi l");
        check!(pow(Expr::Pi, n(2)), "\\pi^{2}");
        check!(mul(vec![s("a"), fun("sin", s("x"))]), "a \\sin(x)");
    }

    #[test]
    fn products() {
        check!(
            mul(vec![n(-1), pow(s("phi1_dot"), n(2)), fun("sin", s("phi1")), s("m2"), s("l1")]),
            "-m_{2} l_{1} \\sin(\\varphi_{1}) \\dot{\\varphi}_{1}^{2}"
        );
        check!(
            mul(vec![s("x_ddot"), s("phi_dot"), add(vec![s("a"), s("b")]), fun("cos", s("x")), s("m")]),
            "m \\cos(x) (a + b) \\dot{\\varphi} \\ddot{x}"
        );
        check!(mul(vec![s("a"), add(vec![s("b"), s("c")])]), "a (b + c)");
        check!(mul(vec![s("a"), mul(vec![s("b"), s("c")])]), "a (b c)");
        check!(mul(vec![n(1), s("x")]), "x");
    }

    #[test]
    fn overrides() {
        let names = |s: &str| match s {
            "x" => Some("\\hat{x}".to_string()),
            "y" => Some("y'".to_string()),
            _ => None,
        };
        assert_eq!(latex(&mul(vec![n(2), s("x"), s("z1")]), &names), "2 \\hat{x} z_{1}");
        assert_eq!(latex(&pow(s("y"), n(2)), &names), "{y'}^{2}");
    }
}
