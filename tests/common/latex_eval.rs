//! A numeric reader of the LaTeX that eomgen writes, independent of its printer: a
//! recursive-descent evaluator of the math it emits (sums, juxtaposed and `\cdot`
//! products, `\frac`/`\dfrac`, powers `^{…}`, `\sqrt`, the functions with their
//! power-on-the-name form `\sin^{2}(x)`, `e^{x}`, `\left|x\right|`, `\bigl( \bigr)`),
//! and of the `align*` equations of a document (continuation lines `&\quad …` joined).
//!
//! Symbols are read by longest match against a table of their LaTeX spellings, so the
//! test decides what `\dot{\varphi}_{1}` means, not the printer.

use std::collections::BTreeMap;

/// Values of symbols by their LaTeX spelling.
pub type Symbols = BTreeMap<String, f64>;

/// The value of one LaTeX math expression.
pub fn eval(src: &str, symbols: &Symbols) -> Result<f64, String> {
    let mut r = Reader { s: src, i: 0, symbols };
    let v = r.expr()?;
    r.ws();
    if r.i < r.s.len() {
        return Err(format!("unread `{}` in `{src}`", &r.s[r.i..]));
    }
    Ok(v)
}

/// The equations `lhs &= rhs` of every `align*` environment, in order, with their
/// continuation lines joined and `\nonumber`, `\\[…]` and line ends removed.
pub fn equations(tex: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let mut inside = false;
    for line in tex.lines() {
        let l = line.trim();
        if l.starts_with("\\begin{align*}") {
            inside = true;
            continue;
        }
        if l.starts_with("\\end{align*}") {
            inside = false;
            continue;
        }
        if !inside {
            continue;
        }
        let l = l.trim_end_matches("\\\\").replace("\\nonumber", "");
        let l = l.trim();
        if let Some(rest) = l.strip_prefix("&\\quad") {
            if let Some(last) = out.last_mut() {
                last.1.push(' ');
                last.1.push_str(rest.trim());
            }
        } else if let Some((lhs, rhs)) = l.split_once("&=") {
            out.push((lhs.trim().to_string(), rhs.trim().to_string()));
        }
    }
    out
}

/// The entries of a `\begin{bmatrix} … \end{bmatrix}` (rows of cells).
pub fn bmatrix(src: &str) -> Option<Vec<Vec<String>>> {
    let body = src.trim().strip_prefix("\\begin{bmatrix}")?;
    let end = body.find("\\end{bmatrix}")?;
    let body = &body[..end];
    let mut rows = Vec::new();
    for row in split_top(body, "\\\\") {
        // `\\[1ex]` leaves `[1ex]` at the start of the next row.
        let row = row.trim();
        let row = if row.starts_with('[') { &row[row.find(']').map_or(0, |k| k + 1)..] } else { row };
        rows.push(split_top(row, "&").into_iter().map(|c| c.trim().to_string()).collect());
    }
    Some(rows)
}

/// `s` split at `sep` outside braces.
fn split_top<'a>(s: &'a str, sep: &str) -> Vec<&'a str> {
    let (mut depth, mut start, mut out) = (0i32, 0, Vec::new());
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'{' => depth += 1,
            b'}' => depth -= 1,
            _ if depth == 0 && s[i..].starts_with(sep) => {
                out.push(&s[start..i]);
                i += sep.len();
                start = i;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out.push(&s[start..]);
    out
}

struct Reader<'a> {
    s: &'a str,
    i: usize,
    symbols: &'a Symbols,
}

/// A function of the LaTeX reader: its arguments to its value.
type Function = fn(&[f64]) -> f64;

const FUNCTIONS: [(&str, Function); 9] = [
    ("\\operatorname{atan2}", |a| a[0].atan2(a[1])),
    ("\\operatorname{sign}", |a| {
        if a[0] > 0.0 {
            1.0
        } else if a[0] < 0.0 {
            -1.0
        } else {
            0.0
        }
    }),
    ("\\arcsin", |a| a[0].asin()),
    ("\\arccos", |a| a[0].acos()),
    ("\\sin", |a| a[0].sin()),
    ("\\cos", |a| a[0].cos()),
    ("\\tan", |a| a[0].tan()),
    ("\\exp", |a| a[0].exp()),
    ("\\ln", |a| a[0].ln()),
];

const OPEN: [&str; 6] = ["\\left(", "\\bigl(", "\\Bigl(", "\\biggl(", "\\Biggl(", "("];
const CLOSE: [&str; 6] = ["\\right)", "\\bigr)", "\\Bigr)", "\\biggr)", "\\Biggr)", ")"];

