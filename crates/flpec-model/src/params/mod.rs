//! Plant parameters: the keys and defaults of MODEL.md section 10, validated once.
//!
//! Every struct is a section of a scenario file (`[piston]`, `[combustion_valve]`, ...), every
//! field carries its SI unit in its name, unknown keys are errors, and [`PlantParams::validate`]
//! names the dotted key, the value and the allowed range of the first value that is out of range.
//! Each key's unit, words and range live once, in [`PLANT_KEYS`] and [`LOAD_KEYS`] (module
//! `keys`): the scenario layer and the FMU ask [`plant_key`] instead of keeping their own.

use serde::{Deserialize, Serialize};

use crate::ModelError;

mod keys;
pub use keys::{compact, plant_key, KeyRange, KeySpec, LOAD_KEYS, PLANT_KEYS};

/// The surrounding atmosphere: a boundary that holds no state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ambient {
    /// `P_atm` \[Pa\], absolute. Default 101325.
    pub pressure_pa: f64,
    /// `T_atm` \[K\]. Default 298.
    pub temperature_k: f64,
}
impl Default for Ambient {
    fn default() -> Self {
        Self {
            pressure_pa: 101_325.0,
            temperature_k: 298.0,
        }
    }
}

/// The air/fuel supply, which is also the reservoir the pump delivers into (MODEL.md 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Supply {
    /// `P_s` \[Pa\], absolute. Default 653000 (80 psig).
    pub pressure_pa: f64,
    /// `T_s` \[K\]. Default 298.
    pub temperature_k: f64,
}
impl Default for Supply {
    fn default() -> Self {
        Self {
            pressure_pa: 653_000.0,
            temperature_k: 298.0,
        }
    }
}

/// Ideal-gas properties of each gas (MODEL.md 2 and 7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GasSection {
    /// `gamma_c` \[-\] of the combustion chamber's gas. Default 1.30.
    pub gamma_c: f64,
    /// `gamma_e` \[-\] of the expansion chamber's gas. Default 1.30.
    pub gamma_e: f64,
    /// `gamma_p` \[-\] of the pump chamber's gas (air). Default 1.40.
    pub gamma_p: f64,
    /// `gamma` \[-\] of the atmosphere (air). Default 1.40.
    pub gamma_atmosphere: f64,
    /// `gamma` \[-\] of the air/fuel mixture from the supply. Default 1.30.
    pub gamma_supply: f64,
    /// `r` \[J/(kg K)\], the specific gas constant of every gas. Default 287.
    pub r_j_per_kg_k: f64,
}
impl Default for GasSection {
    fn default() -> Self {
        Self {
            gamma_c: 1.30,
            gamma_e: 1.30,
            gamma_p: 1.40,
            gamma_atmosphere: 1.40,
            gamma_supply: 1.30,
            r_j_per_kg_k: 287.0,
        }
    }
}

/// The constant-volume combustion chamber.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CombustionChamber {
    /// `V_c` \[m^3\]. Default 8.5e-6.
    pub volume_m3: f64,
}
impl Default for CombustionChamber {
    fn default() -> Self {
        Self { volume_m3: 8.5e-6 }
    }
}

/// A fixed orifice given by its effective area `Cd a`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedOrifice {
    /// `Cd a` \[m^2\], discharge coefficient times geometric area.
    pub cd_area_m2: f64,
}

/// Where the injector's mixture comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InjectorSource {
    /// An external mixture supply at `supply.pressure_pa`, `supply.temperature_k` (the paper).
    #[default]
    Supply,
    /// The finite reservoir (`[reservoir]`): the charge's air is drawn from it at `(P_r, T_r)`
    /// and the fuel, a fixed mass fraction `injector.fuel_mass_fraction` of the mixture, comes
    /// from its own bottle regulated to `P_r` (docs/AIR_SUPPLY.md).
    Reservoir,
}

