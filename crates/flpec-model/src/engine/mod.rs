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
//! # Flow directions
//! `mdot_inj` supply -> c, `mdot_1` atmosphere -> c, `mdot_2` c -> e (or c -> atmosphere in the
//! open-chamber test), `mdot_3` e -> atmosphere, `mdot_4` atmosphere -> p, `mdot_5` p ->
//! reservoir; two-way flows (`mdot_2`, `mdot_3`) are negative when they reverse.

mod balance;
mod jacobian;
pub mod layout;

pub use balance::{Balance, EnergyBalance, MassBalance};
pub use layout::Layout;

use flpec_ode::{Direction, NonPhysical, System};

use crate::combustion::HeatRelease;
use crate::flow::{CheckValve, FlowLaw};
use crate::gas::{ControlVolume, Gas};
use crate::mechanics::{CombustionValve, Contact, Crossed, ExhaustValve, LiquidPiston, Settled};
use crate::params::{ChargeBasis, PlantParams};
use crate::ModelError;
use layout::acc;

/// Which parts of the device are assembled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Configuration {
    /// The combustion chamber alone, its valve held shut (the injection test, figure 5).
    Chamber,
    /// The chamber venting through the combustion valve to the atmosphere (figure 6).
    OpenChamber,
    /// The whole device (figure 8).
    Device,
}

/// Actuator inputs, held constant between integration segments by the run loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Inputs {
    /// The injector is open.
    pub injector_open: bool,
    /// The exhaust solenoid is energised.
    pub exhaust_solenoid_on: bool,
    /// The combustion valve is held on its seat whatever the pressures.
    pub combustion_valve_held_shut: bool,
}

/// The moving parts, in the order of their event functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// The combustion valve.
    CombustionValve,
    /// The liquid piston.
    Piston,
    /// The exhaust valve.
    ExhaustValve,
}

impl Part {
    /// Name used in event logs.
    pub fn name(self) -> &'static str {
        match self {
            Part::CombustionValve => "combustion_valve",
            Part::Piston => "piston",
            Part::ExhaustValve => "exhaust_valve",
        }
    }
}

/// A discrete change of a part's mode, reported by [`Engine::settle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Which part.
    pub part: Part,
    /// Mode before.
    pub from: Contact,
    /// Mode after.
    pub to: Contact,
    /// Velocity before an inelastic impact (position unit per second), if one happened.
    pub impact_velocity: Option<f64>,
    /// Kinetic energy lost in that impact \[J\].
    pub impact_loss_j: f64,
}

impl Transition {
    /// A short label for event logs: `lift_off`, `seat`, `stop`, `leave_stop`, `impact`.
    pub fn label(&self) -> &'static str {
        match (self.from, self.to) {
            (Contact::Lower, Contact::Free) => "lift_off",
            (Contact::Upper, Contact::Free) => "leave_stop",
            (_, Contact::Lower) => "seat",
            (_, Contact::Upper) => "stop",
            _ => "impact",
        }
    }
}

/// What a spark started.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spark {
    /// Spark time \[s\].
    pub t_s: f64,
    /// Charge mass the energy was computed from \[kg\].
    pub charge_kg: f64,
    /// `E_c` \[J\].
    pub charge_energy_j: f64,
    /// `m_c(t_s)` \[kg\].
    pub chamber_mass_kg: f64,
}

