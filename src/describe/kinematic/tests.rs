use super::*;

fn scene() -> Scene {
    Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/microwave"
    )))
    .unwrap()
}

/// A hand path through `waypoints` (straight between them, 30 points a segment, 1/30 s
/// apart), one segment per leg.
fn legs(waypoints: &[DVec3]) -> (Vec<PathPoint>, Vec<Segment>) {
    let mut path = Vec::new();
    let mut segments = Vec::new();
    let dt: i64 = 33_333_333;
    for (i, w) in waypoints.windows(2).enumerate() {
        let start = path.len();
        for k in 0..30 {
            let s = k as f64 / 29.0;
            let p = w[0] + (w[1] - w[0]) * s;
            path.push(PathPoint {
                t_ns: (start + k) as i64 * dt,
                position: p.to_array(),
            });
        }
        segments.push(Segment {
            index: i,
            start_frame: start,
            end_frame: path.len(),
            start_ns: start as i64 * dt,
            end_ns: (path.len() - 1) as i64 * dt,
        });
    }
    (path, segments)
}

/// Three legs as two segments, the last two legs one: the grasp blended into what follows.
fn last_two_as_one(segments: &[Segment]) -> Vec<Segment> {
    vec![
        segments[0],
        Segment {
            index: 1,
            start_frame: segments[1].start_frame,
            end_frame: segments[2].end_frame,
            start_ns: segments[1].start_ns,
            end_ns: segments[2].end_ns,
        },
    ]
}

fn texts(path: &[PathPoint], segments: &[Segment]) -> Vec<String> {
    KinematicDescriber::default()
        .describe(path, segments, &scene())
        .unwrap()
        .into_iter()
        .map(|d| d.text)
        .collect()
}

#[test]
fn a_take_that_blends_into_the_lift_after_stopping_short_is_a_take() {
    // The scene's cup stands at (0.38, 0.42), its grasp point 3 cm above its centre
    // (z 0.075). The hand stops 9 cm short of it (farther than `near`, 8 cm), then in one
    // motion comes to 1 cm from the grasp point and rises 10 cm towards the microwave.
    let grasp = DVec3::new(0.38, 0.42, 0.075);
    let short = grasp + DVec3::new(-0.09, 0.0, 0.0);
    let at = grasp + DVec3::new(-0.01, 0.0, 0.0);
    let start = DVec3::new(0.1, 0.0, 0.3);
    let (path, segments) = legs(&[start, short, at, at + DVec3::new(0.1, -0.2, 0.1)]);
    let merged = last_two_as_one(&segments);
    assert_eq!(texts(&path, &merged), ["reach for the cup", "take the cup"]);
}

/// The texts of a reach for the cup, one segment that lifts it by `lift`, moves it
/// `across` and lowers it to `end_height` above where it was taken (m), and a leg away.
fn lifted_and_lowered(lift: f64, across: f64, end_height: f64) -> Vec<String> {
    let grasp = DVec3::new(0.38, 0.42, 0.075);
    let up = grasp + DVec3::new(0.5 * across, 0.0, lift);
    let down = grasp + DVec3::new(across, 0.0, end_height);
    let away = down + DVec3::new(-0.2, 0.0, 0.15);
    let (path, legs) = legs(&[DVec3::new(0.1, 0.0, 0.3), grasp, up, down, away]);
    let one = Segment {
        index: 1,
        start_frame: legs[1].start_frame,
        end_frame: legs[2].end_frame,
        start_ns: legs[1].start_ns,
        end_ns: legs[2].end_ns,
    };
    let last = Segment {
        index: 2,
        ..legs[3]
    };
    texts(&path, &[legs[0], one, last])
}

#[test]
fn a_take_that_sets_the_cup_down_again_in_the_same_segment_puts_it_in_the_next() {
    // Taken and set down again 10 cm on in one segment: the hand that leaves puts it.
    assert_eq!(
        lifted_and_lowered(0.1, 0.1, 0.0),
        [
            "reach for the cup",
            "take the cup",
            "put the cup on the table"
        ]
    );
    // Lowered to 5 cm above the table only, the cup is still held: the hand carries it.
    assert_eq!(
        lifted_and_lowered(0.1, 0.1, 0.05),
        ["reach for the cup", "take the cup", "carry the cup"]
    );
    // Lifted 5 cm and lowered again 1 cm on (under a microwave's roof): still held.
    assert_eq!(
        lifted_and_lowered(0.05, 0.01, 0.005),
        ["reach for the cup", "take the cup", "carry the cup"]
    );
    // Lifted 10 cm and lowered all the way where it was taken: a set-down asks for a move
    // across, so this hand still holds it.
    assert_eq!(
        lifted_and_lowered(0.1, 0.01, 0.0),
        ["reach for the cup", "take the cup", "carry the cup"]
    );
}