/// The on/off injector from the supply into the combustion chamber (`m_inj`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Injector {
    /// `Cd a_inj` \[m^2\]. Default 6.5e-7 (fitted in the paper's figure 5).
    pub cd_area_m2: f64,
    /// Where the mixture comes from. Default `"supply"`.
    pub source: InjectorSource,
    /// Fuel mass fraction of the injected mixture \[-\] with `source = "reservoir"` (the rest
    /// is the reservoir's air). Default 0.06 (propane-air near stoichiometric).
    pub fuel_mass_fraction: f64,
}
impl Default for Injector {
    fn default() -> Self {
        Self {
            cd_area_m2: 6.5e-7,
            source: InjectorSource::Supply,
            fuel_mass_fraction: 0.06,
        }
    }
}

/// The finite air reservoir the pump fills (docs/AIR_SUPPLY.md): a gas control volume of
/// air with its own state `(m_r, U_r)`. `volume_m3 = 0` (the default) keeps the paper's
/// infinite reservoir at `supply.pressure_pa`, which holds no state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reservoir {
    /// `V_r` \[m^3\]; 0 = an infinite reservoir at `supply.pressure_pa`. Default 0.
    pub volume_m3: f64,
    /// `P_r(0)` \[Pa\], absolute. Default 101325.
    pub initial_pressure_pa: f64,
    /// `T_r(0)` \[K\]. Default 298.
    pub initial_temperature_k: f64,
    /// Wall conductance to the ambient `G_r` \[W/K\]: `Qdot_wall = G_r (T_atm - T_r)`; 0 =
    /// adiabatic. Default 0.
    pub wall_conductance_w_per_k: f64,
}
impl Default for Reservoir {
    fn default() -> Self {
        Self {
            volume_m3: 0.0,
            initial_pressure_pa: 101_325.0,
            initial_temperature_k: 298.0,
            wall_conductance_w_per_k: 0.0,
        }
    }
}

impl Reservoir {
    /// Whether the reservoir is finite (has a state).
    pub fn is_finite(&self) -> bool {
        self.volume_m3 > 0.0
    }
}

/// What a load is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadKind {
    /// A fixed orifice from the reservoir to the atmosphere.
    #[default]
    Orifice,
    /// An orifice to the atmosphere open for `duty` of every `period_s`, from `phase_s` on
    /// (an actuator that fills and vents). The switching is a command: applied at its exact
    /// instants by the run loop, never inside the right-hand side.
    Switched,
    /// A demanded mass flow read from `profile_csv` (`t_s, mdot_kg_per_s`, held piecewise
    /// constant), delivered through a regulator while `P_r` exceeds `regulator_pa`.
    Profile,
}

/// One pneumatic load on the reservoir (`[[loads]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Load {
    /// What it is. Default `"orifice"`.
    pub kind: LoadKind,
    /// `Cd a` of the orifice \[m^2\] (orifice, switched). Default 1e-7.
    pub cd_area_m2: f64,
    /// Switching period \[s\] (switched). Default 0.5.
    pub period_s: f64,
    /// Fraction of the period open \[-\] (switched). Default 0.5.
    pub duty: f64,
    /// Time of the first opening \[s\] (switched). Default 0.
    pub phase_s: f64,
    /// The demand profile (profile): a CSV file with columns `t_s, mdot_kg_per_s`.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub profile_csv: String,
    /// The regulator's outlet pressure \[Pa\] (profile): the demand is delivered in full
    /// while `P_r > regulator_pa + band`, not at all below `regulator_pa` (a smooth ramp of
    /// width `flow.regularisation_band * regulator_pa` between). Default 200000.
    pub regulator_pa: f64,
}
impl Default for Load {
    fn default() -> Self {
        Self {
            kind: LoadKind::Orifice,
            cd_area_m2: 1e-7,
            period_s: 0.5,
            duty: 0.5,
            phase_s: 0.0,
            profile_csv: String::new(),
            regulator_pa: 200_000.0,
        }
    }
}

impl Load {
    /// Whether a switched load is open at `t_s` (other kinds: always "open").
    pub fn is_open_at(&self, t_s: f64) -> bool {
        if self.kind != LoadKind::Switched || t_s < self.phase_s {
            return self.kind != LoadKind::Switched;
        }
        // Open on [phase + j period, phase + (j + duty) period), by the same instants as
        // `next_switch_after`.
        let j = ((t_s - self.phase_s) / self.period_s).floor();
        [j - 1.0, j, j + 1.0].iter().any(|&j| {
            let open = self.phase_s + j * self.period_s;
            let close = self.phase_s + (j + self.duty) * self.period_s;
            t_s >= open && t_s < close
        })
    }

