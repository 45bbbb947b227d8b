//! Ground truths for the two bloom passes: an exact Gaussian blur, the soft-knee bright pass,
//! the sum of Gaussians that the GPU's mip-chain bloom approximates, and a texel-by-texel CPU
//! copy of that mip chain to measure the approximation with.
//!
//! # Gaussian blur
//! `gaussian_blur` convolves with the sampled Gaussian `exp(-k²/2σ²)` (k in pixels), once along
//! rows and once along columns (the 2-D Gaussian is separable). The kernel is truncated at radius
//! `ceil(4σ)` and renormalised to sum 1: the mass of a normal distribution beyond ±4σ is
//! 2·Q(4) ≈ 6.3e-5, so the truncation moves at most that fraction of the energy, and shrinks the
//! variance by ≈ 8·φ(4) ≈ 0.1 %. Out-of-range reads take the nearest edge texel, as the
//! GPU's CLAMP_TO_EDGE sampler does, so a constant image stays constant.
//!
//! # Bright pass
//! The "course" bloom thresholds with the quadratic soft knee of Unity's post-processing stack:
//! with brightness b = max(r, g, b), `soft = clamp(b − t + k, 0, 2k)² / (4k + ε)` and the colour
//! is scaled by `max(soft, b − t) / max(b, ε)`. Below t − k nothing passes, above t + k the
//! brightness is reduced by t (hue kept), and between them a parabola joins the two with matching
//! value and slope.
//!
//! # The GPU mip chain (physically based bloom)
//! After Jimenez, "Next Generation Post Processing in Call of Duty: Advanced Warfare", SIGGRAPH
//! 2014 Advances in Real-Time Rendering. Level 0 is the full-resolution HDR image; bloom mips
//! m = 0..N−1 have texels of 2^(m+1) full-resolution pixels.
//! - **Down step** into mip m reads the level above (texel s = 2^m px; the HDR image for m = 0).
//!   The output texel centre lies on the corner shared by four input texels; 13 bilinear taps at
//!   offsets (input texels, from that corner) (±2,±2) weight 1/32, (0,±2) and (±2,0) weight 1/16,
//!   (0,0) weight 1/8 and (±1,±1) weight 1/8. Each tap lands on a texel corner, so it is the mean
//!   of the 2×2 texels around it.
//! - **Up step** from mip m+1 into mip m (output texel s = 2^(m+1) px, source texel 2s): a 3×3
//!   tent [1 2 1]⊗[1 2 1]/16 with taps one output texel apart, each a bilinear sample of the
//!   coarser mip. It is mixed with the down chain's mip m as a running average,
//!   `up_m = w·tent(up_{m+1}) + (1 − w)·down_m` with w = (N − 1 − m)/(N − m), so every level ends
//!   with weight 1/N (the same as summing the levels and dividing by N).
//! - **Composite**: a plain bilinear upsample of the accumulated mip 0 into full resolution
//!   (s = 1 px; the tent at half resolution has smoothed it already), and
//!   `final = (1 − i)·hdr + i·average`.
//!
//! The first down step can weight its five 4×4 boxes by 1/(1 + luma) (Karis 2013, the shader's
//! KARIS specialisation) against fireflies; that is non-linear and not modelled here, so the
//! references match the chain with KARIS off.
//!
//! # The sum of Gaussians it approximates
//! Mip k's contribution to the output has passed the down steps 0..=k, the up steps k→k−1 … 1→0
//! and the composite. Variances of convolved kernels add (they are the variances of sums of
//! independent offsets), so in full-resolution pixels², per axis,
//!
//! σ_k² = Σ_{m=0..=k} V_down·(2^m)² + Σ_{m=0..k} V_up·(2^(m+1))² + V_composite·1²,
//!
//! with V_down (input texels²), V_up and V_composite (output texels²) the per-axis variances of
//! the steps' effective discrete kernels, computed below from the tap lists. Across a resampling step
//! the sum is exact for the impulse response's second moment averaged over the input's sub-texel
//! phase; the tests check it against the simulated chain.
//!
//! V_up is the tent's variance (1/2) plus that of the bilinear weights the output texel centres
//! actually get: they sit a quarter of a source texel off the source centres, giving weights
//! 3/4 and 1/4 at ±1/2 and ±3/2 output texels, variance 3/4 — not the continuous triangle's
//! (2)²/6 = 2/3, which would hold only for outputs uniformly spread between source centres.
//! Hence V_up = 5/4, V_down = 7/4, V_composite = 3/4 (the bilinear weights alone), and
//! σ_k² = 4^(k+1) − 3/2 exactly. `reference_mip` is
//! `(1 − i)·hdr + i·(1/N)·Σ_k blur(hdr, σ_k)`; it has no threshold, as the mip bloom
//! redistributes all of the energy.

