//! Every kind of bad model input gets its exact message (JSON path, what, hint).
//! These tests need no computer algebra: validation happens before derivation.

use eomgen::model;

/// The full error text for a model given as JSON text.
fn error(json: &str) -> String {
    match model::from_str(json) {
        Ok(_) => panic!("the model was accepted"),
        Err(e) => e.to_string(),
    }
}

const BODY: &str = r#""bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}]"#;

/// A valid model with `extra` fields spliced in (JSON members, comma-separated).
fn with(extra: &str) -> String {
    let sep = if extra.is_empty() { "" } else { ", " };
    format!(r#"{{"name": "a", "coordinates": ["x"], "parameters": {{"m": 1}}, {BODY}{sep}{extra}}}"#)
}

macro_rules! bad {
    ($name:ident, $json:expr, $expected:expr) => {
        #[test]
        fn $name() {
            assert_eq!(error(&$json), $expected);
        }
    };
}

#[test]
fn the_base_model_is_valid() {
    model::from_str(&with("")).unwrap();
}

bad!(
    malformed_json_has_line_and_column,
    "{\"name\": \"a\",\n  \"coordinates\": [\"x\",]\n}",
    "`<input>` is not valid JSON: trailing comma at line 2 column 23"
);

bad!(
    duplicate_key,
    with(r#""gravity": ["0", "0", "0"], "gravity": ["0", "0", "0"]"#),
    "`<input>` is not valid JSON: duplicate key `gravity` at line 1 column 166"
);

bad!(
    unknown_field_with_the_nearest_name,
    with(r#""gravty": ["0", "0", "-g"]"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `gravty`: unknown field `gravty`\n   hint: did you mean `gravity`?"
);

bad!(
    unknown_body_field,
    r#"{"name": "a", "coordinates": ["x"], "bodies": [{"name": "b", "mas": "1", "position": ["x", "0", "0"]}]}"#,
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `bodies[0].mas`: unknown field `mas`\n   hint: did you mean `mass`?\n- `bodies[0]`: missing required field `mass`"
);

bad!(
    missing_required_field,
    format!(r#"{{"name": "a", "parameters": {{"m": 1}}, "bodies": []}}"#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- missing required field `coordinates`\n   hint: every model has `name`, `coordinates` and `bodies`\n- `bodies`: a model needs at least one body"
);

bad!(
    wrong_types,
    r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": true}, "bodies": [{"name": "b", "mass": 1, "position": ["x", "0", "0"]}]}"#,
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `parameters.m`: expected a number or an expression string, found a boolean\n   hint: write a number, e.g. 9.81, or an expression of `pi` and earlier parameters, e.g. \"pi/10\"\n- `bodies[0].mass`: expected an expression (a JSON string), found a number\n   hint: write expressions as JSON strings, e.g. \"0.5\""
);

bad!(
    expression_that_does_not_parse,
    with(r#""potential": ["1/2*m*x^", "sin(x"]"#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `potential[0]`: cannot parse `1/2*m*x^`: the expression ends where an operand was expected (column 9)\n- `potential[1]`: cannot parse `sin(x`: missing `)` for the `(` at column 4 (column 6)"
);

bad!(
    unknown_symbol_and_function,
    with(r#""potential": "k*x^2 + f(x)", "dissipation": "c*x_dot^2""#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `potential`: cannot parse `k*x^2 + f(x)`: unknown function `f` (the functions are sin, cos, tan, exp, log, sqrt, asin, acos, atan2, abs, sign) (column 9)\n- `dissipation`: unknown symbol `c`\n   hint: declare `c` in `parameters`, `inputs` or `definitions`"
);

bad!(
    symbol_not_allowed_in_its_field,
    with(r#""gravity": ["0", "0", "-x"], "potential": "x_dot^2""#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `gravity[2]`: `x` is a coordinate, which is not allowed here\n   hint: this field may use time and parameters\n- `potential`: `x_dot` is a velocity, which is not allowed here\n   hint: this field may use coordinates, time and parameters (not velocities or inputs)"
);

bad!(
    definition_carries_what_it_uses,
    with(r#""definitions": {"v": "x_dot"}, "potential": "m*v^2""#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `potential`: the definition `v` uses a velocity, which is not allowed here\n   hint: this field may use coordinates, time and parameters (not velocities or inputs)"
);

bad!(
    definitions_use_only_earlier_ones,
    with(r#""definitions": {"a": "b + 1", "b": "2"}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `definitions.a`: unknown symbol `b`\n   hint: declare `b` in `parameters`, `inputs` or `definitions`"
);

bad!(
    name_declared_twice_or_in_two_roles,
    r#"{"name": "a", "coordinates": ["x", "x"], "parameters": {"m": 1, "x": 2}, "inputs": ["m"], "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}, {"name": "b", "mass": "m", "position": ["x", "0", "0"]}]}"#,
    "`<input>` is not a valid eomgen/1 model (4 problems):\n- `coordinates[1]`: `x` is already declared at `coordinates[0]`\n   hint: time, coordinates, parameters, inputs and definitions share one namespace\n- `parameters.x`: `x` is already declared at `coordinates[0]`\n   hint: time, coordinates, parameters, inputs and definitions share one namespace\n- `inputs[0]`: `m` is already declared at `parameters.m`\n   hint: time, coordinates, parameters, inputs and definitions share one namespace\n- `bodies[1].name`: a body named `b` exists already\n   hint: body names are unique"
);

bad!(
    reserved_names,
    with(r#""inputs": ["k_dot", "t", "sqrt", "u_ddot"]"#),
    "`<input>` is not a valid eomgen/1 model (4 problems):\n- `inputs[0]`: `k_dot` ends in `_dot`/`_ddot`\n   hint: these endings are reserved for the velocities and accelerations of coordinates\n- `inputs[1]`: `t` is the time symbol\n   hint: choose another name, or set `time` to another symbol\n- `inputs[2]`: `sqrt` is a function name\n   hint: choose another name\n- `inputs[3]`: `u_ddot` ends in `_dot`/`_ddot`\n   hint: these endings are reserved for the velocities and accelerations of coordinates"
);

bad!(
    name_not_an_identifier,
    with("").replace(r#""name": "a""#, r#""name": "double pendulum""#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `name`: `double pendulum` is not an identifier\n   hint: use letters, digits and `_`, not starting with a digit, e.g. `double_pendulum`"
);

const FRAME: &str = r#""frames": {"K": {"rotation": [["z", "x"]]}}"#;

fn rigid(inertia: &str) -> String {
    format!(
        r#"{{"name": "a", "coordinates": ["x"], "parameters": {{"m": 1, "r": 1}}, {FRAME}, "bodies": [{{"name": "b", "mass": "m", "position": ["x", "0", "0"], "frame": "K", "inertia": {inertia}}}]}}"#
    )
}

/// The inertia tensor a shape gives, at m = 1.7, against the formulary (Table 6,
/// docs/MODEL_FORMAT.md semantics 5), for every shape and every `axis`.
#[test]
#[allow(clippy::needless_range_loop)] // J[i][k] against the formula's diagonal
fn inertia_shapes_match_the_formulary() {
    let (m, r, big_r, l) = (1.7, 0.3, 0.5, 1.3);
    let (a, b, c) = (0.2, 0.7, 1.1);
    let eval = |inertia: &str| -> [[f64; 3]; 3] {
        let json = format!(
            r#"{{"name": "a", "coordinates": ["x"], "parameters": {{"m": {m}, "r": {r}, "R": {big_r}, "l": {l}, "a": {a}, "b": {b}, "c": {c}}}, {FRAME}, "bodies": [{{"name": "b", "mass": "m", "position": ["x", "0", "0"], "frame": "K", "inertia": {inertia}}}]}}"#
        );
        let model = model::from_str(&json).unwrap_or_else(|e| panic!("{inertia}: {e}"));
        let env = |s: &str| model.parameters.iter().find(|(n, _)| n == s).map(|(_, v)| *v);
        let j = model.bodies[0].inertia.as_ref().expect("a rigid body");
        std::array::from_fn(|i| std::array::from_fn(|k| j[i][k].eval(&env).unwrap()))
    };
    let check = |inertia: &str, want: [f64; 3]| {
        let got = eval(inertia);
        for i in 0..3 {
            for k in 0..3 {
                let w = if i == k { want[i] } else { 0.0 };
                assert!(
                    (got[i][k] - w).abs() <= 1e-14 * w.abs().max(1.0),
                    "{inertia}: J[{i}][{k}] = {} ≠ {w}",
                    got[i][k]
                );
            }
        }
    };
    // (J about the axis, J about a transverse axis through S).
    let axial = [
        ("rod", r#""length": "l""#, 0.0, m * l * l / 12.0),
        ("cylinder", r#""radius": "r", "length": "l""#, m * r * r / 2.0, m * (3.0 * r * r + l * l) / 12.0),
        ("disc", r#""radius": "r""#, m * r * r / 2.0, m * r * r / 4.0),
        (
            "hollow_cylinder",
            r#""inner": "r", "outer": "R", "length": "l""#,
            m * (big_r * big_r + r * r) / 2.0,
            m * (3.0 * (big_r * big_r + r * r) + l * l) / 12.0,
        ),
        ("ring", r#""radius": "R""#, m * big_r * big_r, m * big_r * big_r / 2.0),
    ];
    for (shape, dims, j_axis, j_trans) in axial {
        for (axis, k) in [(None, 2), (Some("x"), 0), (Some("y"), 1), (Some("z"), 2)] {
            let ax = axis.map_or(String::new(), |a| format!(r#", "axis": "{a}""#));
            let mut want = [j_trans; 3];
            want[k] = j_axis;
            check(&format!(r#"{{"{shape}": {{{dims}{ax}}}}}"#), want);
        }
    }
    check(r#"{"sphere": {"radius": "r"}}"#, [0.4 * m * r * r; 3]);
    check(
        r#"{"cuboid": {"x": "a", "y": "b", "z": "c"}}"#,
        [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0],
    );
    check(r#"["a", "b", "c"]"#, [a, b, c]);
    let full = eval(r#"[["a", "0.1", "0"], ["0.1", "b", "0"], ["0", "0", "c"]]"#);
    assert_eq!(full, [[a, 0.1, 0.0], [0.1, b, 0.0], [0.0, 0.0, c]]);
}

bad!(
    inertia_not_symmetric,
    rigid(r#"[["1", "0.1", "0"], ["0", "2", "0"], ["0", "0", "3"]]"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia[0][1]`: the inertia matrix is not symmetric: [0][1] differs from [1][0]\n   hint: an inertia tensor is symmetric; write the same expression in both places"
);

bad!(
    shape_with_missing_dimension,
    rigid(r#"{"cylinder": {"radius": "r"}}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia.cylinder`: missing required field `length`"
);

bad!(
    shape_with_extra_dimension,
    rigid(r#"{"sphere": {"radius": "r", "axis": "z"}}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia.sphere.axis`: unknown field `axis`\n   hint: the fields here are `radius`"
);

bad!(
    unknown_shape,
    rigid(r#"{"cone": {"radius": "r"}}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia.cone`: unknown inertia shape `cone`\n   hint: the shapes are `cuboid`, `rod`, `cylinder`, `disc`, `hollow_cylinder`, `ring`, `sphere`"
);

bad!(
    inertia_without_frame,
    r#"{"name": "a", "coordinates": ["x"], "bodies": [{"name": "b", "mass": "1", "position": ["x", "0", "0"], "inertia": ["1", "1", "1"]}]}"#,
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0]`: a body with `inertia` needs a `frame`\n   hint: add \"frame\": \"<name>\" naming one of `frames`, which gives its orientation"
);

bad!(
    force_with_both_or_neither_point,
    with(r#""forces": [{"force": ["1", "0", "0"], "body": "b", "point": ["0", "0", "0"]}, {"force": ["1", "0", "0"]}]"#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `forces[0]`: a force acts at a body or at a point; this one has both `body` and `point`\n   hint: give exactly one of \"body\": \"<name>\" and \"point\": [x, y, z]\n- `forces[1]`: a force acts at a body or at a point; this one has neither `body` nor `point`\n   hint: give exactly one of \"body\": \"<name>\" and \"point\": [x, y, z]"
);

bad!(
    force_on_unknown_body,
    with(r#""forces": [{"force": ["1", "0", "0"], "body": "c"}]"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `forces[0].body`: unknown body `c`\n   hint: the bodies are `b`"
);

bad!(
    moment_on_a_body_without_frame,
    with(r#""moments": [{"moment": ["1", "0", "0"], "body": "b"}]"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `moments[0].body`: the body `b` has no frame, so a moment cannot act on it\n   hint: give the body a `frame` (and usually an `inertia`)"
);

bad!(
    unknown_frame_and_cyclic_parents,
    r#"{"name": "a", "coordinates": ["x"], "frames": {"A": {"rotation": [["z", "x"]], "parent": "B"}, "B": {"rotation": [["x", "x"]], "parent": "A"}, "C": {"rotation": [["x", "x"]], "parent": "D"}}, "bodies": [{"name": "b", "mass": "1", "position": ["x", "0", "0"], "frame": "E"}]}"#,
    "`<input>` is not a valid eomgen/1 model (3 problems):\n- `frames.C.parent`: unknown frame `D`\n   hint: the frames are `A`, `B`, `C`\n- `frames.A.parent`: the parent chain is cyclic: A → B → A\n   hint: a chain of parents must end at the inertial frame (a frame without `parent`)\n- `bodies[0].frame`: unknown frame `E`\n   hint: the model declares no frame"
);

bad!(
    linearize_point_missing_or_unknown_coordinate,
    with(r#""linearize": {"point": {"y": "0"}}"#),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `linearize.point.y`: unknown coordinate `y`\n   hint: the coordinates are `x`\n- `linearize.point`: missing reference value for `x`\n   hint: give every coordinate's reference value, e.g. \"phi\": \"0\""
);

bad!(
    linearize_point_uses_a_coordinate,
    with(r#""linearize": {"point": {"x": "x"}}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `linearize.point.x`: `x` is a coordinate, which is not allowed here\n   hint: this field may use time and parameters"
);

bad!(
    pi_is_reserved,
    format!(r#"{{"name": "a", "coordinates": ["x"], "parameters": {{"m": 1, "pi": 3.14}}, {BODY}}}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `parameters.pi`: `pi` is a reserved name: the constant π\n   hint: expressions may use `pi` without declaring it; choose another name for a symbol of your own"
);

bad!(
    atan2_needs_two_arguments,
    with(r#""definitions": {"a": "atan2(x)"}"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `definitions.a`: cannot parse `atan2(x)`: `atan2` takes 2 arguments, found 1: write `atan2(y, x)` (column 1)"
);

bad!(
    parameter_nan,
    r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": NaN}, "bodies": []}"#,
    "`<input>` is not valid JSON: `NaN` is not a JSON number (numbers in a model must be finite) at line 1 column 57"
);

bad!(
    parameter_infinite,
    r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": 1e400}, "bodies": []}"#,
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `parameters.m`: the number `1e400` is out of the range of a 64-bit float (magnitude above 1.8e308)\n   hint: numbers in a model must lie within ±1.7976931348623157e308; choose units that keep values in range"
);

bad!(
    numbers_out_of_range_deep_in_the_model_are_named_by_path,
    r#"{"name": "a", "coordinates": ["x"], "parameters": {"m": 1, "k": [1, -2.5E+999]}, "bodies": []}"#,
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `parameters.k[1]`: the number `-2.5E+999` is out of the range of a 64-bit float (magnitude above 1.8e308)\n   hint: numbers in a model must lie within ±1.7976931348623157e308; choose units that keep values in range"
);

bad!(
    generalized_forces_of_the_wrong_length,
    with(r#""generalized_forces": ["0", "0"]"#),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `generalized_forces`: expected 1 entries (one per coordinate), found 2"
);

#[test]
fn missing_and_unreadable_files() {
    let e = model::load(std::path::Path::new("no/such/model.json")).unwrap_err().to_string();
    assert_eq!(e, "cannot read `no/such/model.json`: No such file or directory (os error 2)");
    let e = model::load(std::path::Path::new("src")).unwrap_err().to_string();
    assert_eq!(e, "cannot read `src`: Is a directory (os error 21)");
}

// Points and placements (MODEL_FORMAT "Points and relative positions").

/// A model with frame `K`, two bodies and `extra` members.
fn placed(points: &str, position: &str, forces: &str) -> String {
    format!(
        r#"{{"name": "a", "coordinates": ["x"], "parameters": {{"m": 1, "l": 1}},
  "frames": {{"K": {{"rotation": [["z", "x"]]}}}},
  "points": {points},
  "bodies": [{{"name": "b", "mass": "m", "position": {{"in": "K", "offset": ["l", "0", "0"]}}}},
             {{"name": "c", "mass": "m", "position": {position}}}],
  "forces": {forces}}}"#
    )
}

#[test]
fn valid_placements() {
    model::from_str(&placed(
        r#"{"elbow": {"from": "b", "in": "K", "offset": ["l", "0", "0"]}, "wrist": {"from": "elbow", "offset": ["0", "0", "-l"]}}"#,
        r#"{"from": "wrist", "offset": ["0", "0", "l"]}"#,
        r#"[{"force": ["1", "0", "0"], "point": "wrist"}, {"force": ["1", "0", "0"], "point": {"from": "c", "in": "K", "offset": ["0", "1", "0"]}}]"#,
    ))
    .unwrap();
}

bad!(
    placement_unknown_from_and_in,
    placed(
        r#"{"elbow": {"from": "wirst", "in": "K2", "offset": ["l", "0", "0"]}, "wrist": {"offset": ["0", "0", "l"]}}"#,
        r#"{"from": "nowhere", "offset": ["0", "0", "l"]}"#,
        "[]"
    ),
    "`<input>` is not a valid eomgen/1 model (3 problems):\n- `points.elbow.in`: unknown frame `K2`\n   hint: did you mean `K`?\n- `points.elbow.from`: unknown point or body `wirst`\n   hint: `from` names a point of `points` or a body (its centre of mass); they are `elbow`, `wrist`, `b`, `c`\n- `bodies[1].position.from`: unknown point or body `nowhere`\n   hint: `from` names a point of `points` or a body (its centre of mass); they are `elbow`, `wrist`, `b`, `c`"
);

bad!(
    point_named_like_a_body,
    placed(r#"{"b": {"offset": ["0", "0", "l"]}}"#, r#"["0", "0", "0"]"#, "[]"),
    "`<input>` is not a valid eomgen/1 model (1 problem):\n- `points.b`: the point `b` is named like a body\n   hint: point names differ from body names (a body's name already stands for its centre of mass); rename the point"
);

bad!(
    placement_cycle_names_the_whole_cycle,
    placed(
        r#"{"elbow": {"from": "wrist", "offset": ["l", "0", "0"]}, "wrist": {"from": "elbow", "offset": ["0", "0", "l"]}}"#,
        r#"{"from": "c", "offset": ["0", "0", "l"]}"#,
        r#"[{"force": ["1", "0", "0"], "point": "wrist"}]"#
    ),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `points.elbow.from`: positions refer to each other in a cycle: elbow -> wrist -> elbow\n   hint: a chain of `from` must end at a position without `from` (placed from the inertial origin)\n- `bodies[1].position.from`: positions refer to each other in a cycle: c -> c\n   hint: a chain of `from` must end at a position without `from` (placed from the inertial origin)"
);

bad!(
    placement_offset_missing_or_not_three_expressions,
    placed(
        r#"{"elbow": {"from": "b", "in": "K"}, "wrist": {"offset": ["0", "l"]}, "hand": {"offset": "l"}}"#,
        r#"{"offset": ["0", "0", 1]}"#,
        "[]"
    ),
    "`<input>` is not a valid eomgen/1 model (4 problems):\n- `points.elbow`: a placement needs an `offset`\n   hint: add \"offset\": [x, y, z], the components in the frame `in` (inertial without `in`)\n- `points.wrist.offset`: expected 3 expressions, found 2\n   hint: an offset is 3 expressions, the components in the frame `in`, e.g. [\"0\", \"0\", \"-l\"]\n- `points.hand.offset`: expected 3 expressions, found a string\n   hint: an offset is 3 expressions, the components in the frame `in`, e.g. [\"0\", \"0\", \"-l\"]\n- `bodies[1].position.offset[2]`: expected an expression (a JSON string), found a number\n   hint: write expressions as JSON strings, e.g. \"0.5\""
);

bad!(
    placement_unknown_field_and_wrong_type,
    placed(r#"{"elbow": {"form": "b", "offset": ["0", "0", "l"]}}"#, r#""b""#, "[]"),
    "`<input>` is not a valid eomgen/1 model (2 problems):\n- `points.elbow.form`: unknown field `form`\n   hint: the fields here are `from`, `in`, `offset`\n- `bodies[1].position`: expected 3 expressions or a placement, found a string\n   hint: give 3 expressions in inertial components, e.g. [\"0\", \"0\", \"-l\"], or a placement {\"from\": P, \"in\": K, \"offset\": [x, y, z]}"
);

bad!(
    force_at_an_unknown_point,
    placed(
        r#"{"elbow": {"offset": ["0", "0", "l"]}}"#,
        r#"["0", "0", "0"]"#,
        r#"[{"force": ["1", "0", "0"], "point": "elbw"}, {"force": ["1", "0", "0"], "point": "c"}, {"force": ["1", "0", "0"], "point": {"from": "elbo", "offset": ["0", "0", "0"]}}]"#
    ),
    "`<input>` is not a valid eomgen/1 model (3 problems):\n- `forces[0].point`: unknown point `elbw`\n   hint: did you mean `elbow`?\n- `forces[1].point`: unknown point `c`\n   hint: `c` is a body; use \"body\": \"c\" for a force at its centre of mass\n- `forces[2].point.from`: unknown point or body `elbo`\n   hint: did you mean `elbow`?"
);

/// A body in frame F = A y(lam) z(q) whose inertia is written in `frame`.
fn inertia_in(frame: &str, inertia: bool) -> String {
    let inertia = if inertia { r#", "inertia": ["1", "2", "3"]"# } else { "" };
    format!(
        r#"{{"name": "a", "coordinates": ["q"], "parameters": {{"m": 1, "lam": 0.3}}, "frames": {{"A": {{"rotation": [["x", "0.1"]]}}, "F": {{"parent": "A", "rotation": [["y", "lam"], ["z", "q"]]}}, "H": {{"parent": "F", "rotation": [["y", "-lam"]]}}}}, "bodies": [{{"name": "b", "mass": "m", "position": ["0", "0", "0"], "frame": "F"{inertia}, "inertia_frame": "{frame}"}}]}}"#
    )
}

#[test]
fn an_inertia_frame_is_a_constant_rotation_away_from_the_body() {
    assert!(model::from_str(&inertia_in("H", true)).is_ok());
    assert_eq!(
        error(&inertia_in("A", true)),
        "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia_frame`: frame `A` is not a constant rotation away from the body's frame `F`: frame `F` between them turns with a coordinate or time\n   hint: give the inertia in a frame fixed to the body (its `frame` followed or preceded by constant rotations only)"
    );
    assert_eq!(
        error(&inertia_in("H", false)),
        "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia_frame`: an `inertia_frame` needs an `inertia` (the tensor written in it)\n   hint: add \"inertia\" or remove \"inertia_frame\""
    );
    assert_eq!(
        error(&inertia_in("G", true)),
        "`<input>` is not a valid eomgen/1 model (1 problem):\n- `bodies[0].inertia_frame`: unknown frame `G`\n   hint: the frames are `A`, `F`, `H`"
    );
}
