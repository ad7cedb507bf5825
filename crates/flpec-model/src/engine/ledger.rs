//! Where the energy went between two instants: the terms a cycle's energy breakdown reports,
//! each a linear function of the state, so a term over `[t0, t1]` is
//! `ledger(y1).since(&ledger(y0))` and consecutive windows add up exactly to the run's.
//!
//! Four terms are bookkeeping integrals read directly ([`super::layout::acc`]): heat released,
//! damping, impact losses, the enthalpy and mass delivered through the outlet check valve. The
//! others have no integral of their own (a new state would change every existing run's step
//! sizes); each is the one unknown of a volume's first law over the window, which the
//! integrator keeps exactly, as it keeps any linear combination of states and integrals
//! (`h_a = cp_a T_atm`, constant, the enthalpy of the air drawn from the atmosphere):
//!
//! - pump work `W_p = int P_p dV_e` \[J\] (the piston's work on the pump's gas), from chamber
//!   p, `dU_p = mdot_4 h_a - H_5' + P_p V_e'`, `dm_p = mdot_4 - mdot_5`:
//!   `W_p = dU_p + dH_5 - h_a (dm_p + dM_5)`;
//! - net exhaust enthalpy `H_3 - H_1` \[J\] (out through the exhaust valve, less the air
//!   breathed in through `mdot_1`), from the atmosphere's integrals
//!   `dH_atm = h_a (M_1 + M_4) - H_3` with `M_4 = dm_p + dM_5`:
//!   `H_3 - H_1 = h_a (dm_p + dM_5) - dH_atm`;
//! - work on the piston `W_e = int P_e dV_e` \[J\] (the expansion gas's), from chambers c and e
//!   together, `dU_c + dU_e = H_inj + H_1 - H_3 + Q - W_e`:
//!   `W_e = Q + H_inj - (H_3 - H_1) - dU_c - dU_e`.

use super::layout::acc;
use super::Engine;

/// The cumulative energy terms at one state (see the module's documentation); only
/// differences between two states ([`EnergyLedger::since`]) mean something: the stored parts
/// of the derived terms are absolute.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    /// Heat released by combustion, `int Qdot_c` \[J\].
    pub heat_released_j: f64,
    /// Work of the expansion gas on the piston, `W_e = int P_e dV_e` \[J\].
    pub piston_work_j: f64,
    /// Work of the piston on the pump's gas, `W_p = int P_p dV_e` \[J\].
    pub pump_work_j: f64,
    /// Enthalpy out through the exhaust valve less that of the air breathed in,
    /// `H_3 - H_1` \[J\].
    pub exhaust_enthalpy_out_j: f64,
    /// Enthalpy in with the injected charge, `H_inj` \[J\].
    pub charge_enthalpy_in_j: f64,
    /// Internal energy held in chambers c and e, `U_c + U_e` \[J\].
    pub chamber_energy_j: f64,
    /// Kinetic energy lost in inelastic impacts (piston stops, valve seats and stops) \[J\].
    pub impact_losses_j: f64,
    /// Dissipated by the piston's damping and the exhaust valve's friction \[J\].
    pub damping_losses_j: f64,
    /// Air delivered through the outlet check valve, `M_5` \[kg\].
    pub air_delivered_kg: f64,
    /// Enthalpy delivered with it, `H_5` \[J\].
    pub air_delivered_enthalpy_j: f64,
}

impl EnergyLedger {
    /// Each term's change from `earlier` to `self`.
    pub fn since(&self, earlier: &EnergyLedger) -> EnergyLedger {
        EnergyLedger {
            heat_released_j: self.heat_released_j - earlier.heat_released_j,
            piston_work_j: self.piston_work_j - earlier.piston_work_j,
            pump_work_j: self.pump_work_j - earlier.pump_work_j,
            exhaust_enthalpy_out_j: self.exhaust_enthalpy_out_j - earlier.exhaust_enthalpy_out_j,
            charge_enthalpy_in_j: self.charge_enthalpy_in_j - earlier.charge_enthalpy_in_j,
            chamber_energy_j: self.chamber_energy_j - earlier.chamber_energy_j,
            impact_losses_j: self.impact_losses_j - earlier.impact_losses_j,
            damping_losses_j: self.damping_losses_j - earlier.damping_losses_j,
            air_delivered_kg: self.air_delivered_kg - earlier.air_delivered_kg,
            air_delivered_enthalpy_j: self.air_delivered_enthalpy_j
                - earlier.air_delivered_enthalpy_j,
        }
    }
}

impl Engine {
    /// The cumulative energy terms at state `y`. Without an expansion chamber and pump (the
    /// combustion tests) the piston, pump and exhaust terms are 0.
    pub fn energy_ledger(&self, y: &[f64]) -> EnergyLedger {
        let l = &self.layout;
        let a = |k: usize| y[l.accumulators + k];
        let h_air = self
            .air
            .enthalpy_j_per_kg(self.params.ambient.temperature_k);
        let (m5, h5) = (a(acc::RESERVOIR_MASS), a(acc::RESERVOIR_ENTHALPY));
        let heat = a(acc::HEAT_RELEASED);
        let charge = a(acc::SUPPLY_ENTHALPY);
        let uc = y[l.c + 1];
        let (pump, exhaust, ue) = match (l.e, l.p) {
            (Some(e), Some(p)) => {
                let pump_inlet_j = h_air * (y[p] + m5);
                (
                    y[p + 1] + h5 - pump_inlet_j,
                    pump_inlet_j - a(acc::ATMOSPHERE_ENTHALPY),
                    y[e + 1],
                )
            }
            _ => (0.0, 0.0, 0.0),
        };
        let piston = if l.e.is_some() {
            heat + charge - exhaust - uc - ue
        } else {
            0.0
        };
        EnergyLedger {
            heat_released_j: heat,
            piston_work_j: piston,
            pump_work_j: pump,
            exhaust_enthalpy_out_j: exhaust,
            charge_enthalpy_in_j: charge,
            chamber_energy_j: uc + ue,
            impact_losses_j: a(acc::IMPACT_LOSSES),
            damping_losses_j: a(acc::PISTON_DAMPING) + a(acc::EXHAUST_VALVE_DAMPING),
            air_delivered_kg: m5,
            air_delivered_enthalpy_j: h5,
        }
    }
}
