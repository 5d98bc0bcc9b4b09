//! The subcommands: each loads the rig, runs the library, writes its files.

use crate::plot;
use crate::{
    BearingArg, DirectionArg, EnvelopeArgs, ModesArgs, SimulateArgs, StepStudyArgs, SweepArgs,
};
use indicatif::{ProgressBar, ProgressStyle};
use rotor_analysis::modes::{self, BearingTreatment};
use rotor_analysis::rms::orbit_rms;
use rotor_model::command::{Command, Ramp};
use rotor_model::config::RigConfig;
use rotor_model::coord;
use rotor_model::sim::Simulation;
use rotor_session::sweep::{self, Direction, SweepPlan, SweepPoint};
use rotor_session::{LoopError, StepLoop};
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::Path;

/// The rig's plant in the one step loop, holding `speed` (rad/s) from the
/// start: the speed is a command like any other, so its limits apply.
fn plant_at(config: &RigConfig, speed: f64) -> Result<StepLoop, String> {
    let mut steps = StepLoop::new(Simulation::new(config), None);
    steps
        .submit(Command::Speed {
            target_lp_speed: speed,
            ramp: Ramp::Step,
            speed_ratio: None,
        })
        .map_err(|e| format!("--speed: {e}"))?;
    Ok(steps)
}

/// `total` in pieces of at most `piece` (for a progress bar).
fn chunks(total: u64, piece: u64) -> impl Iterator<Item = u64> {
    let piece = piece.max(1);
    (0..total.div_ceil(piece)).map(move |i| piece.min(total - i * piece))
}

/// A progress bar on a terminal, a hidden one otherwise.
fn progress(len: u64, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed} (eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Missing parent folders of an output are created, for every command
/// alike (`record --out` creates its bag folder's parents too), and said.
fn make_parent(path: &Path) -> Result<(), String> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.exists() => {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            errln!("rotor-rig: created folder {}", dir.display());
            Ok(())
        }
        _ => Ok(()),
    }
}

fn create(path: &Path) -> Result<BufWriter<File>, String> {
    make_parent(path)?;
    File::create(path)
        .map(BufWriter::new)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Draw a picture into `png` and say where it went.
fn plot_to<E: std::fmt::Display>(
    png: &Path,
    draw: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), String> {
    make_parent(png)?;
    draw(png).map_err(|e| format!("{}: {e}", png.display()))?;
    errln!("rotor-rig: wrote {}", png.display());
    Ok(())
}

fn finite_positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {v} must be finite and > 0"))
    }
}

