//! PNG plots with plotters: labelled axes, SI units.

use plotters::prelude::*;
use rotor_analysis::fault_lines::FaultLine;
use rotor_analysis::modes::{CampbellPoint, CriticalSpeed, Whirl};
use rotor_analysis::spectrum::{amplitude_spectrum, Spectrum, Window};
use rotor_model::config::DefectLocation;
use rotor_model::coord;
use rotor_model::frequencies::CharacteristicFrequencies;
use rotor_model::sim::Observation;
use rotor_session::sweep::{Direction, SweepPoint};
use std::error::Error;
use std::path::Path;

type PlotResult = Result<(), Box<dyn Error>>;

/// Disc-centre time histories kept for plotting.
#[derive(Default)]
pub struct History {
    t: Vec<f64>,
    x1: Vec<f64>,
    y1: Vec<f64>,
    x2: Vec<f64>,
    y2: Vec<f64>,
}

impl History {
    /// Keep one sample.
    pub fn push(&mut self, o: &Observation) {
        self.t.push(o.time);
        self.x1.push(o.state[coord::X1]);
        self.y1.push(o.state[coord::Y1]);
        self.x2.push(o.state[coord::X2]);
        self.y2.push(o.state[coord::Y2]);
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-12);
    (lo - pad, hi + pad)
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>;

/// Tick labels and axis descriptions, readable on a 1400-pixel figure.
const TICK_FONT: (&str, u32) = ("sans-serif", 15);
const AXIS_FONT: (&str, u32) = ("sans-serif", 17);

/// A chart with the common caption, margin and label areas.
fn chart_on<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    font: u32,
) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.caption(caption, ("sans-serif", font))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75);
    b
}

/// A legend swatch: a short line in the series' colour.
fn swatch<C: Color + Copy>(color: C) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color)
}

/// The legend box, the same on every chart.
fn draw_legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, CT>,
) -> PlotResult {
    draw_legend_at(chart, SeriesLabelPosition::MiddleRight)
}

/// The legend box where the chart's data leaves room for it.
fn draw_legend_at<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, CT>,
    position: SeriesLabelPosition,
) -> PlotResult {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(TICK_FONT)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Amplitude–frequency curves: LP and HP panels, up and down sweeps.
/// Amplitude–frequency curves, with the linearised critical speeds
/// (`critical`) as vertical lines and the points that did not settle within
/// the sweep's limit as hollow circles.
pub fn sweep(
    path: &Path,
    points: &[SweepPoint],
    title: &str,
    critical: &[CriticalSpeed],
) -> PlotResult {
    let root = BitMapBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 1));
    let (w_lo, w_hi) = range(points.iter().map(|p| p.omega1));
    for (panel, (name, pick)) in panels.iter().zip([
        (
            "LP disc",
            (|p: &SweepPoint| p.amp_lp) as fn(&SweepPoint) -> f64,
        ),
        ("HP disc", |p: &SweepPoint| p.amp_hp),
    ]) {
        let (_, a_hi) = range(points.iter().map(|p| pick(p) * 1e6));
        let mut chart = chart_on(panel, &format!("{title}: {name} RMS amplitude"), 24)
            .build_cartesian_2d(w_lo..w_hi, 0.0..a_hi)?;
        chart
            .configure_mesh()
            .label_style(TICK_FONT)
            .axis_desc_style(AXIS_FONT)
            .x_desc("LP speed ω1 (rad/s)")
            .y_desc("amplitude (µm)")
            .draw()?;
        for (direction, color) in [(Direction::Up, BLUE), (Direction::Down, RED)] {
            let series: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.direction == direction)
                .map(|p| (p.omega1, pick(p) * 1e6))
                .collect();
            if series.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(series, color.stroke_width(2)))?
                .label(format!("{} sweep", direction.name()))
                .legend(swatch(color));
        }
        let unsettled: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| !p.settled)
            .map(|p| (p.omega1, pick(p) * 1e6))
            .collect();
        if !unsettled.is_empty() {
            chart
                .draw_series(
                    unsettled
                        .into_iter()
                        .map(|p| Circle::new(p, 5, BLACK.stroke_width(2))),
                )?
                .label("did not settle")
                .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.stroke_width(2)));
        }
        let mark = RGBColor(200, 120, 0);
        for (i, c) in critical.iter().enumerate() {
            let line = chart.draw_series(LineSeries::new(
                [(c.lp_speed, 0.0), (c.lp_speed, a_hi)],
                mark.stroke_width(1),
            ))?;
            if i == 0 {
                line.label("critical speed (linearised, static bearing)")
                    .legend(swatch(mark));
            }
            chart.draw_series([Text::new(
                format!("1×{} {:.0}", c.excitation.to_uppercase(), c.lp_speed),
                (c.lp_speed, a_hi * (0.97 - 0.06 * (i % 2) as f64)),
                ("sans-serif", 16).into_font().color(&mark),
            )])?;
        }
        // a sweep is low between its resonances: the legend goes there
        draw_legend_at(&mut chart, SeriesLabelPosition::UpperMiddle)?;
    }
    root.present()?;
    Ok(())
}

