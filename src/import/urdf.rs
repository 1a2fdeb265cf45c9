//! URDF → eomgen/1 (`eomgen import urdf ROBOT.urdf -o robot.json`).
//!
//! The file is read by the `urdf-rs` crate; this module checks the tree and writes the
//! model. What each URDF element becomes:
//!
//! - each `revolute`, `continuous` or `prismatic` joint: one coordinate named after the
//!   joint (sanitised to an identifier; the original name is kept in the description),
//!   and an input torque or force `tau_<q>` added to Q;
//! - a joint origin `xyz`: the child link's origin point, placed from the parent link's
//!   origin in the parent link's frame (`{"from", "in", "offset"}`);
//! - a joint origin `rpy`: the fixed elementary rotations z(yaw), y(pitch), x(roll), as
//!   successive rotations of the child link's frame. URDF's R = Rz(yaw) Ry(pitch)
//!   Rx(roll) about fixed axes is the same matrix as yaw about z, then pitch about the
//!   new y, then roll about the newest x (notes 2.2.1: successive rotations about the
//!   rotated axes compose in the opposite order);
//! - a joint axis along ±x, ±y or ±z: one elementary rotation (angle ±q); a general unit
//!   axis n: fixed alignment rotations around it, z(φ) y(θ) z(q) y(−θ) z(−φ) with
//!   n = (sin θ cos φ, sin θ sin φ, cos θ);
//! - a prismatic joint: the joint's point (named after the joint), and the child link's
//!   origin moved from it by q along the axis, in the child frame;
//! - a fixed joint: the child link keeps its own frame and body, rigidly on the parent's
//!   frame (no coordinate);
//! - `inertial`: the link's body with mass `m_<link>`, the centre of mass placed in the
//!   link frame and the inertia tensor in the frame of the inertial origin's rpy;
//! - gravity −g e_z with g = 9.81;
//! - joint `damping` d: Rayleigh dissipation d q̇²/2; `friction` μ: the Coulomb
//!   generalized force −μ sign(q̇) where the expression language has `sign`, otherwise
//!   reported and left out;
//! - a `mimic` joint: no coordinate of its own, its angle is multiplier·q_master +
//!   offset;
//! - a `floating` joint (or the root link with [`Options::floating_base`],
//!   `--floating-base`): six coordinates `<j>_x`, `<j>_y`, `<j>_z`, the translation of
//!   the child link's origin in the components of the joint's frame (inertial
//!   components at the root), and `<j>_yaw`, `<j>_pitch`, `<j>_roll`, the z-y-x angles of
//!   the URDF rpy convention (A = Rz(yaw) Ry(pitch) Rx(roll)), singular at pitch = ±π/2
//!   (yaw and roll then turn about the same axis). No input acts on them (a free base is
//!   unactuated; `--wrench` adds one); the root link's mass and inertia are kept;
//! - a `planar` joint: three coordinates, the translations `<j>_<a>` along the two axes
//!   perpendicular to the joint axis (which must be ±x, ±y or ±z) and the angle
//!   `<j>_theta` about it;
//! - every link: a frame named after it (`"rotation": []` when it is its parent's turned
//!   by nothing) and a point `<link>_origin` at its origin; each leaf link (no child
//!   joint) a frame of interest named after it, with its pose, Jacobians and bias
//!   accelerations in the outputs;
//! - [`Options::wrenches`] (`--wrench LINK`): the link's frame of interest gets an
//!   external wrench, six inputs `fx_<link>`, `fy_`, `fz_`, `mx_`, `my_`, `mz_` (force at
//!   the link's origin and moment, inertial components), generalized force Jᵀ w;
//! - `limit`: `lower` and `upper` of revolute and prismatic joints (when lower < upper),
//!   `velocity` and `effort` when positive, into `limits` (numbers as written, multiples
//!   of π/2 exact);
//! - names: joints and links are sanitised to identifiers; two that sanitise to the same
//!   identifier get `_2`, `_3`, ... with a note. The `latex` table spells the
//!   coordinates q_1 … q_f, their inputs τ_1 … τ_f and each parameter as its first word
//!   with the rest upright as a subscript (`m_upper_arm_link` →
//!   m_{\mathrm{upper\_arm\_link}}), so that a robot's LaTeX reads;
//! - visuals, collisions (with their meshes), transmissions and gazebo tags: ignored,
//!   with one note.
//!
//! Every number of the file becomes a named parameter (`m_upper_arm_link`,
//! `y_shoulder_lift_joint`, `ixx_forearm_link`), so that outputs stay symbolic; zeros
//! stay `0`, and fixed rotation angles that are multiples of π/2 to 1e-9 (URDF files
//! write 1.57079632679) are written exactly with `pi` when the expression language has
//! it (unless [`Options::exact_right_angles`] is off: `--angles-as-written`).

