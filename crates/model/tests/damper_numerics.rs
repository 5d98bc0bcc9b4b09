//! The damper's numerics (PHYSICS.md §8.2): the stiffness bound the step
//! is sub-divided by, stability and energy from states far beyond the wall,
//! a switch-on at any orbit that stores no energy, and the dampers computed
//! side by side (`DamperBank`) against the polar form of §4.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotor_model::config::RigConfig;
use rotor_model::damper::{polar_film_force, DamperBank, SqueezeFilmDamper};
use rotor_model::drive::Drive;
use rotor_model::sim::Simulation;
use rotor_model::{Rig, Rotor, ShaftPoint, State, DOF, MAX_SUPPORTS};

fn unforced_sfd() -> RigConfig {
    let mut c = RigConfig::preset("sfd", &[]).unwrap();
    c.unbalance.lp_eccentricity = 0.0;
    c.unbalance.hp_eccentricity = 0.0;
    c.gravity = 0.0;
    c
}

/// ∂F/∂v of the film at a journal state by central differences (2×2,
/// rows: fx, fy; columns: vx, vy).
fn film_jacobian(d: &SqueezeFilmDamper, x: f64, y: f64, vx: f64, vy: f64) -> [[f64; 2]; 2] {
    let wall = f64::INFINITY; // the film alone
                              // Large enough that the film integrals' rounding (amplified near
                              // the wall) stays below the difference, small for truncation.
    let h = 1e-5 * vx.hypot(vy);
    let f = |vx, vy| {
        let f = d.force(x, y, vx, vy, wall);
        [f.fx, f.fy]
    };
    let (px, mx) = (f(vx + h, vy), f(vx - h, vy));
    let (py, my) = (f(vx, vy + h), f(vx, vy - h));
    let col = |p: [f64; 2], m: [f64; 2]| [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)];
    let (cx, cy) = (col(px, mx), col(py, my));
    [[cx[0], cy[0]], [cx[1], cy[1]]]
}

#[test]
fn film_jacobian_is_a_symmetric_damping_matrix_within_the_bound() {
    // The stability argument of §8.2: the film force is −D·v with D
    // symmetric positive semi-definite (homogeneous of degree one in v, the
    // moving ends of the squeezed half carry no pressure), and D's largest
    // eigenvalue is at most `damping_bound`.
    let c = RigConfig::preset("sfd", &[]).unwrap();
    let d = SqueezeFilmDamper::new(&c.dampers["lp_front"], &c.dampers.wall);
    let mut rng = ChaCha8Rng::seed_from_u64(81);
    let mut tightest = 0.0_f64;
    for _ in 0..5000 {
        let eps = rng.gen_range(0.0..3.0);
        let psi = rng.gen_range(0.0..std::f64::consts::TAU);
        let (x, y) = (eps * d.clearance * psi.cos(), eps * d.clearance * psi.sin());
        let (vx, vy) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let j = film_jacobian(&d, x, y, vx, vy);
        let f = d.force(x, y, vx, vy, f64::INFINITY);
        let scale = j.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        // Euler's theorem for degree one: F = J·v.
        let (jvx, jvy) = (j[0][0] * vx + j[0][1] * vy, j[1][0] * vx + j[1][1] * vy);
        let speed = vx.hypot(vy);
        assert!(
            (jvx - f.fx).abs() <= 1e-5 * scale * speed,
            "{jvx} vs {}",
            f.fx
        );
        assert!(
            (jvy - f.fy).abs() <= 1e-5 * scale * speed,
            "{jvy} vs {}",
            f.fy
        );
        assert!(
            (j[0][1] - j[1][0]).abs() <= 1e-5 * scale,
            "{j:?} ε={eps} ψ={psi} v=({vx},{vy})"
        );
        // Eigenvalues of −J (symmetric): both ≥ 0, the larger ≤ the bound.
        let (a, b, cc) = (-j[0][0], -0.5 * (j[0][1] + j[1][0]), -j[1][1]);
        let mean = 0.5 * (a + cc);
        let radius = (0.25 * (a - cc).powi(2) + b * b).sqrt();
        let (low, high) = (mean - radius, mean + radius);
        let bound = d.damping_bound(eps);
        assert!(low >= -1e-5 * scale, "not dissipative: {low} at ε = {eps}");
        assert!(high <= bound, "{high} above the bound {bound} at ε = {eps}");
        tightest = tightest.max(high / bound);
    }
    println!("largest film eigenvalue / bound: {tightest:.3}");
    // A bound far above the film would sub-step for nothing.
    assert!(tightest > 0.4, "{tightest}");
}