    /// The next switching instant strictly after `t_s` \[s\] (infinite for other kinds).
    pub fn next_switch_after(&self, t_s: f64) -> f64 {
        if self.kind != LoadKind::Switched {
            return f64::INFINITY;
        }
        if t_s < self.phase_s {
            return self.phase_s;
        }
        // The switching instants `phase + j period` and `phase + (j + duty) period`, computed
        // from their index (never accumulated); the first strictly after `t_s` (robust to the
        // rounding of the index near a switching instant).
        let k = ((t_s - self.phase_s) / self.period_s).floor();
        let mut next = f64::INFINITY;
        for j in [k - 1.0, k, k + 1.0, k + 2.0] {
            for at in [j, j + self.duty] {
                let t = self.phase_s + at * self.period_s;
                if t > t_s && t < next {
                    next = t;
                }
            }
        }
        next
    }
}

/// The breathe-in check valve from the atmosphere into the combustion chamber (`m_1`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BreatheIn {
    /// `Cd a_1` \[m^2\]. Default 1.0e-5.
    pub cd_area_m2: f64,
}
impl Default for BreatheIn {
    fn default() -> Self {
        Self { cd_area_m2: 1.0e-5 }
    }
}

/// What the combustion energy `E_c` is computed from at a spark (MODEL.md 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChargeBasis {
    /// `m_charge = m_c(t_s)`: all gas in the chamber (the paper's choice).
    ChamberMass,
    /// `m_charge` = mixture injected since the previous spark (honest in closed loop).
    InjectedMass,
}

/// Combustion heat release, (11)-(18).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Combustion {
    /// `dH_r` \[J/kg of stoichiometric mixture\], (11). Default 2.787e6.
    pub heating_value_j_per_kg: f64,
    /// `K` \[1/s\], the pre-exponential factor of the rate (18). Default 2.14e4.
    pub k_per_s: f64,
    /// `A` \[K\], the activation temperature of the rate (18). Default 2200.
    pub a_k: f64,
    /// `xi` \[-\], the damping ratio of the second-order law (17); `>= 1`. Default 1.0.
    pub damping_ratio: f64,
    /// Charge basis of `E_c`. Default `injected_mass`.
    pub charge_basis: ChargeBasis,
}
impl Default for Combustion {
    fn default() -> Self {
        Self {
            heating_value_j_per_kg: 2.787e6,
            k_per_s: 2.14e4,
            a_k: 2200.0,
            damping_ratio: 1.0,
            charge_basis: ChargeBasis::InjectedMass,
        }
    }
}

/// The magnetically latched combustion valve, (19)-(20) and MODEL.md 4.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CombustionValveParams {
    /// `r_v` \[m\], head radius. Default 6.35e-3.
    pub head_radius_m: f64,
    /// `r_v,stem` \[m\], stem radius. Default 2.0e-3.
    pub stem_radius_m: f64,
    /// `x_v,max` \[m\], lift stop. Default 3.0e-3.
    pub max_lift_m: f64,
    /// `m_cv` \[kg\]. Default 0.015.
    pub mass_kg: f64,
    /// `F_M0` \[N\], the latch force on the seat. Default 120.
    pub latch_force_n: f64,
    /// `delta_M` \[m\], the gap over which the latch force falls to a quarter. Default 0.5e-3.
    pub latch_decay_m: f64,
    /// `F_EM` \[N\], the electromagnet's closing force. Default 0.
    pub em_force_n: f64,
    /// `Cd_2` \[-\]. Default 0.7.
    pub cd: f64,
}
impl Default for CombustionValveParams {
    fn default() -> Self {
        Self {
            head_radius_m: 6.35e-3,
            stem_radius_m: 2.0e-3,
            max_lift_m: 3.0e-3,
            mass_kg: 0.015,
            latch_force_n: 120.0,
            latch_decay_m: 0.5e-3,
            em_force_n: 0.0,
            cd: 0.7,
        }
    }
}

