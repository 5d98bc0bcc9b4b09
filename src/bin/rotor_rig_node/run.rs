//! The node: context, parameters, topics, and the timer loop.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use ros2_client::{NodeName, NodeOptions, ParameterValue};
use rotor_rig::config::RigConfig;
use tokio::sync::mpsc;
use tokio::time::{interval, MissedTickBehavior};

use crate::logging::Logger;
use crate::params;
use crate::rig_loop::{RateMeter, RigLoop, TickOutcome, TimeBase};
use crate::ros_args::RosArgs;
use crate::ros_env::DiscoveryConfig;
use crate::topics;
use crate::Options;

/// A tick that starts later than this is a stall: the ticks missed are
/// counted as overruns and dropped instead of being caught up in a burst.
const MAX_CATCH_UP: Duration = Duration::from_millis(500);
/// Diagnostics period (wall time).
const DIAGNOSTICS_PERIOD: Duration = Duration::from_secs(1);
/// Least wall time between /clock messages when running free.
const CLOCK_MIN_PERIOD: Duration = Duration::from_millis(10);
/// Least wall time between two out-of-period diagnostics (refusals, blow-ups).
const URGENT_MIN_PERIOD: Duration = Duration::from_millis(100);

/// What can stop the node from starting.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// Discovery environment.
    #[error(transparent)]
    Env(#[from] crate::ros_env::EnvError),
    /// Node creation.
    #[error("cannot create node {name}: {reason}")]
    Node {
        /// Fully qualified name.
        name: String,
        /// Why.
        reason: String,
    },
    /// Topics.
    #[error(transparent)]
    Topic(#[from] topics::TopicError),
    /// Acquisition set-up.
    #[error(transparent)]
    Acquisition(#[from] rotor_rig::acquisition::AcquisitionError),
    /// Session set-up (acquisition, scenario).
    #[error(transparent)]
    Session(#[from] rotor_rig::session::SessionError),
    /// A period or limit that is not a usable duration.
    #[error("{what} = {value} s is not a usable duration: {reason}")]
    Duration {
        /// The option or parameter.
        what: &'static str,
        /// Its value, s.
        value: f64,
        /// Why.
        reason: String,
    },
}

/// A duration of `value` seconds, or why not (negative, not finite, too
/// large): never a panic, whatever a peer or the command line asked for.
fn duration(what: &'static str, value: f64) -> Result<Duration, NodeError> {
    Duration::try_from_secs_f64(value).map_err(|e| NodeError::Duration {
        what,
        value,
        reason: e.to_string(),
    })
}

/// `d` if it is not zero (a zero period panics tokio's interval).
fn positive(d: Duration) -> Result<Duration, NodeError> {
    if d.is_zero() {
        Err(NodeError::Duration {
            what: "node.status_period_s",
            value: 0.0,
            reason: "must be > 0".into(),
        })
    } else {
        Ok(d)
    }
}

/// Most simulated time advanced in one synchronous call; a tick asking for
/// more (a large real_time_factor) runs in such chunks, yielding between.
const MAX_CHUNK_S: f64 = 1.0;

/// Advance `steps` in chunks of at most [`MAX_CHUNK_S`] of simulated time,
/// yielding to the runtime between chunks; stops early on a blow-up or a
/// hold. `clock`: publish /clock after the last chunk.
async fn advance_chunked(
    rig: &mut RigLoop,
    steps: u64,
    clock: bool,
    pubs: &topics::Publishers,
    log: &Logger,
    outcome: &mut TickOutcome,
) {
    let chunk = rig.steps_in(MAX_CHUNK_S);
    let mut left = steps;
    loop {
        let k = left.min(chunk);
        left -= k;
        let blow_ups = rig.counters.blow_ups;
        rig.advance(k, clock && left == 0, pubs, log, outcome);
        if left == 0 || rig.holding() || rig.counters.blow_ups != blow_ups {
            return;
        }
        tokio::task::yield_now().await;
    }
}

/// What the parameter validator sees of the running node.
struct Shared {
    config: RigConfig,
    preset: String,
}

impl Shared {
    fn current(&self, name: &str) -> Option<ParameterValue> {
        params::declared(&self.config, &self.preset)
            .into_iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v)
    }
}

/// Run the node until SIGINT/SIGTERM or the `--duration-s` /
/// `--sim-duration-s` limits.
pub async fn run(
    startup: params::Startup,
    ros: RosArgs,
    name: String,
    ns: String,
    opts: Options,
    mut log: Logger,
) -> Result<(), NodeError> {
    let fq_name = if ns == "/" {
        format!("/{name}")
    } else {
        format!("{ns}/{name}")
    };
    // Command-line durations: refused before anything starts.
    let wall_duration = opts
        .duration_s
        .map(|d| duration("--duration-s", d))
        .transpose()?;
    let wait = opts
        .wait_for_subscribers_s
        .map(|d| duration("--wait-for-subscribers", d))
        .transpose()?;
    let disc = DiscoveryConfig::from_env()?;
    // Declared first, dropped last (after the node and its endpoints).
    let context = disc.build_context()?;

    // ---- parameters: every configuration value, validated by the library
    let shared = Arc::new(Mutex::new(Shared {
        config: startup.config.clone(),
        preset: startup.preset.clone(),
    }));
    let running = Arc::new(AtomicBool::new(false));
    let (param_tx, mut param_rx) = mpsc::unbounded_channel::<(String, ParameterValue)>();
    let mut options = NodeOptions::new()
        .enable_rosout(ros.rosout_logs)
        .start_parameter_services(true);
    for (k, v) in params::declared(&startup.config, &startup.preset) {
        options = options.declare_parameter(&k, v);
    }
    options = options.declare_parameter(
        params::SCENARIO,
        ParameterValue::String(
            startup
                .scenario
                .as_ref()
                .map(|(n, _)| n.clone())
                .unwrap_or_default(),
        ),
    );
    let (v_shared, v_running) = (Arc::clone(&shared), Arc::clone(&running));
    let options = options
        .parameter_validator(Box::new(move |name, value| {
            if !v_running.load(Ordering::SeqCst) {
                return Ok(()); // the declarations themselves
            }
            let s = v_shared
                .lock()
                .map_err(|_| "parameter state unavailable".to_string())?;
            if s.current(name).as_ref() == Some(value) {
                return Ok(()); // unchanged: nothing to do
            }
            params::with_change(&s.config, name, value).map(|_| ())
        }))
        .parameter_set_action(Box::new(move |name, value| {
            // The loop applies it at its next tick.
            let _ = param_tx.send((name.to_string(), value.clone()));
            Ok(())
        }));
    let node_name = NodeName::new(&ns, &name).map_err(|e| NodeError::Node {
        name: fq_name.clone(),
        reason: e.to_string(),
    })?;
    let mut node = context
        .new_node(node_name, options)
        .map_err(|e| NodeError::Node {
            name: fq_name.clone(),
            reason: format!("{e:?}"),
        })?;
    if let Some(b) = startup.use_sim_time {
        if let Err(e) = node.set_parameter("use_sim_time", ParameterValue::Boolean(b)) {
            log.warn(&format!("use_sim_time: {e}"));
        }
    }
    log.attach(node.logging_handle());

    let config = startup.config.clone();
    let time_base = if config.node.real_time_factor == 1.0 {
        TimeBase::Wall {
            start_ns: i128::from(Time::now().to_nanos()),
        }
    } else {
        TimeBase::Sim
    };
    let (pubs, subs, names) =
        topics::create(&mut node, &ros, &name, &ns, time_base == TimeBase::Sim)?;
    let spinner = node.spinner().map_err(|e| NodeError::Node {
        name: fq_name.clone(),
        reason: format!("spinner: {e:?}"),
    })?;
    tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            eprintln!("rotor_rig_node: spinner ended: {e:?}");
        }
    });
    running.store(true, Ordering::SeqCst);

    let mut rig = RigLoop::new(
        config,
        startup.scenario.as_ref().map(|(_, s)| s),
        time_base,
        &fq_name,
    )?;
    if let Some((name, sc)) = &startup.scenario {
        log.info(&format!(
            "running scenario {name} ({} s of simulated time) from the start",
            sc.duration
        ));
    }
    for w in &startup.warnings {
        log.warn(w);
    }
    for w in &ros.ignored {
        log.warn(&format!("--ros-args {w}: accepted, has no effect here"));
    }
    let c = rig.config();
    log.info(&format!(
        "{fq_name} up: preset {}, defect {}, SFDs {:?}, LP {} rad/s, {} Hz in blocks of {}, \
         real_time_factor {} (time base: {}), domain {} discovery {:?}",
        startup.preset,
        if c.defect.present {
            "present"
        } else {
            "absent"
        },
        rig.dampers_on(),
        c.drive.initial_lp_speed,
        c.acquisition.sample_rate_hz,
        c.acquisition.block_size,
        c.node.real_time_factor,
        time_base.name(),
        disc.domain_id,
        disc.range
    ));
    for (role, topic, ty) in &names.list {
        log.log(
            crate::ros_args::Severity::Debug,
            &format!("{role} {topic} [{ty}]"),
        );
    }
    println!("READY {fq_name}");
    if let Some(limit) = opts.wait_for_subscribers_s {
        // A recording from the first message on (tests, datasets).
        let until =
            Instant::now()
                .checked_add(wait.unwrap_or_default())
                .ok_or(NodeError::Duration {
                    what: "--wait-for-subscribers",
                    value: limit,
                    reason: "too far in the future".into(),
                })?;
        loop {
            let counts = [
                pubs.displacement.get_subscription_count(&node),
                pubs.acceleration.get_subscription_count(&node),
                pubs.state.get_subscription_count(&node),
                pubs.clock
                    .as_ref()
                    .map_or(1, |c| c.get_subscription_count(&node)),
            ];
            if counts.iter().all(|&n| n > 0) {
                log.info("--wait-for-subscribers: every data topic has a subscriber");
                break;
            }
            if Instant::now() >= until {
                log.warn(&format!(
                    "--wait-for-subscribers: gave up after {limit} s (subscribers {counts:?})"
                ));
                break;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    // ---- timers
    let tick_period = duration("node.tick_period_s", rig.config().node.tick_period_s)?;
    if tick_period.is_zero() {
        return Err(NodeError::Duration {
            what: "node.tick_period_s",
            value: 0.0,
            reason: "must be > 0".into(),
        });
    }
    let mut ticker = interval(tick_period);
    ticker.set_missed_tick_behavior(MissedTickBehavior::Burst);
    let mut diag_timer = interval(DIAGNOSTICS_PERIOD);
    diag_timer.set_missed_tick_behavior(MissedTickBehavior::Skip);
    let mut status_period = rig.config().node.status_period_s;
    let mut status_timer = interval(positive(duration("node.status_period_s", status_period)?)?);
    status_timer.set_missed_tick_behavior(MissedTickBehavior::Skip);
    status_timer.tick().await; // the first tick is immediate: skip it
    let mut sigterm =
        tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
    let sigterm_fut = async move {
        match sigterm.as_mut() {
            Some(s) => {
                s.recv().await;
            }
            None => std::future::pending::<()>().await,
        }
    };
    tokio::pin!(sigterm_fut);
    let ctrl_c = tokio::signal::ctrl_c();
    tokio::pin!(ctrl_c);
    let wall_limit = async {
        match wall_duration {
            // A sleep too long for the timer wheel is clamped by tokio.
            Some(d) => tokio::time::sleep(d).await,
            None => std::future::pending::<()>().await,
        }
    };
    tokio::pin!(wall_limit);

    let started = Instant::now();
    let mut diag_meter = RateMeter::new(0);
    let mut status_meter = RateMeter::new(0);
    let mut last_clock = Instant::now() - CLOCK_MIN_PERIOD;
    let mut urgent = false;
    let mut was_free = false;
    let mut echoes: Vec<(String, ParameterValue)> = Vec::new();
    let mut pending_urgent = false;
    let mut last_diag = Instant::now();

    loop {
        let free = rig.rtf() == 0.0 && !rig.holding();
        if was_free && !free {
            // Back on the timer after running free: start its schedule now,
            // rather than counting the time spent free as missed ticks.
            ticker.reset();
        }
        was_free = free;
        let mut outcome = TickOutcome::default();
        tokio::select! {
            biased;
            _ = &mut ctrl_c => { log.info("SIGINT: shutting down"); break; }
            _ = &mut sigterm_fut => { log.info("SIGTERM: shutting down"); break; }
            _ = &mut wall_limit => { log.info("--duration-s reached"); break; }
            _ = diag_timer.tick() => {
                rig.rtf_measured = diag_meter.take(rig.sim_nanos());
                urgent = true;
            }
            _ = status_timer.tick() => {
                let rtf = status_meter.take(rig.sim_nanos());
                print_status(&mut rig, rtf);
            }
            scheduled = ticker.tick(), if !free => {
                let late = Instant::now().saturating_duration_since(scheduled.into_std());
                if late > tick_period {
                    rig.counters.overruns += 1;
                }
                if late > MAX_CATCH_UP {
                    // A stall: drop the backlog (counted), do not burst.
                    let dropped = (late.as_secs_f64() / tick_period.as_secs_f64()) as u64;
                    rig.counters.overruns += dropped;
                    ticker.reset();
                }
                drain_params(&mut param_rx, &mut echoes, &mut rig, &log, &mut outcome);
                rig.counters.ticks += 1;
                rig.take_commands(&subs, &log, &mut outcome);
                let steps = rig.steps_for(rig.rtf() * tick_period.as_secs_f64());
                advance_chunked(&mut rig, steps, true, &pubs, &log, &mut outcome).await;
            }
            _ = std::future::ready(()), if free => {
                drain_params(&mut param_rx, &mut echoes, &mut rig, &log, &mut outcome);
                rig.counters.ticks += 1;
                rig.take_commands(&subs, &log, &mut outcome);
                // As fast as possible: one tick period of simulated time.
                let steps = rig.steps_for(tick_period.as_secs_f64());
                let clock = last_clock.elapsed() >= CLOCK_MIN_PERIOD;
                advance_chunked(&mut rig, steps, clock, &pubs, &log, &mut outcome).await;
                if clock {
                    last_clock = Instant::now();
                }
                tokio::task::yield_now().await;
            }
        }
        // The validator judges against the configuration in force.
        if let Ok(mut s) = shared.lock() {
            if s.config != *rig.config() {
                s.config = rig.config().clone();
            }
        }
        // Parameters that mirror the rig (dampers, defect, the factor's
        // alias). Their set actions come back as echoes, which are skipped.
        for (k, v) in outcome.param_updates {
            if node.get_parameter(&k).as_ref() != Some(&v) {
                echoes.push((k.clone(), v.clone()));
                if let Err(e) = node.set_parameter(&k, v) {
                    echoes.pop();
                    log.warn(&format!("parameter {k} not updated: {e}"));
                }
            }
        }
        if rig.config().node.status_period_s != status_period {
            status_period = rig.config().node.status_period_s;
            // Validated, but a bad value must never panic the node.
            match duration("node.status_period_s", status_period).and_then(positive) {
                Ok(p) => {
                    status_timer = interval(p);
                    status_timer.set_missed_tick_behavior(MissedTickBehavior::Skip);
                    status_timer.tick().await;
                }
                Err(e) => log.warn(&format!("{e}; the status period is unchanged")),
            }
        }
        pending_urgent |= outcome.urgent_diagnostics;
        if urgent || (pending_urgent && last_diag.elapsed() >= URGENT_MIN_PERIOD) {
            urgent = false;
            pending_urgent = false;
            last_diag = Instant::now();
            let stamp = match rig.time_base() {
                TimeBase::Wall { .. } => Time::now(),
                TimeBase::Sim => rig.time_base().stamp(rig.sim_nanos()),
            };
            let arr = rig.diagnostics(stamp);
            if let Err(e) = pubs.diagnostics.publish(crate::msgs::Ros(arr)) {
                rig.counters.publish_failures += 1;
                rig.counters.last_publish_failure =
                    Some(crate::diagnostics::write_failure("/diagnostics", &e));
            }
        }
        if let Some(limit) = opts.sim_duration_s {
            if rig.sim_time_s() >= limit || rig.holding() {
                break;
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let sim = rig.sim_time_s();
    println!(
        "FINAL sim_time_s={sim:.6} wall_s={wall:.3} real_time_factor={:.3} overruns={} \
         refused={} blow_ups={} displacement_blocks={} acceleration_blocks={} publish_failures={} \
         publish_wall_s={:.3}",
        if wall > 0.0 { sim / wall } else { 0.0 },
        rig.counters.overruns,
        rig.counters.refused,
        rig.counters.blow_ups,
        rig.counters.blocks[0],
        rig.counters.blocks[1],
        rig.counters.publish_failures,
        rig.counters.publish_wall_s
    );
    // Endpoints, then the node (stops the spinner), then the context.
    drop(subs);
    drop(pubs);
    drop(node);
    drop(context);
    Ok(())
}

/// Apply the parameter changes accepted since the last tick (in the order
/// they were accepted), skipping the echoes of the node's own updates.
fn drain_params(
    rx: &mut mpsc::UnboundedReceiver<(String, ParameterValue)>,
    echoes: &mut Vec<(String, ParameterValue)>,
    rig: &mut RigLoop,
    log: &Logger,
    out: &mut TickOutcome,
) {
    while let Ok((name, value)) = rx.try_recv() {
        if let Some(i) = echoes.iter().position(|(k, v)| *k == name && *v == value) {
            echoes.remove(i);
            continue;
        }
        // Start-up only: a live set of these is refused by the validator,
        // so what arrives here is their declaration.
        if name == "use_sim_time" || name == params::PRESET || name == params::SCENARIO {
            continue;
        }
        let current = params::declared(rig.config(), "")
            .into_iter()
            .find(|(k, _)| *k == name)
            .map(|(_, v)| v);
        if current.as_ref() == Some(&value) {
            continue; // the declarations at start-up, or no change
        }
        match params::with_change(rig.config(), &name, &value) {
            Ok(new) => {
                let dampers: [bool; 3] = new.dampers.by_support().map(|d| d.enabled);
                let old: [bool; 3] = rig.dampers_on();
                // Dampers are switched (and checked) by the rig itself.
                rig.set_config(new);
                log.info(&format!("parameter {name} = {value:?}"));
                if dampers != old {
                    rig.switch_dampers(dampers, log, out);
                }
                // The two names of the real-time factor stay equal.
                if params::canonical(&name) == params::RTF {
                    let other = if name == params::RTF {
                        params::RTF_ALIAS
                    } else {
                        params::RTF
                    };
                    out.param_updates
                        .push((other.to_string(), ParameterValue::Double(rig.rtf())));
                }
            }
            Err(reason) => log.warn(&format!("parameter {name}: {reason}")),
        }
    }
}

fn print_status(rig: &mut RigLoop, rtf: f64) {
    let (lp, hp) = rig.speeds();
    let amps = rig
        .take_status_amplitudes()
        .map(|a| format!("amp LP {:.3} um HP {:.3} um", a.lp * 1e6, a.hp * 1e6))
        .unwrap_or_else(|| "amp -".to_string());
    let c = &rig.counters;
    println!(
        "rotor_rig t={:.2} s | LP {:.1} rad/s ({:.2} Hz) HP {:.1} rad/s | RTF {:.2} (asked {}) | {} | \
         overruns {} refused {} blow-ups {}{}",
        rig.sim_time_s(),
        lp,
        lp / std::f64::consts::TAU,
        hp,
        rtf,
        rig.rtf(),
        amps,
        c.overruns,
        c.refused,
        c.blow_ups,
        if c.holding { " HOLDING" } else { "" }
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_from_floats_never_panic() {
        assert_eq!(duration("x", 0.25).unwrap(), Duration::from_millis(250));
        for bad in [-1.0, f64::NAN, f64::INFINITY, 1e300] {
            let e = duration("--duration-s", bad).unwrap_err().to_string();
            assert!(e.starts_with("--duration-s = "), "{e}");
        }
        assert!(positive(Duration::ZERO).is_err());
    }
}
