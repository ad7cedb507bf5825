//! What the engine reports: the sensed pressures, and the trace's quantities ([`OutputId`]),
//! each named once with its unit.

use flpec_ode::NonPhysical;

use super::evaluate::Evaluation;
use super::layout::acc;
use super::types::Configuration;
use super::words::Quantity;
use super::Engine;

/// One quantity of the trace. [`OutputId::ALL`] is the trace's column order; each
/// configuration writes the ones it has ([`OutputId::is_in`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OutputId {
    /// `P_c` \[Pa\].
    ChamberPressure,
    /// `T_c` \[K\].
    ChamberTemperature,
    /// `P_e` \[Pa\].
    ExpansionPressure,
    /// `T_e` \[K\].
    ExpansionTemperature,
    /// `P_p` \[Pa\].
    PumpPressure,
    /// `T_p` \[K\].
    PumpTemperature,
    /// `V_e` \[m^3\].
    ExpansionVolume,
    /// `V_e'` \[m^3/s\].
    ExpansionVolumeRate,
    /// Combustion valve lift `x_v` \[m\].
    CombustionValveLift,
    /// Exhaust valve lift `x_ev` \[m\].
    ExhaustValveLift,
    /// Heat potential `q` \[J\].
    HeatPotential,
    /// Heat released into c, `Qdot_c` \[W\].
    HeatReleaseRate,
    /// Heat released so far, `int Qdot_c` \[J\].
    HeatReleased,
    /// `mdot_inj` \[kg/s\], supply -> c.
    InjectorFlow,
    /// `mdot_1` \[kg/s\], atmosphere -> c.
    BreatheInFlow,
    /// `mdot_2` \[kg/s\], c -> e (or the atmosphere).
    CombustionValveFlow,
    /// `mdot_3` \[kg/s\], e -> atmosphere.
    ExhaustValveFlow,
    /// `mdot_4` \[kg/s\], atmosphere -> p.
    PumpInletFlow,
    /// `mdot_5` \[kg/s\], p -> reservoir.
    PumpOutletFlow,
    /// `P_r` \[Pa\] of the finite reservoir.
    ReservoirPressure,
    /// `T_r` \[K\] of the finite reservoir.
    ReservoirTemperature,
    /// Total flow to the loads \[kg/s\], reservoir -> atmosphere.
    LoadFlow,
    /// The profile loads' demanded flow \[kg/s\].
    DemandFlow,
}

impl OutputId {
    /// Every output, in the trace's column order.
    pub const ALL: [OutputId; 19] = [
        OutputId::ChamberPressure,
        OutputId::ChamberTemperature,
        OutputId::ExpansionPressure,
        OutputId::ExpansionTemperature,
        OutputId::PumpPressure,
        OutputId::PumpTemperature,
        OutputId::ExpansionVolume,
        OutputId::ExpansionVolumeRate,
        OutputId::CombustionValveLift,
        OutputId::ExhaustValveLift,
        OutputId::HeatPotential,
        OutputId::HeatReleaseRate,
        OutputId::HeatReleased,
        OutputId::InjectorFlow,
        OutputId::BreatheInFlow,
        OutputId::CombustionValveFlow,
        OutputId::ExhaustValveFlow,
        OutputId::PumpInletFlow,
        OutputId::PumpOutletFlow,
    ];

    /// The outputs a finite reservoir adds, after those of the configuration.
    pub const RESERVOIR: [OutputId; 4] = [
        OutputId::ReservoirPressure,
        OutputId::ReservoirTemperature,
        OutputId::LoadFlow,
        OutputId::DemandFlow,
    ];

