#!/usr/bin/env python3
"""NumPy/SciPy baseline of the dual-rotor rig right-hand side + fixed-step RK4.

The straightforward implementation a researcher would write first, used as
the reference the Rust code is timed and cross-checked against. Equations
follow docs/PHYSICS.md (section numbers cited as §N).

    python3 benches/numpy_baseline.py --preset defect --omega1 600 --dt 2e-5 --sim-seconds 0.2 --json
    python3 benches/numpy_baseline.py --preset sfd --json          # ω1 = 2π·50, SFDs off
    python3 benches/numpy_baseline.py --preset sfd --with-sfd       # SFDs on (slow, quad)
    python3 benches/numpy_baseline.py --check                       # rk4 vs solve_ivp(DOP853)

Simplifications allowed for the benchmark: constant speed, so φ1 = ω1·t,
φ2 = λ·ω1·t and φ̈j = 0. Initial state s = 0. RMS amplitudes (§5) are taken
over the states after steps nsteps//2+1 … nsteps (the last half of the run).
"""
import argparse
import json
import math
import time
import warnings

import numpy as np
from scipy.integrate import quad, solve_ivp

G = 9.8  # §6

# §6: rotor data common to both presets (SFD paper, Table 1).
ROTOR = dict(m1=97.37, m2=108.30, Jd1=1.8454, Jp1=3.6907, Jd2=2.0060, Jp2=4.0119,
             l1=0.9188, l2=1.1122, l3=0.5120, l4=0.6243, l5=1.0127)

PRESETS = {
    # §6 preset `defect`
    "defect": dict(k=(6.0e7, 6.0e7, 6.0e7), c=(655.0, 655.0, 655.0), e1=1.2e-6, e2=0.5e-6,
                   lam=1.28, Nb=8, ri=0.058, ro=0.066, Kb=1.0e8, n=10 / 9, delta0=1.0e-6,
                   de=20e-6, le=10e-3, phie=0.0, omega1=600.0),
    # §6 preset `sfd` (the SFD data are used only with --with-sfd)
    "sfd": dict(k=(1.1e7, 1.1e7, 1.1e7), c=(655.0, 655.0, 690.0), e1=1.5e-5, e2=1.0e-5,
                lam=1.3, Nb=34, ri=0.058, ro=0.066, Kb=1.0e9, n=10 / 9, delta0=30e-6,
                de=0.0, le=0.0, phie=0.0, omega1=2 * math.pi * 50,
                R=(0.065, 0.0725, 0.119), cl=0.2e-3, L=18e-3, mu=6.762e-3),
}


def make_params(preset, omega1=None, sfd=False, **over):
    p = dict(ROTOR, **PRESETS[preset])
    p.update(over)
    if omega1 is not None:
        p["omega1"] = omega1
    p["use_sfd"] = sfd
    p["gamma0"] = 2 * np.pi * np.arange(p["Nb"]) / p["Nb"]  # §3: 2π(k−1)/Nb
    return p


# ---------------------------------------------------------------- §3 bearing
def defect_depth(psi, p):
    """§3 trapezoid: ramps over 0.1Δ at each end, flat δe over the middle 0.8Δ."""
    D = p["le"] / p["ri"]
    return np.interp(psi, [0.0, 0.1 * D, 0.9 * D, D], [0.0, p["de"], p["de"], 0.0],
                     left=0.0, right=0.0)


def bearing_force(dx, dy, phi1, phi2, p):
    """Force (Fbx, Fby) on the HP rotor; the LP rotor gets −Fb (§3)."""
    ri, ro = p["ri"], p["ro"]
    theta_c = (ri * phi1 + ro * phi2) / (ri + ro)            # cage angle
    gam = p["gamma0"] + theta_c                               # roller angles γk
    cg, sg = np.cos(gam), np.sin(gam)
    delta = dx * cg + dy * sg - p["delta0"]
    if p["de"] > 0.0 and p["le"] > 0.0:
        psi = np.mod(gam - (phi1 + p["phie"]), 2 * np.pi)     # ψk = (γk − θe) mod 2π
        delta = delta - defect_depth(psi, p)
    f = p["Kb"] * np.maximum(delta, 0.0) ** p["n"]
    return f @ cg, f @ sg


