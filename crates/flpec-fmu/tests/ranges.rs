//! Declared ranges: every parameter whose owner's table (`flpec_sim::scenario::key_info`)
//! states a fixed range carries it as `min`/`max` in `modelDescription.xml`, for both FMI
//! versions, and its start value lies inside it (what an importer checks before it runs).

use flpec_fmu::describe::model_description;
use flpec_fmu::model::{Role, Ty};
use flpec_fmu::{Fmi, Model};
use flpec_sim::scenario::key_info;
use flpec_sim::Scenario;

fn model(name: &str) -> Model {
    Model::new(&Scenario::load(name, &[]).unwrap(), false).unwrap()
}

#[test]
fn parameters_declare_their_owners_range() {
    for name in ["closed-loop", "fill"] {
        let m = model(name);
        let mut declared = 0;
        for v in m.vars.iter().filter(|v| v.role == Role::Parameter) {
            let Some(info) = key_info(&v.name) else {
                assert_eq!((v.min, v.max), (None, None), "{}", v.name);
                continue;
            };
            if v.ty == Ty::Real {
                assert_eq!((v.min, v.max), (info.min, info.max), "{}", v.name);
            }
            if let Some(lo) = v.min {
                assert!(v.start >= lo, "{name}: {} = {} below {lo}", v.name, v.start);
                declared += 1;
            }
            if let Some(hi) = v.max {
                assert!(v.start <= hi, "{name}: {} = {} above {hi}", v.name, v.start);
            }
        }
        assert!(declared > 40, "{name}: {declared} parameters with a range");
    }
}

#[test]
fn both_versions_write_the_range_as_attributes() {
    let m = model("closed-loop");
    for fmi in [Fmi::V2, Fmi::V3] {
        let xml = model_description(&m, fmi, "token");
        let line = xml
            .lines()
            .find(|l| l.contains(r#"name="gas.gamma_c""#))
            .expect("gas.gamma_c is a parameter");
        assert_eq!(attribute(line, "min"), Some(1.01), "{line}");
        assert_eq!(attribute(line, "max"), Some(1.67), "{line}");
        assert!(!line.contains("scenario key"), "the owner's words: {line}");
        let line = xml
            .lines()
            .find(|l| l.contains(r#"name="piston.mass_kg""#))
            .unwrap();
        assert!(line.contains(r#"unit="kg""#), "{line}");
        assert_eq!(attribute(line, "min"), Some(0.0005), "{line}");
        assert_eq!(attribute(line, "max"), Some(500.0), "{line}");
    }
}

/// The number in ` NAME="..."` on `line`.
fn attribute(line: &str, name: &str) -> Option<f64> {
    let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = start + line[start..].find('"')?;
    line[start..end].parse().ok()
}