/// Every derived quantity at one state: pressures, temperatures, flows, forces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Evaluation {
    /// `P_c` \[Pa\].
    pub pc_pa: f64,
    /// `T_c` \[K\].
    pub tc_k: f64,
    /// `P_e` \[Pa\] (the atmosphere without an expansion chamber).
    pub pe_pa: f64,
    /// `T_e` \[K\].
    pub te_k: f64,
    /// `P_p` \[Pa\] (the atmosphere without a pump).
    pub pp_pa: f64,
    /// `T_p` \[K\].
    pub tp_k: f64,
    /// `V_e` \[m^3\].
    pub ve_m3: f64,
    /// `V_e'` \[m^3/s\] (zero at a stop).
    pub ve_rate_m3_per_s: f64,
    /// `V_p` \[m^3\].
    pub vp_m3: f64,
    /// Combustion valve lift \[m\] and velocity \[m/s\].
    pub xv_m: f64,
    /// Combustion valve velocity \[m/s\].
    pub xv_rate_m_per_s: f64,
    /// Exhaust valve lift \[m\].
    pub xev_m: f64,
    /// Exhaust valve velocity \[m/s\].
    pub xev_rate_m_per_s: f64,
    /// Heat potential `q` \[J\].
    pub q_j: f64,
    /// `q'` \[W\].
    pub q_rate_w: f64,
    /// Heat released into c, `Qdot_c` \[W\].
    pub qdot_c_w: f64,
    /// Mass flows \[kg/s\], in the directions of the module docs.
    pub mdot_inj: f64,
    /// `mdot_1` \[kg/s\].
    pub mdot_1: f64,
    /// `mdot_2` \[kg/s\].
    pub mdot_2: f64,
    /// `mdot_3` \[kg/s\].
    pub mdot_3: f64,
    /// `mdot_4` \[kg/s\].
    pub mdot_4: f64,
    /// `mdot_5` \[kg/s\].
    pub mdot_5: f64,
    /// Enthalpy flow with `mdot_2` \[W\].
    pub hdot_2_w: f64,
    /// Enthalpy flow with `mdot_3` \[W\].
    pub hdot_3_w: f64,
    /// Net opening force on the combustion valve \[N\].
    pub combustion_valve_force_n: f64,
    /// Net opening force on the exhaust valve \[N\].
    pub exhaust_valve_force_n: f64,
    /// Net force of (23) on the piston \[N m^2\].
    pub piston_force: f64,
}

