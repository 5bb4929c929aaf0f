//! The bad-input corpus: every case is a file (or argument) a user could hand lfo, made wrong in
//! one way. Each must give its exit code (2 for bad input, 1 for an unreachable target), one
//! line on stderr naming the file and the problem, nothing on stdout, and no panic. Crashing
//! inputs found by fuzzing (`fuzz/`) are kept beside this file and join the corpus.

mod properties;

use std::path::{Path, PathBuf};
use std::process::Command;

use lfo::demo::{Demonstration, Section};

/// One bad input and what lfo must say about it.
struct Case {
    /// What is wrong, in a few words.
    name: String,
    /// The lfo command line.
    args: Vec<String>,
    /// Words the one-line message must hold (the file and the problem).
    needles: Vec<String>,
    /// The expected exit code.
    code: i32,
}

fn case(name: &str, args: &[&str], needles: &[&str]) -> Case {
    Case {
        name: name.to_owned(),
        args: args.iter().map(|s| s.to_string()).collect(),
        needles: needles.iter().map(|s| s.to_string()).collect(),
        code: 2,
    }
}

fn root(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .to_string_lossy()
        .into_owned()
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The committed default demonstration, read through the library.
fn default_demo() -> Demonstration {
    lfo::demo::mcap::read(Path::new(&root("scenes/microwave/demos/heat-cup.mcap"))).unwrap()
}

/// Writes a demonstration uncompressed (so that single bytes can be found and changed).
fn write_demo(dir: &Path, name: &str, demo: &Demonstration) -> PathBuf {
    let p = dir.join(name);
    let options = lfo::demo::mcap::WriteOptions {
        compression: None,
        foxglove: false,
    };
    lfo::demo::mcap::write(demo, &p, &options).unwrap();
    p
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A demonstration changed by `edit`, written as `name`, with a case running `command` on it.
fn demo_case(
    dir: &Path,
    name: &str,
    command: &str,
    needles: &[&str],
    edit: impl FnOnce(&mut Demonstration),
) -> Case {
    let mut demo = default_demo();
    edit(&mut demo);
    let p = write_demo(dir, name, &demo);
    let mut n = vec![name];
    n.extend_from_slice(needles);
    let mut c = case(name, &[command, &s(&p)], &n);
    if command == "validate" || command == "run" {
        c.args.extend(["--scene".into(), root("scenes/microwave")]);
    }
    if command == "run" {
        c.args
            .extend(["--out".into(), s(&dir.join(format!("{name}.out")))]);
    }
    c
}

/// Writes an MCAP file record by record with the `mcap` crate (for what lfo's writer never
/// writes: unknown profiles, channels without messages).
fn raw_mcap(path: &Path, profile: &str, channels: &[(&str, &[&[u8]])]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile(profile)
        .create(file)
        .unwrap();
    for (topic, messages) in channels {
        let schema = w.add_schema("lfo.HandSample", "jsonschema", b"{}").unwrap();
        let ch = w
            .add_channel(schema, topic, "json", &Default::default())
            .unwrap();
        for (i, m) in messages.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: i as u32,
                log_time: i as u64,
                publish_time: i as u64,
            };
            w.write_to_known_channel(&header, m).unwrap();
        }
    }
    w.finish().unwrap();
}

/// The byte offset of the first occurrence of `needle` in `hay`.
fn find(hay: &[u8], needle: &[u8]) -> usize {
    hay.windows(needle.len())
        .position(|w| w == needle)
        .expect("pattern in file")
}

