//! `rotor_rig_node`: the virtual dual-rotor rig as a ROS 2 (Jazzy) node,
//! thin glue over `rotor_session` (the rig) and `ros2_glue` (ROS), on
//! ros2-client and tokio.
//!
//! ```text
//! rotor_rig_node [OPTIONS] [--ros-args [-p name:=value] [--params-file FILE]
//!                                      [-r __ns:=/other] [-r __node:=name] [-r topic:=new]
//!                                      [--log-level LEVEL] ...]
//! ```
//!
//! Node `rotor_rig` in namespace `/rig` by default, preset `defect`. See
//! docs/ROS.md for topics, parameters, time bases and diagnostics.

mod bench;
mod commands;
mod diagnostics;
mod foxglove;
mod msgs;
mod params;
mod rig_loop;
mod run;
mod scoring;
mod topics;

use std::process::ExitCode;

use ros2_glue::console;
use ros2_glue::logging::Logger;
use ros2_glue::params_file;
use ros2_glue::ros_args::{self, RosArgs};

/// Default node name.
pub const NODE_NAME: &str = "rotor_rig";
/// Default namespace.
pub const NAMESPACE: &str = "/rig";

const USAGE: &str = "\
rotor_rig_node: the virtual dual-rotor test rig as a ROS 2 node

USAGE:
  rotor_rig_node [OPTIONS] [--ros-args ROS_ARGS... [--]]

OPTIONS:
  --duration-s S          exit after S seconds of wall time
  --sim-duration-s S      exit after S seconds of simulated time (prints a FINAL line)
  --bench-library S       no ROS: time S simulated seconds of the bare library
                          (and of the library with acquisition), print, exit
  --wait-for-subscribers S  before the first tick, wait up to S s (wall) for a
                          subscriber on every data topic (a recording from the start)
  --print-config          print the configuration in force as YAML and exit
  -h, --help              this text
  -V, --version           version

ROS_ARGS (as rcl parses them):
  -p scenario:=NAME|FILE  run a scenario from the start (built-in name or YAML file)
  -p NAME:=VALUE          set a parameter (YAML value); NAME is a dotted configuration
                          path (supports.lp_front.damping), preset, or real_time_factor
  --params-file FILE      ROS 2 params file: rotor_rig: ros__parameters: {...}
  -r __ns:=/NS            namespace (default /rig); -r __node:=NAME renames the node;
                          -r FROM:=TO remaps a topic
  --log-level LEVEL       debug | info | warn | error | fatal
  --disable-rosout-logs / --disable-stdout-logs

ENVIRONMENT: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE, ROS_LOCALHOST_ONLY
";

/// The node's own (non-ROS) options.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// Exit after this wall time.
    pub duration_s: Option<f64>,
    /// Exit after this simulated time.
    pub sim_duration_s: Option<f64>,
    /// Benchmark the bare library instead of running.
    pub bench_library_s: Option<f64>,
    /// Before the first tick, wait up to this wall time until every data
    /// topic (displacement, acceleration, state, /clock) has a subscriber.
    pub wait_for_subscribers_s: Option<f64>,
    /// Print the configuration and exit.
    pub print_config: bool,
    /// Print help.
    pub help: bool,
    /// Print the version.
    pub version: bool,
}

impl Options {
    fn parse(args: &[String]) -> Result<Self, String> {
        let mut o = Options::default();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut seconds = |flag: &str| -> Result<f64, String> {
                let v = it
                    .next()
                    .ok_or_else(|| format!("{flag} needs a number of seconds"))?;
                let s: f64 = v.parse().map_err(|_| format!("{flag} {v}: not a number"))?;
                if s.is_finite() && s > 0.0 {
                    Ok(s)
                } else {
                    Err(format!("{flag} {v}: must be finite and > 0"))
                }
            };
            match a.as_str() {
                "--duration-s" => o.duration_s = Some(seconds(a)?),
                "--sim-duration-s" => o.sim_duration_s = Some(seconds(a)?),
                "--bench-library" => o.bench_library_s = Some(seconds(a)?),
                "--wait-for-subscribers" => o.wait_for_subscribers_s = Some(seconds(a)?),
                "--print-config" => o.print_config = true,
                "-h" | "--help" => o.help = true,
                "-V" | "--version" => o.version = true,
                other => return Err(format!("unknown option `{other}` (see --help)")),
            }
        }
        Ok(o)
    }
}