/// The assembled plant.
#[derive(Clone, Debug)]
pub struct Engine {
    params: PlantParams,
    configuration: Configuration,
    layout: Layout,
    inputs: Inputs,
    combustion_valve_contact: Contact,
    piston_contact: Contact,
    exhaust_valve_contact: Contact,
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
    events: Vec<(Part, usize)>,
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
        let layout = Layout::new(configuration);
        let mut events = Vec::new();
        if layout.combustion_valve.is_some() {
            events.extend([(Part::CombustionValve, 0), (Part::CombustionValve, 1)]);
        }
        if layout.piston.is_some() {
            events.extend([(Part::Piston, 0), (Part::Piston, 1)]);
        }
        if layout.exhaust_valve.is_some() {
            events.extend([(Part::ExhaustValve, 0), (Part::ExhaustValve, 1)]);
        }
        let mut output_names = vec!["pc_pa", "tc_k"];
        if configuration == Configuration::Device {
            output_names.extend(["pe_pa", "te_k", "pp_pa", "tp_k", "ve_m3", "ve_dot_m3_per_s"]);
        }
        if configuration != Configuration::Chamber {
            output_names.push("xv_m");
        }
        if configuration == Configuration::Device {
            output_names.push("xev_m");
        }
        output_names.extend([
            "q_j",
            "qdot_w",
            "heat_released_j",
            "mdot_inj_kg_per_s",
            "mdot_1_kg_per_s",
        ]);
        if configuration != Configuration::Chamber {
            output_names.push("mdot_2_kg_per_s");
        }
        if configuration == Configuration::Device {
            output_names.extend(["mdot_3_kg_per_s", "mdot_4_kg_per_s", "mdot_5_kg_per_s"]);
        }
        Ok(Engine {
            gas_c: ControlVolume { gas: gc },
            gas_e: ControlVolume { gas: ge },
            gas_p: ControlVolume { gas: gp },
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
            combustion_valve: CombustionValve {
                params: params.combustion_valve.clone(),
            },
            exhaust_valve: ExhaustValve {
                params: params.exhaust_valve.clone(),
            },
            piston: LiquidPiston {
                params: params.piston.clone(),
            },
            params,
            configuration,
            layout,
            inputs: Inputs::default(),
            combustion_valve_contact: Contact::Lower,
            piston_contact: Contact::Free,
            exhaust_valve_contact: Contact::Lower,
            charge_energy_j: 0.0,
            chamber_mass_at_spark_kg: 0.0,
            injected_at_last_spark_kg: 0.0,
            events,
            output_names,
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
    /// The actuator inputs now held.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }
    /// Mode of a part.
    pub fn contact(&self, part: Part) -> Contact {
        match part {
            Part::CombustionValve => self.combustion_valve_contact,
            Part::Piston => self.piston_contact,
            Part::ExhaustValve => self.exhaust_valve_contact,
        }
    }
    /// Kinetic energy lost in inelastic impacts up to state `y` \[J\].
    pub fn impact_losses_j(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::IMPACT_LOSSES]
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
        self.combustion_valve_contact = Contact::Lower;
        self.exhaust_valve_contact = Contact::Lower;
        self.piston_contact = Contact::Free;
        self.charge_energy_j = 0.0;
        self.chamber_mass_at_spark_kg = 0.0;
        self.injected_at_last_spark_kg = 0.0;
        y
    }

    /// `V_p = V_p,dead + V_e,max - V_e` \[m^3\].
    pub fn pump_volume_m3(&self, ve_m3: f64) -> f64 {
        self.params.pump.dead_volume_m3 + self.params.piston.max_volume_m3 - ve_m3
    }

    /// Every derived quantity at state `y`; `Err` for a state outside the model's domain.
    pub fn evaluate(&self, y: &[f64]) -> Result<Evaluation, NonPhysical> {
        let l = &self.layout;
        let prm = &self.params;
        let (patm, tatm) = (prm.ambient.pressure_pa, prm.ambient.temperature_k);
        let (ps, ts) = (prm.supply.pressure_pa, prm.supply.temperature_k);
        let mut ev = Evaluation {
            pe_pa: patm,
            te_k: tatm,
            pp_pa: patm,
            tp_k: tatm,
            ..Default::default()
        };

        let gas_state = |cv: &ControlVolume, i: usize, v: f64, what: &'static str| {
            let (m, u) = (y[i], y[i + 1]);
            if !(m > 0.0 && u > 0.0 && v > 0.0) {
                return Err(NonPhysical {
                    what,
                    value: m.min(u).min(v),
                });
            }
            Ok((cv.pressure_pa(u, v), cv.temperature_k(m, u)))
        };
        (ev.pc_pa, ev.tc_k) = gas_state(
            &self.gas_c,
            l.c,
            prm.combustion_chamber.volume_m3,
            "combustion chamber mass, energy <= 0",
        )?;
        if let Some(i) = l.piston {
            ev.ve_m3 = y[i];
            ev.ve_rate_m3_per_s = if self.piston_contact == Contact::Free {
                y[i + 1]
            } else {
                0.0
            };
            ev.vp_m3 = self.pump_volume_m3(ev.ve_m3);
        }
        if let Some(i) = l.e {
            (ev.pe_pa, ev.te_k) = gas_state(
                &self.gas_e,
                i,
                ev.ve_m3,
                "expansion chamber mass, energy, volume <= 0",
            )?;
        }
        if let Some(i) = l.p {
            (ev.pp_pa, ev.tp_k) = gas_state(
                &self.gas_p,
                i,
                ev.vp_m3,
                "pump chamber mass, energy, volume <= 0",
            )?;
        }
        ev.q_j = y[l.q];
        ev.q_rate_w = y[l.q + 1];

        // Flows.
        if self.inputs.injector_open {
            ev.mdot_inj =
                self.law_supply
                    .mass_flow_kg_per_s(prm.injector.cd_area_m2, ps, ts, ev.pc_pa);
        }
        ev.mdot_1 =
            self.law_air
                .mass_flow_kg_per_s(prm.breathe_in.cd_area_m2, patm, tatm, ev.pc_pa);
        if let Some(i) = l.combustion_valve {
            ev.xv_m = y[i];
            ev.xv_rate_m_per_s = if self.combustion_valve_contact == Contact::Free {
                y[i + 1]
            } else {
                0.0
            };
            let area = prm.combustion_valve.cd * self.combustion_valve.flow_area_m2(ev.xv_m);
            // Downstream of the valve: chamber e, or the atmosphere in the open test.
            let (law_down, cp_down) = if l.e.is_some() {
                (&self.law_e, self.gas_e.gas.cp_j_per_kg_k())
            } else {
                (&self.law_air, self.air.cp_j_per_kg_k())
            };
            ev.mdot_2 = self.law_c.two_way_kg_per_s(
                law_down,
                area,
                (ev.pc_pa, ev.tc_k),
                (ev.pe_pa, ev.te_k),
            );
            ev.hdot_2_w = if ev.mdot_2 >= 0.0 {
                ev.mdot_2 * self.gas_c.gas.cp_j_per_kg_k() * ev.tc_k
            } else {
                ev.mdot_2 * cp_down * ev.te_k
            };
            ev.combustion_valve_force_n = self
                .combustion_valve
                .net_force_n(ev.xv_m, ev.pc_pa, ev.pe_pa);
        }
        if let Some(i) = l.exhaust_valve {
            ev.xev_m = y[i];
            ev.xev_rate_m_per_s = if self.exhaust_valve_contact == Contact::Free {
                y[i + 1]
            } else {
                0.0
            };
            let area = prm.exhaust_valve.cd * self.exhaust_valve.flow_area_m2(ev.xev_m);
            ev.mdot_3 =
                self.law_e
                    .two_way_kg_per_s(&self.law_air, area, (ev.pe_pa, ev.te_k), (patm, tatm));
            ev.hdot_3_w = if ev.mdot_3 >= 0.0 {
                ev.mdot_3 * self.gas_e.gas.cp_j_per_kg_k() * ev.te_k
            } else {
                ev.mdot_3 * self.air.cp_j_per_kg_k() * tatm
            };
            ev.exhaust_valve_force_n = self.exhaust_valve.net_force_n(
                ev.xev_m,
                ev.xev_rate_m_per_s,
                ev.pe_pa,
                patm,
                self.inputs.exhaust_solenoid_on,
            );
        }
        if l.p.is_some() {
            let check = |cd_area_m2| CheckValve {
                cd_area_m2,
                cracking_pa: prm.pump.cracking_pa,
            };
            ev.mdot_4 = check(prm.pump.inlet_cd_area_m2).mass_flow_kg_per_s(
                &self.law_air,
                patm,
                tatm,
                ev.pp_pa,
            );
            ev.mdot_5 = check(prm.pump.outlet_cd_area_m2).mass_flow_kg_per_s(
                &self.law_p,
                ev.pp_pa,
                ev.tp_k,
                ps,
            );
        }
        if l.piston.is_some() {
            ev.piston_force =
                self.piston
                    .net_force(ev.ve_m3, ev.ve_rate_m3_per_s, ev.pe_pa, ev.pp_pa);
        }
        ev.qdot_c_w =
            HeatRelease::released_heat_rate_w(ev.q_rate_w, y[l.c], self.chamber_mass_at_spark_kg);
        Ok(ev)
    }

