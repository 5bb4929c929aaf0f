//! The part tracker on rendered frames whose truth is known: a textured door turning about
//! its hinge, and a drawer front sliding out, in front of a textured wall, ray-cast here
//! independently of the tracker. The fitted joint must be the one rendered.

use lfo::demo::Intrinsics;
use lfo::geom::Iso3;
use lfo::track::articulated::{Joint, JointParams};
use lfo::track::edges::{EdgeFit, EdgeParams, EdgeTracker};
use lfo::track::part::{Occluder, PartModel, PartParams, PartTracker};
use lfo::track::roi::Image;
use rapier3d::glamx::{DMat3, DQuat, DVec3};

/// The face: 0.36 m wide (y), 0.28 m tall (z), in the part's plane x = 0, its normal +x
/// towards the camera.
const WIDTH: f64 = 0.36;
const HEIGHT: f64 = 0.28;

fn face() -> Vec<DVec3> {
    vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.0, WIDTH, 0.0),
        DVec3::new(0.0, WIDTH, HEIGHT),
        DVec3::new(0.0, 0.0, HEIGHT),
    ]
}

/// A smooth checkerboard of `cell` metres (values 60 to 200).
fn checker(u: f64, v: f64, cell: f64) -> f64 {
    let s = |x: f64| (3.0 * (x * std::f64::consts::PI / cell).sin()).tanh();
    130.0 + 70.0 * s(u) * s(v)
}

/// The camera (intrinsics, and the part's pose in its frame at rest): 0.8 m in front of the
/// face, a little to its side and above.
fn camera() -> (Intrinsics, Iso3) {
    let k = Intrinsics::from_fov(320, 240, 60.0);
    let eye = DVec3::new(0.8, 0.3, 0.3);
    let z = (DVec3::new(0.0, WIDTH / 2.0, HEIGHT / 2.0) - eye).normalize();
    let x = z.cross(DVec3::Z).normalize();
    let rot = DQuat::from_mat3(&DMat3::from_cols(x, z.cross(x), z));
    (k, Iso3::from_parts(eye, rot).inverse())
}

/// A see-through window in the face (y and z ranges, m), as a microwave door has.
type Window = Option<([f64; 2], [f64; 2])>;

/// The frame with the part moved by `motion` (in its frame at rest): the face's checker where
/// the ray meets the face outside its window, else a wall 0.3 m behind it with a coarser
/// checker.
fn render(k: &Intrinsics, start: &Iso3, motion: &Iso3, window: Window) -> Image {
    let in_window = |y: f64, z: f64| {
        window.is_some_and(|(wy, wz)| (wy[0]..=wy[1]).contains(&y) && (wz[0]..=wz[1]).contains(&z))
    };
    render_with(k, start, motion, |y, z| {
        (!in_window(y, z)).then(|| checker(y, z, 0.03))
    })
}

/// The frame with the part moved by `motion`: the face's shade at a point (y, z) of it as
/// `shade` gives it (none: see-through), else the wall behind.
fn render_with(
    k: &Intrinsics,
    start: &Iso3,
    motion: &Iso3,
    shade: impl Fn(f64, f64) -> Option<f64>,
) -> Image {
    let pose = *start * *motion;
    let inv = pose.inverse();
    let wall = start.inverse();
    let mut rgb = Vec::with_capacity((k.width * k.height * 3) as usize);
    for py in 0..k.height {
        for px in 0..k.width {
            let ray = DVec3::new((px as f64 - k.cx) / k.fx, (py as f64 - k.cy) / k.fy, 1.0);
            // The ray in the part's frame: origin and direction.
            let (o, d) = (inv * DVec3::ZERO, inv.rotation * ray);
            let on_face = (d.x.abs() > 1e-9)
                .then(|| o + d * (-o.x / d.x))
                .filter(|p| (0.0..=WIDTH).contains(&p.y) && (0.0..=HEIGHT).contains(&p.z))
                .and_then(|p| shade(p.y, p.z));
            let value = on_face.unwrap_or_else(|| {
                let (o, d) = (wall * DVec3::ZERO, wall.rotation * ray);
                let p = o + d * ((-0.3 - o.x) / d.x);
                0.6 * checker(p.y + 0.013, p.z + 0.007, 0.05) + 20.0
            });
            let g = value.clamp(0.0, 255.0) as u8;
            rgb.extend([g, g, g]);
        }
    }
    Image {
        width: k.width as usize,
        height: k.height as usize,
        rgb,
    }
}

