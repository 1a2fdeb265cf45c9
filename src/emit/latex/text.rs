//! Numbers and running text: significant digits, escaping, Unicode to LaTeX, labels.

/// A number to about four significant digits, as math-mode LaTeX: `0.3815`,
/// `48.54`, `3000`, `1.235 \cdot 10^{5}`; `-0` is `0`.
pub(super) fn significant(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return if x.is_nan() {
            "\\mathrm{NaN}".into()
        } else if x > 0.0 {
            "\\infty".into()
        } else {
            "-\\infty".into()
        };
    }
    let sci = format!("{x:.3e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    let exp: i32 = exp.parse().expect("`{:e}` has an integer exponent");
    if (-3..4).contains(&exp) {
        trim_zeros(&format!("{x:.*}", (3 - exp).max(0) as usize))
    } else {
        format!("{} \\cdot 10^{{{exp}}}", trim_zeros(mantissa))
    }
}

/// A parameter's default value in full (shortest round-trip digits), as
/// math-mode LaTeX: `9.81`, `3000`, `1.5 \cdot 10^{-6}`.
pub(super) fn decimal(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return significant(x);
    }
    if (1e-3..1e6).contains(&x.abs()) {
        return format!("{x}");
    }
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
    format!("{mantissa} \\cdot 10^{{{exp}}}")
}

pub(super) fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// Text-mode LaTeX of plain text: the special characters escaped, common Unicode
/// (Greek letters, math signs, combining dots) spelled in LaTeX, anything else
/// outside Latin-1 as `?`. A word longer than [`LONG_WORD`] characters may break
/// after `*`, `=`, `/`, `,` and `+`.
pub(super) fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for (i, word) in s.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        word_text(word, word.chars().count() > LONG_WORD, &mut out);
    }
    out
}

pub(super) const LONG_WORD: usize = 12;

pub(super) fn word_text(word: &str, breakable: bool, out: &mut String) {
    let mut chars = word.chars().peekable();
    while let Some(c) = chars.next() {
        let accent = match chars.peek() {
            Some('\u{307}') => Some("\\."),
            Some('\u{308}') => Some("\\\""),
            _ => None,
        };
        if let Some(a) = accent {
            chars.next();
            out.push_str(a);
            out.push('{');
            word_text(&c.to_string(), false, out);
            out.push('}');
            continue;
        }
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '#' | '$' | '%' | '&' | '_' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '<' => out.push_str("\\textless{}"),
            '>' => out.push_str("\\textgreater{}"),
            '|' => out.push_str("\\textbar{}"),
            '\u{307}' | '\u{308}' => {}
            '*' | '=' | '/' | ',' | '+' if breakable && chars.peek().is_some() => {
                out.push(c);
                out.push_str("\\allowbreak{}");
            }
            c if c.is_ascii() => out.push(c),
            c => out.push_str(&unicode(c)),
        }
    }
}

/// A non-ASCII character in text mode.
pub(super) fn unicode(c: char) -> String {
    let math = |m: &str| format!("\\ensuremath{{{m}}}");
    match c {
        '−' => math("-"),
        '≠' => math("\\neq"),
        '≤' => math("\\leq"),
        '≥' => math("\\geq"),
        '≈' => math("\\approx"),
        '±' => math("\\pm"),
        '×' => math("\\times"),
        '·' | '⋅' => math("\\cdot"),
        '→' => math("\\to"),
        '∂' => math("\\partial"),
        '∞' => math("\\infty"),
        '√' => math("\\surd"),
        '²' => math("^{2}"),
        '³' => math("^{3}"),
        'ᵀ' => math("^{\\mathrm{T}}"),
        '₀'..='₉' => math(&format!("_{{{}}}", c as u32 - '₀' as u32)),
        '°' => "\\textdegree{}".into(),
        '–' => "--".into(),
        '—' => "---".into(),
        '‘' => "`".into(),
        '’' => "'".into(),
        '“' => "``".into(),
        '”' => "''".into(),
        '…' => "\\dots{}".into(),
        '\u{a0}' => "~".into(),
        c if ('\u{c0}'..='\u{ff}').contains(&c) && c != '×' && c != '÷' => c.to_string(),
        c => super::expr::greek_letter(c).map_or_else(|| "?".into(), math),
    }
}

/// The model name reduced to label-safe characters.
pub(super) fn label_safe(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' }).collect()
}

/// No trailing whitespace, no runs of blank lines, one final newline.
pub(super) fn tidy(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut blank = true;
    for line in s.lines().map(str::trim_end) {
        if line.is_empty() && blank {
            continue;
        }
        blank = line.is_empty();
        out.push_str(line);
        out.push('\n');
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}
