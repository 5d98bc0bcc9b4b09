//! Planning: a scenario checked against the rig it will run on, as the
//! commands it gives in time order.

use crate::parse::{finite_non_negative, Errors};
use crate::{
    Action, DefectGrowth, Degradation, Planned, Scenario, ScenarioError, SpeedSegment, TimedCommand,
};
use rotor_model::command::{Command, Ramp};
use rotor_model::config::{DefectParams, RigConfig};
use std::f64::consts::TAU;

impl Scenario {
    /// Check the scenario against the rig it will run on, with the LP rotor
    /// at `config.drive.initial_lp_speed` when it starts: the commands it
    /// will give, in time order (times from the scenario's start).
    pub fn check(&self, config: &RigConfig) -> Result<Vec<TimedCommand>, ScenarioError> {
        self.plan(config, config.drive.initial_lp_speed)
    }

    /// [`Self::check`] for a start at LP speed `start_speed` (rad/s).
    pub fn plan(
        &self,
        config: &RigConfig,
        start_speed: f64,
    ) -> Result<Vec<TimedCommand>, ScenarioError> {
        let errors = Errors { file: &self.source };
        let mut commands = Vec::new();

        let (mut t, mut speed) = (0.0, start_speed);
        for (i, seg) in self.speed.iter().enumerate() {
            let n = i + 1;
            // A hold or a ramp: its ramp, the speed it reaches, its ratio,
            // its name and how long it lasts; a dwell commands nothing.
            let step = match seg.kind {
                SpeedSegment::Hold {
                    speed: s,
                    duration,
                    ratio,
                } => Some((Ramp::Step, s, ratio, "hold", duration)),
                SpeedSegment::Ramp {
                    target,
                    rate,
                    ratio,
                } => Some((
                    Ramp::Rate(rate),
                    target,
                    ratio,
                    "ramp",
                    (target - speed).abs() / rate,
                )),
                SpeedSegment::Dwell { duration } => {
                    t += duration;
                    None
                }
            };
            if let Some((ramp, target, ratio, kind, lasts)) = step {
                let command = Command::Speed {
                    target_lp_speed: target,
                    ramp,
                    speed_ratio: ratio,
                };
                command.check(config).map_err(|e| {
                    errors.invalid(seg.line, format!("speed segment {n} (`{kind}`): {e}"))
                })?;
                commands.push(TimedCommand {
                    time: t,
                    command: Planned::Command(command),
                    line: seg.line,
                });
                t += lasts;
                speed = target;
            }
            if t > self.duration * (1.0 + 1e-12) {
                return Err(errors.invalid(
                    seg.line,
                    format!(
                        "speed segment {n} ends at {t} s, after the end of the scenario (`duration` = {} s, line {})",
                        self.duration, self.duration_line
                    ),
                ));
            }
        }

        let mut track = DefectTrack {
            params: config.defect,
            growth: None,
        };
        // A degradation's snapshots own the defect until they end.
        let mut degradation_until: Option<f64> = None;
        for (i, e) in self.events.iter().enumerate() {
            let n = i + 1;
            if let Some(until) = degradation_until.filter(|&u| e.at < u) {
                return Err(errors.invalid(
                    e.line,
                    format!(
                        "event {n} at {} s falls inside the degradation that plays until {until} s",
                        e.at
                    ),
                ));
            }
            let command = match e.action {
                Action::Sfd(s) => {
                    let wanted = s.by_support(&config.supports).map_err(|name| {
                        errors.invalid(e.line, format!("event {n}: no damper `{name}` on this rig"))
                    })?;
                    Planned::Command(Command::Dampers(wanted))
                }
                Action::Defect(d) => {
                    let mut p = track.at(e.at);
                    p.present = d.present;
                    p.depth = d.depth.unwrap_or(p.depth);
                    p.length = d.length.unwrap_or(p.length);
                    p.initial_angle = d.initial_angle.unwrap_or(p.initial_angle);
                    p.location = d.location.unwrap_or(p.location);
                    Command::Defect(p)
                        .check(config)
                        .map_err(|err| errors.invalid(e.line, format!("event {n}: {err}")))?;
                    track = DefectTrack {
                        params: p,
                        growth: None,
                    };
                    Planned::Command(Command::Defect(p))
                }
                Action::DefectGrowth(g) => {
                    let now = track.at(e.at);
                    if !now.present {
                        return Err(errors.invalid(
                            e.line,
                            format!(
                                "event {n}: `defect_growth` at {} s, but no defect is present then",
                                e.at
                            ),
                        ));
                    }
                    let circumference = TAU * now.location.surface_radius(&config.bearing);
                    check_growth(&g, &now, circumference)
                        .map_err(|reason| errors.invalid(e.line, format!("event {n}: {reason}")))?;
                    // The grown defect obeys the rules of its surface.
                    let grown = DefectParams {
                        depth: g.until_depth.unwrap_or(now.depth),
                        length: g.until_length.unwrap_or(now.length),
                        ..now
                    };
                    Command::Defect(grown)
                        .check(config)
                        .map_err(|err| errors.invalid(e.line, format!("event {n}: {err}")))?;
                    track = DefectTrack {
                        params: now,
                        growth: Some((e.at, g)),
                    };
                    Planned::DefectGrowth(g)
                }
                Action::Roughness(r) => {
                    let command = Command::Roughness(r);
                    command
                        .check(config)
                        .map_err(|err| errors.invalid(e.line, format!("event {n}: {err}")))?;
                    Planned::Command(command)
                }
                Action::Degradation(life) => {
                    let invalid =
                        |reason: String| errors.invalid(e.line, format!("event {n}: {reason}"));
                    if degradation_until.is_some() {
                        return Err(invalid("a scenario plays one degradation".into()));
                    }
                    let base = track.at(e.at);
                    let (snapshots, end) =
                        degradation_snapshots(&life, e.at, base, config).map_err(invalid)?;
                    if end > self.duration * (1.0 + 1e-12) {
                        return Err(invalid(format!(
                            "the degradation's {} snapshots of {} s end at {end} s, after the end of the scenario (`duration` = {} s)",
                            life.snapshots, life.snapshot_s, self.duration
                        )));
                    }
                    degradation_until = Some(end);
                    // The surfaces' roughness where it changes (from new).
                    let mut roughness = 1.0;
                    for &(time, _, r) in &snapshots {
                        if r != roughness {
                            roughness = r;
                            commands.push(TimedCommand {
                                time,
                                command: Planned::Command(Command::Roughness(r)),
                                line: e.line,
                            });
                        }
                    }
                    let mut timed = snapshots.into_iter().map(|(time, p, _)| TimedCommand {
                        time,
                        command: Planned::Command(Command::Defect(p)),
                        line: e.line,
                    });
                    // The first is the event's own; the rest follow it.
                    let first = timed.next().map(|t| t.command);
                    for t in timed {
                        if let Planned::Command(Command::Defect(p)) = t.command {
                            track = DefectTrack {
                                params: p,
                                growth: None,
                            };
                        }
                        commands.push(t);
                    }
                    match first {
                        Some(c) => c,
                        None => continue,
                    }
                }
            };
            commands.push(TimedCommand {
                time: e.at,
                command,
                line: e.line,
            });
        }
        // Stable: speed commands first among equal times, then events in
        // file order.
        commands.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(commands)
    }
}

