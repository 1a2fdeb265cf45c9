//! The derivation on named intermediates (issue 14), for spatial mechanisms whose
//! fully expanded expressions grow exponentially with the length of a chain of frames.
//!
//! [`Tape`] is an ordered list of named quantities, each defined in the model's
//! symbols and earlier names only: the entries of each frame's rotation matrix (the
//! parent's matrix times one elementary rotation), angular velocities and their
//! Jacobian columns, positions, Jacobian columns and bias accelerations of points,
//! and the recursions of M and h (composite inertias, forces and moments carried from
//! the tips to the base). [`mechanics`] builds them; [`linear`] linearizes through the list.
//!
//! Which form a derivation takes is [`Form`]; the rule of [`Form::Auto`] is
//! [`wants_intermediates`].

pub mod constrained;
pub mod linear;
pub mod mechanics;
pub mod tape;

pub use tape::Tape;

use crate::model::{Model, Orientation};

/// The form of the derived expressions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Form {
    /// Intermediates where [`wants_intermediates`] says so, else expanded.
    #[default]
    Auto,
    /// Every expression fully expanded in the model's symbols (compact for the small
    /// mechanisms of the notes).
    Expanded,
    /// On named intermediates.
    Intermediates,
}

/// The number of elementary rotations above which products of rotation matrices are
/// kept as intermediates: one set of three Cardan or Euler angles is expanded.
pub const MAX_EXPANDED_ROTATIONS: usize = 3;

/// The rule of [`Form::Auto`]: intermediates when some frame is reached from the
/// inertial frame through more than [`MAX_EXPANDED_ROTATIONS`] elementary rotations
/// (a small-angle or `matrix` frame counts as three). Every mechanism of the notes has
/// at most one set of three angles per chain and stays expanded.
pub fn wants_intermediates(m: &Model) -> bool {
    rotation_depth(m) > MAX_EXPANDED_ROTATIONS
}

/// The largest number of elementary rotations from the inertial frame to a frame.
pub fn rotation_depth(m: &Model) -> usize {
    let mut depth: Vec<usize> = Vec::with_capacity(m.frames.len());
    for f in &m.frames {
        let own = match &f.orientation {
            Orientation::Rotations { steps, small_angles: false } => steps.len(),
            _ => 3,
        };
        depth.push(own + f.parent.map_or(0, |p| depth[p]));
    }
    depth.into_iter().max().unwrap_or(0)
}

/// Whether a derivation with these options uses intermediates for this model. Every
/// model can: frames of elementary rotations take the recursions of [`mechanics`];
/// small-angle (notes 2.49) and `matrix` frames, for which Ȧ_IK = A_IK K ω̃ need not
/// hold, take the definitions of the expanded route through the list (see
/// [`mechanics`]).
pub fn uses_intermediates(form: Form, m: &Model) -> bool {
    match form {
        Form::Auto => wants_intermediates(m),
        Form::Expanded => false,
        Form::Intermediates => true,
    }
}
