//! Calls the right-hand side in a loop, for profilers (perf, callgrind):
//! `cargo run --release -p rotor-model --example rhs_loop -- sfd`.
use rotor_model::config::RigConfig;
use rotor_model::sim::Simulation;
fn main() {
    let preset = std::env::args().nth(1).unwrap_or_else(|| "sfd".into());
    let config = RigConfig::preset(&preset, &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    sim.advance(0.5).expect("stable");
    let phases = sim.rig().phases(&sim.drive.at(sim.time()));
    let on = sim.dampers_on();
    let s = *sim.state();
    let mut ds = [0.0; 16];
    let mut acc = 0.0;
    for i in 0..20_000_000u64 {
        let mut st = s;
        st[0] += (i & 7) as f64 * 1e-9;
        sim.rig()
            .derivatives(std::hint::black_box(&st), &phases, on, &mut ds);
        acc += ds[9];
    }
    let (_, f) = sim.rig().accelerations(&s, &phases, on);
    println!("{acc} loaded={}", f.bearing.rollers_loaded);
}
