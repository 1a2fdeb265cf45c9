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
//! - [`arm`]: a serial arm of n revolute joints with full inertia tensors;
//!   [`arm_prismatic`] the same arm with one joint a slide along its axis.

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
/// Rod i has frame Kᵢ = rotations x(aᵢ), y(bᵢ) relative to Kᵢ₋₁; its joint is the point
/// `joint{i-1}` at the end of rod i − 1 (the origin for rod 1) and its centre of mass
/// half a length further along −z of Kᵢ. Every position is a placement
/// (`{"from", "in", "offset"}`), so the file stays short and the rotations are not
/// written out.
pub fn spatial_chain(n: usize) -> String {
    let mut coords = Vec::new();
    let mut params = Map::new();
    let mut frames = Map::new();
    let mut points = Map::new();
    let mut bodies = Vec::new();
    params.insert("g".into(), json!(9.81));
    let placed = |i: usize, offset: String| {
        let mut p = Map::new();
        if i > 1 {
            p.insert("from".into(), json!(format!("joint{}", i - 1)));
        }
        p.insert("in".into(), json!(format!("K{i}")));
        p.insert("offset".into(), json!(["0", "0", offset]));
        Value::Object(p)
    };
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
        if i < n {
            points.insert(format!("joint{i}"), placed(i, format!("-l{i}")));
        }
        bodies.push(json!({
            "name": format!("rod{i}"), "mass": format!("m{i}"), "position": placed(i, format!("-l{i}/2")),
            "frame": format!("K{i}"), "inertia": {"rod": {"length": format!("l{i}"), "axis": "z"}},
        }));
    }
    let point: Map<String, Value> = coords.iter().map(|c| (c.clone(), json!("0"))).collect();
    let model = json!({
        "name": format!("spatial_chain_{n}"),
        "description": format!("Spatial chain of {n} rigid rods, two Cardan-angle joints (x, y) per link, gravity."),
        "coordinates": coords, "parameters": params, "frames": frames, "points": points, "bodies": bodies,
        "gravity": ["0", "0", "-g"], "linearize": {"point": point},
    });
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}

/// [`spatial_chain`] with n even whose tip is pinned to the ground: a closed spatial
/// loop of 2n coordinates and three holonomic rows (`coincide` of the tip with a
/// fixed point), dependent `a{n}`, `b{n/2}` and `b{n}`.
///
/// The reference is a V in the x-z plane, every rod in one plane: the first n/2 rods
/// at the angle β from the vertical (b1 = β), the others at −β (b{n/2+1} = −2β), so
/// the tip is at (0, 0, −(l1 + … + ln) cos β), where the pin is.
pub fn closed_spatial_chain(n: usize) -> String {
    assert!(n >= 4 && n.is_multiple_of(2), "an even number of rods, at least 4");
    let mut model: Value = serde_json::from_str(&spatial_chain(n)).expect("the chain's JSON");
    let kink = n / 2 + 1;
    model["name"] = json!(format!("closed_spatial_chain_{n}"));
    model["description"] = json!(format!(
        "Spatial chain of {n} rigid rods, two Cardan-angle joints (x, y) per link, gravity, its tip pinned at a fixed point: a closed loop (issue 23, item 5)."
    ));
    model["parameters"]["beta"] = json!(0.3);
    model["points"][format!("joint{n}")] =
        json!({"from": format!("joint{}", n - 1), "in": format!("K{n}"), "offset": ["0", "0", format!("-l{n}")]});
    let length: Vec<String> = (1..=n).map(|i| format!("l{i}")).collect();
    model["constraints"] = json!({
        "coincide": [{"a": format!("joint{n}"), "b": ["0", "0", format!("-({})*cos(beta)", length.join(" + "))]}],
        "dependent": [format!("a{n}"), format!("b{}", n / 2), format!("b{n}")],
    });
    model["linearize"]["point"]["b1"] = json!("beta");
    model["linearize"]["point"][format!("b{kink}")] = json!("-2*beta");
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}

/// A serial arm of n revolute joints about the axes z, y, z, y, … (n = 7: the
/// z y z y z y z arm of issue 14), every position a placement: joint i + 1 sits at
/// `[0, 0, d_i]` in Kᵢ from joint i, link i's centre of mass at `[cx_i, cy_i, cz_i]` in
/// Kᵢ from joint i, with a full inertia tensor (products of inertia too); gravity.
pub fn arm(n: usize) -> String {
    arm_with(n, None)
}