fn mcap_container_cases(d: &Path) -> Vec<Case> {
    let good = write_demo(d, "good.mcap", &default_demo());
    let bytes = std::fs::read(&good).unwrap();
    let mut out = vec![case(
        "empty MCAP",
        &["info", &s(&write(d, "empty.mcap", b""))],
        &["empty.mcap", "empty"],
    )];
    let first_msg = find(&bytes, b"\"t_ns\"");
    let t = write(d, "truncated.mcap", &bytes[..first_msg + 200]);
    out.push(case(
        "MCAP truncated in a chunk",
        &["split", &s(&t)],
        &["truncated.mcap"],
    ));
    let mut magic = bytes.clone();
    magic[1..5].copy_from_slice(b"XXXX");
    let m = write(d, "magic.mcap", &magic);
    out.push(case("bad magic", &["info", &s(&m)], &["magic.mcap"]));
    // One digit of one hand position changed: still valid JSON, so only the CRC sees it.
    let mut crc = bytes.clone();
    let at = find(&crc[first_msg..], b"\"x\":") + first_msg + 4;
    let digit = crc[at..].iter().position(u8::is_ascii_digit).unwrap() + at;
    crc[digit] = if crc[digit] == b'1' { b'2' } else { b'1' };
    let c = write(d, "crc.mcap", &crc);
    out.push(case(
        "wrong chunk CRC",
        &["split", &s(&c)],
        &["crc.mcap", "CRC"],
    ));
    let mut zeroed = bytes.clone();
    zeroed[first_msg..first_msg + 64].fill(0);
    let z = write(d, "zeroed.mcap", &zeroed);
    out.push(case(
        "64 zeroed bytes in a chunk",
        &["info", &s(&z)],
        &["zeroed.mcap"],
    ));
    // A record length field of 2 GB: the first record after the magic is the header.
    let mut long = bytes.clone();
    long[9..17].copy_from_slice(&0x8000_0000u64.to_le_bytes());
    let l = write(d, "length.mcap", &long);
    out.push(case(
        "a 2 GB length field",
        &["info", &s(&l)],
        &["length.mcap"],
    ));
    let p = d.join("profile.mcap");
    raw_mcap(&p, "xyz-robotics", &[("/chatter", &[b"{}"])]);
    out.push(case(
        "unknown profile",
        &["info", &s(&p)],
        &["profile.mcap", "xyz-robotics"],
    ));
    let p = d.join("silent.mcap");
    raw_mcap(&p, "", &[("/lfo/hand/right", &[])]);
    out.push(case(
        "a hand channel with no messages",
        &["split", &s(&p)],
        &["silent.mcap", "/lfo/hand/right", "no messages"],
    ));
    let p = d.join("notjson.mcap");
    raw_mcap(&p, "", &[("/lfo/hand/right", &[b"{ not json"])]);
    out.push(case(
        "a hand message that is not JSON",
        &["split", &s(&p)],
        &["notjson.mcap", "/lfo/hand/right", "message"],
    ));
    let p = d.join("infinite.mcap");
    let msg: &[u8] = br#"{"t_ns": 0, "position": {"x": 1e999, "y": 0, "z": 0}, "confidence": 1}"#;
    raw_mcap(&p, "", &[("/lfo/hand/right", &[msg, msg])]);
    out.push(case(
        "an infinite position",
        &["split", &s(&p)],
        &["infinite.mcap", "/lfo/hand/right"],
    ));
    let p = d.join("zero-rate.mcap");
    let meta: &[u8] =
        br#"{"source": "t", "frame_rate_hz": 0, "reference": "world", "frame_id": "world"}"#;
    let hand = |t: u64| {
        format!(r#"{{"t_ns": {t}, "position": {{"x": 0, "y": 0, "z": 1}}, "confidence": 1}}"#)
            .into_bytes()
    };
    let hands = [hand(0), hand(33_000_000), hand(66_000_000)];
    let hands: Vec<&[u8]> = hands.iter().map(|h| h.as_slice()).collect();
    raw_mcap(
        &p,
        "",
        &[("/lfo/metadata", &[meta]), ("/lfo/hand/right", &hands)],
    );
    out.push(case(
        "a frame rate of 0 Hz",
        &["info", &s(&p)],
        &["zero-rate.mcap", "frame rate 0 Hz"],
    ));
    out
}

fn mcap_content_cases(d: &Path) -> Vec<Case> {
    let mut out = Vec::new();
    out.push(demo_case(
        d,
        "unsorted.mcap",
        "split",
        &["out of order"],
        |x| x.observation.right.swap(10, 11),
    ));
    out.push(demo_case(
        d,
        "duplicate.mcap",
        "split",
        &["duplicated"],
        |x| x.observation.right[12].t_ns = x.observation.right[11].t_ns,
    ));
    // JSON has no NaN: the writer writes null, which the reader refuses as a number.
    out.push(demo_case(
        d,
        "nan.mcap",
        "info",
        &["/lfo/hand/right", "message 6"],
        |x| x.observation.right[5].position[2] = f64::NAN,
    ));
    out.push(demo_case(
        d,
        "confidence.mcap",
        "info",
        &["confidence"],
        |x| x.observation.right[5].confidence = 3.0,
    ));
    out.push(demo_case(d, "years.mcap", "info", &["apart"], |x| {
        let last = x.observation.right.len() - 1;
        x.observation.right[last].t_ns += 3 * 365 * 86_400_000_000_000;
    }));
    out.push(demo_case(d, "centuries.mcap", "info", &["apart"], |x| {
        x.observation.right[0].t_ns = -9_000_000_000_000_000_000
    }));
    // (A rate of 0 in memory means "unknown": the writer stores the measured one, so a file
    // saying 0 is written record by record, in `mcap_container_cases`.)
    for (name, rate) in [("negative-rate.mcap", -30.0), ("huge-rate.mcap", 1e9)] {
        out.push(demo_case(d, name, "info", &["frame rate"], |x| {
            x.observation.metadata.frame_rate_hz = rate
        }));
    }
    out.push(demo_case(
        d,
        "object-unsorted.mcap",
        "info",
        &["cup", "out of order"],
        |x| {
            let cup = x.objects.iter_mut().find(|o| o.name == "cup").unwrap();
            cup.poses.swap(3, 4);
        },
    ));
    out.push(demo_case(
        d,
        "object-quaternion.mcap",
        "info",
        &["cup", "orientation"],
        |x| {
            let cup = x.objects.iter_mut().find(|o| o.name == "cup").unwrap();
            cup.poses[2].orientation = [0.0; 4];
        },
    ));
    out.push(demo_case(
        d,
        "object-nan.mcap",
        "info",
        &["/lfo/object/cup", "message 3"],
        |x| {
            let cup = x.objects.iter_mut().find(|o| o.name == "cup").unwrap();
            cup.poses[2].position[0] = f64::INFINITY;
        },
    ));
    out.push(demo_case(
        d,
        "calibration.mcap",
        "info",
        &["camera_to_world"],
        |x| {
            x.observation
                .metadata
                .extra
                .insert("camera_to_world".into(), "garbage".into());
        },
    ));
    out.push(demo_case(
        d,
        "empty-instruction.mcap",
        "split",
        &["instruction 2", "empty"],
        |x| x.observation.instructions[1] = "   ".into(),
    ));
    out.push(demo_case(
        d,
        "unknown-words.mcap",
        "validate",
        &["instruction 1", "xyzzy", "no word"],
        |x| x.observation.instructions[0] = "xyzzy plugh frobnicate".into(),
    ));
    out.extend(truth_cases(d));
    out
}

fn truth(x: &mut Demonstration) -> &mut lfo::demo::Truth {
    x.truth.as_mut().unwrap()
}

fn truth_cases(d: &Path) -> Vec<Case> {
    vec![
        demo_case(
            d,
            "backwards-section.mcap",
            "info",
            &["section 2", "ends before"],
            |x| {
                let s: &mut Section = &mut truth(x).sections[1];
                std::mem::swap(&mut s.start_ns, &mut s.end_ns);
            },
        ),
        demo_case(
            d,
            "instruction-index.mcap",
            "info",
            &["section 1", "instruction 99"],
            |x| truth(x).sections[0].instruction = Some(98),
        ),
        {
            // Only an evaluation reads the truth; its scene has no teapot.
            let dir = d.join("eval-teapot");
            std::fs::create_dir_all(&dir).unwrap();
            let mut c = demo_case(&dir, "contact-entity.mcap", "eval", &[], |x| {
                truth(x).contact_events[0].b = "teapot".into()
            });
            c.args = vec!["eval".into(), "chain".into(), s(&dir)];
            c.needles = ["contact-entity.mcap", "teapot", "not in the scene"]
                .map(String::from)
                .to_vec();
            c
        },
        demo_case(
            d,
            "layout.mcap",
            "info",
            &["truth layout", "JSON object"],
            |x| {
                truth(x).keys.insert("layout".into(), "[1, 2".into());
            },
        ),
        demo_case(
            d,
            "true-camera.mcap",
            "split",
            &["truth camera_to_world"],
            |x| {
                truth(x)
                    .keys
                    .insert("camera_to_world".into(), "{\"position\": 3}".into());
            },
        ),
        demo_case(
            d,
            "contact-time.mcap",
            "info",
            &["contact event", "apart"],
            |x| truth(x).contact_events[0].t_ns = i64::MAX / 2,
        ),
    ]
}

fn rosbag_cases() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/external/mcap-ros2");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("../shared/external/mcap-ros2 beside the project")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "rosbag2 files in {}", dir.display());
    files
        .iter()
        .map(|f| {
            let name = f.file_name().unwrap().to_string_lossy().into_owned();
            let mut c = case(&format!("rosbag2 {name}"), &["split", &s(f)], &[]);
            c.needles = vec![name, "no hand channel".into()];
            c
        })
        .collect()
}

