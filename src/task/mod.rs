//! Task models: what a robot should do, as an ordered list of steps in the
//! learning-from-observation action vocabulary.

pub mod model;

pub use model::{Action, Joint, Origin, Step, TaskError, TaskModel};
