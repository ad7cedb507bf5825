// Shared by the tests of this crate: a model over a plain function.
#![allow(dead_code)]

use flpec_study::{Evaluation, Model, Point};

/// A model whose single metric `y` is `f(values)`; `None` from `f` is a failed run.
pub struct FnModel<F> {
    pub names: Vec<String>,
    pub f: F,
}

impl<F: Fn(&[f64]) -> Option<f64> + Sync> Model for FnModel<F> {
    fn metrics(&self) -> &[String] {
        &self.names
    }
    fn evaluate(&self, p: &Point) -> Evaluation {
        match (self.f)(&p.values) {
            Some(y) => Evaluation::ok(vec![Some(y)]),
            None => Evaluation::failed(1, format!("no value at {:?}, with a comma", p.values)),
        }
    }
}

pub fn model<F: Fn(&[f64]) -> Option<f64> + Sync>(f: F) -> FnModel<F> {
    FnModel {
        names: vec!["y".into()],
        f,
    }
}

pub fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("flpec-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}
