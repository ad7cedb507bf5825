//! Where each quantity sits in the state vector of each configuration.

use super::words::{component as part, Quantity};
use super::Configuration;

/// Offsets of the bookkeeping integrals after [`Layout::accumulators`]. Each is the integral
/// since `t = 0` of the rate named, in SI units.
pub mod acc {
    use crate::engine::words::{component, Quantity};

    /// Mass in from the supply through the injector \[kg\].
    pub const SUPPLY_MASS: usize = 0;
    /// Enthalpy in from the supply \[J\].
    pub const SUPPLY_ENTHALPY: usize = 1;
    /// Net mass in from the atmosphere (breathe-in, pump inlet, exhaust backflow minus exhaust;
    /// in the open-chamber test also the combustion valve) \[kg\].
    pub const ATMOSPHERE_MASS: usize = 2;
    /// Net enthalpy in from the atmosphere \[J\].
    pub const ATMOSPHERE_ENTHALPY: usize = 3;
    /// Mass delivered to the reservoir through the outlet check valve \[kg\].
    pub const RESERVOIR_MASS: usize = 4;
    /// Enthalpy delivered to the reservoir \[J\].
    pub const RESERVOIR_ENTHALPY: usize = 5;
    /// Heat released by combustion into chamber c, `int Qdot_c` \[J\].
    pub const HEAT_RELEASED: usize = 6;
    /// Energy dissipated by the piston's damping \[J\].
    pub const PISTON_DAMPING: usize = 7;
    /// Energy dissipated by the exhaust valve's friction \[J\].
    pub const EXHAUST_VALVE_DAMPING: usize = 8;
    /// Work of the gas pressures on both valves \[J\] (their swept volumes are neglected, so
    /// this work enters the valves without leaving the gas: a modelling idealisation).
    pub const VALVE_PRESSURE_WORK: usize = 9;
    /// Work of the solenoid and the electromagnet on the valves \[J\].
    pub const ACTUATOR_WORK: usize = 10;
    /// Kinetic energy lost in inelastic impacts \[J\] (incremented by the reset map, not
    /// integrated: its rate is zero).
    pub const IMPACT_LOSSES: usize = 11;
    /// Number of accumulators.
    pub const COUNT: usize = 12;
    /// Their nominal magnitudes (see [`super::Layout::scales`]).
    pub const SCALES: [f64; COUNT] = [
        1e-4, 100.0, 1e-4, 100.0, 1e-4, 100.0, 100.0, 10.0, 1.0, 1.0, 1.0, 10.0,
    ];
    /// Each in plain words.
    pub const QUANTITIES: [Quantity; COUNT] = {
        const fn q(what: &'static str) -> Quantity {
            Quantity::of(component::BALANCES, what)
        }
        [
            q("mass in from the supply (integral of mdot_inj, kg)"),
            q("enthalpy in from the supply (J)"),
            q("net mass in from the atmosphere (kg)"),
            q("net enthalpy in from the atmosphere (J)"),
            q("mass delivered to the reservoir (integral of mdot_5, kg)"),
            q("enthalpy delivered to the reservoir (J)"),
            q("heat released by combustion (integral of Qdot_c, J)"),
            q("energy dissipated by the piston's damping (J)"),
            q("energy dissipated by the exhaust valve's friction (J)"),
            q("work of the gas pressures on the valves (J)"),
            q("work of the solenoid and the electromagnet (J)"),
            q("kinetic energy lost in impacts (J)"),
        ]
    };
    /// Their state names.
    pub const NAMES: [&str; COUNT] = [
        "supply_mass_in_kg",
        "supply_enthalpy_in_j",
        "atmosphere_mass_in_kg",
        "atmosphere_enthalpy_in_j",
        "reservoir_mass_out_kg",
        "reservoir_enthalpy_out_j",
        "heat_released_j",
        "piston_damping_j",
        "exhaust_valve_damping_j",
        "valve_pressure_work_j",
        "actuator_work_j",
        "impact_losses_j",
    ];
}

