//! Scenes: `lfo::scene::Scene::load` on a fuzzed `scene.toml`. The scratch folder mirrors the
//! repository's layout, `scenes/microwave/scene.toml` beside `microwave.urdf` and
//! `robots/panda/panda.urdf` two levels up, so that the seed (the microwave scene) resolves its
//! URDFs and the checks after parsing are reached. Any `Err` is accepted.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

const PANDA_URDF: &str = include_str!("../../robots/panda/panda.urdf");
const MICROWAVE_URDF: &str = include_str!("../../scenes/microwave/microwave.urdf");

static FILE: OnceLock<PathBuf> = OnceLock::new();

fn setup() -> PathBuf {
    let root = common::scratch_dir("scene");
    let robot = root.join("robots/panda");
    let scene = root.join("scenes/microwave");
    std::fs::create_dir_all(&robot).expect("robot dir");
    std::fs::create_dir_all(&scene).expect("scene dir");
    common::write(&robot.join("panda.urdf"), PANDA_URDF.as_bytes());
    common::write(&scene.join("microwave.urdf"), MICROWAVE_URDF.as_bytes());
    scene.join("scene.toml")
}

fuzz_target!(|data: &[u8]| {
    let path = FILE.get_or_init(setup);
    common::write(path, data);
    let _ = lfo::scene::Scene::load(path);
});