/// The solenoid exhaust valve, (21)-(22) as corrected in MODEL.md 5.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExhaustValveParams {
    /// `r_ex` \[m\], head radius. Default 5.0e-3.
    pub head_radius_m: f64,
    /// `r_ex,stem` \[m\], stem radius. Default 1.5e-3.
    pub stem_radius_m: f64,
    /// `x_ev,max` \[m\], lift stop. Default 3.0e-3.
    pub max_lift_m: f64,
    /// `m_ev` \[kg\]. Default 0.010.
    pub mass_kg: f64,
    /// `k_ev` \[N/m\], return spring. Default 2000.
    pub spring_n_per_m: f64,
    /// `x_ev0` \[m\], spring pre-compression. Default 5.0e-3.
    pub preload_m: f64,
    /// `b_ev` \[N s/m\], viscous friction. Default 2.0.
    pub damping_n_s_per_m: f64,
    /// `F_sol,on` \[N\], the solenoid's opening force while commanded on. Default 40.
    pub solenoid_force_n: f64,
    /// `Cd_3` \[-\]. Default 0.7.
    pub cd: f64,
}
impl Default for ExhaustValveParams {
    fn default() -> Self {
        Self {
            head_radius_m: 5.0e-3,
            stem_radius_m: 1.5e-3,
            max_lift_m: 3.0e-3,
            mass_kg: 0.010,
            spring_n_per_m: 2000.0,
            preload_m: 5.0e-3,
            damping_n_s_per_m: 2.0,
            solenoid_force_n: 40.0,
            cd: 0.7,
        }
    }
}

/// The liquid piston, (23).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PistonParams {
    /// `A` \[m^2\], the piston's cross-section. Default 2.5e-3.
    pub area_m2: f64,
    /// `M` \[kg\], the liquid slug's mass. Default 0.5.
    pub mass_kg: f64,
    /// `k` \[N/m\], the diaphragms' stiffness. Default 8000.
    pub stiffness_n_per_m: f64,
    /// `zeta` \[-\], damping ratio; `b = 2 zeta sqrt(k M)`. Default 0.2155 (50 % overshoot).
    pub damping_ratio: f64,
    /// `V_e,rlx` \[m^3\], expansion volume with the diaphragms unstretched. Default 5e-6.
    pub relaxed_volume_m3: f64,
    /// `V_e,min` \[m^3\], end stop. Default 1e-6.
    pub min_volume_m3: f64,
    /// `V_e,max` \[m^3\], end stop. Default 135e-6.
    pub max_volume_m3: f64,
}
impl Default for PistonParams {
    fn default() -> Self {
        Self {
            area_m2: 2.5e-3,
            mass_kg: 0.5,
            stiffness_n_per_m: 8000.0,
            damping_ratio: 0.2155,
            relaxed_volume_m3: 5e-6,
            min_volume_m3: 1e-6,
            max_volume_m3: 135e-6,
        }
    }
}

/// The pump chamber and its check valves (`m_4` in, `m_5` out).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PumpParams {
    /// `V_p,dead` \[m^3\]: `V_p = V_p,dead + V_e,max - V_e`. Default 1.1e-5.
    pub dead_volume_m3: f64,
    /// `Cd a_4` \[m^2\] of the inlet check valve. Default 1.0e-4.
    pub inlet_cd_area_m2: f64,
    /// `Cd a_5` \[m^2\] of the outlet check valve. Default 6.0e-5.
    pub outlet_cd_area_m2: f64,
    /// Cracking pressure \[Pa\] of both check valves. Default 0.
    pub cracking_pa: f64,
}
impl Default for PumpParams {
    fn default() -> Self {
        Self {
            dead_volume_m3: 1.1e-5,
            inlet_cd_area_m2: 1.0e-4,
            outlet_cd_area_m2: 6.0e-5,
            cracking_pa: 0.0,
        }
    }
}

/// Numerical choices of the plant that are not physics parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlowParams {
    /// Width of the laminar band of the orifice law, as a fraction of the upstream pressure
    /// (MODEL.md 7): inside `1 - P_d/P_u < band` the flow is a quadratic in the pressure
    /// difference, matching (7) in value and slope at the band's edge. Default 0.005.
    pub regularisation_band: f64,
}
impl Default for FlowParams {
    fn default() -> Self {
        Self {
            regularisation_band: 0.005,
        }
    }
}