/// The texts of a take of the cup (lifted 7 cm), a carry, a lowering of 4 cm that leaves
/// its bottom 3 cm above the table (farther than `rest`, 2.5 cm), and a last leg `then`.
fn lowered_short(then: DVec3) -> Vec<String> {
    let grasp = DVec3::new(0.38, 0.42, 0.075);
    let up = grasp + DVec3::new(0.0, 0.0, 0.07);
    let over = up + DVec3::new(0.15, -0.1, 0.0);
    let low = over - DVec3::new(0.0, 0.0, 0.04);
    let (path, segments) = legs(&[DVec3::new(0.1, 0.0, 0.3), grasp, up, over, low, low + then]);
    texts(&path, &segments)
}

#[test]
fn a_hand_that_lowers_the_cup_and_rises_from_there_put_it_down() {
    // The hand rises 8 cm from where it stopped: it let go there, 3 cm above the table as
    // the hand is seen.
    let t = lowered_short(DVec3::new(-0.05, 0.0, 0.08));
    assert_eq!(
        t[..4],
        [
            "reach for the cup",
            "take the cup",
            "carry the cup",
            "put the cup on the table"
        ]
    );
    // The hand goes on level from there: it still holds the cup.
    let t = lowered_short(DVec3::new(-0.2, 0.0, 0.0));
    assert_eq!(t[3..], ["nothing", "carry the cup"]);
}

#[test]
fn a_hand_that_stops_short_and_only_passes_the_cup_takes_nothing() {
    // As above, but the hand passes 6 cm from the grasp point and does not rise: no take.
    let grasp = DVec3::new(0.38, 0.42, 0.075);
    let short = grasp + DVec3::new(-0.09, 0.0, 0.0);
    let by = grasp + DVec3::new(-0.02, -0.057, 0.0);
    let (path, segments) = legs(&[
        DVec3::new(0.1, 0.0, 0.3),
        short,
        by,
        by + DVec3::new(0.1, -0.3, 0.0),
    ]);
    let merged = last_two_as_one(&segments);
    let t = texts(&path, &merged);
    assert_eq!(t[0], "reach for the cup");
    assert!(!t[1].starts_with("take"), "{t:?}");
}

#[test]
fn a_hand_hovering_over_a_cup_it_set_down_does_not_take_it() {
    // Take the cup (grasp point 3 cm above its centre, which stands on the table), set it
    // down 15 cm along y, rise 8 cm, drift, come back to 7.5 cm straight above the grasp
    // point (inside `near`, 8 cm, but 6 cm above the cup's top) and leave: no second take.
    let grasp = DVec3::new(0.38, 0.42, 0.075);
    let put = grasp + DVec3::new(0.0, -0.15, 0.0);
    let start = DVec3::new(0.1, 0.0, 0.3);
    let up = DVec3::new(0.0, 0.0, 1.0);
    let hover = [
        start,
        grasp,
        grasp + DVec3::new(0.0, -0.08, 0.1),
        put,
        put + up * 0.08,
        put + DVec3::new(0.03, -0.1, 0.11),
        put + up * 0.075,
        start,
    ];
    let (path, segments) = legs(&hover);
    let t = texts(&path, &segments);
    assert_eq!(
        t[..3],
        [
            "reach for the cup",
            "take the cup",
            "put the cup on the table"
        ]
    );
    assert!(t[3..].iter().all(|s| !s.starts_with("take")), "{t:?}");
    // Coming back down to the cup and lifting it is a second take.
    let mut again = hover.to_vec();
    again.splice(6.., [put, put + up * 0.1]);
    let (path, segments) = legs(&again);
    let t = texts(&path, &segments);
    assert_eq!(t[5..], ["reach for the cup", "take the cup"], "{t:?}");
}