use std::collections::HashMap;
use std::fmt;

mod free;
mod writer;

use writer::Writer;

/// A converted robot: the model as JSON text and what the user should know.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The eomgen/1 model, pretty-printed JSON.
    pub json: String,
    /// Notes and warnings (ignored elements, normalised axes, mimic joints, ...).
    pub notes: Vec<String>,
}

/// Why a URDF file could not be imported.
#[derive(Debug)]
pub enum ImportError {
    /// The file could not be read.
    Read {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// Not well-formed XML.
    Xml {
        /// The file.
        file: String,
        /// The XML parser's reason, with its line and column.
        message: String,
    },
    /// Well-formed XML, but not a URDF `robot` that urdf-rs reads.
    Urdf {
        /// The file.
        file: String,
        /// urdf-rs's message.
        message: String,
    },
    /// A robot eomgen cannot import; every problem found.
    Invalid {
        /// The file.
        file: String,
        /// One line each, with a `hint:` line where useful.
        problems: Vec<String>,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Read { file, reason } => write!(f, "cannot read `{file}`: {reason}"),
            ImportError::Xml { file, message } => write!(f, "`{file}` is not well-formed XML: {message}"),
            ImportError::Urdf { file, message } => write!(f, "`{file}` is not valid URDF: {message}"),
            ImportError::Invalid { file, problems } => {
                let n = problems.len();
                write!(f, "cannot import `{file}` ({n} problem{}):", if n == 1 { "" } else { "s" })?;
                for p in problems {
                    write!(f, "\n- {}", p.replace('\n', "\n "))?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// How to convert.
#[derive(Clone, Debug)]
pub struct Options {
    /// Fixed rotation angles within 1e-9 of a multiple of π/2 (URDF files write
    /// 1.57079632679) become exact multiples of `pi`, so that the fixed rotations
    /// simplify. That moves such an angle by up to 1e-9 (by 4.9e-12 for 1.57079632679);
    /// `false` keeps every angle as written. Default `true`.
    pub exact_right_angles: bool,
    /// The root link floats (`--floating-base`): six coordinates of its own, as a
    /// `floating` joint to the world. Default `false`: the root is fixed to the world.
    pub floating_base: bool,
    /// Links with an external wrench (`--wrench LINK`): six inputs each, force and
    /// moment in inertial components at the link's origin.
    pub wrenches: Vec<String>,
}

impl Default for Options {
    fn default() -> Options {
        Options { exact_right_angles: true, floating_base: false, wrenches: Vec::new() }
    }
}

/// Reads a URDF file and converts it.
pub fn import_file(path: &std::path::Path) -> Result<Imported, ImportError> {
    import_file_with(path, &Options::default())
}

/// Reads a URDF file and converts it with `options`.
pub fn import_file_with(path: &std::path::Path, options: &Options) -> Result<Imported, ImportError> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| ImportError::Read { file: file.clone(), reason: e.to_string() })?;
    let stem = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or(file.clone());
    import_str_with(&text, &file, &stem, options)
}

/// Converts URDF text; `file` names it in messages, `source` in the description.
pub fn import_str(text: &str, file: &str, source: &str) -> Result<Imported, ImportError> {
    import_str_with(text, file, source, &Options::default())
}

/// [`import_str`] with `options`.
pub fn import_str_with(text: &str, file: &str, source: &str, options: &Options) -> Result<Imported, ImportError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| match xml_syntax_error(text) {
        Some(message) => ImportError::Xml { file: file.to_string(), message },
        None => {
            let message = e.to_string();
            // serde's `custom:` prefix of urdf-rs's messages says nothing to a user.
            let message = message.trim().trim_start_matches("custom: ").to_string();
            ImportError::Urdf { file: file.to_string(), message }
        }
    })?;
    let tree = Tree::check(&robot).map_err(|problems| ImportError::Invalid { file: file.to_string(), problems })?;
    let mut w = Writer::new(&robot, &tree, options);
    w.ignored_elements(text);
    w.walk();
    if !w.problems.is_empty() {
        return Err(ImportError::Invalid { file: file.to_string(), problems: w.problems });
    }
    let notes = std::mem::take(&mut w.notes);
    Ok(Imported { json: w.finish(source), notes })
}

/// Where the text is not well-formed XML: the reason with its line and column, from a
/// pre-parse with xml-rs (the XML parser under urdf-rs, whose own messages carry no
/// position). `None` for well-formed XML.
fn xml_syntax_error(text: &str) -> Option<String> {
    use xml::common::Position;
    for event in xml::reader::EventReader::new(text.as_bytes()) {
        if let Err(e) = event {
            let p = e.position();
            let full = e.to_string();
            let reason = full.strip_prefix(&format!("{p} ")).unwrap_or(&full);
            return Some(format!("{reason} at line {} column {}", p.row + 1, p.column + 1));
        }
    }
    None
}

/// Sanitises a URDF name to an identifier that no eomgen rule forbids.
pub fn identifier(name: &str) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "j_");
    }
    if s.ends_with("_dot")
        || s.ends_with("_ddot")
        || crate::parser::FUNCTIONS.contains(&s.as_str())
        || s == "t"
        || s == "pi"
    {
        s.push('_');
    }
    s
}

