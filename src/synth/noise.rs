//! Sensor noise profiles: what a real recording's observation looks like, applied to a
//! synthetic demonstration whose observation is still exact.
//!
//! A profile degrades the observation only; the exact values move into the truth (the true
//! hand path on `/truth/hand/<side>`, the true object poses on `/truth/object/<name>`, the
//! true camera in `truth.camera_to_world`). The figures of each profile and where they come
//! from are in the README (section "Noise profiles") and in [`NoiseProfile::figures`].

use crate::demo::{Demonstration, Hand, HandSample, ObjectTrack, PoseSample};
use crate::geom::Iso3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier3d::glamx::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// A named sensor noise profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NoiseProfile {
    /// The exact observation: no noise at all.
    None,
    /// A marker-based motion-capture system and a marker-tracked object.
    Mocap,
    /// A Kinect-class body tracker, an RGB-D object tracker, a hand-calibrated camera.
    Kinect,
    /// Twice every magnitude of `kinect`: a poor recording.
    Kinect2x,
}

/// The figures of a profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseFigures {
    /// Hand jitter: standard deviation per axis (m), correlated from frame to frame.
    pub hand_jitter_m: f64,
    /// Frame-to-frame correlation of the hand jitter (AR(1) coefficient).
    pub hand_jitter_corr: f64,
    /// Constant per-hand bias: standard deviation per axis (m).
    pub hand_bias_m: f64,
    /// Time constant of the tracker's smoothing (s): the reported hand lags the real one.
    pub hand_lag_s: f64,
    /// Probability that a hand frame is missing.
    pub hand_drop: f64,
    /// Occlusion bursts per second, during which the hand is reported not tracked
    /// (confidence 0, the last position held).
    pub occlusion_per_s: f64,
    /// Mean length of an occlusion burst (s).
    pub occlusion_mean_s: f64,
    /// Object position noise: standard deviation per axis (m).
    pub object_position_m: f64,
    /// Object orientation noise: standard deviation of the angle (degrees).
    pub object_angle_deg: f64,
    /// Constant per-object position bias: standard deviation per axis (m).
    pub object_bias_m: f64,
    /// Probability that an object pose is missing.
    pub object_drop: f64,
    /// Probability that an object pose is missing while a hand is within
    /// [`COVER_RADIUS_M`] of it (the hand covers it).
    pub object_covered_drop: f64,
    /// Camera calibration error: standard deviation of the position per axis (m).
    pub camera_position_m: f64,
    /// Camera calibration error: standard deviation of the rotation angle (degrees).
    pub camera_angle_deg: f64,
}

/// A hand this close to an object's centre covers it from an object tracker (m).
pub const COVER_RADIUS_M: f64 = 0.12;

