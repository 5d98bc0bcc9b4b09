//! The operating regimes of a campaign's jobs beyond a held speed
//! (docs/CAMPAIGNS.md, "Regimes"):
//!
//! - matrix key `speed_change` = c: the job's LP speed ramps linearly over
//!   the whole job from speed·(1 − c) to speed·(1 + c) (c > 0 a run-up,
//!   c < 0 a coast-down, 0 a hold), `speed` (or the rig's initial speed)
//!   being the centre;
//! - top-level `degradation:` (a scenario's `degradation` event without
//!   `snapshot_s`): a run to failure as IMS and FEMTO/PRONOSTIA were made,
//!   one job per snapshot of the life (matrix key `snapshot`, added first,
//!   so it varies slowest), each with the defect and the surfaces'
//!   roughness as they stand then.

use std::fmt::Write as _;

use rotor_scenario::Degradation;

/// The matrix key of a speed change over the job.
pub(crate) const SPEED_CHANGE_KEY: &str = "speed_change";
/// The matrix key of a run to failure's snapshot.
pub(crate) const SNAPSHOT_KEY: &str = "snapshot";
/// The largest |speed_change|: 0.5. Beyond, the ramp's low end nears
/// standstill, where a run-up is no longer one operating regime.
pub(crate) const MAX_SPEED_CHANGE: f64 = 0.5;

/// The speed change of a matrix value, checked.
pub(crate) fn speed_change(value: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(c) if c.is_finite() && c.abs() <= MAX_SPEED_CHANGE => Ok(c),
        _ => Err(format!(
            "matrix.{SPEED_CHANGE_KEY}: `{value}` must be a number from -{MAX_SPEED_CHANGE} to {MAX_SPEED_CHANGE} (MAX_SPEED_CHANGE): the relative change over the job"
        )),
    }
}

/// The scenario text of a job of `duration` s centred on LP speed
/// `centre` (rad/s) with speed change `change` (none: hold), the bearing's
/// surfaces at `roughness` × new from the start (none: as new).
pub(crate) fn job_scenario(
    index: u64,
    duration: f64,
    centre: f64,
    change: Option<f64>,
    roughness: Option<f64>,
) -> String {
    let mut text = format!("description: campaign job {index}\nduration: {duration:?}\n");
    if let Some(r) = roughness.filter(|&r| r != 1.0) {
        let _ = writeln!(text, "events:\n  - {{ at: 0.0, roughness: {r:?} }}");
    }
    if let Some(c) = change.filter(|&c| c != 0.0) {
        let (from, to) = (centre * (1.0 - c), centre * (1.0 + c));
        let _ = write!(
            text,
            "speed:\n  - {{ hold: {from:?}, for: 0.0 }}\n  - {{ ramp: {to:?}, rate: {:?} }}\n",
            (to - from).abs() / duration
        );
    }
    text
}

/// The snapshot index of a matrix value, checked against the life.
pub(crate) fn snapshot(life: &Degradation, value: &str) -> Result<u32, String> {
    value
        .parse::<u32>()
        .ok()
        .filter(|&i| i < life.snapshots)
        .ok_or_else(|| {
            format!(
                "matrix.{SNAPSHOT_KEY}: `{value}` is not a snapshot of the life (0 to {})",
                life.snapshots - 1
            )
        })
}

/// The rig overrides of snapshot `i`: the defect as it stands then.
pub(crate) fn snapshot_overrides(life: &Degradation, i: u32) -> Vec<(String, String)> {
    let s = life.snapshots()[i as usize];
    let mut out = vec![("defect.present".to_string(), s.present.to_string())];
    if s.present {
        out.push(("defect.length".to_string(), format!("{:?}", s.length)));
        out.push(("defect.depth".to_string(), format!("{:?}", s.depth)));
    }
    out
}

/// The surfaces' roughness relative to new at snapshot `i`.
pub(crate) fn snapshot_roughness(life: &Degradation, i: u32) -> f64 {
    life.snapshots()[i as usize].roughness
}

/// The `labels.yaml` lines of snapshot `i` (under `truth:`).
pub(crate) fn life_labels(life: &Degradation, i: u32) -> String {
    let t = life.truth_at(i);
    format!(
        "  life: {{ snapshot: {i}, life_s: {:?}, onset_life_s: {:?}, remaining_useful_life_s: {:?}, roughness: {:?} }}\n",
        t.life_s, t.onset_life_s, t.remaining_useful_life_s, t.roughness
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_model::command::{Command, Ramp};
    use rotor_scenario::{Planned, Scenario};

    #[test]
    fn a_speed_change_ramps_over_the_whole_job_through_its_centre() {
        // 700 rad/s ± 15 % over 4 s: 595 → 805 at 52.5 rad/s².
        let text = job_scenario(3, 4.0, 700.0, Some(0.15), None);
        let s = Scenario::from_yaml_str(&text, "job").unwrap();
        let config = rotor_model::config::RigConfig::preset("defect", &[]).unwrap();
        let speeds = |text: &str| -> Vec<(f64, f64, f64)> {
            let s = Scenario::from_yaml_str(text, "job").unwrap();
            s.plan(&config, 700.0)
                .unwrap()
                .iter()
                .filter_map(|c| match c.command {
                    Planned::Command(Command::Speed {
                        target_lp_speed,
                        ramp,
                        ..
                    }) => Some((
                        c.time,
                        target_lp_speed,
                        match ramp {
                            Ramp::Rate(r) => r,
                            Ramp::Step => 0.0,
                        },
                    )),
                    _ => None,
                })
                .collect()
        };
        let close = |a: (f64, f64, f64), b: (f64, f64, f64)| {
            (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9 && (a.2 - b.2).abs() < 1e-9
        };
        let up = speeds(&text);
        assert!(
            close(up[0], (0.0, 595.0, 0.0)) && close(up[1], (0.0, 805.0, 52.5)),
            "{up:?}"
        );
        assert!(s.duration == 4.0);
        // A coast-down the other way; no change, no segment.
        let down = speeds(&job_scenario(3, 4.0, 700.0, Some(-0.15), None));
        assert!(
            close(down[0], (0.0, 805.0, 0.0)) && close(down[1], (0.0, 595.0, 52.5)),
            "{down:?}"
        );
        assert!(speeds(&job_scenario(3, 4.0, 700.0, Some(0.0), None)).is_empty());
        assert!(speed_change("0.6").is_err() && speed_change("x").is_err());
        assert_eq!(speed_change("-0.15"), Ok(-0.15));
    }
}
