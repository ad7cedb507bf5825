//! The file layout of a [`Scenario`]: its own sections and the plant's side by side at the top
//! level (`[simulation]`, `[piston]`, `[gas]`, ..., `[controller]`), while the struct holds
//! the plant's as one [`PlantParams`]. serde's `flatten` would give that layout, but not
//! together with `deny_unknown_fields`, so the two impls are written here: each reads or
//! writes the scenario's own fields by name and hands every other top-level name to the plant
//! ([`PlantParams::deserialize_section`], [`PlantParams::serialize_sections`]), which knows its
//! sections from one list. A name that neither takes is an unknown key, refused with every
//! allowed name listed; the order of a written file is the order of [`FIELDS`].

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use flpec_model::PlantParams;

use super::{Kind, Scenario};

/// The scenario's own fields before the plant's sections, in file order.
const BEFORE: [&str; 5] = ["name", "description", "kind", "simulation", "schedule"];
/// The scenario's own fields after the plant's sections, in file order.
const AFTER: [&str; 4] = ["sensors", "controller", "faults", "hil"];
const N: usize = BEFORE.len() + PlantParams::SECTIONS.len() + AFTER.len();

/// Every top-level name of a scenario file, in the order a file is written.
pub const FIELDS: [&str; N] = {
    let mut out = [""; N];
    let mut i = 0;
    while i < BEFORE.len() {
        out[i] = BEFORE[i];
        i += 1;
    }
    let mut j = 0;
    while j < PlantParams::SECTIONS.len() {
        out[i] = PlantParams::SECTIONS[j];
        i += 1;
        j += 1;
    }
    let mut k = 0;
    while k < AFTER.len() {
        out[i] = AFTER[k];
        i += 1;
        k += 1;
    }
    out
};

impl Serialize for Scenario {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Scenario", N)?;
        s.serialize_field("name", &self.name)?;
        s.serialize_field("description", &self.description)?;
        s.serialize_field("kind", &self.kind)?;
        s.serialize_field("simulation", &self.simulation)?;
        s.serialize_field("schedule", &self.schedule)?;
        self.plant.serialize_sections(&mut s)?;
        s.serialize_field("sensors", &self.sensors)?;
        s.serialize_field("controller", &self.controller)?;
        s.serialize_field("faults", &self.faults)?;
        if self.hil.is_default() {
            s.skip_field("hil")?;
        } else {
            s.serialize_field("hil", &self.hil)?;
        }
        s.end()
    }
}

impl<'de> Deserialize<'de> for Scenario {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_struct("Scenario", &FIELDS, ScenarioVisitor)
    }
}

struct ScenarioVisitor;

impl<'de> Visitor<'de> for ScenarioVisitor {
    type Value = Scenario;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a scenario table")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Scenario, A::Error> {
        // Every section defaulted; `name` and `kind` must be given.
        let mut s = Scenario::default_for(Kind::ClosedLoop);
        let (mut name, mut kind) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "name" => name = Some(map.next_value()?),
                "description" => s.description = map.next_value()?,
                "kind" => kind = Some(map.next_value()?),
                "simulation" => s.simulation = map.next_value()?,
                "schedule" => s.schedule = map.next_value()?,
                "sensors" => s.sensors = map.next_value()?,
                "controller" => s.controller = map.next_value()?,
                "faults" => s.faults = map.next_value()?,
                "hil" => s.hil = map.next_value()?,
                other => {
                    if !s.plant.deserialize_section(other, &mut map)? {
                        // Refused as its value is read, so that the error's path is the name.
                        map.next_value_seed(Unknown(other))?;
                    }
                }
            }
        }
        s.name = name.ok_or_else(|| de::Error::missing_field("name"))?;
        s.kind = kind.ok_or_else(|| de::Error::missing_field("kind"))?;
        Ok(s)
    }
}

/// A top-level name no section takes: reading its value is the `unknown field` error.
struct Unknown<'a>(&'a str);

impl<'de> de::DeserializeSeed<'de> for Unknown<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, _: D) -> Result<(), D::Error> {
        Err(de::Error::unknown_field(self.0, &FIELDS))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_writes_the_file_it_read_and_reads_it_back_equal() {
        for (name, _) in super::super::BUILT_IN {
            let s = Scenario::load(name, &[]).unwrap();
            let text = s.to_toml();
            let back = Scenario::from_toml("written", &text, &[]).unwrap();
            assert_eq!(back.plant, s.plant, "{name}");
            assert_eq!(back.to_toml(), text, "{name}");
            // The plant's sections at the top level, between the scenario's own.
            let table: toml::Table = text.parse().unwrap();
            for sec in ["piston", "gas", "controller", "simulation"] {
                assert!(table.contains_key(sec), "{name}: no [{sec}]");
            }
            assert!(!table.contains_key("plant"), "{name}");
        }
    }

    #[test]
    fn an_unknown_top_level_name_is_refused_with_every_allowed_name() {
        let e = Scenario::from_toml(
            "f.toml",
            "name = \"x\"\nkind = \"closed-loop\"\n[pistn]\nmass_kg = 1\n",
            &[],
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("f.toml: pistn: unknown field `pistn`"), "{e}");
        for sec in FIELDS {
            assert!(e.contains(&format!("`{sec}`")), "{sec} not named: {e}");
        }
    }

    #[test]
    fn the_file_order_is_the_scenarios_own_around_the_plants() {
        assert_eq!(FIELDS[..5], BEFORE);
        assert_eq!(
            FIELDS[5..5 + PlantParams::SECTIONS.len()],
            *PlantParams::SECTIONS
        );
        assert_eq!(FIELDS[N - 4..], AFTER);
    }
}
