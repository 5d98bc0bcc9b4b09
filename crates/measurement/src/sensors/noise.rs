//! Reproducible white Gaussian noise, added at the output rate.
//!
//! # Where the noise is drawn, and why the density is the same
//!
//! A channel's noise is specified as a one-sided amplitude density ρ
//! (unit/√Hz) over the band it is read in. A white sequence of variance σ²
//! at rate f has the one-sided power spectral density 2σ²/f, flat over
//! 0 … f/2. The chain used to add it at the step rate fs_step = D·fs with
//! σ_step = ρ·√(fs_step/2), before the anti-alias filter H: the output's
//! density was then ρ²·Σₖ|H(f + k·fs)|² (the decimation folds the images),
//! that is ρ² over the pass band (the folded images lie ≥ 33 dB down below
//! 0.45·fs), rolling off above the corner.
//!
//! It is now added after the anti-alias filter and the decimation, with
//! σ = ρ·√(fs/2) per output sample ([`noise_sigma`]): its density is ρ²
//! flat over the whole output band 0 … fs/2, hence the same ρ² over the
//! pass band, at 1/D of the draws (16 per sample instead of 16 per step).
//! What differs, and only there: between the anti-alias corner and fs/2
//! the density stays ρ² instead of rolling off, so the total variance over
//! 0 … fs/2 is ≈ 10 % higher with the default 0.45·fs corner; and with the
//! anti-alias filter disabled the noise no longer aliases (it used to fold
//! D times its density into the band). The accelerometers' IEPE high-pass
//! still acts on the noise (it follows the noise in the chain).
//!
//! The sensor tests measure the output PSD with a Welch estimate and check
//! it against ρ² in the pass band and above it.
//!
//! # The generator
//!
//! Each channel draws from its own stream: xoshiro256++ seeded from
//! `sensors.seed` by SplitMix64, then advanced by `stream` jumps of 2¹²⁸
//! steps, so streams never overlap, channels are independent of each other
//! and of the order in which they are evaluated, and a run is reproducible
//! sample for sample. Normal deviates come from a 256-layer ziggurat
//! (Marsaglia & Tsang 2000, with the layer index, sign and abscissa taken
//! from disjoint bits of one 64-bit draw, as Doornik 2005 recommends); both
//! are written out here so that the sequence does not depend on a crate's
//! version. (This replaced ChaCha8 with Marsaglia's polar method at the
//! step rate: for a given seed the noise sequence changed.)

use super::stage::{Rate, Row, Stage};
use crate::channels::ChannelSpec;
use crate::config::NoiseConfig;
use crate::grid::SampleGrid;
use std::sync::LazyLock;

/// Standard deviation per sample of white noise whose one-sided density is
/// `density` at sample rate `rate_hz`: σ = ρ·√(rate/2).
pub fn noise_sigma(density: f64, rate_hz: f64) -> f64 {
    density * (0.5 * rate_hz).sqrt()
}

/// The xoshiro256++ generator (Blackman & Vigna), 2²⁵⁶ − 1 period.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Xoshiro256PlusPlus {
    s: [u64; 4],
}

impl Xoshiro256PlusPlus {
    /// From its state (not all zero).
    pub fn from_state(s: [u64; 4]) -> Self {
        Self { s }
    }

    /// Stream `stream` of `seed`: the state of four SplitMix64 outputs of
    /// `seed`, advanced by `stream` jumps of 2¹²⁸ steps.
    pub fn stream(seed: u64, stream: u64) -> Self {
        let mut sm = seed;
        let mut rng = Self::from_state(std::array::from_fn(|_| split_mix64(&mut sm)));
        for _ in 0..stream {
            rng.jump();
        }
        rng
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Advance by 2¹²⁸ steps.
    pub fn jump(&mut self) {
        const JUMP: [u64; 4] = [
            0x180e_c6d3_3cfd_0aba,
            0xd5a6_1266_f0c9_392c,
            0xa958_2618_e03f_c9aa,
            0x39ab_dc45_29b1_661c,
        ];
        let mut acc = [0_u64; 4];
        for word in JUMP {
            for bit in 0..64 {
                if word & (1 << bit) != 0 {
                    for (a, s) in acc.iter_mut().zip(&self.s) {
                        *a ^= s;
                    }
                }
                self.next_u64();
            }
        }
        self.s = acc;
    }

    /// Uniform in (0, 1), 53 random bits.
    #[inline]
    fn open_unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * UNIT
    }

