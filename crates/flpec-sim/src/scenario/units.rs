//! The unit of a scenario key, read from its name: units are in key names (`mass_kg`,
//! `pressure_pa`, `stiffness_n_per_m`), and this is the one table that spells each name
//! ending out as a unit symbol, the quantity it measures and its SI base-unit exponents (what
//! an FMU's `modelDescription.xml` declares for every parameter and output).

/// A unit as a key name ends in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeyUnit {
    /// The key's ending, without the leading `_` (`"n_per_m"`).
    pub suffix: &'static str,
    /// The unit symbol (`"N/m"`).
    pub symbol: &'static str,
    /// What it measures, in words (`"stiffness"`).
    pub quantity: &'static str,
    /// SI base-unit exponents: kg, m, s, K.
    pub base: [i8; 4],
}

const fn u(
    suffix: &'static str,
    symbol: &'static str,
    quantity: &'static str,
    base: [i8; 4],
) -> KeyUnit {
    KeyUnit {
        suffix,
        symbol,
        quantity,
        base,
    }
}

/// Every unit a key name may end in, longest endings first (so `_n_per_m` wins over `_m`).
pub const KEY_UNITS: [KeyUnit; 24] = [
    u("j_per_kg_k", "J/(kg.K)", "specific heat", [0, 2, -2, -1]),
    u("kg_per_s", "kg/s", "mass flow", [1, 0, -1, 0]),
    u("m3_per_s", "m3/s", "volume flow", [0, 3, -1, 0]),
    u("n_s_per_m", "N.s/m", "damping coefficient", [1, 0, -1, 0]),
    u(
        "s_per_pa",
        "s/Pa",
        "gain (time per pressure)",
        [-1, 1, 3, 0],
    ),
    u("pa_per_s", "Pa/s", "pressure rate", [1, -1, -3, 0]),
    u("j_per_kg", "J/kg", "specific energy", [0, 2, -2, 0]),
    u("w_per_k", "W/K", "thermal conductance", [1, 2, -3, -1]),
    u("n_per_m", "N/m", "stiffness", [1, 0, -2, 0]),
    u("m_per_s", "m/s", "velocity", [0, 1, -1, 0]),
    u("kg_per_m3", "kg/m3", "density", [1, -3, 0, 0]),
    u("per_s", "1/s", "rate", [0, 0, -1, 0]),
    u("pa", "Pa", "pressure", [1, -1, -2, 0]),
    u("kg", "kg", "mass", [1, 0, 0, 0]),
    u("m3", "m3", "volume", [0, 3, 0, 0]),
    u("m2", "m2", "area", [0, 2, 0, 0]),
    u("hz", "Hz", "frequency", [0, 0, -1, 0]),
    u("m", "m", "length", [0, 1, 0, 0]),
    u("s", "s", "time", [0, 0, 1, 0]),
    u("k", "K", "temperature", [0, 0, 0, 1]),
    u("j", "J", "energy", [1, 2, -2, 0]),
    u("w", "W", "power", [1, 2, -3, 0]),
    u("n", "N", "force", [1, 1, -2, 0]),
    u("rad", "rad", "angle", [0, 0, 0, 0]),
];

/// The unit a key (dotted or not) or a trace column ends in; `None` for a dimensionless key
/// (`gas.gamma_c`, `simulation.rtol`, `sensors.seed`) or a 0/1 column.
///
/// ```
/// use flpec_sim::scenario::unit_of_key;
/// assert_eq!(unit_of_key("piston.stiffness_n_per_m").map(|u| u.symbol), Some("N/m"));
/// assert_eq!(unit_of_key("pc_pa").map(|u| u.symbol), Some("Pa"));
/// assert_eq!(unit_of_key("gas.gamma_c"), None);
/// ```
pub fn unit_of_key(key: &str) -> Option<KeyUnit> {
    let leaf = key.rsplit('.').next().unwrap_or(key);
    KEY_UNITS.iter().copied().find(|unit| {
        leaf.len() > unit.suffix.len() + 1
            && leaf.ends_with(unit.suffix)
            && leaf.as_bytes()[leaf.len() - unit.suffix.len() - 1] == b'_'
    })
}

/// What a scenario key's owner says of it: the plant's keys from
/// [`flpec_model::params::plant_key`] (unit, words and range), the scenario's own sections'
/// from [`super::SCENARIO_KEYS`] (the same), the controllers' from
/// `flpec_control::settings` ([`ITERATIVE_KEYS`](flpec_control::settings::ITERATIVE_KEYS),
/// [`ON_DEMAND_KEYS`](flpec_control::settings::ON_DEMAND_KEYS): unit and the range in words,
/// its ends bounded by other settings, so no fixed `min`/`max`).
#[derive(Clone, Debug, PartialEq)]
pub struct KeyInfo {
    /// The unit its name ends in (`None`: dimensionless).
    pub unit: Option<KeyUnit>,
    /// What it is, in words (the plant's), or its allowed range in words (a controller's).
    pub words: &'static str,
    /// The least allowed value, where it is a fixed number.
    pub min: Option<f64>,
    /// The greatest allowed value, where it is a fixed number.
    pub max: Option<f64>,
}