/// The handle's grasp point with the door closed, and the door's hinge: a point on it and
/// its axis.
fn handle_and_hinge(s: &Scene) -> (DVec3, DVec3, DVec3) {
    let g = s.grasp("handle").unwrap();
    let handle = s.link_pose("microwave", Some("door")).unwrap() * DVec3::from_array(g.point);
    let hinge = s.articulation_axis("door").unwrap();
    (
        handle,
        DVec3::from_array(hinge.point),
        DVec3::from_array(hinge.axis),
    )
}

#[test]
fn a_door_opens_only_when_the_hand_swings_it_open_far_enough() {
    let (handle, c, axis) = handle_and_hinge(&scene());
    let about = |deg: f64| {
        c + rapier3d::glamx::DQuat::from_axis_angle(axis, deg.to_radians()) * (handle - c)
    };
    let start = handle + DVec3::new(-0.3, -0.2, 0.1);
    // Reach the handle, then swing it 80 degrees open along the door's circle.
    let mut swing = vec![start, handle];
    swing.extend((1..=8).map(|k| about(10.0 * k as f64)));
    let (path, mut segments) = legs(&swing);
    let last = *segments.last().unwrap();
    segments.truncate(2);
    segments[1].end_frame = last.end_frame;
    segments[1].end_ns = last.end_ns;
    let t = texts(&path, &segments);
    assert_eq!(
        t,
        [
            "reach for the handle of the microwave door",
            "open the microwave door"
        ]
    );
    // Reach the handle, then drift 8 cm off it, 3 cm of them the way the door opens and
    // the rest away from the hinge: a turn of about 4 degrees (the door counts as open from
    // 10), no opening.
    let out = radial(handle, c, axis).normalize();
    let drift = handle + out * 0.074 + axis.cross(out) * 0.03;
    let (path, segments) = legs(&[start, handle, drift]);
    let t = texts(&path, &segments);
    assert!(!t[1].starts_with("open"), "{t:?}");
}

#[test]
fn a_hand_that_swings_off_the_door_circle_does_not_turn_the_door() {
    let (handle, c, axis) = handle_and_hinge(&scene());
    let out = radial(handle, c, axis).normalize();
    // Swings of 60 degrees about the hinge, one 1 cm off the handle's circle (the hand
    // holds the handle), one 8 cm outside it (the hand moves near the door, not with it).
    let swing = |off: f64| {
        let from = handle + out * off;
        let mut w = vec![handle + DVec3::new(-0.3, -0.2, 0.1), handle];
        w.extend((0..=6).map(|k| {
            c + rapier3d::glamx::DQuat::from_axis_angle(axis, (10.0 * k as f64).to_radians())
                * (from - c)
        }));
        let (path, mut segments) = legs(&w);
        let last = *segments.last().unwrap();
        segments.truncate(2);
        segments[1].end_frame = last.end_frame;
        segments[1].end_ns = last.end_ns;
        texts(&path, &segments)
    };
    assert_eq!(swing(0.01)[1], "open the microwave door");
    let t = swing(0.08);
    assert!(!t[1].starts_with("open"), "{t:?}");
}

#[test]
fn a_cup_in_the_microwave_rests_on_its_floor_even_when_seen_low() {
    let s = scene();
    // The microwave stands at x 0.60, y 0.03; its floor's top is at z 0.02, the table's at
    // 0. A cup (half height 0.045) seen 1.5 cm low inside it is still on the floor: the
    // floor covers the table there.
    let half = 0.045;
    for z in [0.02, 0.005, 0.035] {
        let c = DVec3::new(0.78, 0.03, z + half);
        assert_eq!(
            resting_surface(&s, c, half, 0.025).as_deref(),
            Some("microwave_floor"),
            "bottom at z = {z}"
        );
    }
    // Beside the microwave the table holds it.
    let c = DVec3::new(0.35, -0.4, half + 0.005);
    assert_eq!(
        resting_surface(&s, c, half, 0.025).as_deref(),
        Some("table_top")
    );
    // Held 5 cm above the floor it rests on nothing.
    let c = DVec3::new(0.78, 0.03, 0.07 + half);
    assert_eq!(resting_surface(&s, c, half, 0.025), None);
}

/// A move of the cup 20 cm across: where it rests (A), where it goes (B), the hand's grip
/// above the cup's origin, and how high it is lifted.
fn cup_move(s: &Scene) -> (DVec3, DVec3, DVec3, DVec3) {
    let a = s.object_pose("cup").unwrap().translation;
    (
        a,
        a - DVec3::Y * 0.2,
        DVec3::new(0.0, 0.0, 0.03),
        DVec3::Z * 0.1,
    )
}

