//! Counters of the loop and the `/diagnostics` array built from them
//! (diagnostic_msgs conventions: one status per concern, key/value pairs).

use crate::msgs::Time;
use ros2_client::WriteError;
use rotor_measurement::SensorSet;
use rotor_model::PerSupport;

use crate::msgs::{DiagnosticArray, DiagnosticStatus, Header, KeyValue};

/// What the loop counts.
#[derive(Debug, Clone, Default)]
pub struct Counters {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that started more than one period late (the model slower
    /// than asked), including ticks dropped after a long stall.
    pub overruns: u64,
    /// Commands accepted.
    pub accepted: u64,
    /// Valid commands replaced by a newer one of the same kind before
    /// they were applied (the last command wins).
    pub superseded: u64,
    /// Commands refused.
    pub refused: u64,
    /// Reason of the last refusal.
    pub last_refusal: Option<String>,
    /// Numerical blow-ups.
    pub blow_ups: u64,
    /// Resets after a blow-up.
    pub resets: u64,
    /// The last numerical error.
    pub last_error: Option<String>,
    /// Holding after a blow-up (no longer advancing).
    pub holding: bool,
    /// Blocks published per sensor set, in the order of
    /// `rotor_measurement::SensorSet::ALL`.
    pub blocks: [u64; SensorSet::ALL.len()],
    /// State messages published.
    pub states: u64,
    /// Messages that could not be published (window full or error).
    pub publish_failures: u64,
    /// The last publish failure.
    pub last_publish_failure: Option<String>,
    /// Largest |displacement| seen in the last period, m.
    pub max_abs_displacement: f64,
    /// Wall time spent publishing blocks (serialization and DDS), s.
    pub publish_wall_s: f64,
}

/// Counter values at the previous diagnostics publication, for "in the
/// last period" levels.
#[derive(Debug, Clone, Copy, Default)]
pub struct Marks {
    overruns: u64,
    refused: u64,
    blow_ups: u64,
    publish_failures: u64,
    wall_contacts: PerSupport<u64>,
}

/// Values the loop knows besides the counters.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Node's fully qualified name (hardware id).
    pub node: String,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Asked real-time factor.
    pub rtf_asked: f64,
    /// Measured real-time factor over the last period.
    pub rtf_measured: f64,
    /// "wall" or "sim".
    pub time_base: &'static str,
    /// Steps taken by the current simulation.
    pub steps: u64,
    /// The dampers, in support order.
    pub dampers: DamperSnapshot,
    /// The LP and HP disc amplitudes over the last period, m.
    pub amplitudes: Option<(f64, f64)>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per block.
    pub block_size: u32,
    /// on_blow_up setting.
    pub on_blow_up: &'static str,
}

/// The dampers' side of a [`Snapshot`], in support order.
#[derive(Debug, Clone, Copy, Default)]
pub struct DamperSnapshot {
    /// The support positions' names (the keys' prefixes).
    pub names: PerSupport<&'static str>,
    /// Switched on.
    pub on: PerSupport<bool>,
    /// Each journal's largest eccentricity ratio e/cl over the last period.
    pub peak_eccentricity: PerSupport<f64>,
    /// Steps that ended with the journal against its wall, this simulation.
    pub wall_contacts: PerSupport<u64>,
    /// Steps the film or wall made stiff enough for sub-steps, this simulation.
    pub substepped_steps: u64,
}

/// A short description of a publish failure (never the message itself).
pub fn write_failure<D>(topic: &str, e: &WriteError<D>) -> String {
    let what = match e {
        WriteError::WouldBlock { .. } => "reader window full, dropped".to_string(),
        WriteError::Serialization { reason, .. } => format!("serialization: {reason}"),
        WriteError::Poisoned { reason, .. } => format!("poisoned: {reason}"),
        WriteError::Io(io) => format!("I/O: {io}"),
        WriteError::Internal { reason } => format!("internal: {reason}"),
        WriteError::Middleware { reason, .. } => format!("middleware: {reason}"),
        #[allow(unreachable_patterns)]
        _ => "unknown".to_string(),
    };
    format!("{topic}: {what}")
}

fn status(
    level: u8,
    name: &str,
    message: String,
    hw: &str,
    values: Vec<KeyValue>,
) -> DiagnosticStatus {
    DiagnosticStatus {
        level,
        name: name.to_string(),
        message,
        hardware_id: hw.to_string(),
        values,
    }
}

