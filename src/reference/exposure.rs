//! The exposure passes in f64: the log-luminance histogram, the percentile window's mean, the
//! target exposure and the adaptation, step for step as `exposure_histogram.comp.glsl` and
//! `exposure.comp.glsl` do them. The GPU is held to this within one bin (its log2 is f32, so a
//! texel within an ulp of a bin edge may land in the neighbouring bin).

/// The grey card: the metered luminance is mapped to this (Reinhard et al. 2002's key).
pub const MIDDLE_GREY: f64 = 0.18;

/// The histogram's range: log2 luminance [min_log2, max_log2) in `bins` equal bins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bins {
    pub count: usize,
    pub min_log2: f64,
    pub max_log2: f64,
}

impl Bins {
    pub fn width(&self) -> f64 {
        (self.max_log2 - self.min_log2) / self.count as f64
    }

    /// The bin of a finite luminance: zero, negative and darker ones in bin 0 (no log of 0),
    /// brighter ones in the last bin.
    pub fn bin(&self, luminance: f64) -> usize {
        if luminance.is_nan() || luminance <= self.min_log2.exp2() {
            return 0;
        }
        let t = (luminance.log2() - self.min_log2) / (self.max_log2 - self.min_log2);
        ((t * self.count as f64).max(0.0) as usize).min(self.count - 1)
    }

    /// log2 luminance at the centre of `bin`.
    pub fn centre(&self, bin: usize) -> f64 {
        self.min_log2 + (bin as f64 + 0.5) * self.width()
    }
}

/// A histogram of an image's texels.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    pub counts: Vec<u64>,
    /// Texels with a NaN or infinite channel, left out of the bins.
    pub non_finite: u64,
}

impl Histogram {
    pub fn finite(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// Rec. 709 relative luminance of linear sRGB: the Y row of the RGB → XYZ matrix from the
/// primaries (0.212639, 0.715169, 0.072192), as `include/color.glsl` uses it.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    crate::color::luminance(rgb)
}

/// The histogram of `texels` (RGB; alpha ignored).
pub fn histogram(bins: &Bins, texels: &[[f32; 4]]) -> Histogram {
    let mut counts = vec![0u64; bins.count];
    let mut non_finite = 0;
    for t in texels {
        let rgb = [t[0], t[1], t[2]].map(f64::from);
        if rgb.iter().all(|c| c.is_finite()) {
            counts[bins.bin(luminance(rgb))] += 1;
        } else {
            non_finite += 1;
        }
    }
    Histogram { counts, non_finite }
}

/// How the exposure is chosen from a histogram and how it adapts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metering {
    /// The rank window, fractions of the finite texels (0.5, 0.95: the engines' usual choice).
    pub low: f64,
    pub high: f64,
    /// Stops added to the metered exposure.
    pub compensation: f64,
    /// The exposure's clamp, stops.
    pub min_ev: f64,
    pub max_ev: f64,
}

/// Mean log2 luminance of the texels ranked in [low, high) of the finite ones, each at its bin's
/// centre; None without a finite texel.
pub fn window_mean(bins: &Bins, histogram: &Histogram, metering: &Metering) -> Option<f64> {
    let total = histogram.finite() as f64;
    if total == 0.0 {
        return None;
    }
    let (low, high) = (metering.low * total, metering.high * total);
    let (mut below, mut weight, mut sum) = (0.0, 0.0, 0.0);
    for (bin, &n) in histogram.counts.iter().enumerate() {
        let n = n as f64;
        let inside = (below + n).min(high) - below.max(low);
        if inside > 0.0 {
            sum += inside * bins.centre(bin);
            weight += inside;
        }
        below += n;
    }
    Some(match weight > 0.0 {
        true => sum / weight,
        false => bins.min_log2,
    })
}

/// The exposure (stops) that maps the window's mean to middle grey, compensated and clamped; None
/// without a finite texel.
pub fn target_ev(bins: &Bins, histogram: &Histogram, metering: &Metering) -> Option<f64> {
    let scene = window_mean(bins, histogram, metering)?;
    Some(
        (MIDDLE_GREY.log2() - scene + metering.compensation)
            .clamp(metering.min_ev, metering.max_ev),
    )
}

/// One adaptation step: ev + (target − ev)(1 − e^(−dt/τ)), τ = `tau_brighter` when the target is
/// lower (the scene got brighter), else `tau_darker`; τ ≤ 0 jumps to the target.
pub fn adapt(ev: f64, target: f64, dt: f64, tau_brighter: f64, tau_darker: f64) -> f64 {
    let tau = if target < ev {
        tau_brighter
    } else {
        tau_darker
    };
    let step = match tau <= 0.0 {
        true => 1.0,
        false => 1.0 - (-dt.max(0.0) / tau).exp(),
    };
    ev + (target - ev) * step
}

#[cfg(test)]
mod tests {
    use super::*;

    const BINS: Bins = Bins {
        count: 128,
        min_log2: -16.0,
        max_log2: 16.0,
    };
    const METERING: Metering = Metering {
        low: 0.5,
        high: 0.95,
        compensation: 0.0,
        min_ev: -20.0,
        max_ev: 20.0,
    };

    #[test]
    fn a_uniform_grey_image_meters_to_its_own_luminance() {
        let texels = vec![[0.18f32, 0.18, 0.18, 1.0]; 100];
        let h = histogram(&BINS, &texels);
        assert_eq!(h.finite(), 100);
        let mean = window_mean(&BINS, &h, &METERING).unwrap();
        assert!((mean - 0.18f64.log2()).abs() <= BINS.width() / 2.0);
        assert!(target_ev(&BINS, &h, &METERING).unwrap().abs() <= BINS.width() / 2.0);
    }

    #[test]
    fn black_and_non_finite_texels_are_binned_and_excluded() {
        let texels = [
            [0.0, 0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0, 1.0],
            [f32::NAN, 0.0, 0.0, 1.0],
            [f32::INFINITY, 1.0, 1.0, 1.0],
            [1e30, 1e30, 1e30, 1.0],
        ];
        let h = histogram(&BINS, &texels);
        assert_eq!(h.non_finite, 2);
        assert_eq!(h.counts[0], 2);
        assert_eq!(h.counts[BINS.count - 1], 1);
    }

    #[test]
    fn the_window_ignores_the_brightest_five_percent() {
        // 95 texels at 0.1 and 5 fireflies at 1e4: the window [50, 95) holds only the 0.1s.
        let mut texels = vec![[0.1f32, 0.1, 0.1, 1.0]; 95];
        texels.extend(vec![[1e4f32, 1e4, 1e4, 1.0]; 5]);
        let h = histogram(&BINS, &texels);
        let mean = window_mean(&BINS, &h, &METERING).unwrap();
        assert!((mean - 0.1f64.log2()).abs() <= BINS.width() / 2.0, "{mean}");
    }

    #[test]
    fn adaptation_holds_at_dt_zero_and_converges_without_overshoot() {
        assert_eq!(adapt(2.0, -3.0, 0.0, 0.5, 2.0), 2.0);
        let long = adapt(2.0, -3.0, 10.0, 0.5, 2.0);
        assert!((long + 3.0).abs() < 1e-6 && long >= -3.0);
        // Brighter scene (lower target) adapts faster than a darker one over the same dt.
        let towards_light = (adapt(0.0, -1.0, 0.5, 0.5, 2.0) - 0.0).abs();
        let towards_dark = (adapt(0.0, 1.0, 0.5, 0.5, 2.0) - 0.0).abs();
        assert!(towards_light > towards_dark);
    }
}
