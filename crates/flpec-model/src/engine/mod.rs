//! The assembled engine: the parts connected into the three configurations the scenarios
//! need, as one [`flpec_ode::System`].
//!
//! # State
//! Each gas volume is integrated as its conserved pair (mass \[kg\], internal energy \[J\]);
//! pressure and temperature are derived ([`Evaluation`]). Integrating conserved quantities makes
//! the mass balance a linear invariant of the ODE, which every Runge-Kutta and Rosenbrock method
//! keeps to round-off; the equations are (5)-(6) rewritten, not changed. The piston is
//! `(V_e, V_e')`, each valve `(x, x')`, the heat release `(q, q')`, and twelve bookkeeping
//! integrals ([`layout::acc`]) carry the mass and energy crossing each boundary so that any run
//! can close its balances ([`Engine::balance`]).
//!
//! # Modes and events
//! Each moving part is in a [`Contact`] mode; at a stop its position and velocity are frozen.
//! Two event functions per part ([`crate::mechanics::Travel`]) locate lift-off and impact.
//! After the integrator stops at an event, or whenever the run loop changes an input, the run
//! loop calls [`Engine::settle`] (the reset map: modes made consistent with the state, impact
//! velocities zeroed and their kinetic energy booked) and restarts the integrator.
//!
//! # Files
//! `types.rs` (what is assembled, inputs, parts, transitions), `parts.rs` (the table of moving
//! parts), `evaluate.rs` ([`Evaluation`]) and `rates.rs` (the right-hand side), both generic
//! over [`crate::scalar::Scalar`], `jacobian.rs` (the same code on dual numbers), `reset.rs`
//! (spark and settle), `outputs.rs` ([`OutputId`]), `system.rs` (the integrator's trait),
//! `layout.rs` ([`Layout`]), `balance.rs` ([`Balance`]), `ledger.rs` ([`EnergyLedger`]: where
//! the energy went between two instants), `words.rs` (every quantity in plain words, for
//! messages: [`Quantity`]).
//!
//! # Flow directions
//! `mdot_inj` supply -> c, `mdot_1` atmosphere -> c, `mdot_2` c -> e (or c -> atmosphere in the
//! open-chamber test), `mdot_3` e -> atmosphere, `mdot_4` atmosphere -> p, `mdot_5` p ->
//! reservoir; two-way flows (`mdot_2`, `mdot_3`) are negative when they reverse.

mod balance;
mod evaluate;
mod jacobian;
pub mod layout;
mod ledger;
mod outputs;
mod parts;
mod rates;
mod reset;
mod system;
mod types;
pub mod words;

pub use balance::{Balance, EnergyBalance, MassBalance};
pub use evaluate::Evaluation;
pub use layout::Layout;
pub use ledger::EnergyLedger;
pub use outputs::OutputId;
pub use reset::Overshoot;
pub use types::{Configuration, Inputs, Part, Spark, Transition, TransitionKind};
pub use words::{Component, Quantity};

use crate::combustion::HeatRelease;
use crate::flow::FlowLaw;
use crate::gas::{ControlVolume, Gas};
use crate::mechanics::{CombustionValve, Contact, ExhaustValve, LiquidPiston};
use crate::params::PlantParams;
use crate::scalar::Scalar;
use crate::ModelError;
use parts::MovingParts;

/// The assembled plant.
#[derive(Clone, Debug)]
pub struct Engine {
    params: PlantParams,
    configuration: Configuration,
    layout: Layout,
    inputs: Inputs,
    /// The moving parts present, their state indices, stops and modes.
    parts: MovingParts,
    /// `E_c` of the current combustion \[J\] (0 before the first spark).
    charge_energy_j: f64,
    /// `m_c(t_s)` \[kg\] of the current combustion (0 before the first spark).
    chamber_mass_at_spark_kg: f64,
    /// Supply mass integral at the previous spark \[kg\].
    injected_at_last_spark_kg: f64,
    // Derived constants.
    gas_c: ControlVolume,
    gas_e: ControlVolume,
    gas_p: ControlVolume,
    /// The finite reservoir's air.
    gas_r: ControlVolume,
    air: Gas,
    mixture: Gas,
    law_c: FlowLaw,
    law_e: FlowLaw,
    law_p: FlowLaw,
    law_air: FlowLaw,
    law_supply: FlowLaw,
    heat: HeatRelease,
    combustion_valve: CombustionValve,
    exhaust_valve: ExhaustValve,
    piston: LiquidPiston,
    /// Bit `k`: load `k` open (switched loads).
    loads_open: u64,
    /// Each profile load's demanded flow \[kg/s\].
    load_demands: Vec<f64>,
    /// A demanded flow out of the reservoir set from outside (an FMU's `load_mdot_kg_per_s`)
    /// \[kg/s\], `>= 0`.
    external_demand_kg_per_s: f64,
    outputs: Vec<OutputId>,
    output_names: Vec<&'static str>,
}

