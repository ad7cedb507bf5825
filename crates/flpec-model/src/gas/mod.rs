//! Ideal gases and gas control volumes, paper (1)-(6).
//!
//! A control volume's pressure and temperature follow (5) and (6) with every mass flow
//! positive **into** the volume and the enthalpy of each flow carried at its upstream
//! `cp T`. The assembled engine integrates the equivalent conserved pair (mass `m` \[kg\],
//! internal energy `U = m cv T` \[J\]) so that mass is conserved to round-off by any
//! Runge-Kutta or Rosenbrock method (a linear invariant); [`ControlVolume`] converts both ways.
//! The conversions the engine differentiates are generic over [`Scalar`].

use crate::scalar::Scalar;

/// Constant properties of one ideal gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gas {
    /// `gamma` \[-\], the ratio of specific heats, `> 1`.
    pub gamma: f64,
    /// `r` \[J/(kg K)\], the specific gas constant.
    pub r_j_per_kg_k: f64,
}

impl Gas {
    /// `cv = r / (gamma - 1)` \[J/(kg K)\].
    pub fn cv_j_per_kg_k(&self) -> f64 {
        self.r_j_per_kg_k / (self.gamma - 1.0)
    }
    /// `cp = gamma cv` \[J/(kg K)\].
    pub fn cp_j_per_kg_k(&self) -> f64 {
        self.gamma * self.cv_j_per_kg_k()
    }
    /// Specific enthalpy `cp T` \[J/kg\] at temperature `t_k` \[K\].
    pub fn enthalpy_j_per_kg(&self, t_k: f64) -> f64 {
        self.cp_j_per_kg_k() * t_k
    }
}

/// A thermodynamic state of gas at a port: pressure \[Pa\], temperature \[K\] and its properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GasState {
    /// Absolute pressure \[Pa\].
    pub pressure_pa: f64,
    /// Temperature \[K\].
    pub temperature_k: f64,
    /// Which gas.
    pub gas: Gas,
}

/// One lumped control volume holding one ideal gas (paper 2, MODEL.md 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlVolume {
    /// The gas it holds.
    pub gas: Gas,
}

impl ControlVolume {
    /// Mass `m = P V / (r T)` \[kg\].
    pub fn mass_kg(&self, pressure_pa: f64, volume_m3: f64, temperature_k: f64) -> f64 {
        pressure_pa * volume_m3 / (self.gas.r_j_per_kg_k * temperature_k)
    }

    /// Internal energy `U = m cv T` \[J\].
    pub fn internal_energy_j(&self, mass_kg: f64, temperature_k: f64) -> f64 {
        mass_kg * self.gas.cv_j_per_kg_k() * temperature_k
    }

    /// Temperature `T = U / (m cv)` \[K\] from the conserved pair.
    pub fn temperature_k<S: Scalar>(&self, mass_kg: S, internal_energy_j: S) -> S {
        internal_energy_j / (mass_kg * self.gas.cv_j_per_kg_k())
    }

    /// Pressure `P = (gamma - 1) U / V` \[Pa\] from the internal energy and volume.
    pub fn pressure_pa<S: Scalar>(&self, internal_energy_j: S, volume_m3: S) -> S {
        internal_energy_j * (self.gas.gamma - 1.0) / volume_m3
    }

    /// (5): `dP/dt` \[Pa/s\] given the net enthalpy inflow `sum mdot_i cp_up,i T_up,i` \[W\]
    /// (positive into the volume), the heat input `Qdot` \[W\] and the volume rate \[m^3/s\].
    pub fn pressure_rate(
        &self,
        pressure_pa: f64,
        volume_m3: f64,
        volume_rate_m3_per_s: f64,
        enthalpy_inflow_w: f64,
        heat_rate_w: f64,
    ) -> f64 {
        let g = self.gas.gamma;
        ((g - 1.0) * (enthalpy_inflow_w + heat_rate_w) - g * pressure_pa * volume_rate_m3_per_s)
            / volume_m3
    }