    /// A standard normal deviate (ziggurat).
    #[inline]
    pub fn standard_normal(&mut self) -> f64 {
        self.standard_normal_from(&ZIGGURAT)
    }

    /// [`Self::standard_normal`] with the tables at hand: the fast path
    /// (a point inside the layer's inner rectangle, 99 % of the draws).
    #[inline(always)]
    fn standard_normal_from(&mut self, z: &Ziggurat) -> f64 {
        let bits = self.next_u64();
        let layer = (bits & 0xff) as usize;
        let x = abscissa(bits) * z.x[layer];
        if x < z.x[layer + 1] {
            let sign = (bits << 55) & (1 << 63);
            return f64::from_bits(x.to_bits() | sign);
        }
        // By value, so that the caller's state stays in registers on the
        // fast path.
        let (deviate, rng) = Self::standard_normal_slow(self.clone(), z, bits, x);
        *self = rng;
        deviate
    }

    /// The rest of the ziggurat, for a first draw `bits` whose abscissa
    /// `x` fell outside its layer's inner rectangle; returns the deviate
    /// and the generator after it.
    #[cold]
    #[inline(never)]
    fn standard_normal_slow(mut rng: Self, z: &Ziggurat, bits: u64, x: f64) -> (f64, Self) {
        let deviate = rng.standard_normal_beyond(z, bits, x);
        (deviate, rng)
    }

    /// [`Self::standard_normal_slow`] in place.
    fn standard_normal_beyond(&mut self, z: &Ziggurat, mut bits: u64, mut x: f64) -> f64 {
        loop {
            let layer = (bits & 0xff) as usize;
            let sign = (bits << 55) & (1 << 63);
            if x < z.x[layer + 1] {
                return f64::from_bits(x.to_bits() | sign);
            }
            if layer == 0 {
                // The tail beyond r (Marsaglia 1964).
                loop {
                    let a = -self.open_unit().ln() / ZIGGURAT_R;
                    let b = -self.open_unit().ln();
                    if 2.0 * b > a * a {
                        return f64::from_bits((ZIGGURAT_R + a).to_bits() | sign);
                    }
                }
            }
            // The wedge between the layer's inner rectangle and the curve.
            let y = z.f[layer] + self.open_unit() * (z.f[layer + 1] - z.f[layer]);
            if y < (-0.5 * x * x).exp() {
                return f64::from_bits(x.to_bits() | sign);
            }
            bits = self.next_u64();
            x = abscissa(bits) * z.x[bits as usize & 0xff];
        }
    }
}

/// 2⁻⁵³.
const UNIT: f64 = 1.0 / (1_u64 << 53) as f64;

/// The top 53 bits of `bits` as a fraction of 1: (bits >> 11)·2⁻⁵³. The
/// integer is below 2⁵³, so converting it as signed is exact and one
/// instruction (unsigned needs a sequence without AVX-512).
#[inline(always)]
fn abscissa(bits: u64) -> f64 {
    ((bits >> 11) as i64) as f64 * UNIT
}

/// SplitMix64 (Steele, Lea & Flood), for seeding.
fn split_mix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Layers of the ziggurat.
const LAYERS: usize = 256;
/// Where the tail starts, for 256 layers.
const ZIGGURAT_R: f64 = 3.654_152_885_361_009;
/// The area of each layer: r·f(r) + ∫_r^∞ f, f(x) = exp(−x²/2).
const ZIGGURAT_V: f64 = 4.928_673_233_974_658e-3;

/// Layer edges x[i] (decreasing, x[0] = v/f(r) the base layer's virtual
/// width, x[1] = r, x[256] = 0) and f(x[i]).
struct Ziggurat {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
}

static ZIGGURAT: LazyLock<Ziggurat> = LazyLock::new(|| {
    let density = |x: f64| (-0.5 * x * x).exp();
    let mut x = [0.0; LAYERS + 1];
    x[0] = ZIGGURAT_V / density(ZIGGURAT_R);
    x[1] = ZIGGURAT_R;
    for i in 1..LAYERS - 1 {
        x[i + 1] = (-2.0 * (ZIGGURAT_V / x[i] + density(x[i])).ln()).sqrt();
    }
    x[LAYERS] = 0.0;
    let f = x.map(density);
    Ziggurat { x, f }
});

/// Deviates drawn per channel at a time.
const BATCH: usize = 64;

