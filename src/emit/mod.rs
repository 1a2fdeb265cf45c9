//! Emitters: JSON, Rust and LaTeX, each with an expression printer over [`crate::expr::Expr`].

pub mod ir;
pub mod json;
pub mod json_expr;
pub mod latex;
pub mod latex_expr;
pub mod rust;
pub mod rust_expr;
pub mod rust_trig;
