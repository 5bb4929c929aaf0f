//! The report's HTML: the sections in pipeline order, each a figure and a table, with a
//! verdict banner at the top. A section whose figure cannot be drawn says why in its place;
//! the rest of the report is still written.

use super::artifacts::Artifacts;
use super::keyframes::Keyframes;
use super::plots::{self, css, instruction_color, TrueHinge};
use crate::demo::{ns_to_s, TimeNs};
use crate::describe::{hand_path_world, segment_points};
use crate::matching::eval::{instruction_spans, temporal_iou};
use crate::scene::Scene;
use crate::sim::contacts::ContactState;
use crate::split::{speed_profile, SpeedProfile, SplitMethod, VelocityParams};
use crate::task::articulation::ModelKind;
use crate::task::Joint;
use crate::validate::{align_states, Aligned};
use base64::Engine;
use std::fmt::Write;

mod task;

use task::*;

/// Escapes text for HTML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

const STYLE: &str = r#"
:root { color-scheme: light; }
body { font-family: "DejaVu Sans", "Segoe UI", Roboto, Helvetica, Arial, sans-serif; margin: 0;
  color: #222; background: #f4f5f7; font-size: 14px; line-height: 1.45; }
main { max-width: 1060px; margin: 0 auto; padding: 12px 24px 48px; }
header h1 { font-size: 24px; margin: 14px 0 4px; }
header p { margin: 2px 0; color: #555; }
nav { margin: 10px 0; font-size: 13px; }
nav a { margin-right: 14px; color: #1f5fa8; text-decoration: none; }
section { background: #fff; border: 1px solid #e1e3e8; border-radius: 8px; padding: 10px 20px 16px;
  margin: 16px 0; }
h2 { font-size: 18px; margin: 6px 0 8px; }
h3 { font-size: 15px; margin: 14px 0 6px; }
p.caption { color: #555; font-size: 13px; margin: 4px 0 10px; }
table { border-collapse: collapse; font-size: 13px; margin: 6px 0; }
th, td { border-bottom: 1px solid #eceef1; padding: 4px 10px 4px 0; text-align: left; vertical-align: top; }
th { color: #555; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
svg { max-width: 100%; height: auto; display: block; }
.wide { overflow-x: auto; }
.wide svg { max-width: none; }
.banner { border-radius: 8px; padding: 12px 20px; margin: 12px 0; border: 2px solid; }
.banner.pass { background: #e9f6ec; border-color: #2ca02c; }
.banner.fail { background: #fdeceb; border-color: #d62728; }
.badge { display: inline-block; padding: 1px 10px; border-radius: 10px; color: #fff; font-weight: 700;
  letter-spacing: 0.04em; margin-right: 8px; }
.badge.pass { background: #2ca02c; } .badge.fail { background: #d62728; }
.chip { display: inline-block; border-radius: 9px; padding: 0 7px; margin: 1px 2px; background: #eef1f6;
  font-size: 12px; white-space: nowrap; }
.chip.new { background: #dceeff; font-weight: 600; }
.chip.art { background: #f3ecdc; }
tr.diverge td { background: #fdeceb; }
.mark { color: #d62728; font-weight: 700; }
.ok { color: #2a7a2a; } .failed { color: #c62828; font-weight: 600; }
.swatch { display: inline-block; width: 11px; height: 11px; border-radius: 2px; margin-right: 5px;
  vertical-align: -1px; }
.note { color: #6b5414; background: #fcf6df; border: 1px solid #efe1a8; padding: 8px 12px;
  border-radius: 6px; }
.frames { display: grid; grid-template-columns: repeat(auto-fill, minmax(300px, 1fr)); gap: 14px; }
figure { margin: 0; }
figure img { width: 100%; height: auto; border: 1px solid #e1e3e8; border-radius: 4px; display: block; }
figcaption { font-size: 12px; color: #444; margin-top: 3px; }
.fits { display: flex; flex-wrap: wrap; gap: 24px; align-items: flex-start; }
.fits > div { flex: 0 1 470px; }
footer { color: #777; font-size: 12px; margin-top: 20px; }
ol { margin: 0; padding-left: 22px; }
"#;

fn s(t: TimeNs) -> String {
    format!("{:.2}", ns_to_s(t))
}

fn note(html: &mut String, text: &str) {
    let _ = writeln!(html, "<p class=\"note\">{}</p>", escape(text));
}

fn figure(html: &mut String, svg: Result<String, super::ReportError>, what: &str) {
    match svg {
        Ok(svg) => {
            html.push_str(&svg);
            html.push('\n');
        }
        Err(e) => note(html, &format!("{what} could not be drawn: {e}")),
    }
}

fn swatch(j: usize) -> String {
    format!(
        "<span class=\"swatch\" style=\"background:{}\"></span>",
        css(instruction_color(j))
    )
}

/// The speed profiles of the hands that drove the split, with the splitter's parameters.
fn speed_profiles(a: &Artifacts) -> Result<Vec<SpeedProfile>, String> {
    let params = match &a.segments.method {
        SplitMethod::Velocity(p) => p.clone(),
        SplitMethod::Uniform(_) => VelocityParams::default(),
    };
    let mut out = Vec::new();
    for &h in params.hand.hands() {
        let samples = a.demo.hand(h);
        if samples.len() < 2 {
            continue;
        }
        out.push(speed_profile(samples, h, &params).map_err(|e| e.to_string())?);
    }
    if out.is_empty() {
        return Err("no hand with samples to compute a speed from".into());
    }
    // The hand whose frames index the segments first.
    out.sort_by_key(|p| p.hand != a.segments.timeline);
    Ok(out)
}

fn demo_section(html: &mut String, a: &Artifacts) {
    let d = &a.demo;
    html.push_str("<section id=\"demonstration\"><h2>Demonstration</h2>\n<table>\n");
    let row = |html: &mut String, k: &str, v: String| {
        let _ = writeln!(html, "<tr><th>{}</th><td>{}</td></tr>", escape(k), v);
    };
    row(html, "file", escape(&a.manifest.demo));
    row(html, "source", escape(&d.metadata.source));
    row(html, "duration", format!("{:.2} s", d.duration_s()));
    let hands: Vec<String> = d
        .hands_present()
        .iter()
        .map(|&h| {
            let samples = d.hand(h);
            let tracked = samples.iter().filter(|s| s.confidence > 0.0).count();
            format!(
                "{h}: {} samples ({:.0}% tracked)",
                samples.len(),
                100.0 * tracked as f64 / samples.len().max(1) as f64
            )
        })
        .collect();
    row(html, "hands", escape(&hands.join("; ")));
    if d.metadata.frame_rate_hz > 0.0 {
        row(
            html,
            "tracking rate",
            format!("{:.1} Hz", d.metadata.frame_rate_hz),
        );
    }
    row(
        html,
        "positions",
        escape(&format!(
            "{:?} frame ({})",
            d.metadata.reference, d.metadata.frame_id
        )),
    );
    let mut ol = String::from("<ol>");
    for i in &d.instructions {
        let _ = write!(ol, "<li>{}</li>", escape(i));
    }
    ol.push_str("</ol>");
    row(html, "instructions", ol);
    match &d.truth {
        Some(gt) => row(
            html,
            "ground truth",
            format!(
                "{} change points, {} sections ({} of unintended motion), {} contact events",
                gt.change_points_ns.len(),
                gt.sections.len(),
                gt.sections.iter().filter(|s| s.is_nothing()).count(),
                gt.contact_events.len()
            ),
        ),
        None => row(html, "ground truth", "none".into()),
    }
    if a.manifest.demo_images_dropped > 0 {
        row(
            html,
            "camera images",
            format!(
                "{} (in the recording; not copied to the artifact folder)",
                a.manifest.demo_images_dropped
            ),
        );
    }
    row(html, "scene", escape(&a.manifest.scene));
    html.push_str("</table></section>\n");
}

fn speed_section(html: &mut String, a: &Artifacts) {
    html.push_str("<section id=\"speed\"><h2>Hand speed and split points</h2>\n");
    let (window, dip, sep) = match &a.segments.method {
        SplitMethod::Velocity(p) => (
            format!("{:.2} s", p.window_s),
            match a.segments.speed_scale {
                Some(s) => format!(
                    "{:.3} m/s ({:.2} of the speed scale {:.2} m/s)",
                    s.min_dip, p.min_dip_rel, s.p95
                ),
                None => format!("{:.2} of the speed scale", p.min_dip_rel),
            },
            format!("{:.2} s", p.min_separation_s),
        ),
        SplitMethod::Uniform(u) => (
            "-".into(),
            "-".into(),
            format!("uniform every {:.2} s", u.period_s),
        ),
    };
    let gt = a.demo.truth.as_ref();
    let _ = writeln!(
        html,
        "<p class=\"caption\">The paper's Fig. 4 flow: hand positions → speed by central differences → \
         moving-average smoothing (window {window}) → split at local minima that dip at least {dip} and lie \
         {sep} apart. {} split points, {} segments{}.</p>",
        a.segments.split_points.len(),
        a.segments.segments.len(),
        gt.map(|g| format!(", {} ground-truth change points", g.change_points_ns.len()))
            .unwrap_or_default()
    );
    match speed_profiles(a) {
        Ok(profiles) => {
            let change_points = gt.map(|g| g.change_points_ns.as_slice()).unwrap_or(&[]);
            figure(
                html,
                plots::speed_plot(&plots::SpeedPlot {
                    profiles: &profiles,
                    splits: &a.segments.split_points,
                    change_points,
                    gaps: &a.segments.gaps,
                    t_end: a.demo.duration_s(),
                }),
                "the speed plot",
            );
        }
        Err(e) => note(html, &format!("no speed plot: {e}")),
    }
    html.push_str("</section>\n");
}

fn matching_section(html: &mut String, a: &Artifacts) {
    let m = &a.matched;
    html.push_str("<section id=\"matching\"><h2>Instructions against descriptions (WMD)</h2>\n");
    let _ = writeln!(
        html,
        "<p class=\"caption\">Word Mover's Distance between each instruction and each segment's description \
         (the paper's Fig. 8; lower is a closer match; \"nothing\" costs C_nothing = {:.2}). The DP \
         (C_dist {:.2}, C_group {:.2}, C_skip {:.2}) matched each instruction to the outlined group; its \
         total cost is {:.3}.</p>",
        m.params.c_nothing, m.params.c_dist, m.params.c_group, m.params.c_skip, m.total_cost
    );
    html.push_str("<div class=\"wide\">");
    figure(
        html,
        plots::heat_map(&plots::HeatMap {
            instructions: &m.instructions,
            descriptions: &m.descriptions,
            distances: &m.distances,
            sections: &m.sections,
            skipped: &m.skipped,
        }),
        "the heat map",
    );
    html.push_str("</div>\n");
    if !m.unknown_words.is_empty() {
        note(
            html,
            &format!(
                "words without a vector (dropped): {}",
                m.unknown_words.join(", ")
            ),
        );
    }
    html.push_str("<h3>Segments</h3><table><tr><th>segment</th><th>time (s)</th><th>description</th><th>matched to</th></tr>\n");
    for (i, seg) in a.segments.segments.iter().enumerate() {
        let desc = a.descriptions.get(i).map(|d| d.text.as_str()).unwrap_or("");
        let to = m
            .sections
            .iter()
            .find(|s| s.segments.contains(&i))
            .map(|s| {
                format!(
                    "{}{}. {}",
                    swatch(s.instruction),
                    s.instruction + 1,
                    escape(&s.text)
                )
            })
            .unwrap_or_else(|| "<span style=\"color:#888\">skipped</span>".into());
        let _ = writeln!(
            html,
            "<tr><td class=\"num\">{i}</td><td class=\"num\">{}–{}</td><td>{}</td><td>{to}</td></tr>",
            s(seg.start_ns),
            s(seg.end_ns),
            escape(desc)
        );
    }
    html.push_str("</table></section>\n");
}

fn timeline_section(html: &mut String, a: &Artifacts) {
    let m = &a.matched;
    html.push_str("<section id=\"timeline\"><h2>Matched sections against ground truth</h2>\n");
    html.push_str("<p class=\"caption\">Each instruction's matched section (the time span of its group of segments) \
        against the ground-truth section that carries it out; grey: unintended motion (\"nothing\").</p>\n");
    let gt = a.demo.truth.as_ref();
    let truth = gt.map(|g| g.sections.as_slice()).unwrap_or(&[]);
    figure(
        html,
        plots::timeline(&plots::Timeline {
            t_end: a.demo.duration_s(),
            truth,
            matched: &m.sections,
            segments: &a.segments.segments,
        }),
        "the timeline",
    );
    let spans = gt
        .map(|g| instruction_spans(g, m.instructions.len()))
        .unwrap_or_else(|| vec![None; m.instructions.len()]);
    html.push_str("<table><tr><th>instruction</th><th>matched (s)</th><th>segments</th><th>ground truth (s)</th><th>IoU</th><th>confidence</th></tr>\n");
    let mut ious = Vec::new();
    for (j, text) in m.instructions.iter().enumerate() {
        let sec = m.sections.iter().find(|s| s.instruction == j);
        let truth = spans.get(j).copied().flatten();
        let iou = match (sec, truth) {
            (Some(s), Some(t)) => Some(temporal_iou((s.start_ns, s.end_ns), t)),
            _ => None,
        };
        ious.extend(iou);
        let _ = writeln!(
            html,
            "<tr><td>{}{}. {}</td><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            swatch(j),
            j + 1,
            escape(text),
            sec.map(|s| format!("{}–{}", self::s(s.start_ns), self::s(s.end_ns)))
                .unwrap_or_else(|| "-".into()),
            sec.map(|s| format!("{:?}", s.segments)).unwrap_or_default(),
            truth
                .map(|(a, b)| format!("{}–{}", self::s(a), self::s(b)))
                .unwrap_or_else(|| "-".into()),
            iou.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into()),
            sec.map(|s| format!("{:.2}", s.confidence)).unwrap_or_default(),
        );
    }
    if !ious.is_empty() {
        let _ = writeln!(
            html,
            "<tr><th>mean</th><td></td><td></td><td></td><td class=\"num\"><b>{:.2}</b></td><td></td></tr>",
            ious.iter().sum::<f64>() / ious.len() as f64
        );
    }
    html.push_str("</table></section>\n");
}

fn state_cell(s: Option<&ContactState>, prev: Option<&ContactState>) -> String {
    let Some(s) = s else {
        return "<span style=\"color:#888\">(none)</span>".into();
    };
    let mut out = String::new();
    if s.contacts.is_empty() {
        out.push_str("<span style=\"color:#888\">no contacts</span> ");
    }
    for c in &s.contacts {
        let new = prev.is_some_and(|p| !p.contacts.contains(c));
        let _ = write!(
            out,
            "<span class=\"chip{}\">{}</span>",
            if new { " new" } else { "" },
            escape(&c.replace('-', "–"))
        );
    }
    for (k, v) in &s.articulations {
        let new = prev.is_some_and(|p| p.articulations.get(k) != Some(v));
        let _ = write!(
            out,
            "<span class=\"chip art{}\">{} {}</span>",
            if new { " new" } else { "" },
            escape(k),
            escape(v)
        );
    }
    out
}

fn contacts_section(html: &mut String, a: &Artifacts) {
    let v = &a.verdict;
    html.push_str(
        "<section id=\"contacts\"><h2>Contact states: demonstration and simulation</h2>\n",
    );
    let _ = writeln!(
        html,
        "<p class=\"caption\">The debounced contact-state sequences side by side, lined up as the validation \
         compares them: expected (from the {}) and simulated. Where the demonstration changes several contacts \
         at once, the simulation may pass through the states in between. Highlighted chips changed from the \
         state before.{}</p>",
        escape(&v.expected_from),
        match &v.divergence {
            Some(d) => format!(" The first divergence is at expected state {}.", d.index),
            None => " The sequences agree.".to_string(),
        }
    );
    html.push_str("<table><tr><th>#</th><th>demonstration (expected)</th><th>#</th><th>simulation</th><th>sim time (s)</th><th>step</th><th></th></tr>\n");
    let align = align_states(&v.expected, &v.got, &v.got_in_turn);
    let div_index = v.divergence.as_ref().map(|d| d.index);
    let grey = |t: &str| format!("<span style=\"color:#888\">{}</span>", escape(t));
    let mut shown: Option<usize> = None;
    let row = |html: &mut String,
               exp: Option<usize>,
               left: Option<String>,
               k: Option<usize>,
               diverge: bool| {
        let e_cell = match (exp, left) {
            (_, Some(l)) => l,
            (Some(i), None) => state_cell(
                v.expected.get(i),
                i.checked_sub(1).and_then(|j| v.expected.get(j)),
            ),
            (None, None) => String::new(),
        };
        let g_cell = match k {
            Some(k) => state_cell(v.got.get(k), k.checked_sub(1).and_then(|j| v.got.get(j))),
            None => grey("(none)"),
        };
        let span = k.and_then(|k| a.sim.contact_states.get(k));
        let step = span.and_then(|sp| {
            a.sim
                .outcomes
                .iter()
                .find(|o| o.start <= sp.start + 1e-9 && sp.start <= o.end + 1e-9)
        });
        let _ = writeln!(
            html,
            "<tr{}><td class=\"num\">{}</td><td>{e_cell}</td><td class=\"num\">{}</td><td>{g_cell}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>",
            if diverge { " class=\"diverge\"" } else { "" },
            exp.map(|i| i.to_string()).unwrap_or_default(),
            k.map(|k| k.to_string()).unwrap_or_default(),
            span.map(|sp| format!("{:.2}–{:.2}", sp.start, sp.end)).unwrap_or_default(),
            step.map(|o| format!("{} {}", o.index, o.action.name())).unwrap_or_default(),
            if diverge { "<span class=\"mark\">◀ first divergence</span>" } else { "" },
        );
    };
    for (k, al) in align.iter().enumerate() {
        match *al {
            Aligned::Matches(i) if shown.is_some_and(|s| s >= i) => row(
                html,
                None,
                Some(grey(&format!("(back in state {i})"))),
                Some(k),
                false,
            ),
            Aligned::Matches(i) => {
                shown = Some(i);
                row(html, Some(i), None, Some(k), false)
            }
            Aligned::Between(i) => row(
                html,
                None,
                Some(grey(&format!("between {i} and {}", i + 1))),
                Some(k),
                false,
            ),
            Aligned::Diverges => {
                let i = div_index.unwrap_or_else(|| shown.map_or(0, |s| s + 1));
                let exists = i < v.expected.len();
                if exists {
                    shown = Some(i);
                }
                row(
                    html,
                    exists.then_some(i),
                    (!exists).then(|| grey("(no more expected states)")),
                    Some(k),
                    true,
                )
            }
            Aligned::After => row(html, None, None, Some(k), false),
        }
    }
    let next = shown.map_or(0, |s| s + 1);
    for i in next..v.expected.len() {
        let diverge =
            div_index == Some(i) && v.divergence.as_ref().is_some_and(|d| d.got.is_none());
        row(html, Some(i), None, None, diverge);
    }
    html.push_str("</table></section>\n");
}

/// The demonstration's camera images, where it has any (for a video: its frames drawn over
/// with the hands tracked and the parts' fitted joints), evenly spread over the recording.
fn camera_section(html: &mut String, a: &Artifacts) {
    let frames = &a.demo.frames;
    if frames.is_empty() {
        return;
    }
    html.push_str("<section id=\"camera\"><h2>Camera</h2>\n");
    let _ = writeln!(
        html,
        "<p class=\"caption\">{} of the recording's {} images: for a video, the hand's landmarks \
         (red) and each articulated part's outline as its fitted joint places it (green), with \
         the points it was followed by (yellow).</p>",
        frames.len().min(super::artifacts::KEPT_IMAGES),
        frames.len()
    );
    html.push_str("<div class=\"frames\">\n");
    let b64 = base64::engine::general_purpose::STANDARD;
    for i in crate::geom::spread(frames.len(), super::artifacts::KEPT_IMAGES) {
        let f = &frames[i];
        let mime = match f.format.as_str() {
            "jpeg" | "jpg" => "image/jpeg",
            "png" => "image/png",
            _ => continue,
        };
        let t = crate::demo::ns_to_s(f.t_ns);
        let _ = writeln!(
            html,
            "<figure><img alt=\"camera at {t:.2} s\" src=\"data:{mime};base64,{}\"><figcaption>t = {t:.2} s</figcaption></figure>",
            b64.encode(&f.data)
        );
    }
    html.push_str("</div></section>\n");
}

fn keyframes_section(html: &mut String, k: &Keyframes) {
    html.push_str("<section id=\"keyframes\"><h2>Simulation keyframes</h2>\n");
    match k {
        Keyframes::Rendered {
            adapter,
            view,
            frames,
        } => {
            let _ = writeln!(
                html,
                "<p class=\"caption\">The robot and the scene at the end of each task step ({view} view; \
                 drawn offscreen on {}).</p>",
                escape(adapter)
            );
            html.push_str("<div class=\"frames\">\n");
            let b64 = base64::engine::general_purpose::STANDARD;
            for f in frames {
                let _ = writeln!(
                    html,
                    "<figure><img alt=\"step {} {}\" src=\"data:image/png;base64,{}\"><figcaption>step {} · {}{} · \
                     t = {:.2} s · <span class=\"{}\">{}</span></figcaption></figure>",
                    f.step,
                    f.action,
                    b64.encode(&f.png),
                    f.step,
                    f.action,
                    f.object
                        .as_deref()
                        .map(|o| format!(" {}", escape(o)))
                        .unwrap_or_default(),
                    f.time,
                    if f.ok { "ok" } else { "failed" },
                    if f.ok { "ok" } else { "failed" },
                );
            }
            html.push_str("</div>\n");
        }
        Keyframes::Unavailable(why) => note(html, &format!("No keyframes: {why}")),
    }
    html.push_str("</section>\n");
}

fn verdict_banner(html: &mut String, a: &Artifacts) {
    let v = &a.verdict;
    let cls = if v.pass { "pass" } else { "fail" };
    let _ = write!(
        html,
        "<div class=\"banner {cls}\"><span class=\"badge {cls}\">{}</span>",
        if v.pass { "PASS" } else { "FAIL" }
    );
    if v.pass {
        let between = v.got.len().saturating_sub(v.expected.len());
        let _ = write!(
            html,
            "the simulation reproduced the {} contact states expected from the {}{}",
            v.expected.len(),
            escape(&v.expected_from),
            match between {
                0 => String::new(),
                1 => " (passing once through a state between two of them)".into(),
                n => format!(" (passing through {n} states between them)"),
            }
        );
    } else {
        html.push_str(&escape(v.reason.as_deref().unwrap_or("failed")));
    }
    html.push_str("</div>\n");
}

fn verdict_section(html: &mut String, a: &Artifacts) {
    let v = &a.verdict;
    html.push_str("<section id=\"verdict\"><h2>Verdict</h2>\n");
    verdict_banner(html, a);
    html.push_str("<table>");
    let row = |html: &mut String, k: &str, v: String| {
        let _ = write!(html, "<tr><th>{k}</th><td>{v}</td></tr>");
    };
    row(html, "expected from", escape(&v.expected_from));
    row(
        html,
        "states",
        format!("{} expected, {} simulated", v.expected.len(), v.got.len()),
    );
    if let Some(d) = &v.divergence {
        row(html, "first divergence", format!("state {}", d.index));
        if let (Some(i), Some(act)) = (d.step, &d.action) {
            row(
                html,
                "during",
                format!(
                    "step {i} ({}){}",
                    escape(act),
                    d.instruction
                        .as_ref()
                        .map(|s| format!(" from \"{}\"", escape(s)))
                        .unwrap_or_default()
                ),
            );
        }
    }
    if let Some(f) = &v.sim_failure {
        row(html, "simulation", escape(f));
    }
    let ok = a.sim.outcomes.iter().filter(|o| o.ok).count();
    row(
        html,
        "steps",
        format!(
            "{ok} of {} succeeded ({} in the task); {:.2} s simulated in {} physics steps",
            a.sim.outcomes.len(),
            a.task.steps.len(),
            a.sim.duration(),
            a.sim.steps
        ),
    );
    for (name, pos) in &a.sim.final_articulations {
        row(
            html,
            &format!("final {}", escape(name)),
            format!("{:.1}°", pos.to_degrees()),
        );
    }
    html.push_str("</table></section>\n");
}

/// The report of a run: every section, in pipeline order. `scene` (for the hand path in the
/// world) may be missing; the keyframes are rendered beforehand (or say why not).
pub fn build_html(a: &Artifacts, scene: Option<&Scene>, keyframes: &Keyframes) -> String {
    let mut html = String::with_capacity(1 << 20);
    let title = format!("lfo report: {}", a.task.name);
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" \
         content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<main>\n",
        escape(&title)
    );
    let _ = writeln!(
        html,
        "<header><h1>{}</h1><p>{} · {:.1} s demonstration · {} instructions · {} segments · {} task steps</p></header>",
        escape(&title),
        escape(&a.manifest.demo),
        a.demo.duration_s(),
        a.demo.instructions.len(),
        a.segments.segments.len(),
        a.task.steps.len()
    );
    verdict_banner(&mut html, a);
    html.push_str(
        "<nav><a href=\"#demonstration\">demonstration</a><a href=\"#speed\">hand speed</a>\
         <a href=\"#matching\">WMD matching</a><a href=\"#timeline\">timeline</a><a href=\"#task\">task model</a>\
         <a href=\"#contacts\">contact states</a><a href=\"#keyframes\">keyframes</a><a href=\"#verdict\">verdict</a></nav>\n",
    );
    demo_section(&mut html, a);
    camera_section(&mut html, a);
    speed_section(&mut html, a);
    matching_section(&mut html, a);
    timeline_section(&mut html, a);
    task_section(&mut html, a, scene);
    contacts_section(&mut html, a);
    keyframes_section(&mut html, keyframes);
    verdict_section(&mut html, a);
    let _ = writeln!(
        html,
        "<footer>Written by lfo {} from {}.</footer>\n</main>\n</body>\n</html>",
        escape(&a.manifest.lfo_version),
        escape(&a.dir.display().to_string())
    );
    html
}

#[cfg(test)]
mod tests;
