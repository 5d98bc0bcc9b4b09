//! One tick of the node: apply the commands received since the last tick,
//! advance the model by exactly the tick's simulated time, publish every
//! block completed inside it and the state at its instants.
//!
//! Time bases: with real_time_factor = 1 at start the stamps are the wall
//! clock time of the start plus the simulated time (no /clock); with any
//! other factor at start they are the simulated time itself, and /clock is
//! published. The time base is kept for the whole run, so that stamps never
//! jump when the factor changes live.

use std::time::Instant;

use ros2_client::builtin_interfaces::Time;
use ros2_client::{ParameterValue, ReadError, Subscription};
use rotor_rig::acquisition::{
    AcquisitionError, AmplitudeMeter, Amplitudes, CommandError, DefectChange, Quantity, SfdSwitch,
    SpeedCommand,
};
use rotor_rig::config::{BlowUpAction, RigConfig};
use rotor_rig::interface::{self, Topic};
use rotor_rig::scenario::Scenario;
use rotor_rig::session::{Outputs, RigSession, SessionError};
use rotor_rig::sim::Simulation;

use crate::diagnostics::{self, Counters, Marks, Snapshot};
use crate::logging::Logger;
use crate::msgs::{self, Ros};
use crate::topics::{Publishers, Subscriptions};

/// Most messages taken from one subscription per tick (a flood cannot
/// starve the simulation).
const MAX_TAKES_PER_TICK: usize = 64;
/// Resets that blow up again before a single block is complete; after this
/// many in a row the node holds instead of resetting for ever.
const MAX_FUTILE_RESETS: u32 = 10;
/// Least wall time between two blow-up log lines.
const BLOW_UP_LOG_PERIOD: std::time::Duration = std::time::Duration::from_secs(1);

/// How stamps relate to simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeBase {
    /// Wall-clock time of the simulation start (ns since the epoch) plus
    /// simulated time.
    Wall {
        /// ns since the Unix epoch at simulated time 0.
        start_ns: i128,
    },
    /// Simulated time since the start; /clock is published.
    Sim,
}

impl TimeBase {
    /// ns added to simulated time to make a stamp.
    pub fn offset_ns(&self) -> i128 {
        match self {
            TimeBase::Wall { start_ns } => *start_ns,
            TimeBase::Sim => 0,
        }
    }

    /// The stamp of simulated time `sim_ns`.
    pub fn stamp(&self, sim_ns: u128) -> Time {
        let ns = i128::try_from(sim_ns).unwrap_or(i128::MAX);
        let total = match self {
            TimeBase::Wall { start_ns } => start_ns.saturating_add(ns),
            TimeBase::Sim => ns,
        };
        Time::from_nanos(i64::try_from(total).unwrap_or(i64::MAX))
    }

    /// For diagnostics.
    pub fn name(&self) -> &'static str {
        match self {
            TimeBase::Wall { .. } => "wall",
            TimeBase::Sim => "sim",
        }
    }
}

/// Simulated time per wall time, over a window.
#[derive(Debug, Clone, Copy)]
pub struct RateMeter {
    wall: Instant,
    sim_ns: u128,
}

impl RateMeter {
    /// Start measuring now, at simulated time `sim_ns`.
    pub fn new(sim_ns: u128) -> Self {
        Self {
            wall: Instant::now(),
            sim_ns,
        }
    }

    /// The factor since the last reading; restarts the window.
    pub fn take(&mut self, sim_ns: u128) -> f64 {
        let now = Instant::now();
        let wall = now.duration_since(self.wall).as_secs_f64();
        let sim = sim_ns.saturating_sub(self.sim_ns) as f64 * 1e-9;
        *self = Self { wall: now, sim_ns };
        if wall > 0.0 {
            sim / wall
        } else {
            0.0
        }
    }
}

/// What the run loop must do after a tick.
#[derive(Debug, Default)]
pub struct TickOutcome {
    /// Publish diagnostics right away (a refusal or a blow-up).
    pub urgent_diagnostics: bool,
    /// Parameters to update so that they mirror the rig.
    pub param_updates: Vec<(String, ParameterValue)>,
}

/// The simulated rig with its acquisition and bookkeeping.
pub struct RigLoop {
    session: RigSession,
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
}