/// A state of preset `sfd` with the journals at up to about 3·cl and
/// moving at up to about 1 m/s: discs and tilts drawn so that the points
/// a metre along the shafts get that far.
fn violent_state(rng: &mut ChaCha8Rng, rig: &Rig) -> State {
    let cl = rig.dampers()[0].clearance;
    let mut s = [0.0; 16];
    for (i, v) in s.iter_mut().enumerate() {
        let scale = if i < DOF { 1.5 * cl } else { 0.5 };
        *v = scale * rng.gen_range(-1.0..1.0);
    }
    s
}

/// Every step from `sim` (the dampers on) for `steps` steps: finite, and
/// the energy never grows (to rounding); returns (initial, final) energy
/// and the most sub-steps a step took.
fn run_energy(sim: &mut Simulation, steps: usize) -> (f64, f64, u32) {
    let e0 = sim.mechanical_energy();
    let mut e_prev = e0;
    let mut most = 0;
    for k in 0..steps {
        most = most.max(sim.substeps_needed());
        sim.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
        let e = sim.mechanical_energy();
        assert!(
            e <= e_prev * (1.0 + 1e-9),
            "step {k}: energy grew from {e_prev:e} to {e:e}"
        );
        e_prev = e;
    }
    (e0, e_prev, most)
}

#[test]
fn stable_and_passive_from_states_far_beyond_the_wall() {
    // At rest (the bearing is conservative then) and spinning at 600 rad/s
    // without the bearing (gyroscopic moments do no work), all three dampers
    // on: 200 states with journals out to about 3·cl at about 1 m/s.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (mut widest, mut fastest, mut substepped, mut contacts) = (0.0_f64, 0.0_f64, 0, 0);
    let mut most_substeps = 0;
    for (speed, bearing) in [(0.0, true), (600.0, false)] {
        let mut c = unforced_sfd();
        c.enable_dampers(&["lp-front".into(), "lp-rear".into(), "hp-front".into()])
            .unwrap();
        if !bearing {
            c.bearing.contact_stiffness = 0.0;
        }
        let rig = Rig::new(&c);
        for _ in 0..100 {
            let s0 = violent_state(&mut rng, &rig);
            for sup in rig.supports().iter() {
                let (x, y) = sup.point.of(&s0[..DOF]);
                let (vx, vy) = sup.point.of(&s0[DOF..]);
                widest = widest.max(x.hypot(y) / rig.dampers()[0].clearance);
                fastest = fastest.max(vx.hypot(vy));
            }
            // A plant built at a state seats each wall at its journal; the
            // journals then fly outward into them at up to 1 m/s.
            let mut sim = Simulation::from_state(rig.clone(), s0, Drive::constant(speed, 1.3));
            let (e0, e1, most) = run_energy(&mut sim, 1500);
            most_substeps = most_substeps.max(most);
            assert!(e1 < e0, "damped: energy must fall ({e0:e} → {e1:e})");
            substepped += sim.substepped_steps();
            contacts += sim.wall_contacts();
        }
    }
    println!(
        "journals out to ε = {widest:.2} at up to {fastest:.2} m/s: {substepped} sub-stepped steps (at most {most_substeps} sub-steps), {contacts} wall contacts"
    );
    assert!(widest > 2.5 && fastest > 0.8, "{widest} {fastest}");
    assert!(
        substepped > 0 && contacts > 0,
        "the wall and the stiff film were met"
    );
}