use std::thread;

/// Truncation radius of the Gaussian kernel, in standard deviations: the tail beyond ±4σ holds
/// ≈ 6.3e-5 of the mass.
pub const KERNEL_RADIUS_SIGMAS: f64 = 4.0;
/// Guards the bright pass's divisions (brightness and knee are in linear HDR units).
const BRIGHT_PASS_EPSILON: f64 = 1e-5;
/// Down-step taps: (x, y) offset in input texels from the shared corner, and weight.
const DOWN_TAPS: [(f64, f64, f64); 13] = [
    (-2.0, -2.0, 0.03125),
    (0.0, -2.0, 0.0625),
    (2.0, -2.0, 0.03125),
    (-1.0, -1.0, 0.125),
    (1.0, -1.0, 0.125),
    (-2.0, 0.0, 0.0625),
    (0.0, 0.0, 0.125),
    (2.0, 0.0, 0.0625),
    (-1.0, 1.0, 0.125),
    (1.0, 1.0, 0.125),
    (-2.0, 2.0, 0.03125),
    (0.0, 2.0, 0.0625),
    (2.0, 2.0, 0.03125),
];
/// Up-step tent along one axis: (offset in output texels, weight); the 2-D tent is its square.
const TENT_TAPS: [(f64, f64); 3] = [(-1.0, 0.25), (0.0, 0.5), (1.0, 0.25)];
/// Size of one up-step source texel, in output texels (each mip halves the resolution).
const UP_SOURCE_TEXEL: f64 = 2.0;

/// An RGB image of linear HDR values, row-major from the top row.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Texels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height` texels; texel (x, y) is at `y * width + x`.
    pub texels: Vec<[f64; 3]>,
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        Self::filled(width, height, [0.0; 3])
    }

    /// An image with every texel set to `rgb`.
    pub fn filled(width: usize, height: usize, rgb: [f64; 3]) -> Self {
        Self {
            width,
            height,
            texels: vec![rgb; width * height],
        }
    }

    /// Texel (x, y); panics outside the image.
    pub fn get(&self, x: usize, y: usize) -> [f64; 3] {
        assert!(
            x < self.width && y < self.height,
            "texel ({x}, {y}) outside the image"
        );
        self.texels[y * self.width + x]
    }

    /// Sets texel (x, y); panics outside the image.
    pub fn set(&mut self, x: usize, y: usize, rgb: [f64; 3]) {
        assert!(
            x < self.width && y < self.height,
            "texel ({x}, {y}) outside the image"
        );
        self.texels[y * self.width + x] = rgb;
    }

    /// Texel (x, y) with out-of-range coordinates moved to the nearest edge (CLAMP_TO_EDGE).
    pub fn get_clamped(&self, x: i64, y: i64) -> [f64; 3] {
        let x = x.clamp(0, self.width as i64 - 1) as usize;
        let y = y.clamp(0, self.height as i64 - 1) as usize;
        self.texels[y * self.width + x]
    }

    /// Row y as a slice.
    pub fn row(&self, y: usize) -> &[[f64; 3]] {
        &self.texels[y * self.width..(y + 1) * self.width]
    }

    /// A new image with `function` applied to every texel.
    pub fn map(&self, function: impl Fn([f64; 3]) -> [f64; 3]) -> Image {
        let texels = self.texels.iter().map(|&rgb| function(rgb)).collect();
        Image {
            width: self.width,
            height: self.height,
            texels,
        }
    }

    /// Bilinear sample at continuous texel coordinates (texel centres at i + 0.5), with
    /// clamp-to-edge reads, as a GPU linear sampler does.
    pub fn bilinear(&self, x: f64, y: f64) -> [f64; 3] {
        let (left, right_weight) = split_coordinate(x);
        let (top, bottom_weight) = split_coordinate(y);
        let corners = [
            (left, top, (1.0 - right_weight) * (1.0 - bottom_weight)),
            (left + 1, top, right_weight * (1.0 - bottom_weight)),
            (left, top + 1, (1.0 - right_weight) * bottom_weight),
            (left + 1, top + 1, right_weight * bottom_weight),
        ];
        let mut sum = [0.0; 3];
        for (corner_x, corner_y, weight) in corners {
            add_scaled(&mut sum, self.get_clamped(corner_x, corner_y), weight);
        }
        sum
    }

    fn transposed(&self) -> Image {
        let mut output = Image::new(self.height, self.width);
        for y in 0..self.height {
            for x in 0..self.width {
                output.texels[x * self.height + y] = self.texels[y * self.width + x];
            }
        }
        output
    }
}

