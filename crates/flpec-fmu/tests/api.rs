//! The FMU's functions called as an importer calls them (no zip: the resources folder is
//! written directly): the closed loop reproduces `flpec run`'s trace, and bad input is an
//! error status with a message naming the variable.

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::PathBuf;
use std::rc::Rc;

use flpec_fmu::describe::{mode_file, MODE_FILE, SCENARIO_FILE};
use flpec_fmu::fmi2;
use flpec_fmu::fmi3;
use flpec_fmu::instance::{Instance, Status};
use flpec_fmu::model::{Role, Ty};
use flpec_fmu::{token, Fmi, Model};
use flpec_sim::{Observer, RunEvent, Scenario};

const SETS: [&str; 1] = ["simulation.t_end_s=0.01"];

fn scenario() -> Scenario {
    let sets: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    Scenario::load("closed-loop", &sets).unwrap()
}

/// Long enough for sparks (the first comes after the chamber's first charge).
fn long_scenario() -> Scenario {
    Scenario::load("closed-loop", &["simulation.t_end_s=0.1".into()]).unwrap()
}

/// A resources folder for `scenario`'s FMU; returns it and the token for `fmi`.
fn resources(tag: &str, scenario: &Scenario, plant_only: bool, fmi: Fmi) -> (PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("flpec-fmu-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = Model::new(scenario, plant_only).unwrap();
    let text = scenario.to_toml();
    std::fs::write(dir.join(SCENARIO_FILE), &text).unwrap();
    std::fs::write(dir.join(MODE_FILE), mode_file(&model)).unwrap();
    (dir, token(fmi, model.mode(), &text))
}

fn vr(model: &Model, name: &str) -> u32 {
    model.vars.iter().find(|v| v.name == name).unwrap().vr
}

struct Rows(Vec<Vec<f64>>, Vec<String>);

impl Observer for Rows {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Start { columns } => self.1 = columns.to_vec(),
            RunEvent::Row { values } => self.0.push(values.to_vec()),
            _ => {}
        }
        Ok(())
    }
}

#[test]
fn closed_loop_through_fmi2_gives_the_runs_trace_bit_for_bit() {
    let s = scenario();
    let model = Model::new(&s, false).unwrap();
    let (dir, guid) = resources("cl2", &s, false, Fmi::V2);
    let mut rows = Rows(Vec::new(), Vec::new());
    flpec_sim::run(&s, &mut [&mut rows]).unwrap();
    let uri = CString::new(format!("file://{}/", dir.display())).unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        let c = fmi2::fmi2Instantiate(
            c"a".as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 0.01), 0);
        assert_eq!(fmi2::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2::fmi2ExitInitializationMode(c), 0);
        let names = ["pp_pa", "pc_pa", "pp_sensor_pa"];
        let vrs: Vec<u32> = names.iter().map(|n| vr(&model, n)).collect();
        let cols: Vec<usize> = names
            .iter()
            .map(|n| rows.1.iter().position(|c| c == n).unwrap())
            .collect();
        let inj = vr(&model, "injector_open");
        let inj_col = rows.1.iter().position(|c| c == "injector_open").unwrap();
        let mut t = 0.0;
        let mut compared = 0;
        for (k, row) in rows.0.iter().enumerate() {
            if k > 0 {
                assert_eq!(fmi2::fmi2DoStep(c, t, 1e-4, 1), 0, "step {k}");
                t += 1e-4; // accumulated, as an importer does: the FMU lands on the grid
            }
            let mut v = [0.0; 3];
            assert_eq!(fmi2::fmi2GetReal(c, vrs.as_ptr(), 3, v.as_mut_ptr()), 0);
            for (j, &col) in cols.iter().enumerate() {
                assert_eq!(v[j], row[col], "{} at row {k}", names[j]);
            }
            let mut b = 0;
            assert_eq!(fmi2::fmi2GetBoolean(c, &inj, 1, &mut b), 0);
            assert_eq!(f64::from(b), row[inj_col], "injector_open at row {k}");
            compared += 1;
        }
        assert_eq!(compared, 101);
        // past the end: an error, and the instance stays usable for reading
        assert_eq!(fmi2::fmi2DoStep(c, t, 1e-4, 1), 3);
        assert_eq!(fmi2::fmi2Terminate(c), 0);
        fmi2::fmi2FreeInstance(c);
    }
}

fn instance(
    tag: &str,
    s: &Scenario,
    plant_only: bool,
) -> (Instance, Model, Rc<RefCell<Vec<String>>>) {
    let (dir, tok) = resources(tag, s, plant_only, Fmi::V2);
    let log = Rc::new(RefCell::new(Vec::new()));
    let sink = log.clone();
    let i = Instance::new(
        Fmi::V2,
        &dir,
        &tok,
        Box::new(move |st, _, m| sink.borrow_mut().push(format!("{st:?}: {m}"))),
        false,
    )
    .map_err(|(_, m)| m)
    .unwrap();
    (i, Model::new(s, plant_only).unwrap(), log)
}

