//! The sections of the stages after the equations of motion: each stage module
//! computes its data, and these functions alone write it as JSON.

use nalgebra::DMatrix;
use serde_json::{json, Map, Value};

use super::{expr, matrix, number, vector};
use crate::constraints::Reduced;
use crate::emit::ir::{ConstraintsDoc, Doc, LinearDoc};
use crate::equilibrium::Equilibrium;
use crate::frf::Frf;
use crate::model::Model;
use crate::state_space::Numeric;

/// The `linearized` section.
pub fn linearized(l: &LinearDoc, doc: &Doc) -> Value {
    let reference: serde_json::Map<String, Value> =
        doc.coordinates.iter().zip(&l.reference).map(|(q, r)| (q.clone(), expr(r))).collect();
    let mut o = serde_json::Map::new();
    o.insert("reference".into(), Value::Object(reference));
    o.insert("time_variant".into(), json!(l.time_variant));
    o.insert("residual".into(), vector(&l.residual));
    for (key, m) in [("M", &l.m), ("C", &l.c), ("G", &l.g), ("K", &l.k), ("N", &l.n), ("F", &l.f)] {
        o.insert(key.into(), matrix(m));
    }
    o.insert("A".into(), l.a.as_deref().map_or(Value::Null, matrix));
    o.insert("B".into(), l.b.as_deref().map_or(Value::Null, matrix));
    o.insert("C_meas".into(), matrix(&l.c_meas));
    o.insert("D_meas".into(), matrix(&l.d_meas));
    if !l.reference_inputs.is_empty() {
        let inputs: serde_json::Map<String, Value> =
            doc.inputs.iter().zip(&l.reference_inputs).map(|(u, r)| (u.clone(), expr(r))).collect();
        o.insert("reference_inputs".into(), Value::Object(inputs));
    }
    if !l.warnings.is_empty() {
        o.insert("warnings".into(), json!(l.warnings));
    }
    if let Some(cl) = &l.constrained {
        o.insert(
            "constraints".into(),
            json!({
                "positions": cl.positions,
                "velocities": cl.velocities,
                "tangent": matrix(&cl.tangent),
                "velocity_map": matrix(&cl.velocity_map),
                "position_rates": matrix(&cl.position_rates),
            }),
        );
    }
    Value::Object(o)
}

/// The `numeric` section.
pub fn numeric(n: &Numeric) -> Value {
    let mut o = Map::new();
    for (name, m) in &n.matrices {
        o.insert((*name).into(), rows(m));
    }
    let (a, b) = match &n.state_space {
        Some((a, b)) => (rows(a), rows(b)),
        None => (Value::Null, Value::Null),
    };
    o.insert("A".into(), a);
    o.insert("B".into(), b);
    o.insert("poles".into(), Value::Array(n.poles.iter().map(|p| json!([number(p.re), number(p.im)])).collect()));
    o.insert("stable".into(), json!(n.stable));
    o.insert("natural_frequencies_hz".into(), n.pairs.iter().map(|p| number(p.frequency_hz)).collect());
    o.insert("damping_ratios".into(), n.pairs.iter().map(|p| number(p.damping_ratio)).collect());
    if let Some(md) = &n.modes {
        o.insert(
            "modes".into(),
            json!({"frequencies_hz": md.frequencies_hz.iter().map(|x| number(*x)).collect::<Vec<_>>(), "shapes": rows(&md.shapes)}),
        );
    }
    if let Some((dt, ad, bd)) = &n.discrete {
        o.insert("dt".into(), number(*dt));
        o.insert("A_dis".into(), rows(ad));
        o.insert("B_dis".into(), rows(bd));
    }
    if !n.warnings.is_empty() {
        o.insert("warnings".into(), json!(n.warnings));
    }
    Value::Object(o)
}

/// A numeric matrix as rows of numbers.
pub fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array((0..m.nrows()).map(|i| Value::Array((0..m.ncols()).map(|j| number(m[(i, j)])).collect())).collect())
}

/// The `equilibrium` section.
pub fn equilibrium(m: &Model, e: &Equilibrium) -> Value {
    let named = |xs: &[f64]| -> Map<String, Value> {
        m.coordinates.iter().cloned().zip(xs.iter().map(|x| number(*x))).collect()
    };
    let mut v = json!({
        "guess": named(&e.guess),
        "point": named(&e.point),
        "residual": number(e.residual),
        "steps": e.steps,
        "poles": e.poles.iter().map(|p| json!([number(p.re), number(p.im)])).collect::<Vec<_>>(),
        "stable": e.stable,
    });
    if e.free > 0 {
        v["free_directions"] = json!(e.free);
    }
    v
}

