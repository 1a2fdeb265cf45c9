//! The JSON output (MODEL_FORMAT "Output: JSON"): every expression a string in the
//! model syntax, matrices as arrays of rows, sections present once their stage exists.

use serde_json::{json, Map, Value};
use symbolica::atom::Atom;

use crate::kinematics::{Matrix, PointKinematics, Rotation};
use crate::Derivation;

mod sections;
pub mod syntax;
pub use sections::{frequency_response, rows};

thread_local! {
    /// See `emit::ir`: expressions on intermediates are printed as they are.
    static PLAIN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// An expression as a JSON string.
pub fn expr(a: &Atom) -> Value {
    if PLAIN.with(|p| p.get()) {
        return Value::String(crate::cas::to_expr(a).to_string());
    }
    Value::String(crate::simplify::present(a).to_string())
}

/// A vector of expressions.
pub fn vector(v: &[Atom]) -> Value {
    Value::Array(v.iter().map(expr).collect())
}

/// A matrix of expressions, rows.
pub fn matrix(m: &Matrix) -> Value {
    Value::Array(m.iter().map(|r| vector(r)).collect())
}

fn m3(m: &[[Atom; 3]; 3]) -> Value {
    Value::Array(m.iter().map(|r| vector(r)).collect())
}

/// A number; non-finite values (which JSON cannot hold) as `null`.
pub fn number(x: f64) -> Value {
    // −0.0 prints as 0.
    let x = if x == 0.0 { 0.0 } else { x };
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The whole output document.
pub fn document(d: &Derivation) -> Value {
    PLAIN.with(|p| p.set(!d.intermediates.is_empty()));
    let out = document_of(d);
    PLAIN.with(|p| p.set(false));
    out
}

fn document_of(d: &Derivation) -> Value {
    let m = &d.model;
    let k = &d.kinematics;
    let mut root = Map::new();
    root.insert("format".into(), json!("eomgen/1"));
    root.insert("name".into(), json!(m.name));
    root.insert("description".into(), json!(m.description));
    root.insert("time".into(), json!(m.time));
    root.insert("coordinates".into(), json!(k.symbols.q));
    root.insert("velocities".into(), json!(k.symbols.qd));
    root.insert("accelerations".into(), json!(k.symbols.qdd));
    let params: Map<String, Value> = m.parameters.iter().map(|(n, v)| (n.clone(), number(*v))).collect();
    root.insert("parameters".into(), Value::Object(params));
    root.insert("inputs".into(), json!(m.inputs));
    if !d.intermediates.is_empty() {
        // MODEL_FORMAT "Named intermediates in the output": in order, each using model
        // symbols and earlier names only.
        let defs: Map<String, Value> = d
            .intermediates
            .iter()
            .map(|(n, a)| (n.clone(), Value::String(crate::cas::to_expr(a).to_string())))
            .collect();
        root.insert("intermediates".into(), Value::Object(defs));
    }
    root.insert("kinematics".into(), kinematics(d));
    root.insert(
        "energy".into(),
        json!({
            "kinetic": expr(&d.energies.kinetic),
            "potential": expr(&d.energies.potential),
            "dissipation": expr(&d.energies.dissipation),
        }),
    );
    root.insert(
        "eom".into(),
        json!({
            "mass_matrix": matrix(&d.eom.mass_matrix),
            "h": vector(&d.eom.h),
            "generalized_forces": vector(&d.eom.q),
        }),
    );
    if let Some(c) = &d.constraints {
        root.insert("constraints".into(), sections::constraints(c, &d.kinematics.symbols));
    }
    if let Some(l) = &d.linearized {
        root.insert("linearized".into(), sections::linearized(l));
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

fn kinematics(d: &Derivation) -> Value {
    let k = &d.kinematics;
    let mut bodies = Map::new();
    for b in &k.bodies {
        let mut o = point(&b.point);
        if let Some(r) = &b.rotation {
            rotation(&mut o, r);
        }
        bodies.insert(b.name.clone(), Value::Object(o));
    }
    json!({"qdot_quadratic": vector(&k.qdot_quadratic), "bodies": Value::Object(bodies)})
}

fn point(p: &PointKinematics) -> Map<String, Value> {
    let mut o = Map::new();
    o.insert("position".into(), vector(&p.position));
    o.insert("jacobian".into(), matrix(&p.jacobian));
    o.insert("jacobian_t".into(), vector(&p.jacobian_t));
    o.insert("k_matrix".into(), matrix(&p.k_matrix));
    o.insert("velocity".into(), vector(&p.velocity));
    o.insert("acceleration".into(), vector(&p.acceleration));
    o
}

fn rotation(o: &mut Map<String, Value>, r: &Rotation) {
    o.insert("rotation".into(), m3(&r.a_ik));
    o.insert("angular_velocity".into(), vector(&r.omega));
    o.insert("angular_velocity_body".into(), vector(&r.omega_body));
    o.insert("rotation_jacobian".into(), matrix(&r.jacobian));
    o.insert("rotation_jacobian_body".into(), matrix(&r.jacobian_body));
    o.insert("angular_acceleration".into(), vector(&r.angular_acceleration));
}

/// The document as pretty-printed text with a final newline.
pub fn to_string(d: &Derivation) -> String {
    let mut s = serde_json::to_string_pretty(&document(d)).expect("a JSON value always serialises");
    s.push('\n');
    s
}
