//! `Stepper::try_clone`: a copy advances bit for bit as the original does (the plant, its
//! integrator, the sensors' noise and the controller copied whole), for the scenario's own
//! controllers with and without an actuation delay; a controller from outside is not copied.

use flpec_control::{Controller, Output, Sample};
use flpec_sim::run::{NullObserver, RunOptions, Stepper};
use flpec_sim::scenario::Scenario;

fn options() -> RunOptions<'static> {
    RunOptions {
        trace: true,
        probes_s: &[],
    }
}

/// The rows at every 0.5 ms from `t0` to `t1`.
fn rows(s: &mut Stepper, t0: f64, t1: f64) -> Vec<Vec<u64>> {
    let n = ((t1 - t0) / 5e-4).round() as usize;
    (1..=n)
        .map(|k| {
            s.advance_to(t0 + k as f64 * 5e-4, &mut NullObserver)
                .expect("advances");
            s.row_now()
                .expect("row")
                .iter()
                .map(|x| x.to_bits())
                .collect()
        })
        .collect()
}

#[test]
fn a_copy_steps_bit_for_bit_as_the_original() {
    for (name, sets) in [
        ("closed-loop", vec!["simulation.t_end_s=0.05"]),
        (
            "air-supply",
            vec![
                "simulation.t_end_s=0.05",
                "reservoir.initial_pressure_pa=400000",
                "hil.actuation_delay_samples=2",
            ],
        ),
    ] {
        let sets: Vec<String> = sets.into_iter().map(String::from).collect();
        let s = Scenario::load(name, &sets).expect("scenario");
        let mut original = Stepper::closed_loop(&s, &options()).expect("stepper");
        rows(&mut original, 0.0, 0.02);
        let mut copy = original
            .try_clone()
            .expect("the scenario's controller copies");
        let fuel_at_copy_j = copy.plant().fuel_energy_j();
        let ahead = rows(&mut original, 0.02, 0.05);
        let again = rows(&mut copy, 0.02, 0.05);
        assert_eq!(ahead, again, "{name}");
        let sparks = |s: &Stepper| s.plant().fuel_energy_j();
        assert!(
            sparks(&copy) > fuel_at_copy_j,
            "{name}: the copy's window holds sparks"
        );
        assert_eq!(sparks(&copy).to_bits(), sparks(&original).to_bits());
        // A plant-only stepper copies too.
        let bare = Stepper::plant_only(&s, &options()).expect("plant only");
        assert!(bare.try_clone().is_some());
    }
}

struct Outside;
impl Controller for Outside {
    fn on_sample(&mut self, _: &Sample) -> Output {
        Output::default()
    }
    fn name(&self) -> &'static str {
        "outside"
    }
}

#[test]
fn a_controller_from_outside_is_not_copied() {
    let s = Scenario::load("closed-loop", &["simulation.t_end_s=0.01".into()]).unwrap();
    let stepper = Stepper::new(&s, Some(Box::new(Outside)), &options()).unwrap();
    assert!(stepper.try_clone().is_none());
}
