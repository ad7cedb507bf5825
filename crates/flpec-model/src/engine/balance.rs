//! Mass and first-law balances of the whole device over a run, and the stored and booked
//! quantities they are made of.

use serde::Serialize;

use super::layout::{acc, supply_acc};
use super::Engine;

/// Mass balance \[kg\]: `held(t) - held(0) - (in - out)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MassBalance {
    /// Mass held in the gas volumes at the start \[kg\].
    pub held_initial_kg: f64,
    /// Mass held at the end \[kg\].
    pub held_final_kg: f64,
    /// In from the supply \[kg\].
    pub supply_in_kg: f64,
    /// Net in from the atmosphere \[kg\] (negative: net exhausted).
    pub atmosphere_in_kg: f64,
    /// Out to the reservoir \[kg\] (an infinite one; 0 with a finite reservoir, which is inside
    /// the balance's boundary).
    pub reservoir_out_kg: f64,
    /// Of the held masses, the finite reservoir's at the start \[kg\] (0 without one).
    pub reservoir_held_initial_kg: f64,
    /// The finite reservoir's at the end \[kg\].
    pub reservoir_held_final_kg: f64,
    /// Out of the reservoir to the loads \[kg\].
    pub load_out_kg: f64,
    /// In from the fuel bottle \[kg\] (injector fed from the reservoir; then `supply_in_kg`
    /// is 0: the mixture's air is the reservoir's, inside the boundary).
    pub fuel_in_kg: f64,
    /// The residual \[kg\].
    pub residual_kg: f64,
    /// `|residual|` over the largest term.
    pub relative: f64,
}

/// First-law balance \[J\] of the whole device (gases, piston, valves):
/// `stored(t) - stored(0) = H_supply + H_atmosphere - H_reservoir + Q - D - L + W`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnergyBalance {
    /// `sum E_c` of the sparks so far \[J\] (the fuel's energy; not a term of the balance).
    pub fuel_energy_j: f64,
    /// Heat released by combustion \[J\].
    pub heat_released_j: f64,
    /// Enthalpy in from the supply \[J\].
    pub supply_enthalpy_in_j: f64,
    /// Net enthalpy in from the atmosphere \[J\].
    pub atmosphere_enthalpy_in_j: f64,
    /// Enthalpy out to the reservoir \[J\] (0 with a finite reservoir, inside the boundary).
    pub reservoir_enthalpy_out_j: f64,
    /// Of the stored energy, the finite reservoir's internal energy at the start \[J\].
    pub reservoir_stored_initial_j: f64,
    /// The finite reservoir's internal energy at the end \[J\].
    pub reservoir_stored_final_j: f64,
    /// Enthalpy out to the loads \[J\].
    pub load_enthalpy_out_j: f64,
    /// Enthalpy in with the fuel \[J\] (injector fed from the reservoir).
    pub fuel_enthalpy_in_j: f64,
    /// Heat out through the reservoir's wall \[J\].
    pub wall_heat_out_j: f64,
    /// Dissipated by the piston's damping \[J\].
    pub piston_damping_j: f64,
    /// Dissipated by the exhaust valve's friction \[J\].
    pub exhaust_valve_damping_j: f64,
    /// Kinetic energy lost in inelastic impacts (piston end stops, valve seats and stops) \[J\].
    pub impact_losses_j: f64,
    /// Work of the gas pressures on the valves \[J\] (the model neglects their swept volume).
    pub valve_pressure_work_j: f64,
    /// Work of the solenoid and the electromagnet \[J\].
    pub actuator_work_j: f64,
    /// Stored energy at the start \[J\].
    pub stored_initial_j: f64,
    /// Stored energy at the end \[J\].
    pub stored_final_j: f64,
    /// The residual \[J\].
    pub residual_j: f64,
    /// `|residual|` over the largest term.
    pub relative: f64,
}

/// Both balances.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Balance {
    /// Mass.
    pub mass: MassBalance,
    /// Energy.
    pub energy: EnergyBalance,
}

fn relative(residual: f64, terms: &[f64]) -> f64 {
    let largest = terms.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    if largest > 0.0 {
        residual.abs() / largest
    } else {
        residual.abs()
    }
}

