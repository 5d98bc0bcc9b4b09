//! The inter-shaft cylindrical roller bearing and its local defects: on
//! the inner ring, the outer ring or a roller, one or several at once
//! (PHYSICS.md §3).

use crate::config::{BearingParams, DefectParams};
use crate::fastmath::{
    pow_10_9, pow_10_9_in_fast_range, rough_atan2, wrap_to_turn, Phasor, LINE_CONTACT_EXPONENT,
};
use std::f64::consts::TAU;

mod defect;
pub use defect::DefectProfile;
use defect::{past_edge, PlacedDefect};

/// Force of the bearing on the HP rotor (the LP rotor gets its negative).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BearingForce {
    /// x component, N.
    pub fx: f64,
    /// y component, N.
    pub fy: f64,
    /// Rollers in contact.
    pub rollers_loaded: u32,
}

/// The cage's angle at one instant, in the form the force needs: computed
/// once per instant ([`InterShaftBearing::cage_phase`]) and shared by every
/// evaluation at it. The angles do not depend on the defects (each
/// defect's own angle φe is taken off where it is used), so a defect
/// command leaves them valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CagePhase {
    /// (cos θc, sin θc).
    pub cage: Phasor,
    /// The cage past the inner ring, (θc − φ1) mod 2π.
    pub past_inner: f64,
    /// The cage past the outer ring, (θc − φ2) mod 2π.
    pub past_outer: f64,
    /// The rollers' spin angle relative to the cage, from the outward
    /// radial direction: ri·(θc − φ1)/rr mod 2π, rr = (ro − ri)/2.
    pub roller_spin: f64,
}

impl CagePhase {
    /// The phase `turns` = (Δ past_inner, Δ past_outer, Δ roller_spin) later
    /// ([`InterShaftBearing::cage_phase_rates`] × the time), with `cage` the
    /// phasor then: three sums, each wrapped by a comparison while it stays
    /// within a turn (always, for the rig's steps).
    #[inline(always)]
    pub fn advanced(&self, cage: Phasor, turns: [f64; 3]) -> CagePhase {
        let add = |angle: f64, by: f64| {
            let sum = angle + by;
            if (0.0..TAU).contains(&sum) {
                sum
            } else {
                wrap_to_turn(sum)
            }
        };
        CagePhase {
            cage,
            past_inner: add(self.past_inner, turns[0]),
            past_outer: add(self.past_outer, turns[1]),
            roller_spin: add(self.roller_spin, turns[2]),
        }
    }
}

/// The power law of one roller's contact, Kb·δⁿ: the line contact n = 10/9
/// of cylindrical rollers (the presets) has a fast form.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ContactLaw {
    /// n = 10/9: [`pow_10_9`].
    Line,
    /// n = 3/2 (Hertz point contact): δ·√δ.
    Point,
    /// Any other n: `powf`.
    General(f64),
}

impl ContactLaw {
    fn new(exponent: f64) -> Self {
        if exponent == LINE_CONTACT_EXPONENT {
            Self::Line
        } else if exponent == 1.5 {
            Self::Point
        } else {
            Self::General(exponent)
        }
    }
}

/// The bearing with its rollers' fixed angular offsets precomputed, so a force
/// evaluation costs no trigonometry once the cage's angle is known
/// ([`CagePhase`]) and one power per loaded roller.
#[derive(Debug, Clone, PartialEq)]
pub struct InterShaftBearing {
    /// Contact stiffness Kb.
    pub stiffness: f64,
    /// Contact exponent n ([`Self::exponent`]); private, so that `law`,
    /// taken from it once, stays its law.
    exponent: f64,
    /// The power law of n, decided once (not at every evaluation).
    law: ContactLaw,
    /// Radial clearance δ0.
    pub clearance: f64,
    /// Inner race radius ri.
    pub inner_radius: f64,
    /// Outer race radius ro.
    pub outer_radius: f64,
    /// The (first) defect, if any: the one a defect command changes.
    pub defect: Option<DefectProfile>,
    /// Further defects, present at once (the configuration's `defects`).
    pub more_defects: Vec<DefectProfile>,
    /// Roller k's angle in the cage frame, for k = 0…2·Nb − 1 (the second
    /// Nb repeat the first), so that the loaded arc, from any first roller,
    /// is one contiguous slice: the walk over it needs neither a wrap nor
    /// an index check per roller.
    rollers: Box<[RollerAngle]>,
    /// Nb.
    count: usize,
    /// ro/(ri + ro), ri/(ri + ro) and 2ri/(ro − ri): the cage past the
    /// inner ring and the outer ring per unit of φ2 − φ1, and the rollers'
    /// spin per unit of the former (no division per evaluation).
    cage_ratios: [f64; 3],
}

