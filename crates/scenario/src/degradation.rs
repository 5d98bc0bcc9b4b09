//! Run to failure (issue 15, item 7; PHYSICS.md §3, "Run to failure"): a
//! bearing's life from new to failure as the run-to-failure data sets were
//! recorded (IMS: a 1 s snapshot every 10 min over days; FEMTO/PRONOSTIA:
//! 0.1 s every 10 s over hours), short snapshots at equal intervals of the
//! life, each with the defect as it stands at that point of the life.
//!
//! Three phases: *stable* (no defect) up to `onset`; *onset*, a spall that
//! appears at its initial size and grows slowly, up to `acceleration`;
//! *accelerating*, growing ever faster to its size at failure at the end
//! of the life. Length and depth grow together in the logarithm (a spall
//! grows in proportion to its size, as a crack by Paris' law), along a
//! progress X from 0 at onset to 1 at failure whose mean is linear over
//! the onset phase up to [`ONSET_PHASE_SHARE`] and then quadratic in the
//! accelerating phase. X is a gamma bridge (van Noortwijk, RESS 94 (2009)
//! 2–21): independent gamma increments of shape c·Δmean, normalised to end
//! at 1, so the growth is random, never shrinks and reaches the failure
//! size exactly when the life ends; its spread about the mean is about
//! `scatter`·√(m(1 − m)) (c = 1/scatter²).
//!
//! The surfaces roughen with the wear (debris of the spall dents and
//! scores the raceways): their RMS roughness relative to new grows in the
//! logarithm from 1 to `roughness` at failure along a progress
//! Y = w·X + (1 − w)·Z, Z a gamma bridge of its own (the same mean and
//! scatter, another seeded stream), w = [`ROUGHNESS_WEAR_CORRELATION`]:
//! flat in the stable phase, slow in the onset phase, fast in the
//! accelerating one, never smoothing, correlated with the spall's growth
//! but not locked to it. The roughness scales the healthy bearing's own
//! broadband noise (`Command::Roughness`).

use rotor_model::command::MAX_BEARING_ROUGHNESS;
use serde::Deserialize;

/// The weight w of the spall's growth in the roughness's (the rest is
/// its own randomness; PHYSICS.md §3, "Run to failure").
pub const ROUGHNESS_WEAR_CORRELATION: f64 = 0.7;
/// The stream of the roughness's own gamma bridge, mixed into `seed`.
const ROUGHNESS_STREAM: u64 = 0x5eed_0f40_0600;

/// The most snapshots a life is cut into.
pub const MAX_SNAPSHOTS: u32 = 4096;
/// The share of the log-growth from the initial to the failure size done
/// by the end of the onset phase.
pub const ONSET_PHASE_SHARE: f64 = 0.2;

/// A run to failure, as a scenario's `degradation` event (or a campaign's
/// `degradation:` block) writes it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Degradation {
    /// The life from new to failure, hours of running.
    pub life_h: f64,
    /// Snapshots over it: the first of the new bearing, the last at
    /// failure, equally spaced (2 … [`MAX_SNAPSHOTS`]).
    pub snapshots: u32,
    /// Seconds of rig time each snapshot plays (in a scenario; a
    /// campaign's jobs last its `duration`).
    #[serde(default)]
    pub snapshot_s: f64,
    /// Share of the life at which the defect appears (0 < onset <
    /// acceleration < 1).
    pub onset: f64,
    /// Share of the life at which its growth starts to accelerate.
    pub acceleration: f64,
    /// Spall length at onset and at failure, m.
    pub length: [f64; 2],
    /// Spall depth at onset and at failure, m.
    pub depth: [f64; 2],
    /// The surfaces' RMS roughness at failure relative to new (1 …
    /// `MAX_BEARING_ROUGHNESS`; 1, the default, keeps them as new).
    #[serde(default = "default_roughness")]
    pub roughness: f64,
    /// Spread of the growth about its mean (0 … 1; 0 follows the mean).
    #[serde(default = "default_scatter")]
    pub scatter: f64,
    /// Seed of the growth's randomness.
    #[serde(default)]
    pub seed: u64,
}

fn default_scatter() -> f64 {
    0.15
}

fn default_roughness() -> f64 {
    1.0
}

