//! Turns a checked scenario into the commands due at each step.

use super::{grown, Action, DefectGrowth, LifeTruth, Scenario, ScenarioError};
use rotor_model::bearing::DefectProfile;
use rotor_model::command::{Command, CommandError};
use rotor_model::config::DefectParams;
use rotor_model::sim::{SimError, Simulation};

/// What a scenario plans at one instant: a command of the rig (applied
/// by the one validation and application path of
/// `rotor_model::command::Command`), or the start of a defect growth,
/// which the runner checks whole (its start and end sizes) when it starts,
/// then turns into the defect's size at each step while it lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Planned {
    /// A command, as a peer would send it.
    Command(Command),
    /// Start growing the defect that is there.
    DefectGrowth(DefectGrowth),
}

/// A command at a scenario time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedCommand {
    /// Scenario time, s.
    pub time: f64,
    /// What to do.
    pub command: Planned,
    /// Line of the scenario file it comes from.
    pub line: usize,
}

/// A growth in progress, checked as a whole when it started: the defect
/// it starts from and the one it ends at both pass
/// `Command::check`, whose rules bound the depth and the length each to
/// an interval, so every size between them (the growth is monotonic)
/// passes too and a step's size is applied without a check of its own.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ActiveGrowth {
    start_step: u64,
    law: DefectGrowth,
    base: DefectParams,
    line: usize,
}

/// Runs a scenario: before each step it applies the commands that are due,
/// so a command at scenario time t acts from the step that starts at t
/// (times are rounded to the nearest step).
///
/// ```
/// use rotor_model::config::RigConfig;
/// use rotor_scenario::{GroundTruth, Scenario, ScenarioRunner};
/// use rotor_model::sim::Simulation;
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
    life: Option<PlayedLife>,
}

/// A degradation being played: its model and the step at which each
/// snapshot starts.
#[derive(Debug, Clone)]
struct PlayedLife {
    starts: Vec<u64>,
    /// The truth of each snapshot.
    truths: Vec<LifeTruth>,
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
        let plan = scenario.plan(&sim.config_now(), speed)?;
        let start_step = sim.steps();
        let commands = plan
            .into_iter()
            .map(|c| (start_step + sim.steps_for(c.time), c))
            .collect();
        // The plan refuses more than one degradation.
        let lives: Vec<PlayedLife> = scenario
            .events
            .iter()
            .filter_map(|e| match e.action {
                Action::Degradation(model) => Some(PlayedLife {
                    starts: (0..model.snapshots)
                        .map(|i| start_step + sim.steps_for(e.at + f64::from(i) * model.snapshot_s))
                        .collect(),
                    truths: (0..)
                        .zip(model.snapshots())
                        .map(|(i, s)| model.truth_of(i, &s))
                        .collect(),
                }),
                _ => None,
            })
            .collect();
        Ok(Self {
            commands,
            next: 0,
            start_step,
            end_step: start_step + sim.steps_for(scenario.duration).max(1),
            growth: None,
            life: lives.into_iter().last(),
        })
    }

    /// Where the snapshot that the last step played stands in the life
    /// of the scenario's degradation (`None` without one, or before it).
    pub fn life(&self, sim: &Simulation) -> Option<LifeTruth> {
        let life = self.life.as_ref()?;
        let last_step = sim.steps().checked_sub(1)?;
        let played = life.starts.partition_point(|&s| s <= last_step);
        let index = played.checked_sub(1)?;
        life.truths.get(index).copied()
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

    /// The first step count at which [`Self::apply_due`] has anything to
    /// do: the present one while a defect grows (it grows every step),
    /// else the next command's (`u64::MAX` after the last). Until then a
    /// loop may skip the call.
    #[inline]
    pub fn next_due_step(&self, sim: &Simulation) -> u64 {
        if self.growth.is_some() {
            return sim.steps();
        }
        self.commands
            .get(self.next)
            .map_or(u64::MAX, |&(step, _)| step)
    }

    /// Apply everything due at the simulation's present step (the top of
    /// the step): the commands whose step has come, each through
    /// `Command::apply_to`, then the growing defect's present size (checked
    /// with the whole growth when it started). A command
    /// the plant refuses now (say a damper whose journal is beyond its
    /// wall) leaves the plant unchanged and goes to `refused`. Returns how
    /// many timed commands came due (accepted or not).
    pub fn apply_due(
        &mut self,
        sim: &mut Simulation,
        refused: &mut impl FnMut(&TimedCommand, CommandError),
    ) -> usize {
        let now = sim.steps();
        let first = self.next;
        while let Some(&(step, timed)) = self.commands.get(self.next) {
            if step > now {
                break;
            }
            self.next += 1;
            let result = match timed.command {
                Planned::Command(command) => {
                    if matches!(command, Command::Defect(_)) {
                        self.growth = None;
                    }
                    command.apply_to(sim)
                }
                Planned::DefectGrowth(law) => {
                    // A defect removed from outside in the meantime has
                    // nothing to grow; one changed from outside is checked
                    // with the size it would grow to.
                    let base = sim.rig().defect();
                    self.growth = None;
                    if base.present {
                        let (depth, length) = grown(&law, base.depth, base.length, f64::INFINITY);
                        let end = DefectParams {
                            depth,
                            length,
                            ..base
                        };
                        Command::Defect(base)
                            .validate(sim)
                            .and_then(|()| Command::Defect(end).validate(sim))
                            .map(|()| {
                                self.growth = Some(ActiveGrowth {
                                    start_step: now,
                                    law,
                                    base,
                                    line: timed.line,
                                });
                            })
                    } else {
                        Ok(())
                    }
                }
            };
            if let Err(e) = result {
                refused(&timed, e);
            }
        }
        if let Some(g) = self.growth {
            // Read once: a growing defect's every step needs it.
            let now_defect = sim.rig().defect();
            if !now_defect.present {
                // Removed from outside (a command of the node): nothing to grow.
                self.growth = None;
                return self.next - first;
            }
            let elapsed = (now - g.start_step) as f64 * sim.dt();
            let (depth, length) = grown(&g.law, g.base.depth, g.base.length, elapsed);
            let size = DefectParams {
                depth,
                length,
                ..g.base
            };
            if size != now_defect {
                // Between the checked ends (ActiveGrowth): what
                // `Command::Defect(size).apply_to` does once checked.
                let profile = DefectProfile::from_params(&size, &sim.rig().config.bearing);
                sim.set_defect(profile);
            }
            let done =
                |rate: f64, v: f64, until: Option<f64>| rate <= 0.0 || until.is_none_or(|u| v >= u);
            if done(g.law.depth_rate, depth, g.law.until_depth)
                && done(g.law.length_rate, length, g.law.until_length)
            {
                self.growth = None;
            }
        }
        self.next - first
    }

    /// Apply what is due, then take one step; refusals are ignored (a
    /// test's or an example's loop: the session's loop reports them).
    pub fn step(&mut self, sim: &mut Simulation) -> Result<(), SimError> {
        self.apply_due(sim, &mut |_, _| {});
        sim.step()
    }
}
