//! `summary.json`: what a run did, its balances, and every combustion and cycle.

mod builder;
pub mod supply;

pub use builder::{RunEnd, SummaryBuilder};

use serde::Serialize;

use flpec_model::engine::{EnergyBalance, MassBalance};

/// Integrator statistics of the whole run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolverSummary {
    /// `"rodas4"` or `"dopri5"`.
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
    /// The cycle's spark did not ignite (`[faults]`).
    pub misfire: bool,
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
}