#[test]
fn bad_input_is_an_error_naming_the_variable() {
    let s = scenario();
    let (mut i, model, log) = instance("bad", &s, false);
    assert!(i
        .get(99_999, Ty::Real)
        .unwrap_err()
        .contains("value reference 99999"));
    let mass = vr(&model, "piston.mass_kg");
    assert!(i
        .get(mass, Ty::Boolean)
        .unwrap_err()
        .contains("piston.mass_kg"));
    let pp = vr(&model, "pp_pa");
    assert!(i.set(pp, Ty::Real, 1.0).unwrap_err().contains("pp_pa"));
    assert!(i.do_step(0.0, 1e-4).unwrap_err().contains("doStep"));
    i.set(mass, Ty::Real, 1e9).unwrap();
    i.setup(0.0, Some(0.01)).unwrap();
    i.enter_initialization().unwrap();
    let e = i.exit_initialization().unwrap_err();
    assert!(
        e.contains("piston.mass_kg = 1e9") && e.contains("allowed"),
        "{e}"
    );
    assert_eq!(i.status(Err(e.clone())), Status::Error);
    assert!(log.borrow().iter().any(|m| m.contains(&e)));
    // a start time other than 0
    i.reset();
    assert!(i.setup(1.0, None).unwrap_err().contains("startTime"));
    // a token of another FMU
    let (dir, _) = resources("tok", &s, false, Fmi::V2);
    let wrong = Instance::new(Fmi::V2, &dir, "{0}", Box::new(|_, _, _| {}), false);
    assert!(wrong.err().unwrap().1.contains("instantiation token"));
}

#[test]
fn a_start_value_is_the_same_as_a_set_flag() {
    let s = scenario();
    let (mut i, model, _) = instance("mass", &s, false);
    i.set(vr(&model, "piston.mass_kg"), Ty::Real, 0.6).unwrap();
    i.setup(0.0, Some(0.01)).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    let mut sets: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    sets.push("piston.mass_kg=0.6".into());
    let heavy = Scenario::load("closed-loop", &sets).unwrap();
    let mut rows = Rows(Vec::new(), Vec::new());
    flpec_sim::run(&heavy, &mut [&mut rows]).unwrap();
    let col = rows.1.iter().position(|c| c == "xv_m").unwrap();
    let xv = vr(&model, "xv_m");
    for k in 1..=100 {
        i.do_step((k - 1) as f64 * 1e-4, 1e-4).unwrap();
        assert_eq!(i.get(xv, Ty::Real).unwrap(), rows.0[k][col], "row {k}");
    }
}

#[test]
fn the_plant_driven_by_the_runs_commands_reproduces_the_run() {
    let s = long_scenario();
    let mut rows = Rows(Vec::new(), Vec::new());
    flpec_sim::run(&s, &mut [&mut rows]).unwrap();
    let (mut i, model, _) = instance("plant", &s, true);
    assert!(model
        .vars
        .iter()
        .all(|v| v.name != "injector_open" || v.role != Role::Parameter));
    let col = |n: &str| rows.1.iter().position(|c| c == n).unwrap();
    let commands = [
        (vr(&model, "injector_open"), col("injector_open")),
        (vr(&model, "exhaust_open"), col("exhaust_open")),
        (vr(&model, "spark"), col("spark")),
    ];
    i.setup(0.0, Some(0.1)).unwrap();
    i.enter_initialization().unwrap();
    let apply = |i: &mut Instance, row: &[f64]| {
        for (v, c) in commands {
            i.set(v, Ty::Boolean, row[c]).unwrap();
        }
        i.commit_inputs().unwrap();
    };
    apply(&mut i, &rows.0[0]);
    i.exit_initialization().unwrap();
    let checked = ["pc_pa", "pp_pa", "xv_m", "pp_sensor_pa"];
    let mut sparks = 0;
    for (k, row) in rows.0.iter().enumerate() {
        if k > 0 {
            i.do_step((k - 1) as f64 * 1e-4, 1e-4).unwrap();
            apply(&mut i, row);
        }
        sparks += (row[col("spark")] != 0.0) as u32;
        for n in checked {
            assert_eq!(
                i.get(vr(&model, n), Ty::Real).unwrap(),
                row[col(n)],
                "{n} at row {k}"
            );
        }
    }
    assert!(
        sparks > 0,
        "the 100 ms must hold a spark for the test to mean something"
    );
}