impl RigLoop {
    /// A rig at the configuration's start, stamping with `time_base`,
    /// running `scenario` from the start if given.
    pub fn new(
        config: RigConfig,
        scenario: Option<&Scenario>,
        time_base: TimeBase,
        node_name: &str,
    ) -> Result<Self, SessionError> {
        let session = RigSession::new(&config, scenario, time_base.offset_ns())?;
        Ok(Self {
            session,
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
        })
    }

    /// The configuration in force: the simulated rig's own, so that
    /// commands, live parameters and the scenario's events all land in
    /// one place (the parameters mirror it, the validator judges by it).
    pub fn config(&self) -> &RigConfig {
        &self.session.sim.rig.config
    }

    /// Take the live parameter changes in `next` (derived from
    /// [`Self::config`]); the dampers are switched (and checked) by
    /// [`Self::switch_dampers`] only, so their state is kept here.
    pub fn set_config(&mut self, next: RigConfig) {
        let cfg = &mut self.session.sim.rig.config;
        let dampers = cfg.dampers;
        *cfg = next;
        cfg.dampers = dampers;
    }

    /// Asked real-time factor.
    pub fn rtf(&self) -> f64 {
        self.config().node.real_time_factor
    }

    /// Integration steps in `seconds` of simulated time (at least 1).
    pub fn steps_in(&self, seconds: f64) -> u64 {
        let n = (seconds * self.session.acq.step_clock().rate_hz()).ceil();
        if n.is_finite() && n >= 1.0 {
            n as u64
        } else {
            1
        }
    }

    /// Simulated time since the start of the run, ns.
    pub fn sim_nanos(&self) -> u128 {
        self.session.acq.time_nanos()
    }