/// Offsets of the supply bookkeeping integrals after [`Layout::supply_accumulators`], present
/// only with a finite reservoir. Each is the integral since `t = 0` of the rate named.
pub mod supply_acc {
    use crate::engine::words::{component, Quantity};

    /// Mass out of the reservoir to the loads \[kg\].
    pub const LOAD_MASS: usize = 0;
    /// Enthalpy out to the loads \[J\].
    pub const LOAD_ENTHALPY: usize = 1;
    /// Heat out of the reservoir through its wall to the ambient \[J\].
    pub const WALL_HEAT: usize = 2;
    /// Fuel mass in from the fuel bottle (injector fed from the reservoir) \[kg\].
    pub const FUEL_MASS: usize = 3;
    /// Enthalpy in with the fuel \[J\].
    pub const FUEL_ENTHALPY: usize = 4;
    /// Air drawn from the reservoir by the injector \[kg\].
    pub const INJECTOR_AIR_MASS: usize = 5;
    /// Mass the profile loads demanded \[kg\] (delivered or not).
    pub const DEMANDED_MASS: usize = 6;
    /// Mass the profile loads demanded and the regulator could not deliver \[kg\].
    pub const UNMET_MASS: usize = 7;
    /// Number of them.
    pub const COUNT: usize = 8;
    /// Their nominal magnitudes.
    pub const SCALES: [f64; COUNT] = [1e-4, 100.0, 100.0, 1e-4, 100.0, 1e-4, 1e-4, 1e-4];
    /// Each in plain words.
    pub const QUANTITIES: [Quantity; COUNT] = {
        const fn q(what: &'static str) -> Quantity {
            Quantity::of(component::RESERVOIR, what)
        }
        [
            q("mass out to the loads (kg)"),
            q("enthalpy out to the loads (J)"),
            q("heat out through its wall (J)"),
            q("fuel mass in from the fuel bottle (kg)"),
            q("enthalpy in with the fuel (J)"),
            q("air drawn by the injector (kg)"),
            q("mass the profile loads demanded (kg)"),
            q("mass the profile loads demanded and did not get (kg)"),
        ]
    };
    /// Their state names.
    pub const NAMES: [&str; COUNT] = [
        "load_mass_out_kg",
        "load_enthalpy_out_j",
        "wall_heat_out_j",
        "fuel_mass_in_kg",
        "fuel_enthalpy_in_j",
        "injector_air_mass_kg",
        "demanded_mass_kg",
        "unmet_mass_kg",
    ];
}

/// Index of every state of one configuration. A part that the configuration lacks is `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Number of states.
    pub dimension: usize,
    /// Chamber c: mass \[kg\] at `c`, internal energy \[J\] at `c + 1`.
    pub c: usize,
    /// Heat potential `q` \[J\] at `q`, `q'` \[W\] at `q + 1`.
    pub q: usize,
    /// Combustion valve: lift \[m\], velocity \[m/s\].
    pub combustion_valve: Option<usize>,
    /// Chamber e: mass \[kg\], internal energy \[J\].
    pub e: Option<usize>,
    /// Chamber p: mass \[kg\], internal energy \[J\].
    pub p: Option<usize>,
    /// Piston: `V_e` \[m^3\], `V_e'` \[m^3/s\].
    pub piston: Option<usize>,
    /// Exhaust valve: lift \[m\], velocity \[m/s\].
    pub exhaust_valve: Option<usize>,
    /// The finite reservoir: mass \[kg\], internal energy \[J\].
    pub reservoir: Option<usize>,
    /// First of the [`acc`] bookkeeping integrals.
    pub accumulators: usize,
    /// First of the [`supply_acc`] integrals (with a finite reservoir).
    pub supply_accumulators: Option<usize>,
    /// State names with units.
    pub names: Vec<&'static str>,
    /// Each state in plain words: its component, what it is, its symbol and unit (for
    /// messages; see [`super::words`]).
    pub quantities: Vec<Quantity>,
    /// Nominal magnitude of each state in its unit (the integrator's absolute tolerance is
    /// `atol` times this): 1e-5 kg for a chamber's mass, 1e-4 m^3 for `V_e`, ...
    pub scales: Vec<f64>,
}