    /// The right-hand side from an evaluation (the body of [`System::derivatives`]).
    fn rates(&self, ev: &Evaluation, dydt: &mut [f64]) {
        let l = &self.layout;
        let prm = &self.params;
        let tatm = prm.ambient.temperature_k;
        let h_supply = self.mixture.enthalpy_j_per_kg(prm.supply.temperature_k);
        let h_air = self.air.enthalpy_j_per_kg(tatm);
        dydt.fill(0.0);
        dydt[l.c] = ev.mdot_inj + ev.mdot_1 - ev.mdot_2;
        dydt[l.c + 1] = ev.mdot_inj * h_supply + ev.mdot_1 * h_air - ev.hdot_2_w + ev.qdot_c_w;
        dydt[l.q] = ev.q_rate_w;
        dydt[l.q + 1] = if self.charge_energy_j > 0.0 {
            self.heat
                .heat_acceleration(ev.q_j, ev.q_rate_w, self.charge_energy_j, ev.tc_k)
        } else {
            0.0
        };
        let a = l.accumulators;
        dydt[a + acc::SUPPLY_MASS] = ev.mdot_inj;
        dydt[a + acc::SUPPLY_ENTHALPY] = ev.mdot_inj * h_supply;
        dydt[a + acc::ATMOSPHERE_MASS] = ev.mdot_1;
        dydt[a + acc::ATMOSPHERE_ENTHALPY] = ev.mdot_1 * h_air;
        dydt[a + acc::HEAT_RELEASED] = ev.qdot_c_w;
        if let Some(i) = l.combustion_valve {
            if self.combustion_valve_contact == Contact::Free {
                dydt[i] = ev.xv_rate_m_per_s;
                dydt[i + 1] = ev.combustion_valve_force_n / prm.combustion_valve.mass_kg;
            }
            dydt[a + acc::VALVE_PRESSURE_WORK] +=
                self.combustion_valve.pressure_force_n(ev.pc_pa, ev.pe_pa) * ev.xv_rate_m_per_s;
            dydt[a + acc::ACTUATOR_WORK] -= prm.combustion_valve.em_force_n * ev.xv_rate_m_per_s;
            if l.e.is_none() {
                dydt[a + acc::ATMOSPHERE_MASS] -= ev.mdot_2;
                dydt[a + acc::ATMOSPHERE_ENTHALPY] -= ev.hdot_2_w;
            }
        }
        if let (Some(e), Some(p), Some(pi), Some(x)) = (l.e, l.p, l.piston, l.exhaust_valve) {
            dydt[e] = ev.mdot_2 - ev.mdot_3;
            dydt[e + 1] = ev.hdot_2_w - ev.hdot_3_w - ev.pe_pa * ev.ve_rate_m3_per_s;
            let h5 = ev.mdot_5 * self.gas_p.gas.cp_j_per_kg_k() * ev.tp_k;
            dydt[p] = ev.mdot_4 - ev.mdot_5;
            dydt[p + 1] = ev.mdot_4 * h_air - h5 + ev.pp_pa * ev.ve_rate_m3_per_s;
            if self.piston_contact == Contact::Free {
                dydt[pi] = ev.ve_rate_m3_per_s;
                dydt[pi + 1] = ev.piston_force / prm.piston.mass_kg;
            }
            if self.exhaust_valve_contact == Contact::Free {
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
            dydt[a + acc::ACTUATOR_WORK] += self
                .exhaust_valve
                .solenoid_force_n(self.inputs.exhaust_solenoid_on)
                * ev.xev_rate_m_per_s;
        }
    }

    /// Set the actuator inputs. The caller must then call [`Engine::settle`] and restart the
    /// integrator, since the right-hand side changed.
    pub fn set_inputs(&mut self, inputs: Inputs) {
        self.inputs = inputs;
    }

    /// A spark at `t_s`: compute `E_c` from the charge basis, reset `q = q' = 0`, and remember
    /// `m_c(t_s)`. The caller restarts the integrator.
    pub fn spark(&mut self, t_s: f64, y: &mut [f64]) -> Spark {
        let l = &self.layout;
        let injected = y[l.accumulators + acc::SUPPLY_MASS];
        let chamber_mass_kg = y[l.c];
        let charge_kg = match self.params.combustion.charge_basis {
            ChargeBasis::ChamberMass => chamber_mass_kg,
            ChargeBasis::InjectedMass => injected - self.injected_at_last_spark_kg,
        };
        self.injected_at_last_spark_kg = injected;
        self.charge_energy_j = self.heat.charge_energy_j(charge_kg);
        self.chamber_mass_at_spark_kg = chamber_mass_kg;
        y[l.q] = 0.0;
        y[l.q + 1] = 0.0;
        Spark {
            t_s,
            charge_kg,
            charge_energy_j: self.charge_energy_j,
            chamber_mass_kg,
        }
    }

    /// The reset map after a change of inputs (no event located): make every part's mode
    /// consistent with state `y` (lift off a stop when the net force points away, stop
    /// inelastically at a stop that is reached), editing `y` and booking impact losses.
    /// Returns the transitions (at most one per part).
    pub fn settle(&mut self, y: &mut [f64]) -> Result<Vec<Transition>, NonPhysical> {
        self.settle_after_events(y, &[])
    }

    /// The reset map at a located event: as [`Engine::settle`], with `fired` the indices of the
    /// event functions whose crossing the integrator located here
    /// ([`flpec_ode::Solver::located_events`]). A located crossing is taken as having happened
    /// even where the root finder landed exactly on zero.
    pub fn settle_after_events(
        &mut self,
        y: &mut [f64],
        fired: &[usize],
    ) -> Result<Vec<Transition>, NonPhysical> {
        let mut out = Vec::new();
        for part in [Part::CombustionValve, Part::Piston, Part::ExhaustValve] {
            let Some(i) = self.index_of(part) else {
                continue;
            };
            let ev = self.evaluate(y)?;
            let (travel, force, mass) = match part {
                Part::CombustionValve => {
                    let f = if self.inputs.combustion_valve_held_shut {
                        f64::NEG_INFINITY
                    } else {
                        ev.combustion_valve_force_n
                    };
                    (
                        self.combustion_valve.travel(),
                        f,
                        self.params.combustion_valve.mass_kg,
                    )
                }
                Part::Piston => (
                    self.piston.travel(),
                    ev.piston_force,
                    self.params.piston.mass_kg / self.params.piston.area_m2.powi(2),
                ),
                Part::ExhaustValve => (
                    self.exhaust_valve.travel(),
                    ev.exhaust_valve_force_n,
                    self.params.exhaust_valve.mass_kg,
                ),
            };
            let from = self.contact(part);
            let crossed = Crossed {
                lower: fired
                    .iter()
                    .any(|&k| self.events.get(k) == Some(&(part, 0))),
                upper: fired
                    .iter()
                    .any(|&k| self.events.get(k) == Some(&(part, 1))),
            };
            let s: Settled = travel.settle(from, y[i], y[i + 1], force, crossed);
            y[i] = s.position;
            y[i + 1] = s.velocity;
            self.set_contact(part, s.contact);
            let impact_loss_j = s.impact_velocity.map_or(0.0, |v| 0.5 * mass * v * v);
            y[self.layout.accumulators + acc::IMPACT_LOSSES] += impact_loss_j;
            if s.contact != from || s.impact_velocity.is_some() {
                out.push(Transition {
                    part,
                    from,
                    to: s.contact,
                    impact_velocity: s.impact_velocity,
                    impact_loss_j,
                });
            }
        }
        Ok(out)
    }

    fn index_of(&self, part: Part) -> Option<usize> {
        match part {
            Part::CombustionValve => self.layout.combustion_valve,
            Part::Piston => self.layout.piston,
            Part::ExhaustValve => self.layout.exhaust_valve,
        }
    }

    fn set_contact(&mut self, part: Part, c: Contact) {
        match part {
            Part::CombustionValve => self.combustion_valve_contact = c,
            Part::Piston => self.piston_contact = c,
            Part::ExhaustValve => self.exhaust_valve_contact = c,
        }
    }

    /// The pressures a sensor would see: `(P_c, P_e, P_p)` \[Pa\], exact (noise is added by the
    /// caller). Without an expansion or pump chamber, `P_atm` stands in.
    pub fn sensed_pressures(&self, y: &[f64]) -> Result<(f64, f64, f64), NonPhysical> {
        let ev = self.evaluate(y)?;
        Ok((ev.pc_pa, ev.pe_pa, ev.pp_pa))
    }

    /// Names (with units) of the quantities [`Engine::outputs`] writes, for this configuration.
    pub fn output_names(&self) -> &[&'static str] {
        &self.output_names
    }

    /// The quantities named by [`Engine::output_names`] at state `y`, into `out`.
    pub fn outputs(&self, y: &[f64], out: &mut Vec<f64>) -> Result<(), NonPhysical> {
        let ev = self.evaluate(y)?;
        out.clear();
        let heat = y[self.layout.accumulators + acc::HEAT_RELEASED];
        out.extend(
            self.output_names
                .iter()
                .map(|name| output_value(name, &ev, heat)),
        );
        Ok(())
    }

    /// Mass delivered to the reservoir so far \[kg\].
    pub fn reservoir_mass_out_kg(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::RESERVOIR_MASS]
    }

