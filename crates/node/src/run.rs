//! The node: start-up (context, node, parameters, topics), then the loop of
//! events (ticks, timers, parameter sets, signals) until it stops.
//!
//! Each tick takes the commands received since the last one, advances the
//! rig by exactly `real_time_factor ×` the tick period of simulated time
//! (running free: `node.tick_period_s`, as fast as possible) and publishes
//! what fell inside it. The period is `node.tick_period_s`, longer when the
//! rig runs slower than real time (see [`MAX_SLOW_TICK`]). Parameter sets are judged and applied between ticks, as
//! they arrive.

use std::time::{Duration, Instant};

use ros2_client::{Context, Node, NodeName, NodeOptions, ParameterValue};
use ros2_glue::console::{self, StdoutError};
use ros2_glue::endpoints::{Endpoint, Role};
use ros2_glue::logging::Logger;
use ros2_glue::pacing::{self, Periodic, RateMeter, Throttle, Ticker, TimeBase};
use ros2_glue::parameters::{ParameterServer, SetRequest};
use ros2_glue::ros_args::RosArgs;
use ros2_glue::ros_env::{DiscoveryConfig, EnvError};
use tokio::sync::oneshot;

use crate::commands::{update_parameter, Commands};
use crate::foxglove::Foxglove;
use crate::msgs::Ros;
use crate::params::{self, Startup};
use crate::rig_loop::{PlantChanges, RigLoop};
use crate::topics::{self, Inboxes, Publishers};
use crate::Options;
use rotor_session::interface::Topic;
use rotor_session::NodeConfig;

/// A tick that starts later than this is a stall: the ticks missed are
/// counted as overruns and dropped instead of being caught up in a burst.
const MAX_CATCH_UP: Duration = Duration::from_millis(500);
/// Diagnostics period (wall time).
const DIAGNOSTICS_PERIOD: Duration = Duration::from_secs(1);
/// Least wall time between /clock messages when running free.
const CLOCK_MIN_PERIOD: Duration = Duration::from_millis(10);
/// Least wall time between two out-of-period diagnostics (refusals, blow-ups).
const URGENT_MIN_PERIOD: Duration = Duration::from_millis(100);
/// Longest wall time between two ticks when the rig runs slower than real
/// time (the timer then ticks every `node.tick_period_s / real_time_factor`
/// up to this, so that each tick still advances `node.tick_period_s` of
/// simulated time): commands and /clock at least 10 times a second.
const MAX_SLOW_TICK: Duration = Duration::from_millis(100);
/// Most simulated time advanced in one synchronous call; a tick asking for
/// more (a large real_time_factor) runs in such chunks, yielding between.
const MAX_CHUNK_S: f64 = 1.0;

