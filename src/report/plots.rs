//! The report's figures as SVG, drawn with `plotters`' SVG backend (text is left to the
//! browser as SVG `<text>`, so no font files are needed): hand speed with split points and
//! change points (the paper's Fig. 4 flow), the WMD heat map with the DP path (Fig. 8), the
//! timeline of matched against ground-truth sections, and a hinge or slide fitted to a hand
//! path.

use super::ReportError;
use crate::demo::{ns_to_s, Section, TimeNs};
use crate::matching::MatchedSection;
use crate::split::{Gap, Segment, SpeedProfile, SplitPoint};
use crate::task::articulation::{ArticulationFit, ModelKind};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

mod articulation;

pub use articulation::*;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Ink for text and axes.
pub const INK: RGBColor = RGBColor(34, 34, 34);
/// Secondary ink.
pub const GREY: RGBColor = RGBColor(120, 120, 120);
/// Light rules and backgrounds.
pub const LIGHT: RGBColor = RGBColor(228, 228, 228);
/// Split points.
pub const SPLIT: RGBColor = RGBColor(214, 39, 40);
/// Ground truth.
pub const TRUTH: RGBColor = RGBColor(44, 160, 44);
/// The smoothed speed and fitted models.
pub const FIT: RGBColor = RGBColor(31, 119, 180);
/// The DP path.
pub const PATH: RGBColor = RGBColor(255, 127, 14);

/// One colour per instruction (cycled).
pub const INSTRUCTION_COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of instruction `j`.
pub fn instruction_color(j: usize) -> RGBColor {
    INSTRUCTION_COLORS[j % INSTRUCTION_COLORS.len()]
}

/// The colour as CSS `#rrggbb`.
pub fn css(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn plot_err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot(e.to_string())
}

/// Draws into an SVG of `w` x `h` px on a white background.
fn svg(w: u32, h: u32, draw: impl FnOnce(&Area) -> DrawResult) -> Result<String, ReportError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        draw(&root).map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

/// A text style: `px` is the size the browser draws (plotters writes size / 1.24).
fn text(px: f64, color: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: ("sans-serif", px * 1.24).into_font(),
        color: color.to_backend_color(),
        pos: Pos::new(h, v),
    }
}

/// Cuts a label to `max` characters, ending it with an ellipsis.
pub fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        return s.to_string();
    }
    let mut out: String = s.chars().take(max.saturating_sub(1)).collect();
    out.push('…');
    out
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `n` ticks over `span`.
pub fn nice_step(span: f64, n: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    k * p
}

/// What the speed plot shows.
pub struct SpeedPlot<'a> {
    /// The speed of each hand that drove the split (raw and smoothed).
    pub profiles: &'a [SpeedProfile],
    /// The split points.
    pub splits: &'a [SplitPoint],
    /// Ground-truth change points, when known.
    pub change_points: &'a [TimeNs],
    /// Tracking gaps too long to bridge.
    pub gaps: &'a [Gap],
    /// End of the demonstration (s).
    pub t_end: f64,
}

