//! The JSON output (MODEL_FORMAT "Output: JSON"): every expression a string in the
//! model syntax, matrices as arrays of rows, sections present once their stage exists.

use serde_json::{json, Map, Value};

use crate::emit::ir::{self, BodyDoc, Doc};
use crate::expr::Expr;
use crate::Derivation;

mod sections;
pub mod syntax;
pub use sections::{frequency_response, rows, sweep};

/// An expression as a JSON string in the model syntax.
pub fn expr(e: &Expr) -> Value {
    Value::String(syntax::print(e))
}

/// A vector of expressions.
pub fn vector(v: &[Expr]) -> Value {
    Value::Array(v.iter().map(expr).collect())
}

/// A matrix of expressions, rows.
pub fn matrix(m: &[Vec<Expr>]) -> Value {
    Value::Array(m.iter().map(|r| vector(r)).collect())
}

/// A number; non-finite values (which JSON cannot hold) as `null`.
pub fn number(x: f64) -> Value {
    // −0.0 prints as 0.
    let x = if x == 0.0 { 0.0 } else { x };
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The whole output document. Its expressions are those of the emitters' plain-data
/// form ([`ir::doc`], as for Rust and LaTeX); the numeric stages come from `d`.
pub fn document(d: &Derivation) -> Value {
    document_of(d, &ir::doc(d))
}

fn document_of(d: &Derivation, doc: &Doc) -> Value {
    let m = &d.model;
    let mut root = Map::new();
    root.insert("format".into(), json!("eomgen/1"));
    root.insert("name".into(), json!(doc.name));
    root.insert("description".into(), json!(doc.description));
    root.insert("time".into(), json!(doc.time));
    root.insert("coordinates".into(), json!(doc.coordinates));
    root.insert("velocities".into(), json!(doc.velocities));
    root.insert("accelerations".into(), json!(doc.accelerations));
    let params: Map<String, Value> = doc.parameters.iter().map(|(n, v)| (n.clone(), number(*v))).collect();
    root.insert("parameters".into(), Value::Object(params));
    root.insert("inputs".into(), json!(doc.inputs));
    if !doc.intermediates.is_empty() {
        // MODEL_FORMAT "Named intermediates in the output": in order, each using model
        // symbols and earlier names only.
        let defs: Map<String, Value> = doc.intermediates.iter().map(|(n, e)| (n.clone(), expr(e))).collect();
        root.insert("intermediates".into(), Value::Object(defs));
    }
    root.insert("kinematics".into(), kinematics(doc));
    root.insert(
        "energy".into(),
        json!({
            "kinetic": expr(&doc.kinetic),
            "potential": expr(&doc.potential),
            "dissipation": expr(&doc.dissipation),
        }),
    );
    root.insert(
        "eom".into(),
        json!({
            "mass_matrix": matrix(&doc.mass_matrix),
            "h": vector(&doc.h),
            "generalized_forces": vector(&doc.generalized_forces),
        }),
    );
    if !doc.frames_of_interest.is_empty() {
        root.insert("frames_of_interest".into(), frames_of_interest(doc));
    }
    if !doc.limits.is_empty() {
        let limits: Map<String, Value> = doc
            .limits
            .iter()
            .map(|l| (l.coordinate.clone(), l.bounds.iter().map(|(k, e, _)| (k.clone(), expr(e))).collect()))
            .collect();
        root.insert("limits".into(), Value::Object(limits));
    }
    if let (Some(c), Some(r)) = (&doc.constraints, &d.constraints) {
        root.insert("constraints".into(), sections::constraints(c, r, doc));
    }
    if let Some(l) = &doc.linear {
        root.insert("linearized".into(), sections::linearized(l, doc));
    }
    if let Some(n) = &d.numeric {
        root.insert("numeric".into(), sections::numeric(n));
    }
    if let Some(e) = &d.equilibrium {
        root.insert("equilibrium".into(), sections::equilibrium(m, e));
    }
    if !d.warnings.is_empty() {
        root.insert("warnings".into(), json!(d.warnings));
    }
    Value::Object(root)
}

fn kinematics(doc: &Doc) -> Value {
    let bodies: Map<String, Value> = doc.bodies.iter().map(|b| (b.name.clone(), Value::Object(body(b)))).collect();
    json!({"qdot_quadratic": vector(&doc.qdot_quadratic), "bodies": Value::Object(bodies)})
}

/// MODEL_FORMAT "Addition (round 3)", frames of interest: position, A_IK, the 6×f
/// Jacobians (inertial and frame components) and the bias accelerations at q̈ = 0.
fn frames_of_interest(doc: &Doc) -> Value {
    let frames: Map<String, Value> = doc
        .frames_of_interest
        .iter()
        .map(|f| {
            let o = json!({
                "position": vector(&f.position),
                "rotation": matrix(&f.rotation),
                "jacobian": matrix(&f.jacobian),
                "jacobian_body": matrix(&f.jacobian_body),
                "bias": vector(&f.bias),
                "bias_body": vector(&f.bias_body),
            });
            (f.name.clone(), o)
        })
        .collect();
    Value::Object(frames)
}

fn body(b: &BodyDoc) -> Map<String, Value> {
    let mut o = Map::new();
    o.insert("position".into(), vector(&b.position));
    o.insert("jacobian".into(), matrix(&b.jacobian));
    o.insert("jacobian_t".into(), vector(&b.jacobian_t));
    o.insert("k_matrix".into(), matrix(&b.k_matrix));
    o.insert("velocity".into(), vector(&b.velocity));
    o.insert("acceleration".into(), vector(&b.acceleration));
    let rotation = [
        ("rotation", b.rotation.as_deref().map(matrix)),
        ("angular_velocity", b.angular_velocity.as_deref().map(vector)),
        ("angular_velocity_body", b.angular_velocity_body.as_deref().map(vector)),
        ("rotation_jacobian", b.rotation_jacobian.as_deref().map(matrix)),
        ("rotation_jacobian_body", b.rotation_jacobian_body.as_deref().map(matrix)),
        ("angular_acceleration", b.angular_acceleration.as_deref().map(vector)),
    ];
    for (key, value) in rotation {
        if let Some(v) = value {
            o.insert(key.into(), v);
        }
    }
    o
}

/// The document as pretty-printed text with a final newline.
pub fn to_string(d: &Derivation) -> String {
    let mut s = serde_json::to_string_pretty(&document(d)).expect("a JSON value always serialises");
    s.push('\n');
    s
}