/// Writes [`PlantParams`] and the one walk over its sections, from one list: the struct, its
/// section names ([`PlantParams::SECTIONS`]), and the (de)serialisation of one section at a
/// time that lets a scenario file hold the sections at its top level beside its own
/// ([`PlantParams::deserialize_section`], [`PlantParams::serialize_sections`]).
macro_rules! plant_sections {
    ($( $(#[$meta:meta])* $field:ident: $ty:ty, )*) => {
        /// Every parameter of the plant (MODEL.md section 10), one field per section of a
        /// scenario file.
        ///
        /// A new plant section is one line in the `plant_sections!` list in
        /// `flpec-model/src/params/mod.rs` (its struct beside the others, its keys' ranges in
        /// [`PLANT_KEYS`]); the scenario file, its validation, `flpec params` and the FMU's
        /// parameter list follow from it.
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct PlantParams {
            $( $(#[$meta])* pub $field: $ty, )*
        }

        impl PlantParams {
            /// The sections' names, as a scenario file's tables, in the order they are written.
            pub const SECTIONS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Deserialise the section `name` from the map's next value into `self`; `false`
            /// (nothing read) when the plant has no section of that name.
            pub fn deserialize_section<'de, A: serde::de::MapAccess<'de>>(
                &mut self,
                name: &str,
                map: &mut A,
            ) -> Result<bool, A::Error> {
                match name {
                    $( stringify!($field) => self.$field = map.next_value()?, )*
                    _ => return Ok(false),
                }
                Ok(true)
            }

            /// Serialise every section as a field of the caller's struct, in [`Self::SECTIONS`]
            /// order; an empty list of `[[loads]]` is left out.
            pub fn serialize_sections<S: serde::ser::SerializeStruct>(
                &self,
                s: &mut S,
            ) -> Result<(), S::Error> {
                $(
                    if omitted(&self.$field) {
                        s.skip_field(stringify!($field))?;
                    } else {
                        s.serialize_field(stringify!($field), &self.$field)?;
                    }
                )*
                Ok(())
            }
        }
    };
}

/// Whether a section is left out of a written file: an empty list (of `[[loads]]`).
fn omitted<T: 'static>(section: &T) -> bool {
    (section as &dyn core::any::Any)
        .downcast_ref::<Vec<Load>>()
        .is_some_and(Vec::is_empty)
}

plant_sections! {
    /// `[ambient]`
    ambient: Ambient,
    /// `[supply]`
    supply: Supply,
    /// `[gas]`
    gas: GasSection,
    /// `[combustion_chamber]`
    combustion_chamber: CombustionChamber,
    /// `[injector]`
    injector: Injector,
    /// `[reservoir]`
    reservoir: Reservoir,
    /// `[[loads]]` on the reservoir.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    loads: Vec<Load>,
    /// `[breathe_in]`
    breathe_in: BreatheIn,
    /// `[combustion]`
    combustion: Combustion,
    /// `[combustion_valve]`
    combustion_valve: CombustionValveParams,
    /// `[exhaust_valve]`
    exhaust_valve: ExhaustValveParams,
    /// `[piston]`
    piston: PistonParams,
    /// `[pump]`
    pump: PumpParams,
    /// `[flow]`
    flow: FlowParams,
}

/// Checks values against their ranges and keeps the first that is outside.
struct Check {
    first: Option<ModelError>,
}

impl Check {
    fn fail(&mut self, key: &str, value: f64, allowed: String) {
        if self.first.is_none() {
            self.first = Some(ModelError::InvalidParameter {
                key: key.to_string(),
                value,
                allowed,
            });
        }
    }
    fn range(&mut self, key: &str, range: &KeyRange, v: f64) {
        if !range.allows(v) {
            self.fail(key, v, range.allowed());
        }
    }
    fn less(&mut self, key: &str, v: f64, other_key: &str, other: f64) {
        if v.is_finite() && other.is_finite() && v >= other {
            self.fail(key, v, format!("< {other_key} = {}", compact(other)));
        }
    }
}

impl PlantParams {
    /// Validate every value: each against its range in [`PLANT_KEYS`] and [`LOAD_KEYS`], then
    /// the conditions between keys (a stem narrower than its head, the piston's volumes in
    /// order, a finite reservoir where the injector or a load draws from it). The error names
    /// the first offending dotted key, its value and the allowed range.
    pub fn validate(&self) -> Result<(), ModelError> {
        let mut c = Check { first: None };
        for k in PLANT_KEYS {
            c.range(k.key, &k.range(), (k.get)(self));
        }
        for (i, l) in self.loads.iter().enumerate() {
            for k in LOAD_KEYS {
                let name = k.key.trim_start_matches("loads.");
                c.range(&format!("loads[{i}].{name}"), &k.range(), (k.get)(l));
            }
        }
        self.check_between_keys(&mut c);
        match c.first {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The conditions between keys.
    fn check_between_keys(&self, c: &mut Check) {
        let r = &self.reservoir;
        if !r.is_finite() && self.injector.source == InjectorSource::Reservoir {
            c.fail(
                "reservoir.volume_m3",
                r.volume_m3,
                "> 0 (injector.source = \"reservoir\" needs a finite reservoir)".into(),
            );
        }
        if !r.is_finite() && !self.loads.is_empty() {
            c.fail(
                "reservoir.volume_m3",
                r.volume_m3,
                "> 0 (loads draw from a finite reservoir)".into(),
            );
        }
        let (v, e) = (&self.combustion_valve, &self.exhaust_valve);
        c.less(
            "combustion_valve.stem_radius_m",
            v.stem_radius_m,
            "combustion_valve.head_radius_m",
            v.head_radius_m,
        );
        c.less(
            "exhaust_valve.stem_radius_m",
            e.stem_radius_m,
            "exhaust_valve.head_radius_m",
            e.head_radius_m,
        );
        let p = &self.piston;
        c.less(
            "piston.min_volume_m3",
            p.min_volume_m3,
            "piston.max_volume_m3",
            p.max_volume_m3,
        );
        c.less(
            "piston.min_volume_m3",
            p.min_volume_m3,
            "piston.relaxed_volume_m3",
            p.relaxed_volume_m3,
        );
        c.less(
            "piston.relaxed_volume_m3",
            p.relaxed_volume_m3,
            "piston.max_volume_m3",
            p.max_volume_m3,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        PlantParams::default().validate().unwrap();
    }

    /// Every numeric leaf of the plant's sections, by dotted key (a load's as `loads.NAME`).
    fn numeric_keys() -> Vec<String> {
        fn walk(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        walk(&format!("{prefix}.{k}"), v, out)
                    }
                }
                toml::Value::Array(a) => a.iter().for_each(|v| walk(prefix, v, out)),
                toml::Value::Float(_) | toml::Value::Integer(_) => {
                    out.push(prefix.trim_start_matches('.').to_string())
                }
                _ => {}
            }
        }
        let p = PlantParams {
            loads: vec![Load::default()],
            ..Default::default()
        };
        let mut out = Vec::new();
        walk("", &toml::Value::try_from(&p).unwrap(), &mut out);
        out.dedup();
        out
    }

    #[test]
    fn every_numeric_key_has_one_entry_with_a_unit_words_and_a_range_holding_its_default() {
        let keys = numeric_keys();
        let listed: Vec<&str> = PLANT_KEYS
            .iter()
            .map(|k| k.key)
            .chain(LOAD_KEYS.iter().map(|k| k.key))
            .collect();
        let mut sorted = listed.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), listed.len(), "a key listed twice");
        let mut want: Vec<&str> = keys.iter().map(String::as_str).collect();
        want.sort_unstable();
        assert_eq!(
            sorted, want,
            "the tables and the structs' numeric fields differ"
        );
        let p = PlantParams::default();
        for k in PLANT_KEYS {
            assert!(k.allows((k.get)(&p)), "{k:?} refuses its default");
            assert!(
                k.min < k.max && k.min.is_finite() && k.max.is_finite(),
                "{k:?}"
            );
            assert!(!k.words.is_empty(), "{k:?}");
        }
        for k in LOAD_KEYS {
            assert!(
                k.allows((k.get)(&Load::default())),
                "{k:?} refuses its default"
            );
            assert!(k.min < k.max && !k.words.is_empty(), "{k:?}");
        }
    }

    #[test]
    fn each_range_is_what_validate_refuses_at_both_ends() {
        // Just outside each end, the validation names the key and the table's range.
        for k in PLANT_KEYS {
            for v in [
                k.min - k.min.abs().max(1e-300) * 1e-3,
                k.max * 1.001,
                f64::NAN,
            ] {
                let mut p = PlantParams::default();
                let toml::Value::Table(mut t) = toml::Value::try_from(&p).unwrap() else {
                    unreachable!()
                };
                let (sec, name) = k.key.split_once('.').unwrap();
                t[sec].as_table_mut().unwrap()[name] = toml::Value::Float(v);
                p = toml::Value::Table(t).try_into().unwrap();
                assert_eq!((k.get)(&p).to_bits(), v.to_bits(), "{}", k.key);
                let e = p.validate().unwrap_err().to_string();
                assert!(
                    e.contains(k.key) && e.ends_with(&format!("allowed {}", k.allowed())),
                    "{}: {e}",
                    k.key
                );
            }
        }
    }

    #[test]
    fn the_two_refusals_of_gamma_c_give_one_range() {
        let range = |v: f64| {
            let mut p = PlantParams::default();
            p.gas.gamma_c = v;
            let e = p.validate().unwrap_err().to_string();
            e.rsplit("allowed ").next().unwrap().to_string()
        };
        assert_eq!(range(1.005), "[1.01, 1.67]");
        assert_eq!(range(1.69), "[1.01, 1.67]");
        let mut p = PlantParams::default();
        p.gas.gamma_c = 5.0 / 3.0;
        p.validate().unwrap();
    }

    #[test]
    fn reservoir_and_pump_keys_have_bounds() {
        for (set, key) in [
            (
                (|p: &mut PlantParams| p.reservoir.initial_temperature_k = 1.0)
                    as fn(&mut PlantParams),
                "reservoir.initial_temperature_k",
            ),
            (
                |p| p.reservoir.initial_temperature_k = 1e9,
                "reservoir.initial_temperature_k",
            ),
            (
                |p| p.pump.cracking_pa = 9_223_372_036_854_775_807.0,
                "pump.cracking_pa",
            ),
            (
                |p| p.exhaust_valve.spring_n_per_m = 0.0,
                "exhaust_valve.spring_n_per_m",
            ),
            (
                |p| p.combustion.heating_value_j_per_kg = 0.0,
                "combustion.heating_value_j_per_kg",
            ),
        ] {
            let mut p = PlantParams::default();
            set(&mut p);
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
    }

    #[test]
    fn a_section_is_written_and_read_by_name() {
        assert_eq!(PlantParams::SECTIONS.len(), 14);
        assert_eq!(PlantParams::SECTIONS[0], "ambient");
        assert!(PlantParams::SECTIONS.contains(&"loads"));
        assert_eq!(plant_key("piston.mass_kg").unwrap().unit, "kg");
        assert_eq!(plant_key("loads[0].regulator_pa").unwrap().unit, "Pa");
        assert!(plant_key("loads[x].duty").is_none() && plant_key("piston.mass").is_none());
    }

    #[test]
    fn errors_name_key_value_and_range() {
        let mut p = PlantParams::default();
        p.piston.min_volume_m3 = 2e-4;
        let msg = p.validate().unwrap_err().to_string();
        assert!(msg.contains("piston.min_volume_m3"), "{msg}");
        assert!(msg.contains("piston.max_volume_m3"), "{msg}");
        let mut p = PlantParams::default();
        p.combustion.damping_ratio = 0.5;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("combustion.damping_ratio"));
        let mut p = PlantParams::default();
        p.gas.gamma_c = 1.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("gas.gamma_c"));
        let mut p = PlantParams::default();
        p.combustion_valve.stem_radius_m = 7e-3;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stem_radius_m"));
        let mut p = PlantParams::default();
        p.exhaust_valve.cd = 1.2;
        assert!(p.validate().unwrap_err().to_string().contains("(0, 1]"));
    }
}
