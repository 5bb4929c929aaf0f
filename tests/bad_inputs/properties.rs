//! Property tests on every parser: whatever the bytes, each returns a value or an error that
//! names the file, and never panics. Valid files changed by one byte are refused (the MCAP
//! checksums), and valid files cut short are refused or read as a shorter valid file.

use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A valid uncompressed demonstration file, made once.
fn good_mcap() -> &'static [u8] {
    static CELL: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let demo = lfo::demo::mcap::read(&root("scenes/microwave/demos/open-close.mcap")).unwrap();
        let mut out = std::io::Cursor::new(Vec::new());
        let options = lfo::demo::mcap::WriteOptions {
            compression: None,
            foxglove: false,
        };
        lfo::demo::mcap::write_to(&demo, &mut out, &options).unwrap();
        out.into_inner()
    })
}

/// Writes `bytes` to a fresh file named `name` and returns its folder (kept alive) and path.
fn file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    (d, p)
}

/// The error must name the file it is about.
fn names(e: impl std::fmt::Display, path: &Path) -> Result<(), TestCaseError> {
    let text = e.to_string();
    prop_assert!(
        text.contains(&*path.to_string_lossy()),
        "{text:?} names {}",
        path.display()
    );
    Ok(())
}

/// Text made of a parser's own tokens, so that cases get past the first character.
fn tokens(words: &'static [&'static str]) -> impl Strategy<Value = String> {
    proptest::collection::vec(prop::sample::select(words), 0..60).prop_map(|w| w.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mcap_reader_takes_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        let path = Path::new("fuzz.mcap");
        if let Err(e) = lfo::demo::mcap::read_bytes(path, &bytes) {
            names(e, path)?;
        }
    }

    #[test]
    fn a_changed_byte_in_a_demo_is_refused(at in any::<prop::sample::Index>(), x in 1u8..=255) {
        let mut bytes = good_mcap().to_vec();
        let i = at.index(bytes.len());
        bytes[i] ^= x;
        let path = Path::new("changed.mcap");
        let e = lfo::demo::mcap::read_bytes(path, &bytes);
        prop_assert!(e.is_err(), "byte {i} of {} changed and read", bytes.len());
        names(e.unwrap_err(), path)?;
    }

    #[test]
    fn a_demo_cut_short_is_refused(at in any::<prop::sample::Index>()) {
        let bytes = good_mcap();
        let cut = at.index(bytes.len());
        let path = Path::new("cut.mcap");
        let e = lfo::demo::mcap::read_bytes(path, &bytes[..cut]);
        prop_assert!(e.is_err(), "cut at {cut} of {} and read", bytes.len());
        names(e.unwrap_err(), path)?;
    }

    #[test]
    fn kinect_readers_take_any_text(text in tokens(&[
        "0", "1", "2", "-", ".", "e9", ",", "\n", "nan", "inf", "333333", "{", "}", "[", "]",
        "\"frames\":", "\"bodies\":", "\"joint_names\":", "\"timestamp_usec\":", "\"joints\":",
        "\"position\":", "\"body_id\":", "\"confidence_level\":", "\"HAND_RIGHT\"", ":",
    ])) {
        for (name, read) in [
            ("k.csv", lfo::demo::kinect::read_kinect_v2_csv as fn(&Path) -> _),
            ("k.json", lfo::demo::kinect::read_azure_kinect),
        ] {
            let (_d, p) = file(name, text.as_bytes());
            if let Err(e) = read(&p) {
                names(e, &p)?;
            }
        }
    }

    #[test]
    fn demo_loader_takes_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let (_d, p) = file("any.dat", &bytes);
        if let Err(e) = lfo::demo::load(&p) {
            names(e, &p)?;
        }
    }

    #[test]
    fn scene_loader_takes_any_toml(text in tokens(&[
        "name = \"s\"\n", "[robot]\n", "urdf = \"", "\"\n", "[[objects]]\n", "box = [", "]",
        "1.0", "-1", ", ", "mass = ", "fixed = true\n", "[physics]\n", "rate_hz = ", "0",
        "nan", "\n", "[[grasps]]\n", "object = \"cup\"\n", "point = [0, 0, 0]\n",
        "[[articulations]]\n", "joint = \"j\"\n", "tool_link = \"x\"\n", "home = [",
    ])) {
        let (d, p) = file("scene.toml", text.as_bytes());
        std::fs::copy(root("scenes/microwave/microwave.urdf"), d.path().join("m.urdf")).unwrap();
        if let Err(e) = lfo::scene::Scene::load(&p) {
            let text = e.to_string();
            prop_assert!(text.contains("scene.toml") || text.contains(".urdf"), "{text}");
        }
    }

    #[test]
    fn task_loader_takes_any_json(text in tokens(&[
        "{", "}", "[", "]", ",", ":", "\"name\"", "\"steps\"", "\"action\"", "\"object\"",
        "\"target\"", "\"position\"", "\"rpy\"", "\"joint\"", "\"revolute\"", "\"axis\"",
        "\"grasp_object\"", "\"move_object\"", "\"cup\"", "0", "1.5", "-2", "1e999", "null",
    ])) {
        let (_d, p) = file("task.json", text.as_bytes());
        if let Err(e) = lfo::task::TaskModel::load(&p) {
            names(e, &p)?;
        }
    }

    #[test]
    fn urdf_loader_takes_any_xml(text in tokens(&[
        "<robot name=\"r\">", "</robot>", "<link name=\"a\">", "<link name=\"b\"/>", "</link>",
        "<joint name=\"j\" type=\"revolute\">", "<joint name=\"k\" type=\"screw\">", "</joint>",
        "<parent link=\"a\"/>", "<child link=\"b\"/>", "<axis xyz=\"0 0 1\"/>",
        "<inertial><mass value=\"-1\"/></inertial>", "<mass value=\"0\"/>",
        "<collision><geometry><box size=\"1 1 1\"/></geometry></collision>",
        "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>", "name=\u{e9}", "\"",
    ])) {
        let (_d, p) = file("r.urdf", text.as_bytes());
        if let Err(e) = lfo::robot::load_urdf(&p) {
            names(e, &p)?;
        }
    }

    #[test]
    fn embeddings_loader_takes_any_text(text in tokens(&[
        "door", "cup", " ", "0.5", "-1", "nan", "\n", "3 2\n", "2 3\n", "\t", "x",
    ])) {
        let (_d, p) = file("vectors.txt", text.as_bytes());
        if let Err(e) = lfo::language::Embeddings::load(&p) {
            names(e, &p)?;
        }
    }
}