/// Hand speed over time, raw (grey) and smoothed (blue), with the split points at its
/// minima (red) and the ground-truth change points (green, dashed).
pub fn speed_plot(p: &SpeedPlot) -> Result<String, ReportError> {
    let (w, h) = (980u32, 360u32);
    let t_end = p.t_end.max(1e-3);
    let smooth_max = p
        .profiles
        .iter()
        .flat_map(|s| s.smoothed.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    // The raw speed is noisy: scale to the smoothed speed and clip the spikes of the raw one.
    let y_max = (smooth_max * 1.3).max(0.05);
    let clip = |v: f64| if v.is_finite() { v.min(y_max) } else { 0.0 };
    svg(w, h, |root| {
        let mut chart = ChartBuilder::on(root)
            .margin_top(14)
            .margin_right(16)
            .margin_left(8)
            .x_label_area_size(40)
            .y_label_area_size(58)
            .build_cartesian_2d(0f64..t_end, 0f64..y_max)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("hand speed (m/s)")
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(LIGHT)
            .axis_desc_style(text(13.0, INK, HPos::Center, VPos::Center))
            .label_style(text(12.0, GREY, HPos::Center, VPos::Center))
            .draw()?;
        for g in p.gaps {
            let (a, b) = (ns_to_s(g.start_ns).max(0.0), ns_to_s(g.end_ns).min(t_end));
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, 0.0), (b, y_max)],
                RGBColor(255, 236, 200).filled(),
            )))?;
        }
        for (k, prof) in p.profiles.iter().enumerate() {
            let t: Vec<f64> = prof.t_ns.iter().map(|&t| ns_to_s(t)).collect();
            let raw = chart.draw_series(LineSeries::new(
                t.iter().zip(&prof.raw).map(|(&t, &v)| (t, clip(v))),
                RGBColor(190, 190, 190).stroke_width(1),
            ))?;
            if k == 0 {
                raw.label("speed (central differences)").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(190, 190, 190))
                });
            }
            let color = if k == 0 { FIT } else { RGBColor(23, 190, 207) };
            chart
                .draw_series(LineSeries::new(
                    t.iter().zip(&prof.smoothed).map(|(&t, &v)| (t, clip(v))),
                    color.stroke_width(2),
                ))?
                .label(format!("smoothed, {} hand", prof.hand))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        for (k, &c) in p.change_points.iter().enumerate() {
            let t = ns_to_s(c);
            let s = chart.draw_series(std::iter::once(DashedPathElement::new(
                vec![(t, 0.0), (t, y_max)],
                5,
                4,
                TRUTH.stroke_width(1),
            )))?;
            if k == 0 {
                s.label("ground-truth change point").legend(|(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 18, y)], 4, 3, TRUTH.stroke_width(1))
                });
            }
        }
        for (k, sp) in p.splits.iter().enumerate() {
            let t = ns_to_s(sp.t_ns);
            let s = chart.draw_series(std::iter::once(PathElement::new(
                vec![(t, 0.0), (t, y_max)],
                SPLIT.stroke_width(1),
            )))?;
            if k == 0 {
                s.label("split point").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], SPLIT.stroke_width(2))
                });
            }
            if let Some(v) = sp.speed {
                chart.draw_series(std::iter::once(Circle::new(
                    (t, clip(v)),
                    4,
                    SPLIT.filled(),
                )))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(LIGHT)
            .label_font(text(12.0, INK, HPos::Left, VPos::Center))
            .draw()?;
        Ok(())
    })
}

