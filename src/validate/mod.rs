//! Validation: run a task model in the scene and compare the simulated contact-state
//! sequence with the demonstration's, as its observation shows it ([`observed`]).

pub mod observed;

use crate::demo::{ArticulationEvent, ContactChange, ContactEvent};
use crate::scene::Scene;
use crate::sim::contacts::{pair_name, ContactState};
use crate::sim::{simulate, SimError, SimOptions, SimRun};
use crate::task::{Action, TaskModel};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Where the first difference between the expected and simulated sequences lies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Index in the sequences.
    pub index: usize,
    /// The expected state (none: the simulation had more states).
    pub expected: Option<ContactState>,
    /// The simulated state (none: the simulation ended early).
    pub got: Option<ContactState>,
    /// The task step running when the simulated state began (or the failed step).
    pub step: Option<usize>,
    /// That step's action.
    pub action: Option<String>,
    /// That step's instruction, when it came from a demonstration.
    pub instruction: Option<String>,
}

/// The verdict on a task model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Whether the simulation reproduced the expected contact states and every step succeeded.
    pub pass: bool,
    /// Why it failed, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Where the expected sequence came from: "ground truth" or "task model".
    pub expected_from: String,
    /// The expected sequence.
    pub expected: Vec<ContactState>,
    /// The simulated sequence.
    pub got: Vec<ContactState>,
    /// For each simulated state, whether it began while the robot turned or slid a handle
    /// (where letting go and taking it again is a regrasp).
    #[serde(default)]
    pub got_in_turn: Vec<bool>,
    /// The first difference, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence: Option<Divergence>,
    /// The simulation's first step failure, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sim_failure: Option<String>,
}

/// The entity a grasp stands for in contact states.
fn grasp_entity(scene: &Scene, grasp: &str) -> String {
    scene
        .grasp(grasp)
        .map(|g| g.name.clone())
        .unwrap_or_else(|| grasp.to_string())
}

/// The entity a surface stands for in contact states (its collision name, or its object).
pub fn surface_entity(scene: &Scene, surface: &str) -> String {
    scene
        .surface(surface)
        .map(|s| s.collision.clone().unwrap_or_else(|| s.object.clone()))
        .unwrap_or_else(|| surface.to_string())
}

fn initial_articulations(scene: &Scene) -> BTreeMap<String, String> {
    scene
        .config
        .articulations
        .iter()
        .map(|a| (a.name.clone(), "closed".to_string()))
        .collect()
}

/// The demonstration's contact-state sequence from contact and articulation events (observed,
/// or true for evaluation), in the simulation's names: the demonstrator's hands are the
/// "gripper"; contacts of the hand with anything but a grasp of the scene (a touch of the
/// table) are not part of the task and are left out. Where `start_ns` (the recording's first
/// instant) is given and nothing changes then, the sequence begins with the state before any
/// change: no contacts, every part closed.
pub fn expected_from_events(
    contact_events: &[ContactEvent],
    articulation_events: &[ArticulationEvent],
    scene: &Scene,
    start_ns: Option<crate::demo::TimeNs>,
) -> Vec<ContactState> {
    let grasps: BTreeSet<String> = scene.config.grasps.iter().map(|g| g.name.clone()).collect();
    let rename = |e: &str| -> String {
        if observed::is_hand_entity(e) {
            "gripper".into()
        } else {
            e.to_string()
        }
    };
    enum Change<'a> {
        Contact(bool, String),
        Articulation(&'a str, &'a str),
    }
    let mut changes: Vec<(crate::demo::TimeNs, Change)> = Vec::new();
    for e in contact_events {
        let (a, b) = (rename(&e.a), rename(&e.b));
        let hand = a == "gripper" || b == "gripper";
        if hand && !(grasps.contains(&a) || grasps.contains(&b)) {
            continue;
        }
        changes.push((
            e.t_ns,
            Change::Contact(e.change == ContactChange::Begin, pair_name(&a, &b)),
        ));
    }
    for e in articulation_events {
        changes.push((e.t_ns, Change::Articulation(&e.name, &e.state)));
    }
    changes.sort_by_key(|c| c.0);
    let mut contacts: BTreeSet<String> = BTreeSet::new();
    let mut arts = initial_articulations(scene);
    let mut out: Vec<ContactState> = Vec::new();
    if start_ns.is_some_and(|s| changes.first().is_some_and(|c| c.0 > s)) {
        out.push(ContactState {
            contacts: Vec::new(),
            articulations: arts.clone(),
        });
    }
    let mut i = 0;
    while i < changes.len() {
        let t = changes[i].0;
        while i < changes.len() && changes[i].0 == t {
            match &changes[i].1 {
                Change::Contact(true, p) => {
                    contacts.insert(p.clone());
                }
                Change::Contact(false, p) => {
                    contacts.remove(p);
                }
                Change::Articulation(n, s) => {
                    arts.insert(n.to_string(), s.to_string());
                }
            }
            i += 1;
        }
        let state = ContactState {
            contacts: contacts.iter().cloned().collect(),
            articulations: arts.clone(),
        };
        if out.last() != Some(&state) {
            out.push(state);
        }
    }
    out
}