/// The texel left of (or at) a continuous coordinate and the weight of the one after it.
fn split_coordinate(coordinate: f64) -> (i64, f64) {
    let shifted = coordinate - 0.5;
    let floor = shifted.floor();
    (floor as i64, shifted - floor)
}

fn add_scaled(sum: &mut [f64; 3], rgb: [f64; 3], weight: f64) {
    for channel in 0..3 {
        sum[channel] += weight * rgb[channel];
    }
}

/// Per-texel `first * first_weight + second * second_weight`; the images must match in size.
fn blend(first: &Image, first_weight: f64, second: &Image, second_weight: f64) -> Image {
    assert_eq!((first.width, first.height), (second.width, second.height));
    let mut output = first.map(|rgb| rgb.map(|value| value * first_weight));
    for (texel, &rgb) in output.texels.iter_mut().zip(&second.texels) {
        add_scaled(texel, rgb, second_weight);
    }
    output
}

/// Sum of each channel over all texels.
pub fn energy(image: &Image) -> [f64; 3] {
    let mut sum = [0.0; 3];
    for &rgb in &image.texels {
        add_scaled(&mut sum, rgb, 1.0);
    }
    sum
}

/// The normalised, truncated Gaussian kernel for `sigma` (pixels): `2·ceil(4σ) + 1` weights.
fn gaussian_weights(sigma: f64) -> Vec<f64> {
    let radius = (KERNEL_RADIUS_SIGMAS * sigma).ceil() as i64;
    let weights: Vec<f64> = (-radius..=radius)
        .map(|offset| (-((offset * offset) as f64) / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    weights.into_iter().map(|weight| weight / total).collect()
}

/// Convolves one row with `weights` (centred), reading beyond the ends as the end texels.
fn convolve_row(row: &[[f64; 3]], weights: &[f64], output: &mut [[f64; 3]]) {
    let radius = weights.len() / 2;
    let last = row.len() as i64 - 1;
    let padded: Vec<[f64; 3]> = (0..row.len() + 2 * radius)
        .map(|index| row[(index as i64 - radius as i64).clamp(0, last) as usize])
        .collect();
    for (x, texel) in output.iter_mut().enumerate() {
        let mut sum = [0.0; 3];
        for (&weight, rgb) in weights.iter().zip(&padded[x..x + weights.len()]) {
            sum[0] += weight * rgb[0];
            sum[1] += weight * rgb[1];
            sum[2] += weight * rgb[2];
        }
        *texel = sum;
    }
}

/// Convolves every row with `weights`, rows shared among the available threads.
fn convolve_rows(image: &Image, weights: &[f64]) -> Image {
    let mut output = Image::new(image.width, image.height);
    if image.width == 0 || image.height == 0 {
        return output;
    }
    let threads = thread::available_parallelism().map_or(1, |count| count.get());
    let rows_per_chunk = image.height.div_ceil(threads).max(1);
    let width = image.width;
    thread::scope(|scope| {
        for (chunk_index, chunk) in output.texels.chunks_mut(rows_per_chunk * width).enumerate() {
            scope.spawn(move || {
                for (row_in_chunk, output_row) in chunk.chunks_mut(width).enumerate() {
                    let y = chunk_index * rows_per_chunk + row_in_chunk;
                    convolve_row(image.row(y), weights, output_row);
                }
            });
        }
    });
    output
}

/// Separable Gaussian blur with standard deviation `sigma` in pixels, clamp-to-edge borders,
/// kernel truncated at radius ceil(4σ) and normalised; `sigma <= 0` returns the image unchanged.
pub fn gaussian_blur(image: &Image, sigma: f64) -> Image {
    if sigma <= 0.0 || image.texels.is_empty() {
        return image.clone();
    }
    let weights = gaussian_weights(sigma);
    let horizontal = convolve_rows(image, &weights);
    convolve_rows(&horizontal.transposed(), &weights).transposed()
}

/// Soft-knee bright pass: scales `rgb` by `max(soft, b − threshold) / max(b, ε)` where
/// b = max(r, g, b) and `soft = clamp(b − threshold + knee, 0, 2·knee)² / (4·knee + ε)`.
/// The factor is never negative; `knee = 0` gives a hard threshold.
pub fn bright_pass(rgb: [f64; 3], threshold: f64, knee: f64) -> [f64; 3] {
    let brightness = rgb[0].max(rgb[1]).max(rgb[2]);
    let soft = (brightness - threshold + knee).clamp(0.0, 2.0 * knee);
    let soft = soft * soft / (4.0 * knee + BRIGHT_PASS_EPSILON);
    let contribution = soft.max(brightness - threshold) / brightness.max(BRIGHT_PASS_EPSILON);
    rgb.map(|value| value * contribution)
}

/// Per-axis variance and mean of weighted positions.
fn weighted_variance(points: impl Iterator<Item = (f64, f64)> + Clone) -> (f64, f64) {
    let total: f64 = points.clone().map(|(_, weight)| weight).sum();
    let mean = points
        .clone()
        .map(|(position, weight)| position * weight)
        .sum::<f64>()
        / total;
    let variance = points
        .map(|(position, weight)| weight * (position - mean).powi(2))
        .sum::<f64>()
        / total;
    (variance, mean)
}

/// Per-axis variance, in input texels², of the down step's discrete kernel: each of the 13 taps
/// expanded into the four texels (centres ±½ from the tap) it averages.
pub fn down_filter_variance() -> f64 {
    let texels = DOWN_TAPS
        .iter()
        .flat_map(|&(tap_x, _, weight)| [-0.5, 0.5].map(|half| (tap_x + half, weight / 2.0)));
    weighted_variance(texels).0
}

/// Weights along one axis that an up-step output texel at `phase` (its centre minus the nearest
/// source centre below it, in output texels) gives to source centres, as (offset from the output
/// centre in output texels, weight): the tent taps, each split bilinearly.
fn up_filter_axis_weights(phase: f64) -> Vec<(f64, f64)> {
    let mut weights = Vec::new();
    for (tap_offset, tap_weight) in TENT_TAPS {
        let in_source = (phase + tap_offset) / UP_SOURCE_TEXEL;
        let below = in_source.floor();
        let fraction = in_source - below;
        let below_offset = below * UP_SOURCE_TEXEL - phase;
        weights.push((below_offset, tap_weight * (1.0 - fraction)));
        weights.push((below_offset + UP_SOURCE_TEXEL, tap_weight * fraction));
    }
    weights
}

/// Per-axis variance, in output texels², of the up step (tent of bilinear samples): the second
/// moment of its discrete weights about the output centre, averaged over the two phases output
/// centres take (¼ and ¾ of a source texel past a source centre). Equals the tent's ½ plus the
/// quarter-phase bilinear weights' ¾.
pub fn up_filter_variance_texels() -> f64 {
    let phases = [0.25, 0.75].map(|fraction| fraction * UP_SOURCE_TEXEL);
    let moments = phases.map(|phase| {
        up_filter_axis_weights(phase)
            .iter()
            .map(|&(offset, weight)| weight * offset * offset)
            .sum::<f64>()
    });
    moments.iter().sum::<f64>() / moments.len() as f64
}

/// Per-axis variance, in output texels², of the composite's plain bilinear upsample: the
/// quarter-phase weights ¾ and ¼ at ½ and 3/2 output texels, ¾.
pub fn composite_variance_texels() -> f64 {
    let weights = [(-0.5, 0.75), (1.5, 0.25)];
    weights
        .iter()
        .map(|&(offset, weight)| weight * offset * offset)
        .sum()
}

/// For each mip k < `levels`, the σ (full-resolution pixels) of the Gaussian its contribution
/// approximates: σ_k² = Σ_{m≤k} V_down·4^m + Σ_{m<k} V_up·4^(m+1) + V_composite (see the module
/// doc).
pub fn mip_sigmas(levels: usize) -> Vec<f64> {
    let down = down_filter_variance();
    let up = up_filter_variance_texels();
    let composite = composite_variance_texels();
    (0..levels)
        .map(|level| {
            let down_sum: f64 = (0..=level).map(|m| down * 4f64.powi(m as i32)).sum();
            let up_sum: f64 = (0..level).map(|m| up * 4f64.powi(m as i32 + 1)).sum();
            (down_sum + up_sum + composite).sqrt()
        })
        .collect()
}

/// The sum of Gaussians the mip chain approximates:
/// `(1 − intensity)·hdr + intensity·(1/N)·Σ_k gaussian_blur(hdr, σ_k)`; `levels = 0` returns
/// the image unchanged.
pub fn reference_mip(hdr: &Image, levels: usize, intensity: f64) -> Image {
    if levels == 0 {
        return hdr.clone();
    }
    let mut average = Image::new(hdr.width, hdr.height);
    for sigma in mip_sigmas(levels) {
        average = blend(
            &average,
            1.0,
            &gaussian_blur(hdr, sigma),
            1.0 / levels as f64,
        );
    }
    blend(hdr, 1.0 - intensity, &average, intensity)
}

/// The thresholded bloom: `hdr + intensity·gaussian_blur(bright_pass(hdr), sigma)`.
pub fn reference_course(
    hdr: &Image,
    threshold: f64,
    knee: f64,
    sigma: f64,
    intensity: f64,
) -> Image {
    let bright = hdr.map(|rgb| bright_pass(rgb, threshold, knee));
    blend(hdr, 1.0, &gaussian_blur(&bright, sigma), intensity)
}

/// One down step: the 13-tap filter into an image of half the size (rounded down, at least 1:
/// Vulkan's mip sizes). Output texel p's centre is the corner of source texels 2p and 2p + 1 (in
/// texel coordinates, not normalised ones), as in the GPU's `bloom_down` shader.
pub fn down_step(source: &Image) -> Image {
    let width = (source.width / 2).max(1);
    let height = (source.height / 2).max(1);
    down_step_to(source, width, height)
}

/// [`down_step`] into `width` × `height` (the first level of the GPU chain is the frame ÷ 2
/// rounded *up*, its last column and row reading the clamped edge).
pub fn down_step_to(source: &Image, width: usize, height: usize) -> Image {
    let mut output = Image::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let centre_x = 2.0 * x as f64 + 1.0;
            let centre_y = 2.0 * y as f64 + 1.0;
            let mut sum = [0.0; 3];
            for (tap_x, tap_y, weight) in DOWN_TAPS {
                add_scaled(
                    &mut sum,
                    source.bilinear(centre_x + tap_x, centre_y + tap_y),
                    weight,
                );
            }
            output.set(x, y, sum);
        }
    }
    output
}

