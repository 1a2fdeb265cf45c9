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

/// A Gough–Stewart platform (issue 24, item 1): a fixed base, six legs and a top plate,
/// 24 coordinates and 18 holonomic rows.
///
/// - The top plate (`plate`, frame `P`: rotations x(α), y(β), z(γ)) has its centre of
///   mass at (x, y, z): the six independent coordinates `x y z alpha beta gamma`.
/// - Leg i (1…6) is hinged at the base point `base{i}` = (bx_i, by_i, 0) by a universal
///   joint: its frame `L{i}` is a constant rotation z(ψᵢ), y(θᵢ) that points its z axis
///   along the leg at the home pose, then the joint angles x(aᵢ), y(bᵢ). Along that axis
///   the prismatic actuator extends to the length sᵢ: the cylinder `cyl{i}` (mass mc, a
///   rod of length lc from the base point) and the piston `piston{i}` (mass mp, a rod of
///   length lp ending at the tip `tip{i}`, sᵢ from the base point). The actuator force
///   uᵢ (an input) does the work uᵢ δsᵢ: the generalized force of sᵢ.
/// - `constraints.coincide`: each tip is at its plate point `plate{i}` ((px_i, py_i, 0)
///   in P from the plate's centre), three rows each; the dependent coordinates are the
///   legs' aᵢ, bᵢ, sᵢ (18).
///
/// The base points sit on a circle of radius rb in pairs at 120° k ∓ δb, the plate
/// points on a circle of radius rp at 120° k ∓ (60° − δp), so neighbouring legs cross
/// (the usual 6-6 arrangement). The reference is the home pose: the plate level at the
/// height h0 above the base centre, every aᵢ = bᵢ = 0 and sᵢ = L0ᵢ, where Φ = 0 holds
/// exactly (ψᵢ, θᵢ and L0ᵢ are parameters whose defaults follow the geometry), with the
/// actuator forces of the static equilibrium there as reference inputs.
pub fn stewart() -> String {
    let mut coords: Vec<String> = ["x", "y", "z", "alpha", "beta", "gamma"].iter().map(|c| c.to_string()).collect();
    let mut params = Map::new();
    for (name, value) in [
        ("g", json!(9.81)),
        ("mP", json!(10.0)),
        ("JPx", json!(0.25)),
        ("JPy", json!(0.25)),
        ("JPz", json!(0.45)),
        ("mc", json!(1.0)),
        ("lc", json!(0.4)),
        ("mp", json!(0.5)),
        ("lp", json!(0.4)),
        ("rb", json!(0.5)),
        ("rp", json!(0.3)),
        ("h0", json!(0.6)),
        ("db", json!("pi/18")),
        ("dp", json!("pi/18")),
    ] {
        params.insert(name.into(), value);
    }
    let mut frames = Map::new();
    frames.insert("P".into(), json!({"rotation": [["x", "alpha"], ["y", "beta"], ["z", "gamma"]]}));
    let mut points = Map::new();
    let mut bodies = vec![json!({
        "name": "plate", "mass": "mP", "position": ["x", "y", "z"], "frame": "P", "inertia": ["JPx", "JPy", "JPz"],
    })];
    let mut coincide = Vec::new();
    let mut dependent = Vec::new();
    let mut point = Map::new();
    for c in &coords {
        point.insert(c.clone(), json!(if c == "z" { "h0" } else { "0" }));
    }
    for i in 1..=6 {
        let k = (i - 1) / 2;
        let sign = if i % 2 == 1 { "-" } else { "+" };
        let base = format!("2*pi*{k}/3 {sign} db");
        let top = format!("2*pi*{k}/3 {sign} (pi/3 - dp)");
        params.insert(format!("bx{i}"), json!(format!("rb*cos({base})")));
        params.insert(format!("by{i}"), json!(format!("rb*sin({base})")));
        params.insert(format!("px{i}"), json!(format!("rp*cos({top})")));
        params.insert(format!("py{i}"), json!(format!("rp*sin({top})")));
        let (dx, dy) = (format!("(px{i} - bx{i})"), format!("(py{i} - by{i})"));
        params.insert(format!("psi{i}"), json!(format!("atan2({dy}, {dx})")));
        params.insert(format!("theta{i}"), json!(format!("atan2(sqrt({dx}^2 + {dy}^2), h0)")));
        params.insert(format!("L0{i}"), json!(format!("sqrt({dx}^2 + {dy}^2 + h0^2)")));
        let (a, b, s) = (format!("a{i}"), format!("b{i}"), format!("s{i}"));
        frames.insert(
            format!("L{i}"),
            json!({"rotation": [["z", format!("psi{i}")], ["y", format!("theta{i}")], ["x", a], ["y", b]]}),
        );
        points.insert(format!("base{i}"), json!([format!("bx{i}"), format!("by{i}"), "0"]));
        points.insert(
            format!("tip{i}"),
            json!({"from": format!("base{i}"), "in": format!("L{i}"), "offset": ["0", "0", s]}),
        );
        points.insert(
            format!("plate{i}"),
            json!({"from": "plate", "in": "P", "offset": [format!("px{i}"), format!("py{i}"), "0"]}),
        );
        bodies.push(json!({
            "name": format!("cyl{i}"), "mass": "mc", "frame": format!("L{i}"),
            "position": {"from": format!("base{i}"), "in": format!("L{i}"), "offset": ["0", "0", "lc/2"]},
            "inertia": {"rod": {"length": "lc", "axis": "z"}},
        }));
        bodies.push(json!({
            "name": format!("piston{i}"), "mass": "mp", "frame": format!("L{i}"),
            "position": {"from": format!("tip{i}"), "in": format!("L{i}"), "offset": ["0", "0", "-lp/2"]},
            "inertia": {"rod": {"length": "lp", "axis": "z"}},
        }));
        coincide.push(json!({"a": format!("tip{i}"), "b": format!("plate{i}")}));
        dependent.extend([a.clone(), b.clone(), s.clone()]);
        point.insert(a.clone(), json!("0"));
        point.insert(b.clone(), json!("0"));
        point.insert(s.clone(), json!(format!("L0{i}")));
        coords.extend([a, b, s]);
    }
    let inputs: Vec<String> = (1..=6).map(|i| format!("u{i}")).collect();
    // The actuator forces that hold the home pose (by the platform's symmetry each leg
    // carries a sixth of the plate's weight): the leg at the angle θ from the vertical
    // (cos θ = h0/L0, sin θ = ρ/L0) pushes the plate with F = −(F_e e + F_⊥ n), the
    // moment of its own weight about the base joint needs F_⊥ = g sin θ (mc lc/2 +
    // mp (L0 − lp/2))/L0, the plate's weight F_e cos θ + F_⊥ sin θ = −mP g/6, and the
    // piston along the leg u = mp g cos θ − F_e.
    let reference_inputs: Map<String, Value> = (1..=6)
        .map(|i| {
            let u =
                format!("mp*g*h0/L0{i} + (mP*g/6 + g*(L0{i}^2 - h0^2)/L0{i}^3*(mc*lc/2 + mp*(L0{i} - lp/2)))*L0{i}/h0");
            (format!("u{i}"), json!(u))
        })
        .collect();
    let forces: Vec<String> =
        coords.iter().map(|c| c.strip_prefix('s').map_or("0".to_string(), |i| format!("u{i}"))).collect();
    let model = json!({
        "name": "stewart",
        "description": "Gough-Stewart platform: a fixed base, six legs with a universal joint at the base and a prismatic actuator (input force u_i), each tip at its point of the top plate (coincide: 18 holonomic rows, the legs' coordinates dependent), gravity; linearized about the home pose (issue 24, item 1).",
        "coordinates": coords, "parameters": params, "inputs": inputs, "frames": frames, "points": points,
        "bodies": bodies, "gravity": ["0", "0", "-g"], "generalized_forces": forces,
        "constraints": {"coincide": coincide, "dependent": dependent},
        "linearize": {"point": point, "inputs": reference_inputs},
    });
    serde_json::to_string_pretty(&model).expect("a JSON value serialises")
}