/// Streams drawn side by side ([`Lanes`]).
const LANES: usize = 4;

/// Four xoshiro256++ streams side by side, `s[word][lane]`, so that their
/// updates are one AVX2 instruction each; lane by lane the arithmetic of
/// [`Xoshiro256PlusPlus::next_u64`].
#[derive(Debug, Clone, PartialEq, Eq)]
struct Lanes {
    s: [[u64; LANES]; 4],
}

impl Lanes {
    /// The next 64 random bits of every lane.
    #[inline(always)]
    fn next_u64(&mut self) -> [u64; LANES] {
        let [s0, s1, s2, s3] = &mut self.s;
        let mut result = [0; LANES];
        for l in 0..LANES {
            result[l] = s0[l]
                .wrapping_add(s3[l])
                .rotate_left(23)
                .wrapping_add(s0[l]);
            let t = s1[l] << 17;
            s2[l] ^= s0[l];
            s3[l] ^= s1[l];
            s1[l] ^= s2[l];
            s0[l] ^= s3[l];
            s2[l] ^= t;
            s3[l] = s3[l].rotate_left(45);
        }
        result
    }

    /// Lane `l` as a generator of its own.
    fn lane(&self, l: usize) -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::from_state(self.s.map(|w| w[l]))
    }

    /// Set lane `l` to `rng`'s state.
    fn set_lane(&mut self, l: usize, rng: &Xoshiro256PlusPlus) {
        for (w, v) in self.s.iter_mut().zip(rng.s) {
            w[l] = v;
        }
    }
}

/// `m` (< 2⁵³) as f64, exactly, in integer and floating-point operations
/// that AVX2 has for four lanes (it has no 64-bit integer conversion):
/// (2⁸⁴ + hi·2³²) − (2⁸⁴ + 2⁵²) + (2⁵² + lo), each step exact.
#[inline(always)]
fn exact_f64(m: u64) -> f64 {
    let hi = f64::from_bits((m >> 32) | 0x4530_0000_0000_0000);
    let lo = f64::from_bits((m & 0xffff_ffff) | 0x4330_0000_0000_0000);
    (hi - f64::from_bits(0x4530_0000_0010_0000)) + lo
}

/// White Gaussian noise on every channel of a set (a [`Stage`] at the
/// sample rate): each channel adds σ·N(0, 1) from its own stream. The
/// deviates are drawn in batches of 64 per channel, four streams side by
/// side (the lanes above the channel count draw deviates nobody reads);
/// a channel's sequence is the same as one drawn deviate by deviate.
#[derive(Debug, Clone, PartialEq)]
pub struct WhiteNoise {
    sigma: f64,
    channels: usize,
    /// Channel c's stream is lane c % 4 of group c / 4.
    groups: Vec<Lanes>,
    /// σ·N(0, 1) ahead, sample-major: sample j of channel c at
    /// `j · 4·groups + c` (a sample's deviates side by side, added to a
    /// row in one pass).
    drawn: Vec<f64>,
    /// The next deviate of every batch.
    next: usize,
    wide: Avx2,
}

