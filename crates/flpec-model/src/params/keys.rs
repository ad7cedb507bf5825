//! The one owner of every plant key's unit, words and allowed range: [`PLANT_KEYS`] for the
//! sections of [`PlantParams`], [`LOAD_KEYS`] for each `[[loads]]` entry. [`PlantParams::validate`]
//! checks every value against its entry here, a scenario's plausibility check and the FMU's
//! declared `min`/`max` ask [`plant_key`], and no other layer keeps a range of its own.
//!
//! One range per key, chosen for the physics: a ratio of specific heats lies in [1.01, 5/3]
//! (a monatomic gas at the top, rounded up to 1.67), temperatures of the boundaries and the
//! reservoir in [150, 600] K, pressures in [10 kPa, 100 MPa]. A size, mass, force or rate
//! with no sharper physical bound lies within 1000x of its default either way (three orders
//! of magnitude cover every device of this kind that could be built: a piston of 0.5 g to
//! 500 kg, a chamber of 0.0085 cm^3 to 8.5 l), which refuses values that would only fail
//! later inside the integrator (`piston.mass_kg = 1e308`). A key whose zero means a part
//! that is off (an orifice closed, a valve without latch, an adiabatic wall, an undamped
//! piston) takes 0; one whose zero is no device at all (a chamber of no volume, a valve spring
//! of no stiffness) does not.
//!
//! ```
//! use flpec_model::params::{plant_key, PlantParams};
//! let k = plant_key("gas.gamma_c").unwrap();
//! assert_eq!(k.allowed(), "[1.01, 1.67]");
//! let mut p = PlantParams::default();
//! p.gas.gamma_c = 1.005;
//! let low = p.validate().unwrap_err().to_string();
//! p.gas.gamma_c = 1.69;
//! let high = p.validate().unwrap_err().to_string();
//! assert!(low.ends_with("allowed [1.01, 1.67]") && high.ends_with("allowed [1.01, 1.67]"));
//! assert_eq!(plant_key("loads[2].duty").unwrap().key, "loads.duty");
//! ```

use super::{Load, PlantParams};

/// One key: its unit, what it is, its allowed range, and where its value is in the `T` that
/// holds it (the plant's keys here; the scenario's own sections use it too, in `flpec-sim`).
#[derive(Clone, Copy)]
pub struct KeySpec<T: 'static> {
    /// The dotted key (`"gas.gamma_c"`); a load's key as `"loads.cd_area_m2"` (each
    /// `loads[i].cd_area_m2`).
    pub key: &'static str,
    /// The unit symbol (`"Pa"`, `"J/(kg.K)"`), `""` for a dimensionless key. It agrees with the
    /// unit the key's name ends in.
    pub unit: &'static str,
    /// What it is, in words, with the paper's symbol.
    pub words: &'static str,
    /// The least allowed value.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// The greatest allowed value.
    pub max: f64,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
    /// The value in the parameters.
    pub get: fn(&T) -> f64,
}

impl<T> core::fmt::Debug for KeySpec<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} = {} {}", self.key, self.allowed(), self.words)
    }
}

/// A key as the lookup answers it, whatever struct holds its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyRange {
    /// The dotted key, loads as `"loads.NAME"`.
    pub key: &'static str,
    /// The unit symbol, `""` when dimensionless.
    pub unit: &'static str,
    /// What it is, in words.
    pub words: &'static str,
    /// The least allowed value.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// The greatest allowed value.
    pub max: f64,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
}

impl KeyRange {
    /// Whether `v` is finite and within the range.
    pub fn allows(&self, v: f64) -> bool {
        let lo = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        let hi = if self.max_inclusive {
            v <= self.max
        } else {
            v < self.max
        };
        v.is_finite() && lo && hi
    }

    /// The range as messages write it: `[1.01, 1.67]`, `(0, 1]`, `[0.0005, 500] kg`.
    pub fn allowed(&self) -> String {
        let (l, h) = (
            if self.min_inclusive { '[' } else { '(' },
            if self.max_inclusive { ']' } else { ')' },
        );
        let range = format!("{l}{}, {}{h}", compact(self.min), compact(self.max));
        if self.unit.is_empty() {
            range
        } else {
            format!("{range} {}", self.unit)
        }
    }
}