/// One up step: the 3×3 tent of bilinear samples of `source`, taps one output texel apart, into
/// an image of `width` × `height`. Output texel p's centre is at source position (p + ½) / 2 for
/// every size (odd sizes too), as the GPU's texel-fetch tent (`tent_upsample`) assumes.
pub fn up_step(source: &Image, width: usize, height: usize) -> Image {
    let (scale_x, scale_y) = (0.5, 0.5);
    let mut output = Image::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0.0; 3];
            for (offset_y, weight_y) in TENT_TAPS {
                for (offset_x, weight_x) in TENT_TAPS {
                    let source_x = (x as f64 + 0.5 + offset_x) * scale_x;
                    let source_y = (y as f64 + 0.5 + offset_y) * scale_y;
                    add_scaled(
                        &mut sum,
                        source.bilinear(source_x, source_y),
                        weight_x * weight_y,
                    );
                }
            }
            output.set(x, y, sum);
        }
    }
    output
}

/// The GPU's mip-chain bloom computed texel by texel: N down steps, then from the coarsest the
/// running average `up_m = w·up_step(up_{m+1}) + (1 − w)·down_m`, w = (N − 1 − m)/(N − m), and
/// `(1 − intensity)·hdr + intensity·bilinear_step(up_0)`. `levels = 0` returns the image unchanged.
pub fn simulate_mip_chain(hdr: &Image, levels: usize, intensity: f64) -> Image {
    if levels == 0 {
        return hdr.clone();
    }
    // The first level is the frame ÷ 2 rounded up (the graph's `Divided(2)`), the others halve
    // as Vulkan's mip levels do.
    let mut mips = vec![down_step_to(
        hdr,
        hdr.width.div_ceil(2).max(1),
        hdr.height.div_ceil(2).max(1),
    )];
    for _ in 1..levels {
        let next = down_step(mips.last().expect("at least one mip"));
        mips.push(next);
    }
    let mut accumulated = mips.pop().expect("at least one mip");
    while let Some(finer) = mips.pop() {
        let level = mips.len() as f64;
        let coarser_weight = (levels as f64 - 1.0 - level) / (levels as f64 - level);
        let upsampled = up_step(&accumulated, finer.width, finer.height);
        accumulated = blend(&finer, 1.0 - coarser_weight, &upsampled, coarser_weight);
    }
    let composite = bilinear_step(&accumulated, hdr.width, hdr.height);
    blend(hdr, 1.0 - intensity, &composite, intensity)
}