    /// Heat released so far \[J\].
    pub fn heat_released_j(&self, y: &[f64]) -> f64 {
        y[self.layout.accumulators + acc::HEAT_RELEASED]
    }

    /// Mass held in the gas volumes \[kg\].
    pub fn mass_held_kg(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        y[l.c] + l.e.map_or(0.0, |i| y[i]) + l.p.map_or(0.0, |i| y[i])
    }

    /// Energy stored \[J\]: internal energy of the gases, kinetic and spring energy of the
    /// piston, kinetic and potential (latch, spring) energy of the valves.
    pub fn stored_energy_j(&self, y: &[f64]) -> f64 {
        let l = &self.layout;
        let mut e = y[l.c + 1] + l.e.map_or(0.0, |i| y[i + 1]) + l.p.map_or(0.0, |i| y[i + 1]);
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

/// The value of output `name` (one of [`Engine::output_names`]).
fn output_value(name: &str, ev: &Evaluation, heat_released_j: f64) -> f64 {
    // Names are compared by their first bytes: a handful of comparisons per value.
    match name {
        "pc_pa" => ev.pc_pa,
        "tc_k" => ev.tc_k,
        "pe_pa" => ev.pe_pa,
        "te_k" => ev.te_k,
        "pp_pa" => ev.pp_pa,
        "tp_k" => ev.tp_k,
        "ve_m3" => ev.ve_m3,
        "ve_dot_m3_per_s" => ev.ve_rate_m3_per_s,
        "xv_m" => ev.xv_m,
        "xev_m" => ev.xev_m,
        "q_j" => ev.q_j,
        "qdot_w" => ev.qdot_c_w,
        "heat_released_j" => heat_released_j,
        "mdot_inj_kg_per_s" => ev.mdot_inj,
        "mdot_1_kg_per_s" => ev.mdot_1,
        "mdot_2_kg_per_s" => ev.mdot_2,
        "mdot_3_kg_per_s" => ev.mdot_3,
        "mdot_4_kg_per_s" => ev.mdot_4,
        _ => ev.mdot_5,
    }
}

impl System for Engine {
    fn dimension(&self) -> usize {
        self.layout.dimension
    }

    fn state_name(&self, i: usize) -> &str {
        self.layout.names.get(i).copied().unwrap_or("?")
    }

    fn is_autonomous(&self) -> bool {
        true // inputs change only between integration segments
    }

    fn is_quadrature(&self, i: usize) -> bool {
        i >= self.layout.accumulators
    }

    fn absolute_tolerance_scale(&self, i: usize) -> f64 {
        self.layout.scales.get(i).copied().unwrap_or(1.0)
    }

    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        let ev = self.evaluate(y)?;
        self.rates(&ev, dydt);
        Ok(())
    }

    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        match self.jacobian_row_major(y, jac) {
            Ok(true) => Some(Ok(())),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    }

    fn event_count(&self) -> usize {
        self.events.len()
    }

    fn event_name(&self, i: usize) -> &str {
        match self.events.get(i) {
            Some((Part::CombustionValve, 0)) => "combustion_valve_lower",
            Some((Part::CombustionValve, _)) => "combustion_valve_upper",
            Some((Part::Piston, 0)) => "piston_lower",
            Some((Part::Piston, _)) => "piston_upper",
            Some((Part::ExhaustValve, 0)) => "exhaust_valve_lower",
            Some((Part::ExhaustValve, _)) => "exhaust_valve_upper",
            None => "?",
        }
    }

    fn event_direction(&self, i: usize) -> Direction {
        match self.events.get(i) {
            Some((_, 0)) => Direction::Falling,
            _ => Direction::Rising,
        }
    }

    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        // A state outside the domain cannot be evaluated: a part at a stop is then reported as
        // held there (no crossing); a moving part's functions need only its position.
        let ev = self.evaluate(y).ok();
        let mut k = 0;
        for part in [Part::CombustionValve, Part::Piston, Part::ExhaustValve] {
            let Some(i) = self.index_of(part) else {
                continue;
            };
            let holding = if self.contact(part) == Contact::Upper {
                1.0
            } else {
                -1.0
            };
            let (travel, force) = match (part, &ev) {
                (Part::CombustionValve, _) if self.inputs.combustion_valve_held_shut => {
                    (self.combustion_valve.travel(), -1.0)
                }
                (Part::CombustionValve, Some(ev)) => {
                    (self.combustion_valve.travel(), ev.combustion_valve_force_n)
                }
                (Part::CombustionValve, None) => (self.combustion_valve.travel(), holding),
                (Part::Piston, Some(ev)) => (self.piston.travel(), ev.piston_force),
                (Part::Piston, None) => (self.piston.travel(), holding),
                (Part::ExhaustValve, Some(ev)) => {
                    (self.exhaust_valve.travel(), ev.exhaust_valve_force_n)
                }
                (Part::ExhaustValve, None) => (self.exhaust_valve.travel(), holding),
            };
            let [lo, hi] = travel.event_functions(self.contact(part), y[i], force);
            g[k] = lo;
            g[k + 1] = hi;
            k += 2;
        }
    }
}