/// The words for the hand path `path` with the cup tracked at `poses`.
fn words_with_cup_track(
    s: &Scene,
    path: &[PathPoint],
    segments: &[Segment],
    poses: &[(i64, crate::geom::Iso3)],
) -> Vec<String> {
    let tracked = Tracked {
        parts: Vec::new(),
        objects: vec![crate::scene::tracked::object_support(s, "cup", poses).unwrap()],
        one_view: None,
    };
    KinematicDescriber::default()
        .describe_seen(path, &tracked, segments, s)
        .unwrap()
        .into_iter()
        .map(|d| d.text)
        .collect()
}

#[test]
fn a_put_while_the_hand_is_lost_is_seen_in_the_objects_track() {
    // The hand reaches the cup, takes it and carries it 20 cm across, lifted; the body
    // tracker loses the hand while it sets the cup down (no hand sample in that segment);
    // the object tracker sees the cup come to rest there. The object's track makes it a put.
    let s = scene();
    let (a, b, grip, lift) = cup_move(&s);
    let (mut path, segments) = legs(&[
        a + grip + DVec3::new(-0.3, 0.0, 0.2),
        a + grip,
        b + grip + lift,
        b + grip,
        b + grip + DVec3::new(-0.3, 0.0, 0.2),
    ]);
    let lost = segments[2];
    path.retain(|p| p.t_ns < lost.start_ns || p.t_ns > lost.end_ns);
    let mut poses = Vec::new();
    for p in &path {
        let cup = if p.t_ns < segments[1].start_ns {
            Some(a)
        } else if p.t_ns <= segments[1].end_ns {
            Some(DVec3::from_array(p.position) - grip)
        } else {
            None
        };
        if let Some(c) = cup {
            poses.push((p.t_ns, crate::geom::Iso3::from_translation(c)));
        }
    }
    // Seen at rest at B from half a second into the lost segment to the end.
    let dt = 33_333_333;
    let mut t = lost.start_ns + 500_000_000;
    while t <= segments[3].end_ns {
        poses.push((t, crate::geom::Iso3::from_translation(b)));
        t += dt;
    }
    let words = words_with_cup_track(&s, &path, &segments, &poses);
    assert_eq!(words[..2], ["take the cup", "carry the cup"], "{words:?}");
    assert_eq!(words[2], "put the cup on the table", "{words:?}");
}

#[test]
fn a_take_while_the_hand_is_lost_is_seen_in_the_objects_track() {
    // The hand stops 12 cm short of the cup; the body tracker then loses it for a whole
    // segment, in which it takes the cup and lifts it (the object tracker, the hand over the
    // cup, loses the cup too once it has left the table); the hand is seen again carrying it
    // 20 cm across and setting it down. An object leaves its rest only in a hand: the unseen
    // segment is the take.
    let s = scene();
    let (a, b, grip, lift) = cup_move(&s);
    let (mut path, segments) = legs(&[
        a + grip + DVec3::new(-0.3, 0.0, 0.2),
        a + grip + DVec3::new(-0.12, 0.0, 0.0),
        a + grip + lift,
        b + grip + lift,
        b + grip,
        b + grip + DVec3::new(-0.3, 0.0, 0.2),
    ]);
    let lost = segments[1];
    path.retain(|p| p.t_ns < lost.start_ns || p.t_ns > lost.end_ns);
    let mut poses = Vec::new();
    let dt = 33_333_333;
    // At rest until 0.4 s into the lost segment, then not seen until the hand is again.
    let mut t = 0;
    while t <= lost.start_ns + 400_000_000 {
        poses.push((t, crate::geom::Iso3::from_translation(a)));
        t += dt;
    }
    for p in path.iter().filter(|p| p.t_ns > lost.end_ns) {
        let cup = if p.t_ns <= segments[3].end_ns {
            DVec3::from_array(p.position) - grip
        } else {
            b
        };
        poses.push((p.t_ns, crate::geom::Iso3::from_translation(cup)));
    }
    let words = words_with_cup_track(&s, &path, &segments, &poses);
    assert_eq!(words[1], "take the cup", "{words:?}");
    assert_eq!(words[2], "carry the cup", "{words:?}");
    assert_eq!(words[3], "put the cup on the table", "{words:?}");
}
