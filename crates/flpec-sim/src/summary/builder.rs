//! The summary, built by an observer of the run's stream (the run loop only hands it the
//! plant's final balances and counters at the end).

use std::io;

use flpec_control::CycleRecord;
use flpec_model::engine::{Balance, EnergyLedger};
use flpec_model::plant::{Ignition, PlantEvent, PlantStats, TransitionKind};
use flpec_model::Part;

use super::{
    health, CombustionSummary, CycleEnergy, CycleSummary, Performance, SolverSummary, Summary,
};
use crate::run::{Observer, RunEvent};
use crate::scenario::Scenario;

/// What only the end of a run knows: handed to [`SummaryBuilder::finish`] by the run loop.
#[derive(Clone, Debug)]
pub struct RunEnd {
    /// The time reached \[s\].
    pub t_reached_s: f64,
    /// The plant's balances from the start to `t_reached_s`.
    pub balance: Balance,
    /// The plant's counters.
    pub stats: PlantStats,
    /// The integration method's name.
    pub method: &'static str,
    /// Mass delivered to the reservoir over the run \[kg\].
    pub reservoir_mass_out_kg: f64,
    /// Heat released over the run \[J\].
    pub heat_released_j: f64,
    /// The controller's cycle under way, if any.
    pub current_cycle: Option<CycleRecord>,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// The plant's cumulative energy terms at the start and at `t_reached_s`.
    pub ledger_start: EnergyLedger,
    /// See `ledger_start`.
    pub ledger_end: EnergyLedger,
    /// The supply bookkeeping integrals at the end (`flpec_model::engine::layout::supply_acc`;
    /// empty without a finite reservoir).
    pub supply_integrals: Vec<f64>,
}

/// Per-spark bookkeeping.
struct SparkMark {
    misfire: bool,
    combustion: CombustionSummary,
    reservoir_at_spark_kg: f64,
    heat_at_spark_j: f64,
    /// `sum E_c` before this spark \[J\] and the plant's energy terms at it.
    fuel_before_j: f64,
    ledger: EnergyLedger,
}

/// Observes a run and assembles its [`Summary`].
pub struct SummaryBuilder {
    scenario: String,
    kind: &'static str,
    t_end_s: f64,
    /// `(r, T_atm, ln(P_s / P_atm))` of the isothermal work per kg delivered \[J/kg\].
    isothermal: (f64, f64, f64),
    sparks: Vec<SparkMark>,
    cycles: Vec<CycleSummary>,
    /// The controller reports cycles (`summary.json` lists `cycles`).
    cyclic: bool,
    /// Warnings known from the scenario alone (ignored sections).
    scenario_warnings: Vec<String>,
    /// The assembly has a combustion valve / a pump.
    has_valve: bool,
    has_pump: bool,
    valve_lift_offs: u32,
    /// The piston's last mode change: time and whether it came to rest on `V_e,max`.
    piston_last: Option<(f64, bool)>,
    /// With a finite reservoir: its statistics.
    supply: Option<super::supply::SupplyTracker>,
    /// `(r, T_atm, P_atm)` for the supply block's isothermal work.
    ambient: (f64, f64, f64),
    /// The controller's injection bounds `(injection_min_s, injection_max_s)` \[s\] (none for
    /// the open-loop schedule).
    injection_bounds_s: Option<(f64, f64)>,
}

impl SummaryBuilder {
    /// A builder for a run of `scenario`.
    pub fn new(scenario: &Scenario) -> SummaryBuilder {
        SummaryBuilder {
            scenario: scenario.name.clone(),
            kind: scenario.kind.as_str(),
            t_end_s: scenario.simulation.t_end_s,
            isothermal: (
                scenario.plant.gas.r_j_per_kg_k,
                scenario.plant.ambient.temperature_k,
                (scenario.plant.supply.pressure_pa / scenario.plant.ambient.pressure_pa).ln(),
            ),
            sparks: Vec::new(),
            cycles: Vec::new(),
            cyclic: scenario.controller_type() == crate::scenario::ControllerType::Iterative,
            scenario_warnings: ignored_sections(scenario),
            has_valve: scenario.kind != crate::scenario::Kind::Injection,
            has_pump: scenario.kind == crate::scenario::Kind::ClosedLoop,
            valve_lift_offs: 0,
            piston_last: None,
            supply: scenario.plant.reservoir.is_finite().then(|| {
                let band = scenario.pulse_pause_config();
                super::supply::SupplyTracker::new(band.set_point_pa, band.band_pa)
            }),
            ambient: (
                scenario.plant.gas.r_j_per_kg_k,
                scenario.plant.ambient.temperature_k,
                scenario.plant.ambient.pressure_pa,
            ),
            injection_bounds_s: injection_bounds_s(scenario),
        }
    }

