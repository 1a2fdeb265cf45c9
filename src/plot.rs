//! SVG pictures with plotters (its SVG backend only: the SVG text elements name a
//! font family, so no font library is needed to draw): the pole map with the
//! stability region shaded, the mode shapes, a Bode diagram of the frequency response
//! and a simulated trajectory. Every axis carries a name and a unit.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::frf::Frf;
use crate::Derivation;

pub(crate) type Res<T> = Result<T, String>;

pub(crate) fn err(e: impl std::fmt::Display) -> String {
    format!("cannot draw: {e}")
}

/// A colour per curve.
pub(crate) fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// (min, max) of finite values, widened a little (and around a single value).
pub(crate) fn range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in xs.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

pub(crate) fn svg(
    width: u32,
    height: u32,
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Res<()>,
) -> Res<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// The pole map: Re λ against Im λ, the stable half-plane Re λ < 0 shaded.
pub fn poles_svg(poles: &[(f64, f64)], title: &str) -> Res<String> {
    svg(720, 540, |root| {
        let (x0, x1) = range(poles.iter().map(|p| p.0).chain([0.0]));
        let (y0, y1) = range(poles.iter().map(|p| p.1).chain([0.0]));
        let (x0, x1) = (x0.min(-0.1 * (x1 - x0)), x1.max(0.1 * (x1 - x0)));
        let mut c = ChartBuilder::on(root)
            .caption(format!("{title}: poles"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        c.configure_mesh().x_desc("Re λ / (1/s)").y_desc("Im λ / (rad/s)").draw().map_err(err)?;
        c.draw_series([Rectangle::new([(x0, y0), (0.0, y1)], RGBColor(44, 160, 44).mix(0.12).filled())])
            .map_err(err)?
            .label("stable region (Re λ < 0)")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], RGBColor(44, 160, 44).mix(0.3).filled()));
        c.draw_series(LineSeries::new([(0.0, y0), (0.0, y1)], BLACK.stroke_width(1))).map_err(err)?;
        c.draw_series(poles.iter().map(|&(re, im)| Cross::new((re, im), 6, colour(1).stroke_width(2))))
            .map_err(err)?
            .label("pole λ")
            .legend(|(x, y)| Cross::new((x + 7, y), 5, colour(1).stroke_width(2)));
        c.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
        Ok(())
    })
}

/// Mode shapes: the components of each mass-normalised mode over the coordinates.
pub fn modes_svg(
    coordinates: &[String],
    frequencies_hz: &[f64],
    shapes: &nalgebra::DMatrix<f64>,
    title: &str,
) -> Res<String> {
    svg(720, 540, |root| {
        let n = coordinates.len();
        let (y0, y1) = range(shapes.iter().copied().chain([0.0]));
        let mut c = ChartBuilder::on(root)
            .caption(format!("{title}: mode shapes"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.25f64..(n as f64 - 0.75).max(0.75), y0..y1)
            .map_err(err)?;
        let names = coordinates.to_vec();
        c.configure_mesh()
            .x_labels(n.max(2))
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 1e-9 && k >= 0.0 && (k as usize) < names.len() {
                    names[k as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_desc("coordinate (model units)")
            .y_desc("mode shape Φ (mass-normalised, Φᵀ M Φ = 1)")
            .draw()
            .map_err(err)?;
        for j in 0..shapes.ncols() {
            let pts: Vec<(f64, f64)> = (0..n).map(|i| (i as f64, shapes[(i, j)])).collect();
            let col = colour(j);
            c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                .map_err(err)?
                .label(format!("mode {}: {:.4} Hz", j + 1, frequencies_hz.get(j).copied().unwrap_or(f64::NAN)))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], col.stroke_width(2)));
            c.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, col.filled()))).map_err(err)?;
        }
        c.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
        Ok(())
    })
}

