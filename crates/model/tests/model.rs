//! The model against oracles: docs/PHYSICS.md's equations written out by hand,
//! energy, the matrix exponential, static balance, adaptive quadrature.

// Published quadrature nodes keep their digits; indexed loops mirror the equations.
#![allow(clippy::excessive_precision, clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotor_model::config::RigConfig;
use rotor_model::damper::{film_integrals, polar_film_force, SqueezeFilmDamper};
use rotor_model::drive::{Drive, DriveState};
use rotor_model::linear::{static_equilibrium, LinearParts};
use rotor_model::sim::Simulation;
use rotor_model::solver::Rk4;
use rotor_model::{Rig, State, DOF};

/// A preset with the forcing removed: no unbalance, no gravity.
fn unforced(preset: &str) -> RigConfig {
    let mut c = RigConfig::preset(preset, &[]).unwrap();
    c.unbalance.lp_eccentricity = 0.0;
    c.unbalance.hp_eccentricity = 0.0;
    c.gravity = 0.0;
    c
}

fn random_state(rng: &mut ChaCha8Rng, disp: f64, vel: f64) -> State {
    let mut s = [0.0; 16];
    for (i, v) in s.iter_mut().enumerate() {
        // Tilts are displacements over about a metre of shaft.
        let scale = if i < DOF { disp } else { vel };
        *v = scale * (2.0 * rng.gen::<f64>() - 1.0);
    }
    s
}

/// PHYSICS.md §2 written out term by term for the linear part (supports,
/// gyroscopics, unbalance and gravity; no bearing, no dampers).
fn physics_md_linear(c: &RigConfig, s: &State, d: &DriveState) -> [f64; DOF] {
    let [x1, y1, tx, ty, x2, y2, px, py] = [s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]];
    let [vx1, vy1, vtx, vty, vx2, vy2, vpx, vpy] =
        [s[8], s[9], s[10], s[11], s[12], s[13], s[14], s[15]];
    let g = &c.geometry;
    let (k1, k2, k3) = (
        c.supports["lp_front"].stiffness,
        c.supports["lp_rear"].stiffness,
        c.supports["hp_front"].stiffness,
    );
    let (c1, c2, c3) = (
        c.supports["lp_front"].damping,
        c.supports["lp_rear"].damping,
        c.supports["hp_front"].damping,
    );
    let (m1, m2) = (c.rotors.lp.mass, c.rotors.hp.mass);
    let (jd1, jp1, jd2, jp2) = (
        c.rotors.lp.diametral_inertia,
        c.rotors.lp.polar_inertia,
        c.rotors.hp.diametral_inertia,
        c.rotors.hp.polar_inertia,
    );
    // Support points.
    let (xs1, ys1, vxs1, vys1) = (
        x1 + g.l1 * ty,
        y1 - g.l1 * tx,
        vx1 + g.l1 * vty,
        vy1 - g.l1 * vtx,
    );
    let (xs2, ys2, vxs2, vys2) = (
        x1 - g.l2 * ty,
        y1 + g.l2 * tx,
        vx1 - g.l2 * vty,
        vy1 + g.l2 * vtx,
    );
    let (xs3, ys3, vxs3, vys3) = (
        x2 + g.l3 * py,
        y2 - g.l3 * px,
        vx2 + g.l3 * vpy,
        vy2 - g.l3 * vpx,
    );
    let unb = |m: f64, e: f64, k: &rotor_model::drive::Kinematics| {
        let (s, co) = k.angle.sin_cos();
        (
            m * e * (k.speed * k.speed * co + k.accel * s),
            m * e * (k.speed * k.speed * s - k.accel * co),
        )
    };
    let (u1x, u1y) = unb(m1, c.unbalance.lp_eccentricity, &d.lp);
    let (u2x, u2y) = unb(m2, c.unbalance.hp_eccentricity, &d.hp);
    let (w1, w2) = (d.lp.speed, d.hp.speed);
    let gr = c.gravity;
    [
        (-(k1 * xs1 + c1 * vxs1) - (k2 * xs2 + c2 * vxs2) + u1x) / m1,
        (-(k1 * ys1 + c1 * vys1) - (k2 * ys2 + c2 * vys2) + u1y - m1 * gr) / m1,
        (-jp1 * w1 * vty + g.l1 * (k1 * ys1 + c1 * vys1) - g.l2 * (k2 * ys2 + c2 * vys2)) / jd1,
        (jp1 * w1 * vtx - g.l1 * (k1 * xs1 + c1 * vxs1) + g.l2 * (k2 * xs2 + c2 * vxs2)) / jd1,
        (-(k3 * xs3 + c3 * vxs3) + u2x) / m2,
        (-(k3 * ys3 + c3 * vys3) + u2y - m2 * gr) / m2,
        (-jp2 * w2 * vpy + g.l3 * (k3 * ys3 + c3 * vys3)) / jd2,
        (jp2 * w2 * vpx - g.l3 * (k3 * xs3 + c3 * vxs3)) / jd2,
    ]
}