impl NoiseProfile {
    /// The profile's figures.
    pub fn figures(self) -> NoiseFigures {
        let kinect = NoiseFigures {
            hand_jitter_m: 0.012,
            hand_jitter_corr: 0.6,
            hand_bias_m: 0.015,
            hand_lag_s: 0.06,
            hand_drop: 0.02,
            occlusion_per_s: 0.1,
            occlusion_mean_s: 0.4,
            object_position_m: 0.005,
            object_angle_deg: 2.0,
            object_bias_m: 0.003,
            object_drop: 0.02,
            object_covered_drop: 0.8,
            camera_position_m: 0.01,
            camera_angle_deg: 1.0,
        };
        match self {
            NoiseProfile::None => NoiseFigures {
                hand_jitter_m: 0.0,
                hand_jitter_corr: 0.0,
                hand_bias_m: 0.0,
                hand_lag_s: 0.0,
                hand_drop: 0.0,
                occlusion_per_s: 0.0,
                occlusion_mean_s: 0.0,
                object_position_m: 0.0,
                object_angle_deg: 0.0,
                object_bias_m: 0.0,
                object_drop: 0.0,
                object_covered_drop: 0.0,
                camera_position_m: 0.0,
                camera_angle_deg: 0.0,
            },
            NoiseProfile::Mocap => NoiseFigures {
                hand_jitter_m: 0.001,
                hand_jitter_corr: 0.0,
                hand_bias_m: 0.0,
                hand_lag_s: 0.0,
                hand_drop: 0.005,
                occlusion_per_s: 0.02,
                occlusion_mean_s: 0.2,
                object_position_m: 0.0005,
                object_angle_deg: 0.2,
                object_bias_m: 0.0,
                object_drop: 0.005,
                object_covered_drop: 0.1,
                camera_position_m: 0.001,
                camera_angle_deg: 0.1,
            },
            NoiseProfile::Kinect => kinect,
            NoiseProfile::Kinect2x => NoiseFigures {
                hand_jitter_m: 2.0 * kinect.hand_jitter_m,
                hand_bias_m: 2.0 * kinect.hand_bias_m,
                hand_lag_s: 2.0 * kinect.hand_lag_s,
                hand_drop: 2.0 * kinect.hand_drop,
                occlusion_per_s: 2.0 * kinect.occlusion_per_s,
                occlusion_mean_s: 2.0 * kinect.occlusion_mean_s,
                object_position_m: 2.0 * kinect.object_position_m,
                object_angle_deg: 2.0 * kinect.object_angle_deg,
                object_bias_m: 2.0 * kinect.object_bias_m,
                object_drop: 2.0 * kinect.object_drop,
                object_covered_drop: 0.9,
                camera_position_m: 2.0 * kinect.camera_position_m,
                camera_angle_deg: 2.0 * kinect.camera_angle_deg,
                ..kinect
            },
        }
    }

    /// The profile's name.
    pub fn name(self) -> &'static str {
        match self {
            NoiseProfile::None => "none",
            NoiseProfile::Mocap => "mocap",
            NoiseProfile::Kinect => "kinect",
            NoiseProfile::Kinect2x => "kinect2x",
        }
    }
}

/// A random rotation whose angle is normal with standard deviation `sigma` (rad) about a
/// uniformly random axis.
fn small_rotation(rng: &mut ChaCha8Rng, sigma: f64) -> DQuat {
    if sigma <= 0.0 {
        return DQuat::IDENTITY;
    }
    let mut n = || -> f64 { rng.sample(StandardNormal) };
    let axis = DVec3::new(n(), n(), n());
    let axis = if axis.length() > 1e-9 {
        axis.normalize()
    } else {
        DVec3::Z
    };
    DQuat::from_axis_angle(axis, n() * sigma)
}

fn normal3(rng: &mut ChaCha8Rng, sigma: f64) -> DVec3 {
    if sigma <= 0.0 {
        return DVec3::ZERO;
    }
    let mut n = || -> f64 { sigma * rng.sample::<f64, _>(StandardNormal) };
    DVec3::new(n(), n(), n())
}

/// Degrades a demonstration's observation with a profile's noise, moving the exact values
/// into its truth. The same demonstration and seed give the same bytes.
pub fn observe(demo: &mut Demonstration, profile: NoiseProfile, seed: u64) {
    let f = profile.figures();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0b5e_7a7e);
    let Demonstration { observation, truth } = demo;
    let truth = truth.get_or_insert_with(Default::default);
    truth.left = observation.left.clone();
    truth.right = observation.right.clone();
    truth.objects = observation.objects.clone();
    truth.keys.insert("noise".into(), profile.name().into());
    if profile == NoiseProfile::None {
        return;
    }
    let rate = observation.metadata.frame_rate_hz.max(1.0);
    for hand in Hand::BOTH {
        let noisy = noisy_hand(observation.hand(hand), &f, rate, &mut rng);
        *observation.hand_mut(hand) = noisy;
    }
    let true_hands = [truth.left.as_slice(), truth.right.as_slice()];
    for track in &mut observation.objects {
        *track = noisy_object(track, &true_hands, &f, &mut rng);
    }
    calibrate(demo, &f, &mut rng);
}