    /// (6): `dT/dt` \[K/s\] given the net mass inflow \[kg/s\], the net enthalpy inflow \[W\], the
    /// heat input \[W\] and the volume rate \[m^3/s\].
    #[allow(clippy::too_many_arguments)]
    pub fn temperature_rate(
        &self,
        pressure_pa: f64,
        volume_m3: f64,
        temperature_k: f64,
        volume_rate_m3_per_s: f64,
        mass_inflow_kg_per_s: f64,
        enthalpy_inflow_w: f64,
        heat_rate_w: f64,
    ) -> f64 {
        let cv = self.gas.cv_j_per_kg_k();
        let m = self.mass_kg(pressure_pa, volume_m3, temperature_k);
        (enthalpy_inflow_w
            - mass_inflow_kg_per_s * cv * temperature_k
            - pressure_pa * volume_rate_m3_per_s
            + heat_rate_w)
            / (m * cv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AIR: Gas = Gas {
        gamma: 1.4,
        r_j_per_kg_k: 287.0,
    };

    /// Integrates (5)-(6) with classical RK4 (small fixed steps) to the end state.
    fn rk4<const N: usize>(
        y: [f64; N],
        h: f64,
        n: usize,
        f: impl Fn(f64, &[f64; N]) -> [f64; N],
    ) -> [f64; N] {
        crate::test_support::rk4(y, h, n, f)
            .last()
            .map_or(y, |p| p.1)
    }

    #[test]
    fn closed_adiabatic_compression_follows_p_v_gamma() {
        let cv = ControlVolume { gas: AIR };
        // V(t) = V0 (1 - 0.5 t), t in [0, 1]: compression by 2.
        let v0 = 1e-4;
        let vol = |t: f64| v0 * (1.0 - 0.5 * t);
        let y = rk4([101_325.0, 300.0], 1e-4, 10_000, |t, y| {
            let dv = -0.5 * v0;
            [
                cv.pressure_rate(y[0], vol(t), dv, 0.0, 0.0),
                cv.temperature_rate(y[0], vol(t), y[1], dv, 0.0, 0.0, 0.0),
            ]
        });
        let expected_p = 101_325.0 * 2f64.powf(1.4);
        assert!(
            (y[0] / expected_p - 1.0).abs() < 1e-9,
            "{} vs {}",
            y[0],
            expected_p
        );
        let expected_t = 300.0 * 2f64.powf(0.4);
        assert!((y[1] / expected_t - 1.0).abs() < 1e-9);
    }

    #[test]
    fn rigid_volume_filled_at_constant_rate() {
        // dP/dt = gamma r T_s mdot / V exactly, whatever the temperature in the volume.
        let gas = Gas {
            gamma: 1.3,
            r_j_per_kg_k: 287.0,
        };
        let cv = ControlVolume { gas };
        let (v, ts, mdot) = (8.5e-6, 298.0, 1e-3);
        for t_inside in [250.0, 298.0, 900.0] {
            let dp = cv.pressure_rate(2e5, v, 0.0, mdot * gas.enthalpy_j_per_kg(ts), 0.0);
            let exact = gas.gamma * gas.r_j_per_kg_k * ts * mdot / v;
            assert!((dp / exact - 1.0).abs() < 1e-14, "T inside {t_inside}");
        }
    }

    #[test]
    fn two_volumes_exchanging_gas_conserve_mass_and_energy() {
        // Two rigid volumes joined by a linear conductance; (5)-(6) on each side.
        let cv = ControlVolume { gas: AIR };
        let (va, vb) = (1e-5, 3e-5);
        let conductance = 1e-9; // kg/(s Pa)
        let f = |_t: f64, y: &[f64; 4]| {
            let mdot = conductance * (y[0] - y[2]); // a -> b
            let t_up = if mdot > 0.0 { y[1] } else { y[3] };
            let h = mdot * AIR.enthalpy_j_per_kg(t_up);
            [
                cv.pressure_rate(y[0], va, 0.0, -h, 0.0),
                cv.temperature_rate(y[0], va, y[1], 0.0, -mdot, -h, 0.0),
                cv.pressure_rate(y[2], vb, 0.0, h, 0.0),
                cv.temperature_rate(y[2], vb, y[3], 0.0, mdot, h, 0.0),
            ]
        };
        let y0 = [6e5, 900.0, 1e5, 300.0];
        let y = rk4(y0, 1e-5, 20_000, f);
        let mass = |y: &[f64; 4]| cv.mass_kg(y[0], va, y[1]) + cv.mass_kg(y[2], vb, y[3]);
        let energy = |y: &[f64; 4]| {
            cv.internal_energy_j(cv.mass_kg(y[0], va, y[1]), y[1])
                + cv.internal_energy_j(cv.mass_kg(y[2], vb, y[3]), y[3])
        };
        assert!((y[0] - y[2]).abs() < 0.05 * y0[0], "not equalised");
        assert!((mass(&y) / mass(&y0) - 1.0).abs() < 1e-9);
        assert!((energy(&y) / energy(&y0) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn conserved_pair_round_trips() {
        let cv = ControlVolume { gas: AIR };
        let (p, v, t) = (3e5, 2e-5, 450.0);
        let m = cv.mass_kg(p, v, t);
        let u = cv.internal_energy_j(m, t);
        assert!((cv.temperature_k(m, u) / t - 1.0).abs() < 1e-14);
        assert!((cv.pressure_pa(u, v) / p - 1.0).abs() < 1e-14);
    }
}
