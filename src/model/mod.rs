//! The model file (`eomgen/1`, MODEL_FORMAT.md): reading, validation and resolution.
//!
//! [`load`] reads a file, [`from_str`] a text. Every problem of a model is collected
//! and reported together, each with the JSON path of its field. The validated
//! [`Model`] has every definition substituted, every frame resolved (parents before
//! children) and every inertia shape turned into a tensor (formulary Table 6).

mod build;
pub mod inertia;
pub mod json;
pub mod parameters;
pub mod placement;
pub mod problem;
pub mod read;
pub mod symbols;

use std::path::{Path, PathBuf};

pub use placement::{Placement, Point, Site};
pub use problem::Problem;

use crate::expr::Expr;

/// A vector of three expressions in inertial (or stated) components.
pub type Vec3 = [Expr; 3];

/// A validated model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Identifier naming generated modules and functions.
    pub name: String,
    /// Free text, carried into outputs.
    pub description: String,
    /// The time symbol.
    pub time: String,
    /// Generalized coordinates q₁…q_f.
    pub coordinates: Vec<String>,
    /// Parameters with their values, in file order: the defaults, or the values set
    /// by [`Model::with_overrides`].
    pub parameters: Vec<(String, f64)>,
    /// Each parameter's default as written (a number or an expression of `pi` and
    /// earlier parameters), in the order of `parameters`.
    pub parameter_defaults: Vec<parameters::Value>,
    /// External inputs u.
    pub inputs: Vec<String>,
    /// Body-fixed frames, parents before children.
    pub frames: Vec<Frame>,
    /// Named points (`points`), in file order.
    pub points: Vec<Point>,
    /// Particles and rigid bodies.
    pub bodies: Vec<Body>,
    /// Every point and body, each after the position it is placed `from`: the order in
    /// which positions resolve (see [`placement`]).
    pub placement_order: Vec<Site>,
    /// Gravitational acceleration, inertial components.
    pub gravity: Option<Vec3>,
    /// Further potential energy terms.
    pub potential: Vec<Expr>,
    /// Rayleigh dissipation terms.
    pub dissipation: Vec<Expr>,
    /// Applied forces.
    pub forces: Vec<Force>,
    /// Applied moments.
    pub moments: Vec<Moment>,
    /// Terms added directly to Q, one per coordinate.
    pub generalized_forces: Option<Vec<Expr>>,
    /// The linearization reference.
    pub linearize: Option<Linearize>,
    /// Measured outputs y, in file order.
    pub outputs: Vec<(String, Expr)>,
    /// LaTeX spellings of names (optional field `latex`).
    pub latex: Vec<(String, String)>,
    /// Holonomic and nonholonomic constraints (optional field `constraints`).
    pub constraints: Option<Constraints>,
    /// Frames of interest (optional field `frames_of_interest`), in file order.
    pub frames_of_interest: Vec<FrameOfInterest>,
    /// Limits of coordinates (optional field `limits`), in file order.
    pub limits: Vec<Limit>,
}

/// A frame of interest (MODEL_FORMAT "Addition (round 3)"): a frame and a point whose
/// pose, Jacobians and bias accelerations the outputs give, and optionally an external
/// wrench acting there.
#[derive(Clone, Debug)]
pub struct FrameOfInterest {
    /// Its name (an identifier).
    pub name: String,
    /// Index into [`Model::frames`].
    pub frame: usize,
    /// The point (or a body's centre of mass) whose velocity the Jacobian's first three
    /// rows give.
    pub point: Site,
    /// An external wrench at the point: the force, then the moment, inertial
    /// components (its generalized force is Jᵀ w).
    pub wrench: Option<[Expr; 6]>,
}

/// The limits of one coordinate (optional field `limits`); each bound may be absent.
#[derive(Clone, Debug)]
pub struct Limit {
    /// Index into [`Model::coordinates`].
    pub coordinate: usize,
    /// The lowest position.
    pub lower: Option<Expr>,
    /// The highest position.
    pub upper: Option<Expr>,
    /// The largest speed |q̇|.
    pub velocity: Option<Expr>,
    /// The largest generalized force |τ| (kept, not enforced).
    pub effort: Option<Expr>,
}

/// The optional field `constraints` (MODEL_FORMAT "Constraints", notes 2.2.8).
#[derive(Clone, Debug)]
pub struct Constraints {
    /// Φ(q, t) = 0.
    pub holonomic: Vec<Expr>,
    /// Ψ(q, q̇, t) = 0, linear in the velocities.
    pub nonholonomic: Vec<Expr>,
    /// The dependent names: coordinates (one per holonomic constraint) and velocities
    /// (one per nonholonomic constraint), in file order.
    pub dependent: Vec<String>,
    /// `"dependent": "auto"`: `dependent` is empty and the derivation picks the names
    /// ([`crate::constraints::Reduced::dependent`]) by a pivoted LU of the constraint
    /// Jacobian.
    pub auto: bool,
    /// Points that coincide (Addition round 3), each some holonomic rows.
    pub coincide: Vec<Coincide>,
    /// Wheels rolling on planes: one holonomic and two nonholonomic rows each.
    pub rolling: Vec<Rolling>,
    /// Velocity components that vanish: one nonholonomic row each.
    pub velocity: Vec<VelocityConstraint>,
}

