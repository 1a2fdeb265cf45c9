//! Unit tests of the Rust emitter.

use super::*;

fn s(name: &str) -> Expr {
    Expr::sym(name)
}
fn add(xs: Vec<Expr>) -> Expr {
    Expr::Add(xs)
}
fn mul(xs: Vec<Expr>) -> Expr {
    Expr::Mul(xs)
}
fn pow(b: Expr, k: i128) -> Expr {
    Expr::Pow(Box::new(b), Box::new(Expr::int(k)))
}
fn sin(x: Expr) -> Expr {
    Expr::Fun(crate::expr::Func::Sin, vec![x])
}
fn ab() -> Expr {
    add(vec![s("a"), s("b")])
}

/// The temporaries and roots of `cse(roots)`, printed.
fn show(roots: &[Expr]) -> String {
    let r = cse(roots, &|k| format!("x{k}"));
    let id = |n: &str| n.to_string();
    let defs = r.defs.iter().enumerate().map(|(k, d)| format!("x{k} = {}; ", rust(d, &id)));
    let roots: Vec<String> = r.roots.iter().map(|e| rust(e, &id)).collect();
    format!("{}{}", defs.collect::<String>(), roots.join(", "))
}

macro_rules! check_cse {
    ($roots:expr, $want:expr) => {
        assert_eq!(show(&$roots), $want)
    };
}

#[test]
fn cse_cases() {
    check_cse!([ab()], "a + b");
    check_cse!([ab(), ab()], "x0 = a + b; x0, x0");
    check_cse!([mul(vec![ab(), s("c")]), sin(ab())], "x0 = a + b; x0 * c, x0.sin()");
    check_cse!([mul(vec![s("a"), s("a")]), s("a")], "a * a, a");
    check_cse!([mul(vec![Expr::int(-1), s("a")]), mul(vec![Expr::int(-1), s("a")])], "-a, -a");
    check_cse!([pow(ab(), 2), pow(ab(), 2)], "x0 = (a + b).powi(2); x0, x0");
    check_cse!([sin(ab()), sin(ab()), ab()], "x0 = a + b; x1 = x0.sin(); x1, x1, x0");
    check_cse!(
        [sin(s("b")), mul(vec![sin(s("a")), sin(s("b"))]), sin(s("a"))],
        "x0 = b.sin(); x1 = a.sin(); x0, x1 * x0, x1"
    );
}

#[test]
fn identifier_collisions() {
    assert_eq!(identifiers(&["t", "M", "m", "q", "p", "x"]), ["t", "m_2", "m", "q_2", "p_2", "x"]);
    assert_eq!(identifiers(&["tau", "t", "L0", "l0"]), ["tau", "t_2", "l0_2", "l0"]);
    assert_eq!(identifiers(&["time", "type", "phi_dot"]), ["time", "type_", "phi_dot"]);
}

#[test]
fn temporary_prefix() {
    assert_eq!(temp_prefix(&["x".into(), "phi1".into()]), "x");
    assert_eq!(temp_prefix(&["x1".into()]), "w");
    assert_eq!(temp_prefix(&["x1".into(), "w0".into(), "s2".into(), "tmp3".into()]), "tmp_");
}

#[test]
fn layout() {
    let items: Vec<String> = (0..3).map(|i| format!("\"q{i}\"")).collect();
    assert_eq!(array("const A: [&str; 3] = ", &items, ";", 0), "const A: [&str; 3] = [\"q0\", \"q1\", \"q2\"];");
    assert_eq!(struct_literal("Self", &[("m".into(), "1.0".into())], 8), "Self { m: 1.0 }");
    assert_eq!(signature("fn f", &["x: f64".into()], "f64"), "fn f(x: f64) -> f64 {");
    assert_eq!(float(std::f64::consts::PI), "std::f64::consts::PI");
    assert_eq!(float(9.81), "9.81");
    assert!(approximates_constant("3.1416") && !approximates_constant("9.81"));
}

#[test]
fn long_sums_are_split_in_order() {
    let terms: Vec<Expr> = (0..40).map(|i| mul(vec![s(&format!("a{i}")), s("b")])).collect();
    let mut lower = Lowering::new("x", 0);
    let e = lower.lower(add(terms), 80);
    assert!(lower.width(&e) <= 80);
    assert!(lower.defs.iter().all(|(_, d)| lower.width(d) <= lower.let_budget));
    assert!(matches!(&e, Expr::Add(xs) if matches!(&xs[0], Expr::Sym(n) if n.starts_with(TEMP_MARK))));
}

#[test]
fn wrapped_doc_lines_never_start_a_markdown_block() {
    // Issue 13, defect 3: a warning with formulas, wrapped so that a line began with
    // `+ ` or `- `, failed clippy's `doc_lazy_continuation` in the generated code.
    let formula = "h = m*g*l*sin(phi) - c*phi_dot + k*(x - x0) * 2 # note > quote 1. one 2) two === x";
    for pad in 0..60 {
        let text = format!("Warning: {} {formula} {formula}", "w".repeat(pad));
        for line in doc_lines(&text) {
            let first = line.split_whitespace().next().unwrap_or("");
            let block = first.starts_with(['+', '-', '*', '#', '>', '='])
                || first.trim_end_matches(['.', ')']).len() < first.len()
                    && first.chars().next().is_some_and(|c| c.is_ascii_digit());
            assert!(!block, "pad {pad}: a doc line starts a Markdown block: `{line}`");
        }
    }
}

/// A `let` of two long names that no temporary can shorten is broken after `=` as
/// rustfmt breaks it (the UR5's intermediates, issue 17); short lines stay.
#[test]
fn a_let_too_wide_for_one_line_is_broken_after_the_equals_sign() {
    let a = "j_wrist_1_joint_shoulder_lift_joint_x_1";
    let b = "j_wrist_1_joint_shoulder_lift_joint_x_2";
    let long = format!("{INDENT}let j_wrist_1_joint_shoulder_lift_joint_x = {a} + {b};");
    assert!(long.len() > MAX_WIDTH);
    assert_eq!(
        lines::wrapped(long),
        format!("{INDENT}let j_wrist_1_joint_shoulder_lift_joint_x =\n{INDENT}{INDENT}{a} + {b};")
    );
    let short = format!("{INDENT}let x = {a};");
    assert_eq!(lines::wrapped(short.clone()), short);
}
