//! The engine as a study model: keys checked against the scenario at setup, the overrides of
//! a point, and the metrics of a short closed-loop run.

use flpec_sim::scenario::Override;
use flpec_study::setup::SensorSeed;
use flpec_study::{EngineModel, Model, Overrides, Point, Status, Study, Variable};

fn study(varies: &[&str], design: &str) -> Result<Study, flpec_study::StudyError> {
    let o = Overrides {
        scenario: Some("closed-loop".into()),
        sets: vec!["simulation.t_end_s=0.2".into()],
        varies: varies.iter().map(|s| s.to_string()).collect(),
        design: Some(design.into()),
        ..Overrides::default()
    };
    Study::resolve(None, &o)
}

#[test]
fn keys_are_checked_against_the_scenario() {
    let s = study(&["piston.mas_kg=0.3:1"], "grid:2").unwrap();
    let e = EngineModel::new(&s).err().unwrap().to_string();
    assert!(
        e.contains("piston.mas_kg") && e.contains("unknown field"),
        "{e}"
    );
    let s = study(&["piston.mass_kg=-1:1"], "grid:2").unwrap();
    let e = EngineModel::new(&s).err().unwrap().to_string();
    assert!(
        e.contains("piston.mass_kg") && e.contains("allowed [0.0005, 500] kg"),
        "{e}"
    );
}

#[test]
fn a_point_becomes_overrides_and_a_short_run_gives_metrics() {
    let variables = vec![
        Variable::from_flag("piston.mass_kg=0.3:1").unwrap(),
        Variable::from_flag("faults.misfire_sparks=misfire:0.5").unwrap(),
    ];
    let sets = vec![Override::new("simulation.t_end_s", 0.2)];
    let m = EngineModel::for_keys("closed-loop", &sets, &variables, SensorSeed::PerRun).unwrap();
    assert_eq!(m.base_value("piston.mass_kg"), Some(0.5));
    assert_eq!(m.base_value("supply.pressure_pa"), Some(653e3));
    let p = Point {
        index: 3,
        values: vec![0.45, 0.5],
        lists: vec![None, Some(vec![1, 2])],
        seed: 42,
    };
    assert_eq!(
        m.sets_for(&p),
        [
            Override::new("simulation.t_end_s", 0.2),
            Override::new("piston.mass_kg", 0.45),
            Override::new("faults.misfire_sparks", vec![1_i64, 2]),
            Override::new("sensors.seed", 21_i64),
        ]
    );
    let e = m.evaluate(&p);
    assert_eq!(e.status, Status::Ok, "{}", e.message);
    let get = |name: &str| {
        let k = m.metrics().iter().position(|n| n == name).unwrap();
        e.metrics[k]
    };
    assert!(get("spark_rate_hz").unwrap() > 0.0);
    // Spark 1 misfires (spark 2 may fall after the 0.2 s).
    assert!(get("misfires").unwrap() >= 1.0);
    assert!(get("mass_balance_relative").unwrap() < 1e-9);
    assert!(get("peak_pc_pa").unwrap() > 1e6);
}