impl Layout {
    /// The layout of a configuration.
    pub fn new(configuration: Configuration) -> Self {
        Layout::with_reservoir(configuration, false)
    }

    /// The layout of a configuration, with a finite reservoir's state (whole device only).
    pub fn with_reservoir(configuration: Configuration, reservoir: bool) -> Self {
        use part::*;
        let mut names: Vec<&'static str> = vec!["mc_kg", "uc_j", "q_j", "q_dot_w"];
        let mut scales: Vec<f64> = vec![1e-5, 1.0, 100.0, 1e4];
        let mut quantities: Vec<Quantity> = vec![
            Quantity::of(COMBUSTION_CHAMBER, "gas mass (m_c, kg)"),
            Quantity::of(COMBUSTION_CHAMBER, "gas internal energy (U_c, J)"),
            Quantity::of(COMBUSTION, "heat-release potential (q, J)"),
            Quantity::of(COMBUSTION, "heat-release potential rate (q', W)"),
        ];
        let mut take = |n: &[&'static str], s: &[f64], q: &[Quantity]| {
            let i = names.len();
            names.extend_from_slice(n);
            scales.extend_from_slice(s);
            quantities.extend_from_slice(q);
            i
        };
        let has_valve = configuration != Configuration::Chamber;
        let device = configuration == Configuration::Device;
        let combustion_valve = has_valve.then(|| {
            take(
                &["xv_m", "xv_dot_m_per_s"],
                &[1e-3, 1.0],
                &[
                    Quantity::of(COMBUSTION_VALVE, "lift (x_v, m)"),
                    Quantity::of(COMBUSTION_VALVE, "velocity (x_v', m/s)"),
                ],
            )
        });
        let e = device.then(|| {
            take(
                &["me_kg", "ue_j"],
                &[1e-5, 1.0],
                &[
                    Quantity::of(EXPANSION_CHAMBER, "gas mass (m_e, kg)"),
                    Quantity::of(EXPANSION_CHAMBER, "gas internal energy (U_e, J)"),
                ],
            )
        });
        let p = device.then(|| {
            take(
                &["mp_kg", "up_j"],
                &[1e-4, 10.0],
                &[
                    Quantity::of(PUMP_CHAMBER, "gas mass (m_p, kg)"),
                    Quantity::of(PUMP_CHAMBER, "gas internal energy (U_p, J)"),
                ],
            )
        });
        let piston = device.then(|| {
            take(
                &["ve_m3", "ve_dot_m3_per_s"],
                &[1e-4, 1e-2],
                &[
                    Quantity::of(PISTON, "position (expansion chamber volume V_e, m^3)"),
                    Quantity::of(
                        PISTON,
                        "volume rate (expansion chamber volume rate V_e', m^3/s)",
                    ),
                ],
            )
        });
        let exhaust_valve = device.then(|| {
            take(
                &["xev_m", "xev_dot_m_per_s"],
                &[1e-3, 1.0],
                &[
                    Quantity::of(EXHAUST_VALVE, "lift (x_ev, m)"),
                    Quantity::of(EXHAUST_VALVE, "velocity (x_ev', m/s)"),
                ],
            )
        });
        let reservoir = (device && reservoir).then(|| {
            take(
                &["mr_kg", "ur_j"],
                &[1e-3, 100.0],
                &[
                    Quantity::of(RESERVOIR, "air mass (m_r, kg)"),
                    Quantity::of(RESERVOIR, "air internal energy (U_r, J)"),
                ],
            )
        });
        let accumulators = take(&acc::NAMES, &acc::SCALES, &acc::QUANTITIES);
        let supply_accumulators = reservoir.is_some().then(|| {
            take(
                &supply_acc::NAMES,
                &supply_acc::SCALES,
                &supply_acc::QUANTITIES,
            )
        });
        Layout {
            dimension: names.len(),
            c: 0,
            q: 2,
            combustion_valve,
            e,
            p,
            piston,
            exhaust_valve,
            reservoir,
            accumulators,
            supply_accumulators,
            names,
            quantities,
            scales,
        }
    }
}
