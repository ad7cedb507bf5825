//! The right-hand side from an evaluation: the conserved pairs' balances ((5)-(6) in mass and
//! internal energy), the moving parts' equations of motion, the heat release (17), and the
//! bookkeeping integrals ([`super::layout::acc`]). Written once over [`Scalar`], like
//! [`super::evaluate`].

use super::evaluate::Evaluation;
use super::layout::acc;
use super::types::Part;
use super::Engine;
use crate::scalar::Scalar;

impl Engine {
    /// `dy/dt` from the evaluation `ev` of `y` into `dydt` (every entry written): the body of
    /// [`flpec_ode::System::derivatives`] on `f64`, the Jacobian's rows on dual numbers.
    pub(super) fn rates<S: Scalar>(&self, ev: &Evaluation<S>, dydt: &mut [S]) {
        let l = &self.layout;
        let prm = &self.params;
        let h_supply = self.mixture.enthalpy_j_per_kg(prm.supply.temperature_k);
        let h_air = self.air.enthalpy_j_per_kg(prm.ambient.temperature_k);
        dydt.fill(S::constant(0.0));
        let from_reservoir = self.injects_from_reservoir();
        // Enthalpy flow of the injected mixture [W]: at T_s, or at T_r from the reservoir.
        let hdot_inj = if from_reservoir {
            ev.mdot_inj * self.mixture.cp_j_per_kg_k() * ev.tr_k
        } else {
            ev.mdot_inj * h_supply
        };
        dydt[l.c] = ev.mdot_inj + ev.mdot_1 - ev.mdot_2;
        dydt[l.c + 1] = hdot_inj + ev.mdot_1 * h_air - ev.hdot_2_w + ev.qdot_c_w;
        dydt[l.q] = ev.q_rate_w;
        if self.charge_energy_j > 0.0 {
            dydt[l.q + 1] =
                self.heat
                    .heat_acceleration(ev.q_j, ev.q_rate_w, self.charge_energy_j, ev.tc_k);
        }
        let a = l.accumulators;
        dydt[a + acc::SUPPLY_MASS] = ev.mdot_inj;
        dydt[a + acc::SUPPLY_ENTHALPY] = hdot_inj;
        dydt[a + acc::ATMOSPHERE_MASS] = ev.mdot_1;
        dydt[a + acc::ATMOSPHERE_ENTHALPY] = ev.mdot_1 * h_air;
        dydt[a + acc::HEAT_RELEASED] = ev.qdot_c_w;
        if let Some(i) = l.combustion_valve {
            if self.parts.is_free(Part::CombustionValve) {
                dydt[i] = ev.xv_rate_m_per_s;
                dydt[i + 1] = ev.combustion_valve_force_n / prm.combustion_valve.mass_kg;
            }
            dydt[a + acc::VALVE_PRESSURE_WORK] +=
                self.combustion_valve.pressure_force_n(ev.pc_pa, ev.pe_pa) * ev.xv_rate_m_per_s;
            dydt[a + acc::ACTUATOR_WORK] -= ev.xv_rate_m_per_s * prm.combustion_valve.em_force_n;
            if l.e.is_none() {
                dydt[a + acc::ATMOSPHERE_MASS] -= ev.mdot_2;
                dydt[a + acc::ATMOSPHERE_ENTHALPY] -= ev.hdot_2_w;
            }
        }
        if l.e.is_some() {
            self.device_rates(ev, h_air, dydt);
        }
        if let (Some(r), Some(b)) = (l.reservoir, l.supply_accumulators) {
            self.reservoir_rates(ev, hdot_inj, r, b, dydt);
        }
    }

    /// The injector draws its mixture's air from the finite reservoir.
    pub(super) fn injects_from_reservoir(&self) -> bool {
        self.layout.reservoir.is_some()
            && self.params.injector.source == crate::params::InjectorSource::Reservoir
    }

