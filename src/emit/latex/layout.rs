//! Layout: matrices, fractions, aligned equations and line breaking by estimated width.

use super::*;

/// A `bmatrix` of printed cells. Fractions are in display size, with room between
/// the rows (a row's `\\[..]` only counts beyond its own depth, hence more after a
/// row of fractions than before one).
pub(super) fn bmatrix(cells: &[Vec<String>]) -> String {
    let tall: Vec<bool> = cells.iter().map(|r| r.iter().any(|c| c.contains("\\frac"))).collect();
    let mut out = String::from("\\begin{bmatrix} ");
    for (i, row) in cells.iter().enumerate() {
        let row: Vec<String> = row.iter().map(|c| dfrac(c)).collect();
        out.push_str(&row.join(" & "));
        out.push_str(match (tall[i], tall.get(i + 1)) {
            (_, None) => " ",
            (true, Some(_)) => " \\\\[2ex] ",
            (false, Some(true)) => " \\\\[1ex] ",
            (false, Some(false)) => " \\\\ ",
        });
    }
    out.push_str("\\end{bmatrix}");
    out
}

/// `\frac` outside any braces as `\dfrac`: display size in a matrix cell, while
/// fractions in exponents and nested fractions stay as they are.
pub(super) fn dfrac(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    let mut depth = 0usize;
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        if depth == 0 && rest.starts_with("\\frac") {
            out.push_str("\\dfrac");
            rest = &rest[5..];
            continue;
        }
        if rest.starts_with('\\') && rest.len() > 1 {
            let n = 1 + rest[1..].chars().next().map_or(0, char::len_utf8);
            out.push_str(&rest[..n]);
            rest = &rest[n..];
            continue;
        }
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

pub(super) fn paren(s: &str) -> String {
    if s.contains("\\frac") {
        format!("\\left({s}\\right)")
    } else {
        format!("({s})")
    }
}

pub(super) fn brace_if_scripted(s: &str) -> String {
    if s.contains(['_', '^']) {
        format!("{{{s}}}")
    } else {
        s.to_string()
    }
}

/// The equations as an `align` (each numbered on its last line) or `align*`, a long
/// right-hand side broken before a piece and continued as `&\quad ...`.
pub(super) fn align(eqs: &[Eq], numbered: bool) -> String {
    let env = if numbered { "align" } else { "align*" };
    let mut rows = Vec::new();
    for eq in eqs {
        let (lead, budget) = match eq.lhs.as_str() {
            "" => ("& ".to_string(), WIDTH),
            lhs => (format!("{lhs} &= "), WIDTH - width(lhs) - 3.0),
        };
        let lines = break_lines(&eq.pieces, budget);
        for (i, line) in lines.iter().enumerate() {
            let mut row = if i == 0 { format!("{lead}{line}") } else { format!("&\\quad {line}") };
            if i + 1 < lines.len() && numbered {
                row.push_str(" \\nonumber");
            }
            if let (true, Some(label)) = (i + 1 == lines.len(), &eq.label) {
                row.push_str(&format!(" \\label{{{label}}}"));
            }
            rows.push(row);
        }
    }
    format!("\\begin{{{env}}}\n  {}\n\\end{{{env}}}", rows.join(" \\\\\n  "))
}

/// Joins pieces into lines greedily, a line at most `budget` wide (a piece wider
/// than that gets a line of its own); a short right-hand side `= ..` may overrun
/// the budget by [`SLACK`] rather than stand alone.
pub(super) fn break_lines(pieces: &[String], budget: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let (mut line, mut used) = (String::new(), 0.0);
    for p in pieces {
        let w = width(p) + 1.0;
        let slack = if p.starts_with("= ") && w <= SLACK { SLACK } else { 0.0 };
        if !line.is_empty() && used + w > budget + slack {
            lines.push(std::mem::take(&mut line));
            used = 0.0;
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(p);
        used += w;
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// An estimate of the printed width of math-mode LaTeX, in units of about half an
/// em: a letter or digit 1, a binary operator with its spaces 2.4, a sub- or
/// superscript 0.7 of its content, a fraction its wider part.
pub(super) fn width(s: &str) -> f64 {
    let chars: Vec<char> = s.chars().collect();
    Width { chars: &chars, at: 0 }.until_close()
}

pub(super) struct Width<'a> {
    pub(super) chars: &'a [char],
    pub(super) at: usize,
}

impl Width<'_> {
    pub(super) fn until_close(&mut self) -> f64 {
        let mut w = 0.0;
        while let Some(&c) = self.chars.get(self.at) {
            if c == '}' {
                self.at += 1;
                break;
            }
            w += self.token();
        }
        w
    }

    /// The next token: a group, a command with its arguments, a script, a character.
    pub(super) fn token(&mut self) -> f64 {
        let Some(&c) = self.chars.get(self.at) else { return 0.0 };
        self.at += 1;
        match c {
            '{' => self.until_close(),
            '\\' => self.command(),
            '_' | '^' => 0.7 * self.token(),
            '+' | '-' | '<' | '>' => 2.4,
            '=' => 2.8,
            '(' | ')' | '[' | ']' | '|' | ',' | '.' => 0.8,
            ' ' | '&' | '\n' => 0.0,
            _ => 1.0,
        }
    }

    pub(super) fn command(&mut self) -> f64 {
        let start = self.at;
        while self.chars.get(self.at).is_some_and(|c| c.is_ascii_alphabetic()) {
            self.at += 1;
        }
        if self.at == start {
            let c = self.chars.get(self.at).copied();
            self.at += 1;
            return match c {
                Some(',') => 0.3,
                Some(';') => 0.6,
                Some('\\') => 0.0,
                _ => 1.0,
            };
        }
        let name: String = self.chars[start..self.at].iter().collect();
        match name.as_str() {
            "frac" | "dfrac" => self.token().max(self.token()) + 0.4,
            "sqrt" => self.token() + 1.6,
            "left" | "right" => 0.8 * self.token().min(1.0),
            "label" => {
                self.token();
                0.0
            }
            "bigl" | "bigr" | "Bigl" | "Bigr" => 0.0,
            "mathit" | "mathrm" | "mathbf" | "mathsf" | "boldsymbol" | "operatorname" | "text" | "dot" | "ddot"
            | "hat" | "bar" | "tilde" | "vec" | "nonumber" | "begin" | "end" => 0.0,
            "sin" | "cos" | "tan" | "ln" | "exp" | "sinh" | "cosh" | "tanh" | "arcsin" | "arccos" | "arctan" => {
                0.9 * name.len() as f64 + 0.3
            }
            "cdot" | "pm" | "mp" | "times" => 2.4,
            "neq" | "leq" | "geq" | "approx" => 2.8,
            "quad" => 2.0,
            "qquad" => 4.0,
            _ => 1.0,
        }
    }
}
