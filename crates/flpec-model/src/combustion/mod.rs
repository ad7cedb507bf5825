//! Combustion heat release, paper (11)-(18) as MODEL.md 3 states it.
//!
//! At a spark the charge's energy is `E_c = dH_r m_charge` (11). The cumulative heat
//! potential `q(t)` \[J\] then follows the second-order law (17),
//! `q'' + 2 xi w_c q' + w_c^2 q = w_c^2 E_c`, `q(t_s) = q'(t_s) = 0`, with the
//! temperature-dependent rate (18) `w_c = K exp(-A / T_c)` \[1/s\]. The heat released into the
//! chamber is `Qdot_c = q' min(1, m_c / m_c(t_s))` \[W\]: charge that left the chamber unburned
//! releases nothing.

use crate::scalar::Scalar;

/// The heat-release law and its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatRelease {
    /// `dH_r` \[J/kg of mixture\], (11).
    pub heating_value_j_per_kg: f64,
    /// `K` \[1/s\], (18).
    pub k_per_s: f64,
    /// `A` \[K\], (18).
    pub a_k: f64,
    /// `xi` \[-\], `>= 1`, (17).
    pub damping_ratio: f64,
}

impl HeatRelease {
    /// (11): `E_c = dH_r m_charge` \[J\] for a charge of `charge_kg` \[kg\] of mixture.
    pub fn charge_energy_j(&self, charge_kg: f64) -> f64 {
        self.heating_value_j_per_kg * charge_kg
    }

    /// (18): the rate `w_c = K exp(-A / T_c)` \[1/s\] at chamber temperature `t_c_k` \[K\].
    pub fn rate_per_s<S: Scalar>(&self, t_c_k: S) -> S {
        (S::constant(-self.a_k) / t_c_k).exp() * self.k_per_s
    }

    /// (17): `q''` \[J/s^2\] given `q` \[J\], `q'` \[W\], the charge energy `E_c` \[J\] and `T_c` \[K\].
    pub fn heat_acceleration<S: Scalar>(
        &self,
        q_j: S,
        q_dot_w: S,
        charge_energy_j: f64,
        t_c_k: S,
    ) -> S {
        let w = self.rate_per_s(t_c_k);
        w * w * (S::constant(charge_energy_j) - q_j) - w * (2.0 * self.damping_ratio) * q_dot_w
    }

    /// The heat released into the chamber `Qdot_c = q' min(1, m_c / m_c(t_s))` \[W\] (MODEL.md 3).
    /// Before the first spark (`chamber_mass_at_spark_kg <= 0`) nothing is released.
    pub fn released_heat_rate_w<S: Scalar>(
        q_dot_w: S,
        chamber_mass_kg: S,
        chamber_mass_at_spark_kg: f64,
    ) -> S {
        if chamber_mass_at_spark_kg <= 0.0 {
            return S::constant(0.0);
        }
        q_dot_w * (chamber_mass_kg / chamber_mass_at_spark_kg).min(S::constant(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(law: &HeatRelease, ec: f64, t_c: f64, t_end: f64, n: usize) -> Vec<(f64, f64)> {
        // RK4 on (q, q') at constant temperature.
        let f = |_t: f64, y: &[f64; 2]| [y[1], law.heat_acceleration(y[0], y[1], ec, t_c)];
        crate::test_support::rk4([0.0, 0.0], t_end / n as f64, n, f)
            .into_iter()
            .map(|(t, y)| (t, y[0]))
            .collect()
    }

    #[test]
    fn critically_damped_constant_rate_closed_form() {
        // A = 0 makes the rate the constant K.
        let law = HeatRelease {
            heating_value_j_per_kg: 2.787e6,
            k_per_s: 500.0,
            a_k: 0.0,
            damping_ratio: 1.0,
        };
        let ec = 130.0;
        let w = 500.0;
        for (t, q) in integrate(&law, ec, 1000.0, 0.02, 4000) {
            let exact = ec * (1.0 - (1.0 + w * t) * (-w * t).exp());
            assert!((q - exact).abs() < 1e-8 * ec, "t {t}: {q} vs {exact}");
            assert!(q <= ec * (1.0 + 1e-12));
        }
    }

    #[test]
    fn overdamped_constant_rate_closed_form() {
        let xi = 2.5;
        let w = 800.0;
        let law = HeatRelease {
            heating_value_j_per_kg: 2.787e6,
            k_per_s: w,
            a_k: 0.0,
            damping_ratio: xi,
        };
        let ec = 93.8;
        let s1 = -w * (xi - (xi * xi - 1.0f64).sqrt());
        let s2 = -w * (xi + (xi * xi - 1.0f64).sqrt());
        for (t, q) in integrate(&law, ec, 1000.0, 0.05, 10_000) {
            let exact = ec * (1.0 - (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s2 - s1));
            assert!((q - exact).abs() < 1e-8 * ec, "t {t}: {q} vs {exact}");
            assert!(q <= ec);
        }
    }

    #[test]
    fn arrhenius_rate_and_outflow_factor() {
        let law = HeatRelease {
            heating_value_j_per_kg: 2.787e6,
            k_per_s: 2.14e4,
            a_k: 2200.0,
            damping_ratio: 1.0,
        };
        assert!((law.rate_per_s(2200.0) - 2.14e4 / std::f64::consts::E).abs() < 1e-9);
        assert!((law.charge_energy_j(4.672e-5) - 130.2).abs() < 0.1);
        assert_eq!(HeatRelease::released_heat_rate_w(100.0, 2.0, 1.0), 100.0);
        assert_eq!(HeatRelease::released_heat_rate_w(100.0, 0.25, 1.0), 25.0);
        assert_eq!(HeatRelease::released_heat_rate_w(100.0, 0.25, 0.0), 0.0);
    }
}
