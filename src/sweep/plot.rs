//! Pictures of a sweep, as SVG (plotters, like [`crate::plot`]) and as pgfplots figures
//! for LaTeX (like the magnification figure of [`crate::frf`]): the real and imaginary
//! parts of the poles against the parameter (stable range shaded, boundaries marked),
//! the root locus in the complex plane, and the Campbell diagram (natural frequencies
//! |λ|/2π against the parameter; with `orders`, the lines f = k·p/2π, k = 1, 2, 3, of a
//! parameter p that is a rotation speed in rad/s).

use std::f64::consts::PI;
use std::path::Path;

use plotters::prelude::*;

use super::{Kind, Sweep};
use crate::plot::{colour, err, range, svg, write, Res};

const GREEN: RGBColor = RGBColor(44, 160, 44);

/// The stable stretches of the swept range, ascending, ending at the boundaries.
pub fn stable_ranges(s: &Sweep) -> Vec<(f64, f64)> {
    let mut idx: Vec<usize> = (0..s.values.len()).collect();
    idx.sort_by(|&a, &b| s.values[a].total_cmp(&s.values[b]));
    let cut = |x0: f64, x1: f64| {
        s.boundaries
            .iter()
            .filter(|b| b.kind != Kind::CriticalDamping && b.value >= x0 && b.value <= x1)
            .map(|b| b.value)
            .next()
            .unwrap_or(0.5 * (x0 + x1))
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    for w in idx.windows(2) {
        let (i, j) = (w[0], w[1]);
        let (x0, x1) = (s.values[i], s.values[j]);
        let seg = match (s.stable[i], s.stable[j]) {
            (true, true) => (x0, x1),
            (true, false) => (x0, cut(x0, x1)),
            (false, true) => (cut(x0, x1), x1),
            (false, false) => continue,
        };
        match out.last_mut() {
            Some(last) if last.1 == seg.0 => last.1 = seg.1,
            _ => out.push(seg),
        }
    }
    out
}

fn kind_colour(k: Kind) -> RGBColor {
    match k {
        Kind::Divergence => RGBColor(214, 39, 40),
        Kind::Flutter => RGBColor(255, 127, 14),
        Kind::CriticalDamping => RGBColor(110, 110, 110),
    }
}

/// One curve per branch: `value(b, i)` over the swept values.
type Curve<'a> = &'a dyn Fn(usize, usize) -> f64;

fn against_parameter(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    s: &Sweep,
    caption: String,
    y_desc: &str,
    curve: Curve,
    orders: bool,
) -> Res<()> {
    let n = s.branches.len();
    let ys = (0..n).flat_map(|b| (0..s.values.len()).map(move |i| (b, i))).map(|(b, i)| curve(b, i));
    let (x0, x1) = range(s.values.iter().copied());
    let (y0, y1) = range(ys.chain([0.0]));
    let mut c = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    c.configure_mesh().x_desc(format!("parameter {}", s.parameter)).y_desc(y_desc).draw().map_err(err)?;
    let ranges = stable_ranges(s);
    let shaded = c
        .draw_series(ranges.iter().map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], GREEN.mix(0.12).filled())))
        .map_err(err)?;
    if !ranges.is_empty() {
        shaded
            .label("stable (no pole with Re λ > 0)")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], GREEN.mix(0.3).filled()));
    }
    if orders {
        for k in 1..=3 {
            let k = f64::from(k);
            let pts: Vec<(f64, f64)> =
                s.values.iter().map(|&p| (p, k * p / (2.0 * PI))).filter(|p| p.1 <= y1).collect();
            c.draw_series(LineSeries::new(pts, BLACK.mix(0.5).stroke_width(1)))
                .map_err(err)?
                .label(format!("f = {k}·{}/2π", s.parameter))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], BLACK.mix(0.5).stroke_width(1)));
        }
    }
    for b in 0..n {
        let col = colour(b);
        // Break the curve where it has no value (NaN: e.g. no frequency of a real pole).
        let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for i in 0..s.values.len() {
            let y = curve(b, i);
            if y.is_finite() {
                pieces.last_mut().expect("one piece at least").push((s.values[i], y));
            } else if !pieces.last().expect("one piece at least").is_empty() {
                pieces.push(Vec::new());
            }
        }
        for (k, piece) in pieces.into_iter().filter(|p| !p.is_empty()).enumerate() {
            let series = c.draw_series(LineSeries::new(piece, col.stroke_width(2))).map_err(err)?;
            if k == 0 && n <= 8 {
                series
                    .label(format!("branch {}", b + 1))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], col.stroke_width(2)));
            }
        }
    }
    for bd in &s.boundaries {
        let col = kind_colour(bd.kind);
        c.draw_series(LineSeries::new([(bd.value, y0), (bd.value, y1)], col.stroke_width(2))).map_err(err)?;
        let at = format!("{:.6}", bd.value);
        let at = if at.trim_start_matches('-').trim_matches(|c| c == '0' || c == '.').is_empty() {
            "0".to_string()
        } else {
            at
        };
        c.draw_series([Text::new(
            format!("{} {at}", bd.kind.name()),
            (bd.value, y1),
            ("sans-serif", 13).into_font().color(&col),
        )])
        .map_err(err)?;
    }
    c.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
    Ok(())
}

