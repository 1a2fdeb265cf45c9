//! Writes scalable eomgen/1 models: `cargo run --example generate -- pendulum 20 out.json`
//! or `... spatial 3 out.json`, `... stewart 1 out.json` (the Gough–Stewart platform; N is ignored).
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (kind, n, out) = match args.as_slice() {
        [k, n, o] => (k.as_str(), n.parse::<usize>().unwrap_or(0), o),
        _ => {
            eprintln!("usage: generate (pendulum|spatial|closed|arm|stewart) N OUT.json");
            std::process::exit(2);
        }
    };
    let text = match (kind, n) {
        (_, 0) => {
            eprintln!("N must be a positive integer");
            std::process::exit(2);
        }
        ("pendulum", n) => eomgen::generators::planar_pendulum(n),
        ("spatial", n) => eomgen::generators::spatial_chain(n),
        ("closed", n) if n >= 4 && n % 2 == 0 => eomgen::generators::closed_spatial_chain(n),
        ("arm", n) => eomgen::generators::arm(n),
        ("stewart", _) => eomgen::generators::stewart(),
        _ => {
            eprintln!("unknown model kind `{kind}`: use `pendulum`, `spatial`, `closed` (N even, at least 4), `arm` or `stewart`");
            std::process::exit(2);
        }
    };
    std::fs::write(out, text).unwrap_or_else(|e| {
        eprintln!("cannot write `{out}`: {e}");
        std::process::exit(1);
    });
}