    /// Its column name, with the unit.
    pub fn name(self) -> &'static str {
        match self {
            OutputId::ChamberPressure => "pc_pa",
            OutputId::ChamberTemperature => "tc_k",
            OutputId::ExpansionPressure => "pe_pa",
            OutputId::ExpansionTemperature => "te_k",
            OutputId::PumpPressure => "pp_pa",
            OutputId::PumpTemperature => "tp_k",
            OutputId::ExpansionVolume => "ve_m3",
            OutputId::ExpansionVolumeRate => "ve_dot_m3_per_s",
            OutputId::CombustionValveLift => "xv_m",
            OutputId::ExhaustValveLift => "xev_m",
            OutputId::HeatPotential => "q_j",
            OutputId::HeatReleaseRate => "qdot_w",
            OutputId::HeatReleased => "heat_released_j",
            OutputId::InjectorFlow => "mdot_inj_kg_per_s",
            OutputId::BreatheInFlow => "mdot_1_kg_per_s",
            OutputId::CombustionValveFlow => "mdot_2_kg_per_s",
            OutputId::ExhaustValveFlow => "mdot_3_kg_per_s",
            OutputId::PumpInletFlow => "mdot_4_kg_per_s",
            OutputId::PumpOutletFlow => "mdot_5_kg_per_s",
            OutputId::ReservoirPressure => "p_reservoir_pa",
            OutputId::ReservoirTemperature => "t_reservoir_k",
            OutputId::LoadFlow => "mdot_load_kg_per_s",
            OutputId::DemandFlow => "mdot_demand_kg_per_s",
        }
    }

    /// It in plain words (for messages).
    pub fn quantity(self) -> Quantity {
        use super::words::component::*;
        let q = Quantity::of;
        match self {
            OutputId::ChamberPressure => q(COMBUSTION_CHAMBER, "gas pressure (P_c, Pa)"),
            OutputId::ChamberTemperature => q(COMBUSTION_CHAMBER, "gas temperature (T_c, K)"),
            OutputId::ExpansionPressure => q(EXPANSION_CHAMBER, "gas pressure (P_e, Pa)"),
            OutputId::ExpansionTemperature => q(EXPANSION_CHAMBER, "gas temperature (T_e, K)"),
            OutputId::PumpPressure => q(PUMP_CHAMBER, "gas pressure (P_p, Pa)"),
            OutputId::PumpTemperature => q(PUMP_CHAMBER, "gas temperature (T_p, K)"),
            OutputId::ExpansionVolume => q(PISTON, "position (expansion chamber volume V_e, m^3)"),
            OutputId::ExpansionVolumeRate => q(
                PISTON,
                "volume rate (expansion chamber volume rate V_e', m^3/s)",
            ),
            OutputId::CombustionValveLift => q(COMBUSTION_VALVE, "lift (x_v, m)"),
            OutputId::ExhaustValveLift => q(EXHAUST_VALVE, "lift (x_ev, m)"),
            OutputId::HeatPotential => q(COMBUSTION, "heat-release potential (q, J)"),
            OutputId::HeatReleaseRate => q(COMBUSTION, "heat-release rate (Qdot_c, W)"),
            OutputId::HeatReleased => q(COMBUSTION, "heat released so far (J)"),
            OutputId::InjectorFlow => q(FLOWS, "injector flow (mdot_inj, kg/s)"),
            OutputId::BreatheInFlow => q(FLOWS, "breathe-in flow (mdot_1, kg/s)"),
            OutputId::CombustionValveFlow => q(COMBUSTION_VALVE, "flow (mdot_2, kg/s)"),
            OutputId::ExhaustValveFlow => q(EXHAUST_VALVE, "flow (mdot_3, kg/s)"),
            OutputId::PumpInletFlow => q(PUMP_CHAMBER, "inlet flow (mdot_4, kg/s)"),
            OutputId::PumpOutletFlow => q(PUMP_CHAMBER, "outlet flow (mdot_5, kg/s)"),
            OutputId::ReservoirPressure => q(RESERVOIR, "air pressure (P_r, Pa)"),
            OutputId::ReservoirTemperature => q(RESERVOIR, "air temperature (T_r, K)"),
            OutputId::LoadFlow => q(RESERVOIR, "flow to the loads (kg/s)"),
            OutputId::DemandFlow => q(RESERVOIR, "flow the profile loads demand (kg/s)"),
        }
    }

    /// Whether `configuration` has this quantity: the expansion and pump chambers, the piston
    /// and the exhaust valve only the device; the combustion valve all but the chamber alone.
    pub fn is_in(self, configuration: Configuration) -> bool {
        use OutputId::*;
        match self {
            ExpansionPressure | ExpansionTemperature | PumpPressure | PumpTemperature
            | ExpansionVolume | ExpansionVolumeRate | ExhaustValveLift | ExhaustValveFlow
            | PumpInletFlow | PumpOutletFlow => configuration == Configuration::Device,
            CombustionValveLift | CombustionValveFlow => configuration != Configuration::Chamber,
            ChamberPressure | ChamberTemperature | HeatPotential | HeatReleaseRate
            | HeatReleased | InjectorFlow | BreatheInFlow => true,
            // Present with a finite reservoir, whatever the configuration (Engine::new).
            ReservoirPressure | ReservoirTemperature | LoadFlow | DemandFlow => false,
        }
    }

    /// Its value in evaluation `ev`, with `heat_released_j` the heat released so far \[J\].
    pub fn value(self, ev: &Evaluation, heat_released_j: f64) -> f64 {
        match self {
            OutputId::ChamberPressure => ev.pc_pa,
            OutputId::ChamberTemperature => ev.tc_k,
            OutputId::ExpansionPressure => ev.pe_pa,
            OutputId::ExpansionTemperature => ev.te_k,
            OutputId::PumpPressure => ev.pp_pa,
            OutputId::PumpTemperature => ev.tp_k,
            OutputId::ExpansionVolume => ev.ve_m3,
            OutputId::ExpansionVolumeRate => ev.ve_rate_m3_per_s,
            OutputId::CombustionValveLift => ev.xv_m,
            OutputId::ExhaustValveLift => ev.xev_m,
            OutputId::HeatPotential => ev.q_j,
            OutputId::HeatReleaseRate => ev.qdot_c_w,
            OutputId::HeatReleased => heat_released_j,
            OutputId::InjectorFlow => ev.mdot_inj,
            OutputId::BreatheInFlow => ev.mdot_1,
            OutputId::CombustionValveFlow => ev.mdot_2,
            OutputId::ExhaustValveFlow => ev.mdot_3,
            OutputId::PumpInletFlow => ev.mdot_4,
            OutputId::PumpOutletFlow => ev.mdot_5,
            OutputId::ReservoirPressure => ev.pr_pa,
            OutputId::ReservoirTemperature => ev.tr_k,
            OutputId::LoadFlow => ev.mdot_load,
            OutputId::DemandFlow => ev.mdot_demand,
        }
    }

    /// The outputs `configuration` writes, in column order.
    pub fn of(configuration: Configuration) -> impl Iterator<Item = OutputId> {
        OutputId::ALL
            .into_iter()
            .filter(move |o| o.is_in(configuration))
    }
}