#[test]
fn right_hand_side_matches_physics_md_term_by_term() {
    let mut c = RigConfig::preset("defect", &[]).unwrap();
    c.bearing.contact_stiffness = 0.0; // the bearing is tested on its own
    let rig = Rig::new(&c);
    let mut drive = Drive::constant(600.0, c.drive.speed_ratio);
    drive.command(0.1, 900.0, 300.0, None); // a ramp: the unbalance sees φ̈
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let s = random_state(&mut rng, 40e-6, 5e-3);
        let d = drive.at(0.1 + rng.gen::<f64>());
        let (acc, _) = rig.accelerations(&s, &rig.phases(&d), rig.initial_dampers_on());
        let expected = physics_md_linear(&c, &s, &d);
        for i in 0..DOF {
            let tol = 1e-12 * expected[i].abs().max(1e-3);
            assert!(
                (acc[i] - expected[i]).abs() < tol,
                "q̈[{i}]: {} vs {}",
                acc[i],
                expected[i]
            );
        }
    }
}

#[test]
fn bearing_moments_are_the_virtual_work_of_the_bearing_force() {
    // With only the bearing acting, the generalised forces must be those of
    // PHYSICS.md §2: ∓Fb on the discs, −l5·Fby, +l5·Fbx on LP, +l4·Fby, −l4·Fbx on HP.
    let mut c = unforced("sfd");
    for s in c.supports.values_mut() {
        s.stiffness = 1e-30; // validation wants > 0; this is nothing
        s.damping = 0.0;
    }
    let rig = Rig::new(&c);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let d = Drive::constant(0.0, 1.3).at(0.0);
    for _ in 0..100 {
        let mut s = random_state(&mut rng, 60e-6, 0.0);
        for v in &mut s[DOF..] {
            *v = 0.0;
        }
        let (acc, f) = rig.accelerations(&s, &rig.phases(&d), rig.initial_dampers_on());
        let (fx, fy) = (f.bearing.fx, f.bearing.fy);
        let g = &c.geometry;
        let gen = [
            -fx,
            -fy,
            -g.l5 * fy,
            g.l5 * fx,
            fx,
            fy,
            g.l4 * fy,
            -g.l4 * fx,
        ];
        for i in 0..DOF {
            let expected = gen[i] / rig.mass()[i];
            assert!(
                (acc[i] - expected).abs() <= 1e-9 * expected.abs().max(1e-6),
                "{i}"
            );
        }
    }
}

/// Energy of the unforced rig, sampled every step, never grows.
fn assert_energy_never_grows(config: &RigConfig, speed: f64, seed: u64, steps: usize) {
    let rig = Rig::new(config);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..5 {
        let s0 = random_state(&mut rng, 50e-6, 20e-3);
        let mut sim = Simulation::from_state(rig.clone(), s0, Drive::constant(speed, 1.3));
        // At rest the rollers stand still and the bearing is conservative;
        // spinning, only the bearing-free linear part is (gyroscopic moments
        // do no work), so spinning runs take Kb = 0.
        let mut e_prev = sim.mechanical_energy();
        let e0 = e_prev;
        for _ in 0..steps {
            sim.step().unwrap();
            let e = sim.mechanical_energy();
            assert!(
                e <= e_prev * (1.0 + 1e-12),
                "energy grew from {e_prev:e} to {e:e}"
            );
            e_prev = e;
        }
        assert!(e_prev < e0, "damped: energy must fall");
    }
}

#[test]
fn energy_never_grows_spinning_linear_part() {
    let mut c = unforced("defect");
    c.bearing.contact_stiffness = 0.0;
    assert_energy_never_grows(&c, 900.0, 1, 5000);
}

