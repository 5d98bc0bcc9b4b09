//! Commands from the topics and the live parameter sets, all through the
//! one command type of the model (`rotor_model::command::Command`) and the
//! session's one entry (`RigSession::submit`: validated at once, applied at
//! the top of the next step).
//!
//! Every message on a command topic is the whole wanted state of its kind,
//! so the last command wins: of the valid commands of one topic taken in a
//! tick, only the last is submitted and the others are counted as
//! superseded (as are the ones the inbox found replaced before they could
//! be read, see `ros2_glue::inbox`). Every valid command is thus either
//! applied or counted superseded (`/diagnostics`: `accepted`,
//! `superseded`).
//!
//! A refusal (a rule broken, or a message that cannot be read) leaves the
//! rig unchanged, is counted, logged at WARN with its reason and pushes the
//! `commands` diagnostic out early; past a burst of
//! [`REFUSED_LOG_BURST`] lines per topic, one WARN line per
//! [`REFUSED_LOG_PERIOD`], and the lines held back are counted in the next.
//! Accepted commands are logged at INFO, at most one line per topic and
//! second, so that a peer streaming commands cannot flood the log.

use std::time::Duration;

use ros2_client::{Node, ParameterValue};
use ros2_glue::inbox::{Inbound, Inbox};
use ros2_glue::logging::{LogLimit, Logger};
use ros2_glue::pacing::TimeBase;
use ros2_glue::parameters::{ParameterOwner, ParameterServer};
use ros2_glue::params_file::value_text;
use ros2_glue::ros_args::Severity;
use rotor_model::command::{Command, CommandError};
use rotor_model::config::{DefectLocation, DefectParams};
use rotor_model::MAX_SUPPORTS;

use crate::msgs::{DefectCommand, SfdEnable, SpeedCommand};
use crate::params::{self, LiveChange};
use crate::rig_loop::RigLoop;
use crate::topics::Inboxes;

/// Least wall time between two INFO lines about accepted commands of one
/// topic.
const ACCEPTED_LOG_PERIOD: Duration = Duration::from_secs(1);
/// WARN lines about refusals of one topic let through at once.
pub const REFUSED_LOG_BURST: u32 = 20;
/// Then one WARN line about refusals of one topic per this much time.
pub const REFUSED_LOG_PERIOD: Duration = Duration::from_secs(1);

/// The log limits of one command topic.
struct TopicLog {
    accepted: LogLimit,
    refused: LogLimit,
    /// Superseded since the last INFO line (that line says how many).
    superseded: u64,
}

impl Default for TopicLog {
    fn default() -> Self {
        Self {
            accepted: LogLimit::new(ACCEPTED_LOG_PERIOD),
            refused: LogLimit::with_burst(REFUSED_LOG_BURST, REFUSED_LOG_PERIOD),
            superseded: 0,
        }
    }
}

/// The one path by which a peer changes the rig: every topic command and
/// every damper parameter comes through here.
pub fn submit(rig: &mut RigLoop, command: Command) -> Result<(), CommandError> {
    rig.submit(command)
}

/// What the command side keeps between ticks: the log limits of the three
/// topics and of the live parameter sets.
#[derive(Default)]
pub struct Commands {
    topics: [TopicLog; 3],
    /// The live parameter sets' lines, limited like a topic's.
    sets: TopicLog,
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
                supports: rig.sim().rig().supports().len(),
            });
        }
        Ok(Command::dampers(&self.enabled))
    }
}