impl Engine {
    /// Assemble `configuration` from validated `params`.
    pub fn new(params: PlantParams, configuration: Configuration) -> Result<Engine, ModelError> {
        params.validate()?;
        let r = params.gas.r_j_per_kg_k;
        let gas = |gamma| Gas {
            gamma,
            r_j_per_kg_k: r,
        };
        let band = params.flow.regularisation_band;
        let (gc, ge, gp) = (
            gas(params.gas.gamma_c),
            gas(params.gas.gamma_e),
            gas(params.gas.gamma_p),
        );
        let air = gas(params.gas.gamma_atmosphere);
        let mixture = gas(params.gas.gamma_supply);
        let layout = Layout::with_reservoir(configuration, params.reservoir.is_finite());
        let combustion_valve = CombustionValve {
            params: params.combustion_valve.clone(),
        };
        let exhaust_valve = ExhaustValve {
            params: params.exhaust_valve.clone(),
        };
        let piston = LiquidPiston {
            params: params.piston.clone(),
        };
        let parts = MovingParts::new(&layout, &combustion_valve, &piston, &exhaust_valve);
        let mut outputs: Vec<OutputId> = OutputId::of(configuration).collect();
        if layout.reservoir.is_some() {
            outputs.extend(OutputId::RESERVOIR);
        }
        let n_loads = params.loads.len();
        Ok(Engine {
            gas_c: ControlVolume { gas: gc },
            gas_e: ControlVolume { gas: ge },
            gas_p: ControlVolume { gas: gp },
            gas_r: ControlVolume { gas: air },
            air,
            mixture,
            law_c: FlowLaw::new(gc, band),
            law_e: FlowLaw::new(ge, band),
            law_p: FlowLaw::new(gp, band),
            law_air: FlowLaw::new(air, band),
            law_supply: FlowLaw::new(mixture, band),
            heat: HeatRelease {
                heating_value_j_per_kg: params.combustion.heating_value_j_per_kg,
                k_per_s: params.combustion.k_per_s,
                a_k: params.combustion.a_k,
                damping_ratio: params.combustion.damping_ratio,
            },
            combustion_valve,
            exhaust_valve,
            piston,
            params,
            configuration,
            layout,
            inputs: Inputs::default(),
            parts,
            charge_energy_j: 0.0,
            chamber_mass_at_spark_kg: 0.0,
            injected_at_last_spark_kg: 0.0,
            loads_open: 0,
            load_demands: vec![0.0; n_loads],
            external_demand_kg_per_s: 0.0,
            output_names: outputs.iter().map(|o| o.name()).collect(),
            outputs,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }
    /// The configuration.
    pub fn configuration(&self) -> Configuration {
        self.configuration
    }
    /// The state layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// Event function `i` in plain words: the stop of the part it locates (`None` past the
    /// last; names: [`flpec_ode::System::event_name`]).
    pub fn event_quantity(&self, i: usize) -> Option<Quantity> {
        use words::component::*;
        let (p, upper) = self.parts.event(i)?;
        Some(match (p.part, upper) {
            (Part::CombustionValve, false) => Quantity::of(COMBUSTION_VALVE, "seat (x_v = 0)"),
            (Part::CombustionValve, true) => {
                Quantity::of(COMBUSTION_VALVE, "lift stop (x_v = max_lift_m)")
            }
            (Part::Piston, false) => Quantity::of(PISTON, "lower stop (V_e = min_volume_m3)"),
            (Part::Piston, true) => Quantity::of(PISTON, "upper stop (V_e = max_volume_m3)"),
            (Part::ExhaustValve, false) => Quantity::of(EXHAUST_VALVE, "seat (x_ev = 0)"),
            (Part::ExhaustValve, true) => {
                Quantity::of(EXHAUST_VALVE, "lift stop (x_ev = max_lift_m)")
            }
        })
    }
    /// The actuator inputs now held.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }
    /// Whether the reservoir is finite (has a state).
    pub fn has_reservoir(&self) -> bool {
        self.layout.reservoir.is_some()
    }
    /// The demanded flow of each profile load now held \[kg/s\] (0 for other loads).
    pub fn load_demands(&self) -> &[f64] {
        &self.load_demands
    }
    /// Hold the loads' inputs: `open` (bit `k` = load `k` open; only switched loads read it)
    /// and each profile load's demanded flow \[kg/s\]. As [`Engine::set_inputs`], the caller
    /// must then settle and restart the integrator.
    pub fn set_loads(&mut self, open: u64, demands: &[f64]) {
        self.loads_open = open;
        self.load_demands.clear();
        self.load_demands.extend_from_slice(demands);
        self.load_demands.resize(self.params.loads.len(), 0.0);
    }
    /// Which loads are held open (bit `k` = load `k`).
    pub fn loads_open(&self) -> u64 {
        self.loads_open
    }
    /// The external demand now held \[kg/s\] (0 unless [`Engine::set_external_demand`]).
    pub fn external_demand_kg_per_s(&self) -> f64 {
        self.external_demand_kg_per_s
    }
    /// Hold a demanded flow out of the finite reservoir set from outside \[kg/s\] (an
    /// importer's model of what draws air, e.g. an FMU input): drawn as a profile load's demand
    /// is, through a regulator whose outlet is the atmosphere (delivered in full while
    /// `P_r > P_atm (1 + flow.regularisation_band)`, not at all at or below `P_atm`), and
    /// counted with the loads (`mdot_load`, `mdot_demand`, the ledgers' load, demanded and unmet
    /// masses), so the mass and first-law balances close with it. Without a finite reservoir
    /// it draws nothing. `mdot` must be finite and `>= 0` (the caller checks). As
    /// [`Engine::set_inputs`], the caller must then settle and restart the integrator.
    pub fn set_external_demand(&mut self, mdot_kg_per_s: f64) {
        self.external_demand_kg_per_s = mdot_kg_per_s;
    }
    /// Set the actuator inputs. The caller must then call [`Engine::settle`] and restart the
    /// integrator, since the right-hand side changed.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        self.inputs = inputs;
    }
    /// Mode of a part (a part the configuration lacks reports its initial mode,
    /// [`Part::initial_contact`]).
    pub fn contact(&self, part: Part) -> Contact {
        self.parts.contact(part)
    }
    /// `E_c` of the combustion under way \[J\] (0 before the first spark).
    pub fn charge_energy_j(&self) -> f64 {
        self.charge_energy_j
    }

    /// The initial state of paper 4.2: every volume at `P_atm`, `T_atm`; the piston at rest at
    /// `V_e,rlx`; valves shut; `q = 0`; bookkeeping at zero. Resets the modes accordingly.
    pub fn initial_state(&mut self) -> Vec<f64> {
        let l = &self.layout;
        let mut y = vec![0.0; l.dimension];
        let (pa, ta) = (
            self.params.ambient.pressure_pa,
            self.params.ambient.temperature_k,
        );
        let fill = |y: &mut Vec<f64>, i: usize, cv: &ControlVolume, v: f64| {
            let m = cv.mass_kg(pa, v, ta);
            y[i] = m;
            y[i + 1] = cv.internal_energy_j(m, ta);
        };
        fill(
            &mut y,
            l.c,
            &self.gas_c,
            self.params.combustion_chamber.volume_m3,
        );
        let ve = self.params.piston.relaxed_volume_m3;
        if let Some(i) = l.e {
            fill(&mut y, i, &self.gas_e, ve);
        }
        if let Some(i) = l.p {
            fill(&mut y, i, &self.gas_p, self.pump_volume_m3(ve));
        }
        if let Some(i) = l.piston {
            y[i] = ve;
        }
        if let Some(i) = l.reservoir {
            let r = &self.params.reservoir;
            let m = self
                .gas_r
                .mass_kg(r.initial_pressure_pa, r.volume_m3, r.initial_temperature_k);
            y[i] = m;
            y[i + 1] = self.gas_r.internal_energy_j(m, r.initial_temperature_k);
        }
        self.parts.reset_modes();
        self.charge_energy_j = 0.0;
        self.chamber_mass_at_spark_kg = 0.0;
        self.injected_at_last_spark_kg = 0.0;
        y
    }

    /// `V_p = V_p,dead + V_e,max - V_e` \[m^3\].
    pub fn pump_volume_m3<S: Scalar>(&self, ve_m3: S) -> S {
        S::constant(self.params.pump.dead_volume_m3 + self.params.piston.max_volume_m3) - ve_m3
    }
}
