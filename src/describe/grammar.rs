//! Reading events from caption text: the small grammar of lfo's captions ("open the
//! microwave door", "take the cup from the table", "put the cup in the microwave", "reach
//! for the cup", "carry the cup", "nothing"), grounded in the scene and the hand path.
//!
//! A learned captioner gives words only, and it gives the same words to every segment of an
//! action (its reach, its motion, its release). The words say what happened; where and how
//! (which segment holds the turn, the surface an object left, where it came to rest) comes
//! from the hand path: [`ground`] keeps, for each run of consecutive segments with the same
//! caption, the event of the kinematic tracker that does what the caption says.

use super::Event;
use crate::scene::Scene;

/// What a caption asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verb {
    /// "reach for ...".
    Reach,
    /// "take ...", "pick up ...".
    Take,
    /// "put ... in/on ...".
    Put,
    /// "open ...".
    Open,
    /// "close ...".
    Close,
    /// "carry ...", "move ...".
    Carry,
}

/// A caption read by the grammar.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Intent {
    /// The verb.
    pub verb: Verb,
    /// The grasp of the object acted on.
    pub grasp: String,
    /// The articulation turned, for a handle.
    pub articulation: Option<String>,
    /// The surface named after "in", "on", "from" or "out of".
    pub surface: Option<String>,
}

fn verb_of(word: &str) -> Option<Verb> {
    Some(match word {
        "reach" | "approach" => Verb::Reach,
        "take" | "pick" | "grab" | "lift" | "remove" => Verb::Take,
        "put" | "place" | "set" | "insert" => Verb::Put,
        "open" => Verb::Open,
        "close" | "shut" => Verb::Close,
        "carry" | "move" | "bring" => Verb::Carry,
        _ => return None,
    })
}

const PLACE_WORDS: &[&str] = &[
    "in", "into", "inside", "on", "onto", "from", "out", "off", "to",
];

/// Whether the words contain the phrase (underscores in scene names read as spaces).
fn mentions(words: &[&str], name: &str) -> bool {
    let phrase: Vec<&str> = name.split(['_', ' ']).filter(|s| !s.is_empty()).collect();
    !phrase.is_empty() && words.windows(phrase.len()).any(|w| w == phrase.as_slice())
}

/// Reads a caption: its verb, the object's grasp and the surface named. `None` for
/// "nothing" or a caption the grammar cannot read in this scene.
pub fn parse(text: &str, scene: &Scene) -> Option<Intent> {
    let lower = text.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .filter(|w| !w.is_empty())
        .collect();
    let (vi, verb) = words
        .iter()
        .enumerate()
        .find_map(|(i, w)| verb_of(w).map(|v| (i, v)))?;
    let rest = &words[vi + 1..];
    let split = rest
        .iter()
        .position(|w| PLACE_WORDS.contains(w))
        .unwrap_or(rest.len());
    let (thing, place) = (&rest[..split], &rest[split..]);
    let cfg = &scene.config;
    // A handle: named by its articulation ("the microwave door") or as a handle.
    let handle_of = |a: &crate::scene::ArticulationConfig| {
        cfg.grasps
            .iter()
            .find(|g| g.object == a.object && g.link.is_some())
            .map(|g| (g.name.clone(), Some(a.name.clone())))
    };
    let named = cfg
        .articulations
        .iter()
        .find(|a| mentions(thing, &a.name))
        .and_then(handle_of)
        .or_else(|| {
            cfg.grasps
                .iter()
                .filter(|g| g.link.is_none())
                .find(|g| mentions(thing, &g.name) || mentions(thing, &g.object))
                .map(|g| (g.name.clone(), None))
        })
        .or_else(|| {
            // "the handle", "the microwave": the articulation of the object named.
            cfg.articulations
                .iter()
                .find(|a| mentions(thing, "handle") || mentions(thing, &a.object))
                .and_then(handle_of)
        });
    let (grasp, articulation) = named?;
    if matches!(verb, Verb::Open | Verb::Close) && articulation.is_none() {
        return None;
    }
    let surface = cfg
        .surfaces
        .iter()
        .find(|s| {
            mentions(place, &s.object)
                || mentions(place, &s.name)
                || crate::scene::container_name(scene, &s.name).is_some_and(|c| mentions(place, &c))
        })
        .map(|s| s.name.clone());
    Some(Intent {
        verb,
        grasp,
        articulation,
        surface,
    })
}