/// A Kinect v2 joint CSV of `frames` rows of 25 joints, with `edit` applied to the text.
fn kinect_csv(dir: &Path, name: &str, edit: impl FnOnce(&mut Vec<String>)) -> PathBuf {
    let mut rows: Vec<String> = (0..30)
        .map(|i| {
            let mut line = (i * 333_333).to_string();
            for j in 0..25 {
                let x = if j == 11 { i as f64 * 0.01 } else { 0.0 };
                line.push_str(&format!(",{x},0.1,2.0,2"));
            }
            line.push(',');
            line
        })
        .collect();
    edit(&mut rows);
    write(dir, name, rows.join("\n").as_bytes())
}

fn kinect_cases(d: &Path) -> Vec<Case> {
    let p = kinect_csv(d, "columns.csv", |r| {
        r[4] = r[4].rsplitn(3, ',').nth(2).unwrap().into()
    });
    let mut out = vec![case(
        "CSV: wrong column count",
        &["split", &s(&p)],
        &["columns.csv", "line 5"],
    )];
    let p = kinect_csv(d, "text.csv", |r| r[6] = r[6].replacen(",0.1,", ",abc,", 1));
    out.push(case(
        "CSV: text in a number",
        &["split", &s(&p)],
        &["text.csv", "line 7"],
    ));
    let p = kinect_csv(d, "nan.csv", |r| r[8] = r[8].replacen(",0.1,", ",nan,", 1));
    out.push(case(
        "CSV: NaN",
        &["split", &s(&p)],
        &["nan.csv", "non-finite"],
    ));
    let p = kinect_csv(d, "backwards.csv", |r| r.swap(9, 10));
    out.push(case(
        "CSV: backwards in time",
        &["split", &s(&p)],
        &["backwards.csv", "out of order"],
    ));
    let p = kinect_csv(d, "single.csv", |r| r.truncate(1));
    out.push(case(
        "CSV: a single frame",
        &["split", &s(&p)],
        &["single.csv", "1 frame"],
    ));
    let p = write(
        d,
        "body.json",
        br#"{"joint_names": ["HAND_RIGHT"], "frames": [{"bodies": []}]}"#,
    );
    out.push(case(
        "Azure Kinect JSON without timestamps",
        &["split", &s(&p)],
        &["body.json", "timestamp_usec"],
    ));
    out
}

