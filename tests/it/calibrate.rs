//! `lfo calibrate`: a camera's pose by PnP from marked points, checked against a camera whose
//! pose is known (the microwave scene's, from its position and look-at point), on the marked
//! RBO frame, and on bad points files.

use super::video_common::{assert_bad, assert_ok, lfo, root};

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Runs `lfo calibrate --points POINTS [--scene SCENE] --out DIR/cal.toml`, checks it
/// succeeds, and returns its stdout, the calibration file's text and the pose it gives.
fn calibrate(
    points: &std::path::Path,
    scene: Option<&str>,
    dir: &std::path::Path,
) -> (String, String, lfo::geom::Iso3) {
    let cal = dir.join("cal.toml");
    let mut args = vec!["calibrate", "--points", points.to_str().unwrap()];
    if let Some(scene) = scene {
        args.extend(["--scene", scene]);
    }
    args.extend(["--out", cal.to_str().unwrap()]);
    let out = lfo(&args);
    assert_ok(&out);
    let text = std::fs::read_to_string(&cal).unwrap();
    let pose = lfo::demo::calibration::Calibration::load(&cal).unwrap();
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        text,
        pose,
    )
}

#[test]
fn the_scene_cameras_view_of_the_microwave_gives_its_pose_back() {
    // scenes/microwave/scene.toml: the camera at (1.6, -0.2, 1.0) looking at (0.5, 0.05, 0.1),
    // 640x576, fx = fy = 504, principal point (320, 288); OpenCV axes, world z up.
    let (eye, target) = ([1.6, -0.2, 1.0], [0.5, 0.05, 0.1]);
    let z = unit(sub(target, eye));
    let x = unit(cross(z, [0.0, 0.0, 1.0]));
    let y = cross(z, x);
    let project = |p: [f64; 3]| {
        let d = sub(p, eye);
        let (cx, cy, cz) = (dot(d, x), dot(d, y), dot(d, z));
        [504.0 * cx / cz + 320.0, 504.0 * cy / cz + 288.0]
    };
    // The microwave body's eight corners (its frame at (0.60, 0.03, 0), unturned; the body
    // 0.36 x 0.36 x 0.30 m from its front face at x = 0).
    let mut text =
        String::from("width = 640\nheight = 576\nintrinsics = [504.0, 504.0, 320.0, 288.0]\n");
    for i in 0..8 {
        let at = [
            0.36 * (i & 1) as f64,
            if i & 2 == 0 { -0.18 } else { 0.18 },
            0.30 * (i >> 2) as f64,
        ];
        let world = [0.60 + at[0], 0.03 + at[1], at[2]];
        let px = project(world);
        text.push_str(&format!(
            "[[point]]\nname = \"corner {i}\"\npixel = [{}, {}]\nobject = \"microwave\"\nat = [{}, {}, {}]\n",
            px[0], px[1], at[0], at[1], at[2]
        ));
    }
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("points.toml");
    std::fs::write(&points, text).unwrap();
    let (_, _, pose) = calibrate(&points, Some("scenes/microwave"), dir.path());
    // The written calibration reads back as the camera's pose: its position, and its optical
    // axis towards the look-at point.
    let c = pose.translation.to_array();
    assert!(sub(c, eye).iter().all(|v| v.abs() < 1e-3), "{c:?}");
    let axis = (pose.rotation * rapier3d::glamx::DVec3::Z).to_array();
    assert!(dot(axis, z) > 0.99999, "{axis:?} against {z:?}");
}