/// Tracks the part moved by `joint` through `values`, with an occluder in some frames, and
/// returns the best fit.
fn follow(joint: Joint, values: &[f64], window: Window) -> lfo::track::articulated::JointFit {
    follow_in(joint, values, window, Iso3::IDENTITY)
}

/// As [`follow`], with the part's frame moved: the face is given in a frame where a point
/// `p` of the part's own is `moved * p`, and the fit is in that frame.
fn follow_in(
    joint: Joint,
    values: &[f64],
    window: Window,
    moved: Iso3,
) -> lfo::track::articulated::JointFit {
    let (k, start) = camera();
    let model = PartModel {
        name: "part".into(),
        face: face().into_iter().map(|p| moved * p).collect(),
        start: start * moved.inverse(),
    };
    let mut tracker = PartTracker::new(k, model, PartParams::default()).expect("tracker");
    for (i, &v) in values.iter().enumerate() {
        let image = render(&k, &start, &joint.motion(v), window);
        // A hand-sized disc over the face's middle for a third of the frames.
        let hidden = if (10..20).contains(&i) {
            vec![Occluder {
                a: [160.0, 120.0],
                b: [160.0, 120.0],
                radius: 25.0,
            }]
        } else {
            Vec::new()
        };
        tracker.step(i as f64 / 30.0, &image, &hidden);
    }
    let fits = tracker.fit(&JointParams::default());
    fits.into_iter().next().expect("a fit")
}

/// A smooth opening from 0 to `to` over `n` frames.
fn ramp(to: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| to * 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()))
        .collect()
}

#[test]
fn a_door_turned_before_the_camera_is_fitted_as_its_hinge() {
    // The hinge along the face's left edge (seen from the camera), 1 cm behind the face,
    // opening towards the camera by 40 degrees; the wall shows through a window in the door,
    // and the corners seen through it stand still.
    let truth = Joint::Revolute {
        axis: DVec3::new(0.0, 0.0, -1.0),
        point: DVec3::new(-0.01, WIDTH, 0.0),
    };
    let values = ramp(40f64.to_radians(), 40);
    let fit = follow(truth, &values, Some(([0.08, 0.28], [0.07, 0.21])));
    let moving = fit.moving.iter().filter(|m| **m).count();
    let still = fit.moving.len() - moving;
    assert!(moving >= 12 && still >= 5, "{moving} moving, {still} still");
    let Joint::Revolute { axis, point } = fit.joint else {
        panic!("fitted {:?}", fit.joint)
    };
    let sign = -axis.z.signum();
    let tilt = (axis * sign)
        .angle_between(DVec3::new(0.0, 0.0, -1.0))
        .to_degrees();
    assert!(tilt < 2.0, "axis {axis} tilted {tilt:.2} deg");
    let off = (point - DVec3::new(-0.01, WIDTH, 0.0))
        .reject_from(axis)
        .length();
    assert!(off < 0.01, "hinge {point} is {off:.4} m from the true one");
    let last = fit.values.last().copied().flatten().expect("last frame") * sign;
    assert!(
        (last - 40f64.to_radians()).abs() < 1.5f64.to_radians(),
        "opened {:.2} deg",
        last.to_degrees()
    );
    assert!(fit.rms_px < 1.0, "{} px", fit.rms_px);
    eprintln!(
        "door: axis {tilt:.2} deg off, hinge {:.1} mm off, opening {:+.2} deg off, {:.2} px, {moving} corners moving, {still} still",
        off * 1e3,
        (last - 40f64.to_radians()).to_degrees(),
        fit.rms_px
    );
}