impl<'a> Reader<'a> {
    fn rest(&self) -> &'a str {
        &self.s[self.i..]
    }

    fn ws(&mut self) {
        loop {
            let r = self.rest();
            let t = r.trim_start();
            let mut skip = r.len() - t.len();
            for filler in ["\\allowbreak{}", "\\allowbreak", "\\,", "\\;", "\\!", "\\quad", "\\qquad"] {
                if t.starts_with(filler) {
                    skip += filler.len();
                    break;
                }
            }
            if skip == 0 {
                return;
            }
            self.i += skip;
        }
    }

    fn eat(&mut self, t: &str) -> bool {
        self.ws();
        if self.rest().starts_with(t) {
            self.i += t.len();
            true
        } else {
            false
        }
    }

    fn expect(&mut self, t: &str) -> Result<(), String> {
        if self.eat(t) {
            Ok(())
        } else {
            Err(format!("expected `{t}` at `{}` in `{}`", self.rest(), self.s))
        }
    }

    fn at_end_of_term(&mut self) -> bool {
        self.ws();
        let r = self.rest();
        r.is_empty()
            || r.starts_with(['+', '-', '}', ')', ',', '&', '='])
            || r.starts_with("\\right")
            || r.starts_with("\\bigr")
            || r.starts_with("\\Bigr")
            || r.starts_with("\\biggr")
            || r.starts_with("\\Biggr")
            || r.starts_with("\\\\")
            || r.starts_with("\\end")
    }

    /// A sum of terms, with an optional leading sign.
    fn expr(&mut self) -> Result<f64, String> {
        let mut v = if self.eat("-") {
            -self.term()?
        } else {
            self.eat("+");
            self.term()?
        };
        loop {
            if self.eat("+") {
                v += self.term()?;
            } else if self.eat("-") {
                v -= self.term()?;
            } else {
                return Ok(v);
            }
        }
    }

    /// Juxtaposed factors, optionally separated by `\cdot`.
    fn term(&mut self) -> Result<f64, String> {
        let mut v = self.factor()?;
        loop {
            self.eat("\\cdot");
            if self.at_end_of_term() {
                return Ok(v);
            }
            v *= self.factor()?;
        }
    }

    /// A primary with an optional exponent `^{…}` (or `^d`).
    fn factor(&mut self) -> Result<f64, String> {
        let b = self.primary()?;
        if self.eat("^") {
            let x = if self.eat("{") {
                let x = self.expr()?;
                self.expect("}")?;
                x
            } else {
                self.number()?
            };
            return Ok(pow(b, x));
        }
        Ok(b)
    }

    fn number(&mut self) -> Result<f64, String> {
        self.ws();
        let r = self.rest();
        let n = r.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(r.len());
        if n == 0 {
            return Err(format!("expected a number at `{r}`"));
        }
        let v = r[..n].parse::<f64>().map_err(|e| format!("`{}`: {e}", &r[..n]))?;
        self.i += n;
        Ok(v)
    }

    /// The longest symbol spelling at the cursor.
    fn symbol(&mut self) -> Option<f64> {
        let r = self.rest();
        let best = self.symbols.iter().filter(|(k, _)| r.starts_with(k.as_str())).max_by_key(|(k, _)| k.len());
        let (k, v) = best?;
        // `e^{` is the exponential unless the model has a symbol `e`.
        self.i += k.len();
        Some(*v)
    }

    fn group(&mut self) -> Result<f64, String> {
        self.expect("{")?;
        let v = self.expr()?;
        self.expect("}")?;
        Ok(v)
    }

    /// `(…)` in any of its sizes.
    fn parenthesised(&mut self) -> Result<Option<Vec<f64>>, String> {
        self.ws();
        let Some(k) = OPEN.iter().position(|o| self.rest().starts_with(o)) else { return Ok(None) };
        self.i += OPEN[k].len();
        let mut args = vec![self.expr()?];
        while self.eat(",") {
            args.push(self.expr()?);
        }
        self.ws();
        let Some(c) = CLOSE.iter().find(|c| self.rest().starts_with(**c)) else {
            return Err(format!("unclosed parenthesis at `{}` in `{}`", self.rest(), self.s));
        };
        self.i += c.len();
        Ok(Some(args))
    }

    fn primary(&mut self) -> Result<f64, String> {
        self.ws();
        if let Some(v) = self.symbol() {
            return Ok(v);
        }
        let r = self.rest();
        if r.starts_with(|c: char| c.is_ascii_digit()) {
            return self.number();
        }
        if self.eat("\\pi") {
            return Ok(std::f64::consts::PI);
        }
        if let Some(args) = self.parenthesised()? {
            return match args.as_slice() {
                [v] => Ok(*v),
                _ => Err(format!("a tuple in `{}`", self.s)),
            };
        }
        if self.eat("\\left|") {
            let v = self.expr()?;
            self.expect("\\right|")?;
            return Ok(v.abs());
        }
        for frac in ["\\frac", "\\dfrac", "\\tfrac"] {
            if self.eat(frac) {
                let n = self.group()?;
                let d = self.group()?;
                return Ok(n / d);
            }
        }
        if self.eat("\\sqrt") {
            return Ok(self.group()?.sqrt());
        }
        if self.eat("e^") {
            return Ok(self.group()?.exp());
        }
        for (name, f) in FUNCTIONS {
            if self.eat(name) {
                // `\sin^{2}(x)`: the power on the name.
                let power = if self.eat("^") { Some(self.group()?) } else { None };
                let Some(args) = self.parenthesised()? else {
                    return Err(format!("`{name}` without an argument in `{}`", self.s));
                };
                let v = f(&args);
                return Ok(power.map_or(v, |k| pow(v, k)));
            }
        }
        if r.starts_with('{') {
            return self.group();
        }
        Err(format!("cannot read `{r}` in `{}`", self.s))
    }
}

fn pow(b: f64, x: f64) -> f64 {
    if x.fract() == 0.0 && x.abs() < 1e9 {
        b.powi(x as i32)
    } else {
        b.powf(x)
    }
}
