//! eomgen: symbolic equations of motion from a JSON mechanism model.
//!
//! The pipeline follows the lecture notes *Machine Dynamics and System Dynamics*
//! (chapters 2–3): [`model`] reads and validates the model file (`eomgen/1`).
#![warn(missing_docs)]

pub mod cas;
pub mod emit;
pub mod energy;
pub mod eval;
pub mod expr;
pub mod kinematics;
pub mod lagrange;
pub mod model;
pub mod parser;
pub mod simplify;