#[test]
fn fmi3_logs_through_its_callback_and_reads_time() {
    unsafe extern "C" fn log(env: *mut c_void, _s: i32, _c: *const c_char, m: *const c_char) {
        let v = &mut *(env as *mut Vec<String>);
        v.push(CStr::from_ptr(m).to_string_lossy().into_owned());
    }
    let s = scenario();
    let (dir, tok) = resources("fmi3", &s, false, Fmi::V3);
    let model = Model::new(&s, false).unwrap();
    let path = CString::new(format!("{}/", dir.display())).unwrap();
    let tok = CString::new(tok).unwrap();
    let mut messages: Vec<String> = Vec::new();
    unsafe {
        let c = fmi3::fmi3InstantiateCoSimulation(
            c"b".as_ptr(),
            tok.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &mut messages as *mut Vec<String> as *mut c_void,
            Some(log),
            std::ptr::null_mut(),
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 0.01),
            0
        );
        assert_eq!(fmi3::fmi3ExitInitializationMode(c), 0);
        let (mut a, mut b, mut e, mut last) = (true, true, true, 0.0);
        assert_eq!(
            fmi3::fmi3DoStep(c, 0.0, 5e-4, false, &mut a, &mut b, &mut e, &mut last),
            0
        );
        assert!(!a && !b && !e);
        assert_eq!(last, 5e-4);
        let mut t = 0.0;
        assert_eq!(fmi3::fmi3GetFloat64(c, &0, 1, &mut t, 1), 0);
        assert_eq!(t, 5e-4);
        let bad = 4_000_000u32;
        assert_eq!(fmi3::fmi3GetFloat64(c, &bad, 1, &mut t, 1), 3);
        let mass = vr(&model, "piston.mass_kg");
        assert_eq!(fmi3::fmi3SetFloat64(c, &mass, 1, &0.6, 1), 3);
        fmi3::fmi3FreeInstance(c);
    }
    assert!(
        messages
            .iter()
            .any(|m| m.contains("value reference 4000000")),
        "{messages:?}"
    );
    assert!(
        messages
            .iter()
            .any(|m| m.contains("piston.mass_kg") && m.contains("parameter")),
        "{messages:?}"
    );
}

/// `fmi2GetFMUstate` into a state it returned before overwrites it; setting it and stepping
/// again gives that step's outputs bit for bit; a null state is refused; freeing nulls it.
#[test]
fn an_fmu_state_got_again_in_place_is_the_later_one() {
    let s = long_scenario();
    let model = Model::new(&s, false).unwrap();
    let (dir, guid) = resources("state2", &s, false, Fmi::V2);
    let uri = CString::new(format!("file://{}/", dir.display())).unwrap();
    let guid = CString::new(guid).unwrap();
    let vrs: Vec<u32> = ["pp_pa", "pc_pa", "xv_m", "fuel_energy_j"]
        .iter()
        .map(|n| vr(&model, n))
        .collect();
    unsafe {
        let c = fmi2::fmi2Instantiate(
            c"s".as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 0.1), 0);
        assert_eq!(fmi2::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2::fmi2ExitInitializationMode(c), 0);
        let read = || {
            let mut v = [0.0; 4];
            assert_eq!(fmi2::fmi2GetReal(c, vrs.as_ptr(), 4, v.as_mut_ptr()), 0);
            v.map(f64::to_bits)
        };
        let mut state: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2::fmi2GetFMUstate(c, &mut state), 0);
        assert!(!state.is_null());
        assert_eq!(fmi2::fmi2DoStep(c, 0.0, 0.03, 1), 0);
        let kept = state;
        assert_eq!(fmi2::fmi2GetFMUstate(c, &mut state), 0); // now at 0.03 s, in place
        assert_eq!(state, kept);
        assert_eq!(fmi2::fmi2DoStep(c, 0.03, 0.02, 1), 0);
        let first = read();
        assert_eq!(fmi2::fmi2SetFMUstate(c, state), 0);
        assert_eq!(fmi2::fmi2DoStep(c, 0.03, 0.02, 1), 0);
        assert_eq!(read(), first);
        assert_ne!(first[3], 0.0f64.to_bits(), "sparks fired by then");
        assert_eq!(fmi2::fmi2SetFMUstate(c, std::ptr::null_mut()), 3);
        assert_eq!(fmi2::fmi2FreeFMUstate(c, &mut state), 0);
        assert!(state.is_null());
        assert_eq!(fmi2::fmi2FreeFMUstate(c, &mut state), 0); // nothing to free
        assert_eq!(fmi2::fmi2Terminate(c), 0);
        fmi2::fmi2FreeInstance(c);
    }
}