/// Re λ and Im λ of every branch against the parameter.
pub fn poles_svg(s: &Sweep, title: &str) -> Res<String> {
    svg(820, 760, |root| {
        let (top, bottom) = root.split_vertically(380);
        let re = |b: usize, i: usize| s.branches[b][i].re;
        let im = |b: usize, i: usize| s.branches[b][i].im;
        against_parameter(&top, s, format!("{title}: real parts of the poles"), "Re λ / (1/s)", &re, false)?;
        against_parameter(&bottom, s, format!("{title}: imaginary parts of the poles"), "Im λ / (rad/s)", &im, false)
    })
}

/// The Campbell diagram: |λ|/2π of each branch with Im λ > 0.
pub fn campbell_svg(s: &Sweep, title: &str, orders: bool) -> Res<String> {
    svg(820, 540, |root| {
        let f = |b: usize, i: usize| {
            let p = s.branches[b][i];
            if p.im > 0.0 {
                p.re.hypot(p.im) / (2.0 * PI)
            } else {
                f64::NAN
            }
        };
        against_parameter(root, s, format!("{title}: Campbell diagram"), "natural frequency |λ|/2π / Hz", &f, orders)
    })
}

/// The root locus: each branch in the complex plane, its start (circle) and end (cross).
pub fn root_locus_svg(s: &Sweep, title: &str) -> Res<String> {
    svg(720, 600, |root| {
        let all = || s.branches.iter().flatten();
        let (x0, x1) = range(all().map(|p| p.re).chain([0.0]));
        let (y0, y1) = range(all().map(|p| p.im).chain([0.0]));
        let mut c = ChartBuilder::on(root)
            .caption(format!("{title}: root locus over {}", s.parameter), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        c.configure_mesh().x_desc("Re λ / (1/s)").y_desc("Im λ / (rad/s)").draw().map_err(err)?;
        if x0 < 0.0 {
            c.draw_series([Rectangle::new([(x0, y0), (0.0, y1)], GREEN.mix(0.12).filled())])
                .map_err(err)?
                .label("stable region (Re λ < 0)")
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], GREEN.mix(0.3).filled()));
        }
        c.draw_series(LineSeries::new([(0.0, y0), (0.0, y1)], BLACK.stroke_width(1))).map_err(err)?;
        let last = s.values.len() - 1;
        let (first_value, last_value) = (s.values[0], s.values[last]);
        for (b, branch) in s.branches.iter().enumerate() {
            let col = colour(b);
            c.draw_series(LineSeries::new(branch.iter().map(|p| (p.re, p.im)), col.stroke_width(2))).map_err(err)?;
            c.draw_series([Circle::new((branch[0].re, branch[0].im), 4, col.filled())]).map_err(err)?;
            c.draw_series([Cross::new((branch[last].re, branch[last].im), 5, col.stroke_width(2))]).map_err(err)?;
        }
        c.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(err)?
            .label(format!("{} = {first_value}", s.parameter))
            .legend(|(x, y)| Circle::new((x + 7, y), 4, BLACK.filled()));
        c.draw_series(std::iter::empty::<Cross<(f64, f64), i32>>())
            .map_err(err)?
            .label(format!("{} = {last_value}", s.parameter))
            .legend(|(x, y)| Cross::new((x + 7, y), 5, BLACK.stroke_width(2)));
        for bd in s.boundaries.iter().filter(|b| b.kind != Kind::CriticalDamping) {
            let col = kind_colour(bd.kind);
            for im in [bd.pole.im, -bd.pole.im] {
                c.draw_series([TriangleMarker::new((bd.pole.re, im), 7, col.filled())]).map_err(err)?;
            }
        }
        c.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
        Ok(())
    })
}

