// Spectra for the console: a radix-2 FFT, the Hann-windowed amplitude
// spectrum and the envelope spectrum (|analytic signal| through the FFT's
// Hilbert transform, then its spectrum), as docs/PHYSICS.md §5 and
// crates/analysis compute them offline.
"use strict";

/** In-place complex FFT of (re, im), length a power of two. */
function fft(re, im, inverse = false) {
  const n = re.length;
  for (let i = 1, j = 0; i < n; i++) {
    let bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) {
      [re[i], re[j]] = [re[j], re[i]];
      [im[i], im[j]] = [im[j], im[i]];
    }
  }
  for (let len = 2; len <= n; len <<= 1) {
    const ang = ((inverse ? 2 : -2) * Math.PI) / len;
    const wr = Math.cos(ang), wi = Math.sin(ang);
    for (let i = 0; i < n; i += len) {
      let cr = 1, ci = 0;
      for (let k = 0; k < len / 2; k++) {
        const a = i + k, b = a + len / 2;
        const xr = re[b] * cr - im[b] * ci, xi = re[b] * ci + im[b] * cr;
        re[b] = re[a] - xr; im[b] = im[a] - xi;
        re[a] += xr; im[a] += xi;
        [cr, ci] = [cr * wr - ci * wi, cr * wi + ci * wr];
      }
    }
  }
  if (inverse) for (let i = 0; i < n; i++) { re[i] /= n; im[i] /= n; }
}

/** One-sided amplitude spectrum of `x` (mean removed, Hann window, amplitude-true for a tone). */
function amplitudeSpectrum(x) {
  const n = x.length;
  let mean = 0;
  for (const v of x) mean += v;
  mean /= n;
  const re = new Float64Array(n), im = new Float64Array(n);
  for (let i = 0; i < n; i++) re[i] = (x[i] - mean) * (0.5 - 0.5 * Math.cos((2 * Math.PI * i) / n));
  fft(re, im);
  const out = new Float64Array(n / 2);
  for (let k = 0; k < n / 2; k++) out[k] = (4 / n) * Math.hypot(re[k], im[k]); // 2/n, and 2 for Hann
  return out;
}

/** The envelope |x + i H(x)| of `x` (mean removed). */
function envelope(x) {
  const n = x.length;
  let mean = 0;
  for (const v of x) mean += v;
  mean /= n;
  const re = Float64Array.from(x, (v) => v - mean), im = new Float64Array(n);
  fft(re, im);
  // Analytic signal: keep DC and Nyquist, double the positive, zero the negative frequencies.
  for (let k = 1; k < n / 2; k++) { re[k] *= 2; im[k] *= 2; }
  for (let k = n / 2 + 1; k < n; k++) { re[k] = 0; im[k] = 0; }
  fft(re, im, true);
  return Float64Array.from(re, (r, i) => Math.hypot(r, im[i]));
}

globalThis.Signal = { fft, amplitudeSpectrum, envelope };
