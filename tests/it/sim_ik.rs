//! Inverse kinematics on the scene's arm: random reachable poses (made by forward kinematics
//! from random joint positions within the limits) are reached within 1 mm and 0.5 degrees with
//! the limits respected; unreachable poses are errors that say so; a followed path gives joint
//! velocities that do not chatter.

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

/// Joint positions that follow a 30 cm straight line of the tool, turning it by 1 rad on the
/// way, and back (minimum jerk over one second each way, sampled at 120 Hz) from joints `q0`,
/// each sample solved from the one before by `solve`: those of the way back (the way there
/// takes the arm from a random posture to where it settles about its preferred one). None
/// where a sample is not reached.
fn follow_line(
    chain: &lfo::robot::Chain,
    q0: &[f64],
    dir: DVec3,
    solve: impl Fn(&Iso3, &mut [f64]) -> bool,
) -> Option<Vec<Vec<f64>>> {
    let start = chain.fk(q0);
    let mut q = q0.to_vec();
    let mut out = Vec::new();
    for k in 1..=240 {
        let s = (if k <= 120 { k } else { 240 - k }) as f64 / 120.0;
        let s = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        let turn = DQuat::from_axis_angle(dir.any_orthonormal_vector(), 1.0 * s);
        let target = Iso3::from_parts(start.translation + dir * 0.3 * s, turn * start.rotation);
        if !solve(&target, &mut q) {
            return None;
        }
        if k >= 120 {
            out.push(q.clone());
        }
    }
    Some(out)
}

/// Steps at which a joint's velocity jumps up and down again by more than 0.3 rad/s in
/// consecutive samples (commands that chatter).
fn alternations(qs: &[Vec<f64>], dt: f64) -> usize {
    let vel: Vec<Vec<f64>> = qs
        .windows(2)
        .map(|w| w[1].iter().zip(&w[0]).map(|(a, b)| (a - b) / dt).collect())
        .collect();
    vel.windows(3)
        .map(|w| {
            (0..w[0].len())
                .filter(|&j| {
                    let (d1, d2) = (w[1][j] - w[0][j], w[2][j] - w[1][j]);
                    d1 * d2 < 0.0 && d1.abs().min(d2.abs()) > 0.3
                })
                .count()
        })
        .sum()
}

#[test]
fn a_followed_line_gives_joint_velocities_that_do_not_chatter() {
    // Each sample pulls the arm towards its preferred posture once, however many iterations
    // it needs, so the joints' velocities along a smooth tool path are smooth too.
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut chain = scene.chain();
    chain.rest = Some(scene.robot_config.home.clone());
    let mut rng = SplitMix(7);
    let (mut lines, mut chatter, mut chatter_iterated) = (0, 0, 0);
    for _ in 0..40 {
        let q0: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| {
                let (lo, hi) = (j.lower.max(-2.5), j.upper.min(2.5));
                lo + (0.2 + 0.6 * rng.uniform()) * (hi - lo)
            })
            .collect();
        let dir = DVec3::new(
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
        )
        .normalize();
        let followed = follow_line(&chain, &q0, dir, |t, q| chain.ik_follow(t, q, 60));
        let iterated = follow_line(&chain, &q0, dir, |t, q| chain.ik_iterate(t, q, 60));
        if let (Some(f), Some(i)) = (followed, iterated) {
            lines += 1;
            chatter += alternations(&f, 1.0 / 120.0);
            chatter_iterated += alternations(&i, 1.0 / 120.0);
        }
    }
    println!(
        "{lines} lines followed: {chatter} chattering steps, {chatter_iterated} with the pull in every iteration"
    );
    assert!(lines >= 15, "only {lines} of 40 lines could be followed");
    assert_eq!(chatter, 0, "{chatter} chattering steps over {lines} lines");
    // The count sees chatter where there is some: with the pull in every iteration.
    assert!(
        chatter_iterated > 0,
        "no chatter seen with the pull in every iteration"
    );
}