/// What can stop the node from starting.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// Discovery environment.
    #[error(transparent)]
    Env(#[from] EnvError),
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
    Topic(#[from] ros2_glue::endpoints::TopicError),
    /// Parameter services.
    #[error(transparent)]
    Parameters(#[from] ros2_glue::parameters::ParameterError),
    /// Session set-up (acquisition, scenario).
    #[error(transparent)]
    Session(#[from] rotor_session::session::SessionError),
    /// A period or limit that is not a usable duration.
    #[error(transparent)]
    Duration(#[from] pacing::DurationError),
    /// The console (READY, status and FINAL lines) cannot be written: the
    /// node stopped cleanly.
    #[error(transparent)]
    Stdout(#[from] StdoutError),
}

/// The node's name, namespace and fully qualified name.
#[derive(Debug, Clone)]
pub struct Identity {
    /// Base name.
    pub name: String,
    /// Namespace.
    pub ns: String,
    /// `/ns/name`.
    pub fq: String,
}

/// The durations the node runs by, checked before anything starts.
struct Limits {
    /// `--duration-s`.
    wall: Option<Duration>,
    /// `--wait-for-subscribers`.
    wait: Option<Duration>,
    /// `--sim-duration-s`, s.
    sim: Option<f64>,
    /// `node.tick_period_s`.
    tick: Duration,
    /// `node.status_period_s` at start.
    status: Duration,
}

impl Limits {
    /// From the command line and the node's settings: a value that is not
    /// a usable duration stops the node with a message naming it.
    fn new(opts: &Options, node: &NodeConfig) -> Result<Self, NodeError> {
        let seconds = |what: &str, v: Option<f64>| v.map(|d| pacing::duration(what, d)).transpose();
        Ok(Self {
            wall: seconds("--duration-s", opts.duration_s)?,
            wait: seconds("--wait-for-subscribers", opts.wait_for_subscribers_s)?,
            sim: opts.sim_duration_s,
            tick: pacing::period("node.tick_period_s", node.tick_period_s)?,
            status: pacing::period("node.status_period_s", node.status_period_s)?,
        })
    }
}

/// Stamps follow the wall clock when the node starts at real time, and
/// simulated time (with /clock) otherwise; kept for the whole run.
fn time_base_for(node: &NodeConfig) -> TimeBase {
    if node.real_time_factor == 1.0 {
        TimeBase::wall_from_now()
    } else {
        TimeBase::Sim
    }
}

/// Run the node until SIGINT/SIGTERM or the `--duration-s` /
/// `--sim-duration-s` limits.
pub async fn run(
    startup: Startup,
    ros: RosArgs,
    id: Identity,
    opts: Options,
    mut log: Logger,
) -> Result<(), NodeError> {
    let limits = Limits::new(&opts, &startup.setup.node)?;
    let disc = DiscoveryConfig::from_env()?;
    // Declared first, dropped last (after the node and its endpoints).
    let context = disc.build_context()?;
    let declarations = params::declarations(&startup);
    let options = declarations.node_options(NodeOptions::new());
    let mut node = create_node(&context, &ros, &id, options)?;
    if let Some(b) = startup.use_sim_time {
        if let Err(e) = node.set_parameter("use_sim_time", ParameterValue::Boolean(b)) {
            log.warn(&format!("use_sim_time: {e}"));
        }
    }
    log.attach(node.logging_handle());
    let time_base = time_base_for(&startup.setup.node);
    let sim_time = time_base == TimeBase::Sim;
    let (mut pubs, inboxes, endpoints) =
        topics::create(&mut node, &ros, &id.name, &id.ns, sim_time)?;
    let params = declarations.serve(&mut node)?;
    if let Some(config) = &startup.foxglove {
        // The rig runs without its viewer rather than not at all.
        match Foxglove::start(config, &id, &ros, sim_time, &params, &mut log).await {
            Ok(f) => {
                log.info(&format!(
                    "Foxglove endpoint on ws://{}:{} (foxglove.sdk.v1)",
                    config.address,
                    f.port()
                ));
                pubs.foxglove = Some(f);
            }
            Err(e) => log.warn(&format!("no Foxglove endpoint: {e}")),
        }
    }
    spawn_spinner(&mut node, &id)?;
    let scenario = startup.scenario.as_ref().map(|(_, s)| s);
    let rig = RigLoop::new(&startup.setup, scenario, time_base, &id.fq)?;
    announce(&log, &startup, &ros, &rig, &disc, &id, &endpoints);
    console::print(format_args!("READY {}\n", id.fq))?;
    if let Some(limit) = limits.wait {
        wait_for_subscribers(&node, &pubs, &log, limit).await;
    }

    let stop = spawn_stop_watch(limits.wall);
    let mut runner = Runner::new(&node, rig, pubs, inboxes, params, log, &limits);
    let started = Instant::now();
    let why = runner.run(stop).await;
    runner.log.info(why);
    let console = match runner.stdout_failure.take() {
        Some(e) => Err(e),
        None => print_final(&runner.rig, started.elapsed().as_secs_f64()),
    };
    // The services' endpoints, then the topics, then the node (stops the
    // spinner), then the context.
    let Runner {
        params,
        inboxes,
        mut pubs,
        ..
    } = runner;
    if let Some(f) = pubs.foxglove.take() {
        f.stop().await;
    }
    params.shutdown();
    drop(inboxes);
    drop(pubs);
    drop(node);
    drop(context);
    Ok(console?)
}

/// The ROS node, its parameters declared by `options`.
fn create_node(
    context: &Context,
    ros: &RosArgs,
    id: &Identity,
    options: NodeOptions,
) -> Result<Node, NodeError> {
    let fail = |reason: String| NodeError::Node {
        name: id.fq.clone(),
        reason,
    };
    let name = NodeName::new(&id.ns, &id.name).map_err(|e| fail(e.to_string()))?;
    context
        .new_node(name, options.enable_rosout(ros.rosout_logs))
        .map_err(|e| fail(format!("{e:?}")))
}

/// Discovery and graph bookkeeping run in ros2-client's spinner.
fn spawn_spinner(node: &mut Node, id: &Identity) -> Result<(), NodeError> {
    let spinner = node.spinner().map_err(|e| NodeError::Node {
        name: id.fq.clone(),
        reason: format!("spinner: {e:?}"),
    })?;
    tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            console::eprint_line(format_args!("rotor_rig_node: spinner ended: {e:?}"));
        }
    });
    Ok(())
}

/// The start-up log: warnings, the rig as it starts, the endpoints.
fn announce(
    log: &Logger,
    startup: &Startup,
    ros: &RosArgs,
    rig: &RigLoop,
    disc: &DiscoveryConfig,
    id: &Identity,
    endpoints: &[Endpoint],
) {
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
    let s = &startup.setup;
    log.info(&format!(
        "{} up: preset {}, defect {}, SFDs {:?}, LP {} rad/s, {} Hz in blocks of {}, \
         real_time_factor {} (time base: {}), domain {} discovery {:?}",
        id.fq,
        startup.preset,
        if rig.defect().present {
            "present"
        } else {
            "absent"
        },
        rig.dampers_on(),
        s.rig.drive.initial_lp_speed,
        s.acquisition.sample_rate_hz,
        s.acquisition.block_size,
        s.node.real_time_factor,
        rig.time_base().name(),
        disc.domain_id,
        disc.range
    ));
    for e in endpoints {
        let role = match e.role {
            Role::Publisher => "pub",
            Role::Subscription => "sub",
        };
        log.debug(&format!("{role} {} [{}]", e.topic, e.type_name));
    }
}

/// Hold the first tick until every data topic has a subscriber, for at
/// most `limit` (a recording from the first message on).
async fn wait_for_subscribers(node: &Node, pubs: &Publishers, log: &Logger, limit: Duration) {
    let started = Instant::now();
    loop {
        let counts = pubs.data_subscribers(node);
        if counts.iter().all(|&(_, n)| n > 0) {
            log.info("--wait-for-subscribers: every data topic has a subscriber");
            return;
        }
        if started.elapsed() >= limit {
            let missing: Vec<&str> = (counts.iter())
                .filter(|&&(_, n)| n == 0)
                .map(|&(name, _)| name)
                .collect();
            log.warn(&format!(
                "--wait-for-subscribers: gave up after {} s, no subscriber on {}",
                limit.as_secs_f64(),
                missing.join(", ")
            ));
            return;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The first of SIGINT, SIGTERM and the wall-time limit, as the log line
/// that says so.
fn spawn_stop_watch(wall_limit: Option<Duration>) -> oneshot::Receiver<&'static str> {
    let (tx, rx) = oneshot::channel();
    tokio::spawn(async move {
        let mut sigterm =
            tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
        let term = async {
            match sigterm.as_mut() {
                Some(s) => {
                    s.recv().await;
                }
                None => std::future::pending::<()>().await,
            }
        };
        let limit = async {
            match wall_limit {
                // A sleep too long for the timer wheel is clamped by tokio.
                Some(d) => tokio::time::sleep(d).await,
                None => std::future::pending::<()>().await,
            }
        };
        let why = tokio::select! {
            _ = tokio::signal::ctrl_c() => "SIGINT: shutting down",
            _ = term => "SIGTERM: shutting down",
            _ = limit => "--duration-s reached",
        };
        let _ = tx.send(why);
    });
    rx
}

/// What woke the loop.
enum Event {
    Stop(&'static str),
    Diagnostics,
    Status,
    Set(SetRequest),
    Tick(u64),
    FreeRun,
}

/// The running node: the rig, its endpoints and parameters, the timers.
struct Runner<'n> {
    node: &'n Node,
    rig: RigLoop,
    pubs: Publishers,
    inboxes: Inboxes,
    params: ParameterServer,
    log: Logger,
    commands: Commands,
    ticker: Ticker,
    /// `node.tick_period_s`: the ticker's period at real time and faster.
    base_tick: Duration,
    diag_timer: Periodic,
    status_timer: Periodic,
    diag_meter: RateMeter,
    status_meter: RateMeter,
    clock: Throttle,
    urgent: Throttle,
    diagnostics_due: bool,
    urgent_pending: bool,
    was_free: bool,
    sim_limit: Option<f64>,
    /// Why the console could not be written (the loop then stops).
    stdout_failure: Option<StdoutError>,
}

impl<'n> Runner<'n> {
    /// The loop over a started node.
    fn new(
        node: &'n Node,
        rig: RigLoop,
        pubs: Publishers,
        inboxes: Inboxes,
        params: ParameterServer,
        log: Logger,
        limits: &Limits,
    ) -> Self {
        let ticker = Ticker::new(
            pacing::tick_period_for(limits.tick, rig.rtf(), MAX_SLOW_TICK),
            MAX_CATCH_UP,
        );
        Self {
            node,
            rig,
            pubs,
            inboxes,
            params,
            log,
            commands: Commands::default(),
            ticker,
            base_tick: limits.tick,
            diag_timer: Periodic::new(DIAGNOSTICS_PERIOD),
            status_timer: Periodic::new(limits.status),
            diag_meter: RateMeter::new(0),
            status_meter: RateMeter::new(0),
            clock: Throttle::new(CLOCK_MIN_PERIOD),
            urgent: Throttle::new(URGENT_MIN_PERIOD),
            diagnostics_due: false,
            urgent_pending: false,
            was_free: false,
            sim_limit: limits.sim,
            stdout_failure: None,
        }
    }

    /// Handle events until a stop; the reason.
    async fn run(&mut self, mut stop: oneshot::Receiver<&'static str>) -> &'static str {
        loop {
            let event = self.next_event(&mut stop).await;
            match event {
                Event::Stop(why) => return why,
                Event::Diagnostics => {
                    self.rig.rtf_measured = self.diag_meter.take(self.rig.sim_nanos());
                    self.diagnostics_due = true;
                }
                Event::Status => {
                    if let Err(e) = self.print_status() {
                        self.stdout_failure = Some(e);
                        return "stdout cannot be written: shutting down";
                    }
                }
                Event::Set(req) => self.answer(req),
                Event::Tick(overruns) => {
                    self.rig.counters.overruns += overruns;
                    let seconds = self.rig.rtf() * self.ticker.period().as_secs_f64();
                    self.tick(seconds, true).await;
                }
                Event::FreeRun => {
                    let clock = self.clock.ready();
                    self.tick(self.base_tick.as_secs_f64(), clock).await;
                    if clock {
                        self.clock.mark();
                    }
                    tokio::task::yield_now().await;
                }
            }
            self.follow_status_period();
            self.follow_pace();
            self.publish_diagnostics_if_due();
            if let Some(limit) = self.sim_limit {
                if self.rig.sim_time_s() >= limit || self.rig.holding() {
                    return "--sim-duration-s reached";
                }
            }
        }
    }

    /// Wait for the next event, in order of precedence.
    async fn next_event(&mut self, stop: &mut oneshot::Receiver<&'static str>) -> Event {
        let free = self.rig.rtf() == 0.0 && !self.rig.holding();
        if self.was_free && !free {
            // Back on the timer after running free: start its schedule now,
            // rather than counting the time spent free as missed ticks.
            self.ticker.reset();
        }
        self.was_free = free;
        tokio::select! {
            biased;
            why = &mut *stop => Event::Stop(why.unwrap_or("stopping")),
            _ = self.diag_timer.tick() => Event::Diagnostics,
            _ = self.status_timer.tick() => Event::Status,
            Some(req) = self.params.next_set() => Event::Set(req),
            overruns = self.ticker.tick(), if !free => Event::Tick(overruns),
            _ = std::future::ready(()), if free => Event::FreeRun,
        }
    }

    /// One tick: the commands received since the last one, then `seconds`
    /// of simulated time.
    async fn tick(&mut self, seconds: f64, clock: bool) {
        self.rig.counters.ticks += 1;
        if let Some(f) = &self.pubs.foxglove {
            f.deliver(&mut self.inboxes, &self.log);
        }
        self.urgent_pending |= self
            .commands
            .take(&mut self.rig, &mut self.inboxes, &self.log);
        let reports = self.inboxes.reports.poll();
        self.rig.score.take(reports, &self.log);
        let steps = self.rig.steps_for(seconds);
        self.advance_chunked(steps, clock).await;
    }

    /// Advance `steps` in chunks of at most [`MAX_CHUNK_S`] of simulated
    /// time, yielding to the runtime between chunks; stops early on a
    /// blow-up or a hold. `clock`: publish /clock after the last chunk.
    async fn advance_chunked(&mut self, steps: u64, clock: bool) {
        let chunk = self.rig.steps_in(MAX_CHUNK_S);
        let mut left = steps;
        loop {
            let k = left.min(chunk);
            left -= k;
            let (changes, result) = self.rig.advance(k, clock && left == 0, &self.pubs);
            self.mirror(&changes);
            if let Err(e) = result {
                let report = self.rig.blow_up(e);
                if let Some(w) = report.warning {
                    self.log.warn(&w);
                }
                if let Some(line) = report.line {
                    self.log.error(&line);
                }
                self.urgent_pending = true;
                return;
            }
            if let Some(line) = self.rig.scenario_just_finished() {
                self.log.info(&line);
            }
            if left == 0 || self.rig.holding() {
                return;
            }
            tokio::task::yield_now().await;
        }
    }

    /// The parameters that show the plant follow it (`params::followed`).
    fn mirror(&self, changes: &PlantChanges) {
        for (name, value) in params::followed(changes, &self.rig) {
            update_parameter(&self.params, self.node, &self.log, &name, value);
        }
    }

    /// Judge and apply a parameter set (`params::LIVE`), and answer it.
    fn answer(&mut self, req: SetRequest) {
        let mut owner = self
            .commands
            .live_sets(&mut self.rig, &self.params, self.node, &self.log);
        req.answer(self.node, &mut owner);
        self.urgent_pending |= owner.refused;
    }

    /// A changed pace changes the tick period ([`pacing::tick_period_for`]):
    /// slower than real time, fewer ticks of the same simulated length.
    /// The tick after a change is one new period later, so the change moves
    /// at most one tick of simulated time, as a change between two ticks
    /// always did.
    fn follow_pace(&mut self) {
        let period = pacing::tick_period_for(self.base_tick, self.rig.rtf(), MAX_SLOW_TICK);
        self.ticker.set_period(period);
    }

    /// A changed `node.status_period_s` restarts the status timer.
    fn follow_status_period(&mut self) {
        let s = self.rig.live().status_period_s;
        if s == self.status_timer.period().as_secs_f64() {
            return;
        }
        // Validated, but a bad value must never panic the node.
        match pacing::period("node.status_period_s", s) {
            Ok(p) => self.status_timer.set_period(p),
            Err(e) => self
                .log
                .warn(&format!("{e}; the status period is unchanged")),
        }
    }

    /// Diagnostics once per period, and early (at most every
    /// [`URGENT_MIN_PERIOD`]) after a refusal or a blow-up.
    fn publish_diagnostics_if_due(&mut self) {
        let early = self.urgent_pending && self.urgent.ready();
        if !(self.diagnostics_due || early) {
            return;
        }
        self.diagnostics_due = false;
        self.urgent_pending = false;
        self.urgent.mark();
        let stamp = self.rig.time_base().now_stamp(self.rig.sim_nanos());
        let mut arr = self.rig.diagnostics(stamp);
        if let Some(f) = &self.pubs.foxglove {
            let prefix = self.rig.diagnostics_prefix();
            arr.status.push(f.status(&prefix, self.rig.node_name()));
            f.send(&Topic::DIAGNOSTICS, &arr);
        }
        if let Err(e) = self.pubs.diagnostics.publish(Ros(arr)) {
            self.rig.counters.publish_failures += 1;
            self.rig.counters.last_publish_failure =
                Some(crate::diagnostics::write_failure("/diagnostics", &e));
        }
    }

    /// The console status line.
    fn print_status(&mut self) -> Result<(), StdoutError> {
        let rtf = self.status_meter.take(self.rig.sim_nanos());
        let rig = &mut self.rig;
        let (lp, hp) = rig.speeds();
        let amps = rig
            .take_status_amplitudes()
            .map(|a| format!("amp LP {:.3} um HP {:.3} um", a.lp * 1e6, a.hp * 1e6))
            .unwrap_or_else(|| "amp -".to_string());
        let c = &rig.counters;
        console::print(format_args!(
            "rotor_rig t={:.2} s | LP {:.1} rad/s ({:.2} Hz) HP {:.1} rad/s | RTF {:.2} (asked {}) | {} | \
             overruns {} refused {} blow-ups {}{}\n",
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
        ))
    }
}

/// The `FINAL` line (tests and benchmarks read it).
fn print_final(rig: &RigLoop, wall: f64) -> Result<(), StdoutError> {
    let sim = rig.sim_time_s();
    let c = &rig.counters;
    let blocks: String = rotor_measurement::SensorSet::ALL
        .iter()
        .zip(c.blocks)
        .map(|(set, n)| format!("{}_blocks={n} ", set.name))
        .collect();
    console::print(format_args!(
        "FINAL sim_time_s={sim:.6} wall_s={wall:.3} real_time_factor={:.3} overruns={} \
         refused={} blow_ups={} {blocks}publish_failures={} \
         publish_wall_s={:.3} {}\n",
        if wall > 0.0 { sim / wall } else { 0.0 },
        c.overruns,
        c.refused,
        c.blow_ups,
        c.publish_failures,
        c.publish_wall_s,
        rig.score.summary()
    ))
}