impl Constraints {
    /// The number of holonomic rows: the strings, then `coincide`, then `rolling`.
    pub fn holonomic_rows(&self) -> usize {
        self.holonomic.len() + self.coincide.iter().map(|c| c.components.len()).sum::<usize>() + self.rolling.len()
    }

    /// The number of nonholonomic rows: the strings, then `rolling`, then `velocity`.
    pub fn nonholonomic_rows(&self) -> usize {
        self.nonholonomic.len() + 2 * self.rolling.len() + self.velocity.len()
    }
}

/// What a point coincides with.
#[derive(Clone, Debug)]
pub enum Target {
    /// Another point or a body's centre of mass.
    Site(Site),
    /// A position, three inertial expressions in q and t.
    Position(Vec3),
}

/// `constraints.coincide[i]`: (r_a − r_b) in frame `frame` vanishes in `components`.
#[derive(Clone, Debug)]
pub struct Coincide {
    /// The point a.
    pub a: Site,
    /// Point b or a position.
    pub b: Target,
    /// The frame K of the components (`None`: inertial).
    pub frame: Option<usize>,
    /// The components (0, 1, 2 for x, y, z), in the order written.
    pub components: Vec<usize>,
}

/// `constraints.rolling[i]`: a disc (or torus) rolling without slipping on a plane.
#[derive(Clone, Debug)]
pub struct Rolling {
    /// The wheel, a body with a frame.
    pub body: usize,
    /// Its symmetry axis in the body's frame.
    pub axis: Axis,
    /// The rim's radius.
    pub radius: Expr,
    /// The tube radius of a torus (0 for a thin disc).
    pub tube: Expr,
    /// The plane's unit normal n (inertial components).
    pub normal: Vec3,
    /// The plane n·r = height.
    pub height: Expr,
    /// The name of the contact point, if given.
    pub contact: Option<String>,
}

/// `constraints.velocity[i]`: v_P · (A_IK d) = 0.
#[derive(Clone, Debug)]
pub struct VelocityConstraint {
    /// The point P.
    pub point: Site,
    /// The direction d in frame `frame`'s components.
    pub direction: Vec3,
    /// The frame (`None`: inertial).
    pub frame: Option<usize>,
}

impl Model {
    /// The number of degrees of freedom f.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// The velocity symbol of a coordinate.
    pub fn velocity(q: &str) -> String {
        format!("{q}_dot")
    }

    /// The acceleration symbol of a coordinate.
    pub fn acceleration(q: &str) -> String {
        format!("{q}_ddot")
    }
}

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// From 0, 1, 2.
    pub fn from_index(i: usize) -> Axis {
        [Axis::X, Axis::Y, Axis::Z][i]
    }
}

/// How a frame's orientation relative to its parent is given.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // a handful per model
pub enum Orientation {
    /// Successive elementary rotations (axis, angle) about the axes of the frame produced
    /// by the previous rotation.
    Rotations {
        /// The sequence.
        steps: Vec<(Axis, Expr)>,
        /// Use the small-angle matrix I + φ̃ (notes 2.49).
        small_angles: bool,
    },
    /// A_PK (or A_IK without a parent) given directly, rows of columns.
    Matrix([[Expr; 3]; 3]),
}

/// The frames whose rotations lie between frames `a` and `b`: each one's chain of
/// parents up to (not including) their nearest common ancestor (the inertial frame if
/// none), from `a` (resp. `b`) upwards. A_CA is the product of the first chain's
/// relative rotations taken from its end.
pub fn frames_between(frames: &[Frame], a: usize, b: usize) -> (Vec<usize>, Vec<usize>) {
    let up = |mut k: usize| {
        let mut chain = vec![k];
        while let Some(p) = frames[k].parent {
            chain.push(p);
            k = p;
        }
        chain
    };
    let (ua, ub) = (up(a), up(b));
    let common = ua.iter().find(|k| ub.contains(k)).copied();
    let below = |chain: Vec<usize>| chain.into_iter().take_while(|k| Some(*k) != common).collect();
    (below(ua), below(ub))
}

/// A body-fixed frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Its name.
    pub name: String,
    /// Index of the parent frame in [`Model::frames`]; `None` is the inertial frame.
    pub parent: Option<usize>,
    /// Its orientation relative to the parent.
    pub orientation: Orientation,
}

/// A particle or rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass.
    pub mass: Expr,
    /// Position of the centre of mass S (inertial components from
    /// [`Model::flatten`]).
    pub position: Placement,
    /// Index of its frame in [`Model::frames`].
    pub frame: Option<usize>,
    /// Inertia tensor about S in body components (rigid bodies only).
    pub inertia: Option<[[Expr; 3]; 3]>,
    /// Optional field `inertia_frame` (Addition round 3): the frame (index into
    /// [`Model::frames`]) in whose components `inertia` is written, a constant rotation
    /// away from `frame`. [`crate::derive()`] turns such an inertia into body components
    /// first, so that every stage reads `inertia` in the body's frame.
    pub inertia_frame: Option<usize>,
    /// Optional field `reference_point`: the body described from a point A, so that T
    /// takes the form with the coupling term (notes 3.127).
    pub reference_point: Option<ReferencePoint>,
}

