//! The report of `lfo run` and `lfo report`: every section is there for a committed
//! demonstration, its figures parse as SVG and its keyframes decode as PNG; the numbers it
//! shows are the artifacts' (IoU worked out here from the spans, the heat map's cells the
//! WMD matrix, one split marker per split point); `lfo report` rebuilds the same report from
//! the folder alone; a failed run marks its first divergence; a bad folder is one clear line;
//! no graphics adapter gives a note, not a failure; and headless Chromium draws it.

use base64::Engine;
use lfo::chain::{default_matcher, run_chain, scene_for};
use lfo::report::{Artifacts, Keyframes, RunManifest};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const DEMO: &str = "scenes/microwave/demos/heat-cup.mcap";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn lfo() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lfo"));
    c.current_dir(root());
    c
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One `lfo run` of the committed heat-cup demonstration, shared by the tests.
fn run_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-heat-cup");
        let _ = std::fs::remove_dir_all(&dir);
        let out = lfo()
            .args(["run", DEMO, "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("report: "), "{text}");
        dir
    })
}

fn report_html() -> String {
    std::fs::read_to_string(run_dir().join("report.html")).unwrap()
}

/// A copy of the run's folder (without its report) to change.
fn copy_of_run(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir(run_dir()).unwrap() {
        let e = e.unwrap();
        if e.file_name() != "report.html" {
            std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
        }
    }
    dir
}

/// The HTML of one section, by id.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("no section {id}"));
    let end = html[start..].find("</section>").unwrap() + start;
    &html[start..end]
}

/// Every inline SVG of a piece of HTML.
fn svgs(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(a) = rest.find("<svg") {
        let b = rest[a..].find("</svg>").expect("closed svg") + a + "</svg>".len();
        out.push(&rest[a..b]);
        rest = &rest[b..];
    }
    out
}

/// The text of every `<text>` element of an SVG, in document order.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG parses as XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn count_tag(svg: &str, tag: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants().filter(|n| n.has_tag_name(tag)).count()
}

/// The PNGs of every data URI.
fn data_pngs(html: &str) -> Vec<Vec<u8>> {
    let key = "data:image/png;base64,";
    let b64 = base64::engine::general_purpose::STANDARD;
    html.match_indices(key)
        .map(|(i, _)| {
            let s = &html[i + key.len()..];
            let end = s.find('"').unwrap();
            b64.decode(&s[..end]).expect("base64")
        })
        .collect()
}

fn distinct_colors(img: &image::RgbaImage) -> usize {
    let mut set = std::collections::HashSet::new();
    for p in img.pixels() {
        set.insert([p[0] >> 3, p[1] >> 3, p[2] >> 3]);
    }
    set.len()
}

