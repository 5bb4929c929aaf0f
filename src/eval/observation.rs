//! How well the estimates the chain makes from the observation alone do against the truth:
//! the scene registration (object placements) and the observed contact-state sequence.

use crate::demo::{ContactChange, ContactEvent, TimeNs, Truth};
use crate::scene::register::Registration;
use crate::scene::Scene;
use crate::sim::contacts::ContactState;
use crate::validate::observed::ObservedContacts;
use crate::validate::{between, expected_from_events};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// One registered object against its true placement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlacementError {
    /// The object.
    pub object: String,
    /// Distance of the registered from the true position (mm).
    pub position_mm: f64,
    /// Difference of the headings (degrees, absolute).
    pub yaw_deg: f64,
}

/// The registration's errors against the true layout (`truth.layout`); empty where the truth
/// holds no layout.
pub fn registration_errors(reg: &Registration, truth: &Truth) -> Vec<PlacementError> {
    let Some(layout) = crate::synth::dataset::Layout::from_truth(truth) else {
        return vec![];
    };
    reg.objects
        .iter()
        .filter_map(|r| {
            let t = layout.poses.get(&r.object)?;
            let d: f64 = (0..3)
                .map(|k| (r.pose.position[k] - t.position[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let dyaw = (r.pose.rpy[2] - t.rpy[2] + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            Some(PlacementError {
                object: r.object.clone(),
                position_mm: d * 1000.0,
                yaw_deg: dyaw.abs().to_degrees(),
            })
        })
        .collect()
}

/// The observed contact-state sequence against the true one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatesAccuracy {
    /// States in the sequence from the truth.
    pub true_states: usize,
    /// States in the sequence from the observation.
    pub observed_states: usize,
    /// Levenshtein distance between the two sequences (insertions, deletions, substitutions
    /// of whole states).
    pub edit_distance: usize,
    /// The same after leaving out transitional states: an observed state between two
    /// observed states that follow each other in the truth, made of their contacts (the
    /// truth puts events such as a grasp and the lift it starts at one instant; the
    /// observation sees the hand hold the cup before it rises).
    pub edit_distance_transitional: usize,
    /// For each true contact event that the observation shows too (the same pair, the same
    /// change, in order), the time between them (ms, observed minus true).
    pub timing_errors_ms: Vec<f64>,
    /// True contact events the observation does not show.
    pub missed_events: usize,
}

/// Checks that the truth speaks of the scene: every contact event between the hands and
/// things the scene has (objects, their parts, grasps, surfaces), every articulation event of
/// one of its articulations. Truth of another scene would read as failed checks.
pub fn check_truth_names(truth: &Truth, scene: &Scene) -> Result<(), String> {
    let mut known: BTreeSet<String> = scene.entity_names().into_iter().collect();
    known.extend(["hand_right", "hand_left"].map(String::from));
    known.extend(scene.objects.iter().map(|o| o.config.name.clone()));
    known.extend(scene.config.grasps.iter().map(|g| g.name.clone()));
    for (i, e) in truth.contact_events.iter().enumerate() {
        for name in [&e.a, &e.b] {
            if !known.contains(name) {
                return Err(format!(
                    "truth contact event {} names '{name}', which is not in the scene {}",
                    i + 1,
                    scene.config.name
                ));
            }
        }
    }
    for (i, e) in truth.articulation_events.iter().enumerate() {
        if !scene.config.articulations.iter().any(|a| a.name == e.name) {
            return Err(format!(
                "truth articulation event {} names '{}', which is not in the scene {}",
                i + 1,
                e.name,
                scene.config.name
            ));
        }
    }
    Ok(())
}

/// Compares the observed contact events with the truth's, as contact-state sequences in the
/// scene's names and event by event.
pub fn states_accuracy(
    observed: &ObservedContacts,
    truth: &Truth,
    scene: &Scene,
) -> StatesAccuracy {
    let want = expected_from_events(
        &truth.contact_events,
        &truth.articulation_events,
        scene,
        None,
    );
    let got = expected_from_events(
        &observed.contact_events,
        &observed.articulation_events,
        scene,
        None,
    );
    let (timing, missed) = event_timing(&observed.contact_events, &truth.contact_events);
    StatesAccuracy {
        true_states: want.len(),
        observed_states: got.len(),
        edit_distance: edit_distance(&want, &got),
        edit_distance_transitional: edit_distance(&want, &without_transitional(&got, &want)),
        timing_errors_ms: timing,
        missed_events: missed,
    }
}

/// `got` without its transitional states: each state between its neighbours (see
/// [`between`]) where the neighbours follow each other directly in `want`.
pub fn without_transitional(got: &[ContactState], want: &[ContactState]) -> Vec<ContactState> {
    let adjacent =
        |a: &ContactState, b: &ContactState| want.windows(2).any(|w| &w[0] == a && &w[1] == b);
    let mut out: Vec<ContactState> = Vec::new();
    for (i, s) in got.iter().enumerate() {
        let transitional = i > 0
            && i + 1 < got.len()
            && adjacent(&got[i - 1], &got[i + 1])
            && between(&got[i - 1], &got[i + 1], s);
        if !transitional {
            out.push(s.clone());
        }
    }
    out
}

/// Levenshtein distance between two state sequences.
pub fn edit_distance(a: &[ContactState], b: &[ContactState]) -> usize {
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, x) in a.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, y) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(x != y)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

fn key(e: &ContactEvent) -> (bool, String, String) {
    let (a, b) = if e.a <= e.b {
        (e.a.clone(), e.b.clone())
    } else {
        (e.b.clone(), e.a.clone())
    };
    (e.change == ContactChange::Begin, a, b)
}

/// Pairs each true event with the next observed event of the same pair and change, in order;
/// returns the time differences (ms) and how many true events found none.
fn event_timing(observed: &[ContactEvent], truth: &[ContactEvent]) -> (Vec<f64>, usize) {
    let mut used = vec![false; observed.len()];
    let mut errors = Vec::new();
    let mut missed = 0;
    let mut after: BTreeMap<(bool, String, String), usize> = BTreeMap::new();
    for t in truth {
        let k = key(t);
        let from = after.get(&k).copied().unwrap_or(0);
        let found = (from..observed.len()).find(|&i| !used[i] && key(&observed[i]) == k);
        match found {
            Some(i) => {
                used[i] = true;
                after.insert(k, i + 1);
                errors.push(ms(observed[i].t_ns - t.t_ns));
            }
            None => missed += 1,
        }
    }
    (errors, missed)
}

fn ms(dt: TimeNs) -> f64 {
    dt as f64 * 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(c: &[&str]) -> ContactState {
        ContactState {
            contacts: c.iter().map(|s| s.to_string()).collect(),
            articulations: Default::default(),
        }
    }

    #[test]
    fn edit_distance_counts_whole_states() {
        let a = [state(&["cup-table"]), state(&["cup-gripper"]), state(&[])];
        let b = [state(&["cup-table"]), state(&[])];
        assert_eq!(edit_distance(&a, &b), 1);
        assert_eq!(edit_distance(&a, &a), 0);
        assert_eq!(edit_distance(&a, &[]), 3);
        let c = [
            state(&["cup-floor"]),
            state(&["cup-gripper"]),
            state(&["x"]),
        ];
        assert_eq!(edit_distance(&a, &c), 2);
    }

    #[test]
    fn a_grasp_before_the_lift_is_transitional_where_the_truth_has_both_at_once() {
        let want = [state(&["cup-table"]), state(&["cup-gripper"])];
        let got = [
            state(&["cup-table"]),
            state(&["cup-gripper", "cup-table"]),
            state(&["cup-gripper"]),
        ];
        assert_eq!(without_transitional(&got, &want), want.to_vec());
        // A state with a contact neither neighbour has is not transitional.
        let odd = [got[0].clone(), state(&["cup-floor"]), got[2].clone()];
        assert_eq!(without_transitional(&odd, &want), odd.to_vec());
        // Nor one between states the truth does not have in a row.
        let want = [
            state(&["cup-table"]),
            state(&["x"]),
            state(&["cup-gripper"]),
        ];
        assert_eq!(without_transitional(&got, &want), got.to_vec());
    }

    #[test]
    fn events_pair_in_order_by_pair_and_change() {
        let ev = |t: TimeNs, begin: bool, a: &str, b: &str| ContactEvent {
            t_ns: t,
            change: if begin {
                ContactChange::Begin
            } else {
                ContactChange::End
            },
            a: a.into(),
            b: b.into(),
        };
        let truth = [
            ev(1_000_000_000, true, "hand_right", "cup"),
            ev(2_000_000_000, false, "hand_right", "cup"),
            ev(3_000_000_000, true, "hand_right", "cup"),
        ];
        // The pair named the other way round is the same pair; the second begin is missing.
        let obs = [
            ev(1_050_000_000, true, "cup", "hand_right"),
            ev(1_900_000_000, false, "hand_right", "cup"),
        ];
        let (err, missed) = event_timing(&obs, &truth);
        assert_eq!(err, vec![50.0, -100.0]);
        assert_eq!(missed, 1);
    }
}