/// The rollers that may be in contact: the loaded arc from its first
/// roller `first`, for the ring offset (u, v) in the cage frame.
#[derive(Clone, Copy)]
struct LoadedArc<'a> {
    bearing: &'a InterShaftBearing,
    first: usize,
    u: f64,
    v: f64,
}

impl LoadedArc<'_> {
    /// (k, roller k, its healthy deformation u·cos αk + v·sin αk − δ0),
    /// forward from the first roller: one slice of the doubled table, at
    /// most a turn long, ending at the first roller not loaded when
    /// healthy.
    #[inline(always)]
    fn rollers(&self) -> impl Iterator<Item = (usize, &RollerAngle, f64)> + '_ {
        let b = self.bearing;
        let (first, u, v) = (self.first, self.u, self.v);
        (first..)
            .zip(&b.rollers[first..first + b.count])
            .map(move |(k, r)| (k, r, u * r.cos + v * r.sin - b.clearance))
            .take_while(|&(_, _, healthy)| healthy > 0.0)
    }
}

/// What runs over the loaded arc once the defects' part of the
/// deformation is known, `deformation(healthy, k, αk)` = δk: generic over
/// it, so that each kind of defect gets a loop of its own and none is
/// decided per roller.
trait ArcVisitor {
    type Output;
    fn run(self, arc: LoadedArc<'_>, deformation: impl Fn(f64, usize, f64) -> f64) -> Self::Output;
}

/// The force's sums with `power`(δ) = (δⁿ, whether exact):
/// (Σ δkⁿ (cos αk, sin αk), rollers loaded), all exact. Plain locals in
/// one loop, so that the sums stay in registers (with no call in the
/// loop, nothing makes them go to the stack).
struct ContactSums<P>(P);

impl<P: Fn(f64) -> (f64, bool)> ArcVisitor for ContactSums<P> {
    type Output = (([f64; 2], u32), bool);

    #[inline(always)]
    fn run(self, arc: LoadedArc<'_>, deformation: impl Fn(f64, usize, f64) -> f64) -> Self::Output {
        let (mut fu, mut fv, mut loaded, mut exact) = (0.0, 0.0, 0, true);
        for (k, r, healthy) in arc.rollers() {
            let delta = deformation(healthy, k, r.offset);
            if delta > 0.0 {
                let (p, fast) = (self.0)(delta);
                fu += p * r.cos;
                fv += p * r.sin;
                loaded += 1;
                exact &= fast;
            }
        }
        (([fu, fv], loaded), exact)
    }
}

/// `visit(cos αk, sin αk, δk)` for each roller with δk > 0.
struct EachLoaded<F>(F);

impl<F: FnMut(f64, f64, f64)> ArcVisitor for EachLoaded<F> {
    type Output = ();

    fn run(mut self, arc: LoadedArc<'_>, deformation: impl Fn(f64, usize, f64) -> f64) {
        for (k, r, healthy) in arc.rollers() {
            let delta = deformation(healthy, k, r.offset);
            if delta > 0.0 {
                (self.0)(r.cos, r.sin, delta);
            }
        }
    }
}

/// A roller's fixed angle in the cage frame, αk = 2π(k − 1)/Nb, and its
/// cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RollerAngle {
    offset: f64,
    cos: f64,
    sin: f64,
}

impl InterShaftBearing {
    /// From the configuration, with defect `d` (and no further ones).
    pub fn new(b: &BearingParams, d: &DefectParams) -> Self {
        Self::with_defects(b, d, &[])
    }