/// The defect of each snapshot of a degradation that starts at `at` on
/// the defect `base` (its place and edge; the snapshots set presence,
/// length and depth) with the surfaces' roughness then, each at its
/// snapshot's start, and when the last ends.
#[allow(clippy::type_complexity)]
fn degradation_snapshots(
    life: &Degradation,
    at: f64,
    base: DefectParams,
    config: &RigConfig,
) -> Result<(Vec<(f64, DefectParams, f64)>, f64), String> {
    life.check()?;
    if life.snapshot_s <= 0.0 {
        return Err(
            "a scenario's degradation needs `snapshot_s` > 0 (seconds each snapshot plays)".into(),
        );
    }
    let mut out = Vec::new();
    for (i, s) in life.snapshots().iter().enumerate() {
        let p = DefectParams {
            present: s.present,
            length: if s.present { s.length } else { base.length },
            depth: if s.present { s.depth } else { base.depth },
            ..base
        };
        Command::Defect(p)
            .check(config)
            .map_err(|err| format!("snapshot {i}: {err}"))?;
        out.push((at + i as f64 * life.snapshot_s, p, s.roughness));
    }
    Ok((out, at + f64::from(life.snapshots) * life.snapshot_s))
}

fn check_growth(g: &DefectGrowth, now: &DefectParams, circumference: f64) -> Result<(), String> {
    for (name, rate) in [("depth_rate", g.depth_rate), ("length_rate", g.length_rate)] {
        if !finite_non_negative(rate) {
            return Err(format!("`{name}` = {rate} m/s must be finite and >= 0"));
        }
    }
    if g.depth_rate == 0.0 && g.length_rate == 0.0 {
        return Err("`defect_growth` needs a positive `depth_rate` or `length_rate`".into());
    }
    if g.depth_rate > 0.0 {
        match g.until_depth {
            Some(u) if u.is_finite() && u > now.depth => {}
            Some(u) => {
                return Err(format!(
                    "`until_depth` = {u} m must be finite and deeper than the depth then ({} m)",
                    now.depth
                ))
            }
            None => return Err("`depth_rate` needs an `until_depth`".into()),
        }
    }
    if g.length_rate > 0.0 {
        match g.until_length {
            Some(u) if u.is_finite() && u > now.length && u < circumference => {}
            Some(u) => {
                return Err(format!(
                    "`until_length` = {u} m must be longer than the length then ({} m) and shorter than the circumference of the surface that carries it, {circumference} m",
                    now.length
                ))
            }
            None => return Err("`length_rate` needs an `until_length`".into()),
        }
    }
    Ok(())
}

/// The defect as the script leaves it, for checking later events.
struct DefectTrack {
    params: DefectParams,
    growth: Option<(f64, DefectGrowth)>,
}

impl DefectTrack {
    fn at(&self, t: f64) -> DefectParams {
        let mut p = self.params;
        if let Some((t0, g)) = self.growth {
            let (depth, length) = grown(&g, p.depth, p.length, t - t0);
            p.depth = depth;
            p.length = length;
        }
        p
    }
}

/// Depth and length `elapsed` seconds into growth `g` from `depth`, `length`.
pub(crate) fn grown(g: &DefectGrowth, depth: f64, length: f64, elapsed: f64) -> (f64, f64) {
    let grow = |v: f64, rate: f64, until: Option<f64>| {
        if rate > 0.0 {
            (v + rate * elapsed.max(0.0)).min(until.unwrap_or(v))
        } else {
            v
        }
    };
    (
        grow(depth, g.depth_rate, g.until_depth),
        grow(length, g.length_rate, g.until_length),
    )
}
