//! Every derived quantity at one state ([`Evaluation`]): the gas states, the flows of
//! MODEL.md 7, the forces on the moving parts and the heat release. Written once over
//! [`Scalar`]: on `f64` it is the right-hand side's first half, on dual numbers the Jacobian's
//! ([`super::jacobian`]).

use flpec_ode::NonPhysical;

use super::types::Part;
use super::Engine;
use crate::combustion::HeatRelease;
use crate::flow::CheckValve;
use crate::gas::ControlVolume;
use crate::scalar::Scalar;

/// Every derived quantity at one state: pressures, temperatures, flows, forces. `S` is `f64`
/// unless the engine differentiates ([`crate::scalar`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Evaluation<S = f64> {
    /// `P_c` \[Pa\].
    pub pc_pa: S,
    /// `T_c` \[K\].
    pub tc_k: S,
    /// `P_e` \[Pa\] (the atmosphere without an expansion chamber).
    pub pe_pa: S,
    /// `T_e` \[K\].
    pub te_k: S,
    /// `P_p` \[Pa\] (the atmosphere without a pump).
    pub pp_pa: S,
    /// `T_p` \[K\].
    pub tp_k: S,
    /// `V_e` \[m^3\].
    pub ve_m3: S,
    /// `V_e'` \[m^3/s\] (zero at a stop).
    pub ve_rate_m3_per_s: S,
    /// `V_p` \[m^3\].
    pub vp_m3: S,
    /// Combustion valve lift \[m\].
    pub xv_m: S,
    /// Combustion valve velocity \[m/s\] (zero at a stop).
    pub xv_rate_m_per_s: S,
    /// Exhaust valve lift \[m\].
    pub xev_m: S,
    /// Exhaust valve velocity \[m/s\] (zero at a stop).
    pub xev_rate_m_per_s: S,
    /// Heat potential `q` \[J\].
    pub q_j: S,
    /// `q'` \[W\].
    pub q_rate_w: S,
    /// Heat released into c, `Qdot_c` \[W\].
    pub qdot_c_w: S,
    /// Mass flows \[kg/s\], in the directions of the module docs.
    pub mdot_inj: S,
    /// `mdot_1` \[kg/s\].
    pub mdot_1: S,
    /// `mdot_2` \[kg/s\].
    pub mdot_2: S,
    /// `mdot_3` \[kg/s\].
    pub mdot_3: S,
    /// `mdot_4` \[kg/s\].
    pub mdot_4: S,
    /// `mdot_5` \[kg/s\].
    pub mdot_5: S,
    /// Enthalpy flow with `mdot_2` \[W\].
    pub hdot_2_w: S,
    /// Enthalpy flow with `mdot_3` \[W\].
    pub hdot_3_w: S,
    /// `P_r` \[Pa\]: the finite reservoir's pressure, else `supply.pressure_pa`.
    pub pr_pa: S,
    /// `T_r` \[K\]: the finite reservoir's temperature, else `supply.temperature_k`.
    pub tr_k: S,
    /// Total flow out of the reservoir to the loads \[kg/s\].
    pub mdot_load: S,
    /// The profile loads' and the external demanded flow now \[kg/s\] (a constant between
    /// restarts).
    pub mdot_demand: S,
    /// The part of `mdot_demand` the regulator cannot deliver now \[kg/s\].
    pub mdot_unmet: S,
    /// Heat into the reservoir through its wall, `G_r (T_atm - T_r)` \[W\].
    pub qdot_wall_w: S,
    /// Net opening force on the combustion valve \[N\].
    pub combustion_valve_force_n: S,
    /// Net opening force on the exhaust valve \[N\].
    pub exhaust_valve_force_n: S,
    /// Net force of (23) on the piston \[N m^2\].
    pub piston_force: S,
}

impl Engine {
    /// Every derived quantity at state `y`; `Err` for a state outside the model's domain.
    pub fn evaluate(&self, y: &[f64]) -> Result<Evaluation, NonPhysical> {
        self.evaluate_on(y)
    }