fn spectrum_panel(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    s: &Spectrum,
    name: &str,
    lines: &[(String, f64)],
) -> PlotResult {
    let f_max = lines.iter().map(|l| l.1).fold(0.0, f64::max) * 1.3;
    let f_max = f_max.max(50.0);
    let visible: Vec<(f64, f64)> = s
        .freqs_hz
        .iter()
        .zip(&s.amplitude)
        .filter(|(f, _)| **f <= f_max && **f > 0.0)
        .map(|(f, a)| (*f, (a * 1e6).max(1e-6)))
        .collect();
    // Headroom above the highest line (1.5 decades): the markers stand
    // there as ticks, and the legend, so that neither hides a peak.
    let peak = visible.iter().map(|v| v.1).fold(1e-6, f64::max);
    let a_max = peak * 30.0;
    let mut chart = chart_on(area, &format!("{name} x spectrum"), 20)
        .build_cartesian_2d(0.0..f_max, (peak * 1e-4..a_max).log_scale())?;
    chart
        .configure_mesh()
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .x_desc("frequency (Hz)")
        .y_desc("amplitude (µm)")
        .draw()?;
    chart.draw_series(LineSeries::new(visible, BLUE))?;
    for (i, (label, f)) in lines.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                vec![(*f, peak * 1.5), (*f, peak * 6.0)],
                color.stroke_width(2),
            ))?
            .label(label.clone())
            .legend(swatch(color));
    }
    draw_legend_at(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

/// LP revolutions drawn in the orbit panel (the last ones of the record):
/// enough to see the orbit's shape, few enough to tell one from another.
const ORBIT_REVOLUTIONS: f64 = 5.0;

/// Time histories, orbits and spectra with the characteristic lines marked;
/// `switched_at`: when the dampers were switched on (s), marked.
pub fn simulation(
    path: &Path,
    h: &History,
    sample_rate: f64,
    f: &CharacteristicFrequencies,
    defect: bool,
    switched_at: Option<f64>,
) -> PlotResult {
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 2));
    if h.t.len() < 2 {
        return Err("fewer than two samples to plot".into());
    }

    // Time histories in the run's own time (as the CSV): the whole record
    // around a damper switch, else its first 0.1 s (the waveform visible).
    let t0 = h.t[0];
    let shown = if switched_at.is_some() {
        h.t.len()
    } else {
        h.t.iter()
            .take_while(|t| **t - t0 <= 0.1)
            .count()
            .clamp(2, h.t.len())
    };
    let t1 = h.t[shown - 1];
    let (y_lo, y_hi) = range(h.x1[..shown].iter().chain(&h.x2[..shown]).map(|v| v * 1e6));
    // Headroom above the traces for the legend.
    let y_hi = y_hi + 0.45 * (y_hi - y_lo);
    let mut chart =
        chart_on(&panels[0], "disc centres, x", 20).build_cartesian_2d(t0..t1, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .x_desc("time (s)")
        .y_desc("x (µm)")
        .draw()?;
    for (name, series, color) in [("x1 (LP)", &h.x1, BLUE), ("x2 (HP)", &h.x2, RED)] {
        chart
            .draw_series(LineSeries::new(
                h.t[..shown]
                    .iter()
                    .zip(&series[..shown])
                    .map(|(t, v)| (*t, v * 1e6)),
                color,
            ))?
            .label(name)
            .legend(swatch(color));
    }
    if let Some(ts) = switched_at.filter(|ts| (t0..=t1).contains(ts)) {
        let green = RGBColor(0, 140, 0);
        chart
            .draw_series(LineSeries::new(
                [(ts, y_lo), (ts, y_hi)],
                green.stroke_width(2),
            ))?
            .label(format!("dampers on at {ts:.3} s"))
            .legend(swatch(green));
    }
    draw_legend_at(&mut chart, SeriesLabelPosition::UpperRight)?;

    // Orbits: the last few LP revolutions, on equal axes (a circle looks
    // round).
    let per_rev = if f.lp_hz > 0.0 {
        (ORBIT_REVOLUTIONS * sample_rate / f.lp_hz).ceil() as usize
    } else {
        h.t.len()
    };
    let from = h.t.len().saturating_sub(per_rev.max(2));
    let (x_lo, x_hi) = range(h.x1[from..].iter().chain(&h.x2[from..]).map(|v| v * 1e6));
    let (y_lo, y_hi) = range(h.y1[from..].iter().chain(&h.y2[from..]).map(|v| v * 1e6));
    let half = 0.5 * (x_hi - x_lo).max(y_hi - y_lo);
    let (cx, cy) = (0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi));
    // the panel is wider than tall: widen x so that one µm is as long on
    // both (plotting area: the panel less the label areas, margins, caption)
    let (pw, ph) = panels[1].dim_in_pixel();
    let aspect = f64::from(pw.saturating_sub(75 + 24).max(1))
        / f64::from(ph.saturating_sub(45 + 24 + 30).max(1));
    let title = format!("orbits, last {ORBIT_REVOLUTIONS} LP revolutions");
    let mut chart = chart_on(&panels[1], &title, 20).build_cartesian_2d(
        (cx - half * aspect)..(cx + half * aspect),
        (cy - half)..(cy + half),
    )?;
    chart
        .configure_mesh()
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .x_desc("x (µm)")
        .y_desc("y (µm)")
        .draw()?;
    for (name, xs, ys, color) in [("LP", &h.x1, &h.y1, BLUE), ("HP", &h.x2, &h.y2, RED)] {
        chart
            .draw_series(LineSeries::new(
                xs[from..]
                    .iter()
                    .zip(&ys[from..])
                    .map(|(x, y)| (x * 1e6, y * 1e6)),
                color,
            ))?
            .label(name)
            .legend(swatch(color));
    }
    draw_legend(&mut chart)?;

    let mut lines = vec![
        ("fL".to_string(), f.lp_hz),
        ("fH".to_string(), f.hp_hz),
        ("2fH − fL".to_string(), 2.0 * f.hp_hz - f.lp_hz),
    ];
    if defect {
        lines.push(("fi".to_string(), f.inner_defect_hz));
        lines.push(("2fi − fL".to_string(), 2.0 * f.inner_defect_hz - f.lp_hz));
        lines.push(("2fi".to_string(), 2.0 * f.inner_defect_hz));
    }
    for (panel, name, signal) in [(&panels[2], "LP", &h.x1), (&panels[3], "HP", &h.x2)] {
        let s = amplitude_spectrum(signal, sample_rate, Window::Hann)?;
        spectrum_panel(panel, &s, name, &lines)?;
    }
    root.present()?;
    Ok(())
}