    /// From the configuration, with defect `d` and the further defects
    /// `more` (those not present are left out).
    pub fn with_defects(b: &BearingParams, d: &DefectParams, more: &[DefectParams]) -> Self {
        let n = b.rollers as usize;
        let rollers = (0..2 * n)
            .map(|k| {
                let offset = TAU * (k % n) as f64 / n as f64;
                RollerAngle {
                    offset,
                    cos: offset.cos(),
                    sin: offset.sin(),
                }
            })
            .collect();
        Self {
            stiffness: b.contact_stiffness,
            exponent: b.exponent,
            law: ContactLaw::new(b.exponent),
            clearance: b.clearance,
            inner_radius: b.inner_radius,
            outer_radius: b.outer_radius,
            defect: DefectProfile::from_params(d, b),
            more_defects: more
                .iter()
                .filter_map(|p| DefectProfile::from_params(p, b))
                .collect(),
            rollers,
            count: n,
            cage_ratios: {
                let (ri, ro) = (b.inner_radius, b.outer_radius);
                [ro / (ri + ro), ri / (ri + ro), 2.0 * ri / (ro - ri)]
            },
        }
    }

    /// The contact exponent n.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// Number of rollers.
    pub fn rollers(&self) -> usize {
        self.count
    }

    /// Cage angle θc = (ri·φ1 + ro·φ2)/(ri + ro), rollers rolling without slip.
    #[inline]
    pub fn cage_angle(&self, lp_angle: f64, hp_angle: f64) -> f64 {
        (self.inner_radius * lp_angle + self.outer_radius * hp_angle)
            / (self.inner_radius + self.outer_radius)
    }

    /// The cage's speed for rotor speeds ω1, ω2 (the derivative of
    /// [`Self::cage_angle`]).
    #[inline]
    pub fn cage_speed(&self, lp_speed: f64, hp_speed: f64) -> f64 {
        self.cage_angle(lp_speed, hp_speed)
    }

    /// The cage's phase at rotor angles φ1, φ2 (one `sin_cos`).
    #[inline]
    pub fn cage_phase(&self, lp_angle: f64, hp_angle: f64) -> CagePhase {
        let cage = self.cage_angle(lp_angle, hp_angle);
        self.cage_phase_with(Phasor::of_angle(cage), lp_angle, hp_angle)
    }

    /// The cage's phase when (cos θc, sin θc) is already known, e.g.
    /// advanced by a rotation at constant speed.
    #[inline]
    pub fn cage_phase_with(&self, cage: Phasor, lp_angle: f64, hp_angle: f64) -> CagePhase {
        self.slipped_cage_phase_with(cage, lp_angle, hp_angle, 0.0)
    }

    /// [`Self::cage_phase_with`] for a cage that lags rolling without slip
    /// by `lag` rad (θc = the no-slip angle + lag; [`crate::slip`]), with
    /// `cage` the phasor of that slipped angle.
    #[inline]
    pub fn slipped_cage_phase_with(
        &self,
        cage: Phasor,
        lp_angle: f64,
        hp_angle: f64,
        lag: f64,
    ) -> CagePhase {
        let [inner, outer, spin] = self.cage_ratios;
        // θc − φ1 = ro·(φ2 − φ1)/(ri + ro) and θc − φ2 = ri·(φ1 − φ2)/(ri + ro),
        // from the difference of the angles rather than of two large ones.
        let relative = hp_angle - lp_angle;
        let past_inner = inner * relative + lag;
        let past_outer = -outer * relative + lag;
        let roller_spin = past_inner * spin;
        CagePhase {
            cage,
            past_inner: wrap_to_turn(past_inner),
            past_outer: wrap_to_turn(past_outer),
            roller_spin: wrap_to_turn(roller_spin),
        }
    }

    /// The rates of [`CagePhase`]'s angles (past_inner, past_outer,
    /// roller_spin) at rotor speeds ω1, ω2 held, no slip, rad/s.
    #[inline]
    pub fn cage_phase_rates(&self, lp_speed: f64, hp_speed: f64) -> [f64; 3] {
        let [inner, outer, spin] = self.cage_ratios;
        let relative = hp_speed - lp_speed;
        [inner * relative, -outer * relative, inner * relative * spin]
    }