/// The processor's AVX2 (x86-64-v3), when it has it: the streams'
/// updates are then explicit four-lane instructions (the compiler left to
/// itself splits them into scalar rotates).
#[derive(Debug, Clone, Copy)]
struct Avx2(#[cfg(target_arch = "x86_64")] Option<pulp::x86::V3>);

impl Avx2 {
    fn detect() -> Self {
        Self(
            #[cfg(target_arch = "x86_64")]
            pulp::x86::V3::try_new(),
        )
    }
}

/// A property of the processor: equal whatever it holds.
impl PartialEq for Avx2 {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Four lanes' state in AVX2 registers, `[word]`: a vector type, so that
/// the compiler does not split it into scalars across the loop.
#[cfg(target_arch = "x86_64")]
type WideLanes = [std::arch::x86_64::__m256i; 4];

/// [`Lanes::next_u64`] in AVX2 instructions (the same bits).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn next_u64_v3(simd: pulp::x86::V3, state: &mut WideLanes) -> [u64; LANES] {
    let x = simd.avx2;
    let [s0, s1, s2, s3] = *state;
    let sum = x._mm256_add_epi64(s0, s3);
    let rotated = x._mm256_or_si256(
        x._mm256_slli_epi64::<23>(sum),
        x._mm256_srli_epi64::<41>(sum),
    );
    let result = x._mm256_add_epi64(rotated, s0);
    let t = x._mm256_slli_epi64::<17>(s1);
    let s2 = x._mm256_xor_si256(s2, s0);
    let s3 = x._mm256_xor_si256(s3, s1);
    let s1 = x._mm256_xor_si256(s1, s2);
    let s0 = x._mm256_xor_si256(s0, s3);
    let s2 = x._mm256_xor_si256(s2, t);
    let s3 = x._mm256_or_si256(x._mm256_slli_epi64::<45>(s3), x._mm256_srli_epi64::<19>(s3));
    *state = [s0, s1, s2, s3];
    pulp::cast(result)
}

impl WhiteNoise {
    /// Standard deviation `sigma` per sample; channel c draws from stream
    /// `streams[c]` of `seed`.
    pub fn new(sigma: f64, seed: u64, streams: impl IntoIterator<Item = u64>) -> Self {
        let streams: Vec<Xoshiro256PlusPlus> = streams
            .into_iter()
            .map(|s| Xoshiro256PlusPlus::stream(seed, s))
            .collect();
        let groups: Vec<Lanes> = streams
            .chunks(LANES)
            .map(|g| {
                // A lane without a channel: any state but zero.
                let mut lanes = Lanes {
                    s: [[1, 2, 3, 4]; 4],
                };
                for (l, rng) in g.iter().enumerate() {
                    lanes.set_lane(l, rng);
                }
                lanes
            })
            .collect();
        Self {
            sigma,
            channels: streams.len(),
            drawn: vec![0.0; groups.len() * LANES * BATCH],
            groups,
            next: BATCH,
            wide: Avx2::detect(),
        }
    }

    /// The standard deviation per sample.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Draw the next batch of every channel.
    #[inline(never)]
    fn draw(&mut self) {
        let z: &Ziggurat = &ZIGGURAT;
        let sigma = self.sigma;
        let width = self.groups.len() * LANES;
        let wide = self.wide;
        for (g, lanes) in self.groups.iter_mut().enumerate() {
            let drawn = &mut self.drawn;
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = wide.0 {
                let next = move |l: &mut WideLanes| next_u64_v3(v3, l);
                let from = |l: &Lanes| l.s.map(pulp::cast);
                let to = |w: &WideLanes| Lanes {
                    s: w.map(pulp::cast),
                };
                v3.vectorize(move || {
                    draw_group((next, from, to), lanes, z, sigma, drawn, width, g * LANES)
                });
                continue;
            }
            let same = |l: &Lanes| l.clone();
            let lanes_of = (Lanes::next_u64, same, same);
            draw_group(lanes_of, lanes, z, sigma, drawn, width, g * LANES);
        }
        self.next = 0;
    }

    /// Add the next deviate of each channel to `values`.
    #[inline(always)]
    fn add_next(&mut self, values: &mut [f64]) {
        if self.next == BATCH {
            self.draw();
        }
        let first = self.next * self.groups.len() * LANES;
        let n = self.channels;
        for (v, d) in values.iter_mut().zip(&self.drawn[first..first + n]) {
            *v += d;
        }
        self.next += 1;
    }
}

/// A batch of σ·N(0, 1) of the four streams of `lanes` into `drawn`
/// (sample j of lane l at `j · width + first + l`): per lane the ziggurat
/// of [`Xoshiro256PlusPlus::standard_normal`], the fast path for all four
/// lanes at once, the rest lane by lane on its own stream.
#[inline(always)]
fn draw_group<S>(
    (next, from, to): (
        impl Fn(&mut S) -> [u64; LANES] + Copy,
        impl Fn(&Lanes) -> S,
        impl Fn(&S) -> Lanes,
    ),
    lanes: &mut Lanes,
    z: &Ziggurat,
    sigma: f64,
    drawn: &mut [f64],
    width: usize,
    first: usize,
) {
    let mut rows = drawn.chunks_exact_mut(width);
    let mut state = from(lanes);
    while let Some((bits, x, out)) = draw_fast(next, &mut state, z, sigma, &mut rows, first) {
        let (after, deviates) = draw_lanes_beyond(to(&state), z, sigma, bits, x);
        *out = deviates;
        state = from(&after);
    }
    *lanes = to(&state);
}

/// [`draw_group`]'s fast path over the rows of `rows` until a draw has a
/// lane outside its layer's inner rectangle: returns that draw (bits,
/// abscissae) and its row's lanes, `lanes` just after it. A loop without
/// a call, so that the state stays in registers.
#[inline(always)]
fn draw_fast<'a, S>(
    next: impl Fn(&mut S) -> [u64; LANES],
    lanes: &mut S,
    z: &Ziggurat,
    sigma: f64,
    rows: &mut std::slice::ChunksExactMut<'a, f64>,
    first: usize,
) -> Option<([u64; LANES], [f64; LANES], &'a mut [f64; LANES])> {
    let mut slow = None;
    for sample in rows.by_ref() {
        let Some(out) = sample
            .get_mut(first..)
            .and_then(|s| s.first_chunk_mut::<LANES>())
        else {
            unreachable!("a group's lanes lie within a sample's width")
        };
        let bits = next(lanes);
        let mut x = [0.0; LANES];
        let mut inner = true;
        for l in 0..LANES {
            let layer = (bits[l] & 0xff) as usize;
            x[l] = exact_f64(bits[l] >> 11) * UNIT * z.x[layer];
            inner &= x[l] < z.x[layer + 1];
        }
        if !inner {
            slow = Some((bits, x, out));
            break;
        }
        for l in 0..LANES {
            let sign = (bits[l] << 55) & (1 << 63);
            out[l] = sigma * f64::from_bits(x[l].to_bits() | sign);
        }
    }
    slow
}