/// The contact-state sequence a task model implies: objects start on the surfaces they are
/// first detached from, a grasp adds the gripper's contact, a turn flips its articulation.
pub fn expected_from_task(task: &TaskModel, scene: &Scene) -> Vec<ContactState> {
    let mut contacts: BTreeSet<String> = BTreeSet::new();
    let mut seen: BTreeSet<String> = BTreeSet::new();
    for s in &task.steps {
        let Some(o) = &s.object else { continue };
        let o = grasp_entity(scene, o);
        match s.action {
            Action::DetachFromPlane if !seen.contains(&o) => {
                for sf in &s.surfaces {
                    contacts.insert(pair_name(&o, &surface_entity(scene, sf)));
                }
                seen.insert(o);
            }
            Action::AttachToPlane => {
                seen.insert(o);
            }
            _ => {}
        }
    }
    let art_of = |grasp: &str| -> Option<String> {
        let g = scene.grasp(grasp)?;
        g.link.as_ref()?;
        scene
            .config
            .articulations
            .iter()
            .find(|a| a.object == g.object)
            .map(|a| a.name.clone())
    };
    let mut arts = initial_articulations(scene);
    let mut out = vec![ContactState {
        contacts: contacts.iter().cloned().collect(),
        articulations: arts.clone(),
    }];
    for s in &task.steps {
        let Some(o) = &s.object else { continue };
        let e = grasp_entity(scene, o);
        match s.action {
            Action::GraspObject => {
                contacts.insert(pair_name("gripper", &e));
            }
            Action::ReleaseObject => {
                contacts.remove(&pair_name("gripper", &e));
            }
            Action::DetachFromPlane => {
                for sf in &s.surfaces {
                    contacts.remove(&pair_name(&e, &surface_entity(scene, sf)));
                }
            }
            Action::AttachToPlane => {
                for sf in &s.surfaces {
                    contacts.insert(pair_name(&e, &surface_entity(scene, sf)));
                }
            }
            Action::OpenByRotate | Action::OpenBySlide => {
                if let Some(a) = art_of(o) {
                    arts.insert(a, "open".into());
                }
            }
            Action::CloseByRotate | Action::CloseBySlide => {
                if let Some(a) = art_of(o) {
                    arts.insert(a, "closed".into());
                }
            }
            _ => {}
        }
        let state = ContactState {
            contacts: contacts.iter().cloned().collect(),
            articulations: arts.clone(),
        };
        if out.last() != Some(&state) {
            out.push(state);
        }
    }
    out
}

/// Whether `g` lies between two consecutive expected states: every contact both share is
/// there, every other one is one of theirs, and each articulation is in one of their states.
pub fn between(a: &ContactState, b: &ContactState, g: &ContactState) -> bool {
    let both = a.contacts.iter().filter(|c| b.contacts.contains(c));
    let from_either = g
        .contacts
        .iter()
        .all(|c| a.contacts.contains(c) || b.contacts.contains(c));
    let arts = g
        .articulations
        .iter()
        .all(|(k, v)| a.articulations.get(k) == Some(v) || b.articulations.get(k) == Some(v));
    both.clone().all(|c| g.contacts.contains(c)) && from_either && arts
}

