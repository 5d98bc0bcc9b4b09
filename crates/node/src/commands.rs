//! Commands from the topics and the live parameter sets, all through the
//! one command type of the model (`rotor_model::command::Command`) and the
//! session's one entry (`RigSession::submit`: validated at once, applied at
//! the top of the next step).
//!
//! A refusal (a rule broken, or a message that cannot be read) leaves the
//! rig unchanged, is counted, logged at WARN with its reason and pushes the
//! `commands` diagnostic out early. Accepted commands are logged at INFO,
//! at most one line per topic and second, so that a peer streaming
//! commands cannot flood the log.

use std::time::Duration;

use ros2_client::{Node, ParameterValue};
use ros2_glue::inbox::{Inbound, Inbox};
use ros2_glue::logging::{LogLimit, Logger};
use ros2_glue::parameters::{ParameterOwner, ParameterServer};
use ros2_glue::ros_args::Severity;
use rotor_model::command::{Command, CommandError};
use rotor_model::config::{DefectLocation, DefectParams};
use rotor_model::{PerSupport, MAX_SUPPORTS};

use crate::msgs::{DefectCommand, SfdEnable, SpeedCommand};
use crate::params::{self, LiveChange};
use crate::rig_loop::RigLoop;
use crate::topics::Inboxes;

/// Most messages taken from one topic per tick (a flood cannot starve the
/// simulation).
const MAX_TAKES_PER_TICK: usize = 64;
/// Least wall time between two INFO lines about accepted commands of one
/// topic.
const ACCEPTED_LOG_PERIOD: Duration = Duration::from_secs(1);

/// The one path by which a peer changes the rig: every topic command and
/// every damper parameter comes through here.
pub fn submit(rig: &mut RigLoop, command: Command) -> Result<(), CommandError> {
    rig.submit(command)
}

/// What the command side keeps between ticks.
pub struct Commands {
    limits: [LogLimit; 4],
}

impl Default for Commands {
    fn default() -> Self {
        Self {
            limits: std::array::from_fn(|_| LogLimit::new(ACCEPTED_LOG_PERIOD)),
        }
    }
}

/// A message that asks for a [`Command`].
trait AsCommand {
    /// The command, judged against the rig as it is (or why the message
    /// names none).
    fn command(&self, rig: &RigLoop) -> Result<Command, CommandError>;
}

impl AsCommand for SpeedCommand {
    fn command(&self, _: &RigLoop) -> Result<Command, CommandError> {
        Ok(Command::speed(
            self.target_lp_speed_rad_s,
            self.ramp_rate_rad_s2,
            self.speed_ratio,
        ))
    }
}

impl AsCommand for SfdEnable {
    fn command(&self, rig: &RigLoop) -> Result<Command, CommandError> {
        if self.enabled.len() > MAX_SUPPORTS {
            return Err(CommandError::DamperCount {
                given: self.enabled.len(),
                supports: rig.sim().rig().supports.len(),
            });
        }
        Ok(Command::dampers(&self.enabled))
    }
}

impl AsCommand for DefectCommand {
    fn command(&self, rig: &RigLoop) -> Result<Command, CommandError> {
        let location =
            DefectLocation::from_code(self.location).ok_or_else(|| CommandError::Defect {
                message: format!(
                    "location = {}: must be 0 (inner), 1 (outer) or 2 (roller)",
                    self.location
                ),
            })?;
        let wanted = DefectParams {
            present: self.present,
            depth: self.depth_m,
            length: self.length_m,
            initial_angle: self.initial_angle_rad,
            location,
            // The message names a local defect (a groove or a spot).
            waviness: 0,
        };
        Ok(Command::defect_at(wanted, &rig.defect()))
    }
}

/// The INFO line of an accepted command.
fn accepted_line(c: &Command) -> String {
    match c {
        Command::Speed {
            target_lp_speed,
            ramp,
            speed_ratio,
        } => format!(
            "speed command: LP -> {target_lp_speed} rad/s at {ramp:?}{}",
            speed_ratio
                .map(|r| format!(", speed ratio {r}"))
                .unwrap_or_default()
        ),
        Command::Dampers(d) => {
            let s = |v: Option<bool>| v.map_or("unchanged".to_string(), |b| b.to_string());
            let each: Vec<String> = d
                .iter()
                .enumerate()
                .map(|(i, v)| format!("#{}={}", i + 1, s(*v)))
                .collect();
            format!("SFDs (support order): {}", each.join(" "))
        }
        Command::Defect(d) => format!(
            "defect command: present={} location={} depth={} m length={} m initial_angle={} rad",
            d.present,
            d.location.name(),
            d.depth,
            d.length,
            d.initial_angle
        ),
    }
}

/// Count and log a refusal; true (the diagnostics should go out early).
#[track_caller]
pub fn refuse(rig: &mut RigLoop, log: &Logger, reason: &str) -> bool {
    log.warn(&format!("refused: {reason}"));
    rig.count_refusal(reason);
    true
}