    /// Simulated time since the start of the run, s.
    pub fn sim_time_s(&self) -> f64 {
        self.session.acq.time_s()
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
        let d = self.session.sim.drive.at(self.session.sim.time());
        (d.lp.speed, d.hp.speed)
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

    /// Refuse a command: count it, log it, remember the reason.
    fn refuse(&mut self, log: &Logger, e: &CommandError, out: &mut TickOutcome) {
        let reason = e.to_string();
        log.warn(&format!("refused: {reason}"));
        self.counters.refused += 1;
        self.counters.last_refusal = Some(reason);
        out.urgent_diagnostics = true;
    }

    fn damper_params(&self, out: &mut TickOutcome) {
        let on = self.session.sim.rig.dampers_on();
        for (i, name) in ["lp_front", "lp_rear", "hp_front"].iter().enumerate() {
            out.param_updates.push((
                format!("dampers.{name}.enabled"),
                ParameterValue::Boolean(on[i]),
            ));
        }
    }

    fn defect_params(&self, out: &mut TickOutcome) {
        let d = self.config().defect;
        for (k, v) in [
            ("defect.present", ParameterValue::Boolean(d.present)),
            ("defect.depth", ParameterValue::Double(d.depth)),
            ("defect.length", ParameterValue::Double(d.length)),
            (
                "defect.initial_angle",
                ParameterValue::Double(d.initial_angle),
            ),
        ] {
            out.param_updates.push((k.to_string(), v));
        }
    }

    /// Switch dampers (a command or a parameter); refusals are reported.
    pub fn switch_dampers(&mut self, enabled: [bool; 3], log: &Logger, out: &mut TickOutcome) {
        match SfdSwitch::validate(enabled, &self.session.sim) {
            Ok(s) => {
                s.apply(&mut self.session.sim);
                self.counters.accepted += 1;
                log.info(&format!(
                    "SFDs now lp_front={} lp_rear={} hp_front={}",
                    enabled[0], enabled[1], enabled[2]
                ));
            }
            Err(e) => self.refuse(log, &e, out),
        }
        // Either way the parameters mirror the dampers as they are.
        self.damper_params(out);
    }

    /// Apply every command received since the last tick.
    pub fn take_commands(&mut self, subs: &Subscriptions, log: &Logger, out: &mut TickOutcome) {
        for _ in 0..MAX_TAKES_PER_TICK {
            match next(&subs.speed, "speed_command") {
                None => break,
                Some(Err(e)) => self.refuse(log, &e, out),
                Some(Ok(cmd)) => match SpeedCommand::validate(
                    cmd.target_lp_speed_rad_s,
                    cmd.ramp_rate_rad_s2,
                    cmd.speed_ratio,
                    self.config(),
                ) {
                    Ok(c) => {
                        c.apply(&mut self.session.sim);
                        self.counters.accepted += 1;
                        log.info(&format!(
                            "speed command: LP -> {} rad/s at {} rad/s^2{}",
                            c.target_lp_speed,
                            c.ramp_rate,
                            c.speed_ratio
                                .map(|r| format!(", speed ratio {r}"))
                                .unwrap_or_default()
                        ));
                    }
                    Err(e) => self.refuse(log, &e, out),
                },
            }
        }
        for _ in 0..MAX_TAKES_PER_TICK {
            match next(&subs.sfd, "sfd_enable") {
                None => break,
                Some(Err(e)) => self.refuse(log, &e, out),
                Some(Ok(cmd)) => {
                    self.switch_dampers([cmd.lp_front, cmd.lp_rear, cmd.hp_front], log, out)
                }
            }
        }
        for _ in 0..MAX_TAKES_PER_TICK {
            match next(&subs.defect, "defect_command") {
                None => break,
                Some(Err(e)) => self.refuse(log, &e, out),
                Some(Ok(cmd)) => match DefectChange::validate(
                    cmd.present,
                    cmd.depth_m,
                    cmd.length_m,
                    cmd.initial_angle_rad,
                    self.config(),
                ) {
                    Ok(c) => {
                        c.apply(&mut self.session.sim);
                        self.counters.accepted += 1;
                        let d = self.config().defect;
                        log.info(&format!(
                            "defect command: present={} depth={} m length={} m initial_angle={} rad",
                            d.present, d.depth, d.length, d.initial_angle
                        ));
                        self.defect_params(out);
                    }
                    Err(e) => self.refuse(log, &e, out),
                },
            }
        }
    }

    /// Advance by `steps` integration steps, publishing blocks and states
    /// (through [`RigSession::advance`], as the recorder does); `clock`:
    /// also publish /clock at the end (sim time base only). A blow-up is
    /// handled here (reset or hold, error diagnostic).
    pub fn advance(
        &mut self,
        steps: u64,
        clock: bool,
        pubs: &Publishers,
        log: &Logger,
        out: &mut TickOutcome,
    ) {
        if self.counters.holding {
            return;
        }
        self.session.extras = rotor_rig::session::StateExtras {
            real_time_factor: self.rtf_measured,
            overruns: self.counters.overruns,
            refused_commands: self.counters.refused,
        };
        let (dampers, defect) = (self.dampers_on(), self.config().defect);
        let mut sink = Sink {
            pubs,
            counters: &mut self.counters,
            amp_status: &mut self.amp_status,
            amp_diag: &mut self.amp_diag,
            clock: clock && self.time_base == TimeBase::Sim,
        };
        let result = self.session.tick(steps, &mut sink);
        // The scenario's damper and defect events act on the rig: the
        // parameters follow.
        if self.dampers_on() != dampers {
            self.damper_params(out);
        }
        if self.config().defect != defect {
            self.defect_params(out);
        }
        if let Err(e) = result {
            self.blow_up(e, log, out);
            return;
        }
        if !self.scenario_reported && self.session.scenario_finished() {
            self.scenario_reported = true;
            log.info(&format!(
                "scenario finished at run time {:.6} s; the rig holds as it is",
                self.sim_time_s()
            ));
        }
    }

    fn blow_up(&mut self, e: AcquisitionError, log: &Logger, out: &mut TickOutcome) {
        self.counters.blow_ups += 1;
        let at_s = self.session.acq.time_s();
        let what = format!("{e} (last good state at run time {at_s:.6} s)");
        self.counters.last_error = Some(what.clone());
        out.urgent_diagnostics = true;
        let published = self.counters.blocks[0] + self.counters.blocks[1];
        self.futile_resets = if published == self.blocks_at_reset {
            self.futile_resets + 1
        } else {
            0
        };
        self.blocks_at_reset = published;
        // One log line per second at most; the rest are counted.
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
        match self.config().node.on_blow_up {
            BlowUpAction::Hold => {
                self.counters.holding = true;
                log.error(&format!(
                    "{what}; holding (node.on_blow_up = hold): no more data until restarted{more}"
                ));
            }
            BlowUpAction::Reset if give_up => {
                self.counters.holding = true;
                log.error(&format!(
                    "{what}; {MAX_FUTILE_RESETS} resets in a row blew up before a single block \
                     was complete: holding, no more data until restarted{more}"
                ));
            }
            BlowUpAction::Reset => {
                // Restart from the static equilibrium at the commanded speed,
                // with the dampers and defect as they are now.
                let mut cfg = self.session.sim.rig.config.clone();
                let target = self.session.sim.drive.lp.target();
                cfg.drive.initial_lp_speed = if target.is_finite() {
                    target.clamp(0.0, cfg.drive.max_lp_speed)
                } else {
                    cfg.drive.initial_lp_speed
                };
                cfg.drive.speed_ratio = self.session.sim.drive.ratio();
                let had_scenario = self
                    .session
                    .scenario_remaining_steps()
                    .is_some_and(|n| n > 0);
                self.session.restart(Simulation::new(&cfg));
                if had_scenario {
                    log.warn("the simulation was reset: the rest of the scenario is dropped");
                }
                self.counters.resets += 1;
                if log_now {
                    log.error(&format!(
                        "{what}; unfinished block dropped, simulation reset at the commanded speed \
                         {} rad/s, stream resumes at run time {:.6} s{more}",
                        cfg.drive.initial_lp_speed,
                        self.session.acq.time_s()
                    ));
                } else {
                    return;
                }
            }
        }
        self.unlogged_blow_ups = 0;
        self.last_blow_up_log = Some(Instant::now());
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
            steps: self.session.sim.steps(),
            wall_contacts: self.session.sim.wall_contacts(),
            amplitudes: amps,
            sample_rate_hz: self.config().acquisition.sample_rate_hz,
            block_size: self.config().acquisition.block_size,
            on_blow_up: match self.config().node.on_blow_up {
                BlowUpAction::Hold => "hold",
                BlowUpAction::Reset => "reset",
            },
        };
        let arr = diagnostics::build(&self.counters, &snap, &mut self.marks, stamp);
        self.counters.max_abs_displacement = 0.0;
        arr
    }

