//! The step loop against a reference run of the model as it was before its
//! speed work (tests/data/README.md): after 0.5 s the state may differ only
//! by rounding, far below the step's own error (8.4e-5, README "Step size").

use rotor_model::config::RigConfig;
use rotor_model::sim::Simulation;
use rotor_model::{State, DOF, STATE_LEN};

const REFERENCE: &str = include_str!("data/state_0p5s.txt");

/// Largest deviation accepted. Rounding differences (a power law computed
/// another way, trigonometry by recurrence, sums in another order) grow to
/// about 1e-12 over the run; the step error is 8.4e-5.
const TOLERANCE: f64 = 1e-9;

/// One line of the reference file.
struct Reference {
    preset: String,
    dampers: bool,
    steps: u64,
    state: State,
}

fn references() -> Vec<Reference> {
    REFERENCE
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let field = |key: &str| {
                line.split_whitespace()
                    .find_map(|w| w.strip_prefix(key))
                    .unwrap_or_else(|| panic!("no `{key}` in {line}"))
            };
            let preset = line.split_whitespace().next().unwrap().to_string();
            let values = line.split_once("state=[").unwrap().1.trim_end_matches(']');
            let state: Vec<f64> = values
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect();
            Reference {
                preset,
                dampers: field("dampers=").parse().unwrap(),
                steps: field("steps=").parse().unwrap(),
                state: state.try_into().expect("16 components"),
            }
        })
        .collect()
}

/// The state's components in groups of one kind and unit: disc
/// displacements, tilts, disc velocities, tilt rates.
const GROUPS: [[usize; 4]; 4] = [
    [0, 1, 4, 5],
    [2, 3, 6, 7],
    [DOF, DOF + 1, DOF + 4, DOF + 5],
    [DOF + 2, DOF + 3, DOF + 6, DOF + 7],
];

/// max over components of |new − old| / max |old| over the component's
/// group, so a component near zero is judged on its group's scale.
pub fn grouped_relative_deviation(new: &State, old: &State) -> f64 {
    let mut worst = 0.0_f64;
    for group in GROUPS {
        let scale = group.iter().fold(0.0_f64, |m, &i| m.max(old[i].abs()));
        for i in group {
            worst = worst.max((new[i] - old[i]).abs() / scale);
        }
    }
    worst
}

#[test]
fn groups_cover_the_state_once() {
    let mut seen = [false; STATE_LEN];
    for i in GROUPS.iter().flatten() {
        assert!(!seen[*i]);
        seen[*i] = true;
    }
    assert!(seen.iter().all(|&s| s));
}

#[test]
fn state_after_half_a_second_matches_the_reference_run() {
    let runs = references();
    assert_eq!(runs.len(), 3);
    for r in runs {
        let mut config = RigConfig::preset(&r.preset, &[]).expect("preset");
        if r.dampers {
            let all = ["lp-front", "lp-rear", "hp-front"].map(String::from);
            config.enable_dampers(&all).expect("damper names");
        }
        let mut sim = Simulation::new(&config);
        sim.advance(0.5).unwrap();
        assert_eq!(sim.steps(), r.steps);
        let deviation = grouped_relative_deviation(sim.state(), &r.state);
        println!(
            "{} dampers={}: grouped relative deviation {deviation:.3e}",
            r.preset, r.dampers
        );
        assert!(
            deviation <= TOLERANCE,
            "{} dampers={}: deviation {deviation:e} from the reference",
            r.preset,
            r.dampers
        );
    }
}