/// The `frequency_response` section.
pub fn frequency_response(r: &Frf) -> Value {
    let curves = |c: &Vec<Vec<Vec<f64>>>| -> Value {
        Value::Array(
            c.iter()
                .map(|row| {
                    Value::Array(row.iter().map(|v| Value::Array(v.iter().map(|x| number(*x)).collect())).collect())
                })
                .collect(),
        )
    };
    let peaks: Vec<Value> = r
        .peaks
        .iter()
        .map(|p| {
            json!({
                "output": r.outputs[p.output],
                "input": r.inputs[p.input],
                "frequency_hz": number(p.frequency_hz),
                "magnitude": number(p.magnitude),
            })
        })
        .collect();
    json!({
        "frequencies_hz": r.frequencies_hz.iter().map(|x| number(*x)).collect::<Vec<_>>(),
        "inputs": r.inputs,
        "outputs": r.outputs,
        "magnitude": curves(&r.magnitude),
        "phase_deg": curves(&r.phase_deg),
        "peaks": peaks,
    })
}

/// The output section `constraints` (MODEL_FORMAT "Constraints"): the expressions
/// from the plain-data form, the names from the reduction.
pub fn constraints(c: &ConstraintsDoc, r: &Reduced, doc: &Doc) -> Value {
    let accelerations: Vec<String> = c.independent.iter().map(|&i| doc.accelerations[i].clone()).collect();
    let nh = c.holonomic.len();
    let mut out = json!({
        "holonomic": vector(&c.holonomic),
        "nonholonomic": vector(&c.nonholonomic),
        "dependent": r.dependent,
        "independent_velocities": r.independent_velocities,
        "jacobian": matrix(&c.jacobian),
        "velocity_transform": matrix(&c.t),
        "velocity_transform_t": vector(&c.tau),
        "acceleration_bias": vector(&c.bias),
        "reduced": {
            "mass_matrix": matrix(&c.mass_matrix),
            "h": vector(&c.h),
            "generalized_forces": vector(&c.generalized_forces),
        },
        "constraint_forces": {
            "accelerations": accelerations,
            "lambda": vector(&c.forces[..nh]),
            "mu": vector(&c.forces[nh..]),
        },
    });
    if let Some(at) = &r.choice {
        // `"dependent": "auto"`: where the pivoted LU chose the names (after them).
        let mut map = serde_json::Map::new();
        for (k, v) in std::mem::take(out.as_object_mut().expect("an object")) {
            let after = k == "dependent";
            map.insert(k, v);
            if after {
                map.insert("dependent_chosen_at".into(), json!(at));
            }
        }
        out = Value::Object(map);
    }
    out
}

/// The document of `eomgen sweep` (MODEL_FORMAT "Sweep output").
pub fn sweep(s: &crate::sweep::Sweep, model: &str) -> Value {
    let pole = |p: &crate::state_space::numeric::Pole| json!([number(p.re), number(p.im)]);
    let side = |above: bool| if above { "above" } else { "below" };
    let boundaries: Vec<Value> = s
        .boundaries
        .iter()
        .map(|b| {
            let mut v = json!({"value": number(b.value), "kind": b.kind.name(), "pole": pole(&b.pole)});
            let key = if b.kind == crate::sweep::Kind::CriticalDamping { "real" } else { "unstable" };
            v[key] = json!(side(b.above));
            v
        })
        .collect();
    let params: serde_json::Map<String, Value> = s.parameters.iter().map(|(n, x)| (n.clone(), number(*x))).collect();
    let mut doc = json!({
        "format": "eomgen/1",
        "model": model,
        "parameter": s.parameter,
        "values": s.values.iter().map(|x| number(*x)).collect::<Vec<_>>(),
        "parameters": params,
        "poles": s.poles.iter().map(|ps| ps.iter().map(pole).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "branches": s.branches.iter().map(|b| b.iter().map(pole).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "boundaries": boundaries,
        "stable": s.stable,
        "natural_frequencies_hz": s.pairs.iter().map(|ps| ps.iter().map(|p| number(p.frequency_hz)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "damping_ratios": s.pairs.iter().map(|ps| ps.iter().map(|p| number(p.damping_ratio)).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    if !s.warnings.is_empty() {
        doc["warnings"] = json!(s.warnings);
    }
    doc
}
