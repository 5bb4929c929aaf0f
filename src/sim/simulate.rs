//! Simulating a task: each step done by its skill on the runner, in order, until one fails;
//! where none does, the world then comes to rest. The run is what the runner recorded, and on
//! request what the motors were told in each physics step.

use super::execute::{Runner, StepError};
use super::run::{SimOptions, SimRun, StepOutcome};
use super::skills::{check_task, run_step};
use super::world::MotorCommand;
use super::SimError;
use crate::scene::Scene;
use crate::task::TaskModel;

/// Runs `task` in `scene` and returns what happened.
pub fn simulate(scene: &Scene, task: &TaskModel, options: SimOptions) -> Result<SimRun, SimError> {
    run(scene, task, options, false).map(|(run, _)| run)
}

/// Runs `task` in `scene` as [`simulate`] does, and also returns what the motors were told in
/// every physics step, from the start.
pub fn simulate_commanded(
    scene: &Scene,
    task: &TaskModel,
    options: SimOptions,
) -> Result<(SimRun, Vec<MotorCommand>), SimError> {
    run(scene, task, options, true).map(|(run, commands)| (run, commands.unwrap_or_default()))
}

fn run(
    scene: &Scene,
    task: &TaskModel,
    options: SimOptions,
    record: bool,
) -> Result<(SimRun, Option<Vec<MotorCommand>>), SimError> {
    let mut runner = Runner::new(scene, options)?;
    if record {
        runner.world.commands = Some(Vec::new());
    }
    check_task(scene, task)?;
    runner.settle()?;
    let mut outcomes = Vec::new();
    let mut failure = None;
    for (i, step) in task.steps.iter().enumerate() {
        let start = runner.world.time();
        runner.begin_step(i, step);
        let res = run_step(&mut runner, step, &task.steps[i + 1..]);
        let end = runner.world.time();
        let (ok, message) = match res {
            Ok(m) => (true, m),
            Err(StepError::Failed(f)) => (false, f.0),
            Err(StepError::Error(e)) => return Err(e),
        };
        outcomes.push(StepOutcome {
            index: i,
            action: step.action,
            object: step.object.clone(),
            ok,
            message: message.clone(),
            start,
            end,
            max_slip_mm: runner.step_slip * 1000.0,
        });
        if !ok {
            // The target asked for, where the step has one: what the user would change.
            let asked = step
                .target
                .as_ref()
                .map(|t| format!(" (the step's target: {t})"))
                .unwrap_or_default();
            failure = Some(format!("{}: {message}{asked}", runner.step_label));
            break;
        }
    }
    if failure.is_none() {
        // Let things come to rest so the final state is a state.
        if let Err(e) = runner.wait(0.3) {
            match e {
                StepError::Error(e) => return Err(e),
                StepError::Failed(f) => failure = Some(f.0),
            }
        }
    }
    let commands = runner.world.commands.take();
    Ok((runner.into_run(task, outcomes, failure), commands))
}