#[test]
fn energy_never_grows_at_rest_with_bearing_defect_and_dampers() {
    let mut c = unforced("sfd");
    c.defect.present = true;
    c.enable_dampers(&["lp-front".into(), "lp-rear".into(), "hp-front".into()])
        .unwrap();
    assert_energy_never_grows(&c, 0.0, 2, 5000);
}

#[test]
fn rk4_converges_at_fourth_order_to_the_matrix_exponential() {
    let mut c = unforced("defect");
    c.bearing.contact_stiffness = 0.0; // the linear system
    let rig = Rig::new(&c);
    let speed = 700.0;
    let ratio = c.drive.speed_ratio;
    // The state matrix, built from the matrices (not from the right-hand side).
    let p = LinearParts::new(&rig);
    let m_inv = p.mass.clone().try_inverse().unwrap();
    let cg = &p.damping + &p.gyro_lp * speed + &p.gyro_hp * (ratio * speed);
    let mut a = DMatrix::zeros(16, 16);
    a.view_mut((0, 8), (8, 8))
        .copy_from(&DMatrix::identity(8, 8));
    a.view_mut((8, 0), (8, 8))
        .copy_from(&(-&m_inv * &p.stiffness));
    a.view_mut((8, 8), (8, 8)).copy_from(&(-&m_inv * cg));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let s0 = random_state(&mut rng, 30e-6, 10e-3);
    let t_end = 0.02;
    let exact = (a * t_end).exp() * DVector::from_row_slice(&s0);
    let drive = Drive::constant(speed, ratio);
    let mut errors = Vec::new();
    for n in [100usize, 200, 400, 800] {
        let h = t_end / n as f64;
        let mut y = s0;
        let mut rk = Rk4::<16>::default();
        for i in 0..n {
            rk.step(
                |t, s, ds| {
                    let phases = rig.phases(&drive.at(t));
                    rig.derivatives(s, &phases, rig.initial_dampers_on(), ds)
                },
                i as f64 * h,
                h,
                &mut y,
            );
        }
        let err = (DVector::from_row_slice(&y) - &exact).norm() / exact.norm();
        errors.push(err);
    }
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(
            (3.8..4.3).contains(&order),
            "observed order {order} from {errors:?}"
        );
    }
}

#[test]
fn static_equilibrium_balances_forces() {
    for preset in ["defect", "sfd"] {
        let c = RigConfig::preset(preset, &[]).unwrap();
        let rig = Rig::new(&c);
        let q = static_equilibrium(&rig, 0.3, 0.7).unwrap();
        let weight = c.gravity * (c.rotors.lp.mass + c.rotors.hp.mass);
        // Global balance: the supports carry the whole weight (the bearing
        // force is internal).
        let vertical: f64 = rig
            .supports()
            .iter()
            .map(|s| -s.stiffness * s.point.of(&q).1)
            .sum();
        assert!(
            (vertical - weight).abs() <= 1e-9 * weight,
            "{preset}: {vertical} vs {weight}"
        );
        let horizontal: f64 = rig.supports().iter().map(|s| s.point.of(&q).0).sum();
        assert!(horizontal.abs() < 1e-15);
        // And every generalised force balances.
        let mut s = [0.0; 16];
        s[..DOF].copy_from_slice(&q);
        let mut d = DriveState::default();
        d.lp.angle = 0.3;
        d.hp.angle = 0.7;
        let (acc, f) = rig.accelerations(&s, &rig.phases(&d), rig.initial_dampers_on());
        for i in 0..DOF {
            assert!(
                (acc[i] * rig.mass()[i]).abs() <= 1e-9 * weight,
                "{preset} q̈[{i}]"
            );
        }
        // The HP rotor hangs on its one support and the bearing: the bearing
        // is loaded.
        assert!(f.bearing.rollers_loaded > 0);
    }
}

