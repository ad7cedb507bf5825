//! Synthetic sensor streams for the controller tests: no plant, only shapes of `P_p` and `P_e`
//! that start at each spark the controller fires, plus band-limited noise.
#![allow(dead_code)]

pub mod toy;

use core::f64::consts::PI;
use flpec_control::{Config, CycleRecord, IterativeController, Output, Sample};

pub const P_ATM: f64 = 101_325.0;
pub const P_S: f64 = 653_000.0;
pub const DT: f64 = 1e-4;

/// `a` at `u = 0` to `b` at `u = dur` along half a cosine (zero slope at both ends).
pub fn half_cos(a: f64, b: f64, u: f64, dur: f64) -> f64 {
    a + (b - a) * (1.0 - (PI * u / dur).cos()) / 2.0
}

/// One stroke of `P_p` and `P_e` from a spark (`tau = 0`): a rise from `p0_pa` to `peak_pa`
/// in `rise_s`, a fall to `valley_pa` in `fall_s` (that is the first minimum of `V_e`), then
/// bounces of half-period `bounce_half_s` between `valley_pa` and peaks
/// `valley_pa + max(bounce_pa decay^n, bounce_floor_pa)`. Above `P_s` the pump delivers:
/// the raw shape is compressed to `P_s + clip (raw - P_s)` when `clip` is `Some`.
/// `P_e` falls linearly from `P_atm + pe_peak_pa` at the spark to `P_atm` at the first valley.
#[derive(Clone, Copy, Debug)]
pub struct Stroke {
    pub p0_pa: f64,
    pub rise_s: f64,
    pub peak_pa: f64,
    pub fall_s: f64,
    pub valley_pa: f64,
    pub bounce_half_s: f64,
    pub bounce_pa: f64,
    pub bounce_decay: f64,
    pub bounce_floor_pa: f64,
    pub clip: Option<f64>,
    pub pe_peak_pa: f64,
}

impl Stroke {
    /// A clean pumping stroke of about 20 Hz.
    pub fn pumping(p0_pa: f64) -> Stroke {
        Stroke {
            p0_pa,
            rise_s: 0.025,
            peak_pa: 1.0e6,
            fall_s: 0.025,
            valley_pa: P_ATM,
            bounce_half_s: 0.025,
            bounce_pa: 200e3,
            bounce_decay: 0.8,
            bounce_floor_pa: 60e3,
            clip: Some(0.1),
            pe_peak_pa: 400e3,
        }
    }

    fn shape(&self, raw: f64) -> f64 {
        match self.clip {
            Some(k) if raw > P_S => P_S + k * (raw - P_S),
            _ => raw,
        }
    }

    pub fn first_valley_s(&self) -> f64 {
        self.rise_s + self.fall_s
    }

    /// Amplitude above the valley of bounce `n` (the rise after valley `n`).
    pub fn bounce_amplitude(&self, n: u32) -> f64 {
        (self.bounce_pa * self.bounce_decay.powi(n as i32)).max(self.bounce_floor_pa)
    }

    /// Time of valley `n` (0: the first minimum of `V_e` after the spark).
    pub fn valley_s(&self, n: u32) -> f64 {
        self.first_valley_s() + 2.0 * n as f64 * self.bounce_half_s
    }

    /// Time of bounce peak `n` (after valley `n`).
    pub fn bounce_peak_s(&self, n: u32) -> f64 {
        self.valley_s(n) + self.bounce_half_s
    }

    /// How long after valley `n` the clean `P_p` has risen `h` above it.
    pub fn rise_by(&self, n: u32, h: f64) -> f64 {
        self.bounce_half_s * (1.0 - 2.0 * h / self.bounce_amplitude(n)).acos() / PI
    }

    /// Displayed peak of the stroke.
    pub fn peak_shown_pa(&self) -> f64 {
        self.shape(self.peak_pa)
    }

    pub fn pumps(&self) -> bool {
        self.peak_shown_pa() > P_S
    }

    /// When the fall passes `level` (below `P_s`, above the valley).
    pub fn fall_through_s(&self, level: f64) -> f64 {
        let c = 2.0 * (level - self.valley_pa) / (self.peak_pa - self.valley_pa) - 1.0;
        self.rise_s + self.fall_s * c.acos() / PI
    }

    pub fn pp(&self, tau: f64) -> f64 {
        if tau <= 0.0 {
            return self.p0_pa;
        }
        if tau < self.rise_s {
            return self.shape(half_cos(self.p0_pa, self.peak_pa, tau, self.rise_s));
        }
        let u = tau - self.rise_s;
        if u < self.fall_s {
            return self.shape(half_cos(self.peak_pa, self.valley_pa, u, self.fall_s));
        }
        let u = u - self.fall_s;
        let n = (u / (2.0 * self.bounce_half_s)).floor();
        let top = self.valley_pa + self.bounce_amplitude(n as u32);
        let u = u - n * 2.0 * self.bounce_half_s;
        if u < self.bounce_half_s {
            half_cos(self.valley_pa, top, u, self.bounce_half_s)
        } else {
            half_cos(
                top,
                self.valley_pa,
                u - self.bounce_half_s,
                self.bounce_half_s,
            )
        }
    }