    fn track_peaks(&mut self, t: f64, pc: f64, xv: f64) {
        if let Some(mark) = self.sparks.last_mut() {
            let c = &mut mark.combustion;
            if pc > c.peak_pc_pa {
                c.peak_pc_pa = pc;
                c.t_peak_pc_s = t;
            }
            c.max_valve_lift_m = c.max_valve_lift_m.max(xv);
        }
    }

    fn on_spark(&mut self, s: &crate::run::SparkRecord) {
        let (misfire, charge_kg, ec_j) = match s.ignition {
            Ignition::Fired(sp) => (false, sp.charge_kg, sp.charge_energy_j),
            Ignition::Misfired => (true, 0.0, 0.0),
        };
        self.sparks.push(SparkMark {
            misfire,
            combustion: CombustionSummary {
                t_spark_s: s.t_s,
                charge_kg,
                ec_j,
                peak_pc_pa: s.pc_pa,
                t_peak_pc_s: s.t_s,
                ..Default::default()
            },
            reservoir_at_spark_kg: s.reservoir_mass_out_kg,
            heat_at_spark_j: s.heat_released_j,
            fuel_before_j: s.fuel_energy_before_j,
            ledger: s.ledger,
        });
    }

    fn on_plant(&mut self, e: &PlantEvent) {
        match *e {
            PlantEvent::StepEnd { t_s, evaluation } => {
                self.track_peaks(t_s, evaluation.pc_pa, evaluation.xv_m)
            }
            PlantEvent::Transition {
                t_s,
                part: Part::Piston,
                to,
                ..
            } => self.piston_last = Some((t_s, to == flpec_model::mechanics::Contact::Upper)),
            PlantEvent::Transition {
                t_s,
                part: Part::CombustionValve,
                kind,
                ..
            } => {
                if kind == TransitionKind::LiftOff {
                    self.valve_lift_offs += 1;
                }
                if let Some(mark) = self.sparks.last_mut() {
                    let c = &mut mark.combustion;
                    match kind {
                        TransitionKind::LiftOff if c.valve_liftoff_s.is_none() => {
                            c.valve_liftoff_s = Some(t_s)
                        }
                        TransitionKind::Seat
                            if c.valve_liftoff_s.is_some() && c.valve_seat_s.is_none() =>
                        {
                            c.valve_seat_s = Some(t_s)
                        }
                        _ => {}
                    }
                }
            }
            _ => {}
        }
    }

    /// Every combustion that fired, each lasting until the next spark that fires.
    fn combustion(&self, heat_end_j: f64) -> Vec<CombustionSummary> {
        let n = self.sparks.len();
        let mut combustion = Vec::with_capacity(n);
        for i in 0..n {
            if self.sparks[i].misfire {
                continue;
            }
            let heat_next = self.sparks[i + 1..]
                .iter()
                .find(|m| !m.misfire)
                .map_or(heat_end_j, |m| m.heat_at_spark_j);
            let mut c = self.sparks[i].combustion.clone();
            c.heat_released_j = heat_next - self.sparks[i].heat_at_spark_j;
            combustion.push(c);
        }
        combustion
    }

    /// The sparks of each cycle, paired by time: cycle `k` owns the sparks at or after its
    /// `t_spark_s` and before the next cycle's (a re-spark of a misfired charge stays in its
    /// cycle, so there may be more sparks than cycles). Index ranges into `self.sparks`.
    fn sparks_by_cycle(&self, cycles: &[CycleSummary]) -> Vec<std::ops::Range<usize>> {
        // Sparks and cycle starts are both sample instants `k dt`, computed the same way; the
        // tolerance only guards against a controller that stamps its cycle otherwise.
        const SAME_INSTANT_S: f64 = 1e-9;
        let mut ranges = Vec::with_capacity(cycles.len());
        let mut first = 0;
        for (k, cy) in cycles.iter().enumerate() {
            let from = cy.t_spark_s - SAME_INSTANT_S;
            let to = cycles
                .get(k + 1)
                .map_or(f64::INFINITY, |next| next.t_spark_s - SAME_INSTANT_S);
            while first < self.sparks.len() && self.sparks[first].combustion.t_spark_s < from {
                first += 1;
            }
            let mut end = first;
            while end < self.sparks.len() && self.sparks[end].combustion.t_spark_s < to {
                end += 1;
            }
            ranges.push(first..end);
            first = end;
        }
        ranges
    }

