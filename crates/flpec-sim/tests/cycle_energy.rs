//! The per-cycle energy breakdown of summary.json (issue 9): the windows tile the run, so every
//! term summed over the cycles is the run's total; the derived works agree with a quadrature
//! of the trace; and cycles are paired with their sparks by time, also after a re-spark.

use flpec_sim::record::Memory;
use flpec_sim::{run, Observer, Scenario, Summary};

fn run_with_trace(name: &str, sets: &[&str]) -> (Summary, Memory) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(name, &sets).expect("scenario loads");
    let mut memory = Memory::default();
    let summary = {
        let mut recorders: Vec<&mut dyn Observer> = vec![&mut memory];
        run(&scenario, &mut recorders).expect("run starts")
    };
    assert!(summary.complete, "{name}: {:?}", summary.failure);
    (summary, memory)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn cycle_terms_sum_to_the_run_totals() {
    for (name, sets) in [
        ("closed-loop", &[][..]),
        ("misfire", &[][..]),
        ("air-supply", &["simulation.t_end_s=2"][..]),
    ] {
        let (s, _) = run_with_trace(name, sets);
        let cycles = s.cycles.as_deref().expect("cycles");
        assert!(cycles.len() > 5, "{name}: {} cycles", cycles.len());
        let e: Vec<_> = cycles.iter().map(|c| c.energy.expect("energy")).collect();
        // The windows tile [0, t_reached].
        assert_eq!(e[0].energy_window_start_s, 0.0);
        assert_eq!(e.last().unwrap().energy_window_end_s, s.t_reached_s);
        for w in e.windows(2) {
            assert_eq!(w[0].energy_window_end_s, w[1].energy_window_start_s);
        }
        let sum =
            |f: &dyn Fn(&flpec_sim::summary::CycleEnergy) -> f64| e.iter().map(f).sum::<f64>();
        let b = &s.energy_balance;
        let pairs = [
            ("fuel", sum(&|c| c.fuel_energy_j), b.fuel_energy_j),
            ("heat", sum(&|c| c.heat_released_j), b.heat_released_j),
            ("impact", sum(&|c| c.impact_losses_j), b.impact_losses_j),
            (
                "damping",
                sum(&|c| c.damping_losses_j),
                b.piston_damping_j + b.exhaust_valve_damping_j,
            ),
            ("air", sum(&|c| c.air_delivered_kg), s.pumped_mass_kg),
        ];
        for (what, got, total) in pairs {
            assert!(total > 0.0, "{name}: total {what} {total}");
            assert!(close(got, total, 1e-12), "{name} {what}: {got} vs {total}");
        }
        // Each window closes the first law of chambers c and e (an identity of the ledger),
        // and a completed cycle's air is the mass the summary already reported.
        for (c, x) in cycles.iter().zip(&e) {
            let rhs = x.piston_work_j + x.exhaust_enthalpy_out_j - x.charge_enthalpy_in_j
                + x.chamber_energy_change_j;
            assert!((x.heat_released_j - rhs).abs() < 1e-9 * x.charge_enthalpy_in_j.abs().max(1.0));
            if let (Some(m), true) = (c.pumped_mass_kg, c.index > 0) {
                assert!(
                    close(m, x.air_delivered_kg, 1e-12),
                    "{name} cycle {}",
                    c.index
                );
            }
        }
    }
}

#[test]
fn piston_and_pump_work_match_a_quadrature_of_the_trace() {
    // A fine trace: the trapezoid rule on 10 us rows is accurate to well under 1 %.
    let (s, m) = run_with_trace(
        "closed-loop",
        &[
            "simulation.t_end_s=0.3",
            "simulation.output_interval_s=1e-5",
        ],
    );
    let col = |n: &str| m.trace.get(n).expect(n).to_vec();
    let (t, pe, pp, ve) = (col("t_s"), col("pe_pa"), col("pp_pa"), col("ve_m3"));
    let cycles = s.cycles.as_deref().unwrap();
    let mut checked = 0;
    for c in cycles.iter().filter(|c| c.period_s.is_some()) {
        let e = c.energy.unwrap();
        let (mut we, mut wp) = (0.0, 0.0);
        for i in 1..t.len() {
            if t[i - 1] >= e.energy_window_start_s && t[i] <= e.energy_window_end_s {
                let dv = ve[i] - ve[i - 1];
                we += 0.5 * (pe[i] + pe[i - 1]) * dv;
                wp += 0.5 * (pp[i] + pp[i - 1]) * dv;
            }
        }
        assert!(e.piston_work_j > 10.0 && e.pump_work_j > 1.0, "{e:?}");
        assert!(
            close(we, e.piston_work_j, 0.01),
            "W_e {we} vs {}",
            e.piston_work_j
        );
        assert!(
            close(wp, e.pump_work_j, 0.01),
            "W_p {wp} vs {}",
            e.pump_work_j
        );
        // The piston passes on to the pump what damping and the stop do not take.
        assert!(e.pump_work_j < e.piston_work_j - e.damping_losses_j * 0.5);
        checked += 1;
    }
    assert!(checked >= 3, "{checked} cycles checked");
}

#[test]
fn cycles_pair_with_their_sparks_by_time_after_a_respark() {
    // The on-demand controller re-sparks the misfired second spark: one spark more than cycles.
    let (s, _) = run_with_trace(
        "air-supply",
        &["simulation.t_end_s=2.5", "faults.misfire_sparks=[1, 4]"],
    );
    let cycles = s.cycles.as_deref().unwrap();
    let fired: Vec<f64> = s.combustion.iter().map(|c| c.t_spark_s).collect();
    let sparks: u32 = cycles.iter().map(|c| c.sparks).sum();
    assert_eq!(sparks as usize, fired.len() + 2, "two misfired sparks");
    let missed: Vec<_> = cycles.iter().filter(|c| c.misfire).collect();
    assert_eq!(missed.len(), 2);
    for c in &missed {
        assert_eq!((c.resparks, c.sparks), (1, 2), "cycle {}", c.index);
        // Its fuel is the re-sparked charge's, its peak that of the re-sparked combustion.
        let e = c.energy.unwrap();
        let comb = s
            .combustion
            .iter()
            .find(|x| x.t_spark_s > c.t_spark_s)
            .unwrap();
        assert!(comb.t_spark_s - c.t_spark_s <= 0.010);
        assert!(close(e.fuel_energy_j, comb.ec_j, 1e-12));
        assert_eq!(c.peak_pc_pa, comb.peak_pc_pa);
    }
    // Every later cycle keeps its own spark: index pairing would shift them by the re-sparks.
    for c in cycles.iter().filter(|c| !c.misfire) {
        let comb = s
            .combustion
            .iter()
            .find(|x| (x.t_spark_s - c.t_spark_s).abs() < 1e-9)
            .unwrap_or_else(|| panic!("cycle {} has no combustion at its spark", c.index));
        assert_eq!(c.peak_pc_pa, comb.peak_pc_pa, "cycle {}", c.index);
        assert!(close(c.energy.unwrap().fuel_energy_j, comb.ec_j, 1e-12));
    }
}
