//! Benchmark: the same closed-loop grid on 1 and on 2 threads. Prints runs per second for
//! each, the speed-up, and whether the two `results.csv` are identical apart from the
//! `wall_time_s` column.
//!
//! `cargo run --release -p flpec-study --example threads [-- N]` (an N x N grid over
//! piston.mass_kg x supply.pressure_pa; default 8, i.e. 64 runs of 1 s). Run it on a quiet
//! machine: other processes on the cores slow the 2-thread run first.

use flpec_study::{sweep_into, EngineModel, Folder, Overrides, RunOptions, Study};

fn without_wall(csv: &str) -> Vec<String> {
    let mut rows = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(csv.as_bytes());
    let records: Vec<csv::StringRecord> = rows.records().map_while(Result::ok).collect();
    let wall = records
        .first()
        .and_then(|h| h.iter().position(|c| c.contains("wall")))
        .unwrap_or(usize::MAX);
    records
        .iter()
        .map(|r| {
            r.iter()
                .enumerate()
                .filter(|(i, _)| *i != wall)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(8);
    let o = Overrides {
        scenario: Some("closed-loop".into()),
        varies: vec![
            "piston.mass_kg=0.35:0.7".into(),
            "supply.pressure_pa=550e3:800e3".into(),
        ],
        design: Some(format!("grid:{n}")),
        ..Overrides::default()
    };
    let study = Study::resolve(None, &o).expect("a valid study");
    let model = EngineModel::new(&study).expect("a valid scenario");
    let mut texts = Vec::new();
    let mut rates = Vec::new();
    for jobs in [1, 2] {
        let dir = std::env::temp_dir().join(format!("flpec-threads-bench-{jobs}"));
        let _ = std::fs::remove_dir_all(&dir);
        let options = RunOptions {
            jobs,
            ..RunOptions::default()
        };
        let folder = Folder {
            plots: false,
            ..Folder::new(&dir)
        };
        let r = sweep_into(&study, &model, &options, &folder)
            .expect("the study runs")
            .result;
        let rate = r.rows.len() as f64 / r.wall_time_s;
        println!(
            "{jobs} thread(s): {} runs in {:.2} s, {rate:.1} runs/s",
            r.rows.len(),
            r.wall_time_s
        );
        rates.push(rate);
        texts.push(std::fs::read_to_string(dir.join("results.csv")).expect("results.csv"));
    }
    println!(
        "speed-up {:.2}x; results.csv {} apart from wall_time_s",
        rates[1] / rates[0],
        if without_wall(&texts[0]) == without_wall(&texts[1]) {
            "identical"
        } else {
            "DIFFERENT"
        }
    );
}