/// The owner's unit, words and range of a dotted scenario key (`piston.mass_kg`,
/// `loads[0].duty`, `simulation.rtol`, `controller.band_pa`); `None` for a key no owner table
/// lists (`sensors.seed`, `schedule.spark_s`, the `[faults]` keys: each checked in
/// `validate.rs` without a fixed range). What an FMU's `modelDescription.xml` can declare as a
/// parameter's `min`, `max` and `description`.
///
/// ```
/// use flpec_sim::scenario::key_info;
/// let k = key_info("gas.gamma_c").unwrap();
/// assert_eq!((k.min, k.max, k.unit), (Some(1.01), Some(1.67), None));
/// assert_eq!(key_info("piston.mass_kg").unwrap().unit.map(|u| u.symbol), Some("kg"));
/// assert!(key_info("controller.band_pa").unwrap().words.contains("Pa"));
/// ```
pub fn key_info(key: &str) -> Option<KeyInfo> {
    let own = super::SCENARIO_KEYS.iter().find(|k| k.key == key);
    if let Some(k) = own
        .map(|k| k.range())
        .or_else(|| flpec_model::params::plant_key(key))
    {
        return Some(KeyInfo {
            unit: unit_of_key(key),
            words: k.words,
            min: Some(k.min),
            max: Some(k.max),
        });
    }
    let name = key.strip_prefix("controller.")?;
    use flpec_control::ControllerKind as C;
    let k = [C::Iterative, C::OnDemand]
        .into_iter()
        .find_map(|kind| kind.key(name))?
        .1;
    Some(KeyInfo {
        unit: unit_of_key(key),
        words: k.allowed,
        min: None,
        max: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_plant_and_scenario_key_has_the_unit_its_name_ends_in_and_a_range() {
        use flpec_model::params::{LOAD_KEYS, PLANT_KEYS};
        let keys = PLANT_KEYS
            .iter()
            .map(|k| (k.key, k.unit))
            .chain(LOAD_KEYS.iter().map(|k| (k.key, k.unit)))
            .chain(
                crate::scenario::SCENARIO_KEYS
                    .iter()
                    .map(|k| (k.key, k.unit)),
            );
        for (key, unit) in keys {
            let info = key_info(key).unwrap_or_else(|| panic!("{key}: no owner"));
            assert_eq!(info.unit.map_or("", |u| u.symbol), unit, "{key}");
            let (lo, hi) = (info.min.unwrap(), info.max.unwrap());
            assert!(lo < hi, "{key}");
        }
    }

    #[test]
    fn every_controller_key_of_a_scenario_has_an_owner_with_a_unit_and_a_range() {
        let s = crate::Scenario::load("air-supply", &[]).unwrap();
        let toml::Value::Table(t) = toml::Value::try_from(&s.controller).unwrap() else {
            unreachable!()
        };
        let mut keys: Vec<String> = t.keys().filter(|k| *k != "type").cloned().collect();
        for k in [
            "exhaust_duration_s",
            "detection_hysteresis_pa",
            "supply_pressure_source",
        ] {
            keys.push(k.into());
        }
        for name in keys {
            let key = format!("controller.{name}");
            let info = key_info(&key).unwrap_or_else(|| panic!("{key}: no owner"));
            assert!(
                info.words.starts_with(['[', '('])
                    || info.words.starts_with("0 (")
                    || info.words.starts_with("a whole"),
                "{key}: {}",
                info.words
            );
            if let Some(u) = info.unit {
                assert!(info.words.contains(u.symbol), "{key}: {}", info.words);
            }
        }
        assert!(key_info("controller.no_such_key").is_none());
        assert_eq!(key_info("simulation.t_end_s").unwrap().max, Some(1e4));
        assert!(key_info("sensors.seed").is_none());
    }

    #[test]
    fn longest_ending_wins_and_bare_words_have_no_unit() {
        assert_eq!(
            unit_of_key("a.x_n_s_per_m").map(|u| u.symbol),
            Some("N.s/m")
        );
        assert_eq!(
            unit_of_key("a.mdot_1_kg_per_s").map(|u| u.symbol),
            Some("kg/s")
        );
        assert_eq!(unit_of_key("sensors.seed"), None);
        assert_eq!(unit_of_key("k"), None);
        assert_eq!(unit_of_key("injector.cd"), None);
        assert_eq!(unit_of_key("tc_k").map(|u| u.quantity), Some("temperature"));
    }

    #[test]
    fn every_numeric_key_of_the_closed_loop_with_a_unit_ending_is_known() {
        // A key whose last word looks like a unit but is not in the table would get none.
        let s = crate::Scenario::load("closed-loop", &[]).unwrap();
        let text = s.to_toml();
        let table: toml::Table = text.parse().unwrap();
        let mut missing = Vec::new();
        fn walk(p: &str, v: &toml::Value, missing: &mut Vec<String>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        walk(&format!("{p}.{k}"), v, missing)
                    }
                }
                toml::Value::Float(_) => {
                    let leaf = p.rsplit('.').next().unwrap_or(p);
                    let dimensionless = [
                        "rtol", "atol", "cd", "ratio", "gamma", "fraction", "band", "factor",
                    ];
                    if unit_of_key(p).is_none() && !dimensionless.iter().any(|w| leaf.contains(w)) {
                        missing.push(p.to_string());
                    }
                }
                _ => {}
            }
        }
        walk("", &toml::Value::Table(table), &mut missing);
        assert!(missing.is_empty(), "keys with no unit: {missing:?}");
    }

    #[test]
    fn the_scenarios_own_keys_hold_their_defaults_and_are_refused_outside_with_their_range() {
        let s = crate::Scenario::load("closed-loop", &[]).unwrap();
        for k in crate::scenario::SCENARIO_KEYS {
            assert!(k.allows((k.get)(&s)), "{k:?}");
            let above = k.max * 10.0 + 1.0;
            let flag = format!("{}={above:e}", k.key);
            let e = crate::Scenario::load("closed-loop", std::slice::from_ref(&flag))
                .map(|_| ())
                .unwrap_err()
                .to_string();
            assert!(e.contains(k.key), "{flag}: {e}");
        }
    }
}