# ---------------------------------------------------------------- §4 SFD
EPS_MAX = 0.95      # past this the journal touches the damper wall
K_WALL = 1.0e9      # N/m, stiff radial contact spring past ε = 0.95 (PHYSICS.md §4)
_warned = [False]


def sfd_integral(l, m, eps, a):
    """I^lm = ∫_a^{a+π} sin^l θ cos^m θ / (1 + ε cos θ)^3 dθ (squeezed half)."""
    f = lambda th: np.sin(th) ** l * np.cos(th) ** m / (1 + eps * np.cos(th)) ** 3
    # absolute tolerance scaled to the integrand's peak 1/(1-ε)^3: I11 can cancel to ~0
    return quad(f, a, a + np.pi, epsabs=1e-12 / (1 - eps) ** 3, epsrel=1e-10, limit=200)[0]


def sfd_force(x, y, vx, vy, R, L, cl, mu):
    """Short-bearing cavitated π-film force on the journal (§4), general ė, ψ̇.

    θ is measured from the largest film thickness, h = cl(1 + ε cos θ); the
    film squeezes (p > 0) where ė cos θ + e ψ̇ sin θ < 0, i.e. θ in
    [α + π/2, α + 3π/2] with α = atan2(e ψ̇, ė).
    Wall contact (ε > 0.95): the integrals are frozen at ε = 0.95 and a stiff
    radial spring K_WALL·(e − 0.95 cl) is added; a warning is issued once.
    """
    C = mu * R * L ** 3 / cl ** 3
    e = math.hypot(x, y)
    if e < 1e-12 * cl:                       # centred: ε→0 limit, I02 = I20 = π/2, I11 = 0
        return -C * np.pi / 2 * vx, -C * np.pi / 2 * vy
    psi = math.atan2(y, x)
    edot = (x * vx + y * vy) / e
    e_psidot = (x * vy - y * vx) / e         # e·ψ̇
    eps = e / cl
    Fwall = 0.0
    if eps > EPS_MAX:
        if not _warned[0]:
            warnings.warn(f"SFD journal at eps={eps:.3f} > {EPS_MAX}: wall contact spring active")
            _warned[0] = True
        Fwall = -K_WALL * (e - EPS_MAX * cl)
        eps = EPS_MAX
    if edot == 0.0 and e_psidot == 0.0:
        Fr, Ft = 0.0, 0.0
    else:
        a = math.atan2(e_psidot, edot) + np.pi / 2
        I02, I11, I20 = (sfd_integral(0, 2, eps, a), sfd_integral(1, 1, eps, a),
                         sfd_integral(2, 0, eps, a))
        Fr = -C * (I02 * edot + I11 * e_psidot)
        Ft = -C * (I11 * edot + I20 * e_psidot)
    Fr += Fwall
    cp, sp = math.cos(psi), math.sin(psi)
    return Fr * cp - Ft * sp, Fr * sp + Ft * cp