#[test]
fn the_report_has_every_section_and_its_images_decode() {
    let html = report_html();
    let dir = run_dir();
    let a = Artifacts::load(dir).expect("the folder reads back");
    let demo = lfo::demo::load(&root().join(DEMO)).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("<script"), "no JavaScript");
    assert!(!html.contains("src=\"http"), "nothing fetched");
    for (id, heading) in [
        ("demonstration", "Demonstration"),
        ("speed", "Hand speed and split points"),
        ("matching", "Instructions against descriptions (WMD)"),
        ("timeline", "Matched sections against ground truth"),
        ("task", "Task model"),
        ("contacts", "Contact states: demonstration and simulation"),
        ("keyframes", "Simulation keyframes"),
        ("verdict", "Verdict"),
    ] {
        assert!(
            section(&html, id).contains(&format!("<h2>{heading}</h2>")),
            "{id}"
        );
    }

    // The demonstration: duration, hands, instructions.
    let d = section(&html, "demonstration");
    assert!(d.contains(&format!("{:.2} s", demo.duration_s())));
    assert!(d.contains(&format!("right: {} samples", demo.right.len())));
    assert!(d.contains(&format!("left: {} samples", demo.left.len())));
    for i in &demo.instructions {
        assert!(d.contains(&format!("<li>{i}</li>")), "{i}");
    }

    // Hand speed: one marker at each split point, the speed as polylines.
    let sp = svgs(section(&html, "speed"));
    assert_eq!(sp.len(), 1);
    assert_eq!(count_tag(sp[0], "circle"), a.segments.split_points.len());
    assert!(a.segments.split_points.len() >= 5);
    assert!(count_tag(sp[0], "polyline") >= 2);
    assert!(svg_texts(sp[0]).iter().any(|t| t == "split point"));
    assert!(svg_texts(sp[0])
        .iter()
        .any(|t| t == "ground-truth change point"));

    // The heat map: every cell shows the matrix entry, row by row; one outline per
    // instruction's group.
    let hm = svgs(section(&html, "matching"));
    assert_eq!(hm.len(), 1);
    let numbers: Vec<String> = svg_texts(hm[0])
        .into_iter()
        .filter(|t| t.len() >= 4 && t.as_bytes()[t.len() - 3] == b'.' && t.parse::<f64>().is_ok())
        .collect();
    let m = &a.matched;
    let cells: Vec<String> = m
        .distances
        .iter()
        .flatten()
        .map(|d| format!("{d:.2}"))
        .collect();
    assert_eq!(m.distances.len(), demo.instructions.len());
    assert_eq!(&numbers[..cells.len()], &cells[..]);
    let outlines = roxmltree::Document::parse(hm[0])
        .unwrap()
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some("#FF7F0E"))
        .filter(|n| n.attribute("points").unwrap().split_whitespace().count() == 5)
        .count();
    assert_eq!(outlines, m.sections.len());
    for desc in &m.descriptions {
        assert!(svg_texts(hm[0]).iter().any(|t| t == desc), "{desc}");
    }

    // The timeline: IoU of each instruction, worked out here from the spans.
    let t = section(&html, "timeline");
    assert_eq!(svgs(t).len(), 1);
    let gt = demo.truth.as_ref().unwrap();
    for (j, text) in demo.instructions.iter().enumerate() {
        let truth: Vec<_> = gt
            .sections
            .iter()
            .filter(|s| s.instruction == Some(j))
            .collect();
        let (ga, gb) = (
            truth.iter().map(|s| s.start_ns).min().unwrap(),
            truth.iter().map(|s| s.end_ns).max().unwrap(),
        );
        let sec = m.sections.iter().find(|s| s.instruction == j).unwrap();
        let inter = (sec.end_ns.min(gb) - sec.start_ns.max(ga)).max(0) as f64;
        let union = ((sec.end_ns - sec.start_ns) + (gb - ga)) as f64 - inter;
        let iou = inter / union;
        let row_start = t.find(&format!("{}. {text}</td>", j + 1)).unwrap();
        let row = &t[row_start..row_start + t[row_start..].find("</tr>").unwrap()];
        assert!(
            row.contains(&format!(">{iou:.2}<")),
            "IoU {iou:.2} of {text}: {row}"
        );
    }

    // The task model: one row per step; a hinge plot per fitted turn, with its circle.
    let task = section(&html, "task");
    for (i, st) in a.task.steps.iter().enumerate() {
        assert!(
            task.contains(&format!(
                "<tr><td class=\"num\">{i}</td><td>{}</td>",
                st.action.name()
            )),
            "step {i}"
        );
    }
    let fits = svgs(task);
    assert_eq!(fits.len(), a.fits.len());
    assert!(a.fits.len() >= 2, "the door opened and closed");
    for f in &fits {
        let texts = svg_texts(f);
        for label in [
            "fitted circle",
            "fitted hinge axis",
            "hand path",
            "true hinge axis",
        ] {
            assert!(texts.iter().any(|t| t == label), "{label}");
        }
    }

    // The contact states: the demonstration and the run side by side; no divergence.
    let c = section(&html, "contacts");
    assert!(a.verdict.pass);
    assert!(!c.contains("class=\"diverge\""));
    assert_eq!(c.matches("<tr>").count() - 1, a.verdict.got.len());
    // The observation sees the grasp of the cup on the table before the lift: a state of
    // its own, and the run's matches it.
    assert!(
        c.contains(
            "<span class=\"chip new\">cup–gripper</span><span class=\"chip\">cup–table</span>"
        ) && !c.contains("between 3 and 4"),
        "the grasp of the cup on the table"
    );

    // Keyframes: one PNG per step that ran, each a real picture.
    let pngs = data_pngs(section(&html, "keyframes"));
    assert_eq!(pngs.len(), a.sim.outcomes.len());
    assert_eq!(data_pngs(&html).len(), pngs.len());
    for png in &pngs {
        let img = image::load_from_memory_with_format(png, image::ImageFormat::Png)
            .expect("the keyframe decodes")
            .to_rgba8();
        assert_eq!(img.dimensions(), (400, 300));
        assert!(distinct_colors(&img) > 20);
    }
    assert_ne!(pngs[0], pngs[pngs.len() - 1], "the robot moved");

    // The verdict.
    let v = section(&html, "verdict");
    assert!(v.contains("<span class=\"badge pass\">PASS</span>"));
    assert!(v.contains(&format!(
        "{} expected, {} simulated",
        a.verdict.expected.len(),
        a.verdict.got.len()
    )));
}

