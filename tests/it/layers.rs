//! The library's layers depend one way: every `crate::…` path in `src/` names a module of a
//! lower layer than its own, and inside `sim` likewise (docs/architecture.md draws the same
//! order).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The layers from the bottom up; a module may use only modules of layers before its own.
/// Modules of one layer do not use each other.
const LAYERS: &[(&str, &[&str])] = &[
    ("foundation", &["geom", "io"]),
    ("demonstration", &["demo"]),
    ("robot", &["robot"]),
    ("scene", &["scene"]),
    ("signals and words", &["split", "language"]),
    ("understanding", &["describe", "matching"]),
    ("task", &["task"]),
    ("planning", &["plan"]),
    ("physics", &["sim"]),
    ("validation", &["validate"]),
    (
        "the chain, and beside it the producer of demonstrations",
        &["chain", "synth"],
    ),
    ("evaluation and rendering", &["eval", "render"]),
    ("report", &["report"]),
];

/// The layers inside `sim`, from the bottom up, in the same sense.
const SIM_LAYERS: &[(&str, &[&str])] = &[
    ("contact states", &["contacts"]),
    ("what a run holds", &["run"]),
    ("the physics world", &["world"]),
    ("recording", &["record"]),
    ("the runner", &["execute"]),
    ("the skills", &["skills"]),
    ("a task's simulation", &["simulate"]),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

fn sim_layer_of(module: &str) -> Option<usize> {
    SIM_LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

/// The modules of `sim` a file of it names: through `crate::sim::`, and, in a file right
/// under `src/sim/` (where `super` is `sim`), through `super::`; comments left out.
fn sim_modules(source: &str, direct: bool) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for line in source.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut prefixes = vec!["crate::sim::"];
        if direct {
            prefixes.push("super::");
        }
        for prefix in prefixes {
            let mut rest = code;
            while let Some(at) = rest.find(prefix) {
                rest = &rest[at + prefix.len()..];
                let names: Vec<&str> = match rest.strip_prefix('{') {
                    Some(group) => group.split('}').next().unwrap_or("").split(',').collect(),
                    None => vec![rest],
                };
                for n in names {
                    let name: String = n
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if sim_layer_of(&name).is_some() {
                        found.insert(name);
                    }
                }
            }
        }
    }
    found
}

/// The top-level modules a piece of Rust source names through `crate::`, comments left out.
fn crate_modules(source: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for line in source.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            if let Some(group) = rest.strip_prefix('{') {
                // `use crate::{a, b::c, …}`: the group's first names, up to its closing brace.
                let inner = group.split('}').next().unwrap_or("");
                for item in inner.split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        found.insert(name);
                    }
                }
            } else {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.insert(name);
                }
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file of `src/` belongs to; `None` for the crate root and the CLI.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (!matches!(name.as_str(), "lib" | "main" | "cli")).then_some(name)
}

#[test]
fn the_scanner_finds_paths_and_groups_and_skips_comments() {
    let src = "use crate::demo::Demonstration;\n\
               use crate::{geom, scene::Scene};\n\
               // use crate::report;\n\
               let c = crate::sim::control::Chain::new(); // crate::eval\n";
    let found: Vec<String> = crate_modules(src).into_iter().collect();
    assert_eq!(found, ["demo", "geom", "scene", "sim"]);
}

#[test]
fn every_module_has_a_layer() {
    let lib = std::fs::read_to_string("src/lib.rs").unwrap();
    let declared: BTreeSet<&str> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    let placed: BTreeSet<&str> = LAYERS
        .iter()
        .flat_map(|(_, ms)| ms.iter().copied())
        .collect();
    assert_eq!(
        declared, placed,
        "src/lib.rs declares these modules; LAYERS places these"
    );
}

#[test]
fn layers_depend_one_way() {
    let src = Path::new("src");
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for file in &files {
        let Some(module) = module_of(src, file) else {
            continue;
        };
        let Some(own) = layer_of(&module) else {
            wrong.push(format!("{}: module {module} has no layer", file.display()));
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        for used in crate_modules(&text) {
            if used == module {
                continue;
            }
            match layer_of(&used) {
                Some(l) if l < own => {}
                Some(l) => wrong.push(format!(
                    "{}: {module} ({}) uses {used} ({})",
                    file.display(),
                    LAYERS[own].0,
                    LAYERS[l].0
                )),
                None => wrong.push(format!(
                    "{}: uses crate::{used}, which has no layer",
                    file.display()
                )),
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layer order:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_simulator_inside_depends_one_way() {
    let sim = Path::new("src/sim");
    let mut files = Vec::new();
    rust_files(sim, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(sim).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        let module = first.trim_end_matches(".rs");
        if module == "mod" {
            continue;
        }
        let Some(own) = sim_layer_of(module) else {
            wrong.push(format!("{}: sim::{module} has no layer", file.display()));
            continue;
        };
        // `super` is `sim` in src/sim/X.rs and src/sim/X/mod.rs only.
        let direct = rel.components().count() == 1
            || rel.ends_with("mod.rs") && rel.components().count() == 2;
        let text = std::fs::read_to_string(file).unwrap();
        for used in sim_modules(&text, direct) {
            let l = sim_layer_of(&used).unwrap();
            if used != module && l >= own {
                wrong.push(format!(
                    "{}: sim::{module} ({}) uses sim::{used} ({})",
                    file.display(),
                    SIM_LAYERS[own].0,
                    SIM_LAYERS[l].0
                ));
            }
        }
    }
    let declared: BTreeSet<String> = std::fs::read_to_string("src/sim/mod.rs")
        .unwrap()
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';').to_string())
        .collect();
    let placed: BTreeSet<String> = SIM_LAYERS
        .iter()
        .flat_map(|(_, ms)| ms.iter().map(|m| m.to_string()))
        .collect();
    assert_eq!(
        declared, placed,
        "src/sim/mod.rs declares these modules; SIM_LAYERS places these"
    );
    assert!(
        wrong.is_empty(),
        "imports inside sim against its order:\n{}",
        wrong.join("\n")
    );
}
