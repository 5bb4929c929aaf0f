//! The renderer draws what the physics sees: image content is checked where things project
//! (the cup's colour over the cup, the door's pixels moving when it opens, the hands of a
//! demonstration), an empty scene is background only, renders are bit-identical, and bad
//! input gives one clear error. A machine without a graphics adapter fails these tests with
//! the message saying what to install.

use image::RgbaImage;
use lfo::demo::{Demonstration, HandSample, Reference};
use lfo::geom::{Iso3, Pose};
use lfo::render::draw::{entity_color, Part, BACKGROUND, RIGHT_HAND};
use lfo::render::gpu::is_shade_of;
use lfo::render::mesh::shape_mesh;
use lfo::render::{
    CameraModel, DrawScene, RenderError, Renderer, RendererOptions, RunPoses, SceneFrame, View,
};
use lfo::scene::Scene;
use lfo::sim::execute::{Sample, SimRun};
use rapier3d::geometry::SharedShape;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

fn scene_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave")
}

fn scene() -> Scene {
    Scene::load(&scene_dir()).expect("the microwave scene loads")
}

/// A renderer on the best adapter; without one, the test fails saying what to install.
fn renderer() -> Renderer {
    match Renderer::new(RendererOptions::default()) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

fn rgb(img: &RgbaImage, x: i64, y: i64) -> [u8; 3] {
    let p = img.get_pixel(x as u32, y as u32).0;
    [p[0], p[1], p[2]]
}

/// Pixels of a (2r+1)^2 window around a pixel position that are shades of `color`.
fn shade_count(img: &RgbaImage, at: [f64; 2], r: i64, color: [u8; 3]) -> usize {
    let (cx, cy) = (at[0].round() as i64, at[1].round() as i64);
    let mut n = 0;
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            if x >= 0
                && y >= 0
                && (x as u32) < img.width()
                && (y as u32) < img.height()
                && is_shade_of(rgb(img, x, y), color, 0.08)
            {
                n += 1;
            }
        }
    }
    n
}

fn lfo() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lfo"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run_lfo(args: &[&str]) -> (i32, String, String) {
    let out = lfo().args(args).output().expect("lfo runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn an_empty_scene_is_background_only() {
    let mut r = renderer();
    let cam = CameraModel::look_at(DVec3::new(2.0, -1.0, 1.0), DVec3::ZERO, 0.8, 320, 240).unwrap();
    let img = r.render(&DrawScene::empty(), &cam).unwrap();
    assert_eq!((img.width(), img.height()), (320, 240));
    let bg = [BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255];
    let off = img.pixels().filter(|p| p.0 != bg).count();
    assert_eq!(off, 0, "{off} pixels differ from the background");
}

#[test]
fn the_cup_is_drawn_where_the_scene_camera_sees_it() {
    let scene = scene();
    let mut r = renderer();
    let frame = SceneFrame::new(&scene).unwrap();
    let img = frame
        .render(&mut r, &scene, View::Camera, 640, 576)
        .unwrap();
    // The cup's centre (its pose is the cylinder's centre), projected with the scene loader's
    // own camera model.
    let centre = scene.object_pose("cup").unwrap().translation;
    let cam = scene.camera.as_ref().unwrap();
    let px = cam.project(centre.to_array()).unwrap();
    let cup = entity_color("cup");
    assert_eq!(
        shade_count(&img, px, 3, cup),
        49,
        "cup colour missing at {px:?}"
    );
    // Well to the side of the cup (its image is about 11 px across) there is no cup colour.
    for dx in [-40.0, 40.0] {
        assert_eq!(shade_count(&img, [px[0] + dx, px[1]], 3, cup), 0);
    }
    // The whole image holds the cup colour only near the cup.
    let mut far = 0;
    for (x, y, p) in img.enumerate_pixels() {
        let d = ((x as f64 - px[0]).powi(2) + (y as f64 - px[1]).powi(2)).sqrt();
        if d > 30.0 && is_shade_of([p[0], p[1], p[2]], cup, 0.08) {
            far += 1;
        }
    }
    assert_eq!(far, 0);

    // From above, at another size, the cup is still where it projects.
    let top = frame.render(&mut r, &scene, View::Top, 400, 300).unwrap();
    let cam = frame.camera(&scene, View::Top, 400, 300).unwrap();
    let top_of_cup = centre + DVec3::Z * 0.045;
    let px = cam.project(top_of_cup).unwrap();
    assert_eq!(
        shade_count(&top, px, 1, cup),
        9,
        "cup colour missing from the top at {px:?}"
    );
}