/// The defect at one snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    /// Life run so far, s.
    pub life_s: f64,
    /// Whether the defect is there.
    pub present: bool,
    /// Its length, m (0 without).
    pub length: f64,
    /// Its depth, m (0 without).
    pub depth: f64,
    /// The surfaces' RMS roughness relative to new.
    pub roughness: f64,
}

/// Where a snapshot stands in the life, for the ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LifeTruth {
    /// Life run so far, s.
    pub life_s: f64,
    /// When in the life the defect appears, s.
    pub onset_life_s: f64,
    /// Life left until failure, s.
    pub remaining_useful_life_s: f64,
    /// The surfaces' RMS roughness relative to new then.
    pub roughness: f64,
}

impl Degradation {
    /// Why the numbers cannot make a life, or `Ok`.
    pub fn check(&self) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.life_h) {
            return Err(format!(
                "`life_h` = {} h must be finite and > 0",
                self.life_h
            ));
        }
        if !(2..=MAX_SNAPSHOTS).contains(&self.snapshots) {
            return Err(format!(
                "`snapshots` = {} must be 2 to {MAX_SNAPSHOTS}",
                self.snapshots
            ));
        }
        if !(self.onset > 0.0 && self.onset < self.acceleration && self.acceleration < 1.0) {
            return Err(format!(
                "`onset` = {} and `acceleration` = {} must satisfy 0 < onset < acceleration < 1 (shares of the life)",
                self.onset, self.acceleration
            ));
        }
        for (name, [a, b]) in [("length", self.length), ("depth", self.depth)] {
            if !(positive(a) && positive(b) && b >= a) {
                return Err(format!(
                    "`{name}` = [{a}, {b}] m: at onset and at failure, finite, > 0, not shrinking"
                ));
            }
        }
        if !(self.roughness.is_finite() && (1.0..=MAX_BEARING_ROUGHNESS).contains(&self.roughness))
        {
            return Err(format!(
                "`roughness` = {} (at failure, relative to new) must be 1 to {MAX_BEARING_ROUGHNESS}",
                self.roughness
            ));
        }
        if !(self.scatter.is_finite() && (0.0..=1.0).contains(&self.scatter)) {
            return Err(format!("`scatter` = {} must be 0 to 1", self.scatter));
        }
        if !(self.snapshot_s.is_finite() && self.snapshot_s >= 0.0) {
            return Err(format!(
                "`snapshot_s` = {} s must be finite and >= 0",
                self.snapshot_s
            ));
        }
        Ok(())
    }

    /// The whole life, s.
    pub fn life_s(&self) -> f64 {
        self.life_h * 3600.0
    }

    /// The life at snapshot `i`, s.
    fn life_at(&self, i: u32) -> f64 {
        self.life_s() * f64::from(i) / f64::from(self.snapshots - 1)
    }

    /// The mean progress at life share `share` (0 before onset, 1 at
    /// failure).
    fn mean_progress(&self, share: f64) -> f64 {
        let (on, acc) = (self.onset, self.acceleration);
        if share <= on {
            0.0
        } else if share <= acc {
            ONSET_PHASE_SHARE * (share - on) / (acc - on)
        } else {
            let u = (share - acc) / (1.0 - acc);
            ONSET_PHASE_SHARE + (1.0 - ONSET_PHASE_SHARE) * u * u
        }
    }

    /// A gamma bridge over the snapshots from `rng`: the progress at each
    /// (0 up to onset, 1 at failure).
    fn bridge(&self, shares: &[f64], rng: &mut SplitMix64) -> Vec<f64> {
        let means: Vec<f64> = shares.iter().map(|&s| self.mean_progress(s)).collect();
        let concentration = if self.scatter > 0.0 {
            1.0 / (self.scatter * self.scatter)
        } else {
            f64::INFINITY
        };
        let steps: Vec<f64> = means
            .windows(2)
            .map(|w| {
                let d = w[1] - w[0];
                if d <= 0.0 {
                    0.0
                } else if concentration.is_infinite() {
                    d
                } else {
                    rng.gamma(concentration * d) / concentration
                }
            })
            .collect();
        let total: f64 = steps.iter().sum();
        let mut progress = 0.0;
        std::iter::once(0.0)
            .chain(steps.iter().map(|s| {
                progress += s / total;
                progress.min(1.0)
            }))
            .collect()
    }

    /// Every snapshot, from the new bearing to failure (checked numbers:
    /// [`Self::check`]).
    pub fn snapshots(&self) -> Vec<Snapshot> {
        let n = self.snapshots;
        let shares: Vec<f64> = (0..n).map(|i| self.life_at(i) / self.life_s()).collect();
        let wear = self.bridge(&shares, &mut SplitMix64(self.seed));
        let own = self.bridge(&shares, &mut SplitMix64(self.seed ^ ROUGHNESS_STREAM));
        (0..n)
            .map(|i| {
                let progress = wear[i as usize];
                let w = ROUGHNESS_WEAR_CORRELATION;
                let rough = w * progress + (1.0 - w) * own[i as usize];
                let present = shares[i as usize] > self.onset;
                let grow = |[a, b]: [f64; 2]| {
                    if present {
                        a * (b / a).powf(progress)
                    } else {
                        0.0
                    }
                };
                Snapshot {
                    life_s: self.life_at(i),
                    present,
                    length: grow(self.length),
                    depth: grow(self.depth),
                    roughness: self.roughness.powf(rough),
                }
            })
            .collect()
    }

    /// The truth at snapshot `i` (clamped to the last).
    pub fn truth_at(&self, i: u32) -> LifeTruth {
        let i = i.min(self.snapshots - 1);
        self.truth_of(i, &self.snapshots()[i as usize])
    }

    /// The truth of snapshot `i`, `snapshot` (of [`Self::snapshots`]).
    pub fn truth_of(&self, i: u32, snapshot: &Snapshot) -> LifeTruth {
        let life_s = self.life_at(i.min(self.snapshots - 1));
        LifeTruth {
            life_s,
            onset_life_s: self.onset * self.life_s(),
            remaining_useful_life_s: self.life_s() - life_s,
            roughness: snapshot.roughness,
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014), as the drive's fluctuation: a
/// run reproducible by seed on any machine.
struct SplitMix64(u64);

impl SplitMix64 {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        // In (0, 1): never 0, for the logarithms below.
        (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A gamma number of shape `a` > 0 and scale 1 (Marsaglia & Tsang,
    /// ACM TOMS 26 (2000) 363–372; for a < 1 by G(a + 1)·U^(1/a)).
    fn gamma(&mut self, a: f64) -> f64 {
        if a < 1.0 {
            let u = self.uniform();
            return self.gamma(a + 1.0) * u.powf(1.0 / a);
        }
        let d = a - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let x = self.normal();
            let v = (1.0 + c * x).powi(3);
            if v <= 0.0 {
                continue;
            }
            let u = self.uniform();
            if u.ln() < 0.5 * x * x + d - d * v + d * v.ln() {
                return d * v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn life(scatter: f64, seed: u64) -> Degradation {
        Degradation {
            life_h: 100.0,
            snapshots: 101,
            snapshot_s: 0.5,
            onset: 0.5,
            acceleration: 0.8,
            length: [0.2e-3, 3.2e-3],
            depth: [10e-6, 40e-6],
            roughness: 9.0,
            scatter,
            seed,
        }
    }

    #[test]
    fn without_scatter_the_life_follows_its_mean_phases() {
        // Healthy to half the life; then from 0.2 mm the length grows by
        // 16^0.2 = 1.74 over the onset phase (to 0.348 mm at 80 %), and by
        // 16^(0.2 + 0.8/4) at 90 % (0.606 mm); 3.2 mm at failure.
        let s = life(0.0, 1).snapshots();
        assert!(s[..=50].iter().all(|s| !s.present && s.length == 0.0));
        assert!(s[51].present);
        let at = |i: usize| s[i].length;
        assert!((at(80) / 0.2e-3 - 16f64.powf(0.2)).abs() < 1e-9);
        assert!((at(90) / 0.2e-3 - 16f64.powf(0.4)).abs() < 1e-9);
        assert!((at(100) - 3.2e-3).abs() < 1e-15);
        assert!((s[100].depth - 40e-6).abs() < 1e-18);
        assert_eq!(s[100].life_s, 360_000.0);
        let t = life(0.0, 1).truth_at(60);
        assert_eq!(
            (t.life_s, t.onset_life_s, t.remaining_useful_life_s),
            (216_000.0, 180_000.0, 144_000.0)
        );
        // The roughness follows the same mean in the logarithm: as new to
        // onset, 9^0.2 at 80 %, 9^0.4 at 90 %, 9 at failure.
        assert!(s[..=50].iter().all(|s| s.roughness == 1.0));
        assert!((s[80].roughness - 9f64.powf(0.2)).abs() < 1e-9);
        assert!((s[90].roughness - 9f64.powf(0.4)).abs() < 1e-9);
        assert!((s[100].roughness - 9.0).abs() < 1e-12);
        assert_eq!(life(0.0, 1).truth_at(90).roughness, s[90].roughness);
    }

    #[test]
    fn the_roughness_grows_at_random_with_the_wear_but_not_locked_to_it() {
        // Y = w·X + (1 − w)·Z, X and Z independent bridges of the same law:
        // never smoother, 1 to onset and `roughness` at failure; at 90 %
        // its spread is √(w² + (1 − w)²) of X's, and the correlation of Y
        // with X over seeds is w/√(w² + (1 − w)²) = 0.92 for w = 0.7.
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for seed in 0..400 {
            let s = life(0.15, seed).snapshots();
            assert!(s.windows(2).all(|w| w[1].roughness >= w[0].roughness));
            assert!(s[..=50].iter().all(|s| s.roughness == 1.0));
            assert!((s[100].roughness - 9.0).abs() < 1e-9);
            x.push((s[90].length / 0.2e-3).ln() / 16f64.ln());
            y.push(s[90].roughness.ln() / 9f64.ln());
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mx, my) = (mean(&x), mean(&y));
        let cov = |a: &[f64], ma: f64, b: &[f64], mb: f64| {
            a.iter()
                .zip(b)
                .map(|(a, b)| (a - ma) * (b - mb))
                .sum::<f64>()
                / 399.0
        };
        let (sx, sy) = (cov(&x, mx, &x, mx).sqrt(), cov(&y, my, &y, my).sqrt());
        let w = ROUGHNESS_WEAR_CORRELATION;
        let norm = (w * w + (1.0 - w) * (1.0 - w)).sqrt();
        assert!((my - 0.4).abs() < 0.01, "{my}");
        assert!((sy / sx / norm - 1.0).abs() < 0.15, "{sy} {sx}");
        let r = cov(&x, mx, &y, my) / (sx * sy);
        assert!((r - w / norm).abs() < 0.05, "{r}");
    }

    #[test]
    fn the_random_growth_never_shrinks_ends_at_failure_and_spreads_as_stated() {
        // Over 400 seeds the progress at 90 % of the life (mean 0.4) has
        // the gamma bridge's spread, scatter·√(m(1 − m)/(1 + scatter²)).
        let mut at_90 = Vec::new();
        for seed in 0..400 {
            let s = life(0.15, seed).snapshots();
            assert!(s.windows(2).all(|w| w[1].length >= w[0].length));
            assert!((s[100].length - 3.2e-3).abs() < 1e-12);
            at_90.push((s[90].length / 0.2e-3).ln() / 16f64.ln());
        }
        let mean = at_90.iter().sum::<f64>() / 400.0;
        let sd = (at_90.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 399.0).sqrt();
        let expected = 0.15 * (0.4f64 * 0.6 / (1.0 + 0.0225)).sqrt();
        assert!((mean - 0.4).abs() < 0.01, "{mean}");
        assert!((sd / expected - 1.0).abs() < 0.15, "{sd} {expected}");
    }

    #[test]
    fn bad_lives_are_refused() {
        let mut d = life(0.1, 0);
        assert!(d.check().is_ok());
        d.acceleration = 0.4;
        assert!(d.check().unwrap_err().contains("onset < acceleration"));
        let mut d = life(0.1, 0);
        d.length = [1e-3, 0.5e-3];
        assert!(d.check().unwrap_err().contains("`length`"));
        let mut d = life(0.1, 0);
        d.snapshots = 1;
        assert!(d.check().unwrap_err().contains("`snapshots`"));
        let mut d = life(0.1, 0);
        d.roughness = 0.5;
        assert!(d.check().unwrap_err().contains("`roughness`"));
    }
}