impl<T> KeySpec<T> {
    /// A key allowed in `[min, max]`.
    pub const fn closed(
        key: &'static str,
        unit: &'static str,
        words: &'static str,
        min: f64,
        max: f64,
        get: fn(&T) -> f64,
    ) -> KeySpec<T> {
        closed(key, unit, words, min, max, get)
    }
    /// A key allowed in `(0, max]`: positive, however small.
    pub const fn positive_to(
        key: &'static str,
        unit: &'static str,
        words: &'static str,
        max: f64,
        get: fn(&T) -> f64,
    ) -> KeySpec<T> {
        positive_to(key, unit, words, max, get)
    }
    /// The key without where its value is.
    pub fn range(&self) -> KeyRange {
        KeyRange {
            key: self.key,
            unit: self.unit,
            words: self.words,
            min: self.min,
            min_inclusive: self.min_inclusive,
            max: self.max,
            max_inclusive: self.max_inclusive,
        }
    }
    /// Whether `v` is finite and within the range.
    pub fn allows(&self, v: f64) -> bool {
        self.range().allows(v)
    }
    /// The range as messages write it ([`KeyRange::allowed`]).
    pub fn allowed(&self) -> String {
        self.range().allowed()
    }
}

/// A number as a person writes it: `0.045`, `6e5`, `1e308`, never 300 digits.
pub fn compact(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `[min, max]`.
const fn closed<T>(
    key: &'static str,
    unit: &'static str,
    words: &'static str,
    min: f64,
    max: f64,
    get: fn(&T) -> f64,
) -> KeySpec<T> {
    KeySpec {
        key,
        unit,
        words,
        min,
        min_inclusive: true,
        max,
        max_inclusive: true,
        get,
    }
}

/// `(0, max]`: a coefficient that is positive, however small.
const fn positive_to<T>(
    key: &'static str,
    unit: &'static str,
    words: &'static str,
    max: f64,
    get: fn(&T) -> f64,
) -> KeySpec<T> {
    KeySpec {
        min: 0.0,
        min_inclusive: false,
        ..closed(key, unit, words, 0.0, max, get)
    }
}

const GAMMA: (f64, f64) = (1.01, 1.67);
const TEMPERATURE_K: (f64, f64) = (150.0, 600.0);
const PRESSURE_PA: (f64, f64) = (1e4, 1e8);

/// Every key of the plant's sections (not the loads: [`LOAD_KEYS`]), in the order of the
/// structs' fields.
#[rustfmt::skip]
pub const PLANT_KEYS: &[KeySpec<PlantParams>] = &[
    closed("ambient.pressure_pa", "Pa", "P_atm, the atmosphere's pressure, absolute (a boundary)", 1e4, 2e5, |p| p.ambient.pressure_pa),
    closed("ambient.temperature_k", "K", "T_atm, the atmosphere's temperature", TEMPERATURE_K.0, TEMPERATURE_K.1, |p| p.ambient.temperature_k),
    closed("supply.pressure_pa", "Pa", "P_s, the supply's pressure, absolute (a boundary)", PRESSURE_PA.0, PRESSURE_PA.1, |p| p.supply.pressure_pa),
    closed("supply.temperature_k", "K", "T_s, the supply's temperature", TEMPERATURE_K.0, TEMPERATURE_K.1, |p| p.supply.temperature_k),
    closed("gas.gamma_c", "", "gamma_c, the ratio of specific heats of the combustion chamber's gas", GAMMA.0, GAMMA.1, |p| p.gas.gamma_c),
    closed("gas.gamma_e", "", "gamma_e, the ratio of specific heats of the expansion chamber's gas", GAMMA.0, GAMMA.1, |p| p.gas.gamma_e),
    closed("gas.gamma_p", "", "gamma_p, the ratio of specific heats of the pump chamber's air", GAMMA.0, GAMMA.1, |p| p.gas.gamma_p),
    closed("gas.gamma_atmosphere", "", "the ratio of specific heats of the atmosphere's air", GAMMA.0, GAMMA.1, |p| p.gas.gamma_atmosphere),
    closed("gas.gamma_supply", "", "the ratio of specific heats of the supply's mixture", GAMMA.0, GAMMA.1, |p| p.gas.gamma_supply),
    closed("gas.r_j_per_kg_k", "J/(kg.K)", "r, the specific gas constant of every gas (from a heavy molecule to hydrogen's 4124)", 50.0, 5000.0, |p| p.gas.r_j_per_kg_k),
    closed("combustion_chamber.volume_m3", "m3", "V_c, the combustion chamber's volume", 8.5e-9, 8.5e-3, |p| p.combustion_chamber.volume_m3),
    closed("injector.cd_area_m2", "m2", "Cd a_inj, the injector's effective area (0: closed)", 0.0, 6.5e-4, |p| p.injector.cd_area_m2),
    closed("injector.fuel_mass_fraction", "", "the fuel's mass fraction of the mixture drawn from the reservoir", 1e-3, 0.5, |p| p.injector.fuel_mass_fraction),
    closed("reservoir.volume_m3", "m3", "V_r, the reservoir's volume (0: an infinite reservoir at supply.pressure_pa)", 0.0, 1.0, |p| p.reservoir.volume_m3),
    closed("reservoir.initial_pressure_pa", "Pa", "P_r(0), the reservoir's pressure at the start, absolute", PRESSURE_PA.0, PRESSURE_PA.1, |p| p.reservoir.initial_pressure_pa),
    closed("reservoir.initial_temperature_k", "K", "T_r(0), the reservoir's temperature at the start", TEMPERATURE_K.0, TEMPERATURE_K.1, |p| p.reservoir.initial_temperature_k),
    closed("reservoir.wall_conductance_w_per_k", "W/K", "G_r, the reservoir wall's conductance to the ambient (0: adiabatic)", 0.0, 1e3, |p| p.reservoir.wall_conductance_w_per_k),
    closed("breathe_in.cd_area_m2", "m2", "Cd a_1, the breathe-in check valve's effective area (0: closed)", 0.0, 1e-2, |p| p.breathe_in.cd_area_m2),
    closed("combustion.heating_value_j_per_kg", "J/kg", "dH_r, the heat of reaction per kg of stoichiometric mixture, (11)", 2.787e3, 2.787e9, |p| p.combustion.heating_value_j_per_kg),
    closed("combustion.k_per_s", "1/s", "K, the pre-exponential factor of the rate (18)", 21.4, 2.14e7, |p| p.combustion.k_per_s),
    closed("combustion.a_k", "K", "A, the activation temperature of the rate (18) (0: a rate independent of temperature)", 0.0, 2.2e6, |p| p.combustion.a_k),
    closed("combustion.damping_ratio", "", "xi, the damping ratio of the second-order law (17), at least 1 (the reaction is irreversible, paper after (17))", 1.0, 1e3, |p| p.combustion.damping_ratio),
    closed("combustion_valve.head_radius_m", "m", "r_v, the combustion valve's head radius", 6.35e-6, 6.35, |p| p.combustion_valve.head_radius_m),
    closed("combustion_valve.stem_radius_m", "m", "r_v,stem, the combustion valve's stem radius", 2e-6, 2.0, |p| p.combustion_valve.stem_radius_m),
    closed("combustion_valve.max_lift_m", "m", "x_v,max, the combustion valve's lift stop", 3e-6, 3.0, |p| p.combustion_valve.max_lift_m),
    closed("combustion_valve.mass_kg", "kg", "m_cv, the combustion valve's mass", 1.5e-5, 15.0, |p| p.combustion_valve.mass_kg),
    closed("combustion_valve.latch_force_n", "N", "F_M0, the latch force on the seat (0: no latch)", 0.0, 1.2e5, |p| p.combustion_valve.latch_force_n),
    closed("combustion_valve.latch_decay_m", "m", "delta_M, the gap over which the latch force falls to a quarter", 5e-7, 0.5, |p| p.combustion_valve.latch_decay_m),
    closed("combustion_valve.em_force_n", "N", "F_EM, the electromagnet's closing force (0: none)", 0.0, 1.2e5, |p| p.combustion_valve.em_force_n),
    positive_to("combustion_valve.cd", "", "Cd_2, the combustion valve's discharge coefficient", 1.0, |p| p.combustion_valve.cd),
    closed("exhaust_valve.head_radius_m", "m", "r_ex, the exhaust valve's head radius", 5e-6, 5.0, |p| p.exhaust_valve.head_radius_m),
    closed("exhaust_valve.stem_radius_m", "m", "r_ex,stem, the exhaust valve's stem radius", 1.5e-6, 1.5, |p| p.exhaust_valve.stem_radius_m),
    closed("exhaust_valve.max_lift_m", "m", "x_ev,max, the exhaust valve's lift stop", 3e-6, 3.0, |p| p.exhaust_valve.max_lift_m),
    closed("exhaust_valve.mass_kg", "kg", "m_ev, the exhaust valve's mass", 1e-5, 10.0, |p| p.exhaust_valve.mass_kg),
    closed("exhaust_valve.spring_n_per_m", "N/m", "k_ev, the exhaust valve's return spring (it closes the valve)", 2.0, 2e6, |p| p.exhaust_valve.spring_n_per_m),
    closed("exhaust_valve.preload_m", "m", "x_ev0, the return spring's pre-compression (0: none)", 0.0, 5.0, |p| p.exhaust_valve.preload_m),
    closed("exhaust_valve.damping_n_s_per_m", "N.s/m", "b_ev, the exhaust valve's viscous friction (0: frictionless)", 0.0, 2e3, |p| p.exhaust_valve.damping_n_s_per_m),
    closed("exhaust_valve.solenoid_force_n", "N", "F_sol,on, the solenoid's opening force while commanded on (it opens the valve)", 0.04, 4e4, |p| p.exhaust_valve.solenoid_force_n),
    positive_to("exhaust_valve.cd", "", "Cd_3, the exhaust valve's discharge coefficient", 1.0, |p| p.exhaust_valve.cd),
    closed("piston.area_m2", "m2", "A, the liquid piston's cross-section", 2.5e-6, 2.5, |p| p.piston.area_m2),
    closed("piston.mass_kg", "kg", "M, the liquid slug's mass", 5e-4, 500.0, |p| p.piston.mass_kg),
    closed("piston.stiffness_n_per_m", "N/m", "k, the diaphragms' stiffness", 8.0, 8e6, |p| p.piston.stiffness_n_per_m),
    closed("piston.damping_ratio", "", "zeta, the piston's damping ratio, b = 2 zeta sqrt(k M) (0: undamped)", 0.0, 10.0, |p| p.piston.damping_ratio),
    closed("piston.relaxed_volume_m3", "m3", "V_e,rlx, the expansion volume with the diaphragms unstretched", 5e-9, 5e-3, |p| p.piston.relaxed_volume_m3),
    closed("piston.min_volume_m3", "m3", "V_e,min, the expansion volume's end stop", 1e-9, 1e-3, |p| p.piston.min_volume_m3),
    closed("piston.max_volume_m3", "m3", "V_e,max, the expansion volume's end stop", 1.35e-7, 0.135, |p| p.piston.max_volume_m3),
    closed("pump.dead_volume_m3", "m3", "V_p,dead, the pump chamber's dead volume", 1.1e-8, 1.1e-2, |p| p.pump.dead_volume_m3),
    closed("pump.inlet_cd_area_m2", "m2", "Cd a_4, the inlet check valve's effective area (0: closed)", 0.0, 0.1, |p| p.pump.inlet_cd_area_m2),
    closed("pump.outlet_cd_area_m2", "m2", "Cd a_5, the outlet check valve's effective area (0: closed)", 0.0, 6e-2, |p| p.pump.outlet_cd_area_m2),
    closed("pump.cracking_pa", "Pa", "the check valves' cracking pressure (0: none; at most 10 bar, above which a valve never opens in this device)", 0.0, 1e6, |p| p.pump.cracking_pa),
    closed("flow.regularisation_band", "", "the orifice law's laminar band, a fraction of the upstream pressure (MODEL.md 7)", 5e-6, 0.1, |p| p.flow.regularisation_band),
];

/// Every numeric key of one `[[loads]]` entry, `loads[i].NAME` in messages.
#[rustfmt::skip]
pub const LOAD_KEYS: &[KeySpec<Load>] = &[
    closed("loads.cd_area_m2", "m2", "Cd a, the load orifice's effective area (orifice, switched; 0: closed)", 0.0, 1e-4, |l| l.cd_area_m2),
    closed("loads.period_s", "s", "the switched load's period", 5e-4, 1e4, |l| l.period_s),
    closed("loads.duty", "", "the fraction of the period a switched load is open", 0.0, 1.0, |l| l.duty),
    closed("loads.phase_s", "s", "the time of a switched load's first opening", 0.0, 1e4, |l| l.phase_s),
    closed("loads.regulator_pa", "Pa", "the profile load's regulator outlet pressure, absolute", PRESSURE_PA.0, PRESSURE_PA.1, |l| l.regulator_pa),
];

/// The unit, words and range of a plant key: dotted (`"piston.mass_kg"`), a load's as
/// `"loads[i].NAME"` or `"loads.NAME"`; `None` for a key the plant does not have.
pub fn plant_key(key: &str) -> Option<KeyRange> {
    if let Some(rest) = key.strip_prefix("loads") {
        let name = match rest.strip_prefix('[') {
            Some(r) => {
                let (index, name) = r.split_once("].")?;
                index.parse::<usize>().ok()?;
                name
            }
            None => rest.strip_prefix('.')?,
        };
        return LOAD_KEYS
            .iter()
            .find(|k| k.key.strip_prefix("loads.") == Some(name))
            .map(KeySpec::range);
    }
    PLANT_KEYS.iter().find(|k| k.key == key).map(KeySpec::range)
}