    /// The cycles, with what the plant did in each (sparks paired by time, the energy
    /// breakdown between the cycles' first sparks); and the mean injection of the last five.
    fn cycles(
        &mut self,
        current: Option<CycleRecord>,
        end: &RunEnd,
    ) -> (Vec<CycleSummary>, Option<f64>) {
        let mut cycles = std::mem::take(&mut self.cycles);
        if let Some(rec) = current {
            if cycles.last().is_none_or(|l| l.index < rec.index) {
                cycles.push(cycle_summary(&rec));
            }
        }
        let ranges = self.sparks_by_cycle(&cycles);
        // The energy windows: cycle k from its first spark to the next cycle's; the first
        // from the start of the run, the last to its end, so the windows tile the run.
        let fuel_end_j = end.balance.energy.fuel_energy_j;
        let marks: Vec<(f64, f64, EnergyLedger)> = ranges
            .iter()
            .zip(&cycles)
            .enumerate()
            .map(|(k, (r, cy))| match self.sparks.get(r.start) {
                _ if k == 0 => (0.0, 0.0, end.ledger_start),
                Some(m) if !r.is_empty() => (cy.t_spark_s, m.fuel_before_j, m.ledger),
                // A cycle without a spark of its own (not produced by our controllers):
                // its window is empty, at the end of the run.
                _ => (end.t_reached_s, fuel_end_j, end.ledger_end),
            })
            .collect();
        for (k, cy) in cycles.iter_mut().enumerate() {
            let sparks = &self.sparks[ranges[k].clone()];
            if let Some(first) = sparks.first() {
                cy.misfire = first.misfire;
                cy.peak_pc_pa = sparks
                    .iter()
                    .map(|m| m.combustion.peak_pc_pa)
                    .fold(f64::NEG_INFINITY, f64::max);
                cy.pumped_mass_kg = ranges
                    .get(k + 1)
                    .and_then(|r| self.sparks.get(r.start).filter(|_| !r.is_empty()))
                    .map(|next| next.reservoir_at_spark_kg - first.reservoir_at_spark_kg);
            }
            cy.sparks = sparks.len() as u32;
            let (t0, fuel0, ledger0) = marks[k];
            let (t1, fuel1, ledger1) =
                marks
                    .get(k + 1)
                    .copied()
                    .unwrap_or((end.t_reached_s, fuel_end_j, end.ledger_end));
            let charge_kg = sparks.iter().map(|m| m.combustion.charge_kg).sum();
            cy.energy = Some(CycleEnergy::between(
                t0,
                t1,
                fuel1 - fuel0,
                charge_kg,
                &ledger0,
                &ledger1,
            ));
        }
        let tail: Vec<f64> = cycles
            .iter()
            .rev()
            .take(5)
            .map(|c| c.injection_duration_s)
            .collect();
        let converged = (!tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64);
        (cycles, converged)
    }

