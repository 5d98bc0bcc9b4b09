//! The one step loop of the rig. Every front end advances the plant here:
//! the node and the recorder through [`crate::RigSession`], the sweeps
//! through [`crate::sweep`], the CLI through both. Each step is, in this
//! order (as in rapier's pipeline: queued user changes apply at the top):
//!
//! 1. the commands accepted since the last step ([`StepLoop::submit`]),
//!    then the scenario's commands due at this step, each through the one
//!    validation and application path `rotor_model::command::Command::apply_to`;
//! 2. one RK4 step of the plant (`Simulation::step`);
//! 3. the observer, fed the instant at the start of that step (RK4's first
//!    stage, so measuring costs no extra evaluation).
//!
//! The loop owns the plant and the queues, nothing else: what is measured
//! is the observer's business.

use rotor_model::command::{Command, CommandError};
use rotor_model::sim::{Observation, SimError, Simulation};
use rotor_model::{PerSupport, Rig};
use rotor_scenario::{Planned, ScenarioRunner, TimedCommand};

/// A step of the loop failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LoopError<E> {
    /// The plant blew up.
    #[error(transparent)]
    Sim(SimError),
    /// The observer refused the instant (e.g. a non-finite sample).
    #[error(transparent)]
    Observer(E),
}

/// A step's error, from the plant (for [`Simulation::run_steps`]).
impl<E> From<SimError> for LoopError<E> {
    fn from(e: SimError) -> Self {
        LoopError::Sim(e)
    }
}

/// The plant with its command queue and, if one runs, its scenario.
#[derive(Debug, Clone)]
pub struct StepLoop {
    sim: Simulation,
    runner: Option<ScenarioRunner>,
    /// Accepted commands, applied at the top of the next step.
    pending: Vec<Command>,
    /// Commands the plant refused when they came due, for the caller.
    refusals: Vec<(TimedCommand, CommandError)>,
}

impl StepLoop {
    /// A loop over `sim`, running `runner`'s scenario if given.
    pub fn new(sim: Simulation, runner: Option<ScenarioRunner>) -> Self {
        Self {
            sim,
            runner,
            pending: Vec::new(),
            refusals: Vec::new(),
        }
    }

    /// The plant (read only: it changes through [`Self::submit`]).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The scenario's runner, if one runs.
    pub fn runner(&self) -> Option<&ScenarioRunner> {
        self.runner.as_ref()
    }

    /// Validate `command` against the plant as it stands and, if it is
    /// accepted, queue it for the top of the next step: an accepted command
    /// always takes effect (no step runs between the two, so the plant it
    /// was judged on is the plant it acts on), a refused one changes
    /// nothing.
    pub fn submit(&mut self, command: Command) -> Result<(), CommandError> {
        command.validate(&self.sim)?;
        self.pending.push(command);
        Ok(())
    }

    /// Start the plant's record of journal peaks again
    /// ([`Simulation::restart_journal_peaks`]).
    pub fn restart_journal_peaks(&mut self) {
        self.sim.restart_journal_peaks();
    }

    /// The plant's journal peaks since the last call
    /// ([`Simulation::take_journal_peaks`]).
    pub fn take_journal_peaks(&mut self) -> PerSupport<f64> {
        self.sim.take_journal_peaks()
    }

    /// The commands the plant refused when they came due, since the last
    /// call (scenario commands carry their line in the scenario file).
    pub fn take_refusals(&mut self) -> Vec<(TimedCommand, CommandError)> {
        std::mem::take(&mut self.refusals)
    }

    /// Replace the plant (after a blow-up); the scenario and the queued
    /// commands are dropped.
    pub fn restart(&mut self, sim: Simulation) {
        self.sim = sim;
        self.runner = None;
        self.pending.clear();
    }

    /// Take `steps` steps, calling `observe(rig, instant)` after each with
    /// the instant at its start. Stops at the first error; the steps before
    /// it have happened. The loop is the plant's [`Simulation::run_steps`],
    /// compiled for the processor's vector unit.
    #[inline]
    pub fn run<E>(
        &mut self,
        steps: u64,
        mut observe: impl FnMut(&Rig, &Observation) -> Result<(), E>,
    ) -> Result<(), LoopError<E>> {
        let Self {
            sim,
            runner,
            pending,
            refusals,
        } = self;
        // The step before which something is due: the steps before it only
        // compare their count with it.
        let next_due = |sim: &Simulation, runner: &Option<ScenarioRunner>| {
            runner.as_ref().map_or(u64::MAX, |r| r.next_due_step(sim))
        };
        let mut due = if pending.is_empty() {
            next_due(sim, runner)
        } else {
            0
        };
        sim.run_steps(
            steps,
            |sim| {
                if sim.steps() >= due {
                    apply_due(sim, runner, pending, refusals);
                    due = next_due(sim, runner);
                }
            },
            |sim| observe(sim.rig(), sim.last_step_start()).map_err(LoopError::Observer),
        )
    }

    /// Take `steps` steps with nothing observed (settling, or a caller
    /// that reads the plant itself between runs).
    pub fn advance(&mut self, steps: u64) -> Result<(), SimError> {
        self.run(steps, |_, _| Ok::<(), std::convert::Infallible>(()))
            .map_err(|e| match e {
                LoopError::Sim(e) => e,
                LoopError::Observer(never) => match never {},
            })
    }
}

/// Commands at the top of the step: the queue, then the scenario.
#[inline]
fn apply_due(
    sim: &mut Simulation,
    runner: &mut Option<ScenarioRunner>,
    pending: &mut Vec<Command>,
    refusals: &mut Vec<(TimedCommand, CommandError)>,
) {
    if !pending.is_empty() {
        apply_pending(sim, pending, refusals);
    }
    if let Some(r) = runner {
        r.apply_due(sim, &mut |c, e| refusals.push((*c, e)));
    }
}

/// The accepted commands, in order, on `sim` (out of the step's path: most
/// steps have none).
#[cold]
fn apply_pending(
    sim: &mut Simulation,
    pending: &mut Vec<Command>,
    refusals: &mut Vec<(TimedCommand, CommandError)>,
) {
    for command in pending.drain(..) {
        if let Err(e) = command.apply_to(sim) {
            // Judged on this same plant when submitted, so this cannot
            // happen; reported rather than lost if it ever does.
            let time = sim.time();
            let command = Planned::Command(command);
            refusals.push((
                TimedCommand {
                    time,
                    command,
                    line: 0,
                },
                e,
            ));
        }
    }
}
