//! Prints a demonstration's contact-state sequence as its observation shows it and as its
//! truth has it, event by event: `cargo run --release --example diag_observed -- DEMO [SCENE]`.

use lfo::chain::{observed_states, scene_for};
use lfo::validate::{describe_state, expected_from_events};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let demo_path = args.first().ok_or("usage: diag_observed DEMO [SCENE]")?;
    let scene_path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("scenes/microwave");
    let demo = lfo::demo::load(Path::new(demo_path))?;
    let scene = scene_for(&demo, Path::new(scene_path))?;
    let (observed, got) = observed_states(&demo, &scene)?;
    print_events(
        "observed",
        &observed.contact_events,
        &observed.articulation_events,
    );
    for n in &observed.notes {
        println!("note: {n}");
    }
    println!("observed states:");
    for s in &got {
        println!("  {}", describe_state(s));
    }
    if let Some(t) = &demo.truth {
        print_events("true", &t.contact_events, &t.articulation_events);
        println!("true states:");
        for s in expected_from_events(&t.contact_events, &t.articulation_events, &scene, None) {
            println!("  {}", describe_state(&s));
        }
    }
    Ok(())
}

fn print_events(
    what: &str,
    contacts: &[lfo::demo::ContactEvent],
    articulations: &[lfo::demo::ArticulationEvent],
) {
    println!("{what} events:");
    for e in contacts {
        println!(
            "  {:8.3} {:?} {}-{}",
            e.t_ns as f64 * 1e-9,
            e.change,
            e.a,
            e.b
        );
    }
    for e in articulations {
        println!("  {:8.3} {} {}", e.t_ns as f64 * 1e-9, e.name, e.state);
    }
}