/// A drawer front pulled 0.2 m straight out towards the camera over 30 frames.
fn drawer_pull() -> (Joint, Vec<f64>) {
    let truth = Joint::Prismatic {
        axis: DVec3::new(1.0, 0.0, 0.0),
    };
    (truth, ramp(0.2, 30))
}

#[test]
fn a_drawer_pulled_out_is_fitted_as_a_slide() {
    let (truth, values) = drawer_pull();
    let fit = follow(truth, &values, None);
    let Joint::Prismatic { axis } = fit.joint else {
        panic!("fitted {:?}", fit.joint)
    };
    assert!(axis.x.abs() > (2f64.to_radians()).cos(), "axis {axis}");
    let last = fit.values.last().copied().flatten().expect("last frame") * axis.x.signum();
    assert!((last - 0.2).abs() < 0.01, "pulled out {last:.4} m");
    eprintln!(
        "drawer: axis {:.2} deg off, travel {:+.1} mm off, {:.2} px",
        axis.x.abs().min(1.0).acos().to_degrees(),
        (last - 0.2) * 1e3,
        fit.rms_px
    );
}

#[test]
fn where_the_parts_frame_lies_changes_nothing_the_tracker_finds() {
    // The drawer of the test above, its frame once on the face and once about 2 m from it
    // and turned (as a model's link frame may lie anywhere on the part).
    let (truth, values) = drawer_pull();
    let here = follow(truth, &values, None);
    let moved = Iso3::from_parts(
        DVec3::new(0.9, -1.2, 1.5),
        DQuat::from_rotation_z(0.7) * DQuat::from_rotation_x(0.3),
    );
    let there = follow_in(truth, &values, None, moved);
    let (Joint::Prismatic { axis: a }, Joint::Prismatic { axis: b }) = (here.joint, there.joint)
    else {
        panic!("fitted {:?} and {:?}", here.joint, there.joint)
    };
    let turned = (moved.rotation * a).angle_between(b).to_degrees();
    assert!(
        turned.min(180.0 - turned) < 0.05,
        "axes {turned:.3} deg apart"
    );
    let sign = (moved.rotation * a).dot(b).signum();
    assert_eq!(here.values.len(), there.values.len());
    for (u, v) in here.values.iter().zip(&there.values) {
        match (u, v) {
            (Some(u), Some(v)) => assert!((u - sign * v).abs() < 1e-4, "{u} against {v}"),
            _ => assert_eq!(u.is_some(), v.is_some()),
        }
    }
    assert_eq!(here.moving, there.moving);
}

/// A plain door as a microwave's is: a pale frame about a dark window, no texture.
fn plain_door(y: f64, z: f64) -> Option<f64> {
    let window = (0.05..=0.27).contains(&y) && (0.05..=0.23).contains(&z);
    Some(if window { 45.0 } else { 205.0 })
}

/// The edge tracker's fit of the plain door moved by `joint` through `values`, with a
/// hand-sized disc over the window's corner for a third of the frames.
fn follow_edges(joint: Joint, values: &[f64]) -> EdgeFit {
    let (k, start) = camera();
    let model = PartModel {
        name: "door".into(),
        face: face(),
        start,
    };
    let mut tracker = EdgeTracker::new(k, model, EdgeParams::default()).expect("tracker");
    for (i, &v) in values.iter().enumerate() {
        let image = render_with(&k, &start, &joint.motion(v), plain_door);
        let hidden = if (10..20).contains(&i) {
            vec![Occluder {
                a: [200.0, 110.0],
                b: [200.0, 110.0],
                radius: 25.0,
            }]
        } else {
            Vec::new()
        };
        tracker.step(&image, &hidden);
    }
    tracker.fit()
}

