//! The simulated rig as the node drives it: one `RigSession` (the same
//! step loop, acquisition and message schedule as the recorder), the node's
//! own settings, its counters, and what a blow-up does.
//!
//! The node's settings (pace, status period, reaction to a blow-up) are the
//! node's, kept here: the plant (`Simulation::rig()`) is read only and
//! changes through commands alone (`RigSession::submit`).

use std::time::Instant;

use ros2_client::builtin_interfaces::Time;
use ros2_glue::pacing::TimeBase;
use rotor_measurement::SensorSet;
use rotor_model::command::{Command, CommandError};
use rotor_model::config::DefectParams;
use rotor_model::sim::Simulation;
use rotor_model::PerSupport;
use rotor_scenario::Scenario;
use rotor_session::interface::{self, Topic, TopicQos};
use rotor_session::session::{Outputs, RigSession, SessionError, StateExtras, StepError};
use rotor_session::{AmplitudeMeter, Amplitudes};
use rotor_session::{BlowUpAction, NodeConfig, RigSetup};

use crate::diagnostics::{self, Counters, DamperSnapshot, Marks, Snapshot};
use crate::msgs::{self, Ros};
use crate::scoring::NodeScore;
use crate::topics::Publishers;

/// Resets that blow up again before a single block is complete; after this
/// many in a row the node holds instead of resetting for ever.
const MAX_FUTILE_RESETS: u32 = 10;
/// Least wall time between two blow-up log lines.
const BLOW_UP_LOG_PERIOD: std::time::Duration = std::time::Duration::from_secs(1);

/// What changed in the plant during an advance, for the parameters that
/// show it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlantChanges {
    /// The dampers now, if they switched.
    pub dampers: Option<PerSupport<bool>>,
    /// The defect now, if it changed.
    pub defect: Option<DefectParams>,
}

/// What a blow-up left to report.
#[derive(Debug, Clone, PartialEq)]
pub struct BlowUpReport {
    /// ERROR log line, unless held back by the log period.
    pub line: Option<String>,
    /// A warning besides (the scenario was dropped).
    pub warning: Option<String>,
}

/// The simulated rig with its acquisition and bookkeeping.
pub struct RigLoop {
    session: RigSession,
    live: NodeConfig,
    amp_status: AmplitudeMeter,
    amp_diag: AmplitudeMeter,
    /// Counters for diagnostics and status.
    pub counters: Counters,
    marks: Marks,
    time_base: TimeBase,
    node_name: String,
    scenario_reported: bool,
    /// Measured factor for the state topic (updated by diagnostics).
    pub rtf_measured: f64,
    futile_resets: u32,
    blocks_at_reset: u64,
    unlogged_blow_ups: u64,
    last_blow_up_log: Option<Instant>,
    sample_rate_hz: f64,
    block_size: u32,
    /// The fault reports scored against the truth.
    pub score: NodeScore,
}

impl RigLoop {
    /// A rig at the set-up's start, stamping with `time_base`, running
    /// `scenario` from the start if given.
    pub fn new(
        setup: &RigSetup,
        scenario: Option<&Scenario>,
        time_base: TimeBase,
        node_name: &str,
    ) -> Result<Self, SessionError> {
        let session = RigSession::new(setup, scenario, time_base.offset_ns())?;
        Ok(Self {
            session,
            live: setup.node,
            amp_status: AmplitudeMeter::default(),
            amp_diag: AmplitudeMeter::default(),
            counters: Counters::default(),
            marks: Marks::default(),
            time_base,
            node_name: node_name.to_string(),
            scenario_reported: false,
            rtf_measured: 0.0,
            futile_resets: 0,
            blocks_at_reset: 0,
            unlogged_blow_ups: 0,
            last_blow_up_log: None,
            sample_rate_hz: setup.acquisition.sample_rate_hz,
            block_size: setup.acquisition.block_size,
            score: NodeScore::default(),
        })
    }

    /// The node's own settings now.
    pub fn live(&self) -> &NodeConfig {
        &self.live
    }

    /// Change the node's own settings (live parameter sets, validated).
    pub fn live_mut(&mut self) -> &mut NodeConfig {
        &mut self.live
    }

    /// The plant, read only.
    pub fn sim(&self) -> &Simulation {
        self.session.sim()
    }

    /// Validate `command` against the plant now and queue it for the top
    /// of the next step.
    pub fn submit(&mut self, command: Command) -> Result<(), CommandError> {
        self.session.submit(command)
    }

    /// Asked real-time factor.
    pub fn rtf(&self) -> f64 {
        self.live.real_time_factor
    }

    /// Integration steps in `seconds` of simulated time (at least 1).
    pub fn steps_in(&self, seconds: f64) -> u64 {
        self.session.sim().steps_for(seconds).max(1)
    }

