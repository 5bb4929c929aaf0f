//! Contact states: at each instant, the set of entity pairs in real contact (solver impulse
//! above zero) plus the discrete state of each articulation; the events where pairs begin and
//! end; and the debounced contact-state sequence.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The contact state at one instant.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ContactState {
    /// Pairs in contact, each "a-b" with a < b, sorted.
    pub contacts: Vec<String>,
    /// Discrete state of each articulation (e.g. "door": "closed").
    #[serde(default)]
    pub articulations: BTreeMap<String, String>,
}

impl std::fmt::Display for ContactState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{{{}}}", self.contacts.join(", "))?;
        for (k, v) in &self.articulations {
            write!(f, " {k}:{v}")?;
        }
        Ok(())
    }
}

/// Whether a contact pair began or ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The pair came into contact.
    Began,
    /// The pair separated.
    Ended,
}

/// A contact pair beginning or ending (raw, not debounced).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactEvent {
    /// Simulated time (s).
    pub time: f64,
    /// Began or ended.
    pub kind: EventKind,
    /// The pair, "a-b".
    pub pair: String,
}

/// A state held over a time span.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpan {
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// The state.
    pub state: ContactState,
}

/// Pair name of two entities, sorted.
pub fn pair_name(a: &str, b: &str) -> String {
    if a <= b {
        format!("{a}-{b}")
    } else {
        format!("{b}-{a}")
    }
}

/// Records raw contact states step by step.
#[derive(Clone, Debug, Default)]
pub struct ContactRecorder {
    spans: Vec<StateSpan>,
    events: Vec<ContactEvent>,
}

impl ContactRecorder {
    /// Records at `time` (s) that the state is still the last one recorded (returns false,
    /// recording nothing, when there is none).
    pub fn extend(&mut self, time: f64) -> bool {
        match self.spans.last_mut() {
            Some(last) => {
                last.end = time;
                true
            }
            None => false,
        }
    }

    /// Records the state at `time` (s).
    pub fn record(&mut self, time: f64, state: ContactState) {
        let prev = self.spans.last().map(|s| s.state.contacts.clone());
        let prev = prev.unwrap_or_default();
        for p in &state.contacts {
            if !prev.contains(p) {
                self.events.push(ContactEvent {
                    time,
                    kind: EventKind::Began,
                    pair: p.clone(),
                });
            }
        }
        for p in &prev {
            if !state.contacts.contains(p) {
                self.events.push(ContactEvent {
                    time,
                    kind: EventKind::Ended,
                    pair: p.clone(),
                });
            }
        }
        match self.spans.last_mut() {
            Some(last) if last.state == state => last.end = time,
            _ => {
                if let Some(last) = self.spans.last_mut() {
                    last.end = time;
                }
                self.spans.push(StateSpan {
                    start: time,
                    end: time,
                    state,
                })
            }
        }
    }

    /// The raw spans.
    pub fn spans(&self) -> &[StateSpan] {
        &self.spans
    }

    /// The raw events.
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }
}

/// The contact-state sequence: spans shorter than `debounce` (s) dropped, then equal
/// neighbours merged.
pub fn debounce(spans: &[StateSpan], debounce: f64) -> Vec<StateSpan> {
    let mut out: Vec<StateSpan> = Vec::new();
    for s in spans {
        if s.end - s.start < debounce {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.state == s.state => last.end = s.end,
            _ => out.push(s.clone()),
        }
    }
    out
}

/// Discrete state of an articulation with hysteresis: "closed" at or below `closed_max`,
/// "open" at or above `open_min`, otherwise the previous state.
pub fn articulation_state(
    position: f64,
    closed_max: f64,
    open_min: f64,
    previous: Option<&str>,
) -> &'static str {
    if position <= closed_max {
        "closed"
    } else if position >= open_min {
        "open"
    } else if previous == Some("closed") {
        "closed"
    } else {
        "open"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn st(c: &[&str]) -> ContactState {
        ContactState {
            contacts: c.iter().map(|s| s.to_string()).collect(),
            articulations: BTreeMap::new(),
        }
    }

    #[test]
    fn short_states_are_dropped_and_neighbours_merged() {
        let mut r = ContactRecorder::default();
        let dt = 0.01;
        let mut t = 0.0;
        for (state, n) in [
            (st(&["a-b"]), 50),
            (st(&[]), 3),
            (st(&["a-b"]), 40),
            (st(&["a-c"]), 30),
        ] {
            for _ in 0..n {
                r.record(t, state.clone());
                t += dt;
            }
        }
        let seq = debounce(r.spans(), 0.1);
        let states: Vec<_> = seq.iter().map(|s| s.state.clone()).collect();
        assert_eq!(states, vec![st(&["a-b"]), st(&["a-c"])]);
        // The raw events still see the brief separation.
        let began = r
            .events()
            .iter()
            .filter(|e| e.kind == EventKind::Began)
            .count();
        assert_eq!(began, 3);
    }

    #[test]
    fn hysteresis_holds_between_thresholds() {
        assert_eq!(articulation_state(0.05, 0.087, 0.17, None), "closed");
        assert_eq!(
            articulation_state(0.12, 0.087, 0.17, Some("closed")),
            "closed"
        );
        assert_eq!(articulation_state(0.12, 0.087, 0.17, Some("open")), "open");
        assert_eq!(articulation_state(0.5, 0.087, 0.17, Some("closed")), "open");
    }
}