#[test]
fn opening_the_door_moves_its_pixels() {
    let scene = scene();
    let mut r = renderer();
    let mut frame = SceneFrame::new(&scene).unwrap();
    let (w, h) = (640, 480);
    let cam = frame.camera(&scene, View::Front, w, h).unwrap();
    let closed = frame.render(&mut r, &scene, View::Front, w, h).unwrap();
    let closed_centre = frame.frame.entity_centre("door").unwrap();
    frame.set_articulation(&scene, "door", 1.2).unwrap();
    // The physics world's joint is where it was set.
    assert!((frame.world.articulation_position(0) - 1.2).abs() < 1e-4);
    let open = frame.render(&mut r, &scene, View::Front, w, h).unwrap();
    let open_centre = frame.frame.entity_centre("door").unwrap();
    assert!((open_centre - closed_centre).length() > 0.1);

    // From the front, the closed door's face is where it projects; opened, the cavity is there.
    let door = entity_color("door");
    let pc = cam.project(closed_centre).unwrap();
    assert_eq!(
        shade_count(&closed, pc, 3, door),
        49,
        "closed door missing at {pc:?}"
    );
    assert_eq!(
        shade_count(&open, pc, 3, door),
        0,
        "the door is still at {pc:?}"
    );
    assert_eq!(
        shade_count(&open, pc, 3, entity_color("microwave_back")),
        49
    );

    // Pixels change over the door's sweep, and only there and on the robot's side of it.
    let changed = closed
        .pixels()
        .zip(open.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 2000, "only {changed} pixels changed");
    assert!(changed < (w * h / 4) as usize, "{changed} pixels changed");

    // From above, the top edge of the door is on its closed line, then on its open one.
    let top_cam = frame.camera(&scene, View::Top, w, h).unwrap();
    let top_open = frame.render(&mut r, &scene, View::Top, w, h).unwrap();
    let edge = DVec3::Z * 0.14;
    let (tc, to) = (
        top_cam.project(closed_centre + edge).unwrap(),
        top_cam.project(open_centre + edge).unwrap(),
    );
    assert_eq!(
        shade_count(&top_open, to, 1, door),
        9,
        "open door missing from above at {to:?}"
    );
    assert_eq!(shade_count(&top_open, tc, 1, door), 0);

    // Closing it again gives the closed image back, bit for bit.
    frame.set_articulation(&scene, "door", 0.0).unwrap();
    let again = frame.render(&mut r, &scene, View::Front, w, h).unwrap();
    assert!(again == closed);
    let top_closed = frame.render(&mut r, &scene, View::Top, w, h).unwrap();
    assert_eq!(
        shade_count(&top_closed, tc, 1, door),
        9,
        "closed door missing from above at {tc:?}"
    );
    assert_eq!(shade_count(&top_closed, to, 1, door), 0);
}

#[test]
fn renders_are_bit_identical() {
    let scene = scene();
    let frame = SceneFrame::new(&scene).unwrap();
    let mut a = renderer();
    let one = frame
        .render(&mut a, &scene, View::Camera, 640, 480)
        .unwrap();
    let two = frame
        .render(&mut a, &scene, View::Camera, 640, 480)
        .unwrap();
    assert!(one == two);
    // A second renderer on the same adapter, and a frame built anew, give the same bytes.
    let mut b = renderer();
    assert_eq!(a.adapter(), b.adapter());
    let three = SceneFrame::new(&scene)
        .unwrap()
        .render(&mut b, &scene, View::Camera, 640, 480)
        .unwrap();
    assert!(one == three);
    let png1 = lfo::render::encode_png(&one).unwrap();
    let png2 = lfo::render::encode_png(&three).unwrap();
    assert_eq!(png1, png2);
    let decoded = image::load_from_memory(&png1).unwrap().to_rgba8();
    assert!(decoded == one);
}

