//! Make the synthetic "measured" data of the two worked examples of `flpec fit` (the
//! paper's figures 5 and 6), from known parameters moved 20-30 % from their defaults plus
//! 2 kPa Gaussian sensor noise, seeded:
//!
//! - `data/fit/injection.csv`: `P_c` during the injection, sampled irregularly (5 kHz with
//!   +-40 % jitter), truth `injector.cd_area_m2 = 8.125e-7` (+25 %).
//! - `data/fit/open-combustion.csv`: `P_c` over the whole open-combustion test at 10 kHz,
//!   truth `combustion.k_per_s = 1.605e4` (-25 %), `combustion.a_k = 1760` (-20 %),
//!   `combustion_valve.latch_force_n = 150` (+25 %), with the same injector: the charge
//!   ignites faster, peaks at 3.1 MPa instead of 2.0 and lifts the valve 2.5 ms earlier.
//! - `data/fit/closed-loop.csv`: the true `P_p` of the closed loop over its first 90 ms at
//!   5 kHz, truth `piston.stiffness_n_per_m = 6400` (-20 %), `piston.damping_ratio = 0.27`
//!   (+25 %).
//!
//! `cargo run --release -p flpec-fit --example make_data [OUT_DIR]` (default `data/fit`);
//! the files are committed. Rerun it after a change of the model that moves `P_c`.

use std::path::PathBuf;

use flpec_fit::data::Measured;
use flpec_sim::run::controller_for;
use flpec_sim::{run_with_options, Observer, RunEvent, RunOptions, Scenario};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Sensor noise standard deviation \[Pa\].
const NOISE_STD_PA: f64 = 2000.0;
/// Length of the closed-loop record \[s\]: the first power stroke, the return stroke and the
/// start of the second injection, before the second spark.
const CLOSED_LOOP_T_END_S: f64 = 0.09;
/// The injector's true effective area \[m^2\] (default 6.5e-7).
const TRUE_CD_AREA_M2: f64 = 8.125e-7;

/// One trace column at the probe instants.
struct Probe {
    name: &'static str,
    column: usize,
    values: Vec<f64>,
}

impl Observer for Probe {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.column = columns.iter().position(|c| c == self.name).unwrap_or(0);
            }
            RunEvent::Probe { values } => self.values.push(values[self.column]),
            _ => {}
        }
        Ok(())
    }
}

/// Column `signal` of `scenario` (with `truth` set) at `t_s`, plus noise.
fn measure(
    scenario: &str,
    signal: &'static str,
    truth: &[String],
    t_s: &[f64],
    rng: &mut ChaCha8Rng,
) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let s = Scenario::load(scenario, truth)?;
    let mut pc = Probe {
        name: signal,
        column: 0,
        values: Vec::new(),
    };
    let options = RunOptions {
        trace: false,
        probes_s: t_s,
    };
    let summary = run_with_options(&s, controller_for(&s)?, &options, &mut [&mut pc])?;
    if !summary.complete {
        return Err(format!(
            "{scenario}: the run did not complete: {:?}",
            summary.failure
        )
        .into());
    }
    let noise = Normal::new(0.0, NOISE_STD_PA)?;
    Ok(pc.values.iter().map(|v| v + noise.sample(rng)).collect())
}

/// Round to the 0.1 us the CSV keeps, so the model is read where the file says.
fn round_us(t: f64) -> f64 {
    (t * 1e7).round() / 1e7
}

fn write(
    dir: &std::path::Path,
    file: &str,
    t_s: Vec<f64>,
    (signal, values): (&str, Vec<f64>),
    comments: &[String],
) -> Result<(), Box<dyn std::error::Error>> {
    let m = Measured {
        file: file.into(),
        lines: (0..t_s.len()).collect(),
        t_s,
        names: vec![signal.into()],
        values: vec![values],
    };
    let path = dir.join(file);
    std::fs::write(&path, m.to_csv(comments))?;
    println!("wrote {} ({} rows)", path.display(), m.t_s.len());
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "data/fit".into()));
    std::fs::create_dir_all(&dir)?;
    let cd = format!("injector.cd_area_m2={TRUE_CD_AREA_M2:e}");

    // (1) Figure 5: the injection, irregular samples at 5 kHz +- 40 % over 0-45 ms.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let dt = 2e-4;
    let t: Vec<f64> = (0..=225)
        .map(|i| {
            let jitter = if i == 0 || i == 225 {
                0.0
            } else {
                rng.random_range(-0.4..0.4) * dt
            };
            round_us(i as f64 * dt + jitter)
        })
        .collect();
    let truth = vec![cd.clone()];
    let pc = measure("injection", "pc_pa", &truth, &t, &mut rng)?;
    write(
        &dir,
        "injection.csv",
        t,
        ("pc_pa", pc),
        &[
            "Synthetic P_c of the `injection` scenario (paper fig. 5), made by".into(),
            "`cargo run --release -p flpec-fit --example make_data`: truth".into(),
            format!("{cd} (default 6.5e-7), 2 kPa Gaussian noise, seed 5,"),
            "samples at 5 kHz with +-40 % jitter.".into(),
        ],
    )?;

    // (2) Figure 6: the open-combustion test at 10 kHz over 0-60 ms.
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let t: Vec<f64> = (0..=600).map(|i| round_us(i as f64 * 1e-4)).collect();
    let truth = vec![
        cd.clone(),
        "combustion.k_per_s=1.605e4".to_string(),
        "combustion.a_k=1760".to_string(),
        "combustion_valve.latch_force_n=150".to_string(),
    ];
    let pc = measure("open-combustion", "pc_pa", &truth, &t, &mut rng)?;
    write(
        &dir,
        "open-combustion.csv",
        t,
        ("pc_pa", pc),
        &[
            "Synthetic P_c of the `open-combustion` scenario (paper fig. 6), made by".into(),
            "`cargo run --release -p flpec-fit --example make_data`: truth".into(),
            format!("{cd}, combustion.k_per_s=1.605e4 (default 2.14e4),"),
            "combustion.a_k=1760 (default 2200), combustion_valve.latch_force_n=150 (default 120),"
                .into(),
            "2 kPa Gaussian noise, seed 6, samples at 10 kHz.".into(),
        ],
    )?;

    // (3) The closed loop's first cycle and a half: P_p at 5 kHz over 0-90 ms.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let t: Vec<f64> = (0..=450).map(|i| round_us(i as f64 * 2e-4)).collect();
    let truth = vec![
        format!("simulation.t_end_s={CLOSED_LOOP_T_END_S}"),
        "piston.stiffness_n_per_m=6400".to_string(),
        "piston.damping_ratio=0.27".to_string(),
    ];
    let pp = measure("closed-loop", "pp_pa", &truth, &t, &mut rng)?;
    write(
        &dir,
        "closed-loop.csv",
        t,
        ("pp_pa", pp),
        &[
            "Synthetic P_p (true pump-chamber pressure) of the `closed-loop` scenario, made by"
                .into(),
            "`cargo run --release -p flpec-fit --example make_data`: truth".into(),
            "piston.stiffness_n_per_m=6400 (default 8000), piston.damping_ratio=0.27 (default"
                .into(),
            format!("0.2155), simulation.t_end_s={CLOSED_LOOP_T_END_S}, 2 kPa Gaussian noise (besides the"),
            "controller's own sensor noise), seed 8, samples at 5 kHz.".into(),
        ],
    )?;
    Ok(())
}