    /// [`Engine::evaluate`] over any scalar. `y` needs only the dynamic states (those before
    /// the accumulators: nothing here reads an accumulator). Every branch is taken on the
    /// values, as on `f64`.
    pub(super) fn evaluate_on<S: Scalar>(&self, y: &[S]) -> Result<Evaluation<S>, NonPhysical> {
        let l = &self.layout;
        let prm = &self.params;
        let (patm, tatm) = (prm.ambient.pressure_pa, prm.ambient.temperature_k);
        let mut ev = Evaluation {
            pe_pa: S::constant(patm),
            te_k: S::constant(tatm),
            pp_pa: S::constant(patm),
            tp_k: S::constant(tatm),
            ..Default::default()
        };
        ev.pr_pa = S::constant(prm.supply.pressure_pa);
        ev.tr_k = S::constant(prm.supply.temperature_k);
        self.gas_states(y, &mut ev)?;
        ev.q_j = y[l.q];
        ev.q_rate_w = y[l.q + 1];
        if self.inputs.injector_open {
            let (p_up, t_up) = self.injector_upstream(&ev);
            ev.mdot_inj = self.law_supply.mass_flow_kg_per_s(
                S::constant(prm.injector.cd_area_m2),
                p_up,
                t_up,
                ev.pc_pa,
            );
        }
        if l.reservoir.is_some() {
            self.load_flows(&mut ev);
        }
        ev.mdot_1 = self.law_air.mass_flow_kg_per_s(
            S::constant(prm.breathe_in.cd_area_m2),
            S::constant(patm),
            S::constant(tatm),
            ev.pc_pa,
        );
        if let Some(i) = l.combustion_valve {
            self.combustion_valve_flow(y, i, &mut ev);
        }
        if let Some(i) = l.exhaust_valve {
            self.exhaust_valve_flow(y, i, &mut ev);
        }
        if l.p.is_some() {
            self.pump_flows(&mut ev);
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

    /// The volumes, and each chamber's `(P, T)` from its conserved pair (`Err` where a mass,
    /// energy or volume is not positive).
    fn gas_states<S: Scalar>(&self, y: &[S], ev: &mut Evaluation<S>) -> Result<(), NonPhysical> {
        let l = &self.layout;
        // `what`: the mass, the energy and the volume falling to zero, in words; `volume`: the
        // state that sets the volume (the piston's), if one does.
        let gas_state = |cv: &ControlVolume,
                         i: usize,
                         v: S,
                         volume: Option<usize>,
                         what: &[&'static str; 3]| {
            let (m, u) = (y[i], y[i + 1]);
            let (mv, uv, vv) = (m.value(), u.value(), v.value());
            let positive = |x: f64| x > 0.0; // false for NaN too
            let fault = if !positive(mv) {
                Some((what[0], mv, Some(i)))
            } else if !positive(uv) {
                Some((what[1], uv, Some(i + 1)))
            } else if !positive(vv) {
                Some((what[2], vv, volume))
            } else {
                None
            };
            if let Some((what, value, state)) = fault {
                return Err(NonPhysical { what, value, state });
            }
            Ok((cv.pressure_pa(u, v), cv.temperature_k(m, u)))
        };
        (ev.pc_pa, ev.tc_k) = gas_state(
            &self.gas_c,
            l.c,
            S::constant(self.params.combustion_chamber.volume_m3),
            None,
            &[
                "the combustion chamber's gas mass (m_c) fell to zero or below",
                "the combustion chamber's gas internal energy (U_c) fell to zero or below",
                "the combustion chamber's volume is not positive",
            ],
        )?;
        if let Some(i) = l.piston {
            ev.ve_m3 = y[i];
            ev.ve_rate_m3_per_s = self.velocity(Part::Piston, y, i);
            ev.vp_m3 = self.pump_volume_m3(ev.ve_m3);
        }
        if let Some(i) = l.e {
            (ev.pe_pa, ev.te_k) = gas_state(
                &self.gas_e,
                i,
                ev.ve_m3,
                l.piston,
                &[
                    "the expansion chamber's gas mass (m_e) fell to zero or below",
                    "the expansion chamber's gas internal energy (U_e) fell to zero or below",
                    "the expansion chamber's volume (V_e, set by the liquid piston) fell to zero or below",
                ],
            )?;
        }
        if let Some(i) = l.p {
            (ev.pp_pa, ev.tp_k) = gas_state(
                &self.gas_p,
                i,
                ev.vp_m3,
                l.piston,
                &[
                    "the pump chamber's gas mass (m_p) fell to zero or below",
                    "the pump chamber's gas internal energy (U_p) fell to zero or below",
                    "the pump chamber's volume (V_p, set by the liquid piston) fell to zero or below",
                ],
            )?;
        }
        if let Some(i) = l.reservoir {
            (ev.pr_pa, ev.tr_k) = gas_state(
                &self.gas_r,
                i,
                S::constant(self.params.reservoir.volume_m3),
                None,
                &[
                    "the reservoir's air mass (m_r) fell to zero or below",
                    "the reservoir's air internal energy (U_r) fell to zero or below",
                    "the reservoir's volume is not positive",
                ],
            )?;
        }
        Ok(())
    }

    /// The injector's upstream `(P, T)`: the supply, or the reservoir with
    /// `injector.source = "reservoir"` (the fuel bottle regulated to `P_r`, mixed at `T_r`).
    pub(super) fn injector_upstream<S: Scalar>(&self, ev: &Evaluation<S>) -> (S, S) {
        use crate::params::InjectorSource;
        let prm = &self.params;
        if prm.injector.source == InjectorSource::Reservoir && self.layout.reservoir.is_some() {
            (ev.pr_pa, ev.tr_k)
        } else {
            (
                S::constant(prm.supply.pressure_pa),
                S::constant(prm.supply.temperature_k),
            )
        }
    }

    /// The loads' total outflow from the reservoir, the profile and external demand, and the
    /// wall heat.
    fn load_flows<S: Scalar>(&self, ev: &mut Evaluation<S>) {
        use crate::params::LoadKind;
        let prm = &self.params;
        let patm = S::constant(prm.ambient.pressure_pa);
        for (k, load) in prm.loads.iter().enumerate() {
            let open = self.loads_open & (1u64 << k) != 0;
            match load.kind {
                LoadKind::Orifice => {
                    ev.mdot_load += self.law_air.mass_flow_kg_per_s(
                        S::constant(load.cd_area_m2),
                        ev.pr_pa,
                        ev.tr_k,
                        patm,
                    )
                }
                LoadKind::Switched if open => {
                    ev.mdot_load += self.law_air.mass_flow_kg_per_s(
                        S::constant(load.cd_area_m2),
                        ev.pr_pa,
                        ev.tr_k,
                        patm,
                    )
                }
                LoadKind::Switched => {}
                LoadKind::Profile => {
                    let demand = self.load_demands.get(k).copied().unwrap_or(0.0);
                    let delivered = S::constant(demand)
                        * regulator_fraction(
                            ev.pr_pa,
                            load.regulator_pa,
                            prm.flow.regularisation_band * load.regulator_pa,
                        );
                    ev.mdot_demand += S::constant(demand);
                    ev.mdot_load += delivered;
                    ev.mdot_unmet += S::constant(demand) - delivered;
                }
            }
        }
        let external = self.external_demand_kg_per_s;
        if external != 0.0 {
            // As a profile load's demand, through a regulator to the atmosphere.
            let delivered = S::constant(external)
                * regulator_fraction(
                    ev.pr_pa,
                    prm.ambient.pressure_pa,
                    prm.flow.regularisation_band * prm.ambient.pressure_pa,
                );
            ev.mdot_demand += S::constant(external);
            ev.mdot_load += delivered;
            ev.mdot_unmet += S::constant(external) - delivered;
        }
        ev.qdot_wall_w = (S::constant(prm.ambient.temperature_k) - ev.tr_k)
            * prm.reservoir.wall_conductance_w_per_k;
    }

    /// The velocity of `part` (state `i + 1`): zero while it rests at a stop.
    fn velocity<S: Scalar>(&self, part: Part, y: &[S], i: usize) -> S {
        if self.parts.is_free(part) {
            y[i + 1]
        } else {
            S::constant(0.0)
        }
    }

    /// `mdot_2`, its enthalpy flow and the combustion valve's force (lift at state `i`).
    fn combustion_valve_flow<S: Scalar>(&self, y: &[S], i: usize, ev: &mut Evaluation<S>) {
        ev.xv_m = y[i];
        ev.xv_rate_m_per_s = self.velocity(Part::CombustionValve, y, i);
        let area = self.combustion_valve.flow_area_m2(ev.xv_m) * self.params.combustion_valve.cd;
        // Downstream of the valve: chamber e, or the atmosphere in the open test.
        let (law_down, cp_down) = if self.layout.e.is_some() {
            (&self.law_e, self.gas_e.gas.cp_j_per_kg_k())
        } else {
            (&self.law_air, self.air.cp_j_per_kg_k())
        };
        ev.mdot_2 =
            self.law_c
                .two_way_kg_per_s(law_down, area, (ev.pc_pa, ev.tc_k), (ev.pe_pa, ev.te_k));
        ev.hdot_2_w = if ev.mdot_2.value() >= 0.0 {
            ev.mdot_2 * self.gas_c.gas.cp_j_per_kg_k() * ev.tc_k
        } else {
            ev.mdot_2 * cp_down * ev.te_k
        };
        ev.combustion_valve_force_n = self
            .combustion_valve
            .net_force_n(ev.xv_m, ev.pc_pa, ev.pe_pa);
    }

    /// `mdot_3`, its enthalpy flow and the exhaust valve's force (lift at state `i`).
    fn exhaust_valve_flow<S: Scalar>(&self, y: &[S], i: usize, ev: &mut Evaluation<S>) {
        let (patm, tatm) = (
            self.params.ambient.pressure_pa,
            self.params.ambient.temperature_k,
        );
        ev.xev_m = y[i];
        ev.xev_rate_m_per_s = self.velocity(Part::ExhaustValve, y, i);
        let area = self.exhaust_valve.flow_area_m2(ev.xev_m) * self.params.exhaust_valve.cd;
        ev.mdot_3 = self.law_e.two_way_kg_per_s(
            &self.law_air,
            area,
            (ev.pe_pa, ev.te_k),
            (S::constant(patm), S::constant(tatm)),
        );
        ev.hdot_3_w = if ev.mdot_3.value() >= 0.0 {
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

    /// `mdot_4` (atmosphere -> p) and `mdot_5` (p -> reservoir) through the check valves.
    fn pump_flows<S: Scalar>(&self, ev: &mut Evaluation<S>) {
        let prm = &self.params;
        let check = |cd_area_m2| CheckValve {
            cd_area_m2,
            cracking_pa: prm.pump.cracking_pa,
        };
        ev.mdot_4 = check(prm.pump.inlet_cd_area_m2).mass_flow_kg_per_s(
            &self.law_air,
            S::constant(prm.ambient.pressure_pa),
            S::constant(prm.ambient.temperature_k),
            ev.pp_pa,
        );
        ev.mdot_5 = check(prm.pump.outlet_cd_area_m2).mass_flow_kg_per_s(
            &self.law_p,
            ev.pp_pa,
            ev.tp_k,
            ev.pr_pa,
        );
    }
}

/// The fraction of a demand a regulator set to `regulator_pa` delivers at reservoir pressure
/// `pr_pa`: 0 at or below `regulator_pa`, 1 from `regulator_pa + width_pa` on, a C1 smoothstep
/// between (the regulator's droop, so the right-hand side stays smooth where it runs dry).
fn regulator_fraction<S: Scalar>(pr_pa: S, regulator_pa: f64, width_pa: f64) -> S {
    let x = (pr_pa - regulator_pa) / width_pa.max(1.0);
    let xv = x.value();
    if xv <= 0.0 {
        S::constant(0.0)
    } else if xv >= 1.0 {
        S::constant(1.0)
    } else {
        x * x * (S::constant(3.0) - x * 2.0)
    }
}
