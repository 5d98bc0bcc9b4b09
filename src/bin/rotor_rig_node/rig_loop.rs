//! One tick of the node: apply the commands received since the last tick,
//! advance the model by exactly the tick's simulated time, publish every
//! block completed inside it and the state at its instants.
//!
//! Time bases: with real_time_factor = 1 at start the stamps are the wall
//! clock time of the start plus the simulated time (no /clock); with any
//! other factor at start they are the simulated time itself, and /clock is
//! published. The time base is kept for the whole run, so that stamps never
//! jump when the factor changes live.

use std::f64::consts::TAU;
use std::time::Instant;

use ros2_client::builtin_interfaces::Time;
use ros2_client::{ParameterValue, ReadError, Subscription};
use rotor_rig::acquisition::{
    Acquisition, AcquisitionError, AmplitudeMeter, Amplitudes, Block, CommandError, DefectChange,
    Quantity, SfdSwitch, SpeedCommand,
};
use rotor_rig::config::{BlowUpAction, RigConfig};
use rotor_rig::model::frequencies::CharacteristicFrequencies;
use rotor_rig::sim::Simulation;

use crate::diagnostics::{self, Counters, Marks, Snapshot};
use crate::logging::Logger;
use crate::msgs::{self, Clock, Header, RigState, SampleBlock};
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
    /// The configuration in force (live changes applied).
    pub config: RigConfig,
    sim: Simulation,
    acq: Acquisition,
    amp_status: AmplitudeMeter,
    amp_diag: AmplitudeMeter,
    /// Counters for diagnostics and status.
    pub counters: Counters,
    marks: Marks,
    time_base: TimeBase,
    next_state_step: u64,
    step_carry: f64,
    node_name: String,
    data_msgs: [SampleBlock; 2],
    /// Measured factor for the state topic (updated by diagnostics).
    pub rtf_measured: f64,
    futile_resets: u32,
    blocks_at_reset: u64,
    unlogged_blow_ups: u64,
    last_blow_up_log: Option<Instant>,
}

impl RigLoop {
    /// A rig at the configuration's start, stamping with `time_base`.
    pub fn new(
        config: RigConfig,
        time_base: TimeBase,
        node_name: &str,
    ) -> Result<Self, AcquisitionError> {
        let acq = Acquisition::new(&config)?;
        let sim = Simulation::new(&config);
        let rate = config.acquisition.sample_rate_hz;
        let template = |q: Quantity| SampleBlock {
            header: Header {
                stamp: Time::ZERO,
                frame_id: q.frame_id().to_string(),
            },
            sample_rate_hz: rate,
            channel_names: q.channel_names().iter().map(|s| s.to_string()).collect(),
            unit: q.unit().to_string(),
            samples_per_channel: config.acquisition.block_size,
            data: Vec::new(),
        };
        Ok(Self {
            data_msgs: [
                template(Quantity::Displacement),
                template(Quantity::Acceleration),
            ],
            config,
            sim,
            acq,
            amp_status: AmplitudeMeter::default(),
            amp_diag: AmplitudeMeter::default(),
            counters: Counters::default(),
            marks: Marks::default(),
            time_base,
            next_state_step: 0,
            step_carry: 0.0,
            node_name: node_name.to_string(),
            rtf_measured: 0.0,
            futile_resets: 0,
            blocks_at_reset: 0,
            unlogged_blow_ups: 0,
            last_blow_up_log: None,
        })
    }

    /// Asked real-time factor.
    pub fn rtf(&self) -> f64 {
        self.config.node.real_time_factor
    }

    /// Simulated time since the start of the run, ns.
    pub fn sim_nanos(&self) -> u128 {
        self.acq.time_nanos()
    }

    /// Simulated time since the start of the run, s.
    pub fn sim_time_s(&self) -> f64 {
        self.acq.time_s()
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
        let d = self.sim.drive.at(self.sim.time());
        (d.lp.speed, d.hp.speed)
    }

    /// Amplitudes since the last status line.
    pub fn take_status_amplitudes(&mut self) -> Option<Amplitudes> {
        self.amp_status.take()
    }

    /// Steps for one tick of `seconds` simulated time (the fraction of a
    /// step is carried to the next tick, so no time is lost).
    pub fn steps_for(&mut self, seconds: f64) -> u64 {
        let exact = seconds * self.acq.step_clock().rate_hz() + self.step_carry;
        let n = exact.floor().max(0.0);
        self.step_carry = exact - n;
        n as u64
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
        let on = self.sim.rig.dampers_on();
        for (i, name) in ["lp_front", "lp_rear", "hp_front"].iter().enumerate() {
            out.param_updates.push((
                format!("dampers.{name}.enabled"),
                ParameterValue::Boolean(on[i]),
            ));
        }
    }