/// `--plots DIR`: sweep_poles.svg, root_locus.svg, campbell.svg.
pub fn write_svgs(dir: &Path, s: &Sweep, title: &str, orders: bool) -> Res<()> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create the plot directory `{}`: {e}", dir.display()))?;
    write(dir, "sweep_poles.svg", &poles_svg(s, title)?)?;
    write(dir, "root_locus.svg", &root_locus_svg(s, title)?)?;
    write(dir, "campbell.svg", &campbell_svg(s, title, orders)?)
}

/// Escapes a name for text mode.
fn tex_text(s: &str) -> String {
    s.replace('\\', "\\textbackslash{}").replace('_', "\\_").replace('&', "\\&").replace('%', "\\%").replace('#', "\\#")
}

fn pgf_axis(s: &Sweep, ylabel: &str, curve: Curve, orders: bool) -> String {
    let p = tex_text(&s.parameter);
    let n = s.branches.len();
    let ys: Vec<f64> =
        (0..n).flat_map(|b| (0..s.values.len()).map(move |i| curve(b, i))).filter(|y| y.is_finite()).collect();
    let (y0, y1) = range(ys.into_iter().chain([0.0]));
    let (x0, x1) = range(s.values.iter().copied());
    let mut t = format!(
        "\\begin{{tikzpicture}}\n\\begin{{axis}}[width=0.9\\textwidth, height=0.45\\textwidth, grid=major,\n  xlabel={{parameter \\texttt{{{p}}}}}, ylabel={{{ylabel}}},\n  xmin={x0:.6e}, xmax={x1:.6e}, ymin={y0:.6e}, ymax={y1:.6e}, unbounded coords=jump, cycle list name=color list]\n"
    );
    for (a, b) in stable_ranges(s) {
        t.push_str(&format!("\\fill[green!15] (axis cs:{a:.9e},{y0:.6e}) rectangle (axis cs:{b:.9e},{y1:.6e});\n"));
    }
    if orders {
        for k in 1..=3 {
            t.push_str(&format!(
                "\\addplot[gray, thin, domain={x0:.6e}:{x1:.6e}, samples=2, forget plot] {{{k}*x/(2*pi)}};\n"
            ));
        }
    }
    for b in 0..n {
        t.push_str("\\addplot+[no marks, thick, forget plot] coordinates {\n");
        for (i, x) in s.values.iter().enumerate() {
            let y = curve(b, i);
            if y.is_finite() {
                t.push_str(&format!("  ({x:.9e}, {y:.9e})\n"));
            } else {
                t.push_str(&format!("  ({x:.9e}, nan)\n"));
            }
        }
        t.push_str("};\n");
    }
    for bd in &s.boundaries {
        let col = match bd.kind {
            Kind::Divergence => "red",
            Kind::Flutter => "orange",
            Kind::CriticalDamping => "gray",
        };
        t.push_str(&format!(
            "\\draw[{col}, thick] (axis cs:{v:.12e},{y0:.6e}) -- (axis cs:{v:.12e},{y1:.6e});\n",
            v = bd.value
        ));
    }
    t.push_str("\\end{axis}\n\\end{tikzpicture}\n");
    t
}