/// Whether an event is what an intent says: the same action on the same grasp.
fn agrees(intent: &Intent, event: &Event) -> bool {
    let (verb, grasp) = match event {
        Event::Reach { grasp } => (Verb::Reach, grasp),
        Event::Take { grasp, .. } => (Verb::Take, grasp),
        Event::Carry { grasp } => (Verb::Carry, grasp),
        Event::Put { grasp, .. } => (Verb::Put, grasp),
        Event::Open { grasp, .. } => (Verb::Open, grasp),
        Event::Close { grasp, .. } => (Verb::Close, grasp),
    };
    verb == intent.verb && *grasp == intent.grasp
}

/// Events of captioned segments, confirmed by the hand path: for each run of consecutive
/// segments with the same caption that the grammar reads, the event of `tracked` (the
/// kinematic describer's, one per segment) that does what the caption says, within the run
/// or on a segment next to it. A caption the hand path does not bear out gives no event, and
/// neither does a tracked event no caption names.
pub fn ground(texts: &[String], tracked: &[Option<Event>], scene: &Scene) -> Vec<Option<Event>> {
    let n = texts.len().min(tracked.len());
    let mut events: Vec<Option<Event>> = vec![None; texts.len()];
    let mut used = vec![false; n];
    let mut i = 0;
    while i < n {
        let mut j = i + 1;
        while j < n && texts[j] == texts[i] {
            j += 1;
        }
        let (lo, hi) = (i, j);
        i = j;
        let Some(intent) = parse(&texts[lo], scene) else {
            continue;
        };
        // Inside the run first, then its neighbours.
        let candidates = (lo..hi).chain([lo.wrapping_sub(1), hi]);
        for k in candidates {
            if k >= n || used[k] {
                continue;
            }
            if let Some(e) = tracked[k].as_ref().filter(|e| agrees(&intent, e)) {
                events[k] = Some(e.clone());
                used[k] = true;
                break;
            }
        }
    }
    events
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        Scene::load(&root.join("scenes/microwave")).unwrap()
    }

    #[test]
    fn the_captions_of_lfo_read() {
        let s = scene();
        let p = |t: &str| parse(t, &s);
        let open = p("open the microwave door").unwrap();
        assert_eq!(open.verb, Verb::Open);
        assert_eq!(open.grasp, "handle");
        assert_eq!(open.articulation.as_deref(), Some("door"));
        let take = p("take the cup from the table").unwrap();
        assert_eq!((take.verb, take.grasp.as_str()), (Verb::Take, "cup"));
        assert_eq!(take.surface.as_deref(), Some("table_top"));
        let put = p("put the cup in the microwave").unwrap();
        assert_eq!(
            (put.verb, put.surface.as_deref()),
            (Verb::Put, Some("microwave_floor"))
        );
        let out = p("take the cup out of the microwave").unwrap();
        assert_eq!(out.surface.as_deref(), Some("microwave_floor"));
        let reach = p("reach for the handle of the microwave door").unwrap();
        assert_eq!((reach.verb, reach.grasp.as_str()), (Verb::Reach, "handle"));
        assert_eq!(p("close the microwave door").unwrap().verb, Verb::Close);
        assert!(p("nothing").is_none());
        assert!(p("open the cup").is_none(), "a cup has no articulation");
        assert!(p("wave at the camera").is_none());
    }

    #[test]
    fn captions_keep_the_tracked_events_they_name() {
        let s = scene();
        let t = |x: &str| x.to_string();
        let texts = vec![
            t("open the microwave door"),
            t("open the microwave door"),
            t("close the microwave door"),
            t("take the cup from the table"),
            t("nothing"),
        ];
        let open = Event::Open {
            grasp: "handle".into(),
            articulation: "door".into(),
        };
        let take = Event::Take {
            grasp: "cup".into(),
            surface: "table_top".into(),
        };
        let reach = Event::Reach {
            grasp: "cup".into(),
        };
        // The turn on the run's second segment; no close in the path; the take tracked one
        // segment after its caption; a reach no caption names.
        let tracked = vec![
            None,
            Some(open.clone()),
            None,
            Some(reach),
            Some(take.clone()),
        ];
        let e = ground(&texts, &tracked, &s);
        assert_eq!(e, vec![None, Some(open), None, None, Some(take)]);
    }
}
