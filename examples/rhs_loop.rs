//! Calls the right-hand side in a loop, for profilers (perf, callgrind).
use rotor_rig::config::RigConfig;
use rotor_rig::sim::Simulation;
fn main() {
    let preset = std::env::args().nth(1).unwrap_or_else(|| "sfd".into());
    let config = RigConfig::preset(&preset, &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    sim.advance(0.5).expect("stable");
    let drive = sim.drive.at(sim.time());
    let s = *sim.state();
    let mut ds = [0.0; 16];
    let mut acc = 0.0;
    for i in 0..20_000_000u64 {
        let mut st = s;
        st[0] += (i & 7) as f64 * 1e-9;
        sim.rig
            .derivatives(std::hint::black_box(&st), &drive, &mut ds);
        acc += ds[9];
    }
    let (_, f) = sim.rig.accelerations(&s, &drive);
    println!("{acc} loaded={}", f.bearing.rollers_loaded);
}
#[allow(dead_code)]
fn loaded() {}
