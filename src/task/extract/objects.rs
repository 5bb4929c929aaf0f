//! The objects an instruction names, checked against the scene's before a task is built.

use super::*;

/// Object words an instruction may name; each must be in the scene when an instruction uses it.
pub(super) const OBJECT_WORDS: &[&str] = &[
    "cup",
    "mug",
    "glass",
    "bottle",
    "plate",
    "bowl",
    "fridge",
    "refrigerator",
    "oven",
    "drawer",
    "cabinet",
    "box",
    "can",
    "kettle",
    "pan",
    "pot",
    "spoon",
    "fork",
    "knife",
    "book",
    "phone",
    "door",
    "microwave",
    "table",
    "handle",
    "shelf",
    "sink",
    "lid",
    "jar",
    "apple",
    "banana",
    "toaster",
    "dishwasher",
    "sponge",
    "towel",
];

/// Checks that every object word of the instructions is in the scene.
pub fn check_instruction_objects(
    instructions: &[String],
    scene: &Scene,
) -> Result<(), ExtractError> {
    let mut known: Vec<String> = Vec::new();
    let mut add = |s: &str| {
        for w in s.split(['_', '-', ' ']) {
            let w = w.to_lowercase();
            if !w.is_empty() && !known.contains(&w) {
                known.push(w);
            }
        }
    };
    for o in &scene.objects {
        add(&o.config.name);
    }
    for g in &scene.config.grasps {
        add(&g.name);
    }
    for s in &scene.config.surfaces {
        add(&s.name);
    }
    for a in &scene.config.articulations {
        add(&a.name);
    }
    for (index, text) in instructions.iter().enumerate() {
        for w in text.split(|c: char| !c.is_alphanumeric()) {
            let w = w.to_lowercase();
            let singular = w.strip_suffix('s').unwrap_or(&w).to_string();
            let is_object =
                OBJECT_WORDS.contains(&w.as_str()) || OBJECT_WORDS.contains(&singular.as_str());
            if is_object && !known.contains(&w) && !known.contains(&singular) {
                return Err(ExtractError::UnknownObject {
                    index,
                    text: text.clone(),
                    word: w,
                    known: known.join(", "),
                });
            }
        }
    }
    Ok(())
}