    pub fn pe(&self, tau: f64) -> f64 {
        if tau <= 0.0 {
            return P_ATM;
        }
        P_ATM + self.pe_peak_pa * (1.0 - tau / self.first_valley_s()).max(0.0)
    }
}

/// SplitMix64: a small seeded generator, enough for test noise.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal, Box-Muller.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

/// MODEL.md section 8: white Gaussian noise through a second-order Butterworth low-pass,
/// bilinear transform at the sample rate.
#[derive(Clone, Debug)]
pub struct BandLimitedNoise {
    rng: Rng,
    std_pa: f64,
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    x1: f64,
    x2: f64,
    y1: f64,
    y2: f64,
}

impl BandLimitedNoise {
    pub fn new(seed: u64, std_pa: f64, bandwidth_hz: f64, sample_rate_hz: f64) -> Self {
        let k = (PI * bandwidth_hz / sample_rate_hz).tan();
        let norm = 1.0 / (1.0 + 2f64.sqrt() * k + k * k);
        let b0 = k * k * norm;
        BandLimitedNoise {
            rng: Rng::new(seed),
            std_pa,
            b0,
            b1: 2.0 * b0,
            b2: b0,
            a1: 2.0 * (k * k - 1.0) * norm,
            a2: (1.0 - 2f64.sqrt() * k + k * k) * norm,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }

    /// The default sensor noise: 2000 Pa per sample, 1 kHz, at 10 kHz.
    pub fn default_level(seed: u64) -> Self {
        let mut n = BandLimitedNoise::new(seed, 2000.0, 1000.0, 10_000.0);
        for _ in 0..1000 {
            n.next(); // past the filter's start-up transient
        }
        n
    }

    pub fn next(&mut self) -> f64 {
        let x = self.std_pa * self.rng.normal();
        let y = self.b0 * x + self.b1 * self.x1 + self.b2 * self.x2
            - self.a1 * self.y1
            - self.a2 * self.y2;
        self.x2 = self.x1;
        self.x1 = x;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// One sample's input and the controller's answer.
#[derive(Clone, Copy, Debug)]
pub struct Step {
    pub n: usize,
    pub t: f64,
    pub pp: f64,
    pub out: Output,
}

pub fn sample(t: f64, pe: f64, pp: f64) -> Sample {
    Sample {
        t_s: t,
        pc_pa: P_ATM,
        pe_pa: pe,
        pp_pa: pp,
        ps_pa: f64::NAN,
    }
}

pub fn controller() -> IterativeController {
    IterativeController::new(Config::default()).expect("default config is valid")
}

/// Runs `c` over `n_samples`, each stroke given by `stroke_for(k, p0)` from spark `k`, with
/// `noise` added to `P_p`. Before the first spark the engine is at rest. Returns every step
/// and the strokes with their spark time.
pub fn run(
    c: &mut IterativeController,
    n_samples: usize,
    mut stroke_for: impl FnMut(u32, f64) -> Stroke,
    mut noise: impl FnMut() -> f64,
    mut on_record: impl FnMut(CycleRecord),
) -> (Vec<Step>, Vec<(f64, Stroke)>) {
    let mut steps = Vec::with_capacity(n_samples);
    let mut strokes: Vec<(f64, Stroke)> = Vec::new();
    let mut pending_spark = false;
    for n in 0..n_samples {
        let t = n as f64 * DT;
        if pending_spark {
            // The spark was commanded at the previous sample: the new stroke starts there,
            // from where the old one was.
            let t_spark = (n - 1) as f64 * DT;
            let p0 = match strokes.last() {
                Some((ts, s)) => s.pp(t_spark - ts),
                None => P_ATM,
            };
            strokes.push((t_spark, stroke_for(strokes.len() as u32, p0)));
            pending_spark = false;
        }
        let (pp, pe) = match strokes.last() {
            Some((ts, s)) => (s.pp(t - ts), s.pe(t - ts)),
            None => (P_ATM, P_ATM),
        };
        // The stroke starting at a spark commanded at this sample is not in this sample yet.
        let pp = pp + noise();
        let out = c.on_sample(&sample(t, pe, pp));
        if out.events.cycle_completed {
            on_record(c.take_completed_cycle().expect("a completed cycle"));
        }
        if out.commands.spark {
            pending_spark = true;
        }
        steps.push(Step { n, t, pp, out });
    }
    (steps, strokes)
}