    /// Simulated time since the start of the run, ns.
    pub fn sim_nanos(&self) -> u128 {
        self.session.acquisition().time_nanos()
    }

    /// Simulated time since the start of the run, s.
    pub fn sim_time_s(&self) -> f64 {
        self.session.acquisition().time_s()
    }

    /// The time base.
    pub fn time_base(&self) -> TimeBase {
        self.time_base
    }

    /// Holding after a blow-up.
    pub fn holding(&self) -> bool {
        self.counters.holding
    }

    /// LP and HP speeds now, rad/s.
    pub fn speeds(&self) -> (f64, f64) {
        let sim = self.session.sim();
        let d = sim.drive.at(sim.time());
        (d.lp.speed, d.hp.speed)
    }

    /// Dampers on now.
    pub fn dampers_on(&self) -> PerSupport<bool> {
        self.session.sim().dampers_on()
    }

    /// The defect now.
    pub fn defect(&self) -> DefectParams {
        self.session.sim().rig().defect()
    }

    /// Amplitudes since the last status line.
    pub fn take_status_amplitudes(&mut self) -> Option<Amplitudes> {
        self.amp_status.take()
    }

    /// Steps for one tick of `seconds` simulated time (the fraction of a
    /// step is carried to the next tick, so no time is lost).
    pub fn steps_for(&mut self, seconds: f64) -> u64 {
        self.session.steps_for(seconds)
    }

    /// Count a refusal and remember its reason (the caller logs it).
    pub fn count_refusal(&mut self, reason: &str) {
        self.counters.refused += 1;
        self.counters.last_refusal = Some(reason.to_string());
    }

    /// Scenario commands the plant refused when they came due, since the
    /// last call, as log lines (counted as refusals).
    pub fn scenario_refusals(&mut self) -> Vec<String> {
        let lines: Vec<String> = self
            .session
            .take_refusals()
            .into_iter()
            .map(|(c, e)| {
                if c.line > 0 {
                    format!(
                        "refused: scenario line {} at t = {:.6} s: {e}",
                        c.line, c.time
                    )
                } else {
                    format!("refused: {e}")
                }
            })
            .collect();
        for l in &lines {
            self.count_refusal(l);
        }
        lines
    }

    /// Advance by `steps` integration steps, publishing blocks and states
    /// (through `RigSession::tick`, as the recorder does); `clock`: also
    /// publish /clock at the end (sim time base only). A blow-up is
    /// returned for [`Self::blow_up`].
    pub fn advance(
        &mut self,
        steps: u64,
        clock: bool,
        pubs: &Publishers,
    ) -> (PlantChanges, Result<(), StepError>) {
        if self.counters.holding {
            return (PlantChanges::default(), Ok(()));
        }
        self.session.extras = StateExtras {
            real_time_factor: self.rtf_measured,
            overruns: self.counters.overruns,
            refused_commands: self.counters.refused,
        };
        let (dampers, defect) = (self.dampers_on(), self.defect());
        let mut sink = Sink {
            pubs,
            counters: &mut self.counters,
            amp_status: &mut self.amp_status,
            amp_diag: &mut self.amp_diag,
            clock: clock && self.time_base == TimeBase::Sim,
            score: &mut self.score,
        };
        let result = self.session.tick(steps, &mut sink);
        // Commands and the scenario's events act on the plant: the
        // parameters follow.
        let changes = PlantChanges {
            dampers: Some(self.dampers_on()).filter(|d| *d != dampers),
            defect: Some(self.defect()).filter(|d| *d != defect),
        };
        (changes, result)
    }

    /// The log line when a running scenario has just finished.
    pub fn scenario_just_finished(&mut self) -> Option<String> {
        if self.scenario_reported || !self.session.scenario_finished() {
            return None;
        }
        self.scenario_reported = true;
        Some(format!(
            "scenario finished at run time {:.6} s; the rig holds as it is",
            self.sim_time_s()
        ))
    }