/// A copy of the default scene in `dir/name/` with `edit` applied to its scene.toml and URDF.
fn scene_copy(dir: &Path, name: &str, edit: impl FnOnce(&mut String, &mut String)) -> PathBuf {
    let to = dir.join(name);
    std::fs::create_dir_all(&to).unwrap();
    let mut scene = std::fs::read_to_string(root("scenes/microwave/scene.toml")).unwrap();
    scene = scene.replace(
        "\"../../robots/panda\"",
        &format!("{:?}", root("robots/panda")),
    );
    let mut urdf = std::fs::read_to_string(root("scenes/microwave/microwave.urdf")).unwrap();
    edit(&mut scene, &mut urdf);
    std::fs::write(to.join("scene.toml"), scene).unwrap();
    std::fs::write(to.join("microwave.urdf"), urdf).unwrap();
    to
}

fn sim(scene: &Path, task: &str) -> Vec<String> {
    vec![
        "sim".into(),
        "--scene".into(),
        s(scene),
        "--task".into(),
        task.into(),
    ]
}

fn scene_cases(d: &Path) -> Vec<Case> {
    let task = root("scenes/microwave/tasks/heat-cup.json");
    let mut out = Vec::new();
    let mut add = |name: &str, needles: &[&str], edit: &dyn Fn(&mut String, &mut String)| {
        let dir = scene_copy(d, name, |s, u| edit(s, u));
        let mut c = case(&format!("scene: {name}"), &[], needles);
        c.args = sim(&dir, &task);
        out.push(c);
    };
    add("unknown-key", &["scene.toml", "colour"], &|s, _| {
        *s = s.replacen("fixed = true", "fixed = true\ncolour = \"red\"", 1)
    });
    add("missing-urdf", &["nowhere.urdf", "cannot read"], &|s, _| {
        *s = s.replace("urdf = \"microwave.urdf\"", "urdf = \"nowhere.urdf\"")
    });
    add(
        "joint-missing-link",
        &["microwave.urdf", "hinge_plate"],
        &|_, u| *u = u.replacen("<child link=\"door\"/>", "<child link=\"hinge_plate\"/>", 1),
    );
    add("cyclic-links", &["microwave.urdf", "cycle"], &|_, u| {
        let back = "<joint name=\"back\" type=\"fixed\"><parent link=\"door\"/><child link=\"microwave\"/></joint></robot>";
        *u = u.replace("</robot>", back)
    });
    add("zero-mass", &["microwave.urdf", "door", "mass"], &|_, u| {
        *u = u.replace("<mass value=\"1.5\"/>", "<mass value=\"0\"/>")
    });
    add(
        "negative-mass",
        &["microwave.urdf", "door", "mass"],
        &|_, u| *u = u.replace("<mass value=\"1.5\"/>", "<mass value=\"-1.5\"/>"),
    );
    add(
        "negative-cup-mass",
        &["scene.toml", "cup", "mass"],
        &|s, _| *s = s.replace("mass = 0.2", "mass = -0.2"),
    );
    out
}