    /// Dampers on now.
    pub fn dampers_on(&self) -> [bool; 3] {
        self.session.sim.rig.dampers_on()
    }
}

/// The next message of a subscription: `None` when there is none, a
/// refusal when it cannot be read (wrong shape).
fn next<M: serde::de::DeserializeOwned + serde::Serialize + 'static>(
    sub: &Subscription<Ros<M>>,
    topic: &str,
) -> Option<Result<M, CommandError>> {
    match sub.take() {
        Ok(Some((m, _info))) => Some(Ok(m.0)),
        Ok(None) => None,
        Err(ReadError::Deserialization { reason }) => Some(Err(CommandError::Malformed {
            topic: topic.to_string(),
            message: reason,
        })),
        Err(e) => Some(Err(CommandError::Malformed {
            topic: topic.to_string(),
            message: format!("{e:?}"),
        })),
    }
}

/// The node's [`Outputs`]: publish over DDS, count, meter amplitudes.
struct Sink<'a> {
    pubs: &'a Publishers,
    counters: &'a mut Counters,
    amp_status: &'a mut AmplitudeMeter,
    amp_diag: &'a mut AmplitudeMeter,
    clock: bool,
}

impl Outputs for Sink<'_> {
    fn block(&mut self, topic: Topic, quantity: Quantity, msg: interface::SampleBlock) {
        let (idx, publisher) = match topic {
            Topic::Acceleration => (1, &self.pubs.acceleration),
            _ => (0, &self.pubs.displacement),
        };
        if quantity == Quantity::Displacement {
            let n = msg.samples_per_channel as usize;
            self.amp_status.add_samples(quantity, n, &msg.data);
            self.amp_diag.add_samples(quantity, n, &msg.data);
            let mut m = self.counters.max_abs_displacement;
            for &v in &msg.data {
                let a = v.abs();
                m = if a > m { a } else { m };
            }
            self.counters.max_abs_displacement = m;
        }
        let started = Instant::now();
        match publisher.publish(Ros(msg)) {
            Ok(()) => self.counters.blocks[idx] += 1,
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure =
                    Some(diagnostics::write_failure(topic.name(), &e));
            }
        }
        self.counters.publish_wall_s += started.elapsed().as_secs_f64();
    }

    fn state(&mut self, msg: interface::RigState) {
        match self.pubs.state.publish(Ros(msg)) {
            Ok(()) => self.counters.states += 1,
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("state", &e));
            }
        }
    }

    fn clock(&mut self, msg: interface::Clock) {
        if !self.clock {
            return;
        }
        if let Some(p) = &self.pubs.clock {
            if let Err(e) = p.publish(Ros(msg)) {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("/clock", &e));
            }
        }
    }
}