    /// Switch dampers (a command or a parameter); refusals are reported.
    pub fn switch_dampers(&mut self, enabled: [bool; 3], log: &Logger, out: &mut TickOutcome) {
        match SfdSwitch::validate(enabled, &self.sim) {
            Ok(s) => {
                s.apply(&mut self.sim);
                for (i, d) in self.config.dampers.by_support_mut().into_iter().enumerate() {
                    d.enabled = enabled[i];
                }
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
                    &self.config,
                ) {
                    Ok(c) => {
                        c.apply(&mut self.sim);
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
                    &self.config,
                ) {
                    Ok(c) => {
                        c.apply(&mut self.sim);
                        self.config.defect = c.defect;
                        self.counters.accepted += 1;
                        let d = c.defect;
                        log.info(&format!(
                            "defect command: present={} depth={} m length={} m initial_angle={} rad",
                            d.present, d.depth, d.length, d.initial_angle
                        ));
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
                    Err(e) => self.refuse(log, &e, out),
                },
            }
        }
    }

    /// Advance by `steps` integration steps, publishing blocks and states.
    /// A blow-up is handled here (reset or hold, error diagnostic).
    pub fn advance(&mut self, steps: u64, pubs: &Publishers, log: &Logger, out: &mut TickOutcome) {
        if self.counters.holding {
            return;
        }
        let mut remaining = steps;
        loop {
            let to_state = self.next_state_step.saturating_sub(self.acq.step());
            let k = remaining.min(to_state);
            let result = {
                let Self {
                    sim,
                    acq,
                    counters,
                    amp_status,
                    amp_diag,
                    time_base,
                    data_msgs,
                    ..
                } = self;
                let mut sink = |b: Block| {
                    publish_block(
                        b, pubs, *time_base, data_msgs, counters, amp_status, amp_diag,
                    )
                };
                acq.advance(sim, k, &mut sink)
            };
            if let Err(e) = result {
                self.blow_up(e, log, out);
                return;
            }
            remaining -= k;
            if self.acq.step() == self.next_state_step {
                self.publish_state(pubs);
                self.schedule_state();
            }
            if remaining == 0 {
                break;
            }
        }
    }

    /// The global step of the first state instant at or after `step`.
    fn state_step_at_or_after(&self, step: u64) -> u64 {
        let steps_per_state = self.acq.step_clock().rate_hz() / self.config.node.state_rate_hz;
        let mut j = (step as f64 / steps_per_state).floor();
        loop {
            let s = (j * steps_per_state).round();
            if s >= step as f64 {
                return s as u64;
            }
            j += 1.0;
        }
    }

    fn schedule_state(&mut self) {
        self.next_state_step = self.state_step_at_or_after(self.acq.step() + 1);
    }

    fn publish_state(&mut self, pubs: &Publishers) {
        let t = self.sim.time();
        let d = self.sim.drive.at(t);
        let cfg = &self.sim.rig.config;
        let b = &cfg.bearing;
        let f = CharacteristicFrequencies::new(
            d.lp.speed,
            d.hp.speed,
            b.rollers,
            b.inner_radius,
            b.outer_radius,
        );
        let on = self.sim.rig.dampers_on();
        let defect = cfg.defect;
        let sim_ns = self.acq.time_nanos();
        let msg = RigState {
            header: Header {
                stamp: self.time_base.stamp(sim_ns),
                frame_id: "rig".into(),
            },
            sim_time_s: sim_ns as f64 * 1e-9,
            lp_speed_rad_s: d.lp.speed,
            hp_speed_rad_s: d.hp.speed,
            lp_angle_rad: d.lp.angle.rem_euclid(TAU),
            hp_angle_rad: d.hp.angle.rem_euclid(TAU),
            speed_ratio: self.sim.drive.ratio(),
            target_lp_speed_rad_s: self.sim.drive.lp.target(),
            sfd_lp_front: on[0],
            sfd_lp_rear: on[1],
            sfd_hp_front: on[2],
            defect_present: defect.present,
            defect_depth_m: defect.depth,
            defect_length_m: defect.length,
            defect_span_rad: defect.length / b.inner_radius,
            defect_angle_rad: (d.lp.angle + defect.initial_angle).rem_euclid(TAU),
            cage_freq_hz: f.cage_hz,
            lp_freq_hz: f.lp_hz,
            hp_freq_hz: f.hp_hz,
            inner_defect_freq_hz: f.inner_defect_hz,
            outer_defect_freq_hz: f.outer_defect_hz,
            roller_pass_freq_hz: f.varying_compliance_hz,
            real_time_factor: self.rtf_measured,
            overruns: self.counters.overruns,
            refused_commands: self.counters.refused,
        };
        match pubs.state.publish(msg) {
            Ok(()) => self.counters.states += 1,
            Err(e) => {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("state", &e));
            }
        }
    }