/// Adaptive Gauss–Kronrod (7, 15) quadrature, for the oracle.
fn adaptive_gk15(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
    const XK: [f64; 8] = [
        0.991455371120812639,
        0.949107912342758525,
        0.864864423359769073,
        0.741531185599394440,
        0.586087235467691130,
        0.405845151377397167,
        0.207784955007898468,
        0.0,
    ];
    const WK: [f64; 8] = [
        0.022935322010529225,
        0.063092092629978553,
        0.104790010322250184,
        0.140653259715525919,
        0.169004726639267903,
        0.190350578064785410,
        0.204432940075298892,
        0.209482141084727828,
    ];
    const WG: [f64; 4] = [
        0.129484966168869693,
        0.279705391489276668,
        0.381830050505118945,
        0.417959183673469388,
    ];
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut kronrod = WK[7] * f(c);
    let mut gauss = WG[3] * f(c);
    for i in 0..7 {
        let (f1, f2) = (f(c - h * XK[i]), f(c + h * XK[i]));
        kronrod += WK[i] * (f1 + f2);
        if i % 2 == 1 {
            gauss += WG[i / 2] * (f1 + f2);
        }
    }
    let (kronrod, gauss) = (kronrod * h, gauss * h);
    // Stop at the tolerance, or where rounding (not the rule) limits the error.
    let diff = (kronrod - gauss).abs();
    if diff <= tol || diff <= 1e-14 * kronrod.abs() || depth == 0 {
        kronrod
    } else {
        adaptive_gk15(f, a, c, 0.5 * tol, depth - 1) + adaptive_gk15(f, c, b, 0.5 * tol, depth - 1)
    }
}

#[test]
fn film_integrals_match_adaptive_quadrature() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..300 {
        let eps = 0.95 * rng.gen::<f64>();
        let t1 = -10.0 + 20.0 * rng.gen::<f64>();
        let t2 = t1
            + if rng.gen::<bool>() {
                std::f64::consts::PI
            } else {
                6.0 * rng.gen::<f64>()
            };
        let w = |t: f64| (1.0 + eps * t.cos()).powi(3);
        // Absolute tolerance 1e-13 of the integrand's peak times the span.
        let tol = 1e-13 * (t2 - t1) / (1.0 - eps).powi(3);
        let q20 = adaptive_gk15(&|t| t.sin().powi(2) / w(t), t1, t2, tol, 30);
        let q11 = adaptive_gk15(&|t| t.sin() * t.cos() / w(t), t1, t2, tol, 30);
        let q02 = adaptive_gk15(&|t| t.cos().powi(2) / w(t), t1, t2, tol, 30);
        let i = film_integrals(eps, t1, t2);
        let scale = q20.abs().max(q02.abs());
        assert!(
            (i.i20 - q20).abs() <= 1e-9 * q20.abs(),
            "I20 ε={eps}: {} vs {q20}",
            i.i20
        );
        assert!(
            (i.i02 - q02).abs() <= 1e-9 * q02.abs(),
            "I02 ε={eps}: {} vs {q02}",
            i.i02
        );
        // I11 can vanish by symmetry: relative to the pair's scale.
        assert!(
            (i.i11 - q11).abs() <= 1e-9 * scale,
            "I11 ε={eps}: {} vs {q11}",
            i.i11
        );
    }
}

#[test]
fn film_force_is_passive_in_every_state() {
    let c = RigConfig::preset("sfd", &[]).unwrap();
    let d = SqueezeFilmDamper::new(&c.dampers["hp_front"], &c.dampers.wall);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..20_000 {
        let e = 0.95 * d.clearance * rng.gen::<f64>();
        let psi = std::f64::consts::TAU * rng.gen::<f64>();
        let (vx, vy) = (rng.gen_range(-0.1..0.1), rng.gen_range(-0.1..0.1));
        let f = d.force(e * psi.cos(), e * psi.sin(), vx, vy, d.nominal_wall());
        assert!(
            f.fx * vx + f.fy * vy <= 1e-18,
            "power {}",
            f.fx * vx + f.fy * vy
        );
    }
}

#[test]
fn pure_squeeze_and_general_motion_in_polar_form() {
    let coeff = 1.0;
    // Pure squeeze: Ft = 0, Fr opposes ė, for any ε.
    for eps in [0.0, 0.3, 0.9] {
        let (fr, ft) = polar_film_force(coeff, eps, 0.02, 0.0);
        assert!(fr < 0.0 && ft.abs() < 1e-12 * fr.abs());
        let (fr, _) = polar_film_force(coeff, eps, -0.02, 0.0);
        assert!(fr > 0.0);
    }
    // Centred journal: the film is an isotropic damper −coeff·(π/2)·v.
    let (fr, ft) = polar_film_force(coeff, 0.0, 0.3, 0.4);
    assert!((fr + std::f64::consts::FRAC_PI_2 * 0.3).abs() < 1e-12);
    assert!((ft + std::f64::consts::FRAC_PI_2 * 0.4).abs() < 1e-12);
}