fn fail(msg: &str) -> ExitCode {
    console::eprint_line(format_args!("rotor_rig_node: error: {msg}"));
    ExitCode::from(2)
}

/// Print what was asked (help, version, configuration): a closed stdout
/// ends quietly (status 141), a full one with a message.
fn print_and_exit(args: std::fmt::Arguments<'_>) -> ExitCode {
    match console::print_or_exit(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            console::eprint_line(format_args!("rotor_rig_node: error: {e}"));
            ExitCode::from(e.exit_status())
        }
    }
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let (user, ros) = ros_args::split(&argv);
    let opts = match Options::parse(&user) {
        Ok(o) => o,
        Err(e) => return fail(&e),
    };
    if opts.help {
        return print_and_exit(format_args!("{USAGE}"));
    }
    if opts.version {
        return print_and_exit(format_args!(
            "rotor_rig_node {}\n",
            env!("CARGO_PKG_VERSION")
        ));
    }
    let ros = match RosArgs::parse(&ros) {
        Ok(r) => r,
        Err(e) => return fail(&e.to_string()),
    };
    let (name, ns) = match ros.node_identity(NODE_NAME, NAMESPACE) {
        Ok(x) => x,
        Err(e) => return fail(&e.to_string()),
    };
    let fq = if ns == "/" {
        format!("/{name}")
    } else {
        format!("{ns}/{name}")
    };
    let log = Logger::console(&name, ros.severity_for(&name), ros.stdout_logs);
    if cfg!(debug_assertions) {
        // `colcon build` without `--cargo-args --release` builds cargo's dev profile.
        log.warn(
            "built without optimisation (cargo dev profile): real time will not hold; \
             rebuild with `cargo build --release` or `colcon build --cargo-args --release`",
        );
    }
    let mut warnings = Vec::new();
    let startup = match params_file::collect(&ros.params, &name, &fq, &mut warnings)
        .map_err(params::ParamError::from)
        .and_then(|a| params::startup(&a, warnings))
    {
        Ok(s) => s,
        Err(e) => return fail(&e.to_string()),
    };
    if opts.print_config {
        return match serde_yaml::to_string(&startup.setup.to_value()) {
            Ok(text) => print_and_exit(format_args!("# preset {}\n{text}", startup.preset)),
            Err(e) => fail(&e.to_string()),
        };
    }
    if let Some(seconds) = opts.bench_library_s {
        return match bench::library(&startup.setup, seconds) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail(&e),
        };
    }
    // One thread: the loop, ros2-client's spinner and the stop watch are
    // all waiting on events or timers, and on a runtime of its own the
    // main thread drives its timers itself. With two worker threads every
    // tick woke a worker (the timer's driver) which then woke the main
    // thread: 0.05 s of a worker's CPU per 8 s of an idle node.
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => return fail(&format!("tokio runtime: {e}")),
    };
    let identity = run::Identity { name, ns, fq };
    match runtime.block_on(run::run(startup, ros, identity, opts, log)) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of the status lines went away: stopped cleanly, quietly.
        Err(run::NodeError::Stdout(e @ console::StdoutError::Closed)) => {
            ExitCode::from(e.exit_status())
        }
        Err(run::NodeError::Stdout(e)) => {
            console::eprint_line(format_args!("rotor_rig_node: error: {e}"));
            ExitCode::from(e.exit_status())
        }
        Err(e) => fail(&e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn own_options() {
        let o = Options::parse(&args("--duration-s 2.5 --sim-duration-s 10")).unwrap();
        assert_eq!(o.duration_s, Some(2.5));
        assert_eq!(o.sim_duration_s, Some(10.0));
        assert!(Options::parse(&args("--duration-s -1")).is_err());
        assert!(Options::parse(&args("--duration-s nan")).is_err());
        assert!(Options::parse(&args("--sim-duration-s")).is_err());
        assert!(Options::parse(&args("--what")).is_err());
    }
}