#[test]
fn every_collider_shape_is_drawn_at_its_pose() {
    use rapier3d::math::Vector;
    let shapes: Vec<(SharedShape, [u8; 3])> = vec![
        (SharedShape::cuboid(0.05, 0.05, 0.05), [200, 40, 40]),
        (SharedShape::ball(0.05), [40, 200, 40]),
        (SharedShape::cylinder(0.05, 0.05), [40, 40, 200]),
        (SharedShape::capsule_z(0.03, 0.04), [200, 200, 40]),
        (SharedShape::cone(0.05, 0.05), [200, 40, 200]),
        (
            SharedShape::convex_hull(&[
                Vector::new(-0.05, -0.05, -0.05),
                Vector::new(0.05, -0.05, -0.05),
                Vector::new(0.0, 0.05, -0.05),
                Vector::new(0.0, 0.0, 0.06),
            ])
            .unwrap(),
            [40, 200, 200],
        ),
        (
            SharedShape::trimesh(
                vec![
                    Vector::new(-0.06, -0.06, 0.0),
                    Vector::new(0.06, -0.06, 0.0),
                    Vector::new(0.06, 0.06, 0.0),
                    Vector::new(-0.06, 0.06, 0.0),
                ],
                vec![[0, 1, 2], [0, 2, 3]],
            )
            .unwrap(),
            [120, 60, 20],
        ),
        (
            SharedShape::compound(vec![
                (
                    rapier3d::math::Pose::from_translation(Vector::new(-0.03, 0.0, 0.0)),
                    SharedShape::cuboid(0.03, 0.05, 0.05),
                ),
                (
                    rapier3d::math::Pose::from_translation(Vector::new(0.03, 0.0, 0.0)),
                    SharedShape::cuboid(0.03, 0.05, 0.05),
                ),
            ]),
            [20, 60, 120],
        ),
    ];
    let mut frame = DrawScene::empty();
    let mut centres = Vec::new();
    for (i, (shape, color)) in shapes.iter().enumerate() {
        let centre = DVec3::new((i % 4) as f64 * 0.25, (i / 4) as f64 * 0.3, 0.0);
        frame.bodies.push(lfo::render::draw::Body {
            name: format!("shape{i}"),
            pose: Iso3::from_parts(centre, DQuat::from_rotation_z(0.3)),
        });
        frame.parts.push(Part {
            body: i,
            entity: format!("shape{i}"),
            local: Iso3::IDENTITY,
            mesh: Arc::new(shape_mesh(shape.as_ref()).expect("a drawable shape")),
            color: *color,
        });
        centres.push(centre);
    }
    let mut r = renderer();
    // Looking straight down at the shapes, from high up.
    let cam = CameraModel::look_at(
        DVec3::new(0.375, 0.15, 2.0),
        DVec3::new(0.375, 0.15, 0.0),
        0.5,
        640,
        480,
    )
    .unwrap();
    let img = r.render(&frame, &cam).unwrap();
    for (i, (c, (_, color))) in centres.iter().zip(&shapes).enumerate() {
        let px = cam.project(*c).unwrap();
        let n = shade_count(&img, px, 2, *color);
        assert_eq!(
            n, 25,
            "shape {i}: colour {color:?} at {px:?} on {} of 25 pixels",
            n
        );
    }
}

