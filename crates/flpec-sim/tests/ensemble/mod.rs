//! The closed-loop half of the accuracy contract (issue 27), shared by
//! `tests/accuracy_contract.rs` and `examples/accuracy_ensemble.rs`: 16 noise seeds of
//! `closed-loop`, `misfire` and `air-supply` (shortened) at the settings under test against
//! the same 16 at `rtol = atol = 1e-9`, run by [`flpec_sim::batch::run_all`] in parallel.
//! Each figure a user reads passes when its mean differs from the tight ensemble's by at most
//! [`MEAN_BAR`] of the tight ensemble's seed-to-seed standard deviation, and the two standard
//! deviations agree within [`SD_BAR`].

#![allow(dead_code)] // each includer uses a part

use flpec_sim::{batch, Scenario, Summary};

/// Noise seeds per ensemble.
pub const SEEDS: u64 = 16;
/// The bar on `|mean - mean_tight| / sd_tight` \[-\].
pub const MEAN_BAR: f64 = 0.25;
/// The bar on `|sd / sd_tight - 1|` \[-\].
pub const SD_BAR: f64 = 0.25;
/// Differences below this fraction of the tight mean are round-off of the statistics
/// (a figure equal in every run, e.g. 56 sparks in 5 s, has a standard deviation of 1e-15,
/// not 0) \[-\].
pub const ROUND_OFF: f64 = 1e-12;
/// The reference setting.
pub const TIGHT: [&str; 2] = ["simulation.rtol=1e-9", "simulation.atol=1e-9"];

/// One run's figures: name (with its unit) and value.
pub type Figures = Vec<(&'static str, f64)>;

/// One scenario of the ensemble: its built-in name, the overrides that shorten it, and the
/// figures read from each run's summary.
pub struct Case {
    pub name: &'static str,
    pub sets: &'static [&'static str],
    pub figures: fn(&Summary) -> Figures,
}

/// The figures of a closed loop run by the iterative (paper's) controller.
fn loop_figures(s: &Summary) -> Figures {
    vec![
        (
            "converged injection [us]",
            s.converged_injection_duration_s
                .map_or(f64::NAN, |d| d * 1e6),
        ),
        (
            "pumped mass per second [mg/s]",
            s.performance.pumped_mass_kg / s.t_reached_s * 1e6,
        ),
        ("spark rate [Hz]", s.performance.spark_rate_hz),
        (
            "isothermal efficiency [%]",
            s.performance.isothermal_efficiency * 100.0,
        ),
    ]
}

/// The figures of the air supply: the loop's, the time in band and the net air made.
fn supply_figures(s: &Summary) -> Figures {
    let supply = s.supply.as_ref().expect("air-supply has a supply block");
    vec![
        (
            "pumped mass per second [mg/s]",
            s.performance.pumped_mass_kg / s.t_reached_s * 1e6,
        ),
        ("spark rate [Hz]", supply.spark_rate_hz),
        (
            "isothermal efficiency [%]",
            supply.isothermal_efficiency * 100.0,
        ),
        (
            "time in band [s]",
            supply.fraction_in_band * (s.t_reached_s - flpec_sim::summary::supply::SETTLE_S),
        ),
        ("net air made [g]", supply.net_air_made_kg * 1e3),
    ]
}

/// `closed-loop` (1 s), `misfire` (1.5 s) and `air-supply` shortened to 5 s (2 s of settling,
/// then 3 s: six periods of its load).
pub fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "closed-loop",
            sets: &[],
            figures: loop_figures,
        },
        Case {
            name: "misfire",
            sets: &[],
            figures: loop_figures,
        },
        Case {
            name: "air-supply",
            sets: &["simulation.t_end_s=5"],
            figures: supply_figures,
        },
    ]
}

/// One figure of one case: the two ensembles' means and standard deviations.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: &'static str,
    pub figure: &'static str,
    pub mean: f64,
    pub mean_tight: f64,
    pub sd: f64,
    pub sd_tight: f64,
}

impl Row {
    /// `|mean - mean_tight| / sd_tight` (0 when both are equal to [`ROUND_OFF`], infinite
    /// when the tight ensemble has no spread but the means differ).
    pub fn mean_ratio(&self) -> f64 {
        let d = (self.mean - self.mean_tight).abs();
        if d <= ROUND_OFF * self.mean_tight.abs() {
            0.0
        } else {
            d / self.sd_tight
        }
    }

    /// `sd / sd_tight - 1` (0 when both are equal to [`ROUND_OFF`] of the mean).
    pub fn sd_ratio(&self) -> f64 {
        let floor = ROUND_OFF * self.mean_tight.abs();
        if (self.sd - self.sd_tight).abs() <= floor {
            0.0
        } else {
            self.sd / self.sd_tight - 1.0
        }
    }

