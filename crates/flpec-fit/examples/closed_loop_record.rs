//! Why the closed-loop fit takes only the first 90 ms: the cost along the piston stiffness,
//! for a record that stops before the second spark and for one over three sparks.
//!
//! Both records are made here like `data/fit/closed-loop.csv` (truth `k = 6400 N/m`,
//! damping ratio 0.27, 2 kPa noise on the true `P_p` at 5 kHz). The controller times every
//! command from its own sensed `P_p` at the 0.1 ms sample instants, so a parameter change
//! that moves a detection across a sample instant moves a command by a whole sample: the
//! residuals jump. Within the first 90 ms only one detection (the first end of pumping)
//! shapes the record, and it does not move for `k` in 5000-8000 N/m; over 150 ms the later
//! detections (spark at the `P_p` minimum, the second end of pumping) move, and the cost is
//! a staircase that a gradient method cannot descend from the defaults.
//!
//! `cargo run --release -p flpec-fit --example closed_loop_record`

use flpec_fit::data::Measured;
use flpec_fit::{fit, FitOptions, FitSpec, Problem};
use flpec_sim::run::controller_for;
use flpec_sim::{run_with_options, Observer, RunEvent, RunOptions, Scenario};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

struct Pp(usize, Vec<f64>);

impl Observer for Pp {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.0 = columns.iter().position(|c| c == "pp_pa").unwrap_or(0)
            }
            RunEvent::Probe { values } => self.1.push(values[self.0]),
            _ => {}
        }
        Ok(())
    }
}

fn record(t_end_s: f64, dir: &std::path::Path) -> Result<FitSpec, Box<dyn std::error::Error>> {
    let sets = vec![
        format!("simulation.t_end_s={t_end_s}"),
        "piston.stiffness_n_per_m=6400".into(),
        "piston.damping_ratio=0.27".into(),
    ];
    let s = Scenario::load("closed-loop", &sets)?;
    let n = (t_end_s / 2e-4).round() as usize;
    let t: Vec<f64> = (0..=n).map(|i| (i as f64 * 2e-4).min(t_end_s)).collect();
    let mut pp = Pp(0, Vec::new());
    let options = RunOptions {
        trace: false,
        probes_s: &t,
    };
    run_with_options(&s, controller_for(&s)?, &options, &mut [&mut pp])?;
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let noise = Normal::new(0.0, 2000.0)?;
    let values = pp.1.iter().map(|v| v + noise.sample(&mut rng)).collect();
    let m = Measured {
        file: String::new(),
        lines: Vec::new(),
        t_s: t,
        names: vec!["pp_pa".into()],
        values: vec![values],
    };
    let path = dir.join(format!("closed-loop-{t_end_s}.csv"));
    std::fs::write(&path, m.to_csv(&[]))?;
    Ok(FitSpec {
        scenario: Some("closed-loop".into()),
        data: Some(path),
        set: vec![format!("simulation.t_end_s={t_end_s}")],
        param: vec![
            "piston.stiffness_n_per_m=3000:16000".into(),
            "piston.damping_ratio=0.05:0.6".into(),
        ],
        window: Some(format!("0.040:{t_end_s}")),
        ..FitSpec::default()
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join("flpec-closed-loop-record");
    std::fs::create_dir_all(&dir)?;
    let specs = [record(0.09, &dir)?, record(0.15, &dir)?];
    let problems: Vec<Problem> = specs.iter().map(Problem::new).collect::<Result<_, _>>()?;
    println!("RMS residual [kPa] along k (damping ratio at its true 0.27; noise 2 kPa):");
    println!("{:>8} {:>14} {:>14}", "k [N/m]", "0-90 ms", "0-150 ms");
    for k in [
        5000.0, 5600.0, 6000.0, 6200.0, 6300.0, 6350.0, 6380.0, 6400.0, 6420.0, 6450.0, 6500.0,
        6600.0, 6800.0, 7200.0, 7600.0, 8000.0,
    ] {
        let rms: Vec<f64> = problems
            .iter()
            .map(|p| {
                let sim = p.simulate(&[k, 0.27]).expect("simulation");
                let r = p.residuals(&sim);
                (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt() / 1e3
            })
            .collect();
        println!("{k:>8} {:>14.3} {:>14.3}", rms[0], rms[1]);
    }
    for (p, name) in problems.iter().zip(["0-90 ms", "0-150 ms"]) {
        for multistart in [0, 8] {
            let options = FitOptions {
                multistart,
                ..FitOptions::default()
            };
            let f = fit(p, &options)?;
            let sim = p.simulate(&f.value)?;
            let r = p.residuals(&sim);
            let rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt();
            println!(
                "{name}, {} start(s): k = {:.0} N/m, damping ratio = {:.4}, RMS {:.2} kPa, {} ({} simulations)",
                multistart + 1,
                f.value[0],
                f.value[1],
                rms / 1e3,
                f.starts[f.best].stopping.reason,
                f.simulations
            );
        }
    }
    Ok(())
}
