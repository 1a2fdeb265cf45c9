//! [`eomgen::Generator`] against the command line: for each option and each output, the
//! builder writes the file that `eomgen derive` writes, byte for byte.
//!
//! A restricted Symbolica instance allows one process per user, and this process holds
//! it from its first Symbolica call on. So this binary has one test, which runs every
//! CLI child first and only then the builder in-process.

use std::path::{Path, PathBuf};
use std::process::Command;

use eomgen::{Form, Generator, Method};

/// One output with one set of options, as CLI flags and as builder calls.
struct Case {
    model: PathBuf,
    /// `json`, `rust` or `latex`.
    emit: &'static str,
    flags: &'static [&'static str],
    builder: fn(Generator) -> Generator,
    /// The model given to the builder in memory rather than as a file.
    in_memory: bool,
}

fn case(model: &Path, emit: &'static str, flags: &'static [&'static str], builder: fn(Generator) -> Generator) -> Case {
    Case { model: model.to_path_buf(), emit, flags, builder, in_memory: false }
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eomgen-generator-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cli(c: &Case, out: &Path) -> Vec<u8> {
    let o = Command::new(env!("CARGO_BIN_EXE_eomgen"))
        .arg("derive")
        .arg(&c.model)
        .args(["--emit", c.emit, "-o"])
        .arg(out)
        .args(c.flags)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "eomgen derive {} {}: {}",
        c.emit,
        c.flags.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read(out).unwrap()
}

fn builder(c: &Case, dir: &Path) -> Vec<u8> {
    let g = match c.in_memory {
        true => Generator::new(eomgen::load(&c.model).unwrap()),
        false => Generator::new(c.model.as_path()),
    };
    let g = (c.builder)(g);
    let path = match c.emit {
        "json" => g.emit_json(dir),
        "rust" => g.emit_rust(dir),
        _ => g.emit_latex(dir),
    }
    .unwrap_or_else(|e| panic!("{}: {e}", c.model.display()));
    let ext = match c.emit {
        "json" => "json",
        "rust" => "rs",
        _ => "tex",
    };
    assert_eq!(path.extension().unwrap(), ext);
    std::fs::read(path).unwrap()
}

fn cases(spatial: &Path) -> Vec<Case> {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    let dp = examples.join("double_pendulum.json");
    let roll = examples.join("rotating_roll.json");
    let mut all = Vec::new();
    for emit in ["json", "rust", "latex"] {
        all.push(case(&dp, emit, &[], |g| g));
        all.push(Case { in_memory: true, ..case(&dp, emit, &[], |g| g) });
        all.push(case(&roll, emit, &[], |g| g));
        all.push(case(&roll, emit, &["--form", "intermediates"], |g| g.form(Form::Intermediates)));
        all.push(case(spatial, emit, &[], |g| g));
        all.push(case(spatial, emit, &["--form", "expanded"], |g| g.form(Form::Expanded)));
    }
    // The projection's M and h are the same expressions as Lagrange's for most examples;
    // the cuboid's are printed differently.
    let cuboid = examples.join("cuboid_cardan.json");
    for emit in ["json", "rust", "latex"] {
        all.push(case(&cuboid, emit, &[], |g| g));
        all.push(case(&cuboid, emit, &["--method", "projection"], |g| g.method(Method::Projection)));
    }
    all.push(case(&dp, "json", &["--dt", "0.01"], |g| g.dt(0.01)));
    all.push(case(&dp, "latex", &["--standalone"], |g| g.standalone(true)));
    all.push(case(&dp, "latex", &["--kinematics"], |g| g.kinematics(true)));
    all.push(case(spatial, "latex", &["--kinematics", "--standalone"], |g| g.kinematics(true).standalone(true)));
    all
}

#[test]
fn every_option_of_the_builder_writes_the_cli_output() {
    let dir = temp_dir("cli");
    // A chain with 4 elementary rotations to rod 2: `auto` derives it on intermediates.
    let spatial = dir.join("spatial_chain_2.json");
    std::fs::write(&spatial, eomgen::generators::spatial_chain(2)).unwrap();
    let cases = cases(&spatial);

    // Every child first: from its first Symbolica call on, this process holds the
    // restricted instance's one allowance.
    let expected: Vec<Vec<u8>> = cases.iter().enumerate().map(|(i, c)| cli(c, &dir.join(format!("cli-{i}")))).collect();
    let plain = |model: &Path, emit: &str| {
        let i = cases.iter().position(|c| c.model == model && c.emit == emit && c.flags.is_empty()).unwrap();
        &expected[i]
    };
    for (c, e) in cases.iter().zip(&expected) {
        assert!(
            c.flags.is_empty() || e != plain(&c.model, c.emit),
            "{} {}: the option does not change the output, so it tests nothing",
            c.emit,
            c.flags.join(" ")
        );
    }

    for (i, (c, e)) in cases.iter().zip(&expected).enumerate() {
        let out = dir.join(format!("builder-{i}"));
        std::fs::create_dir_all(&out).unwrap();
        let got = builder(c, &out);
        assert!(
            &got == e,
            "{} --emit {} {}{}: the builder's output differs from the CLI's",
            c.model.display(),
            c.emit,
            c.flags.join(" "),
            if c.in_memory { " (model in memory)" } else { "" }
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