    /// After a blow-up: count it, then reset or hold (`node.on_blow_up`);
    /// one ERROR line per [`BLOW_UP_LOG_PERIOD`] at most, the rest counted.
    pub fn blow_up(&mut self, e: StepError) -> BlowUpReport {
        self.counters.blow_ups += 1;
        let what = format!(
            "{e} (last good state at run time {:.6} s)",
            self.sim_time_s()
        );
        self.counters.last_error = Some(what.clone());
        let published: u64 = self.counters.blocks.iter().sum();
        self.futile_resets = if published == self.blocks_at_reset {
            self.futile_resets + 1
        } else {
            0
        };
        self.blocks_at_reset = published;
        self.unlogged_blow_ups += 1;
        let log_now = self
            .last_blow_up_log
            .is_none_or(|t| t.elapsed() >= BLOW_UP_LOG_PERIOD);
        let more = if self.unlogged_blow_ups > 1 {
            format!(
                " ({} blow-ups since the last report)",
                self.unlogged_blow_ups
            )
        } else {
            String::new()
        };
        let give_up = self.futile_resets >= MAX_FUTILE_RESETS;
        let mut report = BlowUpReport {
            line: None,
            warning: None,
        };
        let line = match self.live.on_blow_up {
            BlowUpAction::Hold => {
                self.counters.holding = true;
                format!(
                    "{what}; holding (node.on_blow_up = hold): no more data until restarted{more}"
                )
            }
            BlowUpAction::Reset if give_up => {
                self.counters.holding = true;
                format!(
                    "{what}; {MAX_FUTILE_RESETS} resets in a row blew up before a single block \
                     was complete: holding, no more data until restarted{more}"
                )
            }
            BlowUpAction::Reset => {
                let (speed, had_scenario) = self.reset();
                if had_scenario {
                    report.warning = Some(
                        "the simulation was reset: the rest of the scenario is dropped".into(),
                    );
                }
                if !log_now {
                    return report;
                }
                format!(
                    "{what}; unfinished block dropped, simulation reset at the commanded speed \
                     {speed} rad/s, stream resumes at run time {:.6} s{more}",
                    self.sim_time_s()
                )
            }
        };
        self.unlogged_blow_ups = 0;
        self.last_blow_up_log = Some(Instant::now());
        report.line = Some(line);
        report
    }

    /// Restart from the static equilibrium at the commanded speed, with the
    /// dampers and defect as they are now; (that speed, whether a scenario
    /// was dropped).
    fn reset(&mut self) -> (f64, bool) {
        let cfg = self.session.sim().config_now();
        let had_scenario = self
            .session
            .scenario_remaining_steps()
            .is_some_and(|n| n > 0);
        self.session.restart(Simulation::new(&cfg));
        self.counters.resets += 1;
        (cfg.drive.initial_lp_speed, had_scenario)
    }

    /// The node's name as its diagnostic statuses begin (`rig: rotor_rig`).
    pub fn diagnostics_prefix(&self) -> String {
        self.node_name.trim_start_matches('/').replace('/', ": ")
    }

    /// The node's fully qualified name (the statuses' hardware id).
    pub fn node_name(&self) -> &str {
        &self.node_name
    }

    /// The diagnostics array now.
    pub fn diagnostics(&mut self, stamp: Time) -> msgs::DiagnosticArray {
        let stamp = interface::Time::from_nanos(stamp.to_nanos());
        let amps = self.amp_diag.take().map(|a| (a.lp, a.hp));
        let snap = Snapshot {
            node: self.node_name.clone(),
            sim_time_s: self.sim_time_s(),
            rtf_asked: self.rtf(),
            rtf_measured: self.rtf_measured,
            time_base: self.time_base.name(),
            steps: self.session.sim().steps(),
            dampers: DamperSnapshot {
                names: (self.session.sim().rig().config.supports)
                    .positions()
                    .map(|p| p.name)
                    .collect(),
                on: self.session.sim().dampers_on(),
                peak_eccentricity: self.session.take_journal_peaks(),
                wall_contacts: self.session.sim().wall_contacts_by_damper(),
                substepped_steps: self.session.sim().substepped_steps(),
            },
            amplitudes: amps,
            sample_rate_hz: self.sample_rate_hz,
            block_size: self.block_size,
            on_blow_up: match self.live.on_blow_up {
                BlowUpAction::Hold => "hold",
                BlowUpAction::Reset => "reset",
            },
        };
        let mut arr = diagnostics::build(&self.counters, &snap, &mut self.marks, stamp);
        let prefix = self.diagnostics_prefix();
        arr.status.push(
            self.score
                .status(format!("{prefix}: diagnosis"), &self.node_name),
        );
        self.counters.max_abs_displacement = 0.0;
        arr
    }
}

/// The largest of `start` and every `|v|` in `data` (NaN ignored, as by
/// `f64::max`): four running maxima, so that the loop vectorises (the
/// maximum does not depend on the order).
fn max_abs(start: f64, data: &[f64]) -> f64 {
    let mut lanes = [start; 4];
    let mut chunks = data.chunks_exact(4);
    for c in &mut chunks {
        for (m, v) in lanes.iter_mut().zip(c) {
            *m = m.max(v.abs());
        }
    }
    let tail = chunks.remainder().iter().fold(start, |m, v| m.max(v.abs()));
    lanes.iter().fold(tail, |a, &b| a.max(b))
}

