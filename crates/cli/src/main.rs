//! `rotor-rig`: the offline analysis tool over the rig's library crates
//! (`rotor_model`, `rotor_measurement`, `rotor_analysis`, `rotor_scenario`,
//! `rotor_session`) and `ros2_glue`'s bag writer.
//!
//! Subcommands: `sweep` (amplitude–frequency curves), `simulate` (time
//! histories), `modes` (linearised modes, Campbell diagram), `step-study`
//! (the RK4 step-size measurement behind the default step), `record` (a
//! scenario into a rosbag2 bag, see docs/ROS.md), `campaign` (a matrix of
//! recorded runs, docs/CAMPAIGNS.md), `score` (fault reports against the
//! truth), `play` (a bag back on the ROS 2 graph), `evaluate` (a detector
//! scored on a campaign), `interface` (the topic table for a rig, for the
//! Python side).

#[macro_use]
mod out;
mod campaign;
mod campaign_regimes;
mod commands;
mod evaluate;
mod interface;
mod interrupt;
mod output_folder;
mod play;
mod plot;
mod record;
mod score;

use clap::{Args, Parser, Subcommand, ValueEnum};
use rotor_session::RigSetup;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rotor-rig",
    version,
    about = "Virtual dual-rotor test rig: offline analysis"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The rig to run: a preset or a YAML file, with changes on top.
#[derive(Args, Clone)]
pub struct RigArgs {
    /// Built-in preset (`defect`, `sfd`) or path to a YAML configuration.
    #[arg(long, default_value = "defect")]
    pub preset: String,
    /// Remove the inner-ring defect.
    #[arg(long)]
    pub healthy: bool,
    /// Switch dampers on: any of the rig's supports (lp-front,lp-rear,hp-front in the presets).
    #[arg(long, value_delimiter = ',')]
    pub sfd: Vec<String>,
    /// Override a configuration value by its dotted YAML path, e.g.
    /// `--set supports.lp_front.damping=900`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
}

impl RigArgs {
    /// Load the whole rig file (every section checked, as before the
    /// split), override, validate.
    pub fn load(&self) -> Result<RigSetup, String> {
        let mut pairs = Vec::new();
        for item in &self.overrides {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| format!("--set `{item}`: expected KEY=VALUE"))?;
            pairs.push((k.trim().to_string(), v.trim().to_string()));
        }
        let mut setup = RigSetup::load(&self.preset, &pairs).map_err(|e| e.to_string())?;
        if self.healthy {
            setup.rig.defect.present = false;
        }
        setup
            .rig
            .enable_dampers(&self.sfd)
            .map_err(|e| e.to_string())?;
        Ok(setup)
    }
}

/// Sweep directions on the command line.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum DirectionArg {
    /// Increasing speed.
    Up,
    /// Decreasing speed.
    Down,
    /// Both, in parallel.
    Both,
}

/// Bearing treatment for the linear model.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum BearingArg {
    /// A rigid joint between the rings.
    Stiff,
    /// Linearised at the gravity-loaded static equilibrium.
    Static,
}

#[derive(Subcommand)]
enum Command {
    /// Amplitude–frequency curve by continuation (run-up and/or run-down).
    Sweep(SweepArgs),
    /// Time history at one speed, after a settling time.
    Simulate(SimulateArgs),
    /// Linearised natural frequencies, whirl directions, damping ratios.
    Modes(ModesArgs),
    /// Envelope spectrum of a housing accelerometer (sensor chain included).
    Envelope(EnvelopeArgs),
    /// Measure RK4's error against a step 8× smaller over a speed range.
    StepStudy(StepStudyArgs),
    /// Run a scenario as fast as possible into a rosbag2 (MCAP) bag of the
    /// node's topics, without DDS.
    Record(record::RecordArgs),
    /// A matrix of runs into labelled MCAP bags and an index (docs/CAMPAIGNS.md).
    Campaign(campaign::CampaignArgs),
    /// Score recorded fault reports against recorded truth (README, "Scoring a detector").
    Score(score::ScoreArgs),
    /// Put a recorded bag (or a campaign's bags) back on the ROS 2 graph, with /clock.
    Play(play::PlayArgs),
    /// Score a diagnosis node on a campaign: record, play, listen, score (README, "Scoring a detector").
    Evaluate(evaluate::EvaluateArgs),
    /// The rig's topic table for a rig: names, types, QoS, sensor sets' channels (docs/ROS.md).
    Interface(interface::InterfaceArgs),
}