#[test]
fn lfo_run_records_what_the_report_needs() {
    let dir = run_dir();
    let m: RunManifest =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(m.demo, DEMO);
    assert_eq!(m.lfo_version, env!("CARGO_PKG_VERSION"));
    assert_eq!(
        Path::new(m.scene_abs.as_deref().unwrap()),
        root().join("scenes/microwave").canonicalize().unwrap()
    );
    for f in &m.files {
        assert!(dir.join(f).exists(), "{f}");
    }
    // The copy of the demonstration is its observation; the truth is in truth.json.
    let copy = lfo::demo::load(&dir.join("demo.mcap")).unwrap();
    let orig = lfo::demo::load(&root().join(DEMO)).unwrap();
    assert_eq!(copy.truth, None);
    assert_eq!(copy.observation, orig.observation);
    assert!(dir.join("truth.json").exists());
}

#[test]
fn lfo_report_rebuilds_the_report_from_the_folder_alone() {
    let dir = copy_of_run("report-copy");
    let out = dir.join("again.html");
    // From another working directory, so that only the folder and run.json's scene count.
    let res = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .arg("report")
        .arg(&dir)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", stderr(&res));
    let said = String::from_utf8_lossy(&res.stdout);
    assert!(said.contains("keyframes"), "{said}");
    let again = std::fs::read_to_string(&out).unwrap();
    let first = report_html().replace(&run_dir().display().to_string(), &dir.display().to_string());
    assert!(again == first, "the same report, byte for byte");
}

#[test]
fn a_failed_run_marks_its_first_divergence() {
    // The heat-cup task with its hinge 10 cm off: the grasp of the handle is lost.
    let demo = lfo::demo::load(&root().join(DEMO)).unwrap();
    let scene = scene_for(&demo, &root().join("scenes/microwave")).unwrap();
    let mut out = run_chain(&demo, &scene, "heat-cup", &default_matcher()).unwrap();
    for st in &mut out.extracted.task.steps {
        if let Some(lfo::task::Joint::Revolute { point, .. }) = &mut st.joint {
            point[0] -= 0.1;
        }
    }
    let (run, verdict) = lfo::chain::validate_observed(&demo, &scene, &out.extracted.task).unwrap();
    assert!(!verdict.pass, "a hinge 10 cm off fails");
    out.run = run;
    out.verdict = verdict.clone();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-failed");
    let manifest = RunManifest::new(
        Path::new(DEMO),
        Path::new("scenes/microwave"),
        "heat-cup",
        0,
    );
    let a = Artifacts::from_chain(&dir, manifest, &demo, &out).unwrap();
    let html = lfo::report::build_html(
        &a,
        Some(&scene),
        &Keyframes::Unavailable("not drawn in this test".into()),
    );
    let reason = verdict.reason.clone().unwrap();
    let banner = &html[html.find("<div class=\"banner fail\">").unwrap()..];
    assert!(banner.starts_with(&format!(
        "<div class=\"banner fail\"><span class=\"badge fail\">FAIL</span>{}",
        lfo::report::html::escape(&reason)
    )));
    let c = section(&html, "contacts");
    let d = verdict.divergence.as_ref().unwrap();
    assert_eq!(c.matches("class=\"diverge\"").count(), 1);
    let row = &c[c.find("<tr class=\"diverge\">").unwrap()..];
    let row = &row[..row.find("</tr>").unwrap()];
    assert!(row.contains("first divergence"));
    match &d.expected {
        Some(e) => {
            assert!(row.starts_with(&format!(
                "<tr class=\"diverge\"><td class=\"num\">{}</td>",
                d.index
            )));
            for pair in &e.contacts {
                assert!(row.contains(&pair.replace('-', "–")), "{pair} in {row}");
            }
        }
        None => assert!(row.contains("(no more expected states)")),
    }
    assert!(section(&html, "keyframes").contains("No keyframes: not drawn in this test"));
    assert!(section(&html, "task").contains("class=\"failed\""));
}

/// Runs `lfo report DIR -o OUT` and checks a bad-input failure: exit 2, one line naming
/// `needles`, no report written.
fn assert_report_fails(dir: &Path, needles: &[&str]) {
    let out = dir.join("out.html");
    let res = lfo()
        .arg("report")
        .arg(dir)
        .arg("-o")
        .arg(&out)
        .arg("--no-keyframes")
        .output()
        .unwrap();
    let err = stderr(&res);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} should mention {n:?}");
    }
    assert!(!out.exists());
}