/// Whether `g` is the robot letting go of what it holds in state `a` and taking it again in
/// the very next state (a regrasp, e.g. to go on turning a handle): `a` without one of its
/// gripper contacts, nothing else changed, and `after` has that contact back.
fn regrasp(a: &ContactState, g: &ContactState, after: Option<&ContactState>) -> bool {
    let missing: Vec<&String> = a
        .contacts
        .iter()
        .filter(|c| !g.contacts.contains(c))
        .collect();
    let [pair] = missing.as_slice() else {
        return false;
    };
    let gripper = pair.split('-').any(|e| e == "gripper");
    let nothing_new = g.contacts.iter().all(|c| a.contacts.contains(c));
    gripper
        && nothing_new
        && g.articulations == a.articulations
        && after.is_some_and(|n| n.contacts.contains(pair))
}

/// Whether `g`, though it is the next expected state (the demonstration lets go here too),
/// is a regrasp: it begins while the robot turns a handle (`in_turn`), the robot takes the
/// same thing again right after, and the demonstration goes on elsewhere rather than taking
/// it again itself.
fn regrasp_not_progress(
    expected: &[ContactState],
    i: usize,
    g: &ContactState,
    after: Option<&ContactState>,
    in_turn: bool,
) -> bool {
    in_turn
        && expected.get(i + 1) == Some(g)
        && after == Some(&expected[i])
        && expected.get(i + 2) != Some(&expected[i])
        && regrasp(&expected[i], g, after)
}

/// For each simulated contact state, whether it began during a step that turns or slides a
/// handle.
pub fn turning_states(run: &SimRun) -> Vec<bool> {
    run.contact_states
        .iter()
        .map(|span| {
            run.outcomes.iter().any(|o| {
                o.start <= span.start + 1e-9
                    && span.start <= o.end + 1e-9
                    && matches!(
                        o.action,
                        Action::OpenByRotate
                            | Action::CloseByRotate
                            | Action::OpenBySlide
                            | Action::CloseBySlide
                    )
            })
        })
        .collect()
}

/// Number of changes (contacts and articulations) from `a` to `b`.
fn changes(a: &ContactState, b: &ContactState) -> usize {
    let c = a
        .contacts
        .iter()
        .filter(|c| !b.contacts.contains(c))
        .count()
        + b.contacts
            .iter()
            .filter(|c| !a.contacts.contains(c))
            .count();
    let arts = a
        .articulations
        .iter()
        .filter(|(k, v)| b.articulations.get(*k) != Some(*v))
        .count();
    c + arts
}

/// Compares a run's contact states with the expected ones. Where the expected sequence
/// changes several contacts at once (the demonstration's events share an instant), the
/// simulation may pass through the states in between.
pub fn judge(
    task: &TaskModel,
    run: &SimRun,
    expected: Vec<ContactState>,
    expected_from: &str,
) -> Verdict {
    let got = run.sequence();
    let in_turn = turning_states(run);
    let aligned = align_states(&expected, &got, &in_turn);
    // The expected state reached so far, before any divergence.
    let reached = |upto: usize| {
        aligned[..upto]
            .iter()
            .rev()
            .find_map(|a| match a {
                Aligned::Matches(i) | Aligned::Between(i) => Some(*i),
                _ => None,
            })
            .unwrap_or(0)
    };
    let first: Option<(usize, Option<usize>)> =
        match aligned.iter().position(|a| *a == Aligned::Diverges) {
            Some(0) => Some((0, Some(0))),
            Some(k) => Some((reached(k) + 1, Some(k))),
            None => {
                let i = reached(aligned.len());
                if !expected.is_empty() && i + 1 < expected.len() {
                    Some((i + 1, None))
                } else if got.is_empty() && !expected.is_empty() {
                    Some((0, None))
                } else {
                    None
                }
            }
        };
    let failed_step = run.outcomes.iter().find(|o| !o.ok).map(|o| o.index);
    let divergence = first.map(|(index, at)| {
        let step = match at.and_then(|k| run.contact_states.get(k)) {
            Some(span) => run
                .outcomes
                .iter()
                .find(|o| o.start <= span.start + 1e-9 && span.start <= o.end + 1e-9)
                .map(|o| o.index),
            None => failed_step.or(run.outcomes.last().map(|o| o.index)),
        };
        let s = step.and_then(|i| task.steps.get(i));
        Divergence {
            index,
            expected: expected.get(index).cloned(),
            got: at.and_then(|k| got.get(k)).cloned(),
            step,
            action: s.map(|s| s.action.name().to_string()),
            instruction: s
                .and_then(|s| s.origin.as_ref())
                .map(|o| o.instruction.clone()),
        }
    });
    let show = |s: &Option<ContactState>| match s {
        Some(s) => describe_state(s),
        None => "(no state)".into(),
    };
    let reason = match (&divergence, &run.failure) {
        (Some(d), _) => Some(format!(
            "contact state {} differs: expected {}, got {}{}{}",
            d.index,
            show(&d.expected),
            show(&d.got),
            d.step
                .map(|i| format!(" during step {i} ({})", d.action.as_deref().unwrap_or("?")))
                .unwrap_or_default(),
            run.failure
                .as_ref()
                .map(|f| format!("; the simulation reports: {f}"))
                .unwrap_or_default()
        )),
        (None, Some(f)) => Some(format!("the contact states match but a step failed: {f}")),
        (None, None) => None,
    };
    Verdict {
        pass: reason.is_none(),
        reason,
        expected_from: expected_from.to_string(),
        expected,
        got,
        got_in_turn: in_turn,
        divergence,
        sim_failure: run.failure.clone(),
    }
}