/// Arguments of `sweep`.
#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// First LP speed, rad/s.
    #[arg(long)]
    pub from: f64,
    /// Last LP speed, rad/s.
    #[arg(long)]
    pub to: f64,
    /// Speed increment, rad/s.
    #[arg(long)]
    pub step: f64,
    /// Sweep direction.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Time at each speed before the first window, s.
    #[arg(long, default_value_t = rotor_session::sweep::SweepPlan::DEFAULT_SETTLE)]
    pub settle: f64,
    /// Time at the first speed (from rest) before its first window, s.
    #[arg(long, default_value_t = rotor_session::sweep::SweepPlan::DEFAULT_FIRST_SETTLE)]
    pub first_settle: f64,
    /// Least measuring window, s (rounded up to whole common periods of the
    /// two rotors).
    #[arg(long, default_value_t = rotor_session::sweep::SweepPlan::DEFAULT_WINDOW)]
    pub window: f64,
    /// Settled when two back-to-back windows' amplitudes agree to this fraction.
    #[arg(long, default_value_t = rotor_session::sweep::SweepPlan::DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// Most settling time at each speed, s.
    #[arg(long, default_value_t = rotor_session::sweep::SweepPlan::DEFAULT_MAX_SETTLE)]
    pub max_settle: f64,
    /// CSV output: direction,omega1_rad_s,amp_lp_m,amp_hp_m.
    #[arg(long)]
    pub out: PathBuf,
    /// PNG plot of the curves.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Arguments of `simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// LP speed, rad/s.
    #[arg(long)]
    pub speed: f64,
    /// Recorded duration, s.
    #[arg(long)]
    pub duration: f64,
    /// Settling time before recording, s.
    #[arg(long, default_value_t = 1.0)]
    pub settle: f64,
    /// Output sample rate, Hz (the step rate must be a whole multiple).
    #[arg(long, default_value_t = 25_600.0)]
    pub sample_rate: f64,
    /// CSV output: time, coordinates, bearing force.
    #[arg(long)]
    pub out: PathBuf,
    /// PNG plot: time histories, orbit, spectrum with characteristic lines.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Switch all three dampers on at this simulated time, s (the run's
    /// clock: 0 at the start of --settle, as the CSV's time_s).
    #[arg(long, value_name = "T")]
    pub dampers_on_at: Option<f64>,
}

/// Arguments of `modes`.
#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// LP speed, rad/s.
    #[arg(long, default_value_t = 0.0)]
    pub speed: f64,
    /// How the inter-shaft bearing enters the linear model.
    #[arg(long, value_enum, default_value = "stiff")]
    pub bearing: BearingArg,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Campbell diagram PNG (needs --from and --to).
    #[arg(long, requires_all = ["from", "to"])]
    pub campbell: Option<PathBuf>,
    /// Campbell diagram first LP speed, rad/s.
    #[arg(long)]
    pub from: Option<f64>,
    /// Campbell diagram last LP speed, rad/s.
    #[arg(long)]
    pub to: Option<f64>,
}

/// Arguments of `stepstudy`.
#[derive(Args)]
pub struct StepStudyArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// Candidate step, s.
    #[arg(long)]
    pub dt: f64,
    /// First LP speed, rad/s.
    #[arg(long)]
    pub from: f64,
    /// Last LP speed, rad/s.
    #[arg(long)]
    pub to: f64,
    /// Number of speeds.
    #[arg(long, default_value_t = 8)]
    pub points: usize,
    /// Settling time, s.
    #[arg(long, default_value_t = 1.0)]
    pub settle: f64,
    /// Measuring window, s.
    #[arg(long, default_value_t = 0.3)]
    pub window: f64,
}

/// Arguments of `envelope`.
#[derive(Args)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// LP speed, rad/s.
    #[arg(long, default_value_t = 700.0)]
    pub speed: f64,
    /// Recorded duration, s (after settling).
    #[arg(long, default_value_t = 2.0)]
    pub duration: f64,
    /// Settling time, s.
    #[arg(long, default_value_t = 1.0)]
    pub settle: f64,
    /// Support whose housing accelerometer is read: one of the rig's (lp-front, lp-rear, hp-front in the presets).
    #[arg(long, default_value = "lp-rear")]
    pub support: String,
    /// Axis: x or y.
    #[arg(long, default_value = "y")]
    pub axis: String,
    /// Band-pass around the housing resonance, Hz: LOW HIGH (two values).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [4000.0, 6000.0])]
    pub band: Vec<f64>,
    /// CSV output: frequency_hz,amplitude_m_s2.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// PNG plot with fL, fi, 2fi, 3fi marked.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

fn main() -> ExitCode {
    // try_parse: clap's own exit panics when it cannot print (--help >/dev/full).
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    let result = match cli.command {
        Command::Sweep(args) => commands::sweep(&args),
        Command::Simulate(args) => commands::simulate(&args),
        Command::Modes(args) => commands::modes(&args),
        Command::StepStudy(args) => commands::step_study(&args),
        Command::Envelope(args) => commands::envelope(&args),
        Command::Record(args) => record::record(&args),
        Command::Campaign(args) => campaign::campaign(&args),
        Command::Score(args) => score::score(&args),
        Command::Play(args) => play::play(&args),
        Command::Evaluate(args) => evaluate::evaluate(&args),
        Command::Interface(args) => interface::interface(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            ros2_glue::console::eprint_line(format_args!("rotor-rig: error: {message}"));
            ExitCode::from(2)
        }
    }
}

/// Help, version or a usage error, printed without panicking.
fn clap_exit(e: &clap::Error) -> ExitCode {
    if let Err(io) = e.print() {
        let status = ros2_glue::console::StdoutError::from(io);
        if e.use_stderr() || matches!(status, ros2_glue::console::StdoutError::Closed) {
            return ExitCode::from(status.exit_status());
        }
        ros2_glue::console::eprint_line(format_args!("rotor-rig: error: {status}"));
        return ExitCode::from(status.exit_status());
    }
    // clap's codes: 0 for --help/--version, 2 for a usage error.
    ExitCode::from(e.exit_code().clamp(0, 255) as u8)
}