impl Engine {
    /// The pressures a sensor would see: `(P_c, P_e, P_p)` \[Pa\], exact (noise is added by the
    /// caller). Without an expansion or pump chamber, `P_atm` stands in.
    pub fn sensed_pressures(&self, y: &[f64]) -> Result<(f64, f64, f64), NonPhysical> {
        let ev = self.evaluate(y)?;
        Ok((ev.pc_pa, ev.pe_pa, ev.pp_pa))
    }

    /// The quantities [`Engine::outputs`] writes, for this configuration, in order.
    pub fn output_ids(&self) -> &[OutputId] {
        &self.outputs
    }

    /// Names (with units) of the quantities [`Engine::outputs`] writes, for this configuration.
    pub fn output_names(&self) -> &[&'static str] {
        &self.output_names
    }

    /// The quantities named by [`Engine::output_names`] at state `y`, into `out`.
    pub fn outputs(&self, y: &[f64], out: &mut Vec<f64>) -> Result<(), NonPhysical> {
        let ev = self.evaluate(y)?;
        self.outputs_of(&ev, y, out);
        Ok(())
    }

    /// [`Engine::outputs`] from the evaluation `ev` of the same state `y` (a caller that has
    /// it saves evaluating again).
    pub fn outputs_of(&self, ev: &Evaluation, y: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let heat = y[self.layout.accumulators + acc::HEAT_RELEASED];
        out.extend(self.outputs.iter().map(|o| o.value(ev, heat)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_each_configuration_keeps_its_columns() {
        let names: std::collections::HashSet<_> = OutputId::ALL.map(OutputId::name).into();
        assert_eq!(names.len(), OutputId::ALL.len());
        let of = |c| {
            OutputId::of(c)
                .map(OutputId::name)
                .collect::<Vec<_>>()
                .join(",")
        };
        let common = "q_j,qdot_w,heat_released_j,mdot_inj_kg_per_s,mdot_1_kg_per_s";
        assert_eq!(of(Configuration::Chamber), format!("pc_pa,tc_k,{common}"));
        assert_eq!(
            of(Configuration::OpenChamber),
            format!("pc_pa,tc_k,xv_m,{common},mdot_2_kg_per_s")
        );
        assert_eq!(
            of(Configuration::Device),
            format!(
                "pc_pa,tc_k,pe_pa,te_k,pp_pa,tp_k,ve_m3,ve_dot_m3_per_s,xv_m,xev_m,{common},\
                 mdot_2_kg_per_s,mdot_3_kg_per_s,mdot_4_kg_per_s,mdot_5_kg_per_s"
            )
        );
    }
}
