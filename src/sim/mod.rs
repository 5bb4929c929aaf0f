//! Simulation: a task model executed on the scene's robot in rapier, with the contact-state
//! timeline recorded.
//!
//! [`world`] builds and steps the physics of one run, [`execute`] is the runner that steps it
//! under control, [`skills`] the action vocabulary, [`simulate`](mod@simulate) runs a task into
//! a [`SimRun`] (its types in [`run`]), [`contacts`] debounces contact states and [`record`]
//! writes a run as MCAP for Foxglove. The robot's model is [`crate::robot`]'s, and
//! the motions are planned with [`crate::plan`].

pub mod contacts;
pub mod execute;
pub mod record;
pub mod run;
pub mod simulate;
pub mod skills;
pub mod world;

pub use run::{SimOptions, SimRun, StepOutcome};
pub use simulate::simulate;

/// An error that stops a simulation: bad setup, a task that does not fit the scene, or a
/// diverged simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scene cannot be turned into a physics world.
    #[error("scene setup: {0}")]
    Setup(String),
    /// The task names something the scene does not have, or is otherwise unusable here.
    #[error("{0}")]
    Task(String),
    /// The simulation produced a non-finite state.
    #[error("simulation diverged at t = {time:.3} s: {body} has a non-finite pose or velocity")]
    Diverged {
        /// Simulated time (s).
        time: f64,
        /// The body's entity name.
        body: String,
    },
}
