//! flpec-fit: identify a scenario's parameters from measured traces.
//!
//! The paper fits its model by hand: `Cd a` of the injector to the chamber pressure during
//! injection (its figure 5), then `K`, `A` of the heat-release rate (18) and the latch force
//! `F_M` of (19) to the pressure after the spark (figure 6). A fit here is a function over a
//! scenario: [`problem::Problem::new`] loads the scenario and the measured CSV and checks
//! everything once (bad data are refused naming the file, the line or column, and what is
//! allowed), [`solve::fit`] runs a bounded Levenberg-Marquardt on whole simulations read at
//! the data's instants, and [`report`] says how well the data determine each parameter.
//!
//! ```no_run
//! use flpec_fit::{fit, Problem, FitOptions, FitSpec};
//! let spec = FitSpec {
//!     scenario: Some("injection".into()),
//!     data: Some("data/fit/injection.csv".into()),
//!     param: vec!["injector.cd_area_m2=3e-7:1.3e-6".into()],
//!     ..FitSpec::default()
//! };
//! let problem = Problem::new(&spec).unwrap();
//! let fitted = fit(&problem, &FitOptions::default()).unwrap();
//! let report = flpec_fit::report::report(&problem, &fitted).unwrap();
//! println!("Cd a = {} +- {}", report.parameters[0].value, report.parameters[0].std_error);
//! ```
//!
//! Layout: [`data`] (the measured CSV), [`spec`] (flags and fit files), [`problem`] (the
//! residuals), [`transform`] (bounds), [`solve`] (the optimiser, multistart, statistics),
//! [`stats`] (covariance, intervals, noise), [`report`] (`fit.json`, `fitted.toml`),
//! [`plots`], [`output`] (the files in the output folder).
#![warn(missing_docs)]

pub mod data;
mod error;
pub mod lhs;
pub mod output;
pub mod plots;
pub mod problem;
pub mod report;
pub mod solve;
pub mod spec;
pub mod stats;
pub mod transform;

pub use error::FitError;
pub use problem::Problem;
pub use solve::{fit, FitOptions, Fitted};
pub use spec::FitSpec;