fn task_cases(d: &Path) -> Vec<Case> {
    let scene = root("scenes/microwave");
    let text = std::fs::read_to_string(root("scenes/microwave/tasks/heat-cup.json")).unwrap();
    let mut out = Vec::new();
    let mut add = |name: &str, needles: &[&str], code: i32, new: String| {
        let p = write(d, name, new.as_bytes());
        let mut c = case(name, &[], needles);
        c.args = sim(Path::new(&scene), &s(&p));
        c.code = code;
        out.push(c);
    };
    add(
        "skill.json",
        &["skill.json", "teleport"],
        2,
        text.replacen("\"detach_from_plane\"", "\"teleport\"", 1),
    );
    add(
        "object.json",
        &["object.json", "teapot"],
        2,
        text.replacen("\"object\": \"cup\"", "\"object\": \"teapot\"", 1),
    );
    add(
        "task-nan.json",
        &["task-nan.json", "out of range", "line 12"],
        2,
        text.replacen("[0.40, 0.03, 0.10]", "[0.40, 0.03, 1e999]", 1),
    );
    add(
        "unreachable.json",
        &[
            "step 7 (move_object)",
            "target: position [3.000, 0.030, 0.100]",
        ],
        1,
        text.replacen("[0.40, 0.03, 0.10]", "[3.00, 0.03, 0.10]", 1),
    );
    add(
        "truncated.json",
        &["truncated.json"],
        2,
        text[..text.len() / 2].to_owned(),
    );
    out
}

fn language_cases(d: &Path) -> Vec<Case> {
    let demo = root("scenes/microwave/demos/open-close.mcap");
    let seven = br#"["reach the door", "turn the door", "nothing", "reach the door",
        "turn the door", "nothing", "nothing"]"#;
    let desc = write(d, "descriptions.json", seven);
    let vectors = write(d, "vectors.txt", b"door 0.1 0.2 0.3\ncup 0.1 0.2\n");
    let mut out = vec![case(
        "embeddings of two dimensions",
        &[
            "match",
            &demo,
            "--descriptions",
            &s(&desc),
            "--embeddings",
            &s(&vectors),
        ],
        &["vectors.txt", "line 2", "2 components, expected 3"],
    )];
    out.push(case(
        "empty instructions",
        &[
            "match",
            &demo,
            "--descriptions",
            &s(&desc),
            "--instructions",
            " ; ",
        ],
        &["open-close.mcap", "no instructions"],
    ));
    out.push(case(
        "instructions of unknown words",
        &[
            "match",
            &demo,
            "--descriptions",
            &s(&desc),
            "--instructions",
            "xyzzy plugh",
        ],
        &["instruction 1", "xyzzy", "no word"],
    ));
    out
}