impl Engine {
    /// The balances between the initial state `y0` and the state `y`; `fuel_energy_j` is the
    /// sum of `E_c` over the sparks (kept by the caller).
    pub fn balance(&self, y0: &[f64], y: &[f64], fuel_energy_j: f64) -> Balance {
        let a = self.layout.accumulators;
        let d = |k: usize| y[a + k] - y0[a + k];
        let (held0, held1) = (self.mass_held_kg(y0), self.mass_held_kg(y));
        let (mut sup, atm, mut res) = (
            d(acc::SUPPLY_MASS),
            d(acc::ATMOSPHERE_MASS),
            d(acc::RESERVOIR_MASS),
        );
        let (mut hs, mut hr) = (d(acc::SUPPLY_ENTHALPY), d(acc::RESERVOIR_ENTHALPY));
        let mut s = [0.0; supply_acc::COUNT];
        if let Some(b) = self.layout.supply_accumulators {
            for (k, v) in s.iter_mut().enumerate() {
                *v = y[b + k] - y0[b + k];
            }
            // The reservoir is inside the boundary: the pump's delivery is internal, and so
            // is the injector's flow when it draws from the reservoir (the fuel then enters).
            res = 0.0;
            hr = 0.0;
            if self.injects_from_reservoir() {
                sup = 0.0;
                hs = 0.0;
            }
        }
        let (load, fuel) = (s[supply_acc::LOAD_MASS], s[supply_acc::FUEL_MASS]);
        let (r0, r1) = (self.reservoir_held(y0), self.reservoir_held(y));
        let residual_kg = (held1 - held0) - (sup + fuel + atm - res - load);
        let mass = MassBalance {
            held_initial_kg: held0,
            held_final_kg: held1,
            supply_in_kg: sup,
            atmosphere_in_kg: atm,
            reservoir_out_kg: res,
            reservoir_held_initial_kg: r0.0,
            reservoir_held_final_kg: r1.0,
            load_out_kg: load,
            fuel_in_kg: fuel,
            residual_kg,
            relative: relative(residual_kg, &[held0, held1, sup, atm, res, load, fuel]),
        };
        let (e0, e1) = (self.stored_energy_j(y0), self.stored_energy_j(y));
        let ha = d(acc::ATMOSPHERE_ENTHALPY);
        let (hl, hf, qw) = (
            s[supply_acc::LOAD_ENTHALPY],
            s[supply_acc::FUEL_ENTHALPY],
            s[supply_acc::WALL_HEAT],
        );
        let q = d(acc::HEAT_RELEASED);
        let dp = d(acc::PISTON_DAMPING);
        let dv = d(acc::EXHAUST_VALVE_DAMPING);
        let wv = d(acc::VALVE_PRESSURE_WORK);
        let wa = d(acc::ACTUATOR_WORK);
        let loss = d(acc::IMPACT_LOSSES);
        let residual_j = (e1 - e0) - (hs + hf + ha - hr - hl - qw + q - dp - dv - loss + wv + wa);
        let energy = EnergyBalance {
            fuel_energy_j,
            heat_released_j: q,
            supply_enthalpy_in_j: hs,
            atmosphere_enthalpy_in_j: ha,
            reservoir_enthalpy_out_j: hr,
            reservoir_stored_initial_j: r0.1,
            reservoir_stored_final_j: r1.1,
            load_enthalpy_out_j: hl,
            fuel_enthalpy_in_j: hf,
            wall_heat_out_j: qw,
            piston_damping_j: dp,
            exhaust_valve_damping_j: dv,
            impact_losses_j: loss,
            valve_pressure_work_j: wv,
            actuator_work_j: wa,
            stored_initial_j: e0,
            stored_final_j: e1,
            residual_j,
            relative: relative(
                residual_j,
                &[e0, e1, hs, hf, ha, hr, hl, qw, q, dp, dv, loss, wv, wa],
            ),
        };
        Balance { mass, energy }
    }
}

impl Engine {
    /// Mass delivered to the reservoir so far \[kg\].
    pub fn reservoir_mass_out_kg(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::RESERVOIR_MASS]
    }

    /// Heat released so far \[J\].
    pub fn heat_released_j(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::HEAT_RELEASED]
    }

    /// Kinetic energy lost in inelastic impacts up to state `y` \[J\].
    pub fn impact_losses_j(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::IMPACT_LOSSES]
    }

    /// Mass held in the gas volumes, the finite reservoir included \[kg\].
    pub fn mass_held_kg(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        y[l.c] + l.e.map_or(0.0, |i| y[i]) + l.p.map_or(0.0, |i| y[i]) + self.reservoir_held(y).0
    }

    /// The finite reservoir's `(m_r [kg], U_r [J])` (zeros without one).
    pub fn reservoir_held(&self, y: &[f64]) -> (f64, f64) {
        self.layout
            .reservoir
            .map_or((0.0, 0.0), |i| (y[i], y[i + 1]))
    }

    /// A supply bookkeeping integral ([`supply_acc`]) at `y` (0 without a finite reservoir).
    pub fn supply_integral(&self, y: &[f64], k: usize) -> f64 {
        self.layout.supply_accumulators.map_or(0.0, |b| y[b + k])
    }

    /// Energy stored \[J\]: internal energy of the gases, kinetic and spring energy of the
    /// piston, kinetic and potential (latch, spring) energy of the valves.
    pub fn stored_energy_j(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        let mut e = y[l.c + 1]
            + l.e.map_or(0.0, |i| y[i + 1])
            + l.p.map_or(0.0, |i| y[i + 1])
            + self.reservoir_held(y).1;
        if let Some(i) = l.piston {
            e += self.piston.kinetic_energy_j(y[i + 1]) + self.piston.spring_energy_j(y[i]);
        }
        if let Some(i) = l.combustion_valve {
            e += 0.5 * self.params.combustion_valve.mass_kg * y[i + 1].powi(2)
                + self.combustion_valve.latch_energy_j(y[i]);
        }
        if let Some(i) = l.exhaust_valve {
            e += 0.5 * self.params.exhaust_valve.mass_kg * y[i + 1].powi(2)
                + self.exhaust_valve.spring_energy_j(y[i]);
        }
        e
    }
}