# ---------------------------------------------------------------- §2 EOM
def rhs(t, s, p):
    x1, y1, tx, ty, x2, y2, px, py = s[:8]
    vx1, vy1, vtx, vty, vx2, vy2, vpx, vpy = s[8:]
    l1, l2, l3, l4, l5 = p["l1"], p["l2"], p["l3"], p["l4"], p["l5"]
    k1, k2, k3 = p["k"]
    c1, c2, c3 = p["c"]
    w1 = p["omega1"]
    w2 = p["lam"] * w1
    phi1, phi2 = w1 * t, w2 * t                        # constant speed

    # §1 shaft points: supports 1, 2 (LP), 3 (HP), and their velocities
    xs1, ys1, vxs1, vys1 = x1 + l1 * ty, y1 - l1 * tx, vx1 + l1 * vty, vy1 - l1 * vtx
    xs2, ys2, vxs2, vys2 = x1 - l2 * ty, y1 + l2 * tx, vx1 - l2 * vty, vy1 + l2 * vtx
    xs3, ys3, vxs3, vys3 = x2 + l3 * py, y2 - l3 * px, vx2 + l3 * vpy, vy2 - l3 * vpx
    # support reaction magnitudes k·u + c·u̇ (force on the shaft is minus this)
    S1x, S1y = k1 * xs1 + c1 * vxs1, k1 * ys1 + c1 * vys1
    S2x, S2y = k2 * xs2 + c2 * vxs2, k2 * ys2 + c2 * vys2
    S3x, S3y = k3 * xs3 + c3 * vxs3, k3 * ys3 + c3 * vys3

    # §3 inter-shaft bearing: relative displacement LP inner ring − HP outer ring
    dx = (x1 - l5 * ty) - (x2 - l4 * py)
    dy = (y1 + l5 * tx) - (y2 + l4 * px)
    Fbx, Fby = bearing_force(dx, dy, phi1, phi2, p)

    # §4 SFDs at the three supports (journal = support point), only on request
    if p["use_sfd"]:
        R, cl, L, mu = p["R"], p["cl"], p["L"], p["mu"]
        F1x, F1y = sfd_force(xs1, ys1, vxs1, vys1, R[0], L, cl, mu)
        F2x, F2y = sfd_force(xs2, ys2, vxs2, vys2, R[1], L, cl, mu)
        F3x, F3y = sfd_force(xs3, ys3, vxs3, vys3, R[2], L, cl, mu)
    else:
        F1x = F1y = F2x = F2y = F3x = F3y = 0.0

    # §2 unbalance at constant speed (φ̈ = 0)
    m1, m2 = p["m1"], p["m2"]
    U1 = m1 * p["e1"] * w1 ** 2
    U2 = m2 * p["e2"] * w2 ** 2
    U1x, U1y = U1 * math.cos(phi1), U1 * math.sin(phi1)
    U2x, U2y = U2 * math.cos(phi2), U2 * math.sin(phi2)

    Jd1, Jp1, Jd2, Jp2 = p["Jd1"], p["Jp1"], p["Jd2"], p["Jp2"]
    acc = np.array([
        (-S1x - S2x - Fbx + F1x + F2x + U1x) / m1,
        (-S1y - S2y - Fby + F1y + F2y + U1y - m1 * G) / m1,
        (-Jp1 * w1 * vty + l1 * S1y - l2 * S2y - l5 * Fby - l1 * F1y + l2 * F2y) / Jd1,
        (+Jp1 * w1 * vtx - l1 * S1x + l2 * S2x + l5 * Fbx + l1 * F1x - l2 * F2x) / Jd1,
        (-S3x + Fbx + F3x + U2x) / m2,
        (-S3y + Fby + F3y + U2y - m2 * G) / m2,
        (-Jp2 * w2 * vpy + l3 * S3y + l4 * Fby - l3 * F3y) / Jd2,
        (+Jp2 * w2 * vpx - l3 * S3x - l4 * Fbx + l3 * F3x) / Jd2,
    ])
    return np.concatenate((s[8:], acc))


# ---------------------------------------------------------------- integrator
def rk4(rhs, s0, t0, dt, nsteps, p):
    """Classic fixed-step RK4; returns the states after each step, shape (nsteps, 16)."""
    out = np.empty((nsteps, len(s0)))
    s, t = np.asarray(s0, float).copy(), t0
    for i in range(nsteps):
        k1 = rhs(t, s, p)
        k2 = rhs(t + dt / 2, s + dt / 2 * k1, p)
        k3 = rhs(t + dt / 2, s + dt / 2 * k2, p)
        k4 = rhs(t + dt, s + dt * k3, p)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t = t0 + (i + 1) * dt
        out[i] = s
    return out


