//! The bearing's unit tests: contact law, loaded arc, defect profiles and
//! the cage phase against closed forms.

use super::*;
use crate::config::{DefectLocation, RigConfig};
use std::f64::consts::PI;

fn profile() -> DefectProfile {
    DefectProfile {
        depth: 20e-6,
        span: 1.0,
        initial_angle: 0.0,
        location: DefectLocation::Inner,
        waves: 0,
    }
}

#[test]
fn defect_depth_at_corners_and_ramps() {
    let d = profile();
    assert_eq!(d.depth_at(0.0), 0.0);
    assert!((d.depth_at(0.05) - 10e-6).abs() < 1e-18); // half way up the leading ramp
    assert!((d.depth_at(0.1) - 20e-6).abs() < 1e-18); // corner
    assert_eq!(d.depth_at(0.5), 20e-6);
    assert_eq!(d.depth_at(0.9), 20e-6); // corner
    assert!((d.depth_at(0.95) - 10e-6).abs() < 1e-18);
    assert!(d.depth_at(1.0).abs() < 1e-18);
    assert_eq!(d.depth_at(1.0001), 0.0);
    assert_eq!(d.depth_at(3.0), 0.0);
}

#[test]
fn defect_span_is_length_over_inner_radius() {
    let cfg = RigConfig::preset("defect", &[]).unwrap();
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let d = b.defect.unwrap();
    assert!((d.span - 10e-3 / 0.058).abs() < 1e-15);
}

#[test]
fn force_is_minus_gradient_of_potential() {
    let cfg = RigConfig::preset("sfd", &[]).unwrap();
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let (dx, dy, a1, a2) = (12e-6, -41e-6, 0.3, 1.7);
    let h = 1e-10;
    let gx = (b.potential_energy(dx + h, dy, a1, a2) - b.potential_energy(dx - h, dy, a1, a2))
        / (2.0 * h);
    let gy = (b.potential_energy(dx, dy + h, a1, a2) - b.potential_energy(dx, dy - h, a1, a2))
        / (2.0 * h);
    let f = b.force(dx, dy, a1, a2);
    // dU/d(dx) is the force on the inner ring's displacement, i.e. on HP.
    assert!(
        (f.fx - gx).abs() < 1e-6 * f.fx.abs().max(1.0),
        "{} {}",
        f.fx,
        gx
    );
    assert!(
        (f.fy - gy).abs() < 1e-6 * f.fy.abs().max(1.0),
        "{} {}",
        f.fy,
        gy
    );
    assert!(f.rollers_loaded > 0);
}

#[test]
fn single_roller_line_contact_closed_form() {
    // A displacement along one roller's direction loads it, and only it
    // when the others point away: F = Kb·(d − δ0)ⁿ.
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.bearing.rollers = 3;
    cfg.defect.present = false;
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let d = 5e-6;
    let f = b.force(d, 0.0, 0.0, 0.0);
    let expected = 1.0e8 * (d - 1e-6_f64).powf(10.0 / 9.0);
    assert_eq!(f.rollers_loaded, 1);
    assert!((f.fx - expected).abs() < 1e-12 * expected);
    assert!(f.fy.abs() < 1e-12 * expected);
}

#[test]
fn visiting_only_the_contact_window_misses_no_roller() {
    // Brute force over every roller, as PHYSICS.md §3 writes the sum.
    let cfg = RigConfig::preset("sfd", &[]).unwrap();
    let mut defect = cfg.defect;
    defect.present = true;
    let b = InterShaftBearing::new(&cfg.bearing, &defect);
    let nb = cfg.bearing.rollers as usize;
    let mut seed = 12345u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..2000 {
        let (e, psi) = (80e-6 * uniform(), TAU * uniform());
        let (dx, dy) = (e * psi.cos(), e * psi.sin());
        let (a1, a2) = (100.0 * uniform(), 100.0 * uniform());
        let theta_c = b.cage_angle(a1, a2);
        let d = b.defect.unwrap();
        let (mut fx, mut fy) = (0.0, 0.0);
        for k in 0..nb {
            let g = TAU * k as f64 / nb as f64 + theta_c;
            let psi_k = (g - (a1 + d.initial_angle)).rem_euclid(TAU);
            let delta = dx * g.cos() + dy * g.sin() - b.clearance - d.depth_at(psi_k);
            if delta > 0.0 {
                fx += b.stiffness * delta.powf(b.exponent) * g.cos();
                fy += b.stiffness * delta.powf(b.exponent) * g.sin();
            }
        }
        let f = b.force(dx, dy, a1, a2);
        let scale = 1e-9 * (fx.hypot(fy)).max(1e-3);
        assert!(
            (f.fx - fx).abs() < scale && (f.fy - fy).abs() < scale,
            "{f:?} vs {fx} {fy}"
        );
    }
}