/// The hand track as a body tracker reports it: lagging, biased, jittered, with frames
/// missing and occlusion bursts.
fn noisy_hand(
    exact: &[HandSample],
    f: &NoiseFigures,
    rate_hz: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<HandSample> {
    if exact.is_empty() {
        return Vec::new();
    }
    let bias = normal3(rng, f.hand_bias_m);
    let innovation = f.hand_jitter_m * (1.0 - f.hand_jitter_corr * f.hand_jitter_corr).sqrt();
    let mut jitter = normal3(rng, f.hand_jitter_m);
    let alpha = if f.hand_lag_s > 0.0 {
        1.0 - (-1.0 / (rate_hz * f.hand_lag_s)).exp()
    } else {
        1.0
    };
    let mut lagged = DVec3::from_array(exact[0].position);
    let mut burst_left = 0.0;
    let mut held = DVec3::from_array(exact[0].position);
    let dt = 1.0 / rate_hz;
    let mut out = Vec::with_capacity(exact.len());
    for (i, s) in exact.iter().enumerate() {
        lagged += alpha * (DVec3::from_array(s.position) - lagged);
        jitter = f.hand_jitter_corr * jitter + normal3(rng, innovation);
        let p = lagged + bias + jitter;
        if burst_left <= 0.0
            && f.occlusion_per_s > 0.0
            && rng.random::<f64>() < f.occlusion_per_s * dt
        {
            let mean = f.occlusion_mean_s.max(dt);
            burst_left = -mean * (1.0 - rng.random::<f64>()).ln();
        }
        let ends = i == 0 || i + 1 == exact.len();
        if burst_left > 0.0 && !ends {
            burst_left -= dt;
            out.push(HandSample {
                t_ns: s.t_ns,
                position: held.to_array(),
                confidence: 0.0,
            });
            continue;
        }
        if !ends && f.hand_drop > 0.0 && rng.random::<f64>() < f.hand_drop {
            continue;
        }
        held = p;
        out.push(HandSample {
            t_ns: s.t_ns,
            position: p.to_array(),
            confidence: s.confidence,
        });
    }
    out
}

/// The distance from an object position to the nearest true hand position at time `t`.
fn nearest_hand(hands: &[&[HandSample]; 2], t: i64, p: DVec3) -> f64 {
    hands
        .iter()
        .filter_map(|h| {
            let i = h
                .partition_point(|s| s.t_ns < t)
                .min(h.len().checked_sub(1)?);
            Some((DVec3::from_array(h[i].position) - p).length())
        })
        .fold(f64::INFINITY, f64::min)
}

/// An object track as an object tracker reports it: noisy, biased, with poses missing, most
/// of them while a hand covers the object.
fn noisy_object(
    exact: &ObjectTrack,
    hands: &[&[HandSample]; 2],
    f: &NoiseFigures,
    rng: &mut ChaCha8Rng,
) -> ObjectTrack {
    let bias = normal3(rng, f.object_bias_m);
    let mut poses = Vec::with_capacity(exact.poses.len());
    for (i, p) in exact.poses.iter().enumerate() {
        let at = DVec3::from_array(p.position);
        let covered = nearest_hand(hands, p.t_ns, at) < COVER_RADIUS_M;
        let drop = if covered {
            f.object_covered_drop
        } else {
            f.object_drop
        };
        if i > 0 && drop > 0.0 && rng.random::<f64>() < drop {
            continue;
        }
        let [x, y, z, w] = p.orientation;
        let q = small_rotation(rng, f.object_angle_deg.to_radians()) * DQuat::from_xyzw(x, y, z, w);
        let pos = at + bias + normal3(rng, f.object_position_m);
        poses.push(PoseSample {
            t_ns: p.t_ns,
            position: pos.to_array(),
            orientation: q.normalize().to_array(),
        });
    }
    ObjectTrack {
        name: exact.name.clone(),
        poses,
    }
}

/// Replaces the observation's camera calibration with one off by the profile's calibration
/// error (the truth keeps the exact one).
fn calibrate(demo: &mut Demonstration, f: &NoiseFigures, rng: &mut ChaCha8Rng) {
    let Ok(Some(exact)) = demo.metadata.calibration() else {
        return;
    };
    let error = Iso3::from_parts(
        normal3(rng, f.camera_position_m),
        small_rotation(rng, f.camera_angle_deg.to_radians()),
    );
    let off = exact * error;
    demo.metadata
        .set_calibration(&Iso3::from_parts(off.translation, off.rotation.normalize()));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{generate, reaches::Noise, Script, SynthParams};

    fn exact() -> Demonstration {
        let scene = crate::scene::Scene::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave"),
        )
        .unwrap();
        let params = SynthParams {
            seed: 3,
            noise: Noise::NONE,
            ..Default::default()
        };
        generate(&scene, &Script::builtin("heat-cup").unwrap(), &params).unwrap()
    }

    #[test]
    fn kinect_noise_moves_the_observation_by_centimetres_and_keeps_the_truth_exact() {
        let clean = exact();
        let mut noisy = clean.clone();
        observe(&mut noisy, NoiseProfile::Kinect, 3);
        let truth = noisy.truth.as_ref().unwrap();
        assert_eq!(truth.right, clean.right);
        assert_eq!(truth.objects, clean.objects);
        assert_eq!(truth.keys["noise"], "kinect");
        // The tracked right hand against the true one at the same instants: bias 15 mm and
        // jitter 12 mm per axis give about 33 mm; lag adds to it while the hand moves.
        let mut sq = Vec::new();
        for s in noisy.right.iter().filter(|s| s.confidence > 0.0) {
            let t = clean.right.iter().find(|c| c.t_ns == s.t_ns).unwrap();
            sq.push(
                (DVec3::from_array(s.position) - DVec3::from_array(t.position)).length_squared(),
            );
        }
        let rms = (sq.iter().sum::<f64>() / sq.len() as f64).sqrt();
        assert!((0.015..0.08).contains(&rms), "rms {rms}");
        // Frames go missing, and the cup is lost most of the time a hand covers it.
        assert!(noisy.right.len() < clean.right.len());
        let cup = |d: &Demonstration| {
            d.objects
                .iter()
                .find(|o| o.name == "cup")
                .unwrap()
                .poses
                .len()
        };
        assert!(
            cup(&noisy) < cup(&clean) * 9 / 10,
            "{} of {}",
            cup(&noisy),
            cup(&clean)
        );
        // The calibration is off; the true camera is kept.
        assert_ne!(
            noisy.metadata.extra["camera_to_world"],
            clean.metadata.extra["camera_to_world"]
        );
        assert_eq!(
            truth.camera_to_world(),
            clean.truth.as_ref().unwrap().camera_to_world()
        );
        // Same seed, same observation; another seed, another.
        let mut again = clean.clone();
        observe(&mut again, NoiseProfile::Kinect, 3);
        assert_eq!(again, noisy);
        let mut other = clean.clone();
        observe(&mut other, NoiseProfile::Kinect, 4);
        assert_ne!(other.observation, noisy.observation);
    }

    #[test]
    fn no_noise_leaves_the_observation_as_it_was() {
        let clean = exact();
        let mut same = clean.clone();
        observe(&mut same, NoiseProfile::None, 3);
        assert_eq!(same.observation, clean.observation);
        // Twice the kinect figures in kinect2x.
        let (k, k2) = (
            NoiseProfile::Kinect.figures(),
            NoiseProfile::Kinect2x.figures(),
        );
        assert_eq!(k2.hand_jitter_m, 2.0 * k.hand_jitter_m);
        assert_eq!(k2.camera_angle_deg, 2.0 * k.camera_angle_deg);
    }
}