/// Background of a heat-map cell: dark blue for a near match (distance 0), pale for a far
/// one (`d_max`).
pub fn heat_color(d: f64, d_max: f64) -> RGBColor {
    let s = if d_max > 0.0 {
        (d / d_max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (near, far) = ([8.0, 48.0, 107.0], [247.0, 251.0, 255.0]);
    // A gamma makes the near end stand out, as in the paper's heat map.
    let s = s.powf(0.7);
    let c = |i: usize| (near[i] + (far[i] - near[i]) * s).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// What the heat map shows.
pub struct HeatMap<'a> {
    /// The instructions (rows).
    pub instructions: &'a [String],
    /// The descriptions, one per segment (columns).
    pub descriptions: &'a [String],
    /// `distances[j][a]`: instruction `j` to description `a`.
    pub distances: &'a [Vec<f64>],
    /// The DP's groups.
    pub sections: &'a [MatchedSection],
    /// Skipped segments.
    pub skipped: &'a [usize],
}

/// The WMD between every instruction and every description (the paper's Fig. 8), with the
/// DP's path: each instruction's group of segments outlined, the path through them drawn,
/// skipped segments crossed out.
pub fn heat_map(m: &HeatMap) -> Result<String, ReportError> {
    let rows = m.instructions.len();
    let cols = m.descriptions.len();
    let label_w = 250i32;
    let cell_w = ((700 / cols.max(1)) as i32).clamp(22, 58);
    let cell_h = 36i32;
    let longest = m
        .descriptions
        .iter()
        .map(|d| d.chars().count())
        .max()
        .unwrap_or(0);
    let desc_max = 44usize;
    let header = (longest.min(desc_max) as f64 * 6.6) as i32 + 34;
    let bar_w = 90i32;
    let (w, h) = (
        (label_w + cols as i32 * cell_w + bar_w + 10) as u32,
        (header + rows as i32 * cell_h + 40) as u32,
    );
    let d_max = m
        .distances
        .iter()
        .flatten()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let x0 = label_w;
    let y0 = header;
    svg(w, h, |root| {
        // Column labels: the segment index below the descriptions, written upwards.
        for (a, d) in m.descriptions.iter().enumerate() {
            let cx = x0 + a as i32 * cell_w + cell_w / 2;
            root.draw(&Text::new(
                truncate(d.trim(), desc_max),
                (cx, y0 - 22),
                text(11.0, INK, HPos::Left, VPos::Center).transform(FontTransform::Rotate270),
            ))?;
            root.draw(&Text::new(
                format!("{a}"),
                (cx, y0 - 10),
                text(11.0, GREY, HPos::Center, VPos::Center),
            ))?;
        }
        for (j, ins) in m.instructions.iter().enumerate() {
            let cy = y0 + j as i32 * cell_h + cell_h / 2;
            root.draw(&Text::new(
                format!("{}. {}", j + 1, truncate(ins.trim(), 34)),
                (x0 - 8, cy),
                text(13.0, INK, HPos::Right, VPos::Center),
            ))?;
            for a in 0..cols {
                let d = m.distances.get(j).and_then(|r| r.get(a)).copied();
                let (x, y) = (x0 + a as i32 * cell_w, y0 + j as i32 * cell_h);
                let fill = d.map(|d| heat_color(d, d_max)).unwrap_or(LIGHT);
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell_w, y + cell_h)],
                    fill.filled(),
                ))?;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell_w, y + cell_h)],
                    WHITE.stroke_width(1),
                ))?;
                if let Some(d) = d {
                    if cell_w >= 30 {
                        let s = (d / d_max).clamp(0.0, 1.0);
                        let ink = if s < 0.45 { WHITE } else { INK };
                        root.draw(&Text::new(
                            format!("{d:.2}"),
                            (x + cell_w / 2, y + cell_h / 2),
                            text(10.5, ink, HPos::Center, VPos::Center),
                        ))?;
                    }
                }
            }
        }
        // Skipped segments: a grey cross under the column.
        for &a in m.skipped.iter().filter(|&&a| a < cols) {
            let cx = x0 + a as i32 * cell_w + cell_w / 2;
            let cy = y0 + rows as i32 * cell_h + 12;
            root.draw(&Cross::new((cx, cy), 4, GREY.stroke_width(2)))?;
        }
        // The DP path: a frame around each instruction's group, and a line from the end of
        // each group to the start of the next (skipped segments lie between them).
        let mut prev: Option<(i32, i32)> = None;
        for s in m.sections {
            let (Some(&first), Some(&last)) = (s.segments.first(), s.segments.last()) else {
                continue;
            };
            let y = y0 + s.instruction as i32 * cell_h;
            let (xa, xb) = (x0 + first as i32 * cell_w, x0 + (last as i32 + 1) * cell_w);
            // A closed path, as the SVG backend draws rectangles one pixel wide.
            let (xa1, xb1, ya1, yb1) = (xa + 1, xb - 1, y + 1, y + cell_h - 1);
            root.draw(&PathElement::new(
                vec![(xa1, ya1), (xb1, ya1), (xb1, yb1), (xa1, yb1), (xa1, ya1)],
                PATH.stroke_width(3),
            ))?;
            if let Some(p) = prev {
                root.draw(&PathElement::new(
                    vec![p, (xa + 1, y + cell_h / 2)],
                    PATH.stroke_width(2),
                ))?;
            }
            prev = Some((xb - 1, y + cell_h / 2));
        }
        let foot = y0 + rows as i32 * cell_h + 28;
        root.draw(&Text::new(
            "columns: segments (descriptions above); outlined: the DP's group per instruction; × skipped",
            (x0, foot),
            text(11.0, GREY, HPos::Left, VPos::Center),
        ))?;
        // Colour bar.
        let bx = x0 + cols as i32 * cell_w + 24;
        let bh = (rows as i32 * cell_h).max(60);
        let steps = 24;
        for k in 0..steps {
            let ya = y0 + bh * k / steps;
            let yb = y0 + bh * (k + 1) / steps;
            let d = d_max * k as f64 / (steps - 1) as f64;
            root.draw(&Rectangle::new(
                [(bx, ya), (bx + 14, yb)],
                heat_color(d, d_max).filled(),
            ))?;
        }
        root.draw(&Rectangle::new([(bx, y0), (bx + 14, y0 + bh)], LIGHT))?;
        for (v, y) in [(0.0, y0), (d_max, y0 + bh)] {
            root.draw(&Text::new(
                format!("{v:.2}"),
                (bx + 18, y),
                text(11.0, INK, HPos::Left, VPos::Center),
            ))?;
        }
        root.draw(&Text::new(
            "WMD",
            (bx, y0 - 22),
            text(11.0, GREY, HPos::Left, VPos::Center),
        ))?;
        Ok(())
    })
}

/// What the timeline shows.
pub struct Timeline<'a> {
    /// End of the demonstration (s).
    pub t_end: f64,
    /// Ground-truth sections, when known.
    pub truth: &'a [Section],
    /// The matched sections.
    pub matched: &'a [MatchedSection],
    /// The segments.
    pub segments: &'a [Segment],
}

