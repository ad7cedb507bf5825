//! A toy engine and reservoir for the pulse-pause controller's tests: no physics solver, only
//! closed-form shapes of `P_c`, `P_e`, `P_p` per stroke that depend on the charge and the
//! reservoir pressure as the real plant's do, a reservoir that pumping fills and a load drains,
//! and scheduled misfires. Every sensor stream the controller sees comes from here.
//!
//! - Injection: the charge is the injector's open time `T_d` since the last ignition; `P_c`
//!   rises with it, `P_c = min(P_atm + FILL_RATE T_d, PC_FULL)`.
//! - Ignition at a spark (unless that spark pulse is listed as a misfire): `P_c` rises by
//!   `BURN_RISE_PA (tau / BURN_S)^2` for `BURN_S`, then decays to `P_atm` (the valve opened).
//!   A misfire leaves `P_c` flat and the charge in the chamber; the next spark burns it.
//! - The stroke of `P_p` is a [`Stroke`] from its value at the spark to a peak `P_peak`: the
//!   raw peak `P_atm + G T_d` where it stays below the reservoir, else compressed to
//!   `P_s + C (raw - P_s)` (the pump delivers); so the pumping margin is
//!   `M(T_d) = C (P_atm + G T_d - P_s)` once pumping, with slope `C G` = 5 kPa/ms (the real
//!   plant's is 3-6 kPa/ms). Bounces decay to rest.
//! - The stroke delivers `MASS_PER_MARGIN M` into the reservoir at its peak; the reservoir's
//!   pressure moves `reservoir_pa_per_kg` per kg (0: an infinite one) and a load drains it.
#![allow(dead_code)]

use super::{BandLimitedNoise, Stroke, DT, P_ATM};
use flpec_control::{Controller, Output, Sample};

pub const FILL_RATE_PA_PER_S: f64 = 1.2e7;
pub const PC_FULL_PA: f64 = 650e3;
pub const BURN_RISE_PA: f64 = 1.5e6;
pub const BURN_S: f64 = 0.002;
pub const G_PA_PER_S: f64 = 20e6;
pub const C: f64 = 0.25;
pub const MASS_PER_MARGIN_KG_PER_PA: f64 = 1e-9;
/// `R T / V` of a half-litre reservoir at 298 K \[Pa/kg\].
pub const HALF_LITRE_PA_PER_KG: f64 = 287.0 * 298.0 / 5e-4;

/// The peak of `P_p` for a charge `td_s` into a reservoir at `ps_pa`.
pub fn peak_pa(td_s: f64, ps_pa: f64) -> f64 {
    let raw = P_ATM + G_PA_PER_S * td_s;
    if raw <= ps_pa {
        raw
    } else {
        ps_pa + C * (raw - ps_pa)
    }
}

/// The injection that gives the margin `m_pa` into `ps_pa` (once pumping).
pub fn injection_for_margin(m_pa: f64, ps_pa: f64) -> f64 {
    (ps_pa + m_pa / C - P_ATM) / G_PA_PER_S
}

/// One sample of a toy run.
#[derive(Clone, Copy, Debug)]
pub struct ToyStep {
    pub n: usize,
    pub sample: Sample,
    pub out: Output,
    /// The true reservoir pressure at this sample.
    pub reservoir_pa: f64,
    /// This sample's spark pulse (if any) ignited / misfired.
    pub ignited: bool,
    pub misfired: bool,
}

#[derive(Clone, Debug)]
pub struct Toy {
    pub reservoir_pa: f64,
    pub reservoir_pa_per_kg: f64,
    pub load_kg_per_s: f64,
    /// Spark pulses (0-based, every pulse counted, re-sparks included) that do not ignite.
    pub misfire_pulses: Vec<u32>,
    pub pp_noise: Option<BandLimitedNoise>,
    pub ps_noise: Option<BandLimitedNoise>,
    /// Replaces the sensed readings of sample `n` (NaN for a dead sensor, ...).
    pub pc_sensor: fn(usize, f64) -> f64,
    pub ps_sensor: fn(usize, f64) -> f64,
    charge_s: f64,
    /// `P_c` at the last ignition, and when.
    burn: Option<(f64, f64)>,
    stroke: Option<(f64, Stroke)>,
    delivered: bool,
    pulses: u32,
    pub steps: Vec<ToyStep>,
}

pub fn identity(_: usize, x: f64) -> f64 {
    x
}

