//! Scripts of actions for the synthetic demonstrator.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// One action of a script.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(tag = "action", rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// Open an articulation (e.g. the microwave door) by its handle grasp.
    Open {
        /// Articulation name in the scene (e.g. "door").
        articulation: String,
        /// Opening angle in degrees (default: drawn between 75 and 100).
        #[serde(default)]
        angle_deg: Option<f64>,
    },
    /// Close an articulation.
    Close {
        /// Articulation name.
        articulation: String,
    },
    /// Take an object from where it stands.
    Pick {
        /// Object name (a free object of the scene, e.g. "cup").
        object: String,
    },
    /// Put the held object on a surface.
    Place {
        /// Object name (must be held).
        object: String,
        /// Named surface of the scene (e.g. "microwave_floor", "table_top").
        surface: String,
        /// Where on the surface, in the surface's frame (m); default its centre (table top:
        /// a free spot drawn near the object's start).
        #[serde(default)]
        at: Option<[f64; 2]>,
    },
    /// Unintended: stop to think, the hand nearly still.
    Pause {
        /// Duration in seconds (default: drawn between 0.8 and 2.0).
        #[serde(default)]
        seconds: Option<f64>,
    },
    /// Unintended: the hand drifts a little and comes back.
    Drift,
    /// Unintended: touch a surface that is not part of the task, then come back.
    Touch {
        /// Named surface.
        surface: String,
    },
}

impl Action {
    /// Whether the action is unintended (a ground-truth "nothing" section).
    pub fn is_unintended(&self) -> bool {
        matches!(
            self,
            Action::Pause { .. } | Action::Drift | Action::Touch { .. }
        )
    }

    /// A short label for error messages ("open door", "pick cup", ...).
    pub fn label(&self) -> String {
        match self {
            Action::Open { articulation, .. } => format!("open {articulation}"),
            Action::Close { articulation } => format!("close {articulation}"),
            Action::Pick { object } => format!("pick {object}"),
            Action::Place {
                object, surface, ..
            } => format!("place {object} on {surface}"),
            Action::Pause { .. } => "pause".into(),
            Action::Drift => "drift".into(),
            Action::Touch { surface } => format!("touch {surface}"),
        }
    }
}

/// A script: actions in order, done by the right hand.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Script {
    /// Name, for metadata.
    #[serde(default)]
    pub name: String,
    /// The actions.
    pub actions: Vec<Action>,
}

/// Errors reading a script.
#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a valid script.
    #[error("{path}: not a valid script: {message}")]
    Invalid {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn open(a: &str) -> Action {
    Action::Open {
        articulation: a.into(),
        angle_deg: None,
    }
}
fn close(a: &str) -> Action {
    Action::Close {
        articulation: a.into(),
    }
}
fn pick(o: &str) -> Action {
    Action::Pick { object: o.into() }
}
fn place(o: &str, s: &str) -> Action {
    Action::Place {
        object: o.into(),
        surface: s.into(),
        at: None,
    }
}

/// Names of the built-in scripts of the microwave scene.
pub const BUILTIN: [&str; 4] = ["heat-cup", "take-out", "open-close", "move-cup"];

impl Script {
    /// Heating the cup in the microwave and bringing it back to the table, `rounds` times
    /// (about 20 s of demonstration a round): a long demonstration for benchmarks and tests.
    pub fn heat_and_return(rounds: usize) -> Script {
        let mut actions = Vec::new();
        for _ in 0..rounds {
            for surface in ["microwave_floor", "table_top"] {
                actions.extend([
                    open("door"),
                    pick("cup"),
                    place("cup", surface),
                    close("door"),
                ]);
            }
        }
        Script {
            name: format!("heat-and-return-{rounds}"),
            actions,
        }
    }

    /// A built-in script of the microwave scene by name.
    pub fn builtin(name: &str) -> Option<Script> {
        let actions = match name {
            // Open the door, take the cup from the table, put it in, close the door.
            "heat-cup" => vec![
                open("door"),
                pick("cup"),
                place("cup", "microwave_floor"),
                close("door"),
            ],
            // The cup starts in the microwave (see `Layout::cup_in_microwave`).
            "take-out" => vec![
                open("door"),
                pick("cup"),
                place("cup", "table_top"),
                close("door"),
            ],
            "open-close" => vec![open("door"), close("door")],
            "move-cup" => vec![pick("cup"), place("cup", "table_top")],
            _ => return None,
        };
        Some(Script {
            name: name.into(),
            actions,
        })
    }

    /// Reads a script from a TOML or JSON file (`actions = [{ action = "open", ... }]`), or
    /// takes a built-in name.
    pub fn load(path_or_name: &str) -> Result<Script, ScriptError> {
        if let Some(s) = Script::builtin(path_or_name) {
            if !Path::new(path_or_name).exists() {
                return Ok(s);
            }
        }
        let path = Path::new(path_or_name);
        let text = std::fs::read_to_string(path).map_err(|source| ScriptError::Io {
            path: path.to_owned(),
            source,
        })?;
        let invalid = |message: String| ScriptError::Invalid {
            path: path.to_owned(),
            message,
        };
        let mut script: Script = if text.trim_start().starts_with('{') {
            serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?
        } else {
            toml::from_str(&text).map_err(|e| invalid(e.to_string().replace('\n', " ")))?
        };
        if script.actions.is_empty() {
            return Err(invalid("it has no actions".into()));
        }
        if script.name.is_empty() {
            script.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        Ok(script)
    }
}
