//! What a fit refuses and what it warns about: bad data and bad settings are refused before
//! any fitting, naming the file, the line or column and what is allowed; a parameter the data
//! cannot determine is reported; the Huber loss shrugs off outliers; multistart runs its
//! Latin hypercube.

use std::path::{Path, PathBuf};

use flpec_fit::data::Measured;
use flpec_fit::report::report;
use flpec_fit::{fit, FitError, FitOptions, FitSpec, Problem};

fn shipped(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/fit")
        .join(file)
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flpec-fit-checks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn injection(data: &Path, params: &[&str]) -> FitSpec {
    FitSpec {
        scenario: Some("injection".into()),
        data: Some(data.to_path_buf()),
        param: params.iter().map(|s| s.to_string()).collect(),
        ..FitSpec::default()
    }
}

fn refused(spec: &FitSpec) -> String {
    match Problem::new(spec) {
        Ok(_) => panic!("accepted: {spec:?}"),
        Err(e) => {
            assert!(e.is_bad_input(), "{e}");
            e.to_string()
        }
    }
}

fn rows(text: &str) -> String {
    format!("t_s,pc_pa\n{text}")
}

#[test]
fn bad_data_are_refused_naming_the_file_and_the_place() {
    let cd = ["injector.cd_area_m2"];
    let p = temp("no_t.csv", "time,pc_pa\n0,101325\n");
    let e = refused(&injection(&p, &cd));
    assert!(
        e.contains("no_t.csv") && e.contains("no `t_s` column"),
        "{e}"
    );

    let p = temp("pe.csv", "t_s,pe_pa\n0,101325\n0.01,101325\n");
    let mut spec = injection(&p, &cd);
    spec.signal = vec!["pc_pa".into()];
    let e = refused(&spec);
    assert!(e.contains("pe.csv: column pc_pa: no such column"), "{e}");

    // a measured column the scenario does not have
    let e = refused(&injection(&p, &cd));
    assert!(
        e.contains("column pe_pa: not a trace column of scenario injection"),
        "{e}"
    );

    let p = temp("order.csv", &rows("0,101325\n0.02,2e5\n0.01,1.5e5\n"));
    let e = refused(&injection(&p, &cd));
    assert!(
        e.contains("order.csv: line 4, column t_s") && e.contains("strictly increasing"),
        "{e}"
    );

    let p = temp("nan.csv", &rows("0,101325\n0.01,nan\n"));
    let e = refused(&injection(&p, &cd));
    assert!(e.contains("nan.csv: line 3, column pc_pa"), "{e}");

    let p = temp("late.csv", &rows("0,101325\n0.01,2e5\n0.05,6e5\n"));
    let e = refused(&injection(&p, &cd));
    assert!(
        e.contains("late.csv: line 4, column t_s")
            && e.contains("outside the simulated span [0, 0.045]"),
        "{e}"
    );
    // ... which a window or a longer run cures
    let mut spec = injection(&p, &cd);
    spec.window = Some("0:0.04".into());
    assert!(Problem::new(&spec).is_ok());
}

#[test]
fn bad_settings_are_refused_naming_the_flag() {
    let data = shipped("injection.csv");
    let e = refused(&injection(&data, &["injector.cd_area"]));
    assert!(
        e.contains("--param injector.cd_area") && e.contains("injector.cd_area_m2"),
        "{e}"
    );
    let e = refused(&injection(&data, &["nonsense.key=1:2"]));
    assert!(e.contains("no key `nonsense.key`"), "{e}");
    let e = refused(&injection(&data, &["injector.cd_area_m2=7e-7:1e-6"]));
    assert!(
        e.contains("--param injector.cd_area_m2=7e-7:1e-6") && e.contains("not inside the bounds"),
        "{e}"
    );
    let e = refused(&injection(&data, &["combustion.damping_ratio=0.5:2"]));
    assert!(e.contains("the bound 0.5 is refused"), "{e}");
    let e = refused(&injection(&data, &["sensors.seed"]));
    assert!(e.contains("not a real number"), "{e}");
    let e = refused(&injection(&data, &[]));
    assert!(e.contains("no parameter to fit"), "{e}");
    let mut spec = injection(&data, &["injector.cd_area_m2"]);
    spec.weight = vec!["pp_pa=2".into()];
    assert!(refused(&spec).contains("--weight pp_pa=2"));
    let mut spec = injection(&data, &["injector.cd_area_m2"]);
    spec.loss = Some("cauchy".into());
    assert!(refused(&spec).contains("--loss cauchy"));
    let mut spec = injection(&data, &["injector.cd_area_m2"]);
    spec.window = Some("0.05:0.06".into());
    assert!(refused(&spec).contains("no row within the window"));

    let p = temp("bad.fit.toml", "scenario = \"injection\"\nparams = []\n");
    let e = FitSpec::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("bad.fit.toml: line 2") && e.contains("params"),
        "{e}"
    );
}

#[test]
fn a_parameter_the_data_do_not_see_is_reported() {
    // There is no spark in the injection test, so the heat-release rate has no effect.
    let spec = injection(
        &shipped("injection.csv"),
        &["injector.cd_area_m2=3e-7:1.3e-6", "combustion.k_per_s"],
    );
    let problem = Problem::new(&spec).unwrap();
    let fitted = fit(&problem, &FitOptions::default()).unwrap();
    let r = report(&problem, &fitted).unwrap();
    assert!(r.parameters[1].std_error.is_infinite());
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("combustion.k_per_s: the fitted signals do not depend on it")),
        "{:?}",
        r.warnings
    );
    // Cd a is still found
    assert!((r.parameters[0].value / 8.125e-7 - 1.0).abs() < 0.01);
}

#[test]
fn huber_loss_resists_outliers_and_multistart_agrees() {
    // The shipped injection data with 6 spikes of +150 kPa (a glitching transducer).
    let m = Measured::load(&shipped("injection.csv")).unwrap();
    let mut spiked = m.clone();
    for i in [20, 60, 100, 140, 180, 200] {
        spiked.values[0][i] += 1.5e5;
    }
    let p = temp("spiked.csv", &spiked.to_csv(&[]));
    let truth = 8.125e-7;
    let mut errors = Vec::new();
    for loss in ["linear", "huber"] {
        let mut spec = injection(&p, &["injector.cd_area_m2=3e-7:1.3e-6"]);
        spec.loss = Some(loss.into());
        let problem = Problem::new(&spec).unwrap();
        let options = FitOptions {
            multistart: 3,
            ..FitOptions::default()
        };
        let fitted = fit(&problem, &options).unwrap();
        assert_eq!(fitted.starts.len(), 4);
        for s in &fitted.starts {
            assert!(s.stopping.converged, "{s:?}");
            assert!((s.value[0] / fitted.value[0] - 1.0).abs() < 1e-4, "{s:?}");
        }
        errors.push((fitted.value[0] / truth - 1.0).abs());
    }
    assert!(errors[1] < 0.002, "huber {errors:?}");
    assert!(errors[1] < 0.5 * errors[0], "huber no better: {errors:?}");
}

#[test]
fn errors_name_the_exit_class() {
    let e = FitError::Spec {
        origin: "--param x".into(),
        message: "m".into(),
    };
    assert!(e.is_bad_input());
}