/// The pgfplots figures: Re λ and Im λ against the parameter, the root locus, the
/// Campbell diagram.
pub fn latex_figures(s: &Sweep, orders: bool) -> String {
    let p = tex_text(&s.parameter);
    let re = |b: usize, i: usize| s.branches[b][i].re;
    let im = |b: usize, i: usize| s.branches[b][i].im;
    let f = |b: usize, i: usize| {
        let x = s.branches[b][i];
        if x.im > 0.0 {
            x.re.hypot(x.im) / (2.0 * PI)
        } else {
            f64::NAN
        }
    };
    let marks: Vec<String> =
        s.boundaries.iter().map(|b| format!("\\texttt{{{}}} at {:.10}", tex_text(b.kind.name()), b.value)).collect();
    let mut t = String::new();
    t.push_str("\\begin{figure}[htbp]\n\\centering\n");
    t.push_str(&pgf_axis(s, "$\\mathrm{Re}\\,\\lambda$ / (1/s)", &re, false));
    t.push('\n');
    t.push_str(&pgf_axis(s, "$\\mathrm{Im}\\,\\lambda$ / (rad/s)", &im, false));
    t.push_str(&format!(
        "\\caption{{Poles of the linear model against \\texttt{{{p}}}; stable range shaded{}.}}\n\\end{{figure}}\n\n",
        if marks.is_empty() { String::new() } else { format!("; {}", marks.join(", ")) }
    ));
    // Root locus.
    let (x0, x1) = range(s.branches.iter().flatten().map(|q| q.re).chain([0.0]));
    let (y0, y1) = range(s.branches.iter().flatten().map(|q| q.im).chain([0.0]));
    t.push_str("\\begin{figure}[htbp]\n\\centering\n\\begin{tikzpicture}\n");
    t.push_str(&format!(
        "\\begin{{axis}}[width=0.7\\textwidth, height=0.6\\textwidth, grid=major, xlabel={{$\\mathrm{{Re}}\\,\\lambda$ / (1/s)}}, ylabel={{$\\mathrm{{Im}}\\,\\lambda$ / (rad/s)}},\n  xmin={x0:.6e}, xmax={x1:.6e}, ymin={y0:.6e}, ymax={y1:.6e}, cycle list name=color list]\n"
    ));
    if x0 < 0.0 {
        t.push_str(&format!("\\fill[green!15] (axis cs:{x0:.6e},{y0:.6e}) rectangle (axis cs:0,{y1:.6e});\n"));
    }
    for b in &s.branches {
        t.push_str("\\addplot+[no marks, thick, forget plot] coordinates {\n");
        for q in b {
            t.push_str(&format!("  ({:.9e}, {:.9e})\n", q.re, q.im));
        }
        t.push_str("};\n");
    }
    let ends = |k: usize| {
        s.branches.iter().map(|b| format!("({:.9e}, {:.9e})", b[k].re, b[k].im)).collect::<Vec<_>>().join(" ")
    };
    t.push_str(&format!("\\addplot[only marks, mark=*, mark size=1.5pt] coordinates {{{}}};\n", ends(0)));
    t.push_str(&format!(
        "\\addplot[only marks, mark=x, mark size=3pt] coordinates {{{}}};\n",
        ends(s.values.len() - 1)
    ));
    t.push_str("\\end{axis}\n\\end{tikzpicture}\n");
    t.push_str(&format!(
        "\\caption{{Root locus over \\texttt{{{p}}} from {} (dots) to {} (crosses); the stable half-plane shaded.}}\n\\end{{figure}}\n\n",
        s.values[0],
        s.values[s.values.len() - 1]
    ));
    // Campbell diagram.
    t.push_str("\\begin{figure}[htbp]\n\\centering\n");
    t.push_str(&pgf_axis(s, "natural frequency $|\\lambda|/2\\pi$ / Hz", &f, orders));
    t.push_str(&format!(
        "\\caption{{Campbell diagram: natural frequencies against \\texttt{{{p}}}{}.}}\n\\end{{figure}}\n",
        if orders { format!(", with the lines $f = k\\,\\texttt{{{p}}}/2\\pi$, $k = 1, 2, 3$") } else { String::new() }
    ));
    t
}

/// A complete LaTeX document with [`latex_figures`].
pub fn latex_document(s: &Sweep, model: &str, orders: bool) -> String {
    format!(
        "\\documentclass{{article}}\n\\usepackage[margin=2cm]{{geometry}}\n\\usepackage{{pgfplots}}\n\\pgfplotsset{{compat=1.16}}\n\n\\begin{{document}}\n\\section*{{Sweep of \\texttt{{{}}}: model \\texttt{{{}}}}}\n\n{}\\end{{document}}\n",
        tex_text(&s.parameter),
        tex_text(model),
        latex_figures(s, orders)
    )
}