    /// The finite reservoir (state at `r`) and its bookkeeping (at `b`): filled by `mdot_5`,
    /// drained by the loads and (fed from it) the injector's air, heated through its wall.
    fn reservoir_rates<S: Scalar>(
        &self,
        ev: &Evaluation<S>,
        hdot_inj: S,
        r: usize,
        b: usize,
        dydt: &mut [S],
    ) {
        use super::layout::supply_acc as sa;
        let cp_r = self.gas_r.gas.cp_j_per_kg_k();
        let h5 = ev.mdot_5 * self.gas_p.gas.cp_j_per_kg_k() * ev.tp_k;
        let hdot_load = ev.mdot_load * cp_r * ev.tr_k;
        let (air, hdot_air) = if self.injects_from_reservoir() {
            let air = ev.mdot_inj * (1.0 - self.params.injector.fuel_mass_fraction);
            (air, air * cp_r * ev.tr_k)
        } else {
            (S::constant(0.0), S::constant(0.0))
        };
        dydt[r] = ev.mdot_5 - ev.mdot_load - air;
        dydt[r + 1] = h5 - hdot_load - hdot_air + ev.qdot_wall_w;
        dydt[b + sa::LOAD_MASS] = ev.mdot_load;
        dydt[b + sa::LOAD_ENTHALPY] = hdot_load;
        dydt[b + sa::WALL_HEAT] = -ev.qdot_wall_w;
        if self.injects_from_reservoir() {
            dydt[b + sa::FUEL_MASS] = ev.mdot_inj - air;
            dydt[b + sa::FUEL_ENTHALPY] = hdot_inj - hdot_air;
        }
        dydt[b + sa::INJECTOR_AIR_MASS] = air;
        dydt[b + sa::DEMANDED_MASS] = ev.mdot_demand;
        dydt[b + sa::UNMET_MASS] = ev.mdot_unmet;
    }

    /// The rows only the whole device has: chambers e and p, the piston, the exhaust valve,
    /// and their bookkeeping.
    fn device_rates<S: Scalar>(&self, ev: &Evaluation<S>, h_air: f64, dydt: &mut [S]) {
        let l = &self.layout;
        let prm = &self.params;
        let (Some(e), Some(p), Some(pi), Some(x)) = (l.e, l.p, l.piston, l.exhaust_valve) else {
            return;
        };
        let a = l.accumulators;
        dydt[e] = ev.mdot_2 - ev.mdot_3;
        dydt[e + 1] = ev.hdot_2_w - ev.hdot_3_w - ev.pe_pa * ev.ve_rate_m3_per_s;
        let h5 = ev.mdot_5 * self.gas_p.gas.cp_j_per_kg_k() * ev.tp_k;
        dydt[p] = ev.mdot_4 - ev.mdot_5;
        dydt[p + 1] = ev.mdot_4 * h_air - h5 + ev.pp_pa * ev.ve_rate_m3_per_s;
        if self.parts.is_free(Part::Piston) {
            dydt[pi] = ev.ve_rate_m3_per_s;
            dydt[pi + 1] = ev.piston_force / prm.piston.mass_kg;
        }
        if self.parts.is_free(Part::ExhaustValve) {
            dydt[x] = ev.xev_rate_m_per_s;
            dydt[x + 1] = ev.exhaust_valve_force_n / prm.exhaust_valve.mass_kg;
        }
        dydt[a + acc::ATMOSPHERE_MASS] += ev.mdot_4 - ev.mdot_3;
        dydt[a + acc::ATMOSPHERE_ENTHALPY] += ev.mdot_4 * h_air - ev.hdot_3_w;
        dydt[a + acc::RESERVOIR_MASS] = ev.mdot_5;
        dydt[a + acc::RESERVOIR_ENTHALPY] = h5;
        dydt[a + acc::PISTON_DAMPING] = self.piston.damping_power_w(ev.ve_rate_m3_per_s);
        dydt[a + acc::EXHAUST_VALVE_DAMPING] =
            self.exhaust_valve.damping_power_w(ev.xev_rate_m_per_s);
        dydt[a + acc::VALVE_PRESSURE_WORK] += self
            .exhaust_valve
            .pressure_force_n(ev.pe_pa, prm.ambient.pressure_pa)
            * ev.xev_rate_m_per_s;
        dydt[a + acc::ACTUATOR_WORK] += ev.xev_rate_m_per_s
            * self
                .exhaust_valve
                .solenoid_force_n(self.inputs.exhaust_solenoid_on);
    }
}
