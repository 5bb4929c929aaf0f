//! Task models: what a robot should do, as an ordered list of steps in the
//! learning-from-observation action vocabulary, and the articulation models (hinges and
//! slides) fitted to a demonstrator's hand path.

pub mod articulation;
pub mod extract;
pub mod model;
pub mod part_track;

pub use model::{Action, Joint, Origin, Step, TaskError, TaskModel};