/// `rotor-rig sweep`.
pub fn sweep(a: &SweepArgs) -> Result<(), String> {
    let config = a.rig.load()?.rig;
    let plan = SweepPlan {
        settle: a.settle,
        window: a.window,
        tolerance: a.tolerance,
        max_settle: a.max_settle,
        first_settle: a.first_settle,
        ..SweepPlan::new(a.from, a.to, a.step)
    };
    // The plan's rules are the library's (the flags are its fields).
    plan.check().map_err(|e| format!("--{e}"))?;
    let directions: &[Direction] = match a.direction {
        DirectionArg::Up => &[Direction::Up],
        DirectionArg::Down => &[Direction::Down],
        DirectionArg::Both => &[Direction::Up, Direction::Down],
    };
    let per_direction = plan.speeds(Direction::Up).len() as u64;
    let bar = progress(per_direction * directions.len() as u64, "sweep");
    // One thread per direction: the two sweeps are independent.
    let results: Vec<Result<Vec<SweepPoint>, String>> = std::thread::scope(|scope| {
        let handles: Vec<_> = directions
            .iter()
            .map(|&d| {
                let (config, bar) = (&config, bar.clone());
                scope.spawn(move || {
                    sweep::run(config, &plan, d, |_| bar.inc(1)).map_err(|e| e.to_string())
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("sweep thread panicked".to_string()))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut points = Vec::new();
    for r in results {
        points.extend(r?);
    }
    let mut out = create(&a.out)?;
    let io = |e: std::io::Error| format!("{}: {e}", a.out.display());
    writeln!(out, "direction,omega1_rad_s,amp_lp_m,amp_hp_m").map_err(io)?;
    for p in &points {
        writeln!(
            out,
            "{},{},{:e},{:e}",
            p.direction.name(),
            p.omega1,
            p.amp_lp,
            p.amp_hp
        )
        .map_err(io)?;
    }
    out.flush().map_err(io)?;
    if let Some(png) = &a.plot {
        let critical = sweep_critical_speeds(&config, a.from.min(a.to), a.from.max(a.to))?;
        plot_to(png, |p| plot::sweep(p, &points, &a.rig.preset, &critical))?;
    }
    let unsettled = points.iter().filter(|p| !p.settled).count();
    let steps: u64 = points.iter().map(|p| p.steps).sum();
    errln!(
        "rotor-rig: wrote {} points to {} ({unsettled} did not settle to {} within {} s; {steps} integration steps)",
        points.len(),
        a.out.display(),
        a.tolerance,
        a.max_settle
    );
    Ok(())
}

/// Steps per output sample of `--sample-rate` on the step `dt`: the
/// measurement's one sample grid, so its rule is the one the node uses.
fn decimation(dt: f64, sample_rate: f64) -> Result<u64, String> {
    rotor_measurement::grid::SampleGrid::new(dt, sample_rate)
        .map(|g| g.decimation())
        .map_err(|e| format!("--sample-rate {sample_rate} Hz: {e}"))
}

/// Most samples `simulate` writes: about 460 MB of CSV (one row is about
/// 230 bytes) and the plot's history in memory; 78 s at 25.6 kHz.
pub const MAX_SIMULATE_SAMPLES: f64 = 2.0e6;
/// Bytes of one `simulate` CSV row, about (for the refusal's message).
const SIMULATE_ROW_BYTES: f64 = 230.0;

/// `--duration` × `--sample-rate` within [`MAX_SIMULATE_SAMPLES`].
fn simulate_samples(duration: f64, sample_rate: f64) -> Result<u64, String> {
    finite_positive("--duration", duration)?;
    finite_positive("--sample-rate", sample_rate)?;
    let samples = (duration * sample_rate).round();
    if samples > MAX_SIMULATE_SAMPLES {
        return Err(format!(
            "--duration {duration} s at --sample-rate {sample_rate} Hz is {samples:.3e} samples \
             (about {:.0} MB of CSV); simulate writes at most {MAX_SIMULATE_SAMPLES:.0} samples \
             ({:.1} s at this rate): shorten the run or lower --sample-rate",
            samples * SIMULATE_ROW_BYTES / 1e6,
            MAX_SIMULATE_SAMPLES / sample_rate
        ));
    }
    Ok(samples as u64)
}

/// A coordinate's CSV column: its name and unit (translations in m,
/// rotations in rad).
fn coordinate_column(name: &str) -> String {
    let unit = if name.starts_with("theta") || name.starts_with("phi") {
        "rad"
    } else {
        "m"
    };
    format!("{name}_{unit}")
}

/// The integration step at which `--dampers-on-at T` switches (T within
/// the run, settle included).
fn dampers_switch(at: Option<f64>, dt: f64, total_steps: u64) -> Result<Option<u64>, String> {
    let Some(t) = at else { return Ok(None) };
    let end = total_steps as f64 * dt;
    if !(t.is_finite() && (0.0..=end).contains(&t)) {
        return Err(format!(
            "--dampers-on-at {t}: must lie within the run, 0 to {end} s (settle + duration)"
        ));
    }
    Ok(Some(rotor_model::steps_in(t, dt)))
}

/// Advances a step loop, submitting the all-dampers-on command when the
/// run reaches its step (applied at the top of that step).
struct DamperSwitch {
    at_step: Option<u64>,
    done: u64,
}

impl DamperSwitch {
    fn advance(&mut self, steps: &mut StepLoop, n: u64) -> Result<(), String> {
        if let Some(k) = self
            .at_step
            .filter(|k| (self.done..self.done + n).contains(k))
        {
            let before = k - self.done;
            steps.advance(before).map_err(|e| e.to_string())?;
            let t = steps.sim().time();
            steps
                .submit(Command::dampers(&vec![
                    true;
                    steps.sim().rig().supports().len()
                ]))
                .map_err(|e| format!("--dampers-on-at {t} s: {e}"))?;
            errln!("rotor-rig: dampers on at t = {t} s");
            steps.advance(n - before).map_err(|e| e.to_string())?;
            self.at_step = None;
        } else {
            steps.advance(n).map_err(|e| e.to_string())?;
        }
        self.done += n;
        Ok(())
    }
}

/// The linearised critical speeds (bearing at its static stiffness, as
/// `modes --bearing static`) inside a sweep's range, to mark on its plot.
fn sweep_critical_speeds(
    config: &RigConfig,
    from: f64,
    to: f64,
) -> Result<Vec<modes::CriticalSpeed>, String> {
    let rig = rotor_model::Rig::new(config);
    let speeds: Vec<f64> = (0..=200)
        .map(|i| from + (to - from) * i as f64 / 200.0)
        .collect();
    let table =
        modes::campbell(&rig, BearingTreatment::Static, &speeds).map_err(|e| e.to_string())?;
    Ok(modes::critical_speeds(&table, config.drive.speed_ratio))
}

/// `rotor-rig simulate`.
pub fn simulate(a: &SimulateArgs) -> Result<(), String> {
    let config = a.rig.load()?.rig;
    let samples = simulate_samples(a.duration, a.sample_rate)?;
    if !(a.settle.is_finite() && a.settle >= 0.0) {
        return Err(format!("--settle {} must be finite and >= 0", a.settle));
    }
    if !(a.speed.is_finite() && a.speed >= 0.0) {
        return Err(format!("--speed {} must be finite and >= 0", a.speed));
    }
    let mut steps = plant_at(&config, a.speed)?;
    let every = decimation(steps.sim().dt(), a.sample_rate)?;
    let settle_steps = steps.sim().steps_for(a.settle);
    let total_steps = settle_steps + samples * every;
    let switch = dampers_switch(a.dampers_on_at, steps.sim().dt(), total_steps)?;
    let mut switcher = DamperSwitch {
        at_step: switch,
        done: 0,
    };
    let bar = progress(total_steps, "simulate");
    for chunk in chunks(settle_steps, every.max(1024)) {
        switcher.advance(&mut steps, chunk)?;
        bar.inc(chunk);
    }
    let mut history = plot::History::default();
    let mut out = create(&a.out)?;
    let io = |e: std::io::Error| format!("{}: {e}", a.out.display());
    let mut header = vec!["time_s".to_string()];
    header.extend(coord::NAMES.iter().map(|n| coordinate_column(n)));
    header.extend(["bearing_fx_n".to_string(), "bearing_fy_n".to_string()]);
    writeln!(out, "{}", header.join(",")).map_err(io)?;
    for _ in 0..samples {
        switcher.advance(&mut steps, every)?;
        bar.inc(every);
        let o = steps.sim().observe();
        let mut row = format!("{:.9}", o.time);
        for v in &o.state[..coord::NAMES.len()] {
            row.push_str(&format!(",{v:e}"));
        }
        row.push_str(&format!(
            ",{:e},{:e}",
            o.forces.bearing.fx, o.forces.bearing.fy
        ));
        writeln!(out, "{row}").map_err(io)?;
        history.push(&o);
    }
    out.flush().map_err(io)?;
    bar.finish_and_clear();
    if let Some(png) = &a.plot {
        let sim = steps.sim();
        let drive = sim.drive.at(sim.time());
        let lines = rotor_model::frequencies::CharacteristicFrequencies::new(
            drive.lp.speed,
            drive.hp.speed,
            config.bearing.rollers,
            config.bearing.inner_radius,
            config.bearing.outer_radius,
        );
        let switched_at = switch.map(|k| k as f64 * sim.dt());
        plot_to(png, |p| {
            plot::simulation(
                p,
                &history,
                a.sample_rate,
                &lines,
                config.defect.present,
                switched_at,
            )
        })?;
    }
    errln!(
        "rotor-rig: wrote {samples} samples at {} Hz to {}",
        a.sample_rate,
        a.out.display()
    );
    Ok(())
}

/// `rotor-rig modes`.
pub fn modes(a: &ModesArgs) -> Result<(), String> {
    let config = a.rig.load()?.rig;
    let rig = rotor_model::Rig::new(&config);
    let treatment = match a.bearing {
        BearingArg::Stiff => BearingTreatment::Stiff,
        BearingArg::Static => BearingTreatment::Static,
    };
    let found = modes::modes(&rig, treatment, a.speed).map_err(|e| e.to_string())?;
    let mut critical = Vec::new();
    if let (Some(from), Some(to)) = (a.from, a.to) {
        if !(from.is_finite() && to.is_finite() && from >= 0.0 && to > from) {
            return Err(format!("--from {from} --to {to}: need 0 <= from < to"));
        }
        let speeds: Vec<f64> = (0..=200)
            .map(|i| from + (to - from) * i as f64 / 200.0)
            .collect();
        let table = modes::campbell(&rig, treatment, &speeds).map_err(|e| e.to_string())?;
        critical = modes::critical_speeds(&table, config.drive.speed_ratio);
        if let Some(png) = &a.campbell {
            plot_to(png, |p| {
                plot::campbell(p, &table, config.drive.speed_ratio, &critical)
            })?;
        }
    }
    if a.json {
        let doc = serde_json::json!({
            "preset": a.rig.preset,
            "lp_speed_rad_s": a.speed,
            "bearing": treatment,
            "natural_frequencies_hz": found.iter().map(|m| m.frequency_hz).collect::<Vec<_>>(),
            "modes": found,
            "critical_speeds": critical,
        });
        outln!("{doc}")?;
    } else {
        outln!(
            "# modes at LP speed {} rad/s, bearing {:?}",
            a.speed,
            treatment
        )?;
        outln!(
            "{:>4} {:>12} {:>10} {:>10}",
            "#",
            "freq_hz",
            "whirl",
            "damping"
        )?;
        for (i, m) in found.iter().enumerate() {
            outln!(
                "{:>4} {:>12.3} {:>10} {:>10.5}",
                i + 1,
                m.frequency_hz,
                format!("{:?}", m.whirl).to_lowercase(),
                m.damping_ratio
            )?;
        }
        for c in &critical {
            outln!(
                "critical: 1x{} meets mode {} ({:?}) at {:.1} rad/s ({:.2} Hz)",
                c.excitation.to_uppercase(),
                c.mode_index + 1,
                c.whirl,
                c.lp_speed,
                c.frequency_hz
            )?;
        }
    }
    Ok(())
}

/// RMS amplitudes of both discs after settling at `speed` with step `dt`.
fn settled_amplitudes(
    config: &RigConfig,
    dt: f64,
    speed: f64,
    settle: f64,
    window: f64,
) -> Result<(f64, f64), String> {
    let mut config = config.clone();
    config.solver.time_step = dt;
    let mut steps = plant_at(&config, speed)?;
    let settle_steps = steps.sim().steps_for(settle);
    steps.advance(settle_steps).map_err(|e| e.to_string())?;
    let n = steps.sim().steps_for(window) as usize;
    let mut buf: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    // The window's samples are the states after each step: the instants
    // at the start of steps 2 … n + 1.
    for _ in 0..n {
        steps.advance(1).map_err(|e| e.to_string())?;
        let s = steps.sim().state();
        for (b, i) in buf
            .iter_mut()
            .zip([coord::X1, coord::Y1, coord::X2, coord::Y2])
        {
            b.push(s[i]);
        }
    }
    let lp = orbit_rms(&buf[0], &buf[1]).map_err(|e| e.to_string())?;
    let hp = orbit_rms(&buf[2], &buf[3]).map_err(|e| e.to_string())?;
    Ok((lp, hp))
}

/// `rotor-rig step-study`.
pub fn step_study(a: &StepStudyArgs) -> Result<(), String> {
    let config = a.rig.load()?.rig;
    finite_positive("--dt", a.dt)?;
    if a.points < 1 {
        return Err("--points must be at least 1".to_string());
    }
    outln!(
        "# RK4 step study: dt = {:e} s against dt/8, settle {} s, window {} s",
        a.dt,
        a.settle,
        a.window
    )?;
    outln!(
        "{:>12} {:>14} {:>14} {:>12} {:>12}",
        "omega1",
        "amp_lp_m",
        "amp_hp_m",
        "rel_err_lp",
        "rel_err_hp"
    )?;
    let mut worst: f64 = 0.0;
    for i in 0..a.points {
        let w = if a.points == 1 {
            a.from
        } else {
            a.from + (a.to - a.from) * i as f64 / (a.points - 1) as f64
        };
        let coarse = settled_amplitudes(&config, a.dt, w, a.settle, a.window)?;
        let fine = settled_amplitudes(&config, a.dt / 8.0, w, a.settle, a.window)?;
        let e_lp = (coarse.0 - fine.0).abs() / fine.0;
        let e_hp = (coarse.1 - fine.1).abs() / fine.1;
        worst = worst.max(e_lp).max(e_hp);
        outln!(
            "{w:>12.2} {:>14.6e} {:>14.6e} {e_lp:>12.3e} {e_hp:>12.3e}",
            fine.0,
            fine.1
        )?;
    }
    outln!("worst relative RMS error: {worst:.3e}")?;
    Ok(())
}

/// `rotor-rig envelope`.
pub fn envelope(a: &EnvelopeArgs) -> Result<(), String> {
    use rotor_analysis::envelope::envelope_spectrum;
    use rotor_analysis::fault_lines::{fault_lines, read_line, search_half_width_hz};
    use rotor_measurement::sensors::SensorBank;
    use rotor_model::frequencies::CharacteristicFrequencies;

    let setup = a.rig.load()?;
    let config = &setup.rig;
    finite_positive("--duration", a.duration)?;
    if !(a.speed.is_finite() && a.speed >= 0.0 && a.settle.is_finite() && a.settle >= 0.0) {
        return Err("--speed and --settle must be finite and >= 0".to_string());
    }
    let known: Vec<String> = config.supports.positions().map(|p| p.cli_name()).collect();
    let support = known.iter().position(|n| *n == a.support).ok_or_else(|| {
        format!(
            "--support {}: expected one of this rig's supports: {}",
            a.support,
            known.join(", ")
        )
    })?;
    let axis = match a.axis.as_str() {
        "x" => 0,
        "y" => 1,
        other => return Err(format!("--axis {other}: expected x or y")),
    };
    let band = (a.band[0], a.band[1]);
    let mut steps = plant_at(config, a.speed)?;
    let mut bank = SensorBank::new(
        config.solver.time_step,
        &setup.acquisition,
        &setup.sensors,
        config,
    )
    .map_err(|e| e.to_string())?;
    let fs = bank.sample_rate_hz();
    let settle_steps = steps.sim().steps_for(a.settle);
    let samples = (a.duration * fs).round() as usize;
    let bar = progress(settle_steps + steps.sim().steps_for(a.duration), "envelope");
    let mut signal = Vec::with_capacity(samples);
    let mut step = 0_u64;
    while signal.len() < samples {
        // The chain runs through the settling too, so its filters are
        // settled; it reads each step's start instant (RK4's first stage,
        // no extra evaluation).
        let chunk = 1024;
        steps
            .run(chunk, |rig, instant| {
                step += 1;
                if let Some(frame) = bank.push(instant, rig) {
                    if step > settle_steps && signal.len() < samples {
                        signal.push(frame.accel[support][axis]);
                    }
                }
                Ok::<(), std::convert::Infallible>(())
            })
            .map_err(|e| match e {
                LoopError::Sim(e) => e.to_string(),
                LoopError::Observer(never) => match never {},
            })?;
        bar.inc(chunk);
    }
    bar.finish_and_clear();
    let sim = steps.sim();
    let spectrum = envelope_spectrum(&signal, fs, band).map_err(|e| e.to_string())?;
    let drive = sim.drive.at(sim.time());
    let lines = CharacteristicFrequencies::new(
        drive.lp.speed,
        drive.hp.speed,
        config.bearing.rollers,
        config.bearing.inner_radius,
        config.bearing.outer_radius,
    );
    if let Some(path) = &a.out {
        let mut out = create(path)?;
        let io = |e: std::io::Error| format!("{}: {e}", path.display());
        writeln!(out, "frequency_hz,amplitude_m_s2").map_err(io)?;
        for (f, v) in spectrum.freqs_hz.iter().zip(&spectrum.amplitude) {
            writeln!(out, "{f},{v:e}").map_err(io)?;
        }
        out.flush().map_err(io)?;
        errln!("rotor-rig: wrote {}", path.display());
    }
    let faults = fault_lines(config, &lines);
    let slip = config.bearing.slip;
    if let Some(png) = &a.plot {
        let title = format!(
            "{} housing {} — envelope {:.0}–{:.0} Hz, ω1 = {} rad/s, {}, realism {}, slip {:.1} %",
            a.support,
            a.axis,
            band.0,
            band.1,
            a.speed,
            fault_summary(config),
            realism_name(setup.realism),
            100.0 * slip,
        );
        plot_to(png, |p| {
            plot::envelope(p, &spectrum, &lines, &faults, &title)
        })?;
    }
    // One line per mark: where rolling without slip puts it, and the peak
    // sought where slip puts it (fault_lines::search_half_width_hz).
    for line in &faults {
        let half = search_half_width_hz(line.kinematic_hz, slip, spectrum.bin_hz);
        match read_line(&spectrum, line.kinematic_hz, half) {
            Some(r) => outln!(
                "{} ({}) = {:.2} Hz: envelope peak {:.4e} m/s^2 at {:.2} Hz (sought within ±{:.2} Hz), {} over its floor",
                line.label,
                line.location.name(),
                line.kinematic_hz,
                r.amplitude,
                r.found_hz,
                half,
                r.over_floor_db
                    .map_or_else(|| "no floor".to_string(), |db| format!("{db:.1} dB")),
            )?,
            None => outln!(
                "{} ({}) = {:.2} Hz: outside the spectrum",
                line.label,
                line.location.name(),
                line.kinematic_hz
            )?,
        }
    }
    Ok(())
}

/// "defect absent", or the present local defects' locations ("defect
/// inner + roller"), or a waviness.
fn fault_summary(config: &RigConfig) -> String {
    let local = rotor_analysis::fault_lines::faulty_locations(config);
    let wavy = std::iter::once(&config.defect)
        .chain(config.defects.iter())
        .any(|d| d.present && d.waviness > 0);
    match (local.is_empty(), wavy) {
        (true, false) => "defect absent".to_string(),
        (true, true) => "waviness".to_string(),
        (false, w) => {
            let names: Vec<&str> = local.iter().map(|l| l.name()).collect();
            format!(
                "defect {}{}",
                names.join(" + "),
                if w { " + waviness" } else { "" }
            )
        }
    }
}

/// The realism level as the rig file spells it.
fn realism_name(realism: rotor_measurement::config::Realism) -> &'static str {
    use rotor_measurement::config::Realism;
    match realism {
        Realism::Paper => "paper",
        Realism::Lab => "lab",
        Realism::Engine => "engine",
    }
}