/// Three rows over time: the ground-truth sections (coloured by the instruction they carry
/// out, grey for unintended motion), the matched sections, and the segments.
pub fn timeline(t: &Timeline) -> Result<String, ReportError> {
    let (w, h) = (980u32, 196u32);
    let (left, right) = (118i32, 16i32);
    let t_end = t.t_end.max(1e-3);
    let span = w as i32 - left - right;
    let x = move |s: f64| left + ((s / t_end).clamp(0.0, 1.0) * span as f64).round() as i32;
    let row_h = 38;
    let rows_y = [12, 12 + row_h + 8, 12 + 2 * (row_h + 8)];
    svg(w, h, |root| {
        let names = ["ground truth", "matched", "segments"];
        for (name, &y) in names.iter().zip(&rows_y) {
            root.draw(&Text::new(
                *name,
                (left - 10, y + row_h / 2),
                text(13.0, INK, HPos::Right, VPos::Center),
            ))?;
            root.draw(&Rectangle::new(
                [(left, y), (left + span, y + row_h)],
                RGBColor(248, 248, 248).filled(),
            ))?;
        }
        let bar =
            |root: &Area, a: f64, b: f64, y: i32, fill: RGBColor, label: String| -> DrawResult {
                let (xa, xb) = (x(a), x(b).max(x(a) + 1));
                root.draw(&Rectangle::new(
                    [(xa, y + 3), (xb, y + row_h - 3)],
                    fill.filled(),
                ))?;
                root.draw(&Rectangle::new(
                    [(xa, y + 3), (xb, y + row_h - 3)],
                    WHITE.stroke_width(1),
                ))?;
                if xb - xa >= 16 {
                    root.draw(&Text::new(
                        label,
                        ((xa + xb) / 2, y + row_h / 2),
                        text(12.0, WHITE, HPos::Center, VPos::Center),
                    ))?;
                }
                Ok(())
            };
        for s in t.truth {
            let (fill, label) = match s.instruction {
                Some(j) if !s.is_nothing() => (instruction_color(j), format!("{}", j + 1)),
                _ => (RGBColor(200, 200, 200), String::new()),
            };
            bar(
                root,
                ns_to_s(s.start_ns),
                ns_to_s(s.end_ns),
                rows_y[0],
                fill,
                label,
            )?;
        }
        if t.truth.is_empty() {
            root.draw(&Text::new(
                "no ground truth",
                (left + 8, rows_y[0] + row_h / 2),
                text(12.0, GREY, HPos::Left, VPos::Center),
            ))?;
        }
        for s in t.matched {
            bar(
                root,
                ns_to_s(s.start_ns),
                ns_to_s(s.end_ns),
                rows_y[1],
                instruction_color(s.instruction),
                format!("{}", s.instruction + 1),
            )?;
        }
        for (i, s) in t.segments.iter().enumerate() {
            let (xa, xb) = (x(ns_to_s(s.start_ns)), x(ns_to_s(s.end_ns)));
            let fill = if i % 2 == 0 {
                RGBColor(210, 214, 222)
            } else {
                RGBColor(232, 234, 240)
            };
            let y = rows_y[2];
            root.draw(&Rectangle::new(
                [(xa, y + 3), (xb.max(xa + 1), y + row_h - 3)],
                fill.filled(),
            ))?;
            if xb - xa >= 14 {
                root.draw(&Text::new(
                    format!("{i}"),
                    ((xa + xb) / 2, y + row_h / 2),
                    text(11.0, INK, HPos::Center, VPos::Center),
                ))?;
            }
        }
        // Time axis.
        let ya = rows_y[2] + row_h + 6;
        root.draw(&PathElement::new(vec![(left, ya), (left + span, ya)], GREY))?;
        let step = nice_step(t_end, 12);
        let mut k = 0.0;
        while k <= t_end + 1e-9 {
            let xx = x(k);
            root.draw(&PathElement::new(vec![(xx, ya), (xx, ya + 4)], GREY))?;
            root.draw(&Text::new(
                format_tick(k, step),
                (xx, ya + 14),
                text(11.0, GREY, HPos::Center, VPos::Center),
            ))?;
            k += step;
        }
        root.draw(&Text::new(
            "time (s)",
            (left + span, ya + 14),
            text(11.0, GREY, HPos::Right, VPos::Center),
        ))?;
        Ok(())
    })
}