def rms_amplitudes(traj):
    """§5: A = sqrt(mean((x − x̄)² + (y − ȳ)²)) of each disc centre, last half."""
    w = traj[len(traj) // 2:]
    amp = lambda x, y: float(np.sqrt(np.mean((x - x.mean()) ** 2 + (y - y.mean()) ** 2)))
    return amp(w[:, 0], w[:, 1]), amp(w[:, 4], w[:, 5])


def time_rhs(p, s, t, ncalls):
    t0 = time.perf_counter()
    for _ in range(ncalls):
        rhs(t, s, p)
    return (time.perf_counter() - t0) / ncalls * 1e9


def run(args):
    p = make_params(args.preset, args.omega1, sfd=args.with_sfd)
    nsteps = int(round(args.sim_seconds / args.dt))
    t0 = time.perf_counter()
    traj = rk4(rhs, np.zeros(16), 0.0, args.dt, nsteps, p)
    wall = time.perf_counter() - t0
    rms_lp, rms_hp = rms_amplitudes(traj)
    rhs_ns = time_rhs(p, traj[-1], nsteps * args.dt, args.rhs_calls)
    res = {"preset": args.preset, "omega1": p["omega1"], "dt": args.dt, "sfd": args.with_sfd,
           "rhs_ns": rhs_ns, "sim_seconds_per_wall_second": nsteps * args.dt / wall,
           "steps": nsteps, "final_state": traj[-1].tolist(), "rms_lp": rms_lp, "rms_hp": rms_hp}
    if args.json:
        print(json.dumps(res))
    else:
        for k, v in res.items():
            print(f"{k:>28}: {v}")


def check():
    """rk4 (dt = 2e-5) vs solve_ivp DOP853 on healthy `defect`, ω1 = 600, 0.5 s."""
    p = make_params("defect", 600.0, de=0.0)
    dt, T = 2e-5, 0.5
    n = int(round(T / dt))
    t_grid = dt * np.arange(1, n + 1)
    t0 = time.perf_counter()
    ref = solve_ivp(rhs, (0.0, T), np.zeros(16), method="DOP853", t_eval=t_grid,
                    rtol=1e-10, atol=1e-14, args=(p,))
    t_ref = time.perf_counter() - t0
    t0 = time.perf_counter()
    traj = rk4(rhs, np.zeros(16), 0.0, dt, n, p)
    t_rk = time.perf_counter() - t0
    sr, sk = ref.y[:, -1], traj[-1]
    ar, ak = rms_amplitudes(ref.y.T), rms_amplitudes(traj)
    rel = lambda a, b: abs(a - b) / abs(b)
    print(f"solve_ivp DOP853: status={ref.status} nfev={ref.nfev} wall={t_ref:.1f}s; "
          f"rk4: {n} steps wall={t_rk:.1f}s")
    print(f"final |s|: rk4={np.linalg.norm(sk):.12e} ref={np.linalg.norm(sr):.12e} "
          f"rel diff={rel(np.linalg.norm(sk), np.linalg.norm(sr)):.3e}")
    print(f"final state: |s_rk4 - s_ref|/|s_ref| = {np.linalg.norm(sk - sr) / np.linalg.norm(sr):.3e}")
    print(f"rms_lp: rk4={ak[0]:.12e} ref={ar[0]:.12e} rel diff={rel(ak[0], ar[0]):.3e}")
    print(f"rms_hp: rk4={ak[1]:.12e} ref={ar[1]:.12e} rel diff={rel(ak[1], ar[1]):.3e}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", choices=sorted(PRESETS), default="defect")
    ap.add_argument("--omega1", type=float, default=None, help="rad/s (default: 600 defect, 2π·50 sfd)")
    ap.add_argument("--dt", type=float, default=2e-5)
    ap.add_argument("--sim-seconds", type=float, default=0.05)
    ap.add_argument("--rhs-calls", type=int, default=20000, help="calls timed for rhs_ns")
    ap.add_argument("--with-sfd", action="store_true", help="turn the §4 SFDs on (slow: quad)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--check", action="store_true", help="self-consistency check vs solve_ivp")
    a = ap.parse_args()
    check() if a.check else run(a)
