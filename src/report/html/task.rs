//! The report's task section: each step of the task model, its source section and instruction, and the fitted joint.

use super::*;

pub(super) fn fmt3(v: [f64; 3]) -> String {
    format!("[{:.3}, {:.3}, {:.3}]", v[0], v[1], v[2])
}

pub(super) fn task_section(html: &mut String, a: &Artifacts, scene: Option<&Scene>) {
    html.push_str("<section id=\"task\"><h2>Task model</h2>\n");
    let _ = writeln!(
        html,
        "<p class=\"caption\">{} steps of task \"{}\", each with the instruction it came from, and what became of \
         it in simulation.</p>",
        a.task.steps.len(),
        escape(&a.task.name)
    );
    html.push_str("<table><tr><th>#</th><th>action</th><th>object</th><th>parameters</th><th>instruction</th><th>simulation</th></tr>\n");
    for (i, st) in a.task.steps.iter().enumerate() {
        let mut params = Vec::new();
        if !st.surfaces.is_empty() {
            params.push(format!("surfaces {}", st.surfaces.join(", ")));
        }
        if let Some(t) = &st.target {
            params.push(format!("target {} m", fmt3(t.position)));
        }
        if let Some(d) = st.distance {
            params.push(format!("distance {d:.2} m"));
        }
        match &st.joint {
            Some(Joint::Revolute {
                axis,
                point,
                radius,
                angle,
            }) => params.push(format!(
                "hinge axis {}, through {} m, radius {radius:.3} m, angle {:.1}°",
                fmt3(*axis),
                fmt3(*point),
                angle.to_degrees()
            )),
            Some(Joint::Prismatic { direction, travel }) => {
                params.push(format!("slide {}, travel {travel:.3} m", fmt3(*direction)))
            }
            None => {}
        }
        let origin = st
            .origin
            .as_ref()
            .map(|o| {
                let j = a
                    .matched
                    .instructions
                    .iter()
                    .position(|x| *x == o.instruction);
                format!(
                    "{}{} <span style=\"color:#888\">({:.2}–{:.2} s)</span>",
                    j.map(swatch).unwrap_or_default(),
                    escape(&o.instruction),
                    o.time_span_ns[0] as f64 * 1e-9,
                    o.time_span_ns[1] as f64 * 1e-9
                )
            })
            .unwrap_or_default();
        let sim = match a.sim.outcomes.iter().find(|o| o.index == i) {
            Some(o) => format!(
                "<span class=\"{}\">{}</span> {} <span style=\"color:#888\">({:.2}–{:.2} s{})</span>",
                if o.ok { "ok" } else { "failed" },
                if o.ok { "ok" } else { "failed" },
                escape(&o.message),
                o.start,
                o.end,
                if o.max_slip_mm > 0.0 {
                    format!(", slip {:.1} mm", o.max_slip_mm)
                } else {
                    String::new()
                }
            ),
            None => "<span style=\"color:#888\">not run</span>".into(),
        };
        let _ = writeln!(
            html,
            "<tr><td class=\"num\">{i}</td><td>{}</td><td>{}</td><td>{}</td><td>{origin}</td><td>{sim}</td></tr>",
            st.action.name(),
            escape(st.object.as_deref().unwrap_or("")),
            escape(&params.join("; ")),
        );
    }
    html.push_str("</table>\n");
    if !a.fits.is_empty() {
        html.push_str("<h3>Articulations fitted to the hand path</h3>\n<div class=\"fits\">\n");
        let path = scene.map(|sc| hand_path_world(&a.demo, sc));
        for f in &a.fits {
            let truth: Option<TrueHinge> = a
                .demo
                .truth
                .as_ref()
                .and_then(|t| t.joint(&f.articulation))
                .and_then(|t| serde_json::from_str(t).ok());
            html.push_str("<div>");
            let seg = &a.segments.segments[f.segment];
            let _ = writeln!(
                html,
                "<p><b>step {}</b> ({}), segment {} ({}–{} s): {} chosen by BIC from {} points</p>",
                f.step,
                escape(&f.articulation),
                f.segment,
                s(seg.start_ns),
                s(seg.end_ns),
                f.fit.choice.name(),
                f.fit.points
            );
            match &path {
                Some(Ok(path)) => {
                    let pts: Vec<[f64; 3]> = segment_points(path, seg)
                        .iter()
                        .map(|p| p.position)
                        .collect();
                    figure(
                        html,
                        plots::articulation_plot(&pts, &f.fit, truth.as_ref()),
                        "the fit",
                    );
                }
                Some(Err(e)) => note(html, &format!("no hand path: {e}")),
                None => note(
                    html,
                    "the hand path needs the scene (its camera), which could not be loaded",
                ),
            }
            html.push_str("<table>");
            let row = |html: &mut String, k: &str, v: String| {
                let _ = write!(html, "<tr><th>{k}</th><td>{v}</td></tr>");
            };
            if let (ModelKind::Revolute, Some(r)) = (f.fit.choice, &f.fit.revolute) {
                row(html, "axis", fmt3(r.axis));
                row(html, "point", format!("{} m", fmt3(r.point)));
                row(
                    html,
                    "radius",
                    format!(
                        "{:.1} ± {:.1} cm",
                        r.radius * 100.0,
                        r.uncertainty.radius * 100.0
                    ),
                );
                row(
                    html,
                    "swept angle",
                    format!("{:.1}°", r.swept_angle.to_degrees()),
                );
                row(
                    html,
                    "rms residual",
                    format!("{:.1} mm", r.residuals.rms * 1000.0),
                );
                if let Some((deg, d)) = truth.and_then(|t| plots::hinge_error(r.axis, r.point, &t))
                {
                    row(
                        html,
                        "against the true hinge",
                        format!("axis {deg:.1}° off, point {:.1} cm off", d * 100.0),
                    );
                }
            }
            if let (ModelKind::Prismatic, Some(p)) = (f.fit.choice, &f.fit.prismatic) {
                row(html, "direction", fmt3(p.direction));
                row(html, "travel", format!("{:.1} cm", p.travel * 100.0));
                row(
                    html,
                    "rms residual",
                    format!("{:.1} mm", p.residuals.rms * 1000.0),
                );
            }
            if let Some(Joint::Revolute {
                axis,
                point,
                radius,
                ..
            }) = a.task.steps.get(f.step).and_then(|st| st.joint.as_ref())
            {
                row(
                    html,
                    "hinge in the task",
                    format!(
                        "axis {}, point {} m, radius {:.1} cm (fitted to every turn of the {})",
                        fmt3(*axis),
                        fmt3(*point),
                        radius * 100.0,
                        escape(&f.articulation)
                    ),
                );
            }
            if let Some(m) = f.fit.margin() {
                row(html, "BIC", format!("{:.1} below the next model", -m));
            }
            html.push_str("</table></div>\n");
        }
        html.push_str("</div>\n");
    }
    html.push_str("</section>\n");
}
