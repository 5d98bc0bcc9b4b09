//! The envelope lines a rig's configured faults make, and reading them off a
//! spectrum where slip puts them.
//!
//! A local defect makes its characteristic line (fi on the inner ring, fo on
//! the outer ring, 2·fs on a roller, docs/PHYSICS.md §3) and its harmonics.
//! With cage slip the line does not sit exactly on its kinematic value: the
//! cage lags and wanders, so the peak is sought within a window around it
//! ([`search_half_width_hz`]) instead of at the one bin.

use crate::spectrum::Spectrum;
use rotor_model::config::{DefectLocation, DefectParams, RigConfig};
use rotor_model::frequencies::CharacteristicFrequencies;

/// Harmonics of each fault line that are marked and read (1×, 2×, 3×).
pub const HARMONICS: u32 = 3;

/// One line a configured fault makes.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultLine {
    /// `fi`, `2fi`, `fo`, `2fs`, `4fs`, …
    pub label: String,
    /// The surface of the defect that makes it.
    pub location: DefectLocation,
    /// 1 for the line itself, 2 and 3 for its harmonics.
    pub harmonic: u32,
    /// Where rolling without slip puts it, Hz.
    pub kinematic_hz: f64,
}

/// The symbol of a location's line (fi, fo, 2fs) and its frequency.
pub fn line_of(location: DefectLocation, f: &CharacteristicFrequencies) -> (&'static str, f64) {
    match location {
        DefectLocation::Inner => ("fi", f.inner_defect_hz),
        DefectLocation::Outer => ("fo", f.outer_defect_hz),
        DefectLocation::Roller => ("2fs", f.roller_defect_hz),
    }
}

/// Every present local defect of `rig` (the first and the further ones),
/// one entry per location, in the order the rig file gives them. Waviness
/// (a distributed defect) makes no impact train and is left out.
pub fn faulty_locations(rig: &RigConfig) -> Vec<DefectLocation> {
    let mut found = Vec::new();
    let defects = std::iter::once(&rig.defect).chain(rig.defects.iter());
    for d in defects.filter(|d: &&DefectParams| d.present && d.waviness == 0) {
        if !found.contains(&d.location) {
            found.push(d.location);
        }
    }
    found
}

/// The lines to look for: each faulty location's line and its harmonics up
/// to [`HARMONICS`]. A healthy rig (no local defect) gives the lines of all
/// three locations, so that one sees where a fault would stand.
pub fn fault_lines(rig: &RigConfig, f: &CharacteristicFrequencies) -> Vec<FaultLine> {
    let mut locations = faulty_locations(rig);
    if locations.is_empty() {
        locations = DefectLocation::ALL.to_vec();
    }
    let mut lines = Vec::new();
    for location in locations {
        let (symbol, hz) = line_of(location, f);
        for harmonic in 1..=HARMONICS {
            let label = match (harmonic, symbol) {
                (1, _) => symbol.to_string(),
                (n, "2fs") => format!("{}fs", 2 * n),
                (n, s) => format!("{n}{s}"),
            };
            lines.push(FaultLine {
                label,
                location,
                harmonic,
                kinematic_hz: hz * f64::from(harmonic),
            });
        }
    }
    lines
}

/// Half the width of the window in which the peak of a line at `line_hz` is
/// sought: one bin without slip; with slip `s` (relative RMS of the cage's
/// speed over the inner ring), 3·s·`line_hz` (three standard deviations of
/// the cage's speed carry a line that far) plus one bin.
pub fn search_half_width_hz(line_hz: f64, slip: f64, bin_hz: f64) -> f64 {
    bin_hz + 3.0 * slip.max(0.0) * line_hz.abs()
}

/// A line read off a spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineReading {
    /// The tallest bin within the search window, Hz.
    pub found_hz: f64,
    /// Its amplitude.
    pub amplitude: f64,
    /// Its height over the local floor: the median of the bins 1–10 Hz from
    /// the found peak (outside the search window), in dB; `None` when no
    /// bin forms a floor.
    pub over_floor_db: Option<f64>,
}