#[test]
fn switching_on_beyond_the_wall_stores_no_energy_and_the_orbit_comes_inside() {
    let c = unforced_sfd();
    let rig = Rig::new(&c);
    let mut rng = ChaCha8Rng::seed_from_u64(88);
    for _ in 0..20 {
        let s0 = violent_state(&mut rng, &rig);
        let mut sim = Simulation::from_state(rig.clone(), s0, Drive::constant(0.0, 1.3));
        assert_eq!(*sim.dampers_on(), [false; 3]);
        let before = sim.mechanical_energy();
        sim.set_dampers(rotor_model::PerSupport::filled(3, true));
        assert_eq!(sim.mechanical_energy(), before, "the switch stores nothing");
        let walls = sim.walls();
        let nominal = sim.rig().nominal_walls();
        let offsets = sim.rig().journal_offsets(&sim.state()[..DOF]);
        for i in 0..3 {
            assert_eq!(walls[i], nominal[i].max(offsets[i]));
        }
        run_energy(&mut sim, 2000);
        // The film takes the orbit in; the walls follow it back to nominal.
        sim.advance(0.3).unwrap();
        assert_eq!(sim.walls(), nominal, "{:?}", sim.walls());
        let peaks = sim.journal_peaks();
        sim.restart_journal_peaks();
        sim.advance(0.05).unwrap();
        let later = sim.journal_peaks();
        for i in 0..3 {
            assert!(
                later[i] < 0.95 && later[i] <= peaks[i],
                "{later:?} after {peaks:?}"
            );
        }
    }
}

#[test]
fn no_sub_steps_where_no_damper_is_near_its_wall() {
    // Preset sfd with all three dampers on, held at 220 rad/s: its damped
    // orbit keeps every journal well inside (ε < 0.5), and every step is a
    // single RK4 step.
    let mut c = RigConfig::preset("sfd", &[]).unwrap();
    c.enable_dampers(&["lp-front".into(), "lp-rear".into(), "hp-front".into()])
        .unwrap();
    c.drive.initial_lp_speed = 220.0;
    let mut sim = Simulation::new(&c);
    sim.advance(1.0).unwrap();
    sim.restart_journal_peaks();
    let before = sim.substepped_steps();
    sim.advance(0.5).unwrap();
    let peaks = sim.journal_peaks();
    println!("journal peaks at 220 rad/s: {peaks:?}");
    assert!(peaks.iter().all(|&e| e < 0.5), "{peaks:?}");
    assert_eq!(sim.substepped_steps(), before);
    assert_eq!(sim.wall_contacts(), 0);
}

/// The polar form of PHYSICS.md §4 for one damper, turned into the fixed
/// frame: `polar_film_force` at ε = min(e/cl, ε_lim) plus the wall spring
/// −k_wall·(e − wall) beyond the wall, from the journal's polar
/// coordinates (e, ψ, ė, eψ̇).
fn polar_oracle(d: &SqueezeFilmDamper, x: f64, y: f64, vx: f64, vy: f64, wall: f64) -> [f64; 2] {
    let e = x.hypot(y);
    let (cp, sp) = (x / e, y / e);
    let (e_dot, e_psi_dot) = (vx * cp + vy * sp, vy * cp - vx * sp);
    let eps = (e / d.clearance).min(d.eps_limit);
    let (mut fr, ft) = polar_film_force(d.coeff, eps, e_dot, e_psi_dot);
    if e > wall {
        fr -= d.wall_stiffness * (e - wall);
    }
    [fr * cp - ft * sp, fr * sp + ft * cp]
}