    /// Both bars held (and every figure finite).
    pub fn passes(&self) -> bool {
        self.mean_ratio() <= MEAN_BAR && self.sd_ratio().abs() <= SD_BAR
    }
}

/// The work of an ensemble's runs, summed: steps, rejected attempts, right-hand sides,
/// Jacobians, LU factorisations.
#[derive(Clone, Copy, Debug, Default)]
pub struct Work {
    pub runs: u64,
    pub simulated_s: f64,
    pub steps: u64,
    pub rejected: u64,
    pub rhs: u64,
    pub jacobians: u64,
    pub lus: u64,
}

impl Work {
    fn add(&mut self, s: &Summary) {
        self.runs += 1;
        self.simulated_s += s.t_reached_s;
        self.steps += s.solver.steps;
        self.rejected += s.solver.rejected_steps;
        self.rhs += s.solver.rhs_evaluations;
        self.jacobians += s.solver.jacobian_evaluations;
        self.lus += s.solver.lu_factorisations;
    }
}

/// What [`compare`] measured.
pub struct Outcome {
    pub rows: Vec<Row>,
    /// The work at the settings under test, then at the tight setting.
    pub work: (Work, Work),
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Run every case's [`SEEDS`] seeds with `settings` (overrides such as
/// `simulation.rtol=1e-5`; none: the defaults) and with [`TIGHT`], all in one batch on
/// `threads` threads, and compare the figures. Panics, naming the run, if one fails.
pub fn compare(settings: &[String], threads: Option<usize>) -> Outcome {
    compare_many(&[settings.to_vec()], threads)
        .pop()
        .expect("one outcome")
}

/// [`compare`] for several settings against one tight ensemble (run once), all in one batch.
pub fn compare_many(settings: &[Vec<String>], threads: Option<usize>) -> Vec<Outcome> {
    let cases = cases();
    // Group 0 is the tight ensemble, group g + 1 the settings g.
    let groups = settings.len() + 1;
    let mut scenarios = Vec::new();
    let mut index = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for g in 0..groups {
            for seed in 1..=SEEDS {
                let mut sets: Vec<String> = case.sets.iter().map(|s| s.to_string()).collect();
                sets.push(format!("sensors.seed={seed}"));
                if g == 0 {
                    sets.extend(TIGHT.iter().map(|s| s.to_string()));
                } else {
                    sets.extend(settings[g - 1].iter().cloned());
                }
                let scenario = Scenario::load(case.name, &sets)
                    .unwrap_or_else(|e| panic!("{} {sets:?}: {e}", case.name));
                scenarios.push(scenario);
                index.push((c, g, seed));
            }
        }
    }
    let results = batch::run_all(&scenarios, threads);
    // figures[case][group] = one run's figures per seed.
    let mut figures: Vec<Vec<Vec<Figures>>> =
        cases.iter().map(|_| vec![Vec::new(); groups]).collect();
    let mut work = vec![Work::default(); groups];
    for (r, &(c, g, seed)) in results.iter().zip(&index) {
        let name = cases[c].name;
        let s = match r {
            Ok(s) => s,
            Err(e) => panic!("{name} seed {seed} (group {g}) did not start: {e}"),
        };
        assert!(
            s.complete,
            "{name} seed {seed} (group {g}) failed: {:?}",
            s.failure
        );
        work[g].add(s);
        figures[c][g].push((cases[c].figures)(s));
    }
    (1..groups)
        .map(|g| {
            let mut rows = Vec::new();
            for (case, per_group) in cases.iter().zip(&figures) {
                let (at, tight) = (&per_group[g], &per_group[0]);
                for (f, &(figure, _)) in at[0].iter().enumerate() {
                    let a: Vec<f64> = at.iter().map(|v| v[f].1).collect();
                    let b: Vec<f64> = tight.iter().map(|v| v[f].1).collect();
                    let ((mean, sd), (mean_tight, sd_tight)) = (mean_sd(&a), mean_sd(&b));
                    rows.push(Row {
                        case: case.name,
                        figure,
                        mean,
                        mean_tight,
                        sd,
                        sd_tight,
                    });
                }
            }
            Outcome {
                rows,
                work: (work[g], work[0]),
            }
        })
        .collect()
}

/// The comparison as a table, one line per figure.
pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<12} {:<30} {:>12} {:>12} {:>10} {:>10} {:>8} {:>8}\n",
        "scenario", "figure", "mean", "mean tight", "sd", "sd tight", "dmean/sd", "sd ratio"
    );
    for r in rows {
        out += &format!(
            "{:<12} {:<30} {:>12.5} {:>12.5} {:>10.4} {:>10.4} {:>8.3} {:>+8.3}{}\n",
            r.case,
            r.figure,
            r.mean,
            r.mean_tight,
            r.sd,
            r.sd_tight,
            r.mean_ratio(),
            r.sd_ratio(),
            if r.passes() { "" } else { "  FAILS" }
        );
    }
    out
}
