//! Random mechanisms as eomgen/1 JSON, for the property tests.
//!
//! A chain of 1–3 degrees of freedom built from: particles on rods swinging in the x-z
//! plane, sliders along distinct axes, rigid rods (cuboids) turning about y, and rigid
//! bodies spinning about random axis sequences. Joints may be relative (the angle of
//! a link is the previous link's angle plus its own coordinate, so that sin(q1 + q2)
//! appears), rod frames may chain onto the previous rod's frame (`parent`), spinning
//! bodies may sit on the previous rod's frame. Rheonomic terms: a base that moves with
//! time, and frames that spin with time. Loads: springs, dampers, forces at the centre
//! of mass and at points, follower forces (components that turn with q), moments in
//! body and in inertial components, inputs in forces, moments and generalized forces.
//! Rods are written in relative form half of the time: `points` and placements
//! `{"from", "in", "offset"}` (a joint placed from the previous rod, the centre from the
//! joint, forces at a named end point).
//! The linearization reference is non-zero, sometimes time-varying, with reference
//! inputs.
//!
//! The seed and the number of mechanisms come from `EOMGEN_SEED` and `EOMGEN_CASES`.
use super::Rng;

/// The seed of a run: `EOMGEN_SEED`, or `default`.
pub fn seed(default: u64) -> u64 {
    std::env::var("EOMGEN_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// The number of mechanisms of a run: `EOMGEN_CASES`, or `default`.
pub fn cases(default: u64) -> u64 {
    std::env::var("EOMGEN_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// Runs `check` on `count` mechanisms from `seed`; a failure prints the seed, the case
/// and the model, so that `EOMGEN_SEED=<seed>` reproduces it.
pub fn for_each(seed: u64, count: u64, check: &mut dyn FnMut(&eomgen::model::Model)) {
    let mut rng = Rng::new(seed);
    for id in 0..count {
        let json = mechanism(&mut rng, id);
        let m = eomgen::model::from_str(&json).unwrap_or_else(|e| panic!("seed {seed} case {id}: {e}\n{json}"));
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&m)));
        if let Err(e) = r {
            eprintln!("random mechanism failed: EOMGEN_SEED={seed}, case {id} of {count}; the model:\n{json}");
            std::panic::resume_unwind(e);
        }
    }
}

/// How many of `count` mechanisms from `seed` have each kind of feature, by a look at
/// their text: relative joints, parent frames, a moving base, frames spinning with
/// time, inputs, forces at points, moments in body and in inertial components,
/// generalized forces, time-varying references.
pub fn coverage(seed: u64, count: u64) -> Vec<(&'static str, usize)> {
    let mut rng = Rng::new(seed);
    let texts: Vec<String> = (0..count).map(|id| mechanism(&mut rng, id)).collect();
    type Has<'a> = &'a dyn Fn(&str) -> bool;
    let kinds: [(&str, Has); 13] = [
        ("relative joint", &|t| t.contains("sin((q")),
        ("rod frame chained onto a rod frame", &|t| t.contains(r#"]], "parent""#)),
        ("body spinning on a parent frame", &|t| t.contains(r#"{"parent": "K"#)),
        ("moving base", &|t| t.contains("a0*sin(w0*t)")),
        ("frame spinning with time", &|t| t.contains("*t\"]")),
        ("input", &|t| t.contains("*u1")),
        ("placement from a point", &|t| t.contains(r#"{"from": "J"#)),
        ("point placed from a body", &|t| t.contains(r#"{"from": "b"#)),
        ("force at a named point", &|t| t.contains(r#""point": "E"#)),
        ("force at a point", &|t| t.contains(r#""point": ["#)),
        ("moment in body components", &|t| t.contains(r#""components": "body""#)),
        ("moment in inertial components", &|t| t.contains(r#""components": "inertial""#)),
        ("time-varying reference", &|t| t.contains("*t)\"")),
    ];
    kinds.iter().map(|(name, has)| (*name, texts.iter().filter(|t| has(t)).count())).collect()
}

fn pick(rng: &mut Rng, p: f64) -> bool {
    rng.uniform(0.0, 1.0) < p
}

/// A value with three decimals (exact in the model, so the printed model is short).
fn val(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    (rng.uniform(lo, hi) * 1000.0).round() / 1000.0
}

/// A random mechanism as eomgen/1 JSON.
pub fn mechanism(rng: &mut Rng, id: u64) -> String {
    let f = 1 + (rng.uniform(0.0, 3.0) as usize).min(2);
    let mut coords: Vec<String> = Vec::new();
    let mut params = vec![("g".to_string(), val(rng, 0.0, 10.0))];
    let mut inputs: Vec<String> = Vec::new();
    let mut bodies = Vec::new();
    let mut frames = Vec::new();
    let mut potential = Vec::new();
    let mut dissipation = Vec::new();
    let mut forces = Vec::new();
    let mut moments = Vec::new();
    let axes = ["x", "y", "z"];
    // A base that moves with time (rheonomic).
    let mut joint = if pick(rng, 0.3) {
        params.push(("a0".into(), val(rng, 0.1, 0.5)));
        params.push(("w0".into(), val(rng, 0.5, 3.0)));
        ["a0*sin(w0*t)".to_string(), "0".to_string(), "a0/2*cos(w0*t)".to_string()]
    } else {
        ["0".to_string(), "0".to_string(), "0".to_string()]
    };
    if pick(rng, 0.5) {
        inputs.push("u1".into());
    }
    let input = |rng: &mut Rng, inputs: &[String]| -> String {
        if !inputs.is_empty() && pick(rng, 0.5) {
            format!(" + {}*u1", val(rng, 0.2, 1.0))
        } else {
            String::new()
        }
    };
    // The absolute angle (in the x-z plane) of the previous link, and the frame turned
    // by exactly that angle about y, if the previous link was a rod.
    let mut prev_angle: Option<String> = None;
    let mut prev_frame: Option<String> = None;
    // Sliders along distinct axes only: two along one axis would make M singular.
    let mut slider_axes: Vec<usize> = Vec::new();
    // Named points, and the previous link if it was a rod: (body, frame, length).
    let mut points: Vec<String> = Vec::new();
    let mut prev_rod: Option<(String, String, String)> = None;
    let mut i = 1;
    while coords.len() < f {
        let q = format!("q{i}");
        coords.push(q.clone());
        let (m, l) = (format!("m{i}"), format!("l{i}"));
        params.push((m.clone(), val(rng, 0.5, 2.0)));
        params.push((l.clone(), val(rng, 0.3, 1.5)));
        let mut kind = rng.uniform(0.0, 4.0) as usize;
        // After a rod, often a body spinning on the rod's frame.
        if prev_frame.is_some() && pick(rng, 0.4) {
            kind = 3;
        }
        let free_axis = (0..3).find(|a| !slider_axes.contains(a));
        if kind == 1 && free_axis.is_none() {
            kind = 0;
        }
        let relative = prev_angle.is_some() && pick(rng, 0.6);
        let angle = match (&prev_angle, relative) {
            (Some(p), true) => format!("({p} + {q})"),
            _ => q.clone(),
        };
        let name = format!("b{i}");
        let mut has_frame = false;
        let mut end_point: Option<String> = None;
        if kind != 2 {
            // Only a rod right before a rod has its end at the joint.
            prev_rod = None;
        }
        match kind {
            0 => {
                // A particle on a rod swinging in the x-z plane.
                joint = [
                    format!("{} + {l}*sin({angle})", joint[0]),
                    joint[1].clone(),
                    format!("{} - {l}*cos({angle})", joint[2]),
                ];
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{}", "{}", "{}"]}}"#,
                    joint[0], joint[1], joint[2]
                ));
                prev_angle = Some(angle);
                prev_frame = None;
            }
            1 => {
                // A slider along a random axis.
                let a = free_axis.expect("checked above");
                slider_axes.push(a);
                joint[a] = format!("{} + {q}", joint[a]);
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{}", "{}", "{}"]}}"#,
                    joint[0], joint[1], joint[2]
                ));
            }
            2 => {
                // A rigid rod (cuboid) turning about y with its joint; a relative joint on
                // a rod chains its frame onto the previous rod's.
                let c = format!("{} + {l}/2*sin({angle})", joint[0]);
                let z = format!("{} - {l}/2*cos({angle})", joint[2]);
                let frame = match (&prev_frame, relative) {
                    (Some(p), true) => format!(r#""K{i}": {{"rotation": [["y", "-{q}"]], "parent": "{p}"}}"#),
                    _ => format!(r#""K{i}": {{"rotation": [["y", "-{angle}"]]}}"#),
                };
                frames.push(frame);
                // In relative form (points and placements) half of the time: the joint
                // J placed from the previous rod's centre (or in inertial components),
                // the centre from J along the rod's −z, the end E from the centre.
                let position = if pick(rng, 0.5) {
                    points.push(match &prev_rod {
                        Some((pb, pf, pl)) => {
                            format!(r#""J{i}": {{"from": "{pb}", "in": "{pf}", "offset": ["0", "0", "-{pl}/2"]}}"#)
                        }
                        None => format!(r#""J{i}": {{"offset": ["{}", "{}", "{}"]}}"#, joint[0], joint[1], joint[2]),
                    });
                    points
                        .push(format!(r#""E{i}": {{"from": "{name}", "in": "K{i}", "offset": ["0", "0", "-{l}/2"]}}"#));
                    end_point = Some(format!("E{i}"));
                    format!(r#"{{"from": "J{i}", "in": "K{i}", "offset": ["0", "0", "-{l}/2"]}}"#)
                } else {
                    format!(r#"["{c}", "{}", "{z}"]"#, joint[1])
                };
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": {position}, "frame": "K{i}", "inertia": {{"cuboid": {{"x": "{l}/5", "y": "{l}/4", "z": "{l}"}}}}}}"#
                ));
                joint = [
                    format!("{} + {l}*sin({angle})", joint[0]),
                    joint[1].clone(),
                    format!("{} - {l}*cos({angle})", joint[2]),
                ];
                prev_angle = Some(angle);
                prev_frame = Some(format!("K{i}"));
                prev_rod = Some((name.clone(), format!("K{i}"), l.clone()));
                has_frame = true;
            }
            _ => {
                // A rigid body spinning about random axes (up to the coordinates left) at
                // the joint, on the previous rod's frame or on a frame that spins with
                // time. Consecutive rotations about different axes (two about one axis
                // are one).
                let mut steps = Vec::new();
                if pick(rng, 0.3) {
                    params.push((format!("W{i}"), val(rng, 0.5, 2.0)));
                    steps.push(format!(r#"["z", "W{i}*t"]"#));
                }
                let mut last = rng.uniform(0.0, 3.0) as usize;
                steps.push(format!(r#"["{}", "{q}"]"#, axes[last]));
                while coords.len() < f && pick(rng, 0.7) {
                    i += 1;
                    let q2 = format!("q{i}");
                    coords.push(q2.clone());
                    let next = (last + 1 + rng.uniform(0.0, 2.0) as usize) % 3;
                    steps.push(format!(r#"["{}", "{q2}"]"#, axes[next]));
                    last = next;
                }
                let parent = match &prev_frame {
                    Some(p) if pick(rng, 0.8) => format!(r#""parent": "{p}", "#),
                    _ => String::new(),
                };
                let (a, b, c) = (val(rng, 1.0, 2.0), val(rng, 1.0, 2.0), val(rng, 1.0, 2.0));
                let (d, e) = (val(rng, -0.2, 0.2), val(rng, -0.2, 0.2));
                frames.push(format!(r#""K{i}": {{{parent}"rotation": [{}]}}"#, steps.join(", ")));
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{}", "{}", "{}"], "frame": "K{i}", "inertia": [["{a}", "{d}", "0"], ["{d}", "{b}", "{e}"], ["0", "{e}", "{c}"]]}}"#,
                    joint[0], joint[1], joint[2]
                ));
                prev_angle = None;
                prev_frame = None;
                has_frame = true;
            }
        }
        if has_frame {
            // A moment in body or inertial components, a follower part, maybe an input.
            let comps = if pick(rng, 0.5) { "body" } else { "inertial" };
            let u = input(rng, &inputs);
            moments.push(format!(
                r#"{{"moment": ["{}*{q}_dot", "{}*sin({q}){u}", "-{}"], "body": "{name}", "components": "{comps}"}}"#,
                val(rng, -0.5, 0.5),
                val(rng, -0.5, 0.5),
                val(rng, 0.0, 0.5)
            ));
        }
        params.push((format!("k{i}"), val(rng, 0.0, 5.0)));
        params.push((format!("c{i}"), val(rng, 0.0, 0.5)));
        potential.push(format!(r#""1/2*k{i}*{q}^2""#));
        dissipation.push(format!(r#""1/2*c{i}*{q}_dot^2""#));
        if pick(rng, 0.5) {
            // At the centre of mass; the x component follows q.
            let u = input(rng, &inputs);
            forces.push(format!(
                r#"{{"force": ["{}*cos({q}){u}", "0", "{}*{q}_dot"], "body": "{name}"}}"#,
                val(rng, -1.0, 1.0),
                val(rng, -0.5, 0.5)
            ));
        }
        if pick(rng, 0.4) {
            // A follower force at the end of the link, normal to it: F (cos θ, 0, sin θ).
            let u = input(rng, &inputs);
            let fk = val(rng, -1.0, 1.0);
            let at = match &end_point {
                Some(e) => format!(r#""{e}""#),
                None => format!(r#"["{}", "{}", "{}"]"#, joint[0], joint[1], joint[2]),
            };
            forces.push(format!(
                r#"{{"force": ["{fk}*cos({q}){u}", "{}", "{fk}*sin({q})"], "point": {at}}}"#,
                val(rng, -0.3, 0.3)
            ));
        }
        i += 1;
    }
    let generalized = if pick(rng, 0.4) {
        let u = if inputs.is_empty() { String::new() } else { " + u1".to_string() };
        let g: Vec<String> = (0..coords.len())
            .map(|k| if k == 0 { format!(r#""{}*sin(t){u}""#, val(rng, -1.0, 1.0)) } else { r#""0""#.to_string() })
            .collect();
        format!(r#", "generalized_forces": [{}]"#, g.join(", "))
    } else {
        String::new()
    };
    // A non-zero reference; sometimes a time-varying one.
    let point: Vec<String> = coords
        .iter()
        .map(|q| {
            let c = val(rng, -0.5, 0.5);
            if pick(rng, 0.3) {
                format!(r#""{q}": "{c} + {}*sin({}*t)""#, val(rng, 0.05, 0.3), val(rng, 0.5, 2.0))
            } else {
                format!(r#""{q}": "{c}""#)
            }
        })
        .collect();
    let reference_inputs: Vec<String> = inputs.iter().map(|u| format!(r#""{u}": "{}""#, val(rng, -0.5, 0.5))).collect();
    let p: Vec<String> = params.iter().map(|(n, v)| format!(r#""{n}": {v}"#)).collect();
    let cs: Vec<String> = coords.iter().map(|q| format!(r#""{q}""#)).collect();
    let us: Vec<String> = inputs.iter().map(|u| format!(r#""{u}""#)).collect();
    let points = if points.is_empty() { String::new() } else { format!(r#""points": {{{}}}, "#, points.join(", ")) };
    format!(
        r#"{{"name": "random_{id}", "coordinates": [{}], "parameters": {{{}}}, "inputs": [{}], "frames": {{{}}}, {points}"bodies": [{}],
        "gravity": ["0", "0", "-g"], "potential": [{}], "dissipation": [{}], "forces": [{}], "moments": [{}]{generalized},
        "linearize": {{"point": {{{}}}, "inputs": {{{}}}}}}}"#,
        cs.join(", "),
        p.join(", "),
        us.join(", "),
        frames.join(", "),
        bodies.join(", "),
        potential.join(", "),
        dissipation.join(", "),
        forces.join(", "),
        moments.join(", "),
        point.join(", "),
        reference_inputs.join(", ")
    )
}

/// The kinds of constrained mechanisms (`constrained`).
pub const CONSTRAINED_KINDS: [&str; 7] = [
    "point on a line",
    "point on a circle",
    "closed chain",
    "velocity constraint",
    "line and velocity",
    "sleigh",
    "rolling disc",
];

/// Runs `check` on `count` constrained mechanisms from `seed` (as `for_each`); `check`
/// gets the model and its kind, an entry of `CONSTRAINED_KINDS`.
pub fn for_each_constrained(seed: u64, count: u64, check: &mut dyn FnMut(&eomgen::model::Model, &str, &[f64])) {
    let mut rng = Rng::new(seed);
    for id in 0..count {
        let (json, kind, q0) = constrained(&mut rng, id);
        let m = eomgen::model::from_str(&json).unwrap_or_else(|e| panic!("seed {seed} case {id}: {e}\n{json}"));
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&m, kind, &q0)));
        if let Err(e) = r {
            eprintln!(
                "random constrained mechanism failed: EOMGEN_SEED={seed}, case {id} of {count} ({kind}); the model:\n{json}"
            );
            std::panic::resume_unwind(e);
        }
    }
}

/// A random constrained mechanism as eomgen/1 JSON, its kind and a configuration q0 on
/// its holonomic constraints (empty without them).
///
/// Holonomic: a planar chain in the x-z plane (an optional cart along x, then particles
/// on rods and rigid rods, absolute or relative angles, springs, dampers, a force with
/// an input at the tip) whose tip is held on a line through its position at a random
/// configuration q0 (sometimes a line moving with time), on a circle through it, or
/// pinned there (a closed chain: two constraints, the last two angles dependent).
/// Nonholonomic: the chain with a random velocity constraint
/// (c0 + cos q_a) q̇_d + c1 cos(q_b) q̇_b + c2 q̇_e (+ c3 sin(w t)), also together with a
/// line; a Chaplygin sleigh (a body on a knife edge at a random offset from its
/// centre); a rolling upright disc with random radius, mass and loads.
pub fn constrained(rng: &mut Rng, id: u64) -> (String, &'static str, Vec<f64>) {
    // Every kind in turn, so that a run of 7 or more has each.
    let kind = CONSTRAINED_KINDS[id as usize % CONSTRAINED_KINDS.len()];
    let (json, q0) = match kind {
        "sleigh" => (sleigh(rng, id), vec![]),
        "rolling disc" => (rolling_disc(rng, id), vec![]),
        _ => chain_with_constraints(rng, id, kind),
    };
    (json, kind, q0)
}

fn sleigh(rng: &mut Rng, id: u64) -> String {
    let (m, b, j) = (val(rng, 0.5, 2.0), val(rng, -0.5, 0.5), val(rng, 0.1, 0.5));
    let (c, k) = (if pick(rng, 0.5) { val(rng, 0.0, 0.5) } else { 0.0 }, val(rng, 0.0, 2.0));
    format!(
        r#"{{"name": "sleigh_{id}", "coordinates": ["x", "y", "th"], "parameters": {{"m": {m}, "b": {b}, "J": {j}, "c": {c}, "k": {k}}},
        "inputs": ["F", "Mz"], "frames": {{"K": {{"rotation": [["z", "th"]]}}}},
        "bodies": [{{"name": "body", "mass": "m", "position": ["x + b*cos(th)", "y + b*sin(th)", "0"], "frame": "K",
          "inertia": [["J/2", "0", "0"], ["0", "J/2", "0"], ["0", "0", "J"]]}}],
        "potential": ["1/2*k*th^2"], "dissipation": ["1/2*c*th_dot^2"],
        "forces": [{{"force": ["F*cos(th)", "F*sin(th)", "0"], "point": ["x", "y", "0"]}}],
        "moments": [{{"moment": ["0", "0", "Mz"], "body": "body", "components": "body"}}],
        "constraints": {{"nonholonomic": ["-sin(th)*x_dot + cos(th)*y_dot"], "dependent": ["y_dot"]}}}}"#
    )
}

fn rolling_disc(rng: &mut Rng, id: u64) -> String {
    let (m, r, k) = (val(rng, 0.5, 3.0), val(rng, 0.1, 0.6), val(rng, 0.0, 2.0));
    format!(
        r#"{{"name": "disc_{id}", "coordinates": ["x", "y", "beta", "gamma"], "parameters": {{"m": {m}, "R": {r}, "k": {k}, "g": 9.81}},
        "inputs": ["Mb", "Mg"], "frames": {{"W": {{"rotation": [["z", "gamma"], ["y", "-beta"]]}}}},
        "bodies": [{{"name": "disc", "mass": "m", "position": ["x", "y", "R"], "frame": "W",
          "inertia": {{"disc": {{"radius": "R", "axis": "y"}}}}}}],
        "gravity": ["0", "0", "-g"], "potential": ["1/2*k*gamma^2"],
        "moments": [{{"moment": ["0", "Mb", "0"], "body": "disc", "components": "body"}}, {{"moment": ["0", "0", "Mg"], "body": "disc", "components": "inertial"}}],
        "constraints": {{"nonholonomic": ["x_dot + R*beta_dot*cos(gamma)", "y_dot + R*beta_dot*sin(gamma)"], "dependent": ["x_dot", "y_dot"]}}}}"#
    )
}

fn chain_with_constraints(rng: &mut Rng, id: u64, kind: &str) -> (String, Vec<f64>) {
    // Sizes that keep the symbolic inverse of A_d cheap (a circle on three links, or a
    // line and a velocity constraint that couple in A_d, take seconds each).
    let f = match kind {
        "closed chain" => 3 + (rng.uniform(0.0, 2.0) as usize).min(1),
        "line and velocity" => 3,
        "point on a circle" => 2,
        _ => 2 + (rng.uniform(0.0, 2.0) as usize).min(1),
    };
    let mut coords: Vec<String> = Vec::new();
    let mut params = vec![("g".to_string(), val(rng, 0.0, 10.0))];
    let (mut bodies, mut frames, mut potential, mut dissipation) = (vec![], vec![], vec![], vec![]);
    // The joint, as text and at the configuration q0 (numbers, for the constants).
    let (mut jx, mut jz) = ("0".to_string(), "0".to_string());
    let (mut x0, mut z0) = (0.0_f64, 0.0_f64);
    let mut q0: Vec<f64> = Vec::new();
    // The absolute angle of the previous link, as text and at q0.
    let mut prev: Option<(String, f64)> = None;
    let damped = pick(rng, 0.5);
    let cart = pick(rng, 0.3);
    for i in 1..=f {
        let q = format!("q{i}");
        coords.push(q.clone());
        let (m, l) = (format!("m{i}"), format!("l{i}"));
        let (mv, lv) = (val(rng, 0.5, 2.0), val(rng, 0.3, 1.2));
        params.push((m.clone(), mv));
        params.push((l.clone(), lv));
        params.push((format!("k{i}"), val(rng, 0.0, 3.0)));
        potential.push(format!(r#""1/2*k{i}*{q}^2""#));
        if damped {
            params.push((format!("c{i}"), val(rng, 0.0, 0.5)));
            dissipation.push(format!(r#""1/2*c{i}*{q}_dot^2""#));
        }
        let qv = val(rng, -1.2, 1.2);
        q0.push(qv);
        if i == 1 && cart {
            bodies.push(format!(r#"{{"name": "b{i}", "mass": "{m}", "position": ["{q}", "0", "0"]}}"#));
            jx = q.clone();
            x0 = qv;
            continue;
        }
        let (angle, av) = match &prev {
            Some((p, pv)) if pick(rng, 0.5) => (format!("({p} + {q})"), pv + qv),
            _ => (q.clone(), qv),
        };
        let rod = pick(rng, 0.5);
        if rod {
            frames.push(format!(r#""K{i}": {{"rotation": [["y", "-{angle}"]]}}"#));
            bodies.push(format!(
                r#"{{"name": "b{i}", "mass": "{m}", "position": ["{jx} + {l}/2*sin({angle})", "0", "{jz} - {l}/2*cos({angle})"], "frame": "K{i}", "inertia": {{"cuboid": {{"x": "{l}/5", "y": "{l}/4", "z": "{l}"}}}}}}"#
            ));
        }
        jx = format!("{jx} + {l}*sin({angle})");
        jz = format!("{jz} - {l}*cos({angle})");
        x0 += lv * av.sin();
        z0 -= lv * av.cos();
        if !rod {
            bodies.push(format!(r#"{{"name": "b{i}", "mass": "{m}", "position": ["{jx}", "0", "{jz}"]}}"#));
        }
        prev = Some((angle, av));
    }
    let (xt, zt) = (format!("({jx})"), format!("({jz})"));
    let mut holonomic: Vec<String> = Vec::new();
    let mut nonholonomic: Vec<String> = Vec::new();
    let mut dependent: Vec<String> = Vec::new();
    let mut rheonomic = String::new();
    if matches!(kind, "point on a line" | "line and velocity") {
        let a = rng.uniform(0.0, std::f64::consts::PI);
        let (nx, nz) = (a.cos(), a.sin());
        if pick(rng, 0.5) {
            params.push(("a0".into(), val(rng, 0.05, 0.2)));
            params.push(("w0".into(), val(rng, 0.5, 2.0)));
            rheonomic = " - a0*sin(w0*t)".into();
        }
        // The constants are parameters (full precision, and no long decimals in the
        // algebra).
        params.extend([("nx".into(), nx), ("nz".into(), nz), ("d0".into(), nx * x0 + nz * z0)]);
        holonomic.push(format!("nx*{xt} + nz*{zt} - d0{rheonomic}"));
        dependent.push(format!("q{f}"));
    }
    if kind == "point on a circle" {
        let (dx, dz) = (val(rng, -0.8, 0.8), val(rng, -0.8, 0.8));
        params.extend([("cx".into(), x0 + dx), ("cz".into(), z0 + dz), ("R".into(), dx.hypot(dz))]);
        holonomic.push(format!("({xt} - cx)^2 + ({zt} - cz)^2 - R^2"));
        dependent.push(format!("q{f}"));
    }
    if kind == "closed chain" {
        params.extend([("px".into(), x0), ("pz".into(), z0)]);
        holonomic.push(format!("{xt} - px"));
        holonomic.push(format!("{zt} - pz"));
        dependent.push(format!("q{}", f - 1));
        dependent.push(format!("q{f}"));
    }
    if matches!(kind, "velocity constraint" | "line and velocity") {
        // The dependent velocity: of a coordinate not yet dependent.
        let free: Vec<usize> = (1..=f).filter(|k| !dependent.contains(&format!("q{k}"))).collect();
        let d = free[(rng.uniform(0.0, free.len() as f64) as usize).min(free.len() - 1)];
        // With a line too, the velocity constraint leaves q_f out (A_d triangular) and
        // has a constant coefficient of q̇_d.
        let others: Vec<usize> = if dependent.is_empty() { (1..=f).collect() } else { (1..f).collect() };
        let pick_q = |rng: &mut Rng| others[(rng.uniform(0.0, others.len() as f64) as usize).min(others.len() - 1)];
        let (a, b, e) = (pick_q(rng), pick_q(rng), pick_q(rng));
        let lead = if dependent.is_empty() {
            format!("({} + cos(q{a}))", val(rng, 1.5, 2.5))
        } else {
            format!("{}", val(rng, 1.5, 2.5))
        };
        let mut psi =
            format!("{lead}*q{d}_dot + {}*cos(q{b})*q{b}_dot + {}*q{e}_dot", val(rng, -1.0, 1.0), val(rng, -1.0, 1.0));
        if pick(rng, 0.5) {
            psi += &format!(" + {}*sin({}*t)", val(rng, -0.5, 0.5), val(rng, 0.5, 2.0));
        }
        nonholonomic.push(psi);
        dependent.push(format!("q{d}_dot"));
    }
    let inputs = if pick(rng, 0.5) { r#""u1""# } else { "" };
    let force = if inputs.is_empty() {
        String::new()
    } else {
        format!(
            r#"{{"force": ["{}*u1", "0", "{}"], "point": ["{jx}", "0", "{jz}"]}}"#,
            val(rng, -1.0, 1.0),
            val(rng, -1.0, 1.0)
        )
    };
    let quoted = |v: &[String]| v.iter().map(|s| format!(r#""{s}""#)).collect::<Vec<_>>().join(", ");
    let p: Vec<String> = params.iter().map(|(n, v)| format!(r#""{n}": {v}"#)).collect();
    let json = format!(
        r#"{{"name": "constrained_{id}", "coordinates": [{}], "parameters": {{{}}}, "inputs": [{inputs}],
        "frames": {{{}}}, "bodies": [{}], "gravity": ["0", "0", "-g"], "potential": [{}], "dissipation": [{}], "forces": [{force}],
        "constraints": {{"holonomic": [{}], "nonholonomic": [{}], "dependent": [{}]}}}}"#,
        quoted(&coords),
        p.join(", "),
        frames.join(", "),
        bodies.join(", "),
        potential.join(", "),
        dissipation.join(", "),
        quoted(&holonomic),
        quoted(&nonholonomic),
        quoted(&dependent)
    );
    (json, q0)
}