/// Where one simulated state falls in the expected sequence, as [`judge`] walks it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aligned {
    /// It is expected state `i`.
    Matches(usize),
    /// It lies between expected states `i` and `i + 1`, which change several contacts at once.
    Between(usize),
    /// It is the first state that fits nowhere: the divergence (every later state is
    /// unaligned too).
    Diverges,
    /// It comes after the divergence.
    After,
}

/// Lines the simulated states up with the expected ones, one entry per simulated state: the
/// comparison [`judge`] makes.
pub fn align_states(
    expected: &[ContactState],
    got: &[ContactState],
    got_in_turn: &[bool],
) -> Vec<Aligned> {
    let mut out = Vec::with_capacity(got.len());
    let mut i = 0usize;
    let mut diverged = false;
    for (k, g) in got.iter().enumerate() {
        if diverged {
            out.push(Aligned::After);
            continue;
        }
        let a = if expected.is_empty() {
            Aligned::Diverges
        } else if k == 0 {
            if *g == expected[0] {
                Aligned::Matches(0)
            } else {
                Aligned::Diverges
            }
        } else if *g == expected[i] {
            Aligned::Matches(i)
        } else if regrasp_not_progress(
            expected,
            i,
            g,
            got.get(k + 1),
            got_in_turn.get(k).copied().unwrap_or(false),
        ) {
            Aligned::Between(i)
        } else {
            match expected.get(i + 1) {
                Some(next) if g == next => {
                    i += 1;
                    Aligned::Matches(i)
                }
                Some(next) if changes(&expected[i], next) > 1 && between(&expected[i], next, g) => {
                    Aligned::Between(i)
                }
                _ if regrasp(&expected[i], g, got.get(k + 1)) => Aligned::Between(i),
                _ => Aligned::Diverges,
            }
        };
        diverged = a == Aligned::Diverges;
        out.push(a);
    }
    out
}

/// A contact state in words: "{cup-table, gripper-handle} door open".
pub fn describe_state(s: &ContactState) -> String {
    let arts: Vec<String> = s
        .articulations
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    format!("{{{}}} {}", s.contacts.join(", "), arts.join(", "))
}

/// Where a verdict's expected contact states come from.
pub const EXPECTED_FROM_OBSERVATION: &str = "observation";