/// The lanes of a draw (first draws `bits`, abscissae `x`) of which one
/// at least fell outside its layer's inner rectangle: each lane finished
/// on its own stream ([`Xoshiro256PlusPlus::standard_normal_beyond`]);
/// returns the lanes after it and the deviates times `sigma`.
#[cold]
#[inline(never)]
fn draw_lanes_beyond(
    mut lanes: Lanes,
    z: &Ziggurat,
    sigma: f64,
    bits: [u64; LANES],
    x: [f64; LANES],
) -> (Lanes, [f64; LANES]) {
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        let mut rng = lanes.lane(l);
        out[l] = sigma * rng.standard_normal_beyond(z, bits[l], x[l]);
        lanes.set_lane(l, &rng);
    }
    (lanes, out)
}

impl Stage for WhiteNoise {
    fn kind(&self) -> &'static str {
        "white_noise"
    }

    fn rate(&self) -> Rate {
        Rate::Sample
    }

    #[inline]
    fn process(&mut self, values: &mut [f64]) {
        self.add_next(values);
    }

    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        for row in rows {
            self.add_next(&mut row[..channels]);
        }
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// The noise of `config` for `channels` on `grid` (σ = ρ·√(fs/2) at the
/// sample rate, each channel on its table stream of `seed`). `None` when
/// disabled or of zero density.
pub fn white_noise(
    config: &NoiseConfig,
    grid: &SampleGrid,
    seed: u64,
    channels: &[ChannelSpec],
) -> Option<WhiteNoise> {
    (config.enabled && config.density > 0.0).then(|| {
        WhiteNoise::new(
            noise_sigma(config.density, grid.sample_rate_hz()),
            seed,
            channels.iter().map(|c| c.noise_stream),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro_known_answers() {
        let mut rng = Xoshiro256PlusPlus::from_state([1, 2, 3, 4]);
        let got: Vec<u64> = (0..5).map(|_| rng.next_u64()).collect();
        assert_eq!(
            got,
            [
                41_943_041,
                58_720_359,
                3_588_806_011_781_223,
                3_591_011_842_654_386,
                9_228_616_714_210_784_205
            ]
        );
    }

    #[test]
    fn the_ziggurat_closes() {
        let z = &*ZIGGURAT;
        // The top layer ends at the mode: f(x[255]) + v/x[255] = 1.
        let top = z.f[LAYERS - 1] + ZIGGURAT_V / z.x[LAYERS - 1];
        assert!((top - 1.0).abs() < 1e-12, "{top}");
        assert!(z.x.windows(2).all(|w| w[0] > w[1]));
    }

    #[test]
    fn moments_tails_and_independent_streams() {
        let n = 1_000_000;
        let mut a = Xoshiro256PlusPlus::stream(7, 0);
        let mut b = Xoshiro256PlusPlus::stream(7, 1);
        let (mut s1, mut s2, mut s4, mut sab) = (0.0, 0.0, 0.0, 0.0);
        // |x| beyond 1, 2, 3, 4 (two-sided normal tail probabilities).
        let mut beyond = [0_u32; 4];
        for _ in 0..n {
            let (x, y) = (a.standard_normal(), b.standard_normal());
            s1 += x;
            s2 += x * x;
            s4 += x.powi(4);
            sab += x * y;
            for (k, count) in beyond.iter_mut().enumerate() {
                if x.abs() > (k + 1) as f64 {
                    *count += 1;
                }
            }
        }
        let nf = n as f64;
        let var = s2 / nf;
        assert!((s1 / nf).abs() < 0.005, "mean {}", s1 / nf);
        assert!((var - 1.0).abs() < 0.005, "variance {var}");
        assert!((s4 / nf / (var * var) - 3.0).abs() < 0.03, "kurtosis");
        assert!((sab / nf).abs() < 0.005, "correlation of streams 0 and 1");
        let expect = [
            0.317_310_507_9,
            0.045_500_263_9,
            0.002_699_796_1,
            0.000_063_342_5,
        ];
        for (k, (&count, p)) in beyond.iter().zip(expect).enumerate() {
            let mean = p * nf;
            let sd = (mean * (1.0 - p)).sqrt();
            assert!(
                (f64::from(count) - mean).abs() < 5.0 * sd,
                "|x| > {}: {count} vs {mean:.0} ± {sd:.0}",
                k + 1
            );
        }
    }

    #[test]
    fn same_seed_same_stream_same_sequence() {
        let draw = |seed, stream| -> Vec<f64> {
            let mut g = Xoshiro256PlusPlus::stream(seed, stream);
            (0..100).map(|_| g.standard_normal()).collect()
        };
        assert_eq!(draw(42, 3), draw(42, 3));
        assert_ne!(draw(42, 3), draw(43, 3));
        assert_ne!(draw(42, 3), draw(42, 4));
    }

    /// Four streams side by side draw each stream's own sequence, slow
    /// paths and unused lanes included.
    #[test]
    fn the_lanes_draw_each_stream_as_alone() {
        let streams = [0, 1, 2, 3, 4, 9, 17];
        let mut noise = WhiteNoise::new(0.5, 11, streams);
        let mut by_hand = streams.map(|s| Xoshiro256PlusPlus::stream(11, s));
        for _ in 0..50 * BATCH {
            let mut v = [0.0; 7];
            noise.process(&mut v);
            for (v, rng) in v.iter().zip(&mut by_hand) {
                assert_eq!(v.to_bits(), (0.5 * rng.standard_normal()).to_bits());
            }
        }
    }

    /// The same without AVX2 (the path of a processor that lacks it).
    #[test]
    fn the_lanes_without_avx2_draw_the_same() {
        let streams = [5, 6, 7, 8, 30];
        let mut wide = WhiteNoise::new(1.5, 2, streams);
        let mut narrow = WhiteNoise::new(1.5, 2, streams);
        narrow.wide = Avx2(
            #[cfg(target_arch = "x86_64")]
            None,
        );
        for _ in 0..20 * BATCH {
            let (mut a, mut b) = ([0.0; 5], [0.0; 5]);
            wide.process(&mut a);
            narrow.process(&mut b);
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        }
    }

    #[test]
    fn exact_f64_is_the_conversion() {
        let mut rng = Xoshiro256PlusPlus::stream(3, 0);
        for m in [0, 1, (1 << 32) - 1, 1 << 32, (1 << 53) - 1] {
            assert_eq!(exact_f64(m), m as f64);
        }
        for _ in 0..10_000 {
            let m = rng.next_u64() >> 11;
            assert_eq!(exact_f64(m), m as f64);
        }
    }

    #[test]
    fn the_stage_adds_sigma_per_channel_from_each_stream() {
        let mut noise = WhiteNoise::new(2.0, 5, [3, 8]);
        let mut by_hand = [
            Xoshiro256PlusPlus::stream(5, 3),
            Xoshiro256PlusPlus::stream(5, 8),
        ];
        // Across batch boundaries.
        for _ in 0..3 * BATCH + 5 {
            let mut v = [1.0, -1.0];
            noise.process(&mut v);
            assert_eq!(v[0], 1.0 + 2.0 * by_hand[0].standard_normal());
            assert_eq!(v[1], -1.0 + 2.0 * by_hand[1].standard_normal());
        }
        // Priming draws nothing.
        noise.prime(&mut [0.0, 0.0]);
        let mut v = [0.0, 0.0];
        noise.process(&mut v);
        assert_eq!(v[0], 2.0 * by_hand[0].standard_normal());
    }
}
