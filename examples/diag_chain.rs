//! Runs the whole chain on one demonstration and prints each simulated step (time span, largest
//! slip, message) and the contact-state spans, to see where and why a run goes wrong. Run:
//! `cargo run --release --example diag_chain -- DEMO.mcap [SCENE]`; a DEMO of `bench` (or
//! `bench:SEED:ROUNDS`) runs the demonstration `lfo bench chain` times.
use lfo::chain::{default_matcher, run_chain, scene_for};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let demo_path = PathBuf::from(
        args.next()
            .ok_or("usage: diag_chain DEMO|bench[:SEED[:ROUNDS]] [SCENE]")?,
    );
    let scene_path = PathBuf::from(args.next().unwrap_or_else(|| "scenes/microwave".into()));
    let bench = demo_path
        .to_str()
        .filter(|s| *s == "bench" || s.starts_with("bench:"));
    let (demo, scene) = match bench.map(|s| &s["bench".len()..]) {
        Some(rest) => {
            let mut it = rest.split(':').filter(|s| !s.is_empty());
            let seed = it.next().map(str::parse).transpose()?.unwrap_or(1);
            let rounds = it.next().map(str::parse).transpose()?.unwrap_or(3).max(1);
            let scene = lfo::scene::Scene::load(&scene_path)?;
            let params = lfo::synth::SynthParams {
                seed,
                ..Default::default()
            };
            let script = lfo::synth::Script::heat_and_return(rounds);
            (lfo::synth::generate(&scene, &script, &params)?, scene)
        }
        None => {
            let demo = lfo::demo::load(&demo_path)?;
            let scene = scene_for(&demo, &scene_path)?;
            (demo, scene)
        }
    };
    let out = run_chain(&demo, &scene, "diag", &default_matcher())?;
    // The scene's hinges (as registered) beside the ones the task turns about.
    for a in &scene.config.articulations {
        if let Some(j) = scene.articulation_axis(&a.name) {
            println!(
                "scene {}: axis {:.4?} point {:.4?}",
                a.name, j.axis, j.point
            );
        }
    }
    for s in &out.extracted.task.steps {
        if let Some(lfo::task::Joint::Revolute {
            axis,
            point,
            radius,
            angle,
        }) = &s.joint
        {
            println!(
                "task {}: axis {axis:.4?} point {point:.4?} radius {radius:.3} angle {:.1} deg",
                s.action.name(),
                angle.to_degrees()
            );
        }
    }
    for o in &out.run.outcomes {
        println!(
            "step {:2} {:<18} {:6.2}-{:6.2} s slip {:4.1} mm {} {}",
            o.index,
            o.action.name(),
            o.start,
            o.end,
            o.max_slip_mm,
            if o.ok { "ok  " } else { "FAIL" },
            o.message
        );
    }
    // Where the arm moves fast (a reconfiguration inside a Cartesian move shows here).
    for w in out.run.samples.windows(2) {
        let dt = w[1].time - w[0].time;
        if dt <= 0.0 {
            continue;
        }
        let fast = w[0]
            .joints
            .iter()
            .zip(&w[1].joints)
            .map(|(a, b)| (b - a).abs() / dt)
            .fold(0.0, f64::max);
        if fast > 1.2 {
            println!("  {:6.2} s: a joint moves at {fast:.2} rad/s", w[0].time);
        }
    }
    for s in &out.run.contact_states {
        println!("{:6.2}-{:6.2} {}", s.start, s.end, s.state);
    }
    // The tool in the frame of the microwave, with the door angle, at each state that
    // touches the door.
    if let Some(mw) = scene.object_pose("microwave") {
        for st in &out.run.contact_states {
            if !st.state.to_string().contains("door-") {
                continue;
            }
            if let Some(smp) = out.run.samples.iter().find(|s| s.time >= st.start) {
                let t = mw.inverse() * smp.tool.to_dpose();
                println!(
                    "  {:6.2} s: tool at [{:.3} {:.3} {:.3}] in the microwave's frame, door at {:.1} deg",
                    smp.time,
                    t.translation.x,
                    t.translation.y,
                    t.translation.z,
                    smp.articulations.first().copied().unwrap_or(0.0).to_degrees()
                );
            }
        }
    }
    // Where the planner's collision check sees the executed arm touch something (against
    // the scene as it starts: the door closed).
    let world = lfo::sim::world::World::new(&scene)?;
    let mut last = String::new();
    for smp in &out.run.samples {
        let hit = world
            .arm_hit(&smp.joints, &[], 0.0)
            .map(|h| format!("{} on {}", h.link, h.entity))
            .unwrap_or_default();
        if hit != last {
            println!(
                "  {:6.2} s: checker sees {}",
                smp.time,
                if hit.is_empty() { "nothing" } else { &hit }
            );
            last = hit;
        }
    }
    println!(
        "verdict: {}",
        out.verdict.reason.as_deref().unwrap_or("pass")
    );
    Ok(())
}