/// Campbell diagram with the 1×LP and 1×HP excitation lines.
/// and the critical speeds (the crossings) marked; the frequency axis
/// spans the excitation lines and the crossings, not the stiff modes far
/// above them.
pub fn campbell(
    path: &Path,
    table: &[CampbellPoint],
    ratio: f64,
    critical: &[CriticalSpeed],
) -> PlotResult {
    let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let w_lo = table.first().map_or(0.0, |p| p.lp_speed);
    let w_hi = table.last().map_or(1.0, |p| p.lp_speed).max(w_lo + 1e-9);
    let lines_top = ratio.max(1.0) * w_hi / std::f64::consts::TAU;
    let f_top = critical
        .iter()
        .map(|c| c.frequency_hz)
        .fold(lines_top, f64::max)
        * 1.3;
    let mut chart =
        chart_on(&root, "Campbell diagram", 24).build_cartesian_2d(w_lo..w_hi, 0.0..f_top)?;
    chart
        .configure_mesh()
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .x_desc("LP speed ω1 (rad/s)")
        .y_desc("whirl frequency (Hz)")
        .draw()?;
    for (whirl, color, label) in [
        (Whirl::Forward, BLUE, "forward whirl"),
        (Whirl::Backward, RED, "backward whirl"),
    ] {
        let pts: Vec<(f64, f64)> = table
            .iter()
            .flat_map(|p| {
                p.modes
                    .iter()
                    .filter(move |m| m.whirl == whirl || m.whirl == Whirl::Planar)
                    .map(move |m| (p.lp_speed, m.frequency_hz))
            })
            // Only what the axes hold: plotters would pin the stiff modes
            // above the range to the top border, where no mode is.
            .filter(|(_, fr)| (0.0..=f_top).contains(fr))
            .collect();
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 2, color.filled())))?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
    }
    for (factor, label, color) in [(1.0, "1×LP", BLACK), (ratio, "1×HP", GREEN)] {
        chart
            .draw_series(LineSeries::new(
                [w_lo, w_hi].map(|w| (w, factor * w / std::f64::consts::TAU)),
                color.stroke_width(2),
            ))?
            .label(label)
            .legend(swatch(color));
    }
    let mark = RGBColor(200, 120, 0);
    chart
        .draw_series(critical.iter().map(|c| {
            // Crossings come in whirl pairs close together: the upper
            // circle of a pair is labelled above it, the lower below, so
            // that each label stands beside its own circle.
            let nearest = critical
                .iter()
                .filter(|o| !std::ptr::eq(*o, c))
                .min_by(|a, b| {
                    (a.lp_speed - c.lp_speed)
                        .abs()
                        .total_cmp(&(b.lp_speed - c.lp_speed).abs())
                });
            let below = nearest.is_some_and(|o| {
                (o.lp_speed - c.lp_speed).abs() < 0.1 * (w_hi - w_lo)
                    && o.frequency_hz > c.frequency_hz
            });
            let dy = if below { 12 } else { -30 };
            // Near the right border the label goes left of the circle.
            let dx = if c.lp_speed > w_hi - 0.08 * (w_hi - w_lo) {
                -95
            } else {
                -40
            };
            EmptyElement::at((c.lp_speed, c.frequency_hz))
                + Circle::new((0, 0), 7, mark.stroke_width(3))
                + Text::new(
                    format!("{:.0} rad/s", c.lp_speed),
                    (dx, dy),
                    ("sans-serif", 18).into_font().color(&mark),
                )
        }))?
        .label("critical speed (crossing)")
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, mark.stroke_width(2)));
    // below the modes, above the excitation lines at low speed: no data there
    draw_legend_at(&mut chart, SeriesLabelPosition::Coordinate(40, 420))?;
    root.present()?;
    Ok(())
}