    /// Publish /clock (sim time base only).
    pub fn publish_clock(&mut self, pubs: &Publishers) {
        if let (TimeBase::Sim, Some(p)) = (self.time_base, &pubs.clock) {
            let msg = Clock {
                clock: self.time_base.stamp(self.acq.time_nanos()),
            };
            if let Err(e) = p.publish(msg) {
                self.counters.publish_failures += 1;
                self.counters.last_publish_failure = Some(diagnostics::write_failure("/clock", &e));
            }
        }
    }

    fn blow_up(&mut self, e: AcquisitionError, log: &Logger, out: &mut TickOutcome) {
        self.counters.blow_ups += 1;
        let at_s = self.acq.time_s();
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
        match self.config.node.on_blow_up {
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
                let mut cfg = self.sim.rig.config.clone();
                let target = self.sim.drive.lp.target();
                cfg.drive.initial_lp_speed = if target.is_finite() {
                    target.clamp(0.0, cfg.drive.max_lp_speed)
                } else {
                    cfg.drive.initial_lp_speed
                };
                cfg.drive.speed_ratio = self.sim.drive.ratio();
                self.sim = Simulation::new(&cfg);
                let at = self.acq.restart();
                self.next_state_step = self.state_step_at_or_after(at);
                self.counters.resets += 1;
                if log_now {
                    log.error(&format!(
                        "{what}; unfinished block dropped, simulation reset at the commanded speed \
                         {} rad/s, stream resumes at run time {:.6} s{more}",
                        cfg.drive.initial_lp_speed,
                        self.acq.time_s()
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
        let amps = self.amp_diag.take().map(|a| (a.lp, a.hp));
        let snap = Snapshot {
            node: self.node_name.clone(),
            sim_time_s: self.sim_time_s(),
            rtf_asked: self.rtf(),
            rtf_measured: self.rtf_measured,
            time_base: self.time_base.name(),
            steps: self.sim.steps(),
            wall_contacts: self.sim.wall_contacts(),
            amplitudes: amps,
            sample_rate_hz: self.config.acquisition.sample_rate_hz,
            block_size: self.config.acquisition.block_size,
            on_blow_up: match self.config.node.on_blow_up {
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
        self.sim.rig.dampers_on()
    }
}

/// The next message of a subscription: `None` when there is none, a
/// refusal when it cannot be read (wrong shape).
fn next<M: serde::de::DeserializeOwned + 'static>(
    sub: &Subscription<M>,
    topic: &str,
) -> Option<Result<M, CommandError>> {
    match sub.take() {
        Ok(Some((m, _info))) => Some(Ok(m)),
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

fn publish_block(
    b: Block,
    pubs: &Publishers,
    time_base: TimeBase,
    templates: &mut [SampleBlock; 2],
    counters: &mut Counters,
    amp_status: &mut AmplitudeMeter,
    amp_diag: &mut AmplitudeMeter,
) {
    let (idx, publisher, topic) = match b.quantity {
        Quantity::Displacement => (0, &pubs.displacement, "displacement"),
        Quantity::Acceleration => (1, &pubs.acceleration, "acceleration"),
    };
    if b.quantity == Quantity::Displacement {
        let mut block_amp = AmplitudeMeter::default();
        block_amp.add_block(&b);
        amp_status.merge(&block_amp);
        amp_diag.merge(&block_amp);
        let mut m = counters.max_abs_displacement;
        for &v in &b.data {
            let a = v.abs();
            m = if a > m { a } else { m };
        }
        counters.max_abs_displacement = m;
    }
    let started = Instant::now();
    let t = &templates[idx];
    let msg = SampleBlock {
        header: Header {
            stamp: time_base.stamp(b.start_nanos()),
            frame_id: t.header.frame_id.clone(),
        },
        sample_rate_hz: t.sample_rate_hz,
        channel_names: t.channel_names.clone(),
        unit: t.unit.clone(),
        samples_per_channel: b.samples_per_channel as u32,
        data: b.data,
    };
    match publisher.publish(msg) {
        Ok(()) => counters.blocks[idx] += 1,
        Err(e) => {
            counters.publish_failures += 1;
            counters.last_publish_failure = Some(diagnostics::write_failure(topic, &e));
        }
    }
    counters.publish_wall_s += started.elapsed().as_secs_f64();
}