impl Toy {
    /// A toy with an infinite reservoir at `ps_pa`, no noise, no misfire.
    pub fn infinite(ps_pa: f64) -> Toy {
        Toy {
            reservoir_pa: ps_pa,
            reservoir_pa_per_kg: 0.0,
            load_kg_per_s: 0.0,
            misfire_pulses: Vec::new(),
            pp_noise: None,
            ps_noise: None,
            pc_sensor: identity,
            ps_sensor: identity,
            charge_s: 0.0,
            burn: None,
            stroke: None,
            delivered: true,
            pulses: 0,
            steps: Vec::new(),
        }
    }

    /// A half-litre reservoir from `ps_pa`, drained by `load_kg_per_s`.
    pub fn half_litre(ps_pa: f64, load_kg_per_s: f64) -> Toy {
        Toy {
            reservoir_pa_per_kg: HALF_LITRE_PA_PER_KG,
            load_kg_per_s,
            ..Toy::infinite(ps_pa)
        }
    }

    fn stroke_for(&self, td_s: f64, p0: f64) -> Stroke {
        Stroke {
            peak_pa: peak_pa(td_s, self.reservoir_pa),
            clip: None,
            bounce_decay: 0.3,
            bounce_floor_pa: 0.0,
            ..Stroke::pumping(p0)
        }
    }

    fn pc(&self, t: f64) -> f64 {
        let filled = (P_ATM + FILL_RATE_PA_PER_S * self.charge_s).min(PC_FULL_PA);
        match self.burn {
            None => filled,
            Some((pc0, ts)) => {
                let tau = t - ts;
                if tau <= BURN_S {
                    pc0 + BURN_RISE_PA * (tau / BURN_S).powi(2)
                } else {
                    let top = pc0 + BURN_RISE_PA;
                    // After the burn the chamber vents; a new injection refills it.
                    let vented = P_ATM + (top - P_ATM) * (-(tau - BURN_S) / 1e-3).exp();
                    vented.max(filled)
                }
            }
        }
    }

    /// Runs `c` for `n_samples` more samples.
    pub fn run(&mut self, c: &mut dyn Controller, n_samples: usize) {
        for _ in 0..n_samples {
            self.step(c);
        }
    }

    pub fn step(&mut self, c: &mut dyn Controller) -> ToyStep {
        let n = self.steps.len();
        let t = n as f64 * DT;
        let (mut pp, pe) = match self.stroke {
            Some((ts, s)) => (s.pp(t - ts), s.pe(t - ts)),
            None => (P_ATM, P_ATM),
        };
        if let Some(noise) = self.pp_noise.as_mut() {
            pp += noise.next();
        }
        let mut ps = self.reservoir_pa;
        if let Some(noise) = self.ps_noise.as_mut() {
            ps += noise.next();
        }
        let sample = Sample {
            t_s: t,
            pc_pa: (self.pc_sensor)(n, self.pc(t)),
            pe_pa: pe,
            pp_pa: pp,
            ps_pa: (self.ps_sensor)(n, ps),
        };
        let out = c.on_sample(&sample);
        let mut step = ToyStep {
            n,
            sample,
            out,
            reservoir_pa: self.reservoir_pa,
            ignited: false,
            misfired: false,
        };
        // The commands hold on [t, t + dt).
        if out.commands.spark {
            if self.misfire_pulses.contains(&self.pulses) {
                step.misfired = true;
            } else {
                step.ignited = true;
                let p0 = match self.stroke {
                    Some((ts, s)) => s.pp(t - ts),
                    None => P_ATM,
                };
                self.burn = Some((self.pc(t), t));
                self.stroke = Some((t, self.stroke_for(self.charge_s, p0)));
                self.delivered = false;
                self.charge_s = 0.0;
            }
            self.pulses += 1;
        }
        if out.commands.injector_open {
            self.charge_s += DT;
        }
        if let Some((ts, s)) = self.stroke {
            if !self.delivered && t - ts >= s.rise_s {
                let margin = (s.peak_pa - self.reservoir_pa).max(0.0);
                self.reservoir_pa += MASS_PER_MARGIN_KG_PER_PA * margin * self.reservoir_pa_per_kg;
                self.delivered = true;
            }
        }
        self.reservoir_pa -= self.load_kg_per_s * DT * self.reservoir_pa_per_kg;
        self.steps.push(step);
        step
    }

    /// The samples at which `pred` holds for the output.
    pub fn at(&self, pred: impl Fn(&Output) -> bool) -> Vec<usize> {
        self.steps
            .iter()
            .filter(|s| pred(&s.out))
            .map(|s| s.n)
            .collect()
    }
}
