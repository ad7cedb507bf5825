//! `summary.json`: what a run did, its balances, and every combustion and cycle.

mod builder;
pub mod health;
mod hil;
pub mod supply;

pub use builder::{RunEnd, SummaryBuilder};
pub use hil::HilSummary;

use serde::Serialize;

use flpec_model::engine::{EnergyBalance, MassBalance};

/// Integrator statistics of the whole run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolverSummary {
    /// `"rodas4"`, `"rodas5"` or `"dopri5"`.
    pub method: String,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Jacobian evaluations.
    pub jacobian_evaluations: u64,
    /// LU factorisations.
    pub lu_factorisations: u64,
    /// Located state events (seats, stops, lift-offs).
    pub events: u64,
    /// Restarts at sample instants where a command changed.
    pub command_restarts: u64,
    /// Steps that carried a free part past a stop unseen by the event location (two
    /// crossings in one step, or a release on the stop itself); each was rolled back to the
    /// stop and settled there, so the stop held.
    pub missed_stops_caught: u64,
}

/// One combustion, from its spark to the next spark or the end of the run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CombustionSummary {
    /// Spark time \[s\].
    pub t_spark_s: f64,
    /// Charge mass `E_c` was computed from \[kg\].
    pub charge_kg: f64,
    /// `E_c` \[J\].
    pub ec_j: f64,
    /// Effective heat released into the chamber, `int Qdot_c` \[J\].
    pub heat_released_j: f64,
    /// Highest `P_c` \[Pa\] (on the sample grid and at step ends).
    pub peak_pc_pa: f64,
    /// When `P_c` peaked \[s\].
    pub t_peak_pc_s: f64,
    /// First lift-off of the combustion valve after the spark \[s\].
    pub valve_liftoff_s: Option<f64>,
    /// First seating of the combustion valve after lift-off \[s\].
    pub valve_seat_s: Option<f64>,
    /// Largest lift \[m\].
    pub max_valve_lift_m: f64,
}

/// One controller cycle (spark to spark).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CycleSummary {
    /// Cycle index (0 at the first spark).
    pub index: u32,
    /// Spark time \[s\].
    pub t_spark_s: f64,
    /// Time to the next spark \[s\]; `null` while running.
    pub period_s: Option<f64>,
    /// Injection that fuelled this cycle's spark \[s\].
    pub injection_duration_s: f64,
    /// `max P_p` seen by the controller (sensed) \[Pa\].
    pub max_pp_pa: Option<f64>,
    /// `P_e` at the end of pumping (sensed) \[Pa\].
    pub pe_at_pump_end_pa: Option<f64>,
    /// The controller's verdict: pumping seen (`max P_p > P_s + h`).
    pub pumped: Option<bool>,
    /// Mass the plant actually delivered to the reservoir in this cycle \[kg\]; `null` while
    /// running.
    pub pumped_mass_kg: Option<f64>,
    /// `T_d(k+1)` computed from this cycle by (24) \[s\].
    pub next_injection_s: Option<f64>,
    /// End of the power stroke \[s\].
    pub t_end_of_stroke_s: Option<f64>,
    /// Why the controller recovered, if it did.
    pub recovery: Option<String>,
    /// Peak `P_c` of this cycle's combustion \[Pa\].
    pub peak_pc_pa: f64,
    /// The cycle's first spark did not ignite (`[faults]`).
    pub misfire: bool,
    /// Re-sparks of a misfired charge in this cycle (the on-demand controller).
    pub resparks: u32,
    /// Sparks in this cycle, paired by time (`1 + resparks` when each was commanded).
    pub sparks: u32,
    /// Where the cycle's energy went (flattened into the cycle's entry).
    #[serde(flatten)]
    pub energy: Option<CycleEnergy>,
}

/// One cycle's energy breakdown: the plant's bookkeeping between the cycle's first spark and
/// the next cycle's ([`flpec_model::engine::EnergyLedger`]). The first cycle's window starts
/// at `t = 0` (the run-up and first injection), the last one's ends at the end of the run (a
/// cycle still running is counted so far), so the windows tile the run and each term summed
/// over the cycles is the run's total (`energy_balance`, `pumped_mass_kg`). Over a window,
/// exactly: `heat_released = piston_work + exhaust_enthalpy_out - charge_enthalpy_in +
/// chamber_energy_change`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CycleEnergy {
    /// Start of the window \[s\].
    pub energy_window_start_s: f64,
    /// End of the window \[s\].
    pub energy_window_end_s: f64,
    /// `sum E_c` of the window's sparks \[J\] (the fuel's energy; a misfire adds 0).
    pub fuel_energy_j: f64,
    /// Mass of the charges the cycle's sparks fired, the mass `E_c` is computed from \[kg\]
    /// (the next cycle's charge, injected inside this window, is not counted here).
    pub charge_kg: f64,
    /// Heat released into chamber c, `int Qdot_c` \[J\].
    pub heat_released_j: f64,
    /// Work of the expansion gas on the piston, `int P_e dV_e` \[J\].
    pub piston_work_j: f64,
    /// Enthalpy out through the exhaust valve less that of the air breathed in through the
    /// breathe-in valve \[J\].
    pub exhaust_enthalpy_out_j: f64,
    /// Enthalpy in with the injected charge \[J\] (from the supply or the reservoir).
    pub charge_enthalpy_in_j: f64,
    /// Change of the internal energy held in chambers c and e \[J\].
    pub chamber_energy_change_j: f64,
    /// Kinetic energy lost in inelastic impacts (piston stops, valve seats and stops) \[J\].
    pub impact_losses_j: f64,
    /// Dissipated by the piston's damping and the exhaust valve's friction \[J\].
    pub damping_losses_j: f64,
    /// Work of the piston on the pump's gas, `int P_p dV_e` \[J\].
    pub pump_work_j: f64,
    /// Air delivered through the outlet check valve \[kg\].
    pub air_delivered_kg: f64,
    /// Enthalpy delivered with it \[J\].
    pub air_delivered_enthalpy_j: f64,
}