#[test]
fn a_run_is_drawn_where_the_run_had_its_bodies() {
    let scene = scene();
    let frame = SceneFrame::new(&scene).unwrap();
    let (_, bodies) = lfo::sim::record::body_geometry(&frame.world);
    let poses0: Vec<Pose> = bodies
        .iter()
        .map(|b| Pose::from_dpose(&frame.frame.body_pose(&b.name).unwrap()))
        .collect();
    let cup_index = bodies.iter().position(|b| b.name == "cup").unwrap();
    let cup0 = scene.object_pose("cup").unwrap().translation;
    // The cup slides 0.2 m along +y (towards the table's edge) between 1 s and 3 s.
    let shift = DVec3::new(0.0, 0.2, 0.0);
    let sample = |time: f64, cup: DVec3| {
        let mut b = poses0.clone();
        b[cup_index].position = cup.to_array();
        Sample {
            time,
            joints: vec![],
            finger: 0.0,
            tool: Pose::default(),
            bodies: b,
            articulations: vec![],
        }
    };
    let run = SimRun {
        task: "slide".into(),
        scene: scene.config.name.clone(),
        dt: scene.dt(),
        steps: 480,
        success: true,
        failure: None,
        outcomes: vec![],
        joint_names: vec![],
        articulations: vec![],
        bodies,
        samples: vec![sample(1.0, cup0), sample(3.0, cup0 + shift)],
        contact_events: vec![],
        contact_states: vec![],
        final_object_poses: vec![],
        final_articulations: vec![],
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    lfo::sim::record::write_mcap(&run, &path).unwrap();

    let poses = RunPoses::read(&path).unwrap();
    assert_eq!(poses.range(), (1.0, 3.0));
    // The run in memory gives the same poses as its MCAP.
    let in_memory = RunPoses::from_run(&run, Path::new("run")).unwrap();
    for t in [1.0, 1.7, 3.0] {
        let (a, b) = (poses.poses_at(t).unwrap(), in_memory.poses_at(t).unwrap());
        assert_eq!(a.len(), b.len());
        for ((na, pa), (nb, pb)) in a.iter().zip(&b) {
            assert_eq!(na, nb);
            assert!((pa.translation - pb.translation).length() < 1e-9, "{na}");
            assert!(
                lfo::geom::angle_between(pa.rotation, pb.rotation) < 1e-6,
                "{na}"
            );
        }
    }
    let cam = scene.camera.as_ref().unwrap();
    let cup = entity_color("cup");
    let mut r = renderer();
    for (t, expect) in [(1.0, cup0), (2.0, cup0 + shift * 0.5), (3.0, cup0 + shift)] {
        let mut f = SceneFrame::new(&scene).unwrap();
        let moved = poses.apply(&mut f.frame, t).unwrap();
        assert_eq!(moved, f.frame.bodies.len());
        let img = f.render(&mut r, &scene, View::Camera, 640, 576).unwrap();
        let px = cam.project(expect.to_array()).unwrap();
        assert_eq!(
            shade_count(&img, px, 3, cup),
            49,
            "t = {t}: no cup at {px:?}"
        );
    }
    let gone = cam.project(cup0.to_array()).unwrap();
    let mut f = SceneFrame::new(&scene).unwrap();
    poses.apply(&mut f.frame, 3.0).unwrap();
    let img = f.render(&mut r, &scene, View::Camera, 640, 576).unwrap();
    assert_eq!(shade_count(&img, gone, 3, cup), 0);

    // Outside the run: a typed error naming the run's span, and one line from the CLI.
    assert!(matches!(
        poses.poses_at(3.5),
        Err(RenderError::TimeOutside { .. })
    ));
    let out = dir.path().join("frame.png");
    let (code, _, err) = run_lfo(&[
        "render",
        "--scene",
        "scenes/microwave",
        "--run",
        path.to_str().unwrap(),
        "--at",
        "7.5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("time 7.5 s is outside the run (1.000 s to 3.000 s)"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists());
    // Inside it, the CLI writes the frame.
    let (code, stdout, err) = run_lfo(&[
        "render",
        "--scene",
        "scenes/microwave",
        "--run",
        path.to_str().unwrap(),
        "--at",
        "3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("adapter"), "{stdout}");
    let png = image::open(&out).unwrap().to_rgba8();
    assert!(png == img);
}

#[test]
fn demonstration_hands_are_drawn_through_the_scene_camera() {
    let scene = scene();
    // The right hand 0.8 m in front of the camera (above the microwave), a little right of
    // and below the axis.
    let p_cam = [0.08, 0.05, 0.8];
    let sample = |t_ns: i64| HandSample {
        t_ns,
        position: p_cam,
        confidence: 1.0,
    };
    let mut demo = Demonstration::default();
    demo.metadata.reference = Reference::Camera;
    demo.metadata.frame_id = "camera".into();
    demo.metadata.frame_rate_hz = 30.0;
    demo.right = (0..31).map(|i| sample(i * 33_333_333)).collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("demo.mcap");
    lfo::demo::mcap::write(&demo, &path, &Default::default()).unwrap();
    let out = dir.path().join("hands.png");
    let (code, stdout, err) = run_lfo(&[
        "render",
        "--scene",
        "scenes/microwave",
        "--demo",
        path.to_str().unwrap(),
        "--at",
        "0.5",
        "-o",
        out.to_str().unwrap(),
        "--view",
        "camera",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("1 hands tracked"), "{stdout}");
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!((img.width(), img.height()), (640, 576));
    // In the camera's own image the hand lands where its camera-frame position projects.
    let c = &scene.camera.as_ref().unwrap().config;
    let px = [
        c.fx * p_cam[0] / p_cam[2] + c.cx,
        c.fy * p_cam[1] / p_cam[2] + c.cy,
    ];
    assert_eq!(
        shade_count(&img, px, 4, RIGHT_HAND),
        81,
        "no right hand at {px:?}"
    );

    let (code, _, err) = run_lfo(&[
        "render",
        "--scene",
        "scenes/microwave",
        "--demo",
        path.to_str().unwrap(),
        "--at",
        "4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("outside the demonstration (0.000 s to 1.000 s)"),
        "{err}"
    );
}

#[test]
fn the_cli_renders_the_initial_scene() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    let (code, stdout, err) = run_lfo(&[
        "render",
        "--scene",
        "scenes/microwave",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "320x240",
        "--view",
        "front",
        "--set",
        "door=1.0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("320x240, view front"), "{stdout}");
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!((img.width(), img.height()), (320, 240));
    let bg = [BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255];
    let drawn = img.pixels().filter(|p| p.0 != bg).count();
    assert!(drawn > 320 * 240 / 10, "only {drawn} pixels drawn");
}

#[test]
fn bad_input_gives_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (
            &["--view", "side"],
            "unknown view 'side'; the views are camera, front, top",
        ),
        (
            &["--size", "0x480"],
            "image size 0x480: each side must be between 1 and",
        ),
        (
            &["--size", "100000x480"],
            "image size 100000x480: each side must be between 1 and",
        ),
        (
            &["--size", "640by480"],
            "size '640by480': expected WIDTHxHEIGHT",
        ),
        (
            &["--set", "lid=1"],
            "the scene has no articulation 'lid' (it has: door)",
        ),
        (&["--backend", "metal"], "unknown graphics backend 'metal'"),
        (&["--at", "1"], "--at needs --run or --demo"),
    ];
    for (extra, expect) in cases {
        let mut args = vec!["render", "--scene", "scenes/microwave", "-o", o];
        args.extend_from_slice(extra);
        let (code, _, err) = run_lfo(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(expect), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{extra:?}: {err}");
        assert!(!out.exists());
    }
    let mut r = renderer();
    let max = r.max_side();
    assert!(r.check_size(max, 1).is_ok());
    for (w, h) in [(0, 480), (640, 0), (max + 1, 480), (100_000, 100_000)] {
        assert!(
            matches!(r.check_size(w, h), Err(RenderError::Size { .. })),
            "{w}x{h}"
        );
    }
    let cam = CameraModel::look_at(DVec3::new(1.0, 0.0, 1.0), DVec3::ZERO, 0.8, 0, 10).unwrap();
    assert!(matches!(
        r.render(&DrawScene::empty(), &cam),
        Err(RenderError::Size { .. })
    ));
    assert!(matches!(
        "side".parse::<View>(),
        Err(RenderError::UnknownView { .. })
    ));
}

#[test]
fn no_adapter_says_what_to_install() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    // Vulkan with no driver manifest to load.
    let missing = dir.path().join("none.json");
    let res = lfo()
        .args([
            "render",
            "--scene",
            "scenes/microwave",
            "--backend",
            "vulkan",
            "-o",
        ])
        .arg(&out)
        .env("VK_ICD_FILENAMES", &missing)
        .env("VK_DRIVER_FILES", &missing)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(
        err.contains("no usable graphics adapter (tried Vulkan)")
            && err.contains("apt-get install mesa-vulkan-drivers"),
        "{err}"
    );
    assert!(!out.exists());

    // No Vulkan driver and no EGL vendor: nothing at all to draw on.
    let res = lfo()
        .args(["render", "--scene", "scenes/microwave", "-o"])
        .arg(&out)
        .env("VK_ICD_FILENAMES", &missing)
        .env("VK_DRIVER_FILES", &missing)
        .env("__EGL_VENDOR_LIBRARY_FILENAMES", &missing)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(
        err.contains("no usable graphics adapter (tried Vulkan and GL)")
            && err.contains("apt-get install mesa-vulkan-drivers libegl1 libgl1-mesa-dri"),
        "{err}"
    );
    assert!(!out.exists());
}