#[test]
fn a_bad_artifact_folder_is_one_clear_line() {
    let none = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-run");
    assert_report_fails(&none, &["no-such-run", "no such artifact folder"]);

    let dir = copy_of_run("report-bad-verdict");
    let v = std::fs::read(dir.join("verdict.json")).unwrap();
    std::fs::write(dir.join("verdict.json"), &v[..v.len() / 2]).unwrap();
    assert_report_fails(&dir, &["verdict.json", "truncated"]);

    let dir = copy_of_run("report-no-sim");
    std::fs::remove_file(dir.join("sim.json")).unwrap();
    assert_report_fails(&dir, &["sim.json", "missing"]);

    let dir = copy_of_run("report-no-manifest");
    std::fs::remove_file(dir.join("run.json")).unwrap();
    assert_report_fails(&dir, &["run.json", "missing"]);

    let dir = copy_of_run("report-bad-demo");
    let d = std::fs::read(dir.join("demo.mcap")).unwrap();
    std::fs::write(dir.join("demo.mcap"), &d[..d.len() / 3]).unwrap();
    assert_report_fails(&dir, &["demo.mcap"]);

    let dir = copy_of_run("report-bad-run");
    std::fs::write(dir.join("run.mcap"), b"not an mcap file").unwrap();
    assert_report_fails(&dir, &["run.mcap"]);

    let dir = copy_of_run("report-short-descriptions");
    let mut d: Vec<serde_json::Value> =
        serde_json::from_slice(&std::fs::read(dir.join("descriptions.json")).unwrap()).unwrap();
    d.pop();
    std::fs::write(
        dir.join("descriptions.json"),
        serde_json::to_vec(&d).unwrap(),
    )
    .unwrap();
    assert_report_fails(&dir, &["descriptions.json", "segments"]);

    let dir = copy_of_run("report-bad-matrix");
    let mut m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("matched.json")).unwrap()).unwrap();
    m["distances"][1].as_array_mut().unwrap().pop();
    std::fs::write(dir.join("matched.json"), serde_json::to_vec(&m).unwrap()).unwrap();
    assert_report_fails(&dir, &["matched.json", "distance matrix"]);

    let dir = copy_of_run("report-bad-fit");
    let mut f: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("fits.json")).unwrap()).unwrap();
    f[0]["segment"] = 999.into();
    std::fs::write(dir.join("fits.json"), serde_json::to_vec(&f).unwrap()).unwrap();
    assert_report_fails(&dir, &["fits.json", "segment 999"]);

    // A scene that is not there.
    let dir = copy_of_run("report-bad-scene");
    let out = dir.join("out.html");
    let res = lfo()
        .arg("report")
        .arg(&dir)
        .args(["--scene", "scenes/nowhere", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(2), "{}", stderr(&res));
    assert!(stderr(&res).contains("scenes/nowhere"));
    assert!(!out.exists());
}

#[test]
fn without_a_graphics_adapter_the_report_says_so() {
    let dir = copy_of_run("report-no-adapter");
    let missing = dir.join("none.json");
    let no_gpu = |c: &mut Command| {
        c.env("VK_ICD_FILENAMES", &missing)
            .env("VK_DRIVER_FILES", &missing)
            .env("__EGL_VENDOR_LIBRARY_FILENAMES", &missing);
    };
    let out = dir.join("report.html");
    let mut c = lfo();
    c.arg("report").arg(&dir).arg("-o").arg(&out);
    no_gpu(&mut c);
    let res = c.output().unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", stderr(&res));
    assert!(
        stderr(&res).contains("no usable graphics adapter"),
        "{}",
        stderr(&res)
    );
    let html = std::fs::read_to_string(&out).unwrap();
    let k = section(&html, "keyframes");
    assert!(k.contains("No keyframes: keyframes not rendered: no usable graphics adapter"));
    assert!(k.contains("apt-get install"));
    assert!(data_pngs(&html).is_empty());
    assert_eq!(svgs(&html).len(), 3 + 2, "the figures are all there");

    // lfo run still succeeds and writes its report.
    let run = dir.join("run-again");
    let mut c = lfo();
    c.args(["run", DEMO, "--out"]).arg(&run);
    no_gpu(&mut c);
    let res = c.output().unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", stderr(&res));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(section(&html, "keyframes").contains("no usable graphics adapter"));
    assert!(section(&html, "verdict").contains("PASS"));
}

fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