/// Simulates a task and judges it against the demonstration's contact-state sequence
/// `expected` (from [`expected_from_events`] on the observed events). A task the simulation
/// cannot even start is an error.
pub fn validate(
    scene: &Scene,
    task: &TaskModel,
    expected: &[ContactState],
) -> Result<(SimRun, Verdict), SimError> {
    let run = simulate(scene, task, SimOptions::default())?;
    let verdict = judge(task, &run, expected.to_vec(), EXPECTED_FROM_OBSERVATION);
    Ok((run, verdict))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(contacts: &[&str], door: &str) -> ContactState {
        ContactState {
            contacts: contacts.iter().map(|s| s.to_string()).collect(),
            articulations: [("door".to_string(), door.to_string())].into(),
        }
    }

    #[test]
    fn a_recording_that_starts_before_any_contact_begins_with_the_empty_state() {
        let scene = crate::scene::Scene::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave"),
        )
        .unwrap();
        let contact = |t_ns, change| ContactEvent {
            t_ns,
            change,
            a: "hand_right".into(),
            b: "handle".into(),
        };
        let events = [
            contact(2_000_000_000, ContactChange::Begin),
            contact(5_000_000_000, ContactChange::End),
        ];
        let opened = [ArticulationEvent {
            t_ns: 3_000_000_000,
            name: "door".into(),
            state: "open".into(),
        }];
        let held = [
            state(&["gripper-handle"], "closed"),
            state(&["gripper-handle"], "open"),
            state(&[], "open"),
        ];
        // Started at 0 s, two seconds before the hand took the handle: the state before it.
        let from_start = expected_from_events(&events, &opened, &scene, Some(0));
        assert_eq!(from_start[0], state(&[], "closed"));
        assert_eq!(from_start[1..], held);
        // Started as the hand took it (or with no start given): the first change is the
        // first state, as before.
        assert_eq!(
            expected_from_events(&events, &opened, &scene, Some(2_000_000_000)),
            held
        );
        assert_eq!(expected_from_events(&events, &opened, &scene, None), held);
    }

    #[test]
    fn a_regrasp_of_the_held_handle_is_one_hold() {
        let expected = [
            state(&["cup-table"], "open"),
            state(&["cup-table", "gripper-handle"], "open"),
            state(&["cup-table", "gripper-handle"], "closed"),
        ];
        // Let go of the handle and take it again halfway through the close.
        let got = [
            expected[0].clone(),
            expected[1].clone(),
            state(&["cup-table"], "open"),
            expected[1].clone(),
            expected[2].clone(),
        ];
        use Aligned::*;
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Matches(1), Between(1), Matches(1), Matches(2)]
        );
        // Letting go while something else changes is not a regrasp.
        let got = [
            expected[0].clone(),
            expected[1].clone(),
            state(&["cup-floor"], "open"),
            expected[1].clone(),
        ];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Matches(1), Diverges, After]
        );
        // Nor is a let-go the handle is not taken again right after.
        let got = [
            expected[0].clone(),
            expected[1].clone(),
            state(&["cup-table"], "open"),
            state(&["cup-table"], "closed"),
        ];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Matches(1), Diverges, After]
        );
        // Where the demonstration itself lets go, that is progress, not a regrasp.
        let expected = [
            expected[1].clone(),
            state(&["cup-table"], "open"),
            expected[1].clone(),
            expected[2].clone(),
        ];
        let got = expected.clone();
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Matches(1), Matches(2), Matches(3)]
        );
        // Where the demonstration lets go and goes on to something else, a robot that lets go
        // and takes the handle again at once is regrasping, and the let-go after that is the
        // demonstration's.
        let expected = [
            state(&["cup-table", "gripper-handle"], "open"),
            state(&["cup-table"], "open"),
            state(&["cup-gripper"], "open"),
        ];
        let got = [
            expected[0].clone(),
            expected[1].clone(),
            expected[0].clone(),
            expected[1].clone(),
            expected[2].clone(),
        ];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Between(0), Matches(0), Matches(1), Matches(2)]
        );
        // Outside a turn, taking the handle again is a step of its own (the wrong object,
        // say): the let-go is the demonstration's, and taking the handle again diverges.
        assert_eq!(
            align_states(&expected, &got, &[false; 5]),
            [Matches(0), Matches(1), Diverges, After, After]
        );
    }

    #[test]
    fn states_line_up_as_judged() {
        let expected = [
            state(&["cup-table"], "open"),
            state(&["cup-gripper"], "open"),
            state(&["cup-gripper", "cup-floor"], "open"),
        ];
        // The grasp before the lift: both contacts for a moment, between states 0 and 1.
        let got = [
            expected[0].clone(),
            state(&["cup-gripper", "cup-table"], "open"),
            expected[1].clone(),
            expected[2].clone(),
        ];
        use Aligned::*;
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Between(0), Matches(1), Matches(2)]
        );
        let got = [expected[0].clone(), state(&["cup-floor"], "open")];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Diverges]
        );
        let got = [
            expected[0].clone(),
            state(&["cup-gripper", "robot-table"], "open"),
            expected[1].clone(),
        ];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Diverges, After]
        );
        // The door state of a between state must be one of its neighbours'.
        let got = [
            expected[0].clone(),
            state(&["cup-gripper", "cup-table"], "closed"),
        ];
        assert_eq!(
            align_states(&expected, &got, &vec![true; got.len()]),
            [Matches(0), Diverges]
        );
        assert_eq!(align_states(&[], &got, &[]), [Diverges, After]);
        assert_eq!(align_states(&expected, &[], &[]), []);
    }
}
