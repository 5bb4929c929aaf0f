//! Inverse kinematics on the scene's arm: random reachable poses (made by forward kinematics
//! from random joint positions within the limits) are reached within 1 mm and 0.5 degrees with
//! the limits respected; unreachable poses are errors that say so.

use lfo::geom::{angle_between, Iso3};
use lfo::plan::SplitMix;
use lfo::scene::Scene;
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

#[test]
fn projection_turns_the_tool_upright_within_the_limits() {
    // The carry constraint: the direction that is world-up at the home posture, in the tool
    // frame, is brought back to world-up from postures 0.3 rad (each joint) off home.
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let chain = scene.chain();
    let home = scene.robot_config.home.clone();
    let axis = chain.fk(&home).rotation.inverse() * DVec3::Z;
    assert!(chain.axis_tilt(&home, axis, DVec3::Z) < 1e-9);
    let mut rng = SplitMix(7);
    for i in 0..50 {
        let mut q: Vec<f64> = home
            .iter()
            .map(|h| h + (rng.uniform() - 0.5) * 0.6)
            .collect();
        chain.clamp(&mut q);
        let before = q.clone();
        let tilt0 = chain.axis_tilt(&q, axis, DVec3::Z);
        assert!(
            chain.project_axis(&mut q, axis, DVec3::Z, 0.01, 30),
            "posture {i}: not projected (tilt {tilt0:.3} rad)"
        );
        let tilt = chain.axis_tilt(&q, axis, DVec3::Z);
        assert!(tilt <= 0.01, "posture {i}: tilt {tilt}");
        assert!(chain.within_limits(&q), "posture {i}");
        // The projection moves only as far as the tilt needs (within a few times its angle).
        let moved = lfo::plan::max_joint_delta(&q, &before);
        assert!(
            moved <= 3.0 * tilt0 + 0.05,
            "posture {i}: moved {moved} for {tilt0}"
        );
    }
}
