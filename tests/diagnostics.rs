//! Degenerate mechanics are reported as warnings that name the coordinates.
mod common;

use common::*;
use eomgen::Options;

fn warnings(json: &str) -> Vec<String> {
    eomgen::derive(model(json), &Options::default()).unwrap().warnings
}

#[test]
fn singular_mass_matrix_names_the_dependent_coordinates() {
    // Only x1 + x2 moves the mass: M = m [[1, 1], [1, 1]] is singular everywhere.
    let w = warnings(
        r#"{"name": "dependent", "coordinates": ["x1", "x2", "y"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["x1 + x2", "y", "0"]}],
        "linearize": {"point": {"x1": "0", "x2": "0", "y": "0"}}}"#,
    );
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("the mass matrix M is singular at the reference (x1 = 0.0000, x2 = 0.0000, y = 0.0000): the coordinates `x1`, `x2` are dependent"),
        "{}",
        w[0]
    );
}

#[test]
fn singular_only_at_some_states() {
    // A mass on a rod whose length is the coordinate r: at r = 0 the angle does not move it.
    let w = warnings(
        r#"{"name": "polar", "coordinates": ["r", "phi"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["r*cos(phi)", "r*sin(phi)", "0"]}],
        "linearize": {"point": {"r": "0", "phi": "0"}}}"#,
    );
    assert!(w.iter().any(|x| x.contains("singular at the reference") && x.contains("`phi` are dependent")), "{w:?}");
}

#[test]
fn a_coordinate_nothing_depends_on() {
    let w = warnings(
        r#"{"name": "idle", "coordinates": ["x", "z"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}]}"#,
    );
    assert!(
        w.contains(
            &"the coordinate `z` appears in no energy and no force: its equation of motion is 0 = 0".to_string()
        ),
        "{w:?}"
    );
}

#[test]
fn the_examples_are_not_degenerate() {
    for (name, m) in examples() {
        let d = eomgen::derive(m, &Options::default()).unwrap();
        assert!(d.warnings.is_empty(), "{name}: {:?}", d.warnings);
    }
}

#[test]
fn an_expression_undefined_everywhere_is_an_error_with_its_path() {
    let m = model(
        r#"{"name": "z", "coordinates": ["x"], "parameters": {"m": 1},
        "bodies": [{"name": "b", "mass": "m", "position": ["x", "0", "0"]}], "potential": ["x^2", "1/(x - x)"]}"#,
    );
    let e = eomgen::derive(m, &Options::default()).unwrap_err().to_string();
    assert_eq!(
        e,
        "model `z` is inconsistent:\n- `potential[1]`: `1/(x - x)` is undefined (a division by zero or the like)\n   hint: write the expression so that it has a finite value"
    );
}
