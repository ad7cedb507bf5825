//! Sensors: the pressures sampled at `sensors.sample_rate_hz`, with band-limited white noise
//! (MODEL.md 8) generated on the sample grid from a seeded ChaCha8 generator, never inside the
//! right-hand side, so a run is reproducible from its scenario file.
//!
//! The noise is Gaussian white noise of standard deviation `sigma` per sample through a
//! second-order Butterworth low-pass at `noise_bandwidth_hz`, discretised by the bilinear
//! transform with frequency pre-warping at the sample rate.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A second-order Butterworth low-pass (biquad, direct form II transposed).
#[derive(Clone, Debug, PartialEq)]
pub struct Butterworth2 {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Butterworth2 {
    /// Cut-off `fc_hz` \[Hz\] at sample rate `fs_hz` \[Hz\] (`0 < fc < fs/2`).
    pub fn new(fc_hz: f64, fs_hz: f64) -> Self {
        let k = (std::f64::consts::PI * fc_hz / fs_hz).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Butterworth2 {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
            z: [0.0; 2],
        }
    }

    /// Filter one sample.
    pub fn filter(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// Standard deviation \[Pa\] of white noise of `std_pa` per sample after the filter:
/// `std_pa sqrt(sum h_k^2)` over the filter's impulse response.
pub fn filtered_noise_std_pa(std_pa: f64, bandwidth_hz: f64, sample_rate_hz: f64) -> f64 {
    let mut f = Butterworth2::new(bandwidth_hz, sample_rate_hz);
    let mut sum = 0.0;
    let mut x = 1.0;
    for _ in 0..100_000 {
        let h = f.filter(x);
        x = 0.0;
        sum += h * h;
        if h.abs() < 1e-14 && sum > 0.0 {
            break;
        }
    }
    std_pa * sum.sqrt()
}

/// One noisy channel: its own generator stream and filter.
#[derive(Clone, Debug)]
pub struct NoiseChannel {
    rng: ChaCha8Rng,
    white: Option<Normal<f64>>,
    filter: Butterworth2,
}

impl NoiseChannel {
    /// A channel of white std `std_pa` \[Pa\] (0: silent), filtered at `bandwidth_hz`, sampled at
    /// `sample_rate_hz`, from `seed` and stream number `stream` (independent channels).
    pub fn new(
        std_pa: f64,
        bandwidth_hz: f64,
        sample_rate_hz: f64,
        seed: u64,
        stream: u64,
    ) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        NoiseChannel {
            rng,
            white: (std_pa > 0.0)
                .then(|| Normal::new(0.0, std_pa).ok())
                .flatten(),
            filter: Butterworth2::new(bandwidth_hz, sample_rate_hz),
        }
    }

    /// The next filtered noise value \[Pa\] (one per sample instant, in order).
    pub fn next_value(&mut self) -> f64 {
        match &self.white {
            Some(n) => {
                let w = n.sample(&mut self.rng);
                self.filter.filter(w)
            }
            None => 0.0,
        }
    }
}

/// The three pressure sensors.
#[derive(Clone, Debug)]
pub struct Sensors {
    c: NoiseChannel,
    e: NoiseChannel,
    p: NoiseChannel,
    r: NoiseChannel,
}

impl Sensors {
    /// From the scenario's `[sensors]`.
    pub fn new(s: &crate::scenario::SensorSettings) -> Self {
        let ch = |std, stream| {
            NoiseChannel::new(std, s.noise_bandwidth_hz, s.sample_rate_hz, s.seed, stream)
        };
        Sensors {
            c: ch(s.chamber_noise_std_pa, 1),
            e: ch(s.chamber_noise_std_pa, 2),
            p: ch(s.pump_noise_std_pa, 3),
            r: ch(s.reservoir_noise_std_pa, 4),
        }
    }

    /// The reservoir pressure sensor's reading of `pr_pa` \[Pa\] (its own noise stream).
    pub fn sample_reservoir(&mut self, pr_pa: f64) -> f64 {
        pr_pa + self.r.next_value()
    }

    /// Sensed `(P_c, P_e, P_p)` \[Pa\] from the true ones, advancing each channel one sample.
    pub fn sample(&mut self, pc_pa: f64, pe_pa: f64, pp_pa: f64) -> (f64, f64, f64) {
        (
            pc_pa + self.c.next_value(),
            pe_pa + self.e.next_value(),
            pp_pa + self.p.next_value(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butterworth_has_unit_dc_gain_and_half_power_at_cutoff() {
        let (fc, fs) = (1000.0, 10_000.0);
        let mut f = Butterworth2::new(fc, fs);
        let mut y = 0.0;
        for _ in 0..2000 {
            y = f.filter(1.0);
        }
        assert!((y - 1.0).abs() < 1e-12);
        // Steady-state amplitude of a sine at fc: 1/sqrt(2).
        let mut f = Butterworth2::new(fc, fs);
        let mut peak: f64 = 0.0;
        for k in 0..20_000 {
            let x = (2.0 * std::f64::consts::PI * fc * k as f64 / fs).sin();
            let y = f.filter(x);
            if k > 10_000 {
                peak = peak.max(y.abs());
            }
        }
        assert!(
            (peak - std::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3,
            "{peak}"
        );
    }

    #[test]
    fn default_noise_is_about_0_93_kpa_after_the_filter() {
        let s = filtered_noise_std_pa(2000.0, 1000.0, 10_000.0);
        assert!((s - 930.0).abs() < 15.0, "{s}");
        // And an actual stream has that standard deviation.
        let mut ch = NoiseChannel::new(2000.0, 1000.0, 10_000.0, 1, 3);
        let n = 200_000;
        let v: Vec<f64> = (0..n).map(|_| ch.next_value()).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((var.sqrt() / s - 1.0).abs() < 0.02);
    }

    #[test]
    fn seeded_streams_repeat_and_differ() {
        let mut a = NoiseChannel::new(2000.0, 1000.0, 10_000.0, 1, 3);
        let mut b = NoiseChannel::new(2000.0, 1000.0, 10_000.0, 1, 3);
        let mut c = NoiseChannel::new(2000.0, 1000.0, 10_000.0, 7, 3);
        let (va, vb, vc): (Vec<f64>, Vec<f64>, Vec<f64>) = (0..100)
            .map(|_| (a.next_value(), b.next_value(), c.next_value()))
            .fold((vec![], vec![], vec![]), |mut acc, (x, y, z)| {
                acc.0.push(x);
                acc.1.push(y);
                acc.2.push(z);
                acc
            });
        assert_eq!(va, vb);
        assert_ne!(va, vc);
    }
}