impl CycleEnergy {
    /// The breakdown over `[t0_s, t1_s]` from the plant's terms at both ends, and the fuel
    /// energy and charge of the cycle's sparks.
    pub fn between(
        t0_s: f64,
        t1_s: f64,
        fuel_energy_j: f64,
        charge_kg: f64,
        at_start: &flpec_model::engine::EnergyLedger,
        at_end: &flpec_model::engine::EnergyLedger,
    ) -> CycleEnergy {
        let d = at_end.since(at_start);
        CycleEnergy {
            energy_window_start_s: t0_s,
            energy_window_end_s: t1_s,
            fuel_energy_j,
            charge_kg,
            heat_released_j: d.heat_released_j,
            piston_work_j: d.piston_work_j,
            exhaust_enthalpy_out_j: d.exhaust_enthalpy_out_j,
            charge_enthalpy_in_j: d.charge_enthalpy_in_j,
            chamber_energy_change_j: d.chamber_energy_j,
            impact_losses_j: d.impact_losses_j,
            damping_losses_j: d.damping_losses_j,
            pump_work_j: d.pump_work_j,
            air_delivered_kg: d.air_delivered_kg,
            air_delivered_enthalpy_j: d.air_delivered_enthalpy_j,
        }
    }
}

/// What the device delivered for the fuel it burned, over the whole run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Performance {
    /// Air delivered to the reservoir \[kg\].
    pub pumped_mass_kg: f64,
    /// `sum E_c` \[J\].
    pub fuel_energy_j: f64,
    /// Mixture taken from the supply \[kg\] (on the device it comes from the reservoir itself).
    pub supply_mass_used_kg: f64,
    /// Isothermal compression work of the delivered air from the atmosphere to the reservoir,
    /// `m r T_atm ln(P_s / P_atm)` \[J\]: the least work any compressor could have spent on it.
    pub isothermal_work_j: f64,
    /// `isothermal_work_j / fuel_energy_j` \[-\].
    pub isothermal_efficiency: f64,
    /// Net air delivered, `pumped - supply used` \[kg\]: positive when the compressor makes more
    /// compressed gas than its own injector consumes.
    pub net_delivered_kg: f64,
    /// Sparks that fired, per second over the run \[Hz\].
    pub spark_rate_hz: f64,
}

/// Whole-run balances, `summary.json` keys `mass_balance` and `energy_balance`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Scenario kind.
    pub kind: String,
    /// `false` when the run stopped before `t_end_s`: everything here covers `[0, t_reached_s]`.
    pub complete: bool,
    /// Why it stopped early.
    pub failure: Option<String>,
    /// The end time asked for \[s\].
    pub t_end_s: f64,
    /// The time reached \[s\].
    pub t_reached_s: f64,
    /// Integrator statistics.
    pub solver: SolverSummary,
    /// Wall time of the simulation \[s\] (the only field that differs between identical runs).
    pub wall_time_s: f64,
    /// Mass balance over the run.
    pub mass_balance: MassBalance,
    /// First-law balance over the run.
    pub energy_balance: EnergyBalance,
    /// Every spark's combustion.
    pub combustion: Vec<CombustionSummary>,
    /// Every controller cycle (closed loop only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycles: Option<Vec<CycleSummary>>,
    /// Mean injection duration of the last five cycles \[s\] (closed loop only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub converged_injection_duration_s: Option<f64>,
    /// Mass delivered to the reservoir over the run \[kg\].
    pub pumped_mass_kg: f64,
    /// Delivered air against fuel burned.
    pub performance: Performance,
    /// What a reader should know before trusting or using this run: a design that does not
    /// work (the combustion valve never lifted, the engine never pumped, the piston stalled,
    /// every cycle ended on a timeout), a balance above its bar, a section the scenario
    /// ignores. Empty when there is nothing to say.
    pub warnings: Vec<String>,
    /// With a finite reservoir: how it was held and what the air cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supply: Option<supply::SupplySummary>,
    /// A run served over the link (`flpec serve`): what the link did and how long the plant
    /// took per sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hil: Option<HilSummary>,
}
