//! Executes a checked scenario on a simulation, step by step.

use super::{grown, DefectGrowth, Scenario, ScenarioError};
use crate::model::bearing::DefectProfile;
use crate::sim::{SimError, Simulation};

/// What the runner does to the simulation at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// `Drive::command` toward LP `target` (rad/s) at `rate` (rad/s²; 0 is
    /// at once, angles continuous), with a new speed ratio if given.
    Speed {
        /// LP target, rad/s.
        target: f64,
        /// LP rate, rad/s² (0: a step).
        rate: f64,
        /// New HP/LP speed ratio.
        ratio: Option<f64>,
    },
    /// Switch dampers, in support order (`None`: leave as is).
    Sfd([Option<bool>; 3]),
    /// Set (or, `None`, remove) the defect; ends any growth.
    Defect(Option<DefectProfile>),
    /// Start growing the defect that is there.
    DefectGrowth(DefectGrowth),
}

/// A command at a scenario time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedCommand {
    /// Scenario time, s.
    pub time: f64,
    /// What to do.
    pub command: Command,
    /// Line of the scenario file it comes from.
    pub line: usize,
}

/// A growth in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ActiveGrowth {
    start_step: u64,
    law: DefectGrowth,
    base: DefectProfile,
}

/// Runs a scenario: before each step it applies the commands that are due,
/// so a command at scenario time t acts from the step that starts at t
/// (times are rounded to the nearest step).
///
/// ```
/// use rotor_rig::config::RigConfig;
/// use rotor_rig::scenario::{GroundTruth, Scenario, ScenarioRunner};
/// use rotor_rig::sim::Simulation;
///
/// let scenario = Scenario::from_yaml_str(
///     "duration: 0.01\nspeed: [{ hold: 600.0, for: 0.01 }]\n\
///      events: [{ at: 0.005, defect: { present: false } }]\n",
///     "inline",
/// ).unwrap();
/// let config = RigConfig::preset("defect", &[]).unwrap();
/// let mut sim = Simulation::new(&config);
/// let mut runner = ScenarioRunner::new(&scenario, &sim).unwrap();
/// while !runner.finished(&sim) {
///     runner.step(&mut sim).unwrap();
///     let _truth = GroundTruth::of(&sim); // labels the step's observation
/// }
/// assert!(!GroundTruth::of(&sim).defect_present);
/// ```
#[derive(Debug, Clone)]
pub struct ScenarioRunner {
    commands: Vec<(u64, TimedCommand)>,
    next: usize,
    start_step: u64,
    end_step: u64,
    growth: Option<ActiveGrowth>,
}

impl ScenarioRunner {
    /// Check `scenario` against the simulation's rig and present LP speed;
    /// the scenario starts at the simulation's present time.
    ///
    /// # Errors
    ///
    /// Whatever [`Scenario::plan`] refuses, naming the line.
    pub fn new(scenario: &Scenario, sim: &Simulation) -> Result<Self, ScenarioError> {
        let speed = sim.drive.at(sim.time()).lp.speed;
        let plan = scenario.plan(&sim.rig.config, speed)?;
        let start_step = sim.steps();
        let commands = plan
            .into_iter()
            .map(|c| (start_step + sim.steps_for(c.time), c))
            .collect();
        Ok(Self {
            commands,
            next: 0,
            start_step,
            end_step: start_step + sim.steps_for(scenario.duration).max(1),
            growth: None,
        })
    }

    /// The step count at which the scenario started.
    pub fn start_step(&self) -> u64 {
        self.start_step
    }

    /// The step count at which it ends.
    pub fn end_step(&self) -> u64 {
        self.end_step
    }

    /// Whether every step of the scenario has been taken.
    pub fn finished(&self, sim: &Simulation) -> bool {
        sim.steps() >= self.end_step
    }

    /// Steps still to take.
    pub fn remaining_steps(&self, sim: &Simulation) -> u64 {
        self.end_step.saturating_sub(sim.steps())
    }

    /// The commands, each with the step count before which it applies.
    pub fn commands(&self) -> impl Iterator<Item = (u64, &TimedCommand)> {
        self.commands.iter().map(|(s, c)| (*s, c))
    }

    /// Apply everything due at the simulation's present step: the commands
    /// whose step has come, then the defect growth. Returns the commands
    /// applied.
    pub fn apply_due(&mut self, sim: &mut Simulation) -> Vec<TimedCommand> {
        let now = sim.steps();
        let mut applied = Vec::new();
        while let Some(&(step, cmd)) = self.commands.get(self.next) {
            if step > now {
                break;
            }
            self.next += 1;
            self.apply(sim, &cmd.command, now);
            applied.push(cmd);
        }
        if self.growth.is_some() && sim.rig.bearing.defect.is_none() {
            // Removed from outside (a command of the node): nothing to grow.
            self.growth = None;
        }
        if let Some(g) = self.growth {
            let elapsed = (now - g.start_step) as f64 * sim.dt();
            let ri = sim.rig.bearing.inner_radius;
            let (depth, length) = grown(&g.law, g.base.depth, g.base.span * ri, elapsed);
            let profile = DefectProfile {
                depth,
                span: length / ri,
                initial_angle: g.base.initial_angle,
            };
            if sim.rig.bearing.defect != Some(profile) {
                sim.rig.set_defect(Some(profile));
            }
            let done =
                |rate: f64, v: f64, until: Option<f64>| rate <= 0.0 || until.is_none_or(|u| v >= u);
            if done(g.law.depth_rate, depth, g.law.until_depth)
                && done(g.law.length_rate, length, g.law.until_length)
            {
                self.growth = None;
            }
        }
        applied
    }

    fn apply(&mut self, sim: &mut Simulation, command: &Command, now: u64) {
        let t = sim.time();
        match *command {
            Command::Speed {
                target,
                rate,
                ratio,
            } => sim.drive.command(t, target, rate, ratio),
            Command::Sfd(on) => {
                for (i, on) in on.iter().enumerate() {
                    if let Some(on) = on {
                        sim.rig.set_damper(i, *on);
                    }
                }
            }
            Command::Defect(profile) => {
                self.growth = None;
                sim.rig.set_defect(profile);
            }
            Command::DefectGrowth(law) => {
                // A defect removed from outside in the meantime has nothing
                // to grow.
                self.growth = sim.rig.bearing.defect.map(|base| ActiveGrowth {
                    start_step: now,
                    law,
                    base,
                });
            }
        }
    }

    /// Apply what is due, then take one step.
    pub fn step(&mut self, sim: &mut Simulation) -> Result<(), SimError> {
        self.apply_due(sim);
        sim.step()
    }
}
