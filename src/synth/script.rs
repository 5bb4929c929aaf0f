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
        /// Opening angle in degrees of a hinged part (default: drawn between 75 and 100).
        #[serde(default)]
        angle_deg: Option<f64>,
        /// How far (m) to pull a sliding part (default: drawn between 80 and 95 % of its
        /// travel).
        #[serde(default)]
        travel_m: Option<f64>,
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
        travel_m: None,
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

/// Names of the built-in scripts ("put-in" is another name for "heat-cup").
pub const BUILTIN: [&str; 4] = ["heat-cup", "take-out", "open-close", "move-cup"];

/// What the built-in scripts act on in a scene: the articulation opened and closed, the
/// surface inside its object, the free object moved, and the open surface it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Roles {
    /// The articulation (e.g. "door", "drawer").
    pub articulation: String,
    /// The surface inside the articulated object (e.g. "microwave_floor", "drawer_floor").
    pub inside: String,
    /// The free object (e.g. "cup").
    pub object: String,
    /// The open surface (e.g. "table_top").
    pub table: String,
}

impl Default for Roles {
    /// The microwave scene's.
    fn default() -> Self {
        Roles {
            articulation: "door".into(),
            inside: "microwave_floor".into(),
            object: "cup".into(),
            table: "table_top".into(),
        }
    }
}

impl Roles {
    /// The roles in a scene: its first articulation with a handle, the first surface on that
    /// articulation's object, its first free object with a grasp, and the first open surface.
    pub fn of(scene: &crate::scene::Scene) -> Result<Roles, String> {
        let cfg = &scene.config;
        let articulation = cfg
            .articulations
            .iter()
            .find(|a| scene.articulation_grasp(&a.name).is_some())
            .ok_or("has no articulation with a grasp on its moving part (a handle)")?;
        let inside = cfg
            .surfaces
            .iter()
            .find(|s| s.object == articulation.object && s.collision.is_some())
            .ok_or_else(|| {
                format!(
                    "has no surface on a collision element of '{}' to put things in",
                    articulation.object
                )
            })?;
        let object = scene
            .objects
            .iter()
            .filter(|o| !o.config.fixed && o.model.is_none())
            .find(|o| cfg.grasps.iter().any(|g| g.object == o.config.name))
            .ok_or("has no free object with a grasp")?;
        let table = cfg
            .surfaces
            .iter()
            .find(|s| s.collision.is_none())
            .ok_or("has no open surface (a surface on a whole object, such as a table)")?;
        Ok(Roles {
            articulation: articulation.name.clone(),
            inside: inside.name.clone(),
            object: object.config.name.clone(),
            table: table.name.clone(),
        })
    }
}

impl Script {
    /// Heating the cup in the microwave and bringing it back to the table, `rounds` times
    /// (about 20 s of demonstration a round): a long demonstration for benchmarks and tests.
    pub fn heat_and_return(rounds: usize) -> Script {
        Script::put_in_and_return(rounds, &Roles::default())
    }

    /// Putting the object in and bringing it back, `rounds` times, with the given roles.
    pub fn put_in_and_return(rounds: usize, roles: &Roles) -> Script {
        let mut actions = Vec::new();
        for _ in 0..rounds {
            for surface in [&roles.inside, &roles.table] {
                actions.extend([
                    open(&roles.articulation),
                    pick(&roles.object),
                    place(&roles.object, surface),
                    close(&roles.articulation),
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
        Script::builtin_with(name, &Roles::default())
    }

    /// A built-in script by name, acting on the given roles.
    pub fn builtin_with(name: &str, roles: &Roles) -> Option<Script> {
        let (a, o) = (roles.articulation.as_str(), roles.object.as_str());
        let (name, actions) = match name {
            // Open the door, take the cup from the table, put it in, close the door.
            "heat-cup" | "put-in" => (
                name,
                vec![open(a), pick(o), place(o, &roles.inside), close(a)],
            ),
            // The cup starts inside (see `dataset::draw`).
            "take-out" => (
                "take-out",
                vec![open(a), pick(o), place(o, &roles.table), close(a)],
            ),
            "open-close" => ("open-close", vec![open(a), close(a)]),
            "move-cup" => ("move-cup", vec![pick(o), place(o, &roles.table)]),
            _ => return None,
        };
        Some(Script {
            name: name.into(),
            actions,
        })
    }

    /// Reads a script from a file, or takes a built-in name for the microwave scene.
    pub fn load(path_or_name: &str) -> Result<Script, ScriptError> {
        Script::load_with(path_or_name, &Roles::default())
    }

    /// Reads a script from a TOML or JSON file (`actions = [{ action = "open", ... }]`), or
    /// takes a built-in name, acting on the given roles.
    pub fn load_with(path_or_name: &str, roles: &Roles) -> Result<Script, ScriptError> {
        if let Some(s) = Script::builtin_with(path_or_name, roles) {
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
