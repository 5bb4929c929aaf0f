//! The scene loads, the arm holds its pose, and the simulated tool frame matches the chain's
//! forward kinematics.

use lfo::scene::Scene;
use lfo::sim::world::World;
use std::path::Path;

fn scene() -> Scene {
    Scene::load(Path::new("scenes/microwave")).expect("scene loads")
}

#[test]
fn arm_holds_home_pose_and_matches_forward_kinematics() {
    let scene = scene();
    let mut w = World::new(&scene).unwrap();
    let home = scene.robot_config.home.clone();
    let fk = w.chain.fk(&home);
    let t0 = w.tool_pose();
    println!("fk {:?}\nsim {:?}", fk, t0);
    assert!((fk.translation - t0.translation).length() < 1e-4);
    for _ in 0..240 {
        w.step().unwrap();
    }
    let q = w.arm_positions();
    let t1 = w.tool_pose();
    println!("q {:?} finger {}", q, w.finger_position());
    let drift = (t1.translation - t0.translation).length();
    println!("drift {} mm", drift * 1000.0);
    assert!(drift < 1e-3, "tool drifted {drift} m");
    for (a, b) in q.iter().zip(&home) {
        assert!((a - b).abs() < 2e-3);
    }
    assert!((w.finger_position() - 0.04).abs() < 1e-3);
}