/// The composite's upsample: a bilinear sample of `source` at each output centre, (p + ½) / 2.
pub fn bilinear_step(source: &Image, width: usize, height: usize) -> Image {
    let mut output = Image::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let at = ((x as f64 + 0.5) * 0.5, (y as f64 + 0.5) * 0.5);
            output.set(x, y, source.bilinear(at.0, at.1));
        }
    }
    output
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance for sums of a few thousand f64 terms.
    const SUM_TOLERANCE: f64 = 1e-9;

    fn impulse(width: usize, height: usize, x: usize, y: usize, rgb: [f64; 3]) -> Image {
        let mut image = Image::new(width, height);
        image.set(x, y, rgb);
        image
    }

    /// Per-axis second moments of channel 0 about the point (x, y) in pixel-centre coordinates.
    fn second_moments(image: &Image, centre_x: f64, centre_y: f64) -> (f64, f64) {
        let (mut total, mut moment_x, mut moment_y) = (0.0, 0.0, 0.0);
        for y in 0..image.height {
            for x in 0..image.width {
                let value = image.get(x, y)[0];
                total += value;
                moment_x += value * (x as f64 + 0.5 - centre_x).powi(2);
                moment_y += value * (y as f64 + 0.5 - centre_y).powi(2);
            }
        }
        (moment_x / total, moment_y / total)
    }

    /// Deterministic pseudo-random values in [0, 1) (a 64-bit LCG, Knuth's MMIX constants).
    fn pseudo_random_image(width: usize, height: usize, seed: u64) -> Image {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut image = Image::new(width, height);
        for texel in &mut image.texels {
            *texel = [next(), next(), next()];
        }
        image
    }

    #[test]
    fn zero_sigma_is_identity() {
        let image = pseudo_random_image(17, 9, 1);
        assert_eq!(gaussian_blur(&image, 0.0), image);
    }

    #[test]
    fn blur_of_constant_is_constant() {
        let image = Image::filled(40, 23, [1.5, 0.25, 7.0]);
        for texel in gaussian_blur(&image, 6.3).texels {
            for (value, expected) in texel.iter().zip([1.5, 0.25, 7.0]) {
                assert!((value - expected).abs() < 1e-12, "{value} vs {expected}");
            }
        }
    }

    #[test]
    fn blur_conserves_energy_away_from_borders() {
        let image = impulse(101, 81, 50, 40, [3.0, 2.0, 1.0]);
        let blurred = energy(&gaussian_blur(&image, 5.0));
        for (value, expected) in blurred.iter().zip([3.0, 2.0, 1.0]) {
            assert!(
                (value - expected).abs() < SUM_TOLERANCE * expected,
                "{value}"
            );
        }
    }

    #[test]
    fn blurred_impulse_variance_is_sigma_squared() {
        for sigma in [1.5, 4.0, 12.5] {
            let size = (12.0 * sigma) as usize + 1;
            let centre = size / 2;
            let blurred = gaussian_blur(&impulse(size, size, centre, centre, [1.0; 3]), sigma);
            let pixel_centre = centre as f64 + 0.5;
            let (variance_x, variance_y) = second_moments(&blurred, pixel_centre, pixel_centre);
            for variance in [variance_x, variance_y] {
                let error = (variance / (sigma * sigma) - 1.0).abs();
                assert!(error < 0.01, "σ = {sigma}: variance {variance}");
            }
        }
    }

    #[test]
    fn separable_blur_matches_direct_convolution_with_clamping() {
        let image = pseudo_random_image(13, 8, 7);
        let sigma = 1.7;
        let weights = gaussian_weights(sigma);
        let radius = (weights.len() / 2) as i64;
        let blurred = gaussian_blur(&image, sigma);
        for y in 0..image.height {
            for x in 0..image.width {
                let mut sum = [0.0; 3];
                for offset_y in -radius..=radius {
                    for offset_x in -radius..=radius {
                        let weight = weights[(offset_x + radius) as usize]
                            * weights[(offset_y + radius) as usize];
                        let texel = image.get_clamped(x as i64 + offset_x, y as i64 + offset_y);
                        add_scaled(&mut sum, texel, weight);
                    }
                }
                for (value, expected) in blurred.get(x, y).iter().zip(sum) {
                    assert!((value - expected).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn bright_pass_properties() {
        let (threshold, knee) = (1.0, 0.5);
        assert_eq!(bright_pass([0.4, 0.3, 0.49], threshold, knee), [0.0; 3]);
        let far = bright_pass([8.0, 4.0, 2.0], threshold, knee);
        let expected = [8.0, 4.0, 2.0].map(|value: f64| value * 7.0 / 8.0);
        for (value, wanted) in far.iter().zip(expected) {
            assert!(
                (value - wanted).abs() < 1e-12,
                "hue kept, brightness less threshold"
            );
        }
        // Continuous at the upper knee edge, and never decreasing with brightness.
        let edge = threshold + knee;
        let below = bright_pass([edge - 1e-7; 3], threshold, knee)[0];
        let above = bright_pass([edge + 1e-7; 3], threshold, knee)[0];
        assert!((below - above).abs() < 1e-4, "{below} vs {above}");
        let mut previous = 0.0;
        for step in 0..400 {
            let value = bright_pass([step as f64 * 0.01; 3], threshold, knee)[0];
            assert!(value >= previous - 1e-12 && value >= 0.0);
            previous = value;
        }
        let hard = bright_pass([0.9; 3], threshold, 0.0);
        assert_eq!(hard, [0.0; 3], "knee 0 is a hard threshold");
    }

    #[test]
    fn course_adds_blurred_bright_part_only() {
        let image = impulse(61, 61, 30, 30, [5.0, 5.0, 5.0]);
        let output = reference_course(&image, 1.0, 0.5, 4.0, 0.5);
        let added = energy(&output)[0] - energy(&image)[0];
        assert!((added - 0.5 * 4.0).abs() < 1e-9, "added {added}");
    }

    #[test]
    fn down_filter_weights_sum_to_one_and_variance_matches_impulses() {
        let total: f64 = DOWN_TAPS.iter().map(|tap| tap.2).sum();
        assert!((total - 1.0).abs() < 1e-15);
        // Brute force: the weight output texel (8, 8) gives to an impulse at each input texel.
        let (size, output_x, output_y) = (32, 8, 8);
        let corner = 2.0 * output_x as f64 + 1.0;
        let (mut total, mut moment_x, mut moment_y) = (0.0, 0.0, 0.0);
        for y in 8..24 {
            for x in 8..24 {
                let weight =
                    down_step(&impulse(size, size, x, y, [1.0; 3])).get(output_x, output_y)[0];
                total += weight;
                moment_x += weight * (x as f64 + 0.5 - corner).powi(2);
                moment_y += weight * (y as f64 + 0.5 - 2.0 * output_y as f64 - 1.0).powi(2);
            }
        }
        assert!((total - 1.0).abs() < 1e-12);
        assert!(
            (moment_x - down_filter_variance()).abs() < 1e-12,
            "{moment_x}"
        );
        assert!(
            (moment_y - down_filter_variance()).abs() < 1e-12,
            "{moment_y}"
        );
    }

    #[test]
    fn up_filter_variance_matches_impulses() {
        // A source impulse spreads over the finer image; its second moment about the source
        // centre is the up step's variance (in output texels), and its total is 4 (texels ×4).
        let source = impulse(16, 16, 8, 8, [1.0; 3]);
        let output = up_step(&source, 32, 32);
        let total = energy(&output)[0];
        assert!((total - 4.0).abs() < 1e-12, "{total}");
        let (variance_x, variance_y) = second_moments(&output, 17.0, 17.0);
        assert!(
            (variance_x - up_filter_variance_texels()).abs() < 1e-12,
            "{variance_x}"
        );
        assert!(
            (variance_y - up_filter_variance_texels()).abs() < 1e-12,
            "{variance_y}"
        );
    }

    #[test]
    fn mip_sigmas_grow_about_twice_per_level() {
        let sigmas = mip_sigmas(8);
        for pair in sigmas.windows(2) {
            let ratio = pair[1] / pair[0];
            assert!((1.95..2.5).contains(&ratio), "ratio {ratio}");
        }
        let last = sigmas[7] / sigmas[6];
        assert!((last - 2.0).abs() < 0.01, "ratio tends to 2: {last}");
    }

    #[test]
    fn mip_sigmas_match_simulated_chain() {
        // Level k alone through the chain: k+1 down steps, k up steps, the composite. The second
        // moment of an impulse's response, averaged over the impulse's sub-texel phases, is σ_k².
        let (size, levels) = (256, 4);
        let sigmas = mip_sigmas(levels);
        for (level, sigma) in sigmas.iter().enumerate() {
            let period = 1usize << (level + 1);
            let mut mean_variance = 0.0;
            for phase in 0..period {
                let x = size / 2 + phase;
                let mut mips = vec![impulse(size, 1, x, 0, [1.0; 3])];
                for _ in 0..=level {
                    mips.push(down_step(mips.last().unwrap()));
                }
                let mut current = mips.pop().unwrap();
                while let Some(finer) = mips.pop() {
                    // The last step, into the full-resolution image, is the composite's.
                    current = match mips.is_empty() {
                        true => bilinear_step(&current, finer.width, finer.height),
                        false => up_step(&current, finer.width, finer.height),
                    };
                }
                assert!((energy(&current)[0] - 1.0).abs() < 1e-9);
                mean_variance += second_moments(&current, x as f64 + 0.5, 0.5).0 / period as f64;
            }
            let expected = sigma * sigma;
            assert!(
                (mean_variance - expected).abs() < 1e-6 * expected,
                "{mean_variance} vs {expected}"
            );
        }
    }

    #[test]
    fn reference_mip_and_chain_conserve_energy() {
        let image = impulse(512, 512, 256, 256, [2.0, 1.0, 0.5]);
        for output in [
            reference_mip(&image, 5, 0.3),
            simulate_mip_chain(&image, 5, 0.3),
        ] {
            for (value, expected) in energy(&output).iter().zip([2.0, 1.0, 0.5]) {
                assert!(
                    (value - expected).abs() < SUM_TOLERANCE,
                    "{value} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn reference_mip_variance_matches_chain() {
        // The chain's response has variance exactly mean σ_k²; the Gaussians' is 0.1 % less (4σ
        // truncation). The shapes differ; that difference is what the comparison measures.
        let image = impulse(512, 512, 256, 256, [1.0; 3]);
        let reference = second_moments(&reference_mip(&image, 5, 1.0), 256.5, 256.5).0;
        let chain = second_moments(&simulate_mip_chain(&image, 5, 1.0), 256.5, 256.5).0;
        let expected = mip_sigmas(5).iter().map(|sigma| sigma * sigma).sum::<f64>() / 5.0;
        assert!(
            (reference / expected - 1.0).abs() < 0.01,
            "{reference} vs {expected}"
        );
        assert!(
            (chain / expected - 1.0).abs() < 1e-9,
            "{chain} vs {expected}"
        );
    }
}
