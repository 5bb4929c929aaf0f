//! Inverse kinematics on the scene's arm: random reachable poses (made by forward kinematics
//! from random joint positions within the limits) are reached within 1 mm and 0.5 degrees with
//! the limits respected; unreachable poses are errors that say so.

use lfo::geom::{angle_between, Iso3};
use lfo::scene::Scene;
use lfo::sim::control::SplitMix;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::Path;

#[test]
fn ik_reaches_100_random_reachable_poses() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut chain = scene.chain();
    chain.rest = Some(scene.robot_config.home.clone());
    let home = scene.robot_config.home.clone();
    let mut rng = SplitMix(42);
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..100 {
        let q: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| j.lower + rng.uniform() * (j.upper - j.lower))
            .collect();
        let target = chain.fk(&q);
        let sol = chain
            .ik(&target, &home)
            .unwrap_or_else(|e| panic!("pose {i} (from q = {q:?}) not reached: {e}"));
        assert!(
            chain.within_limits(&sol),
            "pose {i}: solution outside the limits"
        );
        let got = chain.fk(&sol);
        let dp = (got.translation - target.translation).length();
        let da = angle_between(got.rotation, target.rotation);
        worst = (worst.0.max(dp), worst.1.max(da));
        assert!(dp < 1e-3, "pose {i}: {dp} m off");
        assert!(da < 0.5f64.to_radians(), "pose {i}: {da} rad off");
    }
    println!(
        "worst: {:.4} mm, {:.4} deg",
        worst.0 * 1000.0,
        worst.1.to_degrees()
    );
}

#[test]
fn unreachable_pose_is_an_error_naming_the_pose() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let chain = scene.chain();
    let far = Iso3::from_parts(DVec3::new(1.5, 0.2, 0.3), DQuat::IDENTITY);
    let err = chain.ik(&far, &scene.robot_config.home).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("unreachable") && msg.contains("1.500"),
        "{msg}"
    );
    assert!(err.position_error_mm > 300.0, "{msg}");
}
