//! The `supply` block of `summary.json`: how well a finite reservoir was held and what the air
//! cost (docs/AIR_SUPPLY.md). Keys are ordered so that a reader searching by name finds the
//! intended one first (`demand` before `unmet`, one key holding `net`).

use serde::Serialize;

use flpec_model::engine::layout::supply_acc;

/// Reservoir statistics are taken after this settling time \[s\].
pub const SETTLE_S: f64 = 2.0;

/// "Within" the set point: within this fraction of it \[-\] (`fraction_within_5_percent`).
pub const WITHIN_FRACTION: f64 = 0.05;

/// The `supply` block.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SupplySummary {
    /// The set point the band is judged against \[Pa\] (`controller.set_point_pa`, default
    /// 620000).
    pub set_point_pa: f64,
    /// Reservoir pressure after [`SETTLE_S`]: least \[Pa\].
    pub reservoir_min_pa: f64,
    /// Mean \[Pa\].
    pub reservoir_mean_pa: f64,
    /// Greatest \[Pa\].
    pub reservoir_max_pa: f64,
    /// At the run's last sample \[Pa\].
    pub reservoir_end_pa: f64,
    /// Fraction of the samples after [`SETTLE_S`] within 5 % of the set point \[-\].
    pub fraction_within_5_percent: f64,
    /// Fraction of the samples after [`SETTLE_S`] inside the controller's band \[-\].
    pub fraction_in_band: f64,
    /// Mass the loads demanded \[kg\]: what the orifices drew plus the profiles' demand.
    pub demanded_kg: f64,
    /// Mass delivered to the loads \[kg\].
    pub delivered_to_loads_kg: f64,
    /// Demanded and not delivered (a regulator starved) \[kg\].
    pub unmet_kg: f64,
    /// Air the pump delivered into the reservoir \[kg\].
    pub pumped_kg: f64,
    /// Air the injector drew from the reservoir \[kg\].
    pub injector_air_kg: f64,
    /// Air made: pumped minus drawn by the injector \[kg\] (> 0: the engine makes more air
    /// than it burns).
    pub net_air_made_kg: f64,
    /// Fuel mass from the bottle \[kg\].
    pub fuel_used_kg: f64,
    /// Fuel energy `sum E_c` per kg of air delivered to the loads \[J/kg\].
    pub fuel_energy_per_kg_delivered_j: f64,
    /// Isothermal work of compressing the net air made from `P_atm` to the mean reservoir
    /// pressure, over the fuel energy \[-\].
    pub isothermal_efficiency: f64,
    /// Sparks per second \[Hz\].
    pub spark_rate_hz: f64,
    /// Time the controller spent paused \[s\].
    pub time_paused_s: f64,
    /// Time until the reservoir first reached the lower edge of the band \[s\] (`None`: never).
    pub time_to_pressure_s: Option<f64>,
}

/// Follows the reservoir through a run.
#[derive(Clone, Debug)]
pub struct SupplyTracker {
    set_point_pa: f64,
    band_pa: f64,
    min: f64,
    max: f64,
    sum: f64,
    n: u64,
    within: u64,
    in_band: u64,
    paused_since: Option<f64>,
    paused_s: f64,
    reached_s: Option<f64>,
    /// The last sample's pressure \[Pa\].
    last_pa: f64,
    /// Samples after the start-up (after [`SETTLE_S`] and after first reaching the band), and
    /// how many of them were within [`WITHIN_FRACTION`] of the set point.
    after_start_up: u64,
    within_after_start_up: u64,
}

impl SupplyTracker {
    /// A tracker judging against `set_point_pa` and its band `band_pa` \[Pa\].
    pub fn new(set_point_pa: f64, band_pa: f64) -> Self {
        SupplyTracker {
            set_point_pa,
            band_pa,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: 0.0,
            n: 0,
            within: 0,
            in_band: 0,
            paused_since: None,
            paused_s: 0.0,
            reached_s: None,
            last_pa: f64::NAN,
            after_start_up: 0,
            within_after_start_up: 0,
        }
    }