#[test]
fn a_plain_door_is_followed_by_its_edges_about_its_hinge() {
    // The plain door has four corners in all (its window's), too few for the corner tracker;
    // its edges are many. Hinge along the left edge seen from the camera, opening 35 degrees
    // towards the camera.
    let truth = Joint::Revolute {
        axis: DVec3::new(0.0, 0.0, -1.0),
        point: DVec3::new(0.0, WIDTH, 0.0),
    };
    let values = ramp(35f64.to_radians(), 40);
    let fit = follow_edges(truth, &values);
    assert!(fit.points >= 30, "{} edge points", fit.points);
    let best = &fit.hypotheses[0].fit;
    let Joint::Revolute { axis, point } = best.joint else {
        panic!("fitted {:?}", best.joint)
    };
    assert!(axis.cross(DVec3::Z).length() < 1e-9, "axis {axis}");
    assert!(
        (point - DVec3::new(0.0, WIDTH, 0.0))
            .reject_from(axis)
            .length()
            < 1e-9
    );
    let sign = -axis.z.signum();
    let worst = best
        .values
        .iter()
        .zip(&values)
        .map(|(got, want)| (got.expect("every frame placed") * sign - want).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1f64.to_radians(),
        "{:.2} deg off",
        worst.to_degrees()
    );
    assert!(best.rms_px < 0.7, "{} px", best.rms_px);
    // Standing still explains the edges far worse, and so does the next hypothesis.
    assert!(fit.still_cost() > 4.0 * fit.costs()[0], "{fit:?}");
    assert!(fit.costs()[1] > 2.0 * fit.costs()[0], "{:?}", fit.costs());
    assert_eq!(lfo::chain::video::edge_problem(&fit, values.len()), None);
    eprintln!(
        "plain door by edges: {} points, worst frame {:.2} deg off, {:.2} px; costs {:?}, still {:.2}",
        fit.points,
        worst.to_degrees(),
        best.rms_px,
        fit.costs(),
        fit.still_cost()
    );
}

#[test]
fn a_plain_drawer_front_pulled_out_is_followed_by_its_edges_as_a_slide() {
    let (truth, values) = drawer_pull();
    let fit = follow_edges(truth, &values);
    let best = &fit.hypotheses[0].fit;
    let Joint::Prismatic { axis } = best.joint else {
        panic!("fitted {:?}", best.joint)
    };
    assert!(axis.x.abs() > 0.999, "axis {axis}");
    let last = best.values.last().copied().flatten().expect("last frame") * axis.x.signum();
    assert!((last - 0.2).abs() < 0.005, "pulled out {last:.4} m");
    assert!(fit.still_cost() > 4.0 * fit.costs()[0], "{fit:?}");
}

#[test]
fn a_plain_door_left_shut_is_followed_as_standing_still() {
    let truth = Joint::Revolute {
        axis: DVec3::new(0.0, 0.0, -1.0),
        point: DVec3::new(0.0, WIDTH, 0.0),
    };
    let fit = follow_edges(truth, &[0.0; 20]);
    // The best hypothesis stays within a degree of rest (or 5 mm), where nothing counts as
    // moved; none wanders far.
    for (i, f) in fit.fits().iter().enumerate() {
        let most = f
            .values
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let bound = match (i, f.joint) {
            (0, Joint::Revolute { .. }) => 1f64.to_radians(),
            (0, Joint::Prismatic { .. }) => 0.005,
            _ => 0.03,
        };
        assert!(most < bound, "{i} {:?} moved {most}", f.joint);
    }
    assert!(fit.still_cost() <= fit.costs()[0] * 1.05 + 1e-3, "{fit:?}");
    // Standing still describes it: nothing moved that the edges would have to explain.
    assert_eq!(lfo::chain::video::edge_problem(&fit, 20), None);
}