fn output_cases(d: &Path) -> Vec<Case> {
    let file = write(d, "a-file", b"not a folder");
    let full = d.join("full");
    std::fs::create_dir_all(&full).unwrap();
    std::fs::write(full.join("keep.txt"), b"precious").unwrap();
    vec![
        case(
            "--out is a file",
            &["run", "--out", &s(&file)],
            &["a-file", "not a folder"],
        ),
        case(
            "--out is not empty",
            &["run", "--out", &s(&full)],
            &["full", "not empty", "--force"],
        ),
        case(
            "dataset output is not empty",
            &[
                "synth",
                "dataset",
                "--scene",
                &root("scenes/microwave"),
                "--n",
                "1",
                "-o",
                &s(&full),
            ],
            &["full", "not empty", "--force"],
        ),
    ]
}

/// Every case of the corpus, written into `dir`.
fn corpus(dir: &Path) -> Vec<Case> {
    let mut all = mcap_container_cases(dir);
    all.extend(mcap_content_cases(dir));
    all.extend(rosbag_cases());
    all.extend(kinect_cases(dir));
    all.extend(scene_cases(dir));
    all.extend(task_cases(dir));
    all.extend(language_cases(dir));
    all.extend(output_cases(dir));
    all.extend(fuzz_crash_cases());
    all
}

/// Inputs that crashed a fuzz target once (`tests/bad_inputs/fuzz-*`), read as a demo.
fn fuzz_crash_cases() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("fuzz-")
        })
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let name = f.file_name().unwrap().to_string_lossy().into_owned();
            case(&name, &["info", &s(f)], &[&name])
        })
        .collect()
}

/// Runs one case; `None` when lfo behaved, else what it did instead.
fn check(c: &Case) -> Option<String> {
    let out = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(&c.args)
        .output()
        .expect("lfo runs");
    let err = String::from_utf8_lossy(&out.stderr);
    let mut wrong = Vec::new();
    if out.status.code() != Some(c.code) {
        wrong.push(format!("exit {:?}, not {}", out.status.code(), c.code));
    }
    if err.contains("panicked") {
        wrong.push("panicked".into());
    }
    if err.trim_end().lines().count() != 1 {
        wrong.push(format!(
            "{} lines on stderr",
            err.trim_end().lines().count()
        ));
    }
    for n in &c.needles {
        if !err.contains(n.as_str()) {
            wrong.push(format!("no {n:?}"));
        }
    }
    let parts: Vec<&str> = err.trim_end().split(": ").collect();
    if parts.windows(2).any(|w| w[0] == w[1]) {
        wrong.push("a repeated prefix".into());
    }
    if c.code == 2 && !out.stdout.is_empty() {
        wrong.push("wrote to stdout".into());
    }
    (!wrong.is_empty()).then(|| format!("{}: {} -- {}", c.name, wrong.join(", "), err.trim_end()))
}

#[test]
fn every_bad_input_is_one_clear_line_with_its_exit_code() {
    let dir = tempfile::tempdir().unwrap();
    let cases = corpus(dir.path());
    let distinct: std::collections::BTreeSet<&str> =
        cases.iter().map(|c| c.name.as_str()).collect();
    assert!(distinct.len() >= 40, "{} distinct cases", distinct.len());
    eprintln!(
        "{} bad-input cases, {} distinct",
        cases.len(),
        distinct.len()
    );
    let failures: Vec<String> = cases.iter().filter_map(check).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases misbehaved:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn a_refused_output_folder_keeps_what_it_held() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    std::fs::create_dir_all(&full).unwrap();
    std::fs::write(full.join("keep.txt"), b"precious").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(["run", "--out", &s(&full)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(full.join("keep.txt")).unwrap(), b"precious");
    assert_eq!(std::fs::read_dir(&full).unwrap().count(), 1);
}