/// The reprojection RMS (px) a calibration file's header states.
fn rms_of(text: &str) -> f64 {
    text.split("reprojection RMS ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap()
}

#[test]
fn the_marked_rbo_microwave_frame_calibrates_in_front_of_the_oven() {
    let points = root().join("data/rbo/microwave01.points.toml");
    let dir = tempfile::tempdir().unwrap();
    let (stdout, text, pose) = calibrate(&points, Some("scenes/rbo-microwave"), dir.path());
    let c = pose.translation.to_array();
    // In front of the oven's front (x = 0.58), above the table, looking towards the oven.
    assert!(c[0] < 0.5 && c[2] > 0.2 && c[2] < 1.5, "{c:?}");
    let axis = (pose.rotation * rapier3d::glamx::DVec3::Z).to_array();
    assert!(axis[0] > 0.5, "{axis:?}");
    assert!(stdout.contains("RMS"), "{stdout}");
    // Five marks to about 3 px on a model made from them agree to about that.
    let rms = rms_of(&text);
    assert!(rms < 3.0, "{text}");
}

#[test]
fn the_marked_rbo_cabinet_frame_calibrates_to_a_pixel_and_sees_the_top_drawers_front() {
    let points = root().join("data/rbo/cabinet01.points.toml");
    let dir = tempfile::tempdir().unwrap();
    let (_, text, pose) = calibrate(&points, Some("scenes/rbo-cabinet"), dir.path());
    // Ten marks on a model made from the same frame: they agree to about the marking's 2 px.
    let rms = rms_of(&text);
    assert!(rms < 2.0, "{text}");
    let c = pose.translation;
    // In front of the cabinet's front (x = 0.73) and between its top and bottom, looking at it.
    assert!(c.x < 0.3 && c.z > 0.05 && c.z < 0.55, "{c:?}");
    assert!((pose.rotation * rapier3d::glamx::DVec3::Z).x > 0.8);
    // The camera stands below the top drawer's floor, whose underside faces it; the face
    // followed is the drawer's front, which hides that underside.
    let scene = lfo::scene::Scene::load(&root().join("scenes/rbo-cabinet")).unwrap();
    let k = lfo::demo::Intrinsics::from_fov(640, 480, 60.0);
    let part = lfo::chain::video::part_model(&scene, "drawer", &pose, &k).unwrap();
    let normal = lfo::track::articulated::face_normal(&part.face).unwrap();
    let eye = part
        .start
        .inverse_transform_point(rapier3d::glamx::DVec3::ZERO);
    let centre = part.face.iter().sum::<rapier3d::glamx::DVec3>() / 4.0;
    let facing = if normal.dot(eye - centre) > 0.0 {
        normal
    } else {
        -normal
    };
    assert!(facing.x < -0.99, "the face followed faces {facing:?}");
    let (w, h) = (
        (part.face[1] - part.face[0]).length(),
        (part.face[2] - part.face[1]).length(),
    );
    let (long, short) = (w.max(h), w.min(h));
    assert!(
        (long - 0.42).abs() < 1e-6 && (short - 0.064).abs() < 1e-6,
        "{w} x {h}"
    );
}

#[test]
fn bad_points_files_exit_2_naming_the_file_and_the_point() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("cal.toml");
    let run = |text: &str| {
        let p = dir.path().join("points.toml");
        std::fs::write(&p, text).unwrap();
        lfo(&[
            "calibrate",
            "--points",
            p.to_str().unwrap(),
            "--out",
            cal.to_str().unwrap(),
        ])
    };
    let point = |name: &str, px: [f64; 2], what: &str| {
        format!(
            "[[point]]\nname = \"{name}\"\npixel = [{}, {}]\n{what}\n",
            px[0], px[1]
        )
    };
    let head = "width = 640\nheight = 480\n";
    let four: String = (0..4)
        .map(|i| {
            point(
                &format!("p{i}"),
                [100.0 + 50.0 * i as f64, 100.0],
                &format!("world = [0.6, {}, 0.1]", i),
            )
        })
        .collect();
    assert_bad(
        &run(&format!(
            "{head}{}",
            point("a", [1.0, 2.0], "world = [0, 0, 0]")
        )),
        &["points.toml", "at least 4"],
    );
    assert_bad(
        &run(&format!(
            "{head}{four}{}",
            point("oven", [10.0, 10.0], "object = \"oven\"\nat = [0, 0, 0]")
        )),
        &["points.toml", "oven"],
    );
    assert_bad(
        &run(&format!(
            "{head}{four}{}",
            point("far", [900.0, 10.0], "world = [1, 1, 1]")
        )),
        &["far", "outside"],
    );
    assert_bad(
        &run(&format!(
            "{head}{four}{}",
            point("neither", [10.0, 10.0], "")
        )),
        &["neither", "world"],
    );
    assert_bad(
        &run(&format!("{head}fov_deg = 0.0\n{four}")),
        &["points.toml", "fov_deg"],
    );
    assert_bad(&run("width = 640\n"), &["points.toml"]);
    let missing = lfo(&[
        "calibrate",
        "--points",
        "/nonexistent/points.toml",
        "--out",
        cal.to_str().unwrap(),
    ]);
    assert_bad(&missing, &["/nonexistent/points.toml"]);
    assert!(!cal.exists(), "nothing is written on an error");
}