/// The node's [`Outputs`]: publish over DDS, count, meter amplitudes.
struct Sink<'a> {
    pubs: &'a Publishers,
    counters: &'a mut Counters,
    amp_status: &'a mut AmplitudeMeter,
    amp_diag: &'a mut AmplitudeMeter,
    clock: bool,
    score: &'a mut NodeScore,
}

impl Outputs for Sink<'_> {
    fn block(
        &mut self,
        topic: &'static Topic,
        set: &'static SensorSet,
        msg: interface::SampleBlock,
    ) {
        let Some(idx) = self.pubs.blocks.iter().position(|(q, _, _)| *q == set) else {
            self.counters.publish_failures += 1;
            self.counters.last_publish_failure =
                Some(format!("{}: no publisher for set {}", topic.name, set.name));
            return;
        };
        let publisher = &self.pubs.blocks[idx].2;
        if set == SensorSet::DISPLACEMENT {
            let n = msg.samples_per_channel as usize;
            // Metered once, merged into both readers (each keeps its period).
            let mut block = AmplitudeMeter::default();
            block.add_samples(set, n, &msg.data);
            self.amp_status.merge(&block);
            self.amp_diag.merge(&block);
            self.counters.max_abs_displacement =
                max_abs(self.counters.max_abs_displacement, &msg.data);
        }
        // Nobody to send it to (no matched DDS reader, no Foxglove client):
        // the block counts as published without its encoding, most of what
        // publishing a block costs. On a volatile topic DDS sends a block
        // written with no reader matched to no reader, now or later, so
        // every reader gets the same blocks either way.
        let volatile = !matches!(topic.qos, TopicQos::ReliableTransientLocal(_));
        if volatile
            && !publisher.has_matched_subscriptions()
            && !self.pubs.foxglove.as_ref().is_some_and(|f| f.wants(topic))
        {
            if let Some(n) = self.counters.blocks.get_mut(idx) {
                *n += 1;
            }
            return;
        }
        let started = Instant::now();
        let payload = match msg.cdr_payload() {
            Ok(bytes) => bytes,
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(format!("{}: {e}", topic.name));
                return;
            }
        };
        if let Some(f) = &self.pubs.foxglove {
            f.send_payload(topic, &payload);
        }
        match publisher.publish(payload.into()) {
            Ok(()) => {
                if let Some(n) = self.counters.blocks.get_mut(idx) {
                    *n += 1;
                }
            }
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure =
                    Some(diagnostics::write_failure(topic.name, &e));
            }
        }
        self.counters.publish_wall_s += started.elapsed().as_secs_f64();
    }

    fn state(&mut self, msg: interface::RigState) {
        if let Some(f) = &self.pubs.foxglove {
            f.send(&Topic::STATE, &msg);
        }
        match self.pubs.state.publish(Ros(msg)) {
            Ok(()) => self.counters.states += 1,
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("state", &e));
            }
        }
    }

    fn truth(&mut self, msg: msgs::RigTruth) {
        self.score.truth(&msg);
        let score = self.score.message();
        if let Some(f) = &self.pubs.foxglove {
            f.send(&Topic::TRUTH, &msg);
            f.send(&Topic::SCORE, &score);
        }
        let failures = [
            self.pubs
                .truth
                .publish(Ros(msg))
                .err()
                .map(|e| diagnostics::write_failure("truth", &e)),
            self.pubs
                .score
                .publish(Ros(score))
                .err()
                .map(|e| diagnostics::write_failure("score", &e)),
        ];
        for failure in failures.into_iter().flatten() {
            self.counters.publish_failures += 1;
            self.counters.last_publish_failure = Some(failure);
        }
    }

    fn clock(&mut self, msg: interface::Clock) {
        if !self.clock {
            return;
        }
        if let Some(p) = &self.pubs.clock {
            if let Some(f) = &self.pubs.foxglove {
                f.send(&Topic::CLOCK, &msg);
            }
            if let Err(e) = p.publish(Ros(msg)) {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("/clock", &e));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::max_abs;

    /// The same maximum as the one-at-a-time fold, for every tail length,
    /// with NaN ignored as `f64::max` ignores it.
    #[test]
    fn max_abs_is_the_sequential_fold() {
        for n in 0_u32..13 {
            let mut data: Vec<f64> = (0..n).map(|i| f64::from((i * 7919) % 13) - 6.5).collect();
            if n > 2 {
                data[1] = f64::NAN;
            }
            for start in [0.0_f64, 3.0, 100.0] {
                let want = data.iter().fold(start, |m, v| m.max(v.abs()));
                assert_eq!(max_abs(start, &data).to_bits(), want.to_bits(), "n {n}");
            }
        }
    }
}