/// The tallest bin within `half_width_hz` of `line_hz`, and its height over
/// its floor. `None` when no bin lies in the window.
pub fn read_line(spectrum: &Spectrum, line_hz: f64, half_width_hz: f64) -> Option<LineReading> {
    let (found_hz, amplitude) = spectrum
        .freqs_hz
        .iter()
        .zip(&spectrum.amplitude)
        .filter(|(fr, _)| (**fr - line_hz).abs() <= half_width_hz)
        .map(|(fr, a)| (*fr, *a))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let exclude = half_width_hz.max(1.0);
    let over_floor_db = spectrum
        .line_over_background(found_hz, exclude, exclude + 9.0)
        .map(|ratio| 20.0 * ratio.log10());
    Some(LineReading {
        found_hz,
        amplitude,
        over_floor_db,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn freqs() -> CharacteristicFrequencies {
        // ω1 = 700, ω2 = 1.28·700 rad/s; the presets' bearing (8 rollers).
        CharacteristicFrequencies::new(700.0, 896.0, 8, 0.058, 0.066)
    }

    #[test]
    fn each_location_names_its_own_line() {
        let f = freqs();
        assert_eq!(
            line_of(DefectLocation::Inner, &f),
            ("fi", f.inner_defect_hz)
        );
        assert_eq!(
            line_of(DefectLocation::Outer, &f),
            ("fo", f.outer_defect_hz)
        );
        assert_eq!(
            line_of(DefectLocation::Roller, &f),
            ("2fs", f.roller_defect_hz)
        );
    }

    fn rig(overrides: &[(&str, &str)]) -> RigConfig {
        let o: Vec<(String, String)> = overrides
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        RigConfig::preset("defect", &o).unwrap()
    }

    #[test]
    fn the_lines_follow_the_configured_fault() {
        let f = freqs();
        let outer = fault_lines(&rig(&[("defect.location", "outer")]), &f);
        let labels: Vec<&str> = outer.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(labels, ["fo", "2fo", "3fo"]);
        assert_eq!(outer[2].kinematic_hz, 3.0 * f.outer_defect_hz);
        let roller = fault_lines(&rig(&[("defect.location", "roller")]), &f);
        let labels: Vec<&str> = roller.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(labels, ["2fs", "4fs", "6fs"]);
        // Healthy: where each of the three would stand.
        let healthy = fault_lines(&rig(&[("defect.present", "false")]), &f);
        assert_eq!(healthy.len(), 9);
        assert_eq!(faulty_locations(&rig(&[("defect.present", "false")])), []);
    }

    #[test]
    fn the_search_window_is_one_bin_without_slip_and_widens_with_it() {
        assert_eq!(search_half_width_hz(132.0, 0.0, 0.25), 0.25);
        // 1 % slip: three sigma of 132 Hz is 3.96 Hz, plus the bin.
        assert!((search_half_width_hz(132.0, 0.01, 0.25) - 4.21).abs() < 1e-12);
    }

    #[test]
    fn a_peak_off_its_kinematic_value_is_found_and_measured_over_its_floor() {
        // A flat floor of 1 with one line of 10 at 133.5 Hz, sought at 132 Hz.
        let bin = 0.25;
        let freqs_hz: Vec<f64> = (0..2000).map(|k| f64::from(k) * bin).collect();
        let amplitude: Vec<f64> = freqs_hz
            .iter()
            .map(|f| if (*f - 133.5).abs() < 1e-9 { 10.0 } else { 1.0 })
            .collect();
        let s = Spectrum {
            freqs_hz,
            amplitude,
            bin_hz: bin,
        };
        assert_eq!(
            s.amplitude_at(132.0),
            1.0,
            "the kinematic bin misses the line"
        );
        let r = read_line(&s, 132.0, search_half_width_hz(132.0, 0.01, bin)).unwrap();
        assert_eq!(r.found_hz, 133.5);
        assert_eq!(r.amplitude, 10.0);
        assert!((r.over_floor_db.unwrap() - 20.0).abs() < 1e-9);
        // Outside the window it is not found.
        let r = read_line(&s, 132.0, search_half_width_hz(132.0, 0.0, bin)).unwrap();
        assert_eq!(r.amplitude, 1.0);
    }
}
