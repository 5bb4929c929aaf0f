//! Reading events from caption text: the small grammar of lfo's captions ("open the
//! microwave door", "take the cup from the table", "put the cup in the microwave", "reach
//! for the cup", "carry the cup", "nothing"), grounded in the scene and the hand path.
//!
//! A learned captioner gives words only, and it gives the same words to every segment of an
//! action (its reach, its motion, its release). [`ground`] turns a run of consecutive
//! segments with the same caption into one event, placed on the segment where the hand does
//! what the verb says: the longest hand path for a turn or a carry, the largest rise for a
//! take, and for a put the segment whose end leaves the held object resting on the surface
//! the caption names (the object's position is read from the hand there).

use super::kinematic::resting_surface;
use super::{segment_points, Event};
use crate::scene::Scene;
use crate::split::Segment;
use crate::synth::demonstrator::half_height;
use crate::task::articulation::PathPoint;
use rapier3d::glamx::DVec3;
use std::collections::BTreeMap;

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
        .find(|s| mentions(place, &s.object) || mentions(place, &s.name))
        .map(|s| s.name.clone());
    Some(Intent {
        verb,
        grasp,
        articulation,
        surface,
    })
}

fn path_length(pts: &[PathPoint]) -> f64 {
    pts.windows(2)
        .map(|w| (DVec3::from_array(w[1].position) - DVec3::from_array(w[0].position)).length())
        .sum()
}

fn rise(pts: &[PathPoint]) -> f64 {
    match pts.first() {
        Some(p0) => pts
            .iter()
            .map(|p| p.position[2] - p0.position[2])
            .fold(0.0, f64::max),
        None => 0.0,
    }
}

/// The index in `run` of the segment with the largest score (the first of equals).
fn best(run: &[usize], score: impl Fn(usize) -> f64) -> usize {
    let mut at = run[0];
    let mut top = f64::NEG_INFINITY;
    for &k in run {
        let s = score(k);
        if s > top {
            top = s;
            at = k;
        }
    }
    at
}

/// Events of captioned segments: one per run of consecutive segments with the same caption
/// the grammar reads, placed on the segment of the run where the hand does it.
pub fn ground(
    texts: &[String],
    path: &[PathPoint],
    segments: &[Segment],
    scene: &Scene,
) -> Vec<Option<Event>> {
    const REST_TOLERANCE: f64 = 0.05;
    const NEAR: f64 = 0.08;
    let mut events: Vec<Option<Event>> = vec![None; texts.len()];
    // Where each free object is: its centre, its grasp point and the surface it rests on.
    let mut objects: BTreeMap<String, (DVec3, DVec3, Option<String>)> = BTreeMap::new();
    for g in &scene.config.grasps {
        if g.link.is_some() {
            continue;
        }
        let (Some(pose), Some(half)) = (scene.object_pose(&g.object), half_height(scene, &g.object))
        else {
            continue;
        };
        let centre = pose.translation;
        let point = pose * DVec3::from_array(g.point);
        let surface = resting_surface(scene, centre, half, 0.025);
        objects.insert(g.name.clone(), (centre, point, surface));
    }
    // The held object's centre relative to the hand.
    let mut offsets: BTreeMap<String, DVec3> = BTreeMap::new();
    let pts = |k: usize| segment_points(path, &segments[k]);
    let n = texts.len().min(segments.len());
    let mut i = 0;
    while i < n {
        let mut j = i + 1;
        while j < n && texts[j] == texts[i] {
            j += 1;
        }
        let run: Vec<usize> = (i..j).collect();
        i = j;
        let Some(intent) = parse(&texts[run[0]], scene) else {
            continue;
        };
        let grasp = intent.grasp.clone();
        match intent.verb {
            Verb::Open | Verb::Close => {
                let k = best(&run, |k| path_length(pts(k)));
                let articulation = intent.articulation.clone().unwrap_or_default();
                events[k] = Some(if intent.verb == Verb::Open {
                    Event::Open {
                        grasp,
                        articulation,
                    }
                } else {
                    Event::Close {
                        grasp,
                        articulation,
                    }
                });
            }
            Verb::Take => {
                let k = best(&run, |k| rise(pts(k)));
                let (centre, point, surface) = objects
                    .get(&grasp)
                    .cloned()
                    .unwrap_or((DVec3::ZERO, DVec3::ZERO, None));
                let hand = pts(k).first().map(|p| DVec3::from_array(p.position));
                let offset = match hand {
                    Some(h) if (h - point).length() < NEAR => centre - h,
                    _ => centre - point,
                };
                offsets.insert(grasp.clone(), offset);
                let surface = surface.or(intent.surface.clone()).unwrap_or_default();
                events[k] = Some(Event::Take { grasp, surface });
            }
            Verb::Put => {
                let half = objects
                    .get(&grasp)
                    .and_then(|_| {
                        scene
                            .config
                            .grasps
                            .iter()
                            .find(|g| g.name == grasp)
                            .and_then(|g| half_height(scene, &g.object))
                    })
                    .unwrap_or(0.0);
                let offset = offsets.get(&grasp).copied().unwrap_or_else(|| {
                    objects
                        .get(&grasp)
                        .map(|(c, p, _)| *c - *p)
                        .unwrap_or(DVec3::ZERO)
                });
                let end = |k: usize| pts(k).last().map(|p| DVec3::from_array(p.position));
                // (segment, object centre, surface it rests on), for each segment end.
                let ends: Vec<(usize, DVec3, Option<String>)> = run
                    .iter()
                    .filter_map(|&k| {
                        let c = end(k)? + offset;
                        Some((k, c, resting_surface(scene, c, half, REST_TOLERANCE)))
                    })
                    .collect();
                let lowest = |list: Vec<&(usize, DVec3, Option<String>)>| {
                    list.into_iter()
                        .min_by(|a, b| a.1.z.total_cmp(&b.1.z))
                        .cloned()
                };
                let chosen = lowest(
                    ends.iter()
                        .filter(|e| e.2.is_some() && (intent.surface.is_none() || e.2 == intent.surface))
                        .collect(),
                )
                .or_else(|| lowest(ends.iter().filter(|e| e.2.is_some()).collect()))
                .or_else(|| lowest(ends.iter().collect()));
                let Some((k, centre, surface)) = chosen else {
                    continue;
                };
                let surface = surface.or(intent.surface.clone()).unwrap_or_default();
                if let Some(o) = objects.get_mut(&grasp) {
                    *o = (centre, centre - offset, Some(surface.clone()));
                }
                events[k] = Some(Event::Put {
                    grasp,
                    surface,
                    position: centre.to_array(),
                });
            }
            Verb::Reach => {
                events[run[run.len() - 1]] = Some(Event::Reach { grasp });
            }
            Verb::Carry => {
                let k = best(&run, |k| path_length(pts(k)));
                events[k] = Some(Event::Carry { grasp });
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
        assert_eq!((put.verb, put.surface.as_deref()), (Verb::Put, Some("microwave_floor")));
        let out = p("take the cup out of the microwave").unwrap();
        assert_eq!(out.surface.as_deref(), Some("microwave_floor"));
        let reach = p("reach for the handle of the microwave door").unwrap();
        assert_eq!((reach.verb, reach.grasp.as_str()), (Verb::Reach, "handle"));
        assert_eq!(p("close the microwave door").unwrap().verb, Verb::Close);
        assert!(p("nothing").is_none());
        assert!(p("open the cup").is_none(), "a cup has no articulation");
        assert!(p("wave at the camera").is_none());
    }
}
