//! The manual's commands run: every `lfo …` (or `cargo run --release -- …`) line of a code
//! block in README.md and docs/*.md is run, in order, in a scratch folder that sees the
//! repository's files, and must exit as the line says (`# exit N …` at its end; 0 without
//! one), never with the argument parser's usage message.
//! So a stale line (a flag that went, a file that moved) fails the suite.
//!
//! To keep the suite fast, datasets and seed ranges are cut down before running: `--n N` to
//! at most 6 demonstrations and `--seeds A..B` to at most 2 seeds. What is tested is that the
//! command, its flags and its files are as written, not its figures (those have their own
//! tests and commands).

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One command of the manual: where it stands, its arguments after `lfo`, the file its
/// standard output goes to (`> FILE`), the exit code.
#[derive(Debug, PartialEq)]
struct Line {
    at: String,
    args: Vec<String>,
    stdout: Option<String>,
    exit: i32,
}

/// Splits a shell line into words: single and double quotes group, nothing else is special.
fn words(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quote, mut any) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '\'' | '"') => (quote, any) = (Some(c), true),
            (Some(q), c) if c == q => quote = None,
            (None, c) if c.is_whitespace() => {
                if any {
                    out.push(std::mem::take(&mut cur));
                }
                any = false;
            }
            (_, c) => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

/// The lines of code blocks (fenced, or indented four spaces after a blank line) in a
/// Markdown text, with their line numbers.
fn code_lines(text: &str) -> Vec<(usize, String)> {
    let (mut out, mut fenced, mut indented, mut blank_before) = (Vec::new(), false, false, true);
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            out.push((i + 1, line.trim().to_string()));
            continue;
        }
        if line.trim().is_empty() {
            blank_before = true;
            continue;
        }
        indented = line.starts_with("    ") && (indented || blank_before);
        blank_before = false;
        if indented {
            out.push((i + 1, line.trim().to_string()));
        }
    }
    out
}

/// The manual's commands in one Markdown file.
fn commands(file: &str, text: &str) -> Vec<Line> {
    let mut out = Vec::new();
    for (n, line) in code_lines(text) {
        let (cmd, exit) = match line.split_once("# exit ") {
            Some((c, e)) => {
                let digits: String = e.trim().chars().take_while(char::is_ascii_digit).collect();
                let code = digits.parse().ok();
                (c.trim(), code.expect("`# exit N` with a number"))
            }
            None => (line.as_str(), 0),
        };
        let rest = cmd
            .strip_prefix("cargo run --release -- ")
            .or_else(|| cmd.strip_prefix("lfo "));
        let Some(rest) = rest else { continue };
        let (rest, stdout) = match rest.split_once(" > ") {
            Some((r, f)) => (r, Some(f.trim().to_string())),
            None => (rest, None),
        };
        out.push(Line {
            at: format!("{file}:{n}"),
            args: shrink(words(rest)),
            stdout,
            exit,
        });
    }
    out
}

/// Cuts datasets to at most 6 demonstrations (and drawn hands to 6 views or reaches) and seed
/// ranges to at most 2 seeds.
fn shrink(args: Vec<String>) -> Vec<String> {
    let mut out = args.clone();
    for (i, pair) in args.windows(2).enumerate() {
        let (flag, value) = (pair[0].as_str(), pair[1].as_str());
        if flag == "--n" || flag == "--views" || flag == "--reaches" {
            if let Ok(n) = value.parse::<u64>() {
                out[i + 1] = n.min(6).to_string();
            }
        }
        if flag == "--seeds" {
            if let Some((a, b)) = value.split_once("..") {
                if let (Ok(a), Ok(b)) = (a.parse::<u64>(), b.parse::<u64>()) {
                    out[i + 1] = format!("{a}..{}", b.min(a + 2));
                }
            }
        }
    }
    out
}

/// A scratch folder that sees the repository's inputs (and `../shared` beside it) through
/// links, so that what a command writes stays in the scratch folder.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("lfo");
    std::fs::create_dir(&work).unwrap();
    for name in ["scenes", "tests", "models", "robots", "data", "tools"] {
        let from = root().join(name);
        if from.exists() {
            std::os::unix::fs::symlink(&from, work.join(name)).unwrap();
        }
    }
    // Figures a command draws land here, not over the committed ones.
    std::fs::create_dir_all(work.join("docs/figures")).unwrap();
    let shared = root().join("../shared");
    if shared.exists() {
        std::os::unix::fs::symlink(&shared, dir.path().join("shared")).unwrap();
    }
    dir
}

