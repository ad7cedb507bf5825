use super::Travel;
use crate::params::PistonParams;
use crate::scalar::Scalar;

/// The liquid piston, (23), written in the expansion volume `V_e` \[m^3\]:
/// `M V_e'' = (P_e - P_p) A^2 - k (V_e - V_e,rlx) - b V_e'`, `V_e` in `[V_e,min, V_e,max]`
/// (inelastic end stops), `b = 2 zeta sqrt(k M)` \[N s/m\].
///
/// The "net force" of this part is the right-hand side above \[N m^2\]; energies divide by
/// `A^2`: kinetic `M V_e'^2 / (2 A^2)`, spring `k (V_e - V_e,rlx)^2 / (2 A^2)`, damping power
/// `b V_e'^2 / A^2`.
#[derive(Clone, Debug, PartialEq)]
pub struct LiquidPiston {
    /// Its parameters.
    pub params: PistonParams,
}

impl LiquidPiston {
    /// `b = 2 zeta sqrt(k M)` \[N s/m\].
    pub fn damping_n_s_per_m(&self) -> f64 {
        2.0 * self.params.damping_ratio
            * (self.params.stiffness_n_per_m * self.params.mass_kg).sqrt()
    }

    /// The travel `[V_e,min, V_e,max]` \[m^3\].
    pub fn travel(&self) -> Travel {
        Travel {
            lower: self.params.min_volume_m3,
            upper: self.params.max_volume_m3,
        }
    }

    /// Right-hand side of (23) \[N m^2\].
    pub fn net_force<S: Scalar>(&self, ve_m3: S, ve_rate_m3_per_s: S, pe_pa: S, pp_pa: S) -> S {
        let p = &self.params;
        (pe_pa - pp_pa) * p.area_m2 * p.area_m2
            - (ve_m3 - p.relaxed_volume_m3) * p.stiffness_n_per_m
            - ve_rate_m3_per_s * self.damping_n_s_per_m()
    }

    /// `V_e''` \[m^3/s^2\].
    pub fn volume_acceleration<S: Scalar>(
        &self,
        ve_m3: S,
        ve_rate_m3_per_s: S,
        pe_pa: S,
        pp_pa: S,
    ) -> S {
        self.net_force(ve_m3, ve_rate_m3_per_s, pe_pa, pp_pa) / self.params.mass_kg
    }

    /// Kinetic energy \[J\].
    pub fn kinetic_energy_j(&self, ve_rate_m3_per_s: f64) -> f64 {
        0.5 * self.params.mass_kg * ve_rate_m3_per_s.powi(2) / self.params.area_m2.powi(2)
    }

    /// Spring energy \[J\] of the diaphragms.
    pub fn spring_energy_j(&self, ve_m3: f64) -> f64 {
        0.5 * self.params.stiffness_n_per_m * (ve_m3 - self.params.relaxed_volume_m3).powi(2)
            / self.params.area_m2.powi(2)
    }

    /// Power dissipated by damping \[W\].
    pub fn damping_power_w<S: Scalar>(&self, ve_rate_m3_per_s: S) -> S {
        ve_rate_m3_per_s.powi(2) * self.damping_n_s_per_m() / self.params.area_m2.powi(2)
    }

    /// Undamped natural frequency `sqrt(k/M)` \[rad/s\].
    pub fn natural_frequency_rad_per_s(&self) -> f64 {
        (self.params.stiffness_n_per_m / self.params.mass_kg).sqrt()
    }

    /// Damped frequency `sqrt(k/M) sqrt(1 - zeta^2)` \[rad/s\] (`zeta < 1`).
    pub fn damped_frequency_rad_per_s(&self) -> f64 {
        self.natural_frequency_rad_per_s() * (1.0 - self.params.damping_ratio.powi(2)).sqrt()
    }

    /// Overshoot of the step response \[-\], `exp(-zeta pi / sqrt(1 - zeta^2))`.
    pub fn step_overshoot(&self) -> f64 {
        let z = self.params.damping_ratio;
        (-z * std::f64::consts::PI / (1.0 - z * z).sqrt()).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 of (23) with constant pressures, no stops; returns (t, V_e) samples.
    fn simulate(
        p: &LiquidPiston,
        v0: f64,
        pe: f64,
        pp: f64,
        t_end: f64,
        h: f64,
    ) -> Vec<(f64, f64)> {
        let f = |_t: f64, y: &[f64; 2]| [y[1], p.volume_acceleration(y[0], y[1], pe, pp)];
        let n = (t_end / h) as usize;
        crate::test_support::rk4([v0, 0.0], h, n, f)
            .into_iter()
            .skip(1)
            .map(|(t, y)| (t, y[0]))
            .collect()
    }

    #[test]
    fn free_oscillation_at_damped_frequency() {
        let piston = LiquidPiston {
            params: PistonParams::default(),
        };
        let rlx = piston.params.relaxed_volume_m3;
        let trace = simulate(&piston, rlx + 2e-5, 1e5, 1e5, 0.2, 1e-6);
        // Upward zero crossings of V_e - V_rlx, interpolated.
        let mut ups = vec![];
        for w in trace.windows(2) {
            let (a, b) = (w[0].1 - rlx, w[1].1 - rlx);
            if a < 0.0 && b >= 0.0 {
                ups.push(w[0].0 + (w[1].0 - w[0].0) * (-a) / (b - a));
            }
        }
        assert!(ups.len() >= 3);
        let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
        let expected = 2.0 * std::f64::consts::PI / piston.damped_frequency_rad_per_s();
        assert!(
            (period / expected - 1.0).abs() < 1e-6,
            "{period} vs {expected}"
        );
    }

    #[test]
    fn default_damping_gives_fifty_percent_overshoot() {
        let piston = LiquidPiston {
            params: PistonParams::default(),
        };
        assert!((piston.step_overshoot() - 0.5).abs() < 1e-3);
        // A pressure step: the final displacement is dP A^2 / k; the first peak 1.5 times that.
        let rlx = piston.params.relaxed_volume_m3;
        let dp = 1e4;
        let trace = simulate(&piston, rlx, 1e5 + dp, 1e5, 0.1, 1e-6);
        let fin = dp * piston.params.area_m2.powi(2) / piston.params.stiffness_n_per_m;
        let peak = trace.iter().map(|&(_, v)| v - rlx).fold(f64::MIN, f64::max);
        assert!(
            (peak / fin - 1.5).abs() < 2e-3,
            "overshoot {}",
            peak / fin - 1.0
        );
    }
}
