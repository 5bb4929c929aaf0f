//! Prints where registration placed each object of a demonstration's scene, and the scene's
//! hinges: `cargo run --release --example diag_scene -- DEMO [SCENE]`.
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let demo_path = args.first().ok_or("usage: diag_scene DEMO [SCENE]")?;
    let scene_path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("scenes/microwave");
    let demo = lfo::demo::load(Path::new(demo_path))?;
    let (scene, reg) = lfo::chain::scene_registered(&demo, Path::new(scene_path))?;
    println!("{}", serde_json::to_string_pretty(&reg)?);
    for o in &scene.objects {
        println!("{}: {:?}", o.config.name, o.config.pose);
    }
    for a in &scene.config.articulations {
        println!("{}: {:?}", a.name, scene.articulation_axis(&a.name));
    }
    Ok(())
}