/// The kinematic tree: the root link and each link's parent joint.
struct Tree {
    root: usize,
    /// Joint indices by parent link index, in file order.
    children: Vec<Vec<usize>>,
    /// Link index by name.
    link: HashMap<String, usize>,
}

impl Tree {
    fn check(r: &urdf_rs::Robot) -> Result<Tree, Vec<String>> {
        let mut problems = Vec::new();
        let mut link = HashMap::new();
        for (i, l) in r.links.iter().enumerate() {
            if link.insert(l.name.clone(), i).is_some() {
                problems.push(format!("two links are named `{}`\n  hint: link names are unique", l.name));
            }
        }
        let mut joint_names = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; r.links.len()];
        let mut children = vec![Vec::new(); r.links.len()];
        let names: Vec<&str> = r.links.iter().map(|l| l.name.as_str()).collect();
        for (j, jt) in r.joints.iter().enumerate() {
            if joint_names.insert(jt.name.clone(), j).is_some() {
                problems.push(format!("two joints are named `{}`\n  hint: joint names are unique", jt.name));
            }
            let (p, c) = (link.get(&jt.parent.link), link.get(&jt.child.link));
            for (role, name, found) in [("parent", &jt.parent.link, p), ("child", &jt.child.link, c)] {
                if found.is_none() {
                    problems.push(format!(
                        "joint `{}`: its {role} link `{name}` is not in the file\n  hint: {}",
                        jt.name,
                        match crate::model::problem::nearest(name, names.iter().copied()) {
                            Some(n) => format!("did you mean `{n}`?"),
                            None => format!("the links are {}", quoted(&names)),
                        }
                    ));
                }
            }
            if let Some(kind) = unsupported(&jt.joint_type) {
                problems.push(format!(
                    "joint `{}` is a {kind} joint, which eomgen does not import\n  hint: {}",
                    jt.name,
                    "model it with coordinates of its own by hand, or make it `fixed`, `revolute`, `continuous`, `prismatic`, `planar` or `floating`"
                ));
            }
            if let (Some(&p), Some(&c)) = (p, c) {
                match parent_joint[c] {
                    Some(other) => problems.push(format!(
                        "link `{}` is the child of two joints, `{}` and `{}`: a kinematic loop\n  hint: eomgen imports tree-shaped robots (every link has one parent joint)",
                        jt.child.link, r.joints[other].name, jt.name
                    )),
                    None => parent_joint[c] = Some(j),
                }
                children[p].push(j);
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let roots: Vec<usize> = (0..r.links.len()).filter(|&i| parent_joint[i].is_none()).collect();
        if roots.len() > 1 {
            let names: Vec<&str> = roots.iter().map(|&i| r.links[i].name.as_str()).collect();
            problems.push(format!(
                "a second root: the links {} have no parent joint\n  hint: connect every link but one (the root, fixed to the world) to a parent by a joint",
                quoted(&names)
            ));
        }
        // Links not reached from a root hang on a cycle of parent joints.
        let mut reached = vec![false; r.links.len()];
        let mut stack = roots.clone();
        while let Some(l) = stack.pop() {
            reached[l] = true;
            stack.extend(children[l].iter().filter_map(|&j| link.get(&r.joints[j].child.link).copied()));
        }
        if let Some(start) = (0..r.links.len()).find(|&i| !reached[i]) {
            let mut cycle = vec![start];
            let mut cur = start;
            while let Some(j) = parent_joint[cur] {
                cur = link[&r.joints[j].parent.link];
                if let Some(k) = cycle.iter().position(|&c| c == cur) {
                    cycle.drain(..k);
                    cycle.push(cur);
                    break;
                }
                cycle.push(cur);
            }
            let names: Vec<&str> = cycle.iter().rev().map(|&i| r.links[i].name.as_str()).collect();
            problems.push(format!(
                "a kinematic loop: {}\n  hint: eomgen imports tree-shaped robots (every link has one parent joint, and one link is the root)",
                names.join(" -> ")
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        Ok(Tree { root: roots[0], children, link })
    }
}

fn unsupported(t: &urdf_rs::JointType) -> Option<&'static str> {
    match t {
        urdf_rs::JointType::Spherical => Some("spherical"),
        _ => None,
    }
}

fn quoted(names: &[&str]) -> String {
    crate::model::read::list(names)
}