fn format_tick(v: f64, step: f64) -> String {
    if step >= 1.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// One panel of the mutation curve: caught rates (0..1) against the size of one change.
pub struct CurvePanel {
    /// The x axis, with its unit ("hinge point moved (cm)").
    pub x_desc: String,
    /// (size, caught rate, trials) per size tried.
    pub points: Vec<(f64, f64, usize)>,
}

/// A chart axis of reals.
type F64 = plotters::coord::types::RangedCoordf64;

/// The mesh of a chart of rates (0 to 1) shown in percent, in the plots' styles, its y axis
/// called `y_desc`.
fn rate_mesh<'a, 'b, DB: DrawingBackend>(
    mut mesh: plotters::chart::MeshStyle<'a, 'b, F64, F64, DB>,
    y_desc: &str,
) -> plotters::chart::MeshStyle<'a, 'b, F64, F64, DB> {
    mesh.y_desc(y_desc)
        .y_label_formatter(&percent)
        .max_light_lines(0)
        .bold_line_style(LIGHT)
        .axis_desc_style(text(13.0, INK, HPos::Center, VPos::Center))
        .label_style(text(12.0, GREY, HPos::Center, VPos::Center));
    mesh
}

/// A rate (0 to 1) in whole percent.
fn percent(v: &f64) -> String {
    format!("{:.0}%", v * 100.0)
}

/// The mutation curve: for each kind of change, the fraction the validation catches against
/// the size of the change, one panel per kind side by side.
pub fn mutation_curve(panels: &[CurvePanel]) -> Result<String, ReportError> {
    let (w, h) = (320 * panels.len().max(1) as u32, 300u32);
    svg(w, h, |root| {
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, p) in areas.iter().zip(panels) {
            let x_max = p.points.iter().map(|q| q.0).fold(0.0f64, f64::max) * 1.1;
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(48)
                .build_cartesian_2d(0f64..x_max.max(1.0), 0f64..1.05)?;
            rate_mesh(chart.configure_mesh(), "caught")
                .x_desc(p.x_desc.as_str())
                .draw()?;
            chart.draw_series(LineSeries::new(
                p.points.iter().map(|q| (q.0, q.1)),
                FIT.stroke_width(2),
            ))?;
            chart.draw_series(
                p.points
                    .iter()
                    .map(|q| Circle::new((q.0, q.1), 4, FIT.filled())),
            )?;
            chart.draw_series(p.points.iter().map(|q| {
                Text::new(
                    format!("{}", q.2),
                    (q.0, (q.1 - 0.06).max(0.02)),
                    text(10.0, GREY, HPos::Center, VPos::Center),
                )
            }))?;
        }
        Ok(())
    })
}

/// A named line of a curve, in its colour.
type CurveLine<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// The chain against sensor noise: for each profile (cleanest first), the fraction of
/// demonstrations that pass and the fraction whose observed contact states equal the true
/// ones, as two lines over the profiles, each point labelled with its percentage.
pub fn noise_curve(profiles: &[(String, f64, Option<f64>)]) -> Result<String, ReportError> {
    let n = profiles.len().max(1);
    svg(560, 340, |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .x_label_area_size(16)
            .y_label_area_size(52)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0f64..1.1)?;
        rate_mesh(chart.configure_mesh(), "of the demonstrations")
            .disable_x_mesh()
            .x_labels(0)
            .draw()?;
        let lines: [CurveLine; 2] = [
            (
                "chain passes",
                FIT,
                profiles
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (i as f64, p.1))
                    .collect(),
            ),
            (
                "observed states = true",
                TRUTH,
                profiles
                    .iter()
                    .enumerate()
                    .filter_map(|(i, p)| Some((i as f64, p.2?)))
                    .collect(),
            ),
        ];
        for (k, (name, color, points)) in lines.iter().enumerate() {
            chart.draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?;
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
            chart.draw_series(points.iter().map(|&(x, y)| {
                let dy = if k == 0 { -0.05 } else { 0.05 };
                Text::new(
                    format!("{:.1}%", y * 100.0),
                    (x, (y + dy).clamp(0.1, 1.08)),
                    text(11.0, *color, HPos::Center, VPos::Center),
                )
            }))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("- {name}"),
                (-0.4, 0.3 - 0.07 * k as f64),
                text(12.0, *color, HPos::Left, VPos::Center),
            )))?;
        }
        chart.draw_series(profiles.iter().enumerate().map(|(i, p)| {
            Text::new(
                p.0.clone(),
                (i as f64, 0.04),
                text(13.0, INK, HPos::Center, VPos::Center),
            )
        }))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests;
