//! Properties on randomly generated mechanisms: chains of particles, sliders, rigid
//! rods and spinning rigid bodies with random axes, springs, dampers, forces and
//! moments, random parameters and states. For every one: M symmetric positive
//! definite, Lagrange = Newton–Euler projection, the energy balance, and the linear
//! model = finite differences of the nonlinear equations.
mod common;

use common::*;
use eomgen::eval::Env;
use eomgen::kinematics::dot;
use eomgen::model::Model;
use eomgen::{cas, energy, kinematics, lagrange, Options};
use nalgebra::{DMatrix, DVector};
use symbolica::atom::Atom;

const MECHANISMS: u64 = 40;

/// A random mechanism as eomgen/1 JSON.
fn mechanism(rng: &mut Rng, id: u64) -> String {
    let f = 1 + (rng.uniform(0.0, 3.0) as usize).min(2);
    let mut coords = Vec::new();
    let mut params = vec![("g".to_string(), rng.uniform(0.0, 10.0))];
    let mut bodies = Vec::new();
    let mut frames = Vec::new();
    let mut potential = Vec::new();
    let mut dissipation = Vec::new();
    let mut forces = Vec::new();
    let mut moments = Vec::new();
    let mut joint = ["0".to_string(), "0".to_string(), "0".to_string()];
    let axes = ["x", "y", "z"];
    // Sliders along distinct axes only: two along one axis would make M singular.
    let mut slider_axes: Vec<usize> = Vec::new();
    let mut i = 1;
    while coords.len() < f {
        let q = format!("q{i}");
        coords.push(q.clone());
        let (m, l) = (format!("m{i}"), format!("l{i}"));
        params.push((m.clone(), rng.uniform(0.5, 2.0)));
        params.push((l.clone(), rng.uniform(0.3, 1.5)));
        let mut kind = rng.uniform(0.0, 4.0) as usize;
        let free_axis = (0..3).find(|a| !slider_axes.contains(a));
        if kind == 1 && free_axis.is_none() {
            kind = 0;
        }
        let name = format!("b{i}");
        match kind {
            0 => {
                // A particle on a rod swinging in the x-z plane.
                joint =
                    [format!("{} + {l}*sin({q})", joint[0]), joint[1].clone(), format!("{} - {l}*cos({q})", joint[2])];
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{}", "{}", "{}"]}}"#,
                    joint[0], joint[1], joint[2]
                ));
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
                // A rigid rod (cuboid) turning about y with its joint.
                let c = format!("{} + {l}/2*sin({q})", joint[0]);
                let z = format!("{} - {l}/2*cos({q})", joint[2]);
                frames.push(format!(r#""K{i}": {{"rotation": [["y", "-{q}"]]}}"#));
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{c}", "{}", "{z}"], "frame": "K{i}", "inertia": {{"cuboid": {{"x": "{l}/5", "y": "{l}/4", "z": "{l}"}}}}}}"#,
                    joint[1]
                ));
                joint =
                    [format!("{} + {l}*sin({q})", joint[0]), joint[1].clone(), format!("{} - {l}*cos({q})", joint[2])];
            }
            _ => {
                // A rigid body spinning about random axes (up to the coordinates left) at a fixed point.
                // Consecutive rotations about different axes (two about one axis are one).
                let mut last = rng.uniform(0.0, 3.0) as usize;
                let mut steps = vec![format!(r#"["{}", "{q}"]"#, axes[last])];
                while coords.len() < f && rng.uniform(0.0, 1.0) < 0.7 {
                    i += 1;
                    let q2 = format!("q{i}");
                    coords.push(q2.clone());
                    let next = (last + 1 + rng.uniform(0.0, 2.0) as usize) % 3;
                    steps.push(format!(r#"["{}", "{q2}"]"#, axes[next]));
                    last = next;
                }
                let (a, b, c) = (rng.uniform(1.0, 2.0), rng.uniform(1.0, 2.0), rng.uniform(1.0, 2.0));
                let (d, e) = (rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
                frames.push(format!(r#""K{i}": {{"rotation": [{}]}}"#, steps.join(", ")));
                bodies.push(format!(
                    r#"{{"name": "{name}", "mass": "{m}", "position": ["{}", "{}", "{}"], "frame": "K{i}", "inertia": [["{a}", "{d}", "0"], ["{d}", "{b}", "{e}"], ["0", "{e}", "{c}"]]}}"#,
                    joint[0], joint[1], joint[2]
                ));
                moments.push(format!(
                    r#"{{"moment": ["0.3*{q}_dot", "0", "-0.2"], "body": "{name}", "components": "body"}}"#
                ));
            }
        }
        params.push((format!("k{i}"), rng.uniform(0.0, 5.0)));
        params.push((format!("c{i}"), rng.uniform(0.0, 0.5)));
        potential.push(format!(r#""1/2*k{i}*{q}^2""#));
        dissipation.push(format!(r#""1/2*c{i}*{q}_dot^2""#));
        if rng.uniform(0.0, 1.0) < 0.5 {
            forces.push(format!(r#"{{"force": ["0.5*cos({q})", "0", "0.2*{q}_dot"], "body": "{name}"}}"#));
        }
        i += 1;
    }
    let p: Vec<String> = params.iter().map(|(n, v)| format!(r#""{n}": {v}"#)).collect();
    let point: Vec<String> = coords.iter().map(|q| format!(r#""{q}": "0""#)).collect();
    let cs: Vec<String> = coords.iter().map(|q| format!(r#""{q}""#)).collect();
    format!(
        r#"{{"name": "random_{id}", "coordinates": [{}], "parameters": {{{}}}, "frames": {{{}}}, "bodies": [{}],
        "gravity": ["0", "0", "-g"], "potential": [{}], "dissipation": [{}], "forces": [{}], "moments": [{}],
        "linearize": {{"point": {{{}}}}}}}"#,
        cs.join(", "),
        p.join(", "),
        frames.join(", "),
        bodies.join(", "),
        potential.join(", "),
        dissipation.join(", "),
        forces.join(", "),
        moments.join(", "),
        point.join(", ")
    )
}

fn mass(env: &Env, m: &[Vec<Atom>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m.len(), |i, j| env.num(&m[i][j]))
}

fn vector(env: &Env, v: &[Atom]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| env.num(x)))
}

fn check(m: &Model) {
    let name = m.name.clone();
    let k = kinematics::derive(m);
    let e = energy::derive(m, &k);
    let eom = lagrange::derive(m, &k, &e);
    let proj = lagrange::project(m, &k, &e);
    let book = lagrange_from_t(&k, &e);
    let s = &k.symbols;
    let qd = s.qd_atoms();
    let pt: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.kinetic, v)).collect();
    let jacobi = dot(&qd, &pt) - &e.kinetic + &e.potential;
    let de = s.dt(&jacobi);
    let dd: Vec<Atom> = s.qd.iter().map(|v| cas::d(&e.dissipation, v)).collect();
    let power = dot(&eom.q, &qd) - dot(&qd, &dd) - cas::d(&(&e.kinetic - &e.potential), &s.t);
    let mut rng = Rng::new(99);
    for _ in 0..5 {
        let mut env = random_state(m, &mut rng);
        let mm = mass(&env, &eom.mass_matrix);
        assert!((&mm - mm.transpose()).amax() <= 1e-12 * mm.amax(), "{name}: M symmetric");
        assert!(mm.clone().cholesky().is_some(), "{name}: M positive definite\n{mm}");
        let mp = mass(&env, &proj.mass_matrix);
        assert!((&mm - &mp).amax() <= 1e-12 * mm.amax().max(1.0), "{name}: M Lagrange = projection");
        let (hl, hp) = (vector(&env, &eom.h), vector(&env, &proj.h));
        assert!((&hl - &hp).amax() <= 1e-11 * hl.amax().max(1.0), "{name}: h Lagrange = projection\n{hl}\n{hp}");
        let (mb, hb) = (mass(&env, &book.mass_matrix), vector(&env, &book.h));
        assert!((&mm - &mb).amax() <= 1e-12 * mm.amax().max(1.0), "{name}: M = ∂²T/∂q̇²");
        assert!((&hl - &hb).amax() <= 1e-11 * hl.amax().max(1.0), "{name}: h = textbook Lagrange\n{hl}\n{hb}");
        let qdd = mm.lu().solve(&(vector(&env, &eom.q) - hl)).unwrap();
        for (q, a) in m.coordinates.iter().zip(qdd.iter()) {
            env.set(&Model::acceleration(q), *a);
        }
        assert_close(env.num(&de), env.num(&power), 1e-9, &format!("{name}: energy balance"));
    }
    // The linear model against finite differences of Φ = M q̈ + h − Q at the reference 0.
    let d = eomgen::derive(m.clone(), &Options::default(), &mut |_| {}).unwrap();
    let l = d.linearized.as_ref().unwrap();
    let env = Env::defaults(m);
    let phi = |env: &Env| -> DVector<f64> {
        let mm = mass(env, &eom.mass_matrix);
        let qdd =
            DVector::from_iterator(m.dof(), m.coordinates.iter().map(|q| env.get(&Model::acceleration(q)).unwrap()));
        mm * qdd + vector(env, &eom.h) - vector(env, &eom.q)
    };
    let h = 1e-6;
    for (j, q) in m.coordinates.iter().enumerate() {
        for (var, mat) in [(q.clone(), [&l.k, &l.n]), (Model::velocity(q), [&l.c, &l.g])] {
            let (mut a, mut b) = (env.clone(), env.clone());
            a.set(&var, h);
            b.set(&var, -h);
            let fd = (phi(&a) - phi(&b)) / (2.0 * h);
            for i in 0..m.dof() {
                let lin = env.num(&mat[0][i][j]) + env.num(&mat[1][i][j]);
                assert_close(lin, fd[i], 1e-6, &format!("{name}: linear [{i}][{j}] in {var}"));
            }
        }
    }
}

#[test]
fn random_mechanisms_satisfy_the_mechanics() {
    let mut rng = Rng::new(2024);
    for id in 0..MECHANISMS {
        let json = mechanism(&mut rng, id);
        let m = eomgen::model::from_str(&json).unwrap_or_else(|e| panic!("{e}\n{json}"));
        check(&m);
    }
}

#[test]
#[ignore]
fn print_mechanism() {
    let mut rng = Rng::new(2024);
    for id in 0..3 {
        println!("{}", mechanism(&mut rng, id));
    }
}