/// The diagnostics array, levels judged since `marks` (updated).
pub fn build(c: &Counters, s: &Snapshot, marks: &mut Marks, stamp: Time) -> DiagnosticArray {
    let hw = s.node.as_str();
    let prefix = s.node.trim_start_matches('/').replace('/', ": ");
    let new_overruns = c.overruns - marks.overruns;
    let new_refused = c.refused - marks.refused;
    let new_blowups = c.blow_ups - marks.blow_ups;
    let new_failures = c.publish_failures - marks.publish_failures;
    let d = &s.dampers;
    // A reset starts the simulation's counts again from 0.
    let new_contacts = PerSupport::from_fn(d.wall_contacts.len(), |i| {
        let now = d.wall_contacts[i];
        let mark = marks.wall_contacts.get(i).copied().unwrap_or(0);
        if now >= mark {
            now - mark
        } else {
            now
        }
    });
    *marks = Marks {
        overruns: c.overruns,
        refused: c.refused,
        blow_ups: c.blow_ups,
        publish_failures: c.publish_failures,
        wall_contacts: d.wall_contacts,
    };

    let (level, message) = if new_overruns > 0 {
        (
            DiagnosticStatus::WARN,
            format!("{new_overruns} overrun(s) in the last period: the model is slower than asked"),
        )
    } else {
        (DiagnosticStatus::OK, "on time".to_string())
    };
    let timing = status(
        level,
        &format!("{prefix}: timing"),
        message,
        hw,
        vec![
            KeyValue::new("real_time_factor", format!("{:.3}", s.rtf_measured)),
            KeyValue::new("real_time_factor_asked", s.rtf_asked),
            KeyValue::new("overruns", c.overruns),
            KeyValue::new("overruns_last_period", new_overruns),
            KeyValue::new("ticks", c.ticks),
            KeyValue::new("sim_time_s", format!("{:.6}", s.sim_time_s)),
            KeyValue::new("time_base", s.time_base),
        ],
    );

    let (level, message) = if new_refused > 0 {
        (
            DiagnosticStatus::WARN,
            format!(
                "{new_refused} command(s) refused: {}",
                c.last_refusal.as_deref().unwrap_or("")
            ),
        )
    } else {
        (
            DiagnosticStatus::OK,
            "no refused command in the last period".into(),
        )
    };
    let commands = status(
        level,
        &format!("{prefix}: commands"),
        message,
        hw,
        vec![
            KeyValue::new("accepted", c.accepted),
            KeyValue::new("superseded", c.superseded),
            KeyValue::new("refused", c.refused),
            KeyValue::new("refused_last_period", new_refused),
            KeyValue::new("last_refusal", c.last_refusal.as_deref().unwrap_or("")),
        ],
    );

    let (level, message) = if c.holding {
        (
            DiagnosticStatus::ERROR,
            format!(
                "holding after a numerical blow-up: {}",
                c.last_error.as_deref().unwrap_or("")
            ),
        )
    } else if new_blowups > 0 {
        (
            DiagnosticStatus::ERROR,
            format!(
                "numerical blow-up, simulation reset: {}",
                c.last_error.as_deref().unwrap_or("")
            ),
        )
    } else {
        (DiagnosticStatus::OK, "state finite and bounded".into())
    };
    let (amp_lp, amp_hp) = s
        .amplitudes
        .map(|(a, b)| (format!("{a:.4e}"), format!("{b:.4e}")))
        .unwrap_or_default();
    let numerics = status(
        level,
        &format!("{prefix}: numerics"),
        message,
        hw,
        vec![
            KeyValue::new("blow_ups", c.blow_ups),
            KeyValue::new("resets", c.resets),
            KeyValue::new("on_blow_up", s.on_blow_up),
            KeyValue::new("last_error", c.last_error.as_deref().unwrap_or("")),
            KeyValue::new("steps", s.steps),
            KeyValue::new("damper_wall_contacts", d.wall_contacts.iter().sum::<u64>()),
            KeyValue::new("substepped_steps", d.substepped_steps),
            KeyValue::new(
                "max_abs_displacement_m",
                format!("{:.4e}", c.max_abs_displacement),
            ),
            KeyValue::new("amplitude_lp_m", amp_lp),
            KeyValue::new("amplitude_hp_m", amp_hp),
        ],
    );

    let touching: Vec<String> = (0..new_contacts.len())
        .filter(|&i| new_contacts[i] > 0)
        .map(|i| format!("{} ({} steps)", d.names[i], new_contacts[i]))
        .collect();
    let (level, message) = if touching.is_empty() {
        (DiagnosticStatus::OK, "no journal at its wall".to_string())
    } else {
        (
            DiagnosticStatus::WARN,
            format!(
                "journal against its damper wall in the last period: {}",
                touching.join(", ")
            ),
        )
    };
    let mut values = Vec::new();
    for (i, key) in d.names.iter().enumerate() {
        values.push(KeyValue::new(&format!("{key}_enabled"), d.on[i]));
        values.push(KeyValue::new(
            &format!("{key}_max_eccentricity"),
            format!("{:.4}", d.peak_eccentricity[i]),
        ));
        values.push(KeyValue::new(
            &format!("{key}_wall_contacts"),
            d.wall_contacts[i],
        ));
        values.push(KeyValue::new(
            &format!("{key}_wall_contacts_last_period"),
            new_contacts[i],
        ));
    }
    let dampers = status(level, &format!("{prefix}: dampers"), message, hw, values);

    let (level, message) = if new_failures > 0 {
        (
            DiagnosticStatus::WARN,
            format!(
                "{new_failures} message(s) not published: {}",
                c.last_publish_failure.as_deref().unwrap_or("")
            ),
        )
    } else {
        (DiagnosticStatus::OK, "publishing".into())
    };
    let streams = status(
        level,
        &format!("{prefix}: streams"),
        message,
        hw,
        [
            KeyValue::new("sample_rate_hz", s.sample_rate_hz),
            KeyValue::new("block_size", s.block_size),
        ]
        .into_iter()
        .chain(
            SensorSet::ALL
                .iter()
                .zip(c.blocks)
                .map(|(set, n)| KeyValue::new(&format!("{}_blocks", set.name), n)),
        )
        .chain([
            KeyValue::new("state_messages", c.states),
            KeyValue::new("publish_failures", c.publish_failures),
        ])
        .collect(),
    );

    DiagnosticArray {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        status: vec![timing, commands, numerics, dampers, streams],
    }
}
