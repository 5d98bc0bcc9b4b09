//! `rotor-rig play BAG_DIR [--rate R]`: a rosbag2 MCAP bag put back on the
//! ROS 2 graph, as node `/rotor_rig_play` ([`ros2_glue::replay`]): every
//! topic under its recorded name, type and QoS, with `/clock`, paced at R×
//! the recorded time (R = 0: as fast as the subscribers allow, reliable
//! topics never dropped); then it exits 0. A campaign folder (`index.csv`,
//! `job_I/`) plays job after job, in index order. `ROS_DOMAIN_ID` and the
//! discovery range come from the environment, as for the node. What is
//! played is shown on a Foxglove endpoint too (`--foxglove-address`,
//! `--foxglove-port`, default 127.0.0.1:8765; `--no-foxglove`), with the
//! schemas the bag recorded.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Args;
use ros2_client::{Context, Node, NodeName, NodeOptions};
use ros2_glue::bag_read::Bag;
use ros2_glue::foxglove::{Bridge, BridgeConfig};
use ros2_glue::replay::{self, Player};
use ros2_glue::ros_env::DiscoveryConfig;

/// Arguments of `play`.
#[derive(Args)]
pub struct PlayArgs {
    /// A bag folder, or a campaign folder (index.csv, job_I/).
    pub bag: PathBuf,
    /// Speed: R× the recorded time; 0 as fast as the subscribers allow.
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Wait up to S s (wall) for a subscriber on every played topic before
    /// a bag starts (a peer that joins late would miss the start).
    #[arg(long, default_value_t = 0.0)]
    pub wait_for_subscribers: f64,
    /// Leave a topic out (full name). Repeatable.
    #[arg(long = "skip", value_name = "TOPIC")]
    pub skip: Vec<String>,
    /// Address of the Foxglove endpoint that shows what is played.
    #[arg(long, default_value = ros2_glue::foxglove::DEFAULT_ADDRESS)]
    pub foxglove_address: String,
    /// Its port (0: any free port).
    #[arg(long, default_value_t = ros2_glue::foxglove::DEFAULT_PORT)]
    pub foxglove_port: u16,
    /// No Foxglove endpoint.
    #[arg(long)]
    pub no_foxglove: bool,
}

/// A ROS context and a node named `name` at the root, its spinner running
/// on the current tokio runtime.
pub fn ros_node(name: &str) -> Result<(Context, Node), String> {
    let context = DiscoveryConfig::from_env()
        .and_then(|d| d.build_context())
        .map_err(|e| e.to_string())?;
    let node_name = NodeName::new("/", name).map_err(|e| e.to_string())?;
    let mut node = context
        .new_node(node_name, NodeOptions::new().enable_rosout(false))
        .map_err(|e| format!("node /{name}: {e:?}"))?;
    let spinner = node
        .spinner()
        .map_err(|e| format!("node /{name}: spinner: {e:?}"))?;
    tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            errln!("rotor-rig: spinner ended: {e:?}");
        }
    });
    Ok((context, node))
}

/// The bag folders of `dir`: the jobs of a campaign folder in index order,
/// or `dir` itself.
pub fn bag_folders(dir: &Path) -> Result<Vec<PathBuf>, String> {
    if dir.join("index.csv").is_file() {
        let (_, jobs) = crate::score::read_index(dir)?;
        Ok(jobs
            .into_iter()
            .map(|(_, bag, _)| dir.join(bag))
            .filter(|p| p.exists())
            .collect())
    } else {
        Ok(vec![dir.to_path_buf()])
    }
}

/// Wait up to `limit` for every played topic to have a subscriber.
pub async fn wait_for_subscribers(node: &Node, player: &Player, limit: Duration) {
    let start = Instant::now();
    while start.elapsed() < limit && player.subscribers(node).iter().any(|(_, n)| *n == 0) {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The Foxglove endpoint of a play, with the channels of its first bag
/// (a campaign's jobs record the same topics).
async fn start_bridge(args: &PlayArgs, first: &Bag) -> Result<Bridge, String> {
    let config = BridgeConfig {
        address: args.foxglove_address.clone(),
        port: args.foxglove_port,
    };
    let bridge = Bridge::start(
        &config,
        "rotor-rig play",
        &replay::channels(first),
        &[],
        None,
    )
    .await
    .map_err(|e| e.to_string())?;
    errln!(
        "play: Foxglove endpoint on ws://{}:{} (foxglove.sdk.v1)",
        config.address,
        bridge.port()
    );
    Ok(bridge)
}

/// Play every bag of `args.bag` on `node`.
async fn play_all(node: &mut Node, args: &PlayArgs) -> Result<(), String> {
    let mut bridge = None;
    let mut first = !args.no_foxglove;
    for dir in bag_folders(&args.bag)? {
        let bag = Bag::read(&dir).map_err(|e| e.to_string())?;
        if std::mem::take(&mut first) {
            // The bag plays without its viewer rather than not at all.
            match start_bridge(args, &bag).await {
                Ok(b) => bridge = Some(b),
                Err(e) => errln!("play: no Foxglove endpoint: {e}"),
            }
        }
        let mut player = Player::new(node, &bag, &args.skip).map_err(|e| e.to_string())?;
        if let Some(b) = &bridge {
            player.show_on(b);
        }
        if args.wait_for_subscribers > 0.0 {
            let limit = Duration::from_secs_f64(args.wait_for_subscribers);
            wait_for_subscribers(node, &player, limit).await;
        }
        let started = Instant::now();
        let stats = player
            .play(&bag, args.rate)
            .await
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let n: u64 = stats.published.values().sum();
        errln!(
            "play: {}: {n} messages on {} topics ({} /clock added, {} unplayable), {:.2} s of bag in {:.2} s",
            dir.display(),
            stats.published.len(),
            stats.clock_added,
            stats.unplayable,
            stats.duration_ns as f64 * 1e-9,
            started.elapsed().as_secs_f64()
        );
        // Let reliable readers take the last messages before the
        // publishers go.
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    if let Some(b) = bridge {
        b.stop().await;
    }
    Ok(())
}

/// Run `play`.
pub fn play(args: &PlayArgs) -> Result<(), String> {
    if !(args.rate.is_finite() && args.rate >= 0.0) {
        return Err(format!("--rate {}: must be finite and >= 0", args.rate));
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("tokio runtime: {e}"))?;
    runtime.block_on(async {
        let (context, mut node) = ros_node("rotor_rig_play")?;
        let result = play_all(&mut node, args).await;
        drop(node);
        drop(context);
        result
    })
}
