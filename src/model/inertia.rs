//! Inertia tensors about the centre of mass S in body components: a full symmetric
//! matrix, principal values, or a shape of the formulary (Table 6, MODEL_FORMAT
//! semantics 5).

use super::json::Json;
use super::problem::Problem;
use super::read::{field_path, index_path, list, Reader};
use crate::expr::Expr;

/// A 3×3 matrix of expressions.
pub type Mat3 = [[Expr; 3]; 3];

const SHAPES: [&str; 7] = ["cuboid", "rod", "cylinder", "disc", "hollow_cylinder", "ring", "sphere"];

/// The dimension fields of a shape, and whether it takes an `axis`.
fn dimensions(shape: &str) -> (&'static [&'static str], bool) {
    match shape {
        "cuboid" => (&["x", "y", "z"], false),
        "rod" => (&["length"], true),
        "cylinder" => (&["radius", "length"], true),
        "disc" => (&["radius"], true),
        "hollow_cylinder" => (&["inner", "outer", "length"], true),
        "ring" => (&["radius"], true),
        _ => (&["radius"], false),
    }
}

/// Reads an `inertia` field as raw (unchecked) expressions with their paths.
pub fn read(r: &mut Reader, j: &Json, path: &str, mass: &Expr) -> Option<Vec<(String, Expr)>> {
    match j {
        Json::Array(rows) if rows.len() == 3 && rows.iter().all(|x| matches!(x, Json::Array(_))) => {
            matrix(r, rows, path)
        }
        Json::Array(_) => r.vec3(j, path).map(|v| diagonal(&[v[0].1.clone(), v[1].1.clone(), v[2].1.clone()], path)),
        Json::Object(m) if m.len() == 1 => shape(r, &m[0].0, &m[0].1, path, mass),
        Json::Object(_) => {
            r.push(
                Problem::new(path, "an inertia shape is an object with one key")
                    .hint(format!("the shapes are {}", list(&SHAPES))),
            );
            None
        }
        _ => {
            r.push(Problem::new(
                path,
                format!("expected a 3×3 array, 3 principal values or a shape, found {}", j.type_name()),
            ));
            None
        }
    }
}

fn matrix(r: &mut Reader, rows: &[Json], path: &str) -> Option<Vec<(String, Expr)>> {
    let mut out = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        out.extend(r.vec3(row, &index_path(path, i))?);
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        if out[3 * i + j].1 != out[3 * j + i].1 {
            let p = Problem::new(
                &format!("{path}[{i}][{j}]"),
                format!("the inertia matrix is not symmetric: [{i}][{j}] differs from [{j}][{i}]"),
            )
            .hint("an inertia tensor is symmetric; write the same expression in both places");
            r.push(p);
            return None;
        }
    }
    Some(out)
}

fn diagonal(d: &[Expr; 3], path: &str) -> Vec<(String, Expr)> {
    let mut out = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            let e = if i == j { d[i].clone() } else { Expr::int(0) };
            out.push((format!("{path}[{i}]"), e));
        }
    }
    out
}

fn shape(r: &mut Reader, name: &str, j: &Json, path: &str, mass: &Expr) -> Option<Vec<(String, Expr)>> {
    let spath = field_path(path, name);
    if !SHAPES.contains(&name) {
        r.push(
            Problem::new(&spath, format!("unknown inertia shape `{name}`"))
                .hint(format!("the shapes are {}", list(&SHAPES))),
        );
        return None;
    }
    let (dims, takes_axis) = dimensions(name);
    let mut fields: Vec<&str> = dims.to_vec();
    if takes_axis {
        fields.push("axis");
    }
    let f = r.object(j, &spath, &fields, dims)?;
    let mut values = Vec::new();
    for d in dims {
        values.push(r.expr(f.get(d)?, &f.path(d))?);
    }
    let axis = match f.get("axis") {
        None => 2,
        Some(a) => axis_index(r, a, &f.path("axis"))?,
    };
    let (j_axis, j_trans) =
        if name == "cuboid" || name == "sphere" { (Expr::int(0), Expr::int(0)) } else { axial(name, &values, mass) };
    let d = match name {
        "cuboid" => cuboid(&values, mass),
        "sphere" => {
            let j = prod(vec![Expr::Num(2, 5), mass.clone(), sq(&values[0])]);
            [j.clone(), j.clone(), j]
        }
        _ => {
            let mut d = [j_trans.clone(), j_trans.clone(), j_trans];
            d[axis] = j_axis;
            d
        }
    };
    Some(diagonal(&d, &spath))
}

/// Reads an axis name `x`, `y` or `z` as 0, 1, 2.
pub fn axis_index(r: &mut Reader, j: &Json, path: &str) -> Option<usize> {
    match r.string(j, path)? {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        other => {
            r.push(Problem::new(path, format!("unknown axis `{other}`")).hint("an axis is `x`, `y` or `z`"));
            None
        }
    }
}

fn sq(e: &Expr) -> Expr {
    Expr::Pow(Box::new(e.clone()), Box::new(Expr::int(2)))
}

fn prod(xs: Vec<Expr>) -> Expr {
    Expr::Mul(xs)
}

fn sum(xs: Vec<Expr>) -> Expr {
    Expr::Add(xs)
}

fn cuboid(v: &[Expr], m: &Expr) -> [Expr; 3] {
    let j = |a: &Expr, b: &Expr| prod(vec![Expr::Num(1, 12), m.clone(), sum(vec![sq(a), sq(b)])]);
    [j(&v[1], &v[2]), j(&v[0], &v[2]), j(&v[0], &v[1])]
}

/// (J about the axis, J transverse) of the axially symmetric shapes.
fn axial(name: &str, v: &[Expr], m: &Expr) -> (Expr, Expr) {
    let m = m.clone();
    match name {
        "rod" => (Expr::int(0), prod(vec![Expr::Num(1, 12), m, sq(&v[0])])),
        "cylinder" => (
            prod(vec![Expr::Num(1, 2), m.clone(), sq(&v[0])]),
            prod(vec![Expr::Num(1, 12), m, sum(vec![sq(&v[1]), prod(vec![Expr::int(3), sq(&v[0])])])]),
        ),
        "disc" => (prod(vec![Expr::Num(1, 2), m.clone(), sq(&v[0])]), prod(vec![Expr::Num(1, 4), m, sq(&v[0])])),
        "hollow_cylinder" => (
            prod(vec![Expr::Num(1, 2), m.clone(), sum(vec![sq(&v[1]), sq(&v[0])])]),
            prod(vec![Expr::Num(1, 4), m, sum(vec![sq(&v[1]), sq(&v[0]), prod(vec![Expr::Num(1, 3), sq(&v[2])])])]),
        ),
        _ => (prod(vec![m.clone(), sq(&v[0])]), prod(vec![Expr::Num(1, 2), m, sq(&v[0])])),
    }
}