/// The arm of [`arm`] with joint k (1-based) prismatic: Kₖ is Kₖ₋₁ (no rotation), and
/// the point `slide{k}`, placed from joint k with the offset qₖ along the axis that
/// joint k would turn about (z for odd k, y for even k) in Kₖ, carries link k and
/// joint k + 1 (their placements are from `slide{k}`).
pub fn arm_prismatic(n: usize, k: usize) -> String {
    assert!((1..=n).contains(&k), "the prismatic joint is one of the arm's joints");
    arm_with(n, Some(k))
}

fn arm_with(n: usize, prismatic: Option<usize>) -> String {
    let mut coords = Vec::new();
    let mut params = Map::new();
    let mut frames = Map::new();
    let mut points = Map::new();
    let mut bodies = Vec::new();
    params.insert("g".into(), json!(9.81));
    for i in 1..=n {
        let k = i as f64;
        coords.push(format!("q{i}"));
        let values = [
            ("m", 4.0 - 0.4 * k),
            ("d", 0.4 - 0.03 * k),
            ("cx", 0.01 * k),
            ("cy", -0.005 * k),
            ("cz", 0.15 - 0.01 * k),
            ("Ixx", 0.05 - 0.004 * k),
            ("Iyy", 0.045 - 0.003 * k),
            ("Izz", 0.02 - 0.001 * k),
            ("Ixy", 0.001 * k),
            ("Ixz", -0.0005 * k),
            ("Iyz", 0.0007 * k),
        ];
        for (p, v) in values {
            params.insert(format!("{p}{i}"), json!((v * 1e6_f64).round() / 1e6));
        }
        let axis = if i % 2 == 1 { "z" } else { "y" };
        let slides = prismatic == Some(i);
        let mut frame = Map::new();
        frame.insert("rotation".into(), if slides { json!([]) } else { json!([[axis, format!("q{i}")]]) });
        if i > 1 {
            frame.insert("parent".into(), json!(format!("K{}", i - 1)));
        }
        frames.insert(format!("K{i}"), Value::Object(frame));
        if slides {
            let mut p = Map::new();
            if i > 1 {
                p.insert("from".into(), json!(format!("joint{i}")));
            }
            p.insert("in".into(), json!(format!("K{i}")));
            let q = format!("q{i}");
            let offset = if axis == "z" { ["0", "0", q.as_str()] } else { ["0", q.as_str(), "0"] };
            p.insert("offset".into(), json!(offset));
            points.insert(format!("slide{i}"), Value::Object(p));
        }
        let from = |p: &mut Map<String, Value>| {
            if slides {
                p.insert("from".into(), json!(format!("slide{i}")));
            } else if i > 1 {
                p.insert("from".into(), json!(format!("joint{i}")));
            }
        };
        if i < n {
            let mut p = Map::new();
            from(&mut p);
            p.insert("in".into(), json!(format!("K{i}")));
            p.insert("offset".into(), json!(["0", "0", format!("d{i}")]));
            points.insert(format!("joint{}", i + 1), Value::Object(p));
        }
        let mut c = Map::new();
        from(&mut c);
        c.insert("in".into(), json!(format!("K{i}")));
        c.insert("offset".into(), json!([format!("cx{i}"), format!("cy{i}"), format!("cz{i}")]));
        let j = |a: &str| format!("I{a}{i}");
        bodies.push(json!({
            "name": format!("link{i}"), "mass": format!("m{i}"), "position": Value::Object(c),
            "frame": format!("K{i}"),
            "inertia": [[j("xx"), j("xy"), j("xz")], [j("xy"), j("yy"), j("yz")], [j("xz"), j("yz"), j("zz")]],
        }));
    }
    let (name, description) = match prismatic {
        None => (
            format!("arm_{n}"),
            format!("Serial arm of {n} revolute joints about z, y, z, y, ..., full inertia tensors, gravity."),
        ),
        Some(k) => (
            format!("arm_{n}_prismatic_{k}"),
            format!(
                "Serial arm of {n} joints about (and, joint {k}, along) z, y, z, y, ..., full inertia tensors, gravity."
            ),
        ),
    };
    let model = json!({
        "name": name,
        "description": description,
        "coordinates": coords, "parameters": params, "frames": frames, "points": points, "bodies": bodies,
        "gravity": ["0", "0", "-g"],
    });
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}
