//! Scalable model generators (for benchmarks and property tests): they write eomgen/1
//! models as JSON text.
//!
//! - [`planar_pendulum`]: the planar n-link pendulum with point masses mᵢ on massless
//!   links lᵢ, absolute angles φᵢ from the downward vertical, gravity, a torsional
//!   spring kᵢ and a rotational damper cᵢ at each joint (the pivot and between
//!   neighbouring links, acting on the relative angle φᵢ − φᵢ₋₁), an input torque u at
//!   the first joint; linearized about hanging.
//! - [`spatial_chain`]: a chain of n rigid rods, each hinged to the previous one by two
//!   Cardan-angle joints (x then y), gravity; linearized about hanging.

use serde_json::{json, Map, Value};

/// The planar n-link pendulum as an eomgen/1 model.
pub fn planar_pendulum(n: usize) -> String {
    let q: Vec<String> = (1..=n).map(|i| format!("phi{i}")).collect();
    let mut params = Map::new();
    for i in 1..=n {
        params.insert(format!("m{i}"), json!(1.0));
        params.insert(format!("l{i}"), json!(0.5));
        params.insert(format!("k{i}"), json!(2.0));
        params.insert(format!("c{i}"), json!(0.1));
    }
    params.insert("g".into(), json!(9.81));
    let mut bodies = Vec::new();
    let (mut x, mut z) = (String::new(), String::new());
    for i in 1..=n {
        x.push_str(&format!("{}l{i}*sin(phi{i})", if i > 1 { " + " } else { "" }));
        z.push_str(&format!(" - l{i}*cos(phi{i})"));
        bodies.push(json!({"name": format!("mass{i}"), "mass": format!("m{i}"), "position": [x, "0", z.trim_start()]}));
    }
    let relative = |i: usize, suffix: &str| {
        if i == 1 {
            format!("phi1{suffix}")
        } else {
            format!("(phi{i}{suffix} - phi{}{suffix})", i - 1)
        }
    };
    let potential: Vec<String> = (1..=n).map(|i| format!("1/2*k{i}*{}^2", relative(i, ""))).collect();
    let dissipation: Vec<String> = (1..=n).map(|i| format!("1/2*c{i}*{}^2", relative(i, "_dot"))).collect();
    let mut gf = vec!["u".to_string()];
    gf.extend((2..=n).map(|_| "0".to_string()));
    let point: Map<String, Value> = q.iter().map(|c| (c.clone(), json!("0"))).collect();
    let model = json!({
        "name": format!("pendulum_{n}"),
        "description": format!("Planar {n}-link pendulum: point masses on massless links, absolute angles from the downward vertical, torsional springs and rotational dampers at the joints, input torque u at the pivot."),
        "coordinates": q,
        "parameters": params,
        "inputs": ["u"],
        "bodies": bodies,
        "gravity": ["0", "0", "-g"],
        "potential": potential,
        "dissipation": dissipation,
        "generalized_forces": gf,
        "linearize": {"point": point},
    });
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}

/// A spatial chain of n rigid rods with two Cardan-angle joints per link.
///
/// Rod i has frame Kᵢ = rotations x(aᵢ), y(bᵢ) relative to Kᵢ₋₁; its joint is at the end
/// of rod i − 1 and its centre of mass half a length further along −z of Kᵢ. The
/// positions use definitions for the frame axes so that the file stays short.
pub fn spatial_chain(n: usize) -> String {
    let mut coords = Vec::new();
    let mut params = Map::new();
    let mut defs = Map::new();
    let mut frames = Map::new();
    let mut bodies = Vec::new();
    params.insert("g".into(), json!(9.81));
    let mut joint = ["0".to_string(), "0".to_string(), "0".to_string()];
    for i in 1..=n {
        coords.push(format!("a{i}"));
        coords.push(format!("b{i}"));
        params.insert(format!("m{i}"), json!(1.0));
        params.insert(format!("l{i}"), json!(0.4));
        let mut frame = Map::new();
        frame.insert("rotation".into(), json!([["x", format!("a{i}")], ["y", format!("b{i}")]]));
        if i > 1 {
            frame.insert("parent".into(), json!(format!("K{}", i - 1)));
        }
        frames.insert(format!("K{i}"), Value::Object(frame));
        // A_I,i = A_I,i-1 · A_x(a)ᵀ A_y(b)ᵀ, as definitions A{i}_{row}{column}.
        let local_a = [
            [format!("cos(b{i})"), "0".to_string(), format!("sin(b{i})")],
            [format!("sin(a{i})*sin(b{i})"), format!("cos(a{i})"), format!("-sin(a{i})*cos(b{i})")],
            [format!("-cos(a{i})*sin(b{i})"), format!("sin(a{i})"), format!("cos(a{i})*cos(b{i})")],
        ];
        for r in 0..3 {
            for c in 0..3 {
                let e = if i == 1 {
                    local_a[r][c].clone()
                } else {
                    (0..3).map(|k| format!("A{}_{r}{k}*({})", i - 1, local_a[k][c])).collect::<Vec<_>>().join(" + ")
                };
                defs.insert(format!("A{i}_{r}{c}"), json!(e));
            }
        }
        let centre: Vec<String> = (0..3).map(|r| format!("{} - l{i}/2*A{i}_{r}2", joint[r])).collect();
        bodies.push(json!({
            "name": format!("rod{i}"), "mass": format!("m{i}"), "position": centre, "frame": format!("K{i}"),
            "inertia": {"rod": {"length": format!("l{i}"), "axis": "z"}},
        }));
        joint = std::array::from_fn(|r| format!("{} - l{i}*A{i}_{r}2", joint[r]));
    }
    let point: Map<String, Value> = coords.iter().map(|c| (c.clone(), json!("0"))).collect();
    let model = json!({
        "name": format!("spatial_chain_{n}"),
        "description": format!("Spatial chain of {n} rigid rods, two Cardan-angle joints (x, y) per link, gravity."),
        "coordinates": coords, "parameters": params, "definitions": defs, "frames": frames, "bodies": bodies,
        "gravity": ["0", "0", "-g"], "linearize": {"point": point},
    });
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}