impl Commands {
    /// Take every command received since the last tick, in topic order;
    /// true when something was refused.
    pub fn take(&mut self, rig: &mut RigLoop, inboxes: &mut Inboxes, log: &Logger) -> bool {
        let mut urgent = false;
        urgent |= self.take_from(&mut inboxes.speed, 0, rig, log);
        urgent |= self.take_from(&mut inboxes.sfd, 1, rig, log);
        urgent |= self.take_from(&mut inboxes.defect, 2, rig, log);
        for line in rig.scenario_refusals() {
            log.warn(&line);
            urgent = true;
        }
        urgent
    }

    fn take_from<M: AsCommand + serde::de::DeserializeOwned>(
        &mut self,
        inbox: &mut Inbox<M>,
        limit: usize,
        rig: &mut RigLoop,
        log: &Logger,
    ) -> bool {
        let mut urgent = false;
        for inbound in inbox.poll(MAX_TAKES_PER_TICK) {
            match inbound {
                Inbound::Message(m) => {
                    let submitted = m.command(rig).and_then(|c| submit(rig, c).map(|()| c));
                    match submitted {
                        Ok(c) => {
                            rig.counters.accepted += 1;
                            log.throttled(
                                &mut self.limits[limit],
                                Severity::Info,
                                &accepted_line(&c),
                            );
                        }
                        Err(e) => urgent |= refuse(rig, log, &e.to_string()),
                    }
                }
                Inbound::Unreadable(reason) => urgent |= refuse(rig, log, &reason),
            }
        }
        urgent
    }

    /// The parameter owner for one set request.
    pub fn live_sets<'a>(
        &'a mut self,
        rig: &'a mut RigLoop,
        params: &'a ParameterServer,
        node: &'a Node,
        log: &'a Logger,
    ) -> LiveSets<'a> {
        LiveSets {
            rig,
            params,
            node,
            log,
            limit: &mut self.limits[3],
            refused: false,
        }
    }
}

/// The node as the owner of its live parameters: the node's settings
/// change here, damper switches go through [`submit`] like `sfd_enable`.
pub struct LiveSets<'a> {
    rig: &'a mut RigLoop,
    params: &'a ParameterServer,
    node: &'a Node,
    log: &'a Logger,
    limit: &'a mut LogLimit,
    /// A damper set was refused (count it like a command's refusal).
    pub refused: bool,
}

/// An accepted live set.
#[derive(Debug, Clone, Copy)]
pub enum LiveApply {
    /// A setting of the node.
    Setting(LiveChange),
    /// A command for the rig.
    Rig(Command),
}

impl LiveApply {
    /// The value set, for the log.
    fn shown(&self) -> String {
        match self {
            LiveApply::Setting(LiveChange::RealTimeFactor(v) | LiveChange::StatusPeriod(v)) => {
                v.to_string()
            }
            LiveApply::Setting(LiveChange::OnBlowUp(a)) => format!("{a:?}").to_lowercase(),
            LiveApply::Setting(LiveChange::Damper(_, on)) => on.to_string(),
            LiveApply::Rig(c) => accepted_line(c),
        }
    }
}

impl ParameterOwner for LiveSets<'_> {
    type Change = LiveApply;

    fn check(&mut self, name: &str, value: &ParameterValue) -> Result<LiveApply, String> {
        match params::live_change(self.rig.live(), name, value)? {
            LiveChange::Damper(position, on) => {
                let supports = &self.rig.sim().rig().config.supports;
                let i = supports
                    .index_of(position.name)
                    .ok_or_else(|| format!("`{name}`: this rig has no damper there"))?;
                let mut wanted = PerSupport::filled(supports.len(), None);
                wanted[i] = Some(on);
                let c = Command::Dampers(wanted);
                // The plant's rules now, so that a set
                // answered successful is one the rig takes.
                c.validate(self.rig.sim()).map_err(|e| {
                    let reason = e.to_string();
                    self.log
                        .warn(&format!("refused: parameter {name}: {reason}"));
                    self.rig.count_refusal(&reason);
                    self.refused = true;
                    reason
                })?;
                Ok(LiveApply::Rig(c))
            }
            other => Ok(LiveApply::Setting(other)),
        }
    }

    fn apply(&mut self, name: &str, change: LiveApply) -> Result<(), String> {
        match change {
            LiveApply::Rig(c) => {
                submit(self.rig, c).map_err(|e| e.to_string())?;
                self.rig.counters.accepted += 1;
            }
            LiveApply::Setting(s) => {
                let live = self.rig.live_mut();
                match s {
                    LiveChange::RealTimeFactor(v) => {
                        live.real_time_factor = v;
                        // The two names of the factor stay equal.
                        let other = if name == params::RTF_ALIAS {
                            params::RTF
                        } else {
                            params::RTF_ALIAS
                        };
                        if let Err(e) =
                            self.params
                                .update(self.node, other, ParameterValue::Double(v))
                        {
                            self.log
                                .warn(&format!("parameter {other} not updated: {e}"));
                        }
                    }
                    LiveChange::StatusPeriod(v) => live.status_period_s = v,
                    LiveChange::OnBlowUp(a) => live.on_blow_up = a,
                    LiveChange::Damper(..) => {}
                }
            }
        }
        let line = format!("parameter {name} = {}", change.shown());
        self.log.throttled(self.limit, Severity::Info, &line);
        Ok(())
    }
}