    /// The true reservoir pressure at sample `t_s`.
    pub fn sample(&mut self, t_s: f64, pr_pa: f64) {
        if self.reached_s.is_none() && pr_pa >= self.set_point_pa - 0.5 * self.band_pa {
            self.reached_s = Some(t_s);
        }
        if !pr_pa.is_finite() {
            return;
        }
        self.last_pa = pr_pa;
        if t_s < SETTLE_S {
            return;
        }
        self.min = self.min.min(pr_pa);
        self.max = self.max.max(pr_pa);
        self.sum += pr_pa;
        self.n += 1;
        let dev = (pr_pa - self.set_point_pa).abs();
        let within = u64::from(dev <= WITHIN_FRACTION * self.set_point_pa);
        self.within += within;
        self.in_band += u64::from(dev <= 0.5 * self.band_pa);
        if self.reached_s.is_some() {
            self.after_start_up += 1;
            self.within_after_start_up += within;
        }
    }

    /// The share of the samples after the start-up (after [`SETTLE_S`] and after the reservoir
    /// first reached the band's lower edge) within [`WITHIN_FRACTION`] of the set point \[-\];
    /// `None` if the reservoir never reached the band, `Some(1)` if it did so too late to
    /// leave a sample.
    pub fn within_after_start_up(&self) -> Option<f64> {
        self.reached_s.map(|_| {
            if self.after_start_up == 0 {
                1.0
            } else {
                self.within_after_start_up as f64 / self.after_start_up as f64
            }
        })
    }

    /// The band's lower edge \[Pa\]: where the controller resumes.
    pub fn lower_edge_pa(&self) -> f64 {
        self.set_point_pa - 0.5 * self.band_pa
    }

    /// The controller paused (`true`) or resumed at `t_s`.
    pub fn pause(&mut self, t_s: f64, paused: bool) {
        match (paused, self.paused_since) {
            (true, None) => self.paused_since = Some(t_s),
            (false, Some(t0)) => {
                self.paused_s += t_s - t0;
                self.paused_since = None;
            }
            _ => {}
        }
    }

    /// The block at the end `t_end_s` of a run; `integrals` are the [`supply_acc`] integrals,
    /// `pumped_kg` the pump's delivery, `fuel_energy_j` the sum of `E_c`, `sparks` the sparks.
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        &self,
        t_end_s: f64,
        integrals: &[f64],
        pumped_kg: f64,
        fuel_energy_j: f64,
        sparks: usize,
        r_j_per_kg_k: f64,
        t_atm_k: f64,
        p_atm_pa: f64,
    ) -> SupplySummary {
        let get = |k: usize| integrals.get(k).copied().unwrap_or(0.0);
        let delivered = get(supply_acc::LOAD_MASS);
        let unmet = get(supply_acc::UNMET_MASS);
        let injector_air = get(supply_acc::INJECTOR_AIR_MASS);
        let net = pumped_kg - injector_air;
        let n = self.n.max(1) as f64;
        let mean = if self.n > 0 { self.sum / n } else { f64::NAN };
        let isothermal_j = net.max(0.0) * r_j_per_kg_k * t_atm_k * (mean / p_atm_pa).ln();
        let paused = self.paused_s + self.paused_since.map_or(0.0, |t0| t_end_s - t0);
        SupplySummary {
            set_point_pa: self.set_point_pa,
            reservoir_min_pa: self.min,
            reservoir_mean_pa: mean,
            reservoir_max_pa: self.max,
            reservoir_end_pa: self.last_pa,
            fraction_within_5_percent: self.within as f64 / n,
            fraction_in_band: self.in_band as f64 / n,
            demanded_kg: delivered + unmet,
            delivered_to_loads_kg: delivered,
            unmet_kg: unmet,
            pumped_kg,
            injector_air_kg: injector_air,
            net_air_made_kg: net,
            fuel_used_kg: get(supply_acc::FUEL_MASS),
            fuel_energy_per_kg_delivered_j: if delivered > 0.0 {
                fuel_energy_j / delivered
            } else {
                f64::INFINITY
            },
            isothermal_efficiency: if fuel_energy_j > 0.0 && isothermal_j.is_finite() {
                isothermal_j / fuel_energy_j
            } else {
                0.0
            },
            spark_rate_hz: if t_end_s > 0.0 {
                sparks as f64 / t_end_s
            } else {
                0.0
            },
            time_paused_s: paused,
            time_to_pressure_s: self.reached_s,
        }
    }
}