    /// The summary of the run, from what was observed and what only its end knows.
    pub fn finish(mut self, end: RunEnd) -> Summary {
        let combustion = self.combustion(end.heat_released_j);
        // A controller that reports cycles lists them (an external one too).
        let cyclic = self.cyclic || !self.cycles.is_empty() || end.current_cycle.is_some();
        let (cycles, converged) = if cyclic {
            let current = end.current_cycle;
            let (c, k) = self.cycles(current, &end);
            (Some(c), k)
        } else {
            (None, None)
        };
        let balance = end.balance;
        let fuel_energy_j = balance.energy.fuel_energy_j;
        let pumped = end.reservoir_mass_out_kg;
        let (r, t_atm, log_ratio) = self.isothermal;
        let isothermal_work_j = pumped * r * t_atm * log_ratio;
        let t_reached = end.t_reached_s;
        let st = end.stats.solver;
        let performance = Performance {
            pumped_mass_kg: pumped,
            fuel_energy_j,
            supply_mass_used_kg: balance.mass.supply_in_kg,
            isothermal_work_j,
            isothermal_efficiency: if fuel_energy_j > 0.0 {
                isothermal_work_j / fuel_energy_j
            } else {
                0.0
            },
            net_delivered_kg: pumped - balance.mass.supply_in_kg,
            spark_rate_hz: if t_reached > 0.0 {
                combustion.len() as f64 / t_reached
            } else {
                0.0
            },
        };
        let (r, t_atm, p_atm) = self.ambient;
        let supply = self.supply.as_ref().map(|s| {
            s.finish(
                t_reached,
                &end.supply_integrals,
                pumped,
                fuel_energy_j,
                combustion.len(),
                r,
                t_atm,
                p_atm,
            )
        });
        let warnings = self.warnings(
            &combustion,
            cycles.as_deref(),
            &end,
            pumped,
            supply.as_ref(),
        );
        Summary {
            supply,
            warnings,
            scenario: self.scenario,
            kind: self.kind.into(),
            complete: end.failure.is_none(),
            failure: end.failure,
            t_end_s: self.t_end_s,
            t_reached_s: t_reached,
            solver: SolverSummary {
                method: end.method.into(),
                steps: st.steps,
                rejected_steps: st.rejected_steps,
                rhs_evaluations: st.rhs_evaluations,
                jacobian_evaluations: st.jacobian_evaluations,
                lu_factorisations: st.lu_factorisations,
                events: st.events,
                command_restarts: end.stats.command_restarts,
                missed_stops_caught: end.stats.missed_stops_caught,
            },
            wall_time_s: end.wall_time_s,
            mass_balance: balance.mass,
            energy_balance: balance.energy,
            combustion,
            cycles,
            converged_injection_duration_s: converged,
            pumped_mass_kg: pumped,
            performance,
            hil: None,
        }
    }
}

impl SummaryBuilder {
    /// The diagnostics of a finished run (see [`Summary::warnings`]).
    fn warnings(
        &self,
        combustion: &[CombustionSummary],
        cycles: Option<&[CycleSummary]>,
        end: &RunEnd,
        pumped_kg: f64,
        supply: Option<&super::supply::SupplySummary>,
    ) -> Vec<String> {
        let mut w = self.scenario_warnings.clone();
        let fired = combustion.len();
        // What a design does is judged on a run that finished.
        let fired = if end.failure.is_none() { fired } else { 0 };
        if self.has_valve && fired > 0 && self.valve_lift_offs == 0 {
            w.push(format!(
                "the combustion valve never lifted in {fired} combustions: the combustion cannot \
                 open it against its latch (combustion.*, combustion_valve.latch_force_n)"
            ));
        }
        if self.has_pump && fired > 0 && pumped_kg == 0.0 {
            w.push(format!(
                "the engine never pumped: no air reached the reservoir in {fired} combustions \
                 (supply.pressure_pa against the stroke's P_p)"
            ));
        }
        if let Some((t, true)) = self.piston_last {
            if self.has_pump && end.failure.is_none() && end.t_reached_s - t > 0.2 * end.t_reached_s
            {
                w.push(format!(
                    "the piston stalled: parked at V_e,max from t = {t:.4} s to the end"
                ));
            }
        }
        if let Some(c) = cycles {
            let done: Vec<&CycleSummary> = c.iter().filter(|c| c.period_s.is_some()).collect();
            if end.failure.is_none() && done.len() >= 3 && done.iter().all(|c| c.recovery.is_some())
            {
                w.push(format!(
                    "every one of {} completed cycles ended on a controller timeout",
                    done.len()
                ));
            }
        }
        if end.failure.is_none() {
            w.extend(health::engine_stopped(combustion));
            if let (Some(s), Some(tracker)) = (supply, self.supply.as_ref()) {
                w.extend(health::reservoir_out_of_band(
                    s,
                    tracker.within_after_start_up(),
                    tracker.lower_edge_pa(),
                ));
            }
            if let (Some(c), Some((lo, hi))) = (cycles, self.injection_bounds_s) {
                w.extend(health::injection_at_bound(c, lo, hi));
            }
        }
        let (m, e) = (end.balance.mass.relative, end.balance.energy.relative);
        if m > MASS_BAR {
            w.push(format!(
                "mass balance not closed: relative residual {m:.1e} (bar {MASS_BAR:e}); tighten simulation.rtol"
            ));
        }
        if e > ENERGY_BAR {
            w.push(format!(
                "first-law balance not closed: relative residual {e:.1e} (bar {ENERGY_BAR:e}); tighten simulation.rtol"
            ));
        }
        w
    }
}

