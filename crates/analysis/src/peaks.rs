//! Peak picking with topographic prominence.
//!
//! The definitions follow `scipy.signal.find_peaks` /
//! `scipy.signal.peak_prominences` (without a window length):
//!
//! * a peak is a sample strictly higher than its left neighbour and
//!   strictly higher than its right neighbour; a flat top (several equal
//!   samples) counts once, at its middle sample (the left one of the two
//!   middle samples for an even-length plateau). The first and last samples
//!   are never peaks.
//! * the prominence of a peak is its height above the higher of two
//!   minima: the lowest point between the peak and the nearest strictly
//!   higher sample on the left (or the start of the data), and likewise on
//!   the right (or the end of the data).

use super::spectrum::Spectrum;

/// A local maximum of a sampled curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Index of the peak sample (the middle of a plateau).
    pub index: usize,
    /// Abscissa of the peak, `x[index]`.
    pub x: f64,
    /// Height of the peak, `y[index]`.
    pub value: f64,
    /// Topographic prominence of the peak (always positive).
    pub prominence: f64,
}

/// Indices of the local maxima of `y` (plateaus reported once, at their
/// middle), in increasing order.
fn local_maxima(y: &[f64]) -> Vec<usize> {
    let mut peaks = Vec::new();
    let n = y.len();
    if n < 3 {
        return peaks;
    }
    let mut i = 1;
    while i < n - 1 {
        if y[i - 1] < y[i] {
            let mut ahead = i + 1;
            while ahead < n - 1 && y[ahead] == y[i] {
                ahead += 1;
            }
            if y[ahead] < y[i] {
                let right_edge = ahead - 1;
                peaks.push((i + right_edge) / 2);
                i = ahead;
            }
        }
        i += 1;
    }
    peaks
}

/// For every sample `i`, the minimum of `y` over the samples after the
/// nearest strictly higher sample to the left of `i`, up to and including
/// `i` (or over `y[..=i]` when nothing to the left is higher).
///
/// Linear time: a stack of samples with strictly decreasing heights, each
/// carrying the minimum of `y` since the previous stack entry. A NaN sample
/// is never popped, so it ends the search like a higher sample would.
fn left_base_minima(y: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut stack: Vec<(f64, f64)> = Vec::new();
    let mut minima = Vec::new();
    for v in y {
        let mut m = v;
        while let Some(&(height, seg_min)) = stack.last() {
            if height <= v {
                m = m.min(seg_min);
                stack.pop();
            } else {
                break;
            }
        }
        minima.push(m);
        stack.push((v, m));
    }
    minima
}

/// Local maxima of `y` against `x` whose prominence is at least
/// `min_prominence`, sorted by `x` (by index when `x` is ascending).
///
/// See the [module documentation](self) for the definitions of peak and
/// prominence. A non-positive `min_prominence` keeps every local maximum;
/// a NaN one keeps none. Only the first `min(x.len(), y.len())` samples are
/// used. Samples should be finite: a NaN is never a peak and ends a
/// prominence search as a higher sample would.
pub fn find_peaks(x: &[f64], y: &[f64], min_prominence: f64) -> Vec<Peak> {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let candidates = local_maxima(y);
    if candidates.is_empty() {
        return Vec::new();
    }
    let left = left_base_minima(y.iter().copied());
    let mut right = left_base_minima(y.iter().rev().copied());
    right.reverse();

    let mut peaks: Vec<Peak> = candidates
        .into_iter()
        .map(|i| Peak {
            index: i,
            x: x[i],
            value: y[i],
            prominence: y[i] - left[i].max(right[i]),
        })
        .filter(|p| p.prominence >= min_prominence || min_prominence <= 0.0)
        .collect();
    peaks.sort_by(|a, b| a.x.total_cmp(&b.x));
    peaks
}