/// A deterministic uniform stream in [0, 1).
fn uniform_stream(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn climbing_finds_the_largest_projection() {
    let mut uniform = uniform_stream(99);
    for rollers in [1, 2, 3, 5, 8, 34, 101, 1000] {
        let mut cfg = RigConfig::preset("sfd", &[]).unwrap();
        cfg.bearing.rollers = rollers;
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let pitch = TAU / rollers as f64;
        let mut directions: Vec<f64> = (0..2000).map(|_| TAU * uniform() - PI).collect();
        // On the rollers and half way between them, where a rounded
        // angle is most easily off by one.
        for k in 0..rollers.min(200) {
            let a = k as f64 * pitch;
            directions.extend([a, a + 0.5 * pitch, a - 0.5 * pitch, a + 0.49 * pitch]);
        }
        for a in directions {
            let (u, v) = (3e-5 * a.cos(), 3e-5 * a.sin());
            let k = b.climb_to_nearest(b.roller_towards(u, v), u, v);
            let projection = |k: usize| u * b.rollers[k].cos + v * b.rollers[k].sin;
            let best = (0..b.rollers()).map(projection).fold(f64::MIN, f64::max);
            assert_eq!(projection(k), best, "{rollers} rollers, direction {a}");
        }
    }
}

/// The force summed over every roller, as PHYSICS.md §3 writes it, with
/// the force error that the sum's own rounding allows: γk = 2πk/Nb + θc
/// is rounded to ulp(γk), which moves δk by up to |d|·ulp(γk) (and the
/// defect's depth by its ramp slope times that), times the law's slope
/// Kb·n·δk^(n−1).
fn brute_force(b: &InterShaftBearing, dx: f64, dy: f64, a1: f64, a2: f64) -> (f64, f64, u32, f64) {
    let theta_c = b.cage_angle(a1, a2);
    let (mut fx, mut fy, mut loaded, mut rounding) = (0.0, 0.0, 0, 0.0);
    for k in 0..b.rollers() {
        let g = TAU * k as f64 / b.rollers() as f64 + theta_c;
        let depth = b.defect.map_or(0.0, |d| {
            d.depth_at((g - (a1 + d.initial_angle)).rem_euclid(TAU))
        });
        let delta = dx * g.cos() + dy * g.sin() - b.clearance - depth;
        if delta > 0.0 {
            fx += b.stiffness * delta.powf(b.exponent) * g.cos();
            fy += b.stiffness * delta.powf(b.exponent) * g.sin();
            loaded += 1;
            let slope = b.stiffness * b.exponent * delta.powf(b.exponent - 1.0);
            // ψk is rounded to ulp(γk) too, which moves the depth on
            // a ramp by its slope δe/(0.1Δ) times that.
            let ramp_slope = b.defect.map_or(0.0, |d| d.depth / (0.1 * d.span));
            let angle_error = 4.0 * f64::EPSILON * g.abs().max(a1.abs()).max(1.0);
            rounding += slope * (dx.hypot(dy) + ramp_slope) * angle_error;
        }
    }
    (fx, fy, loaded, rounding)
}

#[test]
fn contact_window_misses_no_roller_at_its_edges_for_any_law() {
    // Offsets barely past the clearance load one or two rollers at the
    // window's edge; many rollers, a deep defect and every contact law.
    let mut uniform = uniform_stream(2024);
    for (rollers, exponent) in [(34, 10.0 / 9.0), (200, 10.0 / 9.0), (7, 1.5), (34, 1.3)] {
        let mut cfg = RigConfig::preset("sfd", &[]).unwrap();
        cfg.bearing.rollers = rollers;
        cfg.bearing.exponent = exponent;
        cfg.defect.present = true;
        cfg.defect.length = 30e-3;
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        for i in 0..4000 {
            let e = if i % 2 == 0 {
                b.clearance * (1.0 + 1e-3 * uniform())
            } else {
                b.clearance + 60e-6 * uniform()
            };
            let psi = TAU * uniform();
            let (dx, dy) = (e * psi.cos(), e * psi.sin());
            let (a1, a2) = (200.0 * uniform() - 100.0, 200.0 * uniform() - 100.0);
            let (fx, fy, loaded, rounding) = brute_force(&b, dx, dy, a1, a2);
            let f = b.force(dx, dy, a1, a2);
            let scale = 1e-12 * fx.hypot(fy) + rounding;
            assert_eq!(f.rollers_loaded, loaded, "{rollers} rollers, e = {e:e}");
            assert!(
                (f.fx - fx).abs() <= scale && (f.fy - fy).abs() <= scale,
                "{f:?} vs {fx} {fy}"
            );
        }
    }
}

#[test]
fn the_force_does_not_depend_on_the_roller_hint() {
    // Bit for bit, for every hint; the returned roller is the first of
    // the arc in contact before the defect (loaded, its predecessor not;
    // roller 0 if all are) when any is, else the hint.
    let mut uniform = uniform_stream(7);
    for preset in ["defect", "sfd"] {
        let cfg = RigConfig::preset(preset, &[]).unwrap();
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        for _ in 0..500 {
            let (e, psi) = (b.clearance + 40e-6 * uniform(), TAU * uniform());
            let (dx, dy) = (e * psi.cos(), e * psi.sin());
            let phase = b.cage_phase(100.0 * uniform(), 100.0 * uniform());
            let reference = b.force_at(dx, dy, &phase);
            let Phasor { cos: cc, sin: sc } = phase.cage;
            let (u, v) = (dx * cc + dy * sc, dy * cc - dx * sc);
            let n = b.rollers();
            let loaded = |k: usize| b.healthy_deformation(k, u, v) > 0.0;
            let arc_starts: Vec<usize> = (0..n)
                .filter(|&k| loaded(k) && !loaded((k + n - 1) % n))
                .collect();
            let all_loaded = (0..n).all(loaded);
            for hint in (0..n).chain([n, usize::MAX]) {
                let (force, first) = b.force_near(dx, dy, &phase, hint);
                assert_eq!(force, reference, "hint {hint}");
                if all_loaded {
                    assert_eq!(first, 0);
                } else if arc_starts.is_empty() {
                    assert_eq!(first, hint);
                } else {
                    assert_eq!(arc_starts, [first], "one arc, starting there");
                }
            }
        }
    }
}

#[test]
fn defect_under_a_roller_unloads_it() {
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.bearing.rollers = 1;
    cfg.defect.initial_angle = -0.05; // roller at γ = 0 sits 0.05 rad into the groove
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let d = 15e-6; // less than δ0 + δe: the roller over the groove is free
    assert_eq!(b.force(d, 0.0, 0.0, 0.0).rollers_loaded, 0);
    cfg.defect.present = false;
    let healthy = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    assert_eq!(healthy.force(d, 0.0, 0.0, 0.0).rollers_loaded, 1);
}

/// One roller at γ = θc, pushed straight at (d, 0), on a bearing with
/// the defect `defect`; whether it carries load.
fn single_roller_loaded(defect: DefectParams, lp: f64, hp: f64) -> bool {
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.bearing.rollers = 1;
    let b = InterShaftBearing::new(&cfg.bearing, &defect);
    // Point the load along the roller, whatever the cage angle.
    let theta_c = b.cage_angle(lp, hp);
    let d = 15e-6; // less than δ0 + δe: a roller over the defect is free
    b.force(d * theta_c.cos(), d * theta_c.sin(), lp, hp)
        .rollers_loaded
        == 1
}

#[test]
fn outer_ring_defect_turns_with_the_hp_rotor() {
    // The groove's leading edge is at φ2 + φe on the outer ring:
    // whatever φ1, the roller is free exactly when γ − (φ2 + φe) lies in
    // [0, Δ], Δ = le/ro.
    let cfg = RigConfig::preset("defect", &[]).unwrap();
    let defect = DefectParams {
        location: DefectLocation::Outer,
        initial_angle: 0.3,
        ..cfg.defect
    };
    let span = defect.length / cfg.bearing.outer_radius;
    let mut uniform = uniform_stream(5);
    let (ri, ro) = (cfg.bearing.inner_radius, cfg.bearing.outer_radius);
    for _ in 0..500 {
        let (lp, hp) = (50.0 * uniform(), 50.0 * uniform());
        let theta_c = (ri * lp + ro * hp) / (ri + ro);
        let psi = (theta_c - hp - 0.3).rem_euclid(TAU);
        // Away from the groove's corners, where the ramps decide.
        let inside = psi > 0.1 * span && psi < 0.9 * span;
        let outside = psi > span + 1e-9 && psi < TAU - 1e-9;
        if inside {
            assert!(!single_roller_loaded(defect, lp, hp), "psi {psi}");
        } else if outside {
            assert!(single_roller_loaded(defect, lp, hp), "psi {psi}");
        }
    }
}

#[test]
fn roller_defect_meets_both_races_on_roller_one_only() {
    // The spot's angle on roller 1 is χ = φe + ri·(θc − φ1)/rr: it
    // unloads the roller when χ or χ − π lies in the flat of [0, Δ],
    // Δ = le/rr, and leaves the other rollers alone.
    let cfg = RigConfig::preset("defect", &[]).unwrap();
    let defect = DefectParams {
        location: DefectLocation::Roller,
        length: 1.0e-3,
        initial_angle: -0.2,
        ..cfg.defect
    };
    let (ri, ro) = (cfg.bearing.inner_radius, cfg.bearing.outer_radius);
    let rr = 0.5 * (ro - ri);
    let span = defect.length / rr;
    let mut uniform = uniform_stream(11);
    let (mut seen_outer, mut seen_inner) = (0, 0);
    for _ in 0..4000 {
        let (lp, hp) = (10.0 * uniform(), 10.0 * uniform());
        let theta_c = (ri * lp + ro * hp) / (ri + ro);
        let chi = (-0.2 + ri * (theta_c - lp) / rr).rem_euclid(TAU);
        let flat = |a: f64| a > 0.1 * span && a < 0.9 * span;
        let clear = |a: f64| a > span + 1e-6 && a < TAU - 1e-6;
        let opposite = (chi - PI).rem_euclid(TAU);
        if flat(chi) || flat(opposite) {
            seen_outer += usize::from(flat(chi));
            seen_inner += usize::from(flat(opposite));
            assert!(!single_roller_loaded(defect, lp, hp), "chi {chi}");
        } else if clear(chi) && clear(opposite) {
            assert!(single_roller_loaded(defect, lp, hp), "chi {chi}");
        }
    }
    assert!(
        seen_outer > 0 && seen_inner > 0,
        "{seen_outer} {seen_inner}"
    );
    // Roller 2 of a two-roller bearing never meets the spot.
    let mut two = cfg.bearing;
    two.rollers = 2;
    let b = InterShaftBearing::new(&two, &defect);
    let healthy = InterShaftBearing::new(
        &two,
        &DefectParams {
            present: false,
            ..defect
        },
    );
    for _ in 0..500 {
        let (lp, hp) = (10.0 * uniform(), 10.0 * uniform());
        let back = b.cage_angle(lp, hp) + PI;
        let (dx, dy) = (15e-6 * back.cos(), 15e-6 * back.sin());
        assert_eq!(b.force(dx, dy, lp, hp), healthy.force(dx, dy, lp, hp));
    }
}

#[test]
fn several_defects_add_their_depths() {
    // An inner and an outer groove under one roller: it is free at a
    // load that clears one groove's depth but not both.
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.bearing.rollers = 1;
    let inner = DefectParams {
        depth: 10e-6,
        initial_angle: -0.05,
        ..cfg.defect
    };
    let outer = DefectParams {
        location: DefectLocation::Outer,
        ..inner
    };
    let both = InterShaftBearing::with_defects(&cfg.bearing, &inner, &[outer]);
    let one = InterShaftBearing::new(&cfg.bearing, &inner);
    let d = 15e-6; // δ0 + 10 µm < d < δ0 + 20 µm
    assert_eq!(one.force(d, 0.0, 0.0, 0.0).rollers_loaded, 1);
    assert_eq!(both.force(d, 0.0, 0.0, 0.0).rollers_loaded, 0);
    assert_eq!(both.defects().count(), 2);
}

#[test]
fn waviness_is_a_cosine_of_its_wave_count_that_only_deepens() {
    // depth·(1 − cos Nψ)/2: 0 at the crests ψ = 2πk/N, the full depth
    // half a wave later, never negative (the loaded arc stays one arc).
    let wavy = DefectProfile {
        waves: 9,
        ..profile()
    };
    for k in 0..9 {
        let crest = TAU * k as f64 / 9.0;
        assert!(wavy.depth_at(crest).abs() < 1e-18);
        assert!((wavy.depth_at(crest + TAU / 18.0) - 20e-6).abs() < 1e-18);
    }
    for i in 0..1000 {
        assert!(wavy.depth_at(TAU * i as f64 / 1000.0) >= 0.0);
    }
    // From a rig file: no length needed; a single roller pushed straight
    // out feels the waves as the inner ring turns under it.
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.bearing.rollers = 1;
    cfg.defect.waviness = 9;
    cfg.defect.length = 0.0;
    cfg.validate("test").unwrap();
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let (ri, ro) = (cfg.bearing.inner_radius, cfg.bearing.outer_radius);
    let d = 30e-6;
    for i in 0..200 {
        let lp = 0.01 * i as f64;
        let theta_c = ri * lp / (ri + ro); // HP still
        let psi = (theta_c - lp).rem_euclid(TAU);
        let f = b.force(d * theta_c.cos(), d * theta_c.sin(), lp, 0.0);
        let delta = d - 1e-6 - 10e-6 * (1.0 - (9.0 * psi).cos());
        let expected = 1e8 * delta.powf(10.0 / 9.0);
        assert!((f.fx.hypot(f.fy) - expected).abs() < 1e-6 * expected, "{i}");
    }
}

#[test]
fn advanced_cage_phase_is_the_closed_form_later() {
    // At held speeds ω1, ω2 the angles are φ = φ0 + ω·t; the phase advanced
    // by the rates × t must be the closed form's at the later angles (to
    // the rounding of the angles, whose size is ~1e3 rad here), every
    // angle in [0, 2π), across many wraps.
    let cfg = RigConfig::preset("sfd", &[]).unwrap();
    let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
    let mut uniform = uniform_stream(11);
    for _ in 0..200 {
        let (w1, w2) = (2000.0 * uniform() - 1000.0, 2000.0 * uniform() - 1000.0);
        let (a1, a2) = (10.0 * uniform(), 10.0 * uniform());
        let dt = 1e-5 * uniform();
        let rates = b.cage_phase_rates(w1, w2);
        let mut phase = b.cage_phase(a1, a2);
        for k in 1..=1000 {
            let t = k as f64 * dt;
            phase = phase.advanced(phase.cage, rates.map(|r| r * dt));
            let exact = b.cage_phase(a1 + w1 * t, a2 + w2 * t);
            for (got, want) in [
                (phase.past_inner, exact.past_inner),
                (phase.past_outer, exact.past_outer),
                (phase.roller_spin, exact.roller_spin),
            ] {
                assert!((0.0..TAU).contains(&got), "{got}");
                let apart = (got - want).abs();
                assert!(apart.min(TAU - apart) < 1e-11, "{got} vs {want}");
            }
        }
    }
}

/// The depth defect `d` takes from roller k (of `nb`) at direction γ, as
/// PHYSICS.md §3 writes it, from the rotor angles: a ring defect's leading
/// edge at φ1 + φe (inner) or φ2 + φe (outer), ψ = (γ − edge) mod 2π; the
/// spot on roller 1 at χ = φe + ri·(θc − φ1)/rr, meeting the outer race
/// at χ and the inner one at χ − π.
fn defect_depth_by_angles(
    b: &InterShaftBearing,
    d: &DefectProfile,
    k: usize,
    g: f64,
    a1: f64,
    a2: f64,
) -> f64 {
    match d.location {
        DefectLocation::Inner => d.depth_at((g - (a1 + d.initial_angle)).rem_euclid(TAU)),
        DefectLocation::Outer => d.depth_at((g - (a2 + d.initial_angle)).rem_euclid(TAU)),
        DefectLocation::Roller if k == 0 => {
            let rr = 0.5 * (b.outer_radius - b.inner_radius);
            let theta_c = b.cage_angle(a1, a2);
            let chi = (d.initial_angle + b.inner_radius * (theta_c - a1) / rr).rem_euclid(TAU);
            d.depth_at(chi) + d.depth_at((chi - PI).rem_euclid(TAU))
        }
        DefectLocation::Roller => 0.0,
    }
}

/// [`brute_force`] with every defect, the first and the further ones, and
/// the rounding allowance widened to each defect's steepest slope (a
/// groove's ramp δe/(0.1Δ), waviness δe·N/2 per radian; the roller spot's
/// angle χ also carries ri/rr times the rounding of θc − φ1).
fn brute_force_all_defects(
    b: &InterShaftBearing,
    dx: f64,
    dy: f64,
    a1: f64,
    a2: f64,
) -> (f64, f64, u32, f64) {
    let theta_c = b.cage_angle(a1, a2);
    let nb = b.rollers();
    let rr = 0.5 * (b.outer_radius - b.inner_radius);
    let steepest: f64 = b
        .defects()
        .map(|d| {
            let slope = if d.waves > 0 {
                0.5 * d.depth * f64::from(d.waves)
            } else {
                d.depth / (0.1 * d.span)
            };
            let lever = if d.location == DefectLocation::Roller {
                1.0 + b.inner_radius / rr
            } else {
                1.0
            };
            slope * lever
        })
        .sum();
    let (mut fx, mut fy, mut loaded, mut rounding) = (0.0, 0.0, 0, 0.0);
    for k in 0..nb {
        let g = TAU * k as f64 / nb as f64 + theta_c;
        let depth: f64 = b
            .defects()
            .map(|d| defect_depth_by_angles(b, d, k, g, a1, a2))
            .sum();
        let delta = dx * g.cos() + dy * g.sin() - b.clearance - depth;
        if delta > 0.0 {
            let p = delta.powf(b.exponent);
            fx += b.stiffness * p * g.cos();
            fy += b.stiffness * p * g.sin();
            loaded += 1;
            let slope = b.stiffness * b.exponent * delta.powf(b.exponent - 1.0);
            let angle_error = 8.0 * f64::EPSILON * g.abs().max(a1.abs()).max(a2.abs()).max(1.0);
            rounding += slope * (dx.hypot(dy) + steepest) * angle_error + 4.0 * f64::EPSILON * p;
        }
    }
    (fx, fy, loaded, rounding)
}

#[test]
fn the_force_is_the_plain_sum_over_the_rollers_for_every_kind_of_defect() {
    // Random offsets and rotor angles, 1 to 1000 rollers, each kind of
    // defect (inner, outer, roller spot, waviness) alone and several at
    // once: the force, its loaded rollers and the hint it returns against
    // the sum over every roller with powf, to the sum's own rounding.
    let cfg = RigConfig::preset("defect", &[]).unwrap();
    let groove = |location, initial_angle| DefectParams {
        location,
        initial_angle,
        ..cfg.defect
    };
    let kinds: Vec<(DefectParams, Vec<DefectParams>)> = vec![
        (groove(DefectLocation::Inner, 0.4), vec![]),
        (groove(DefectLocation::Outer, -1.1), vec![]),
        (
            DefectParams {
                length: 1.0e-3,
                ..groove(DefectLocation::Roller, 0.7)
            },
            vec![],
        ),
        (
            DefectParams {
                waviness: 7,
                length: 0.0,
                depth: 5e-6,
                ..groove(DefectLocation::Outer, 0.2)
            },
            vec![],
        ),
        (
            groove(DefectLocation::Inner, 2.0),
            vec![
                groove(DefectLocation::Outer, 0.5),
                DefectParams {
                    length: 1.0e-3,
                    ..groove(DefectLocation::Roller, -0.3)
                },
                DefectParams {
                    waviness: 3,
                    depth: 2e-6,
                    ..groove(DefectLocation::Inner, 0.0)
                },
            ],
        ),
    ];
    let mut uniform = uniform_stream(31);
    for rollers in [1, 2, 3, 4, 5, 8, 13, 34, 100, 1000] {
        let mut bearing = cfg.bearing;
        bearing.rollers = rollers;
        for (first, more) in &kinds {
            let b = InterShaftBearing::with_defects(&bearing, first, more);
            assert_eq!(b.defects().count(), 1 + more.len());
            let mut hint = usize::MAX;
            for _ in 0..300 {
                let e = b.clearance + 60e-6 * uniform();
                let psi = TAU * uniform();
                let (dx, dy) = (e * psi.cos(), e * psi.sin());
                let (a1, a2) = (200.0 * uniform() - 100.0, 200.0 * uniform() - 100.0);
                let (fx, fy, loaded, rounding) = brute_force_all_defects(&b, dx, dy, a1, a2);
                let (f, first_roller) = b.force_near(dx, dy, &b.cage_phase(a1, a2), hint);
                let scale = 1e-12 * fx.hypot(fy) + rounding;
                assert_eq!(f.rollers_loaded, loaded, "{rollers} rollers, {first:?}");
                assert!(
                    (f.fx - fx).abs() <= scale && (f.fy - fy).abs() <= scale,
                    "{rollers} rollers: {f:?} vs {fx} {fy} (allowed {scale:e})"
                );
                assert!(first_roller < rollers as usize || first_roller == hint);
                hint = first_roller;
            }
        }
    }
}

#[test]
fn deformations_outside_the_fast_power_are_summed_by_powf() {
    // δ below 2⁻⁶⁴ m (a roller barely touching) or of a metre and more
    // leave pow_10_9's fast range; the force is then the powf sum all the
    // same, whatever the other rollers' δ.
    let mut cfg = RigConfig::preset("defect", &[]).unwrap();
    cfg.defect.present = false;
    for rollers in [3, 8, 34] {
        cfg.bearing.rollers = rollers;
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let n = b.exponent;
        // Roller 0 at θc = 0 points along x.
        for d in [b.clearance + 1e-21, 2.5] {
            let f = b.force(d, 0.0, 0.0, 0.0);
            let (fx, fy, loaded, _) = brute_force(&b, d, 0.0, 0.0, 0.0);
            assert!(loaded >= 1, "{rollers} {d}");
            assert_eq!(f.rollers_loaded, loaded);
            let tolerance = 1e-13 * fx.hypot(fy);
            assert!(
                (f.fx - fx).abs() <= tolerance,
                "{rollers} {d}: {} vs {fx}",
                f.fx
            );
            assert!(
                (f.fy - fy).abs() <= tolerance.max(1e-300),
                "{} vs {fy}",
                f.fy
            );
        }
        // The barely touching roller alone: Kb·(d − δ0)ⁿ exactly as powf.
        let tiny = 1e-21;
        let f = b.force(b.clearance + tiny, 0.0, 0.0, 0.0);
        let healthy = (b.clearance + tiny) * 1.0 - b.clearance;
        assert_eq!(f.fx, b.stiffness * healthy.powf(n));
    }
}
