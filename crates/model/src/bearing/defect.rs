//! The bearing's local defects and their depth under a roller: a groove
//! or spot on the inner ring, the outer ring or roller 1, or waviness
//! (PHYSICS.md §3).

use super::CagePhase;
use crate::config::{BearingParams, DefectLocation, DefectParams};
use crate::fastmath::wrap_to_turn;
use std::f64::consts::{PI, TAU};

impl DefectLocation {
    /// The radius of the surface that carries the defect: the inner or
    /// outer raceway's, or the roller's (ro − ri)/2. A defect's angular
    /// span is its length over this radius.
    pub fn surface_radius(self, b: &BearingParams) -> f64 {
        match self {
            DefectLocation::Inner => b.inner_radius,
            DefectLocation::Outer => b.outer_radius,
            DefectLocation::Roller => 0.5 * (b.outer_radius - b.inner_radius),
        }
    }
}

/// A local defect, shaped as a trapezoidal groove: flat bottom over the
/// middle 80 % of its span, linear ramps over 10 % at each end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefectProfile {
    /// Depth δe, m.
    pub depth: f64,
    /// Angular span Δ = le/r on the surface of radius r that carries it, rad.
    pub span: f64,
    /// Initial angle φe of the leading edge, rad.
    pub initial_angle: f64,
    /// Which surface carries it.
    pub location: DefectLocation,
    /// 0: the trapezoidal groove; N > 0: waviness of N waves around the
    /// surface, depth·(1 − cos N·ψ)/2 (`span` unused).
    pub waves: u32,
}

impl DefectProfile {
    /// The defect of a configuration on bearing `b`, if it is present and
    /// has depth and length.
    pub fn from_params(p: &DefectParams, b: &BearingParams) -> Option<Self> {
        let sized = p.length > 0.0 || p.waviness > 0;
        (p.present && p.depth > 0.0 && sized).then(|| Self {
            depth: p.depth,
            span: p.length / p.location.surface_radius(b),
            initial_angle: p.initial_angle,
            location: p.location,
            waves: p.waviness,
        })
    }

    /// Its length along the surface, m (span × that surface's radius).
    pub fn length(&self, b: &BearingParams) -> f64 {
        self.span * self.location.surface_radius(b)
    }

    /// The configuration that gives this profile.
    pub fn params(&self, b: &BearingParams) -> DefectParams {
        DefectParams {
            present: true,
            depth: self.depth,
            length: self.length(b),
            initial_angle: self.initial_angle,
            location: self.location,
            waviness: self.waves,
        }
    }

    /// Whether it has a size at all (a groove needs a span too).
    pub fn is_sized(&self) -> bool {
        self.depth > 0.0 && (self.span > 0.0 || self.waves > 0)
    }

    /// Depth under a roller at angle `psi` ∈ [0, 2π) past the leading edge.
    #[inline]
    pub fn depth_at(&self, psi: f64) -> f64 {
        if self.waves > 0 {
            return 0.5 * self.depth * (1.0 - (f64::from(self.waves) * psi).cos());
        }
        self.groove_depth(psi)
    }

    /// [`Self::depth_at`] of the trapezoidal groove (`waves` = 0): no
    /// `cos`, so no call, in the walk over the rollers.
    #[inline(always)]
    pub(super) fn groove_depth(&self, psi: f64) -> f64 {
        let ramp = 0.1 * self.span;
        if psi > self.span || psi < 0.0 {
            0.0
        } else if psi < ramp {
            self.depth * psi / ramp
        } else if psi <= self.span - ramp {
            self.depth
        } else {
            self.depth * (self.span - psi) / ramp
        }
    }

    /// The defect placed at cage phase `phase`: what the depth under each
    /// roller needs that does not depend on the roller, computed once per
    /// evaluation.
    #[inline(always)]
    pub(super) fn placed(&self, phase: &CagePhase) -> PlacedDefect {
        // ψk = (γk − θe) mod 2π with γk = θc + αk and θe the leading edge:
        // φ1 + φe on the inner ring, φ2 + φe on the outer ring; the part
        // without αk, (θc − θe) mod 2π, is the same for every roller.
        let edge = |ring: f64| PlacedDefect::Ring(wrap_to_turn(ring - self.initial_angle));
        match self.location {
            DefectLocation::Inner => edge(phase.past_inner),
            DefectLocation::Outer => edge(phase.past_outer),
            // The spot on roller 1 meets the outer race where it points
            // outward (χ = 0) and the inner race half a turn later.
            DefectLocation::Roller => {
                let chi = wrap_to_turn(phase.roller_spin + self.initial_angle);
                let opposite = if chi >= PI { chi - PI } else { chi + PI };
                PlacedDefect::RollerOne(self.depth_at(chi) + self.depth_at(opposite))
            }
        }
    }

    /// The depth it takes from roller k's deformation, the roller at
    /// cage-frame angle `offset` = 2π(k − 1)/Nb ∈ [0, 2π), the defect
    /// placed by [`Self::placed`]; `first_roller`: k is roller 1.
    #[inline(always)]
    pub(super) fn depth_under(&self, placed: PlacedDefect, offset: f64, first_roller: bool) -> f64 {
        match placed {
            PlacedDefect::Ring(edge) => self.depth_on_ring(edge, offset),
            PlacedDefect::RollerOne(depth) if first_roller => depth,
            PlacedDefect::RollerOne(_) => 0.0,
        }
    }

    /// The depth under the roller at cage-frame angle `offset` ∈ [0, 2π) of
    /// a defect on a ring, `edge` = (θc − θe) mod 2π ([`PlacedDefect::Ring`]).
    #[inline(always)]
    pub(super) fn depth_on_ring(&self, edge: f64, offset: f64) -> f64 {
        self.depth_at(past_edge(edge, offset))
    }
}

/// ψ = (`offset` + `edge`) mod 2π of a roller at cage-frame angle `offset`
/// under a defect on a ring ([`PlacedDefect::Ring`]): both terms lie in
/// [0, 2π), so one turn off at most.
#[inline(always)]
pub(super) fn past_edge(edge: f64, offset: f64) -> f64 {
    let psi = offset + edge;
    if psi >= TAU {
        psi - TAU
    } else {
        psi
    }
}

/// A defect at one cage phase ([`DefectProfile::placed`]).
#[derive(Debug, Clone, Copy)]
pub(super) enum PlacedDefect {
    /// On a ring: (θc − θe) mod 2π, the cage past its leading edge.
    Ring(f64),
    /// On roller 1: the depth it takes from that roller.
    RollerOne(f64),
}