/// The Bode diagram: |H| in dB and the phase in degrees against frequency (log axis
/// unless a frequency is 0), one curve per output and input, the peaks marked.
pub fn bode_svg(r: &Frf, title: &str) -> Res<String> {
    svg(800, 720, |root| {
        let (top, bottom) = root.split_vertically(380);
        let f = &r.frequencies_hz;
        let (fmin, fmax) = (f.first().copied().unwrap_or(1.0), f.last().copied().unwrap_or(10.0));
        let db = |m: f64| 20.0 * m.log10();
        let curves: Vec<(usize, usize)> =
            (0..r.outputs.len()).flat_map(|o| (0..r.inputs.len()).map(move |i| (o, i))).collect();
        let (m0, m1) = range(r.magnitude.iter().flatten().flatten().map(|m| db(*m)));
        let (p0, p1) = range(r.phase_deg.iter().flatten().flatten().copied());
        let label = |o: usize, i: usize| format!("{} / {}", r.outputs[o], r.inputs[i]);
        macro_rules! panel {
            ($area:expr, $x:expr, $ylo:expr, $yhi:expr, $ydesc:expr, $cap:expr, $value:expr, $marks:expr) => {{
                let mut c = ChartBuilder::on($area)
                    .caption($cap, ("sans-serif", 18))
                    .margin(10)
                    .x_label_area_size(40)
                    .y_label_area_size(65)
                    .build_cartesian_2d($x, $ylo..$yhi)
                    .map_err(err)?;
                c.configure_mesh().x_desc("frequency f / Hz").y_desc($ydesc).draw().map_err(err)?;
                for (k, &(o, i)) in curves.iter().enumerate() {
                    let col = colour(k);
                    let pts: Vec<(f64, f64)> = f
                        .iter()
                        .enumerate()
                        .map(|(n, &x)| (x, $value(o, i, n)))
                        .filter(|p: &(f64, f64)| p.1.is_finite())
                        .collect();
                    c.draw_series(LineSeries::new(pts, col.stroke_width(2)))
                        .map_err(err)?
                        .label(label(o, i))
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], col.stroke_width(2)));
                }
                if $marks {
                    c.draw_series(
                        r.peaks
                            .iter()
                            .filter(|p| p.magnitude.is_finite() && p.magnitude > 0.0)
                            .map(|p| Circle::new((p.frequency_hz, db(p.magnitude)), 5, BLACK.stroke_width(2))),
                    )
                    .map_err(err)?
                    .label("resonance (peak)")
                    .legend(|(x, y)| Circle::new((x + 7, y), 4, BLACK.stroke_width(2)));
                }
                c.configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(err)?;
            }};
        }
        let mag = |o: usize, i: usize, n: usize| db(r.magnitude[o][i][n]);
        let ph = |o: usize, i: usize, n: usize| r.phase_deg[o][i][n];
        let cap_m = format!("{title}: frequency response, magnitude");
        let cap_p = format!("{title}: frequency response, phase");
        if fmin > 0.0 {
            panel!(&top, (fmin..fmax).log_scale(), m0, m1, "|H| / dB", cap_m, mag, true);
            panel!(&bottom, (fmin..fmax).log_scale(), p0, p1, "phase arg H / deg", cap_p, ph, false);
        } else {
            panel!(&top, fmin..fmax, m0, m1, "|H| / dB", cap_m, mag, true);
            panel!(&bottom, fmin..fmax, p0, p1, "phase arg H / deg", cap_p, ph, false);
        }
        Ok(())
    })
}

/// Curves against time: `columns[k]` over `t`, named `names[k]`.
pub fn time_svg(t: &[f64], names: &[String], columns: &[Vec<f64>], title: &str) -> Res<String> {
    svg(800, 500, |root| {
        let (t0, t1) = (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0));
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
        let (y0, y1) = range(columns.iter().flatten().copied());
        let mut c = ChartBuilder::on(root)
            .caption(format!("{title}: simulated coordinates"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(err)?;
        c.configure_mesh().x_desc("time t / s").y_desc("coordinate q (model units: m or rad)").draw().map_err(err)?;
        for (k, (name, col_v)) in names.iter().zip(columns).enumerate() {
            let col = colour(k);
            let pts: Vec<(f64, f64)> =
                t.iter().copied().zip(col_v.iter().copied()).filter(|p| p.1.is_finite()).collect();
            c.draw_series(LineSeries::new(pts, col.stroke_width(2)))
                .map_err(err)?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], col.stroke_width(2)));
        }
        c.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
        Ok(())
    })
}

pub(crate) fn write(dir: &Path, name: &str, text: &str) -> Res<()> {
    let path = dir.join(name);
    crate::write::if_changed(&path, text)
        .map(|_| ())
        .map_err(|e| format!("cannot write `{}`: {e}\n  hint: check that the directory is writable", path.display()))
}

/// `--plots DIR`: poles.svg and modes.svg (when the model has a linear model), bode.svg
/// with a frequency response.
pub fn derivation_plots(dir: &Path, d: &Derivation, frf: Option<&Frf>) -> Res<()> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create the plot directory `{}`: {e}", dir.display()))?;
    let Some(n) = &d.numeric else {
        return Err(format!(
            "--plots: model `{}` has no linear model to plot\n  hint: add a `linearize` reference (or pass --point)",
            d.model.name
        ));
    };
    let name = &d.model.name;
    let poles: Vec<(f64, f64)> = n.poles.iter().map(|p| (p.re, p.im)).collect();
    write(dir, "poles.svg", &poles_svg(&poles, name)?)?;
    if let Some(md) = &n.modes {
        write(dir, "modes.svg", &modes_svg(&d.model.coordinates, &md.frequencies_hz, &md.shapes, name)?)?;
    }
    if let Some(r) = frf {
        write(dir, "bode.svg", &bode_svg(r, name)?)?;
    }
    Ok(())
}
