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

#[cfg(test)]
mod tests {
    use super::*;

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
}