#[test]
fn damper_bank_equals_the_polar_form_for_every_lane_count() {
    // 1 to 6 dampers (one block of four lanes and a second one), each with
    // its own film, limit and wall, on alternating rotors at their own
    // axial places, switched on in random subsets; journals out to
    // ε = 1.2 (held film and wall contact included) in every direction.
    let c = RigConfig::preset("sfd", &[]).unwrap();
    let base = SqueezeFilmDamper::new(&c.dampers["lp_front"], &c.dampers.wall);
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let (mut worst, mut widest, mut compared, mut held, mut contacts) = (0.0_f64, 0.0_f64, 0, 0, 0);
    for n in 1..=MAX_SUPPORTS {
        let dampers: Vec<SqueezeFilmDamper> = (0..n)
            .map(|i| {
                let k = i as f64;
                SqueezeFilmDamper {
                    coeff: base.coeff * (1.0 + 0.3 * k),
                    clearance: base.clearance * (1.0 + 0.15 * k),
                    eps_limit: 0.95 - 0.04 * k,
                    wall_stiffness: base.wall_stiffness * (1.0 + k),
                }
            })
            .collect();
        let points: Vec<ShaftPoint> = (0..n)
            .map(|i| ShaftPoint {
                rotor: if i % 2 == 0 { Rotor::Lp } else { Rotor::Hp },
                axial: 0.4 * (i as f64 + 1.0) * if i % 3 == 0 { 1.0 } else { -1.0 },
            })
            .collect();
        let bank = DamperBank::new(&dampers, &points);
        assert_eq!(bank.len(), n);
        for _ in 0..2000 {
            // Each journal's offset is set through its rotor's disc
            // coordinates; two journals on one rotor move together, so the
            // tilts are drawn and the disc offset fitted to the first.
            let mut q = [0.0; DOF];
            let mut v = [0.0; DOF];
            for (i, x) in q.iter_mut().enumerate() {
                let tilt = matches!(i % 4, 2 | 3);
                *x = rng.gen_range(-1.0..1.0) * base.clearance * if tilt { 0.6 } else { 1.2 };
            }
            for x in v.iter_mut() {
                *x = rng.gen_range(-0.05..0.05);
            }
            let at_rest = rng.gen_bool(0.05);
            if at_rest {
                v = [0.0; DOF];
            }
            let walls: Vec<f64> = dampers
                .iter()
                .map(|d| d.nominal_wall() * rng.gen_range(1.0..1.1))
                .collect();
            let on: Vec<bool> = (0..n).map(|_| rng.gen_bool(0.7)).collect();
            let mut seen = Vec::new();
            bank.forces(&q, &v, &walls, &on).each(&on, |i, f| {
                seen.push(i);
                let (x, y) = points[i].of(&q);
                let (vx, vy) = points[i].of(&v);
                let d = &dampers[i];
                let e = x.hypot(y);
                let [ex, ey] = polar_oracle(d, x, y, vx, vy, walls[i]);
                let scale = ex.hypot(ey);
                let error = (f.fx - ex).hypot(f.fy - ey);
                // In contact the spring's k·(e − wall) takes e's rounding
                // (a few ulp of e, times k_wall) on top of the film's.
                let wall_rounding = if e > walls[i] {
                    d.wall_stiffness * 4.0 * f64::EPSILON * e
                } else {
                    0.0
                };
                if at_rest && e <= walls[i] {
                    assert!(f.fx == 0.0 && f.fy == 0.0, "at rest: {f:?}");
                } else {
                    // 4e-12: near ε_lim the closed form's terms cancel
                    // (measured worst 1.05e-12 over these states).
                    assert!(
                        error <= 4e-12 * scale + wall_rounding,
                        "n={n} damper {i} ε={}: ({}, {}) vs ({ex}, {ey})",
                        e / d.clearance,
                        f.fx,
                        f.fy
                    );
                    if e <= walls[i] {
                        worst = worst.max(error / scale);
                    }
                }
                assert_eq!(f.wall_contact, e > walls[i]);
                // The lanes (AVX2 where the processor has it) compute the
                // one-damper formula's operations: the same bits.
                assert_eq!(f, d.force(x, y, vx, vy, walls[i]), "damper {i} of {n}");
                widest = widest.max(e / d.clearance);
                compared += 1;
                held += usize::from(e > d.eps_limit * d.clearance);
                contacts += usize::from(f.wall_contact);
            });
            let expected: Vec<usize> = (0..n).filter(|&i| on[i]).collect();
            assert_eq!(seen, expected, "forces of exactly the dampers on, in order");
        }
    }
    println!(
        "{compared} damper forces against the polar form, ε up to {widest:.2}, {held} held at the limit, {contacts} wall contacts: worst relative error of the film {worst:.2e}"
    );
    assert!(
        held > 1000 && contacts > 1000 && widest > 1.2,
        "{held} {contacts} {widest}"
    );
}