/// The `n` highest local maxima of a spectrum's amplitude as
/// `(frequency_hz, amplitude)`, strongest first.
///
/// Local maxima are found as in [`find_peaks`] (so the DC and last bins are
/// never returned). Selection is greedy from the strongest: a maximum closer
/// than `min_separation_bins` bins to an already selected one is skipped
/// (as with scipy's `distance`); 0 and 1 impose no constraint. Equal
/// amplitudes are ranked by frequency. Fewer than `n` pairs are returned
/// when the spectrum has fewer maxima.
pub fn largest_peaks(spectrum: &Spectrum, n: usize, min_separation_bins: usize) -> Vec<(f64, f64)> {
    if n == 0 {
        return Vec::new();
    }
    let mut candidates = find_peaks(&spectrum.freqs_hz, &spectrum.amplitude, 0.0);
    candidates.sort_by(|a, b| b.value.total_cmp(&a.value));

    let mut chosen: Vec<Peak> = Vec::with_capacity(n.min(candidates.len()));
    for p in candidates {
        if chosen.len() == n {
            break;
        }
        if chosen
            .iter()
            .all(|c| c.index.abs_diff(p.index) >= min_separation_bins)
        {
            chosen.push(p);
        }
    }
    chosen.into_iter().map(|p| (p.x, p.value)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn index_axis(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64).collect()
    }

    /// Prominence straight from the definition, scanning outwards from the
    /// peak (the scipy algorithm), as an independent oracle.
    fn naive_prominence(y: &[f64], peak: usize) -> f64 {
        let h = y[peak];
        let mut left_min = h;
        let mut i = peak;
        loop {
            if y[i] > h {
                break;
            }
            left_min = left_min.min(y[i]);
            if i == 0 {
                break;
            }
            i -= 1;
        }
        let mut right_min = h;
        for &v in &y[peak..] {
            if v > h {
                break;
            }
            right_min = right_min.min(v);
        }
        h - left_min.max(right_min)
    }

    #[test]
    fn separated_gaussians_have_their_heights_as_prominence() {
        // Centres 200 samples apart, sigma 10: the curve between them and
        // at the ends is below exp(-50) of the heights.
        let heights = [1.0, 3.0, 0.5, 2.0];
        let centres = [100.0, 300.0, 500.0, 700.0];
        let sigma: f64 = 10.0;
        let x: Vec<f64> = (0..801).map(|i| i as f64 * 0.5).collect(); // x = i / 2
        let y: Vec<f64> = (0..801)
            .map(|i| {
                let t = i as f64;
                heights
                    .iter()
                    .zip(&centres)
                    .map(|(h, c)| h * (-(t - c).powi(2) / (2.0 * sigma * sigma)).exp())
                    .sum()
            })
            .collect();
        let peaks = find_peaks(&x, &y, 0.0);
        assert_eq!(peaks.len(), 4);
        for (p, (&h, &c)) in peaks.iter().zip(heights.iter().zip(&centres)) {
            assert_eq!(p.index, c as usize);
            assert_eq!(p.x, c / 2.0);
            assert!((p.value - h).abs() < 1e-12);
            assert!((p.prominence - h).abs() < 1e-12, "{p:?}");
        }
        // Threshold between heights keeps only the tall ones.
        let tall = find_peaks(&x, &y, 1.5);
        let idx: Vec<usize> = tall.iter().map(|p| p.index).collect();
        assert_eq!(idx, vec![300, 700]);
        assert!(find_peaks(&x, &y, f64::NAN).is_empty());
    }

    #[test]
    fn nested_peaks_hand_worked() {
        // y:  0  4  1  3  2  5  0
        // peak 5 (idx 5): bases 0 and 0               -> 5
        // peak 4 (idx 1): left base 0 (start), right min before 5 is 1 -> 3
        // peak 3 (idx 3): min back to 4 is 1, min on to 5 is 2 -> 3 - 2 = 1
        let y = [0.0, 4.0, 1.0, 3.0, 2.0, 5.0, 0.0];
        let peaks = find_peaks(&index_axis(y.len()), &y, 0.0);
        let got: Vec<(usize, f64)> = peaks.iter().map(|p| (p.index, p.prominence)).collect();
        assert_eq!(got, vec![(1, 3.0), (3, 1.0), (5, 5.0)]);
        let strong = find_peaks(&index_axis(y.len()), &y, 2.0);
        assert_eq!(strong.iter().map(|p| p.index).collect::<Vec<_>>(), [1, 5]);
    }

    #[test]
    fn equal_heights_do_not_stop_the_search() {
        // Neither 2 is strictly higher than the other, so both searches run
        // to the ends: bases are 0 (start) and 0.5 (end) for both peaks,
        // prominence 2 - 0.5. (Stopping at the equal peak would give
        // 2 - max(0, 1) = 1 for the first one.)
        let y = [0.0, 2.0, 1.0, 2.0, 0.5];
        let peaks = find_peaks(&index_axis(5), &y, 0.0);
        let got: Vec<(usize, f64)> = peaks.iter().map(|p| (p.index, p.prominence)).collect();
        assert_eq!(got, vec![(1, 1.5), (3, 1.5)]);
    }

    #[test]
    fn plateau_counts_once_at_its_middle() {
        let y = [0.0, 1.0, 3.0, 3.0, 3.0, 1.0, 0.0];
        let peaks = find_peaks(&index_axis(7), &y, 0.0);
        assert_eq!(peaks.len(), 1);
        assert_eq!(peaks[0].index, 3);
        assert_eq!(peaks[0].prominence, 3.0);
        // Even-length plateau: the left one of the two middle samples.
        let y = [0.0, 2.0, 2.0, 2.0, 2.0, 1.0];
        let peaks = find_peaks(&index_axis(6), &y, 0.0);
        assert_eq!(peaks.len(), 1);
        assert_eq!(peaks[0].index, 2);
        assert_eq!(peaks[0].prominence, 1.0);
        // A plateau that runs into the end, or a shoulder, is no peak.
        assert!(find_peaks(&index_axis(4), &[0.0, 1.0, 3.0, 3.0], 0.0).is_empty());
        let shoulder = find_peaks(&index_axis(5), &[0.0, 2.0, 2.0, 3.0, 1.0], 0.0);
        assert_eq!(shoulder.len(), 1);
        assert_eq!(shoulder[0].index, 3);
    }

    #[test]
    fn monotone_and_tiny_inputs_have_no_peaks() {
        let up: Vec<f64> = (0..50).map(|i| (i as f64).sqrt()).collect();
        let down: Vec<f64> = up.iter().rev().copied().collect();
        let x = index_axis(50);
        assert!(find_peaks(&x, &up, 0.0).is_empty());
        assert!(find_peaks(&x, &down, 0.0).is_empty());
        assert!(find_peaks(&x, &[1.0; 50], 0.0).is_empty());
        assert!(find_peaks(&[], &[], 0.0).is_empty());
        assert!(find_peaks(&[0.0, 1.0], &[0.0, 1.0], 0.0).is_empty());
        // Mismatched lengths: only the common prefix is used.
        assert!(find_peaks(&[0.0, 1.0], &[0.0, 1.0, 0.0], 0.0).is_empty());
    }

    #[test]
    fn nan_does_not_panic_and_is_never_a_peak() {
        let y = [0.0, f64::NAN, 0.0, 2.0, 1.0, f64::NAN, 1.0];
        let peaks = find_peaks(&index_axis(7), &y, 0.0);
        assert_eq!(peaks.len(), 1);
        assert_eq!(peaks[0].index, 3);
        // The NaN at index 5 bounds the right-hand search: base max(0, 1).
        assert_eq!(peaks[0].prominence, 1.0);
    }

    #[test]
    fn peaks_sorted_by_x_for_descending_axis() {
        let x = [6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0];
        let y = [0.0, 4.0, 1.0, 3.0, 2.0, 5.0, 0.0];
        let peaks = find_peaks(&x, &y, 0.0);
        let xs: Vec<f64> = peaks.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![1.0, 3.0, 5.0]);
    }

    #[test]
    fn prominence_matches_the_definition_on_random_data() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..200 {
            let n = rng.gen_range(3..60);
            // Coarse integer levels so plateaus and ties occur often.
            let y: Vec<f64> = (0..n).map(|_| rng.gen_range(0..6) as f64).collect();
            let peaks = find_peaks(&index_axis(n), &y, 0.0);
            for p in &peaks {
                let i = p.index;
                assert!(y[i] >= y[i - 1] && y[i] >= y[i + 1]);
                assert_eq!(p.prominence, naive_prominence(&y, i), "y = {y:?}, peak {i}");
                assert!(p.prominence > 0.0);
            }
            // Every strict local maximum (no plateau) is found.
            for i in 1..n - 1 {
                if y[i] > y[i - 1] && y[i] > y[i + 1] {
                    assert!(peaks.iter().any(|p| p.index == i), "y = {y:?}, i = {i}");
                }
            }
        }
    }

    fn spectrum_from(amplitude: Vec<f64>) -> Spectrum {
        Spectrum {
            freqs_hz: (0..amplitude.len()).map(|k| k as f64 * 0.5).collect(),
            amplitude,
            bin_hz: 0.5,
        }
    }

    #[test]
    fn largest_peaks_strongest_first_with_separation() {
        let mut amp = vec![0.0; 64];
        amp[10] = 1.0;
        amp[12] = 0.8;
        amp[30] = 0.5;
        amp[50] = 0.9;
        amp[51] = 0.1; // a shoulder, not a maximum
        let s = spectrum_from(amp);
        assert_eq!(
            largest_peaks(&s, 3, 5),
            vec![(5.0, 1.0), (25.0, 0.9), (15.0, 0.5)]
        );
        assert_eq!(
            largest_peaks(&s, 3, 0),
            vec![(5.0, 1.0), (25.0, 0.9), (6.0, 0.8)]
        );
        // Separation of exactly the gap is allowed.
        assert_eq!(largest_peaks(&s, 2, 2), vec![(5.0, 1.0), (25.0, 0.9)]);
        assert_eq!(largest_peaks(&s, 4, 2)[2], (6.0, 0.8));
        assert_eq!(largest_peaks(&s, 10, 0).len(), 4);
        assert!(largest_peaks(&s, 0, 0).is_empty());
        assert!(largest_peaks(&spectrum_from(vec![0.0; 8]), 3, 0).is_empty());
    }

    #[test]
    fn largest_peaks_of_a_two_tone_spectrum() {
        use super::super::spectrum::{amplitude_spectrum, Window};
        use std::f64::consts::PI;
        let (len, fs) = (1024, 1024.0);
        let x: Vec<f64> = (0..len)
            .map(|n| {
                let t = n as f64 / fs;
                0.7 * (2.0 * PI * 100.0 * t).sin() + 1.3 * (2.0 * PI * 240.0 * t).cos()
            })
            .collect();
        let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        let lines = largest_peaks(&s, 2, 3);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].0, 240.0);
        assert!((lines[0].1 - 1.3).abs() < 1e-12);
        assert_eq!(lines[1].0, 100.0);
        assert!((lines[1].1 - 0.7).abs() < 1e-12);
    }
}