#[test]
fn headless_chromium_draws_the_report() {
    let Some(chromium) = find_chromium() else {
        if std::env::var("LFO_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!(
                "LFO_REQUIRE_CHROMIUM=1 but chromium is not installed (apt-get install chromium)"
            );
        }
        eprintln!("note: chromium not found; skipping the browser test (apt-get install chromium)");
        return;
    };
    let report = run_dir().join("report.html");
    let tmp = tempfile::tempdir().unwrap();
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-chromium.png");
    let _ = std::fs::remove_file(&shot);
    let mut child = Command::new(&chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", tmp.path().display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1280,4000")
        .arg(format!("file://{}", report.display()))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed().as_secs() > 120 {
            let _ = child.kill();
            panic!("chromium did not finish in 120 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let img = image::open(&shot)
        .expect("chromium wrote a screenshot")
        .to_rgba8();
    assert_eq!(img.dimensions(), (1280, 4000));
    // Not blank: the luminance varies and there are many colours.
    let luma: Vec<f64> = img
        .pixels()
        .map(|p| 0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64)
        .collect();
    let mean = luma.iter().sum::<f64>() / luma.len() as f64;
    let sd = (luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / luma.len() as f64).sqrt();
    assert!(sd > 15.0, "luminance sd {sd}");
    assert!(
        distinct_colors(&img) > 200,
        "{} colours",
        distinct_colors(&img)
    );
    // The figures were drawn: the smoothed speed's blue, the split points' red, the DP
    // path's orange and the PASS badge's green all show.
    let near = |c: [u8; 3]| {
        img.pixels()
            .filter(|p| (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 12))
            .count()
    };
    for (what, c, at_least) in [
        ("smoothed speed", [31, 119, 180], 300),
        ("split points", [214, 39, 40], 200),
        ("DP path", [255, 127, 14], 200),
        ("PASS badge", [44, 160, 44], 200),
        ("heat map", [8, 48, 107], 30),
    ] {
        let n = near(c);
        assert!(n >= at_least, "{what}: {n} pixels of {c:?}");
    }
}

#[test]
fn a_folder_away_from_its_scene_still_reports_and_text_is_escaped() {
    let dir = copy_of_run("report-moved");
    // The scene is not where run.json says.
    let mut m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
    m["scene"] = "scenes/moved-away".into();
    m["scene_abs"] = serde_json::Value::Null;
    std::fs::write(dir.join("run.json"), serde_json::to_vec(&m).unwrap()).unwrap();
    // Markup in an instruction is shown as text, in HTML and in SVG.
    let mut mt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("matched.json")).unwrap()).unwrap();
    let odd = "open <the> \"door\" & 'go'";
    mt["instructions"][0] = odd.into();
    mt["sections"][0]["text"] = odd.into();
    std::fs::write(dir.join("matched.json"), serde_json::to_vec(&mt).unwrap()).unwrap();
    let out = dir.join("report.html");
    let res = lfo()
        .arg("report")
        .arg(&dir)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", stderr(&res));
    assert!(
        stderr(&res).contains("scenes/moved-away"),
        "{}",
        stderr(&res)
    );
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(section(&html, "keyframes").contains("No keyframes"));
    assert!(section(&html, "task").contains("needs the scene"));
    assert!(!html.contains("<the>"));
    assert!(html.contains("open &lt;the&gt; &quot;door&quot; &amp; &#39;go&#39;"));
    let hm = svgs(section(&html, "matching"));
    assert!(svg_texts(hm[0]).iter().any(|t| t.contains("open <the>")));
}

#[test]
fn a_demonstration_without_ground_truth_reports_what_it_has() {
    let dir = copy_of_run("report-no-truth");
    // The folder's demonstration is its observation alone; its truth is truth.json.
    let demo = lfo::demo::load(&dir.join("demo.mcap")).unwrap();
    assert_eq!(demo.truth, None);
    std::fs::remove_file(dir.join("truth.json")).unwrap();
    let out = dir.join("report.html");
    let res = lfo()
        .arg("report")
        .arg(&dir)
        .args(["--no-keyframes", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(0), "{}", stderr(&res));
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(section(&html, "demonstration").contains("<th>ground truth</th><td>none</td>"));
    let sp = svgs(section(&html, "speed"));
    assert!(!svg_texts(sp[0])
        .iter()
        .any(|t| t == "ground-truth change point"));
    let t = section(&html, "timeline");
    assert!(svg_texts(svgs(t)[0]).iter().any(|x| x == "no ground truth"));
    assert!(!t.contains("<th>mean</th>"), "no IoU without ground truth");
    assert!(section(&html, "keyframes").contains("left out (--no-keyframes)"));
}