    /// Every defect there is: the first, then the further ones.
    #[inline]
    pub fn defects(&self) -> impl Iterator<Item = &DefectProfile> + '_ {
        self.defect.iter().chain(&self.more_defects)
    }

    /// The roller after (`forward`) or before roller k, around the circle.
    #[inline(always)]
    fn neighbour(&self, k: usize, forward: bool) -> usize {
        let n = self.count;
        match (forward, k) {
            (true, k) if k + 1 == n => 0,
            (true, k) => k + 1,
            (false, 0) => n - 1,
            (false, k) => k - 1,
        }
    }

    /// Roller k's healthy deformation u·cos αk + v·sin αk − δ0 for the ring
    /// offset (u, v) in the cage frame.
    #[inline(always)]
    fn healthy_deformation(&self, k: usize, u: f64, v: f64) -> f64 {
        let r = &self.rollers[k];
        u * r.cos + v * r.sin - self.clearance
    }

    /// The roller whose cage-frame angle αk = 2πk/Nb is nearest to the
    /// direction of (u, v), give or take one, from a rough angle.
    #[inline]
    fn roller_towards(&self, u: f64, v: f64) -> usize {
        let n = self.count;
        // rough_atan2 ∈ [−π, π] puts the guess in −n/2…n/2 rollers; a turn
        // added makes it positive, so truncation rounds it (`round` is a
        // libm call on baseline x86-64).
        let turns = rough_atan2(v, u) * (n as f64 / TAU);
        let k = (turns + n as f64 + 0.5) as usize;
        if k >= n {
            // Half a turn rounds up to n/2; the min is for n = 1.
            (k - n).min(n - 1)
        } else {
            k
        }
    }

    /// The roller nearest to the direction of (u, v): the one with the
    /// largest projection u·cos αk + v·sin αk. The projection is unimodal
    /// around the circle, so climbing from `start` to the better neighbour
    /// until neither is better finds it, however far off `start` is.
    #[inline]
    fn climb_to_nearest(&self, start: usize, u: f64, v: f64) -> usize {
        let (mut k, mut best) = (start, self.healthy_deformation(start, u, v));
        for forward in [true, false] {
            // At most half a turn, and never more than n moves (ties).
            for _ in 0..self.count {
                let candidate = self.neighbour(k, forward);
                let p = self.healthy_deformation(candidate, u, v);
                if p <= best {
                    break;
                }
                (k, best) = (candidate, p);
            }
        }
        k
    }

    /// Runs `visitor` over the rollers that may be in contact ([`LoadedArc`])
    /// with their deformations: its output, None if no roller is loaded
    /// when healthy, and the first roller of the loaded arc (in the order
    /// of the visits) if any is loaded, else `roller_hint`. `dx`, `dy`:
    /// inner ring (LP) minus outer ring (HP) at the bearing.
    ///
    /// A roller touches only if its healthy deformation dx·cos γ + dy·sin γ − δ0
    /// is positive (the defect only deepens the gap), and those rollers form
    /// one arc centred on the direction of (dx, dy): a few of preset `sfd`'s
    /// 34 rollers. (dx, dy) is turned into the cage frame once, (u, v), so
    /// each roller's healthy deformation is u·cos αk + v·sin αk − δ0.
    ///
    /// The visits start at the arc's first roller. The first tried is
    /// `roller_hint`, the first one of the previous evaluation, which is
    /// almost always still first (the arc turns by a fraction of a roller
    /// per step): two rollers checked, no angle computed, no walk. Else any
    /// loaded roller leads to the arc: the hint or the roller after it (the
    /// arc moved on by one), else the roller a rough angle points at, which
    /// is in the arc unless the arc is one roller and the guess its
    /// neighbour, else the nearest roller, found by climbing; from there
    /// the walk goes back to the arc's first roller. The visits' order,
    /// and the sums, do not depend on where it started.
    #[inline(always)]
    fn over_arc<V: ArcVisitor>(
        &self,
        dx: f64,
        dy: f64,
        phase: &CagePhase,
        roller_hint: usize,
        visitor: V,
    ) -> (Option<V::Output>, usize) {
        if dx * dx + dy * dy <= self.clearance * self.clearance {
            return (None, roller_hint);
        }
        let n = self.count;
        let Phasor { cos: cc, sin: sc } = phase.cage;
        let (u, v) = (dx * cc + dy * sc, dy * cc - dx * sc);
        let loaded = |k: usize| self.healthy_deformation(k, u, v) > 0.0;
        let hinted = roller_hint < n;
        // Roller k − 1 is also at k + Nb − 1 of the doubled table: no wrap.
        let first = if hinted && loaded(roller_hint) && !loaded(roller_hint + n - 1) {
            roller_hint
        } else {
            let start = if hinted && loaded(roller_hint) {
                roller_hint
            } else if hinted && loaded(self.neighbour(roller_hint, true)) {
                self.neighbour(roller_hint, true)
            } else {
                let guess = self.roller_towards(u, v);
                if loaded(guess) {
                    guess
                } else {
                    let nearest = self.climb_to_nearest(guess, u, v);
                    if !loaded(nearest) {
                        return (None, roller_hint);
                    }
                    nearest
                }
            };
            self.first_of_arc(start, loaded)
        };
        // One walk per kind of defect, so that none is decided per roller,
        // and those of the presets (no defect, one groove) hold no call:
        // a call clobbers every floating-point register, and the walk's
        // sums would then live on the stack.
        let arc = LoadedArc {
            bearing: self,
            first,
            u,
            v,
        };
        let placed = self.defect.as_ref().map(|d| (d, d.placed(phase)));
        let output = match placed {
            _ if !self.more_defects.is_empty() => {
                let deformation = |healthy, k: usize, offset| {
                    let roller_one = k == 0 || k == n;
                    let first_defect =
                        placed.map_or(0.0, |(d, at)| d.depth_under(at, offset, roller_one));
                    let mut delta = healthy - first_defect;
                    for d in &self.more_defects {
                        delta -= d.depth_under(d.placed(phase), offset, roller_one);
                    }
                    delta
                };
                visitor.run(arc, deformation)
            }
            None => visitor.run(arc, |healthy, _, _| healthy),
            Some((d, PlacedDefect::Ring(edge))) if d.waves == 0 => visitor
                .run(arc, |healthy, _, offset| {
                    healthy - d.groove_depth(past_edge(edge, offset))
                }),
            Some((d, PlacedDefect::Ring(edge))) => visitor.run(arc, |healthy, _, offset| {
                healthy - d.depth_on_ring(edge, offset)
            }),
            Some((_, PlacedDefect::RollerOne(depth))) => visitor.run(arc, |healthy, k, _| {
                healthy - if k == 0 || k == n { depth } else { 0.0 }
            }),
        };
        (Some(output), first)
    }

    /// The arc's first roller, walking back from its roller `start` (roller
    /// 0 if every roller is loaded).
    #[inline]
    fn first_of_arc(&self, start: usize, loaded: impl Fn(usize) -> bool) -> usize {
        let mut first = start;
        for _ in 1..self.count {
            let previous = self.neighbour(first, false);
            if !loaded(previous) {
                return first;
            }
            first = previous;
        }
        0
    }

    /// Fb = Kb·Σ \[δk\]₊ⁿ (cos γk, sin γk), the force on the HP rotor.
    #[inline]
    pub fn force(&self, dx: f64, dy: f64, lp_angle: f64, hp_angle: f64) -> BearingForce {
        self.force_at(dx, dy, &self.cage_phase(lp_angle, hp_angle))
    }

    /// [`Self::force`] at a known cage phase. The sum runs in the cage
    /// frame, Σ \[δk\]₊ⁿ (cos αk, sin αk), and is turned by θc once.
    #[inline]
    pub fn force_at(&self, dx: f64, dy: f64, phase: &CagePhase) -> BearingForce {
        self.force_near(dx, dy, phase, usize::MAX).0
    }

    /// [`Self::force_at`], trying roller `roller_hint` first as the way into
    /// the loaded arc (any index; the previous evaluation's answer saves
    /// finding the arc from the angle), and returning the loaded arc's first
    /// roller for the next evaluation. The force is the same, bit for bit,
    /// whatever the hint. Always inlined: the step loop compiles it for
    /// its vector unit ([`crate::wide`]).
    #[inline(always)]
    pub fn force_near(
        &self,
        dx: f64,
        dy: f64,
        phase: &CagePhase,
        roller_hint: usize,
    ) -> (BearingForce, usize) {
        // One walk per law, so that none is decided per roller.
        let ((sums, all_fast), first) = match self.law {
            ContactLaw::Line => {
                self.contact_sums(dx, dy, phase, roller_hint, pow_10_9_in_fast_range)
            }
            ContactLaw::Point => {
                self.contact_sums(dx, dy, phase, roller_hint, |d: f64| (d * d.sqrt(), true))
            }
            ContactLaw::General(n) => {
                self.contact_sums(dx, dy, phase, roller_hint, |d: f64| (d.powf(n), true))
            }
        };
        let (([fu, fv], loaded), first) = if all_fast {
            (sums, first)
        } else {
            self.line_contact_sums_by_powf(dx, dy, phase, roller_hint)
        };
        let Phasor { cos: cc, sin: sc } = phase.cage;
        let force = BearingForce {
            fx: self.stiffness * (fu * cc - fv * sc),
            fy: self.stiffness * (fu * sc + fv * cc),
            rollers_loaded: loaded,
        };
        (force, first)
    }

    /// Σ [δk]₊ⁿ (cos αk, sin αk) in the cage frame with `power`(δ) =
    /// (δⁿ, whether that is exact), the rollers loaded, whether every power
    /// was exact (else the sums are to be redone), and the loaded arc's
    /// first roller.
    #[inline(always)]
    fn contact_sums(
        &self,
        dx: f64,
        dy: f64,
        phase: &CagePhase,
        roller_hint: usize,
        power: impl Fn(f64) -> (f64, bool),
    ) -> ((([f64; 2], u32), bool), usize) {
        let (sums, first) = self.over_arc(dx, dy, phase, roller_hint, ContactSums(power));
        (sums.unwrap_or((([0.0, 0.0], 0), true)), first)
    }

    /// The line contact's sums when some δk lies outside
    /// [`pow_10_9_in_fast_range`]'s range: the same walk with
    /// [`pow_10_9`], which calls `powf` there. Out of line, so that the
    /// walk of the other case holds no call.
    #[cold]
    #[inline(never)]
    fn line_contact_sums_by_powf(
        &self,
        dx: f64,
        dy: f64,
        phase: &CagePhase,
        roller_hint: usize,
    ) -> (([f64; 2], u32), usize) {
        let ((sums, _), first) =
            self.contact_sums(dx, dy, phase, roller_hint, |d| (pow_10_9(d), true));
        (sums, first)
    }

    /// Elastic energy stored in the rollers, Kb/(n+1)·Σ \[δk\]₊ⁿ⁺¹ (J): the
    /// potential of [`Self::force`] at fixed angles.
    pub fn potential_energy(&self, dx: f64, dy: f64, lp_angle: f64, hp_angle: f64) -> f64 {
        let mut e = 0.0;
        let phase = self.cage_phase(lp_angle, hp_angle);
        let visit = EachLoaded(|_, _, delta: f64| e += delta.powf(self.exponent + 1.0));
        self.over_arc(dx, dy, &phase, usize::MAX, visit);
        self.stiffness / (self.exponent + 1.0) * e
    }

    /// The 2×2 stiffness ∂Fb/∂(dx, dy) at fixed angles, [[kxx, kxy], [kyx, kyy]]
    /// (for linearised modes).
    pub fn stiffness_matrix(
        &self,
        dx: f64,
        dy: f64,
        lp_angle: f64,
        hp_angle: f64,
    ) -> [[f64; 2]; 2] {
        let mut k = [[0.0; 2]; 2];
        let phase = self.cage_phase(lp_angle, hp_angle);
        let Phasor { cos: cc, sin: sc } = phase.cage;
        let visit = EachLoaded(|co: f64, so: f64, delta: f64| {
            let (c, s) = (co * cc - so * sc, so * cc + co * sc);
            let slope = self.stiffness * self.exponent * delta.powf(self.exponent - 1.0);
            k[0][0] += slope * c * c;
            k[0][1] += slope * c * s;
            k[1][0] += slope * s * c;
            k[1][1] += slope * s * s;
        });
        self.over_arc(dx, dy, &phase, usize::MAX, visit);
        k
    }
}

#[cfg(test)]
mod tests;