fn manual_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn the_scanner_finds_code_lines_exit_codes_and_shrinks_counts() {
    let md = "Intro `lfo split X` in prose.\n\n    cargo run --release -- run\n    lfo eval chain --seeds 10..500  # exit 1 where it fails\n\ntext\n```\nlfo synth dataset --n 200 -o 'a b'\npython3 x.py\nlfo describe d.mcap --json > d.json\n```\n";
    let got = commands("M.md", md);
    assert_eq!(
        got,
        vec![
            Line {
                at: "M.md:3".into(),
                args: words("run"),
                stdout: None,
                exit: 0
            },
            Line {
                at: "M.md:4".into(),
                args: words("eval chain --seeds 10..12"),
                stdout: None,
                exit: 1
            },
            Line {
                at: "M.md:8".into(),
                args: vec![
                    "synth".into(),
                    "dataset".into(),
                    "--n".into(),
                    "6".into(),
                    "-o".into(),
                    "a b".into()
                ],
                stdout: None,
                exit: 0
            },
            Line {
                at: "M.md:10".into(),
                args: words("describe d.mcap --json"),
                stdout: Some("d.json".into()),
                exit: 0
            },
        ]
    );
}

/// Whether a command runs the video hand tracker (`lfo track`, `lfo bench track`, `lfo eval
/// depth`, or a command on a video), whose models `tools/hands/make-models.sh` makes.
fn needs_hand_models(args: &[String]) -> bool {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let video = a.iter().any(|w| w.ends_with(".avi") || w.ends_with(".mp4"));
    a.first() == Some(&"track")
        || a.starts_with(&["bench", "track"])
        || a.starts_with(&["eval", "depth"])
        || video
}

/// Whether the hand models and MediaPipe's reference are here; a note where they are not (and
/// a failure where CI requires them).
fn hand_models() -> bool {
    let dir = root().join("models/hands");
    let have = lfo::track::models_present(&dir) && dir.join("mediapipe-python").is_file();
    if !have {
        assert!(
            std::env::var("LFO_REQUIRE_HANDS").as_deref() != Ok("1"),
            "LFO_REQUIRE_HANDS=1 but models/hands is incomplete (bash tools/hands/make-models.sh)"
        );
        eprintln!("note: the manual's lfo track lines skipped: no hand models (bash tools/hands/make-models.sh)");
    }
    have
}

#[test]
fn every_command_of_the_manual_runs_as_written() {
    let mut ran = 0;
    let mut wrong = Vec::new();
    for file in manual_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let name = file.strip_prefix(root()).unwrap().display().to_string();
        let lines = commands(&name, &text);
        if lines.is_empty() {
            continue;
        }
        // Each file's commands in order, in one scratch folder: later ones may read what
        // earlier ones wrote.
        let dir = scratch();
        let work = dir.path().join("lfo");
        for line in lines {
            if needs_hand_models(&line.args) && !hand_models() {
                continue;
            }
            let out = Command::new(env!("CARGO_BIN_EXE_lfo"))
                .args(&line.args)
                .current_dir(&work)
                .output()
                .unwrap();
            ran += 1;
            if let Some(f) = &line.stdout {
                std::fs::write(work.join(f), &out.stdout).unwrap();
            }
            let code = out.status.code().unwrap_or(-1);
            let err = String::from_utf8_lossy(&out.stderr);
            // A line the argument parser refuses is stale whatever its exit code.
            if err.contains("Usage: lfo") {
                wrong.push(format!("{}: lfo {}: {err}", line.at, line.args.join(" ")));
            } else if code != line.exit {
                wrong.push(format!(
                    "{}: lfo {} exited {code}, not {}: {}",
                    line.at,
                    line.args.join(" "),
                    line.exit,
                    err.lines().last().unwrap_or("")
                ));
            }
        }
    }
    assert!(ran >= 10, "only {ran} commands found in the manual");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