/// A body's reference point A (optional body field `reference_point`).
#[derive(Clone, Debug)]
pub struct ReferencePoint {
    /// Inertial position of A.
    pub position: Vec3,
    /// r_AS in body components (`offset`), so that r_S = r_A + A_IK K r_AS.
    pub offset: Vec3,
}

/// Where a force acts.
#[derive(Clone, Debug)]
pub enum Application {
    /// At the centre of mass of a body (index into [`Model::bodies`]).
    Body(usize),
    /// At a point: three inertial components, a placement or a named point
    /// ([`Placement::at`]); inertial components from [`Model::flatten`].
    Point(Placement),
}

/// An applied force, inertial components.
#[derive(Clone, Debug)]
pub struct Force {
    /// The force vector.
    pub force: Vec3,
    /// Its point of application.
    pub at: Application,
}

/// An applied moment on a rigid body.
#[derive(Clone, Debug)]
pub struct Moment {
    /// The moment vector.
    pub moment: Vec3,
    /// The body it acts on.
    pub body: usize,
    /// Whether the components are body-frame (`"body"`) rather than inertial.
    pub body_components: bool,
}

/// The linearization reference: one expression per coordinate and per input.
#[derive(Clone, Debug)]
pub struct Linearize {
    /// q_r(t), in coordinate order.
    pub point: Vec<Expr>,
    /// u_r(t), in input order (0 where not given).
    pub inputs: Vec<Expr>,
}

/// Why a model could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid JSON.
    #[error("`{}` is not valid JSON: {} at line {} column {}", path.display(), error.message, error.line, error.column)]
    Syntax {
        /// The file (or `<input>`).
        path: PathBuf,
        /// Position and message.
        error: json::SyntaxError,
    },
    /// The JSON is not a valid model; every problem found.
    #[error("`{}` is not a valid eomgen/1 model ({}):{}", path.display(), count(problems.len(), "problem"), bullets(problems))]
    Invalid {
        /// The file (or `<input>`).
        path: PathBuf,
        /// All problems, in file order.
        problems: Vec<Problem>,
    },
}

/// "1 problem", "2 problems".
fn count(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// Each problem on its own line, `- ` first, continuation lines indented.
pub(crate) fn bullets(problems: &[Problem]) -> String {
    problems.iter().map(|p| format!("\n- {}", p.to_string().replace('\n', "\n "))).collect()
}

/// Reads and validates a model file.
pub fn load(path: &Path) -> Result<Model, LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read { path: path.to_path_buf(), source })?;
    from_str_at(&text, path)
}

/// Validates a model given as text.
pub fn from_str(text: &str) -> Result<Model, LoadError> {
    from_str_at(text, Path::new("<input>"))
}

/// Reads a model file and replaces its `linearize.point` by `point` (a JSON object of
/// expressions) before validation, so problems in it are reported like the file's own.
pub fn load_with_point(path: &Path, point: &str) -> Result<Model, LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read { path: path.to_path_buf(), source })?;
    let mut j = parse_json(&text, path)?;
    let p = parse_json(point, Path::new("--point"))?;
    if let json::Json::Object(members) = &mut j {
        match members.iter_mut().find(|(k, _)| k == "linearize") {
            Some((_, json::Json::Object(lin))) => match lin.iter_mut().find(|(k, _)| k == "point") {
                Some((_, v)) => *v = p,
                None => lin.push(("point".into(), p)),
            },
            _ => {
                members.retain(|(k, _)| k != "linearize");
                members.push(("linearize".into(), json::Json::Object(vec![("point".into(), p)])));
            }
        }
    }
    build::build(&j).map_err(|problems| LoadError::Invalid { path: path.to_path_buf(), problems })
}

/// The JSON tree of a text; a number beyond the range of `f64` is reported as a
/// problem at its JSON path, like every other bad value.
fn parse_json(text: &str, path: &Path) -> Result<json::Json, LoadError> {
    json::parse(text).map_err(|error| match json::out_of_range(text, &error) {
        Some((at, literal)) => LoadError::Invalid {
            path: path.to_path_buf(),
            problems: vec![Problem::new(
                &at,
                format!("the number `{literal}` is out of the range of a 64-bit float (magnitude above 1.8e308)"),
            )
            .hint(
                "numbers in a model must lie within ±1.7976931348623157e308; choose units that keep values in range",
            )],
        },
        None => LoadError::Syntax { path: path.to_path_buf(), error },
    })
}

fn from_str_at(text: &str, path: &Path) -> Result<Model, LoadError> {
    let j = parse_json(text, path)?;
    build::build(&j).map_err(|problems| LoadError::Invalid { path: path.to_path_buf(), problems })
}
