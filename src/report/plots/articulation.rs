//! The articulation plot: the hand path and the fitted hinge (or slide) seen along and across the axis, beside the true one where there is truth.

use super::*;

/// The true hinge of a synthetic demonstration (from its metadata).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
pub struct TrueHinge {
    /// A point on the hinge axis (world, m).
    pub point_world: [f64; 3],
    /// The axis direction (world).
    pub axis_world: [f64; 3],
}

pub(super) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(super) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(super) fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = dot(a, a).sqrt();
    (n > 1e-12 && n.is_finite()).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// A unit vector perpendicular to unit `a`.
pub(super) fn perpendicular(a: [f64; 3]) -> [f64; 3] {
    let helper = if a[2].abs() < 0.9 {
        [0.0, 0.0, 1.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    unit(cross(helper, a)).unwrap_or([1.0, 0.0, 0.0])
}

/// An in-plane frame for drawing a fit: origin and two unit axes.
pub(super) struct Frame2 {
    pub(super) origin: [f64; 3],
    pub(super) u: [f64; 3],
    pub(super) v: [f64; 3],
}

impl Frame2 {
    pub(super) fn at(&self, p: [f64; 3]) -> (f64, f64) {
        let d = sub(p, self.origin);
        (dot(d, self.u), dot(d, self.v))
    }
}

/// The hand path of a turning step (points, world frame) with the model the fit chose: for a
/// hinge, the path seen along the fitted axis with the fitted circle and the axis (and the
/// true axis where known); for a slide, the path in the plane of the fitted line.
pub fn articulation_plot(
    points: &[[f64; 3]],
    fit: &ArticulationFit,
    truth: Option<&TrueHinge>,
) -> Result<String, ReportError> {
    let (w, h) = (460u32, 440u32);
    let (frame, title) = match (fit.choice, &fit.revolute, &fit.prismatic) {
        (ModelKind::Revolute, Some(r), _) => {
            let a = unit(r.axis).ok_or_else(|| plot_err("the fitted axis is zero"))?;
            let first = points.first().copied().unwrap_or(r.point);
            let radial = sub(first, r.point);
            let radial = sub(radial, scale(a, dot(radial, a)));
            let u = unit(radial).unwrap_or_else(|| perpendicular(a));
            (
                Frame2 {
                    origin: r.point,
                    u,
                    v: cross(a, u),
                },
                "seen along the fitted hinge axis",
            )
        }
        (_, _, Some(p)) => {
            let d = unit(p.direction).ok_or_else(|| plot_err("the fitted direction is zero"))?;
            let v = perpendicular(d);
            (
                Frame2 {
                    origin: p.origin,
                    u: d,
                    v,
                },
                "in the plane of the fitted line",
            )
        }
        _ => {
            let c = fit.static_fit.position;
            (
                Frame2 {
                    origin: c,
                    u: [1.0, 0.0, 0.0],
                    v: [0.0, 1.0, 0.0],
                },
                "from above (static: no motion)",
            )
        }
    };
    let pts: Vec<(f64, f64)> = points.iter().map(|&p| frame.at(p)).collect();
    let mut extent: Vec<(f64, f64)> = pts.clone();
    extent.push((0.0, 0.0));
    let circle: Vec<(f64, f64)> = match (fit.choice, &fit.revolute) {
        (ModelKind::Revolute, Some(r)) => (0..=180)
            .map(|k| {
                let th = k as f64 / 180.0 * std::f64::consts::TAU;
                (r.radius * th.cos(), r.radius * th.sin())
            })
            .collect(),
        _ => Vec::new(),
    };
    extent.extend(circle.iter().copied());
    let truth_at = match (fit.choice, truth) {
        (ModelKind::Revolute, Some(t)) => Some(frame.at(t.point_world)),
        _ => None,
    };
    extent.extend(truth_at);
    let (mut xl, mut xh, mut yl, mut yh) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in extent
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
    {
        xl = xl.min(x);
        xh = xh.max(x);
        yl = yl.min(y);
        yh = yh.max(y);
    }
    if !(xl.is_finite() && xh.is_finite()) {
        return Err(plot_err("no finite points to draw"));
    }
    // Equal scales on both axes, with a margin.
    let half = ((xh - xl).max(yh - yl) / 2.0 * 1.15).max(0.02);
    let (cx, cy) = ((xl + xh) / 2.0, (yl + yh) / 2.0);
    let (xr, yr) = ((cx - half)..(cx + half), (cy - half)..(cy + half));
    let cm = |v: &f64| {
        let c = (v * 100.0).round();
        format!("{:.0}", if c == 0.0 { 0.0 } else { c })
    };
    let arc: Vec<(f64, f64)> = match (fit.choice, &fit.revolute) {
        (ModelKind::Revolute, Some(r)) => {
            let n = 60;
            (0..=n)
                .map(|k| {
                    let th = r.swept_angle * k as f64 / n as f64;
                    (r.radius * th.cos(), r.radius * th.sin())
                })
                .collect()
        }
        _ => Vec::new(),
    };
    svg(w, h, |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(10)
            .caption(title, text(13.0, INK, HPos::Center, VPos::Top))
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc("cm")
            .y_desc("cm")
            .x_label_formatter(&cm)
            .y_label_formatter(&cm)
            .light_line_style(RGBColor(245, 245, 245))
            .bold_line_style(LIGHT)
            .axis_desc_style(text(12.0, GREY, HPos::Center, VPos::Center))
            .label_style(text(11.0, GREY, HPos::Center, VPos::Center))
            .draw()?;
        if !circle.is_empty() {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    circle.clone(),
                    FIT.mix(0.45).stroke_width(1),
                )))?
                .label("fitted circle")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], FIT.mix(0.45).stroke_width(1))
                });
            chart
                .draw_series(std::iter::once(PathElement::new(
                    arc.clone(),
                    FIT.stroke_width(3),
                )))?
                .label("swept angle")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], FIT.stroke_width(3)));
            chart
                .draw_series(std::iter::once(Cross::new(
                    (0.0, 0.0),
                    7,
                    FIT.stroke_width(3),
                )))?
                .label("fitted hinge axis")
                .legend(|(x, y)| Cross::new((x + 9, y), 5, FIT.stroke_width(2)));
        }
        if let (ModelKind::Prismatic, Some(p)) = (fit.choice, &fit.prismatic) {
            let lo = pts.iter().map(|p| p.0).fold(0.0f64, f64::min);
            let hi = pts.iter().map(|p| p.0).fold(p.travel, f64::max);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(lo, 0.0), (hi, 0.0)],
                    FIT.stroke_width(2),
                )))?
                .label("fitted line")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], FIT.stroke_width(2)));
        }
        if let Some(t) = truth_at {
            chart
                .draw_series(std::iter::once(Cross::new(t, 7, TRUTH.stroke_width(3))))?
                .label("true hinge axis")
                .legend(|(x, y)| Cross::new((x + 9, y), 5, TRUTH.stroke_width(2)));
        }
        chart
            .draw_series(
                pts.iter()
                    .map(|&p| Circle::new(p, 2, SPLIT.mix(0.8).filled())),
            )?
            .label("hand path")
            .legend(|(x, y)| Circle::new((x + 9, y), 3, SPLIT.filled()));
        if let (Some(&a), Some(&b)) = (pts.first(), pts.last()) {
            for (p, s) in [(a, "start"), (b, "end")] {
                chart.draw_series(std::iter::once(
                    EmptyElement::at(p)
                        + Text::new(s, (7, -7), text(11.0, INK, HPos::Left, VPos::Bottom)),
                ))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(LIGHT)
            .label_font(text(11.0, INK, HPos::Left, VPos::Center))
            .draw()?;
        Ok(())
    })
}

pub(super) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Angle between two axes (degrees, sign ignored) and distance of `point` from the line
/// through `q` along `axis` (m): how far a fitted hinge is from the true one.
pub fn hinge_error(axis: [f64; 3], point: [f64; 3], truth: &TrueHinge) -> Option<(f64, f64)> {
    let (a, t) = (unit(axis)?, unit(truth.axis_world)?);
    let angle = dot(a, t).abs().min(1.0).acos().to_degrees();
    let d = sub(point, truth.point_world);
    let along = dot(d, t);
    Some((angle, (dot(d, d) - along * along).max(0.0).sqrt()))
}