/// The bars above which a balance residual is reported as a warning: round-off for the mass
/// (a linear invariant of the integration), the integration's accuracy for the energy.
pub const MASS_BAR: f64 = 1e-9;
/// See [`MASS_BAR`].
pub const ENERGY_BAR: f64 = 1e-5;

/// The closed-loop controller's injection bounds `(injection_min_s, injection_max_s)` \[s\].
fn injection_bounds_s(s: &Scenario) -> Option<(f64, f64)> {
    use crate::scenario::ControllerType;
    match s.controller_type() {
        ControllerType::Iterative => {
            let c = s.controller_config();
            Some((c.injection_min_s, c.injection_max_s))
        }
        ControllerType::OnDemand => {
            let c = s.pulse_pause_config();
            Some((c.injection_min_s, c.injection_max_s))
        }
        ControllerType::Schedule => None,
    }
}

/// Sections given that the scenario's kind or controller does not read.
///
/// A section is reported only when it holds a value other than its default: a file that flpec
/// wrote (`flpec params`, `fitted.toml`, `best.toml`) lists every section with its defaults, and
/// running it must not warn about what changes nothing.
fn ignored_sections(s: &Scenario) -> Vec<String> {
    use crate::scenario::{ControllerType, Kind};
    let table = s.to_table();
    let defaults = Scenario::default_for(s.kind).to_table();
    let given = |name: &str| {
        s.sections_given.iter().any(|g| g == name) && table.get(name) != defaults.get(name)
    };
    let mut w = Vec::new();
    let mut ignored = |section: &str, why: &str| {
        if given(section) {
            w.push(format!("[{section}] is ignored: {why}"));
        }
    };
    match s.controller_type() {
        ControllerType::Iterative => ignored("schedule", "the iterative controller runs"),
        ControllerType::OnDemand => ignored("schedule", "the on-demand controller runs"),
        ControllerType::Schedule => {}
    }
    match s.kind {
        Kind::Injection => {
            for sec in [
                "combustion_valve",
                "exhaust_valve",
                "piston",
                "pump",
                "faults",
            ] {
                ignored(
                    sec,
                    "kind = \"injection\" assembles the combustion chamber alone",
                );
            }
        }
        Kind::OpenCombustion => {
            for sec in ["exhaust_valve", "piston", "pump"] {
                ignored(
                    sec,
                    "kind = \"open-combustion\" has no expansion chamber or pump",
                );
            }
        }
        Kind::ClosedLoop => {}
    }
    if s.controller_type() == ControllerType::Schedule && given("controller") {
        let only_type = s.controller
            == crate::scenario::ControllerSettings {
                law: s.controller.law,
                ..Default::default()
            };
        if !only_type {
            w.push("[controller] settings are ignored: the open-loop schedule runs".into());
        }
    }
    w
}

impl Observer for SummaryBuilder {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        match event {
            RunEvent::Sample { truth, sensed } => {
                if let Some(s) = self.supply.as_mut() {
                    s.sample(sensed.t_s, truth.pr_pa);
                }
                self.track_peaks(sensed.t_s, truth.pc_pa, truth.xv_m)
            }
            RunEvent::Detected { t_s, event, .. } => {
                use flpec_control::Event;
                if let Some(s) = self.supply.as_mut() {
                    match event {
                        Event::Pause => s.pause(*t_s, true),
                        Event::Resume => s.pause(*t_s, false),
                        _ => {}
                    }
                }
            }
            RunEvent::Spark(s) => self.on_spark(s),
            RunEvent::Plant(e) => self.on_plant(e),
            RunEvent::Cycle(rec) => self.cycles.push(cycle_summary(rec)),
            _ => {}
        }
        Ok(())
    }
}

fn cycle_summary(rec: &CycleRecord) -> CycleSummary {
    CycleSummary {
        index: rec.index,
        t_spark_s: rec.t_spark_s,
        period_s: rec.period_s,
        injection_duration_s: rec.injection_duration_s,
        max_pp_pa: rec.max_pp_pa,
        pe_at_pump_end_pa: rec.pe_at_pump_end_pa,
        pumped: rec.pumped,
        pumped_mass_kg: None,
        next_injection_s: rec.next_injection_s,
        t_end_of_stroke_s: rec.t_end_of_stroke_s,
        recovery: rec.recovery.map(|r| r.as_str().to_string()),
        peak_pc_pa: 0.0,
        misfire: false,
        resparks: rec.resparks,
        sparks: 0,
        energy: None,
    }
}
