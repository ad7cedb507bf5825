//! A sweep into a study folder: the rows of an interrupted run read back (`--resume`), each
//! new row appended to `results.csv` as it finishes (an observer of [`sweep_from`]), and at
//! the end the table rewritten in run-index order, the plots drawn and `study.json` written.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use super::output;
use super::plots;
use crate::error::StudyError;
use crate::model::Model;
use crate::result::{Progress, Row, SweepResult};
use crate::run::{sweep_from, thread_pool, RunOptions, SweepObserver};
use crate::setup::Study;

/// Where a sweep writes, and what.
#[derive(Clone, Debug)]
pub struct Folder {
    /// Study folder for `results.csv`, `study.json` and `plots/` (made if missing).
    pub dir: PathBuf,
    /// Keep the rows already in `dir/results.csv` and run only the missing ones.
    pub resume: bool,
    /// Draw the plots (not for an interrupted study).
    pub plots: bool,
}

impl Folder {
    /// A folder with plots, not resumed.
    pub fn new(dir: impl Into<PathBuf>) -> Folder {
        Folder {
            dir: dir.into(),
            resume: false,
            plots: true,
        }
    }
}

/// What a sweep into a folder produced.
#[derive(Clone, Debug)]
pub struct WrittenSweep {
    /// What the sweep computed.
    pub result: SweepResult,
    /// Plot files written.
    pub plots: Vec<PathBuf>,
}

/// Appends each finished row to `results.csv`.
struct Appender<'a> {
    study: &'a Study,
    path: &'a Path,
    file: Mutex<std::fs::File>,
}

impl SweepObserver for Appender<'_> {
    fn row(&self, row: &Row, _progress: &Progress) -> Result<(), StudyError> {
        let line = output::row_line(self.study, row);
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|_| f.flush())
            .map_err(|e| StudyError::io(self.path, e))
    }
}

/// Run `study` on `model` into `folder`: see the [module documentation](self). The rows are
/// those of [`crate::sweep`]; the files are `results.csv`, `study.json` and `plots/`.
pub fn sweep_into(
    study: &Study,
    model: &dyn Model,
    options: &RunOptions,
    folder: &Folder,
) -> Result<WrittenSweep, StudyError> {
    let wall = Instant::now();
    let names: Vec<String> = model.metrics().to_vec();
    study.check_metrics(&names)?;
    let dir = &folder.dir;
    let header = output::header(study, &names);
    std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
    let path = dir.join(output::RESULTS);
    let mut kept = Vec::new();
    if folder.resume {
        output::check_resumable(dir, study)?;
        if path.exists() {
            kept = output::read_rows(&path, &header, study, &names)?;
        }
    }
    // The rows that will count (in the plan, the last of each index), in order.
    let planned = crate::run::points(study).len();
    let mut ordered = std::collections::BTreeMap::new();
    for row in kept {
        if row.index < planned {
            ordered.insert(row.index, row);
        }
    }
    output::write_study_json(dir, study, &names, None)?;
    // Start the file over with the rows kept, in order; new rows are appended.
    output::write_rows(&path, &header, study, ordered.values())?;
    let appender = Appender {
        study,
        path: &path,
        file: Mutex::new(
            std::fs::OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(|e| StudyError::io(&path, e))?,
        ),
    };
    let mut result = sweep_from(
        study,
        model,
        options,
        ordered.into_values().collect(),
        &appender,
    )?;
    drop(appender);
    output::write_rows(&path, &header, study, result.rows.iter())?;
    let mut plot_files = Vec::new();
    if folder.plots && !result.interrupted {
        let pool = thread_pool(options.jobs)?;
        plot_files =
            pool.install(|| plots::write_sweep_plots(study, &result, &dir.join("plots")))?;
    }
    result.wall_time_s = wall.elapsed().as_secs_f64();
    output::write_study_json(dir, study, &names, Some((&result, &plot_files)))?;
    result.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(WrittenSweep {
        result,
        plots: plot_files,
    })
}
