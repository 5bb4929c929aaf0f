//! `lfo synth --render-frames`: a synthetic demonstration carries camera images of the scene
//! as the recording shows it, at the frame rate asked for, as PNG `foxglove.CompressedImage`
//! messages that read back and decode; the image changes where the door opens and changes
//! back when it closes; nothing else of the demonstration changes.

use image::RgbaImage;
use lfo::demo::{Demonstration, Reference};
use lfo::geom::Iso3;
use lfo::render::CameraModel;
use lfo::scene::Scene;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn synth(out: &Path, extra: &[&str]) -> Demonstration {
    let res = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args([
            "synth",
            "--scene",
            "scenes/microwave",
            "--script",
            "heat-cup",
            "--seed",
            "3",
            "-o",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(
        res.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    lfo::demo::load(out).expect("the demonstration reads back")
}

fn decode(data: &[u8]) -> RgbaImage {
    image::load_from_memory_with_format(data, image::ImageFormat::Png)
        .expect("the frame decodes as PNG")
        .to_rgba8()
}

/// Fraction of the pixels in a (2r+1)^2 window that differ between two images.
fn changed(a: &RgbaImage, b: &RgbaImage, at: [f64; 2], r: i64) -> f64 {
    let (cx, cy) = (at[0].round() as i64, at[1].round() as i64);
    let (mut n, mut d) = (0, 0);
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            if x < 0 || y < 0 || x >= a.width() as i64 || y >= a.height() as i64 {
                continue;
            }
            let (p, q) = (
                a.get_pixel(x as u32, y as u32),
                b.get_pixel(x as u32, y as u32),
            );
            n += 1;
            let diff: i32 = (0..3).map(|i| (p[i] as i32 - q[i] as i32).abs()).sum();
            if diff > 40 {
                d += 1;
            }
        }
    }
    d as f64 / n.max(1) as f64
}

#[test]
fn synthetic_demonstrations_carry_camera_images() {
    let dir = tempfile::tempdir().unwrap();
    let with = synth(&dir.path().join("frames.mcap"), &["--render-frames"]);
    let without = synth(&dir.path().join("plain.mcap"), &[]);

    // Nothing but the images changes.
    let mut stripped = with.clone();
    stripped.frames.clear();
    assert_eq!(stripped, without);

    // 6 images a second over the whole recording, PNG, at the camera's size.
    let (t0, t1) = with.time_range().unwrap();
    let step = 1e9 / 6.0;
    let expected = ((t1 - t0) as f64 / step).floor() as usize + 1;
    assert_eq!(with.frames.len(), expected);
    assert!(expected > 60);
    assert_eq!(with.frames[0].t_ns, t0);
    for w in with.frames.windows(2) {
        assert!(((w[1].t_ns - w[0].t_ns) as f64 - step).abs() <= 1.0);
    }
    assert!(with.frames.iter().all(|f| f.format == "png"));
    let scene = Scene::load(&root().join("scenes/microwave")).unwrap();
    let cam = scene.camera.as_ref().unwrap();
    let first = decode(&with.frames[0].data);
    assert_eq!(first.dimensions(), (cam.config.width, cam.config.height));

    // Where the door's free edge is when open, the image changes from the first frame (door
    // closed) to one after the door opened, and is back to the first when it has closed.
    let gt = with.truth.as_ref().unwrap();
    let after_open =
        gt.sections[1].start_ns + (gt.sections[1].end_ns - gt.sections[1].start_ns) / 2;
    let k = with
        .frames
        .iter()
        .position(|f| f.t_ns >= after_open)
        .unwrap();
    let open = decode(&with.frames[k].data);
    let last = decode(&with.frames[with.frames.len() - 1].data);
    assert_eq!(with.metadata.reference, Reference::Camera);
    let cam_to_world = lfo::describe::camera_to_world(&with, &scene).unwrap();
    let camera = CameraModel::from_scene(&cam.config, cam_to_world);
    let door = with.objects.iter().find(|o| o.name == "door").unwrap();
    let pose = door
        .poses
        .iter()
        .rev()
        .find(|p| p.t_ns <= with.frames[k].t_ns)
        .unwrap();
    let [x, y, z, w] = pose.orientation;
    let door_world = cam_to_world
        * Iso3::from_parts(
            DVec3::from_array(pose.position),
            DQuat::from_xyzw(x, y, z, w).normalize(),
        );
    let handle = scene.grasp("handle").unwrap();
    let edge = DVec3::from_array(handle.point);
    let mut checked = 0;
    for dz in [-0.06, 0.0, 0.06] {
        let p = door_world * (edge + DVec3::new(0.0, 0.0, dz));
        let at = camera
            .project(p)
            .expect("the open door is in front of the camera");
        let now = changed(&first, &open, at, 5);
        let back = changed(&first, &last, at, 5);
        eprintln!("door edge at {at:?}: {now:.2} changed when open, {back:.2} when closed again");
        assert!(now > 0.4, "the open door shows at {at:?}: {now}");
        assert!(back < 0.05, "the closed door is back at {at:?}: {back}");
        checked += 1;
    }
    assert_eq!(checked, 3);
    // A corner of the table near the camera, away from the door and the hands, stays put.
    let corner = camera
        .project(DVec3::new(0.95, -0.55, 0.0))
        .expect("the table corner is in front of the camera");
    assert!(corner[0] > 10.0 && corner[1] > 10.0);
    assert!(corner[0] < cam.config.width as f64 - 10.0);
    assert!(corner[1] < cam.config.height as f64 - 10.0);
    assert_eq!(changed(&first, &open, corner, 5), 0.0);
}

#[test]
fn bad_frame_options_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out: PathBuf = dir.path().join("x.mcap");
    for (args, needle) in [
        (vec!["--render-frames", "--fps", "0"], "frame rate"),
        (vec!["--render-frames", "--frame-size", "0x10"], "0x10"),
        (
            vec!["--render-frames", "--frame-size", "big"],
            "WIDTHxHEIGHT",
        ),
    ] {
        let res = Command::new(env!("CARGO_BIN_EXE_lfo"))
            .current_dir(root())
            .args([
                "synth",
                "--scene",
                "scenes/microwave",
                "--script",
                "heat-cup",
                "-o",
            ])
            .arg(&out)
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(!out.exists());
    }
}