/// Envelope spectrum with the shaft lines and the configured faults' lines
/// (each present defect's line and harmonics, by location) marked.
pub fn envelope(
    path: &Path,
    s: &Spectrum,
    f: &CharacteristicFrequencies,
    faults: &[FaultLine],
    title: &str,
) -> PlotResult {
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let highest = faults.iter().map(|l| l.kinematic_hz).fold(0.0, f64::max);
    let f_max = highest.max(f.hp_hz * 2.0).max(50.0) * 1.1;
    let visible: Vec<(f64, f64)> = s
        .freqs_hz
        .iter()
        .zip(&s.amplitude)
        .filter(|(fr, _)| **fr <= f_max)
        .map(|(fr, a)| (*fr, *a))
        .collect();
    // Headroom above the highest line: the markers stand there as ticks,
    // and the legend, so that neither hides a peak.
    let peak = visible.iter().map(|v| v.1).fold(1e-12, f64::max);
    let a_max = peak * 1.6;
    let mut chart = chart_on(&root, title, 20).build_cartesian_2d(0.0..f_max, 0.0..a_max)?;
    chart
        .configure_mesh()
        .label_style(TICK_FONT)
        .axis_desc_style(AXIS_FONT)
        .x_desc("frequency (Hz)")
        .y_desc("envelope amplitude (m/s²)")
        .draw()?;
    chart.draw_series(LineSeries::new(visible, BLUE))?;
    // The shaft lines, then each fault's line and harmonics in its
    // location's colour, fading with the harmonic.
    let mut marks = vec![
        ("fL".to_string(), f.lp_hz, BLACK.to_rgba()),
        ("fH".to_string(), f.hp_hz, BLACK.mix(0.5)),
    ];
    for line in faults {
        let base = match line.location {
            DefectLocation::Inner => RED,
            DefectLocation::Outer => RGBColor(0, 150, 0),
            DefectLocation::Roller => MAGENTA,
        };
        let alpha = [1.0, 0.6, 0.35][(line.harmonic as usize - 1).min(2)];
        marks.push((line.label.clone(), line.kinematic_hz, base.mix(alpha)));
    }
    for (label, fr, color) in marks {
        chart
            .draw_series(LineSeries::new(
                vec![(fr, peak * 1.05), (fr, peak * 1.2)],
                color.stroke_width(3),
            ))?
            .label(format!("{label} = {fr:.1} Hz"))
            .legend(swatch(color));
    }
    draw_legend_at(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}