impl AsCommand for DefectCommand {
    fn command(&self, rig: &RigLoop) -> Result<Command, CommandError> {
        let location = DefectLocation::from_code(self.location).ok_or_else(|| {
            let codes: Vec<String> = DefectLocation::ALL
                .iter()
                .map(|l| format!("{} ({})", l.code(), l.name()))
                .collect();
            CommandError::Defect {
                message: format!(
                    "defect command: location = {}: must be one of {}",
                    self.location,
                    codes.join(", ")
                ),
            }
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
        Command::Roughness(r) => format!("roughness command: bearing roughness {r} x new"),
    }
}

/// Count and log a refusal; true (the diagnostics should go out early).
#[track_caller]
pub fn refuse(rig: &mut RigLoop, log: &Logger, limit: &mut LogLimit, reason: &str) -> bool {
    log.throttled(limit, Severity::Warn, &format!("refused: {reason}"));
    rig.count_refusal(reason);
    true
}

impl Commands {
    /// Take every command received since the last tick, in topic order;
    /// true when something was refused.
    pub fn take(&mut self, rig: &mut RigLoop, inboxes: &mut Inboxes, log: &Logger) -> bool {
        let [speed, sfd, defect] = &mut self.topics;
        let mut urgent = false;
        urgent |= take_from(&mut inboxes.speed, speed, rig, log);
        urgent |= take_from(&mut inboxes.sfd, sfd, rig, log);
        urgent |= take_from(&mut inboxes.defect, defect, rig, log);
        for line in rig.scenario_refusals() {
            log.warn(&line);
            urgent = true;
        }
        // A flood of refused parameter sets that stopped still says how
        // many lines it held back.
        if self.sets.refused.held() > 0 {
            log.flush_held(
                &mut self.sets.refused,
                Severity::Warn,
                "refused: parameter sets",
            );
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
        let wall_clock = rig.time_base() != TimeBase::Sim;
        LiveSets {
            rig,
            params,
            node,
            log,
            limits: &mut self.sets,
            wall_clock,
            refused: false,
        }
    }
}

/// Judge every message waiting in `inbox` and submit the last valid one
/// (the others are superseded); true when something was refused.
fn take_from<M: AsCommand + serde::de::DeserializeOwned>(
    inbox: &mut Inbox<M>,
    topic_log: &mut TopicLog,
    rig: &mut RigLoop,
    log: &Logger,
) -> bool {
    let mut urgent = false;
    let mut superseded = 0;
    let mut last = None;
    for inbound in inbox.poll() {
        match inbound {
            Inbound::Message(m) => {
                match m
                    .command(rig)
                    .and_then(|c| c.validate(rig.sim()).map(|()| c))
                {
                    Ok(c) => superseded += u64::from(last.replace(c).is_some()),
                    Err(e) => urgent |= refuse(rig, log, &mut topic_log.refused, &e.to_string()),
                }
            }
            Inbound::Unreadable(reason) => {
                urgent |= refuse(rig, log, &mut topic_log.refused, &reason)
            }
            // A command is the whole wanted state: the newest wins, and the
            // older ones it replaced are superseded.
            Inbound::ReplacedByNewer(n) => superseded += n,
        }
    }
    rig.counters.superseded += superseded;
    topic_log.superseded += superseded;
    if let Some(c) = last {
        match submit(rig, c) {
            Ok(()) => {
                rig.counters.accepted += 1;
                let mut line = accepted_line(&c);
                if topic_log.superseded > 0 && topic_log.accepted.ready() {
                    line += &format!(
                        " ({} older command(s) superseded: the last command wins)",
                        std::mem::take(&mut topic_log.superseded)
                    );
                }
                log.throttled(&mut topic_log.accepted, Severity::Info, &line);
            }
            Err(e) => urgent |= refuse(rig, log, &mut topic_log.refused, &e.to_string()),
        }
    }
    if topic_log.refused.held() > 0 {
        let what = format!("refused: {}", inbox.topic());
        log.flush_held(&mut topic_log.refused, Severity::Warn, &what);
    }
    urgent
}

/// The node as the owner of its live parameters: each set is judged and
/// applied by its row of `params::LIVE`; damper switches go through
/// [`submit`] like `sfd_enable`.
pub struct LiveSets<'a> {
    rig: &'a mut RigLoop,
    params: &'a ParameterServer,
    node: &'a Node,
    log: &'a Logger,
    limits: &'a mut TopicLog,
    /// Stamps follow the wall clock (see `params::LIVE`).
    wall_clock: bool,
    /// A set was refused by a rule (counted like a command's refusal).
    pub refused: bool,
}

impl ParameterOwner for LiveSets<'_> {
    type Change = LiveChange;

    fn check(&mut self, name: &str, value: &ParameterValue) -> Result<LiveChange, String> {
        let judge = params::Judge {
            rig: self.rig,
            wall_clock: self.wall_clock,
        };
        params::judge(&judge, name, value).map_err(|reason| {
            let line = format!("parameter {name}: {reason}");
            refuse(self.rig, self.log, &mut self.limits.refused, &line);
            self.refused = true;
            reason
        })
    }

    fn apply(&mut self, name: &str, change: LiveChange) -> Result<(), String> {
        let shown = match change {
            LiveChange::Rig(c) => {
                submit(self.rig, c).map_err(|e| e.to_string())?;
                self.rig.counters.accepted += 1;
                accepted_line(&c)
            }
            setting => {
                setting.apply_to(self.rig.live_mut());
                let value = setting.setting_value();
                // The names of one row hold one value.
                if let Some(v) = &value {
                    for other in params::aliases(name) {
                        update_parameter(self.params, self.node, self.log, other, v.clone());
                    }
                }
                value.as_ref().and_then(value_text).unwrap_or_default()
            }
        };
        let line = format!("parameter {name} = {shown}");
        self.log
            .throttled(&mut self.limits.accepted, Severity::Info, &line);
        Ok(())
    }
}

/// Set a parameter the node shows to `value` (one that follows another or
/// the plant); a failure is logged, never fatal.
pub fn update_parameter(
    params: &ParameterServer,
    node: &Node,
    log: &Logger,
    name: &str,
    value: ParameterValue,
) {
    if let Err(e) = params.update(node, name, value) {
        log.warn(&format!("parameter {name} not updated: {e}"));
    }
}
