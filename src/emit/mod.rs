//! Emitters: JSON, Rust and LaTeX, each with an expression printer over [`crate::expr::Expr`].

pub mod ir;
pub mod json;
pub mod latex;
pub mod notation;
pub mod rust;
