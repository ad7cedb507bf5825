//! Designs: where in the unit cube `[0, 1]^d` the runs go. A design knows nothing of the keys:
//! each varied key maps its coordinate to a value through its distribution. This module
//! imports nothing of the crate: the study ([`crate::setup`]) takes a design, not the other
//! way round.
//!
//! | spelling | runs | points |
//! |---|---|---|
//! | `grid:N`, `grid:NxM..` | `N^d` (or `N M ..`) | every combination of `N` evenly spaced levels per key, ends included, the last key fastest |
//! | `lhs:N` | `N` | Latin hypercube: each key's range cut in `N` strata, each stratum used once |
//! | `sobol:N` | `N` | Owen-scrambled Sobol sequence; with sensitivity, the Saltelli scheme: `N / (d + 2)` base points, each giving rows `A`, `B`, `AB1`..`ABd` |
//! | `mc:N` | `N` | independent uniform draws (Monte Carlo; with distributions, an uncertainty study) |

mod grid;
mod monte_carlo;
mod sobol;

use flpec_sim::sampling::latin_hypercube;
use serde::Serialize;

pub use sobol::MIN_SALTELLI_BASE;

/// Largest number of runs a design may ask for.
pub const MAX_RUNS: usize = 1_000_000;

/// A design and its size.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Design {
    /// Full factorial grid: levels per key (one entry for all keys, or one per key).
    Grid {
        /// Levels per key.
        points: Vec<usize>,
    },
    /// Latin hypercube of `samples` runs.
    Lhs {
        /// Runs.
        samples: usize,
    },
    /// Scrambled Sobol points (Saltelli scheme with sensitivity) in `samples` runs at most.
    Sobol {
        /// Runs (a budget: the Saltelli scheme uses the largest multiple of `d + 2` in it).
        samples: usize,
    },
    /// Monte Carlo: `samples` independent draws.
    #[serde(rename = "mc")]
    MonteCarlo {
        /// Runs.
        samples: usize,
    },
}

/// One planned run: its design coordinates and, for the Saltelli scheme, its block.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// Coordinates in `[0, 1]`, one per design dimension.
    pub u: Vec<f64>,
    /// `A`, `B`, `AB1`.. for the Saltelli scheme; empty otherwise.
    pub block: String,
}

impl Design {
    /// Parse `grid:15`, `grid:15x10`, `lhs:200`, `sobol:1024`, `mc:500`.
    pub fn parse(text: &str) -> Result<Design, String> {
        let (kind, n) = text
            .split_once(':')
            .ok_or_else(|| "expected grid:N, lhs:N, sobol:N or mc:N".to_string())?;
        let count = |s: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{s}` is not a whole number of samples"))
        };
        Ok(match kind.trim() {
            "grid" => Design::Grid {
                points: n.split('x').map(count).collect::<Result<_, _>>()?,
            },
            "lhs" => Design::Lhs { samples: count(n)? },
            "sobol" => Design::Sobol { samples: count(n)? },
            "mc" => Design::MonteCarlo { samples: count(n)? },
            other => return Err(format!("unknown design `{other}` (grid, lhs, sobol, mc)")),
        })
    }

    /// The spelling `parse` reads.
    pub fn spelling(&self) -> String {
        match self {
            Design::Grid { points } => format!(
                "grid:{}",
                points
                    .iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join("x")
            ),
            Design::Lhs { samples } => format!("lhs:{samples}"),
            Design::Sobol { samples } => format!("sobol:{samples}"),
            Design::MonteCarlo { samples } => format!("mc:{samples}"),
        }
    }

    /// Levels per key of a grid over `dims` keys.
    pub fn grid_levels(&self, dims: usize) -> Option<Vec<usize>> {
        match self {
            Design::Grid { points } if points.len() == 1 => Some(vec![points[0]; dims]),
            Design::Grid { points } => Some(points.clone()),
            _ => None,
        }
    }

    /// Whether the design fits `dims` keys (and sensitivity, if asked); the message says what
    /// is missing, with the numbers.
    pub fn check(&self, dims: usize, sensitivity: bool) -> Result<(), String> {
        let s = self.spelling();
        if sensitivity && !matches!(self, Design::Sobol { .. }) {
            return Err(format!(
                "design {s}: Sobol sensitivity indices need the Saltelli scheme, design sobol:N"
            ));
        }
        match self {
            Design::Grid { points } => {
                if points.len() != 1 && points.len() != dims {
                    return Err(format!(
                        "design {s}: {} axis sizes for {dims} varied keys (give one, or one per key)",
                        points.len()
                    ));
                }
                if let Some(&p) = points.iter().find(|&&p| p < 2) {
                    return Err(format!(
                        "design {s}: a grid needs at least 2 points per key, given {p}"
                    ));
                }
                let total = self
                    .grid_levels(dims)
                    .unwrap_or_default()
                    .iter()
                    .try_fold(1usize, |acc, &p| acc.checked_mul(p))
                    .filter(|&t| t <= MAX_RUNS);
                if total.is_none() {
                    return Err(format!(
                        "design {s}: more than {MAX_RUNS} runs for {dims} varied keys"
                    ));
                }
            }
            Design::Lhs { samples }
            | Design::MonteCarlo { samples }
            | Design::Sobol { samples } => {
                if *samples < 2 {
                    return Err(format!(
                        "design {s}: needs at least 2 samples, given {samples}"
                    ));
                }
                if *samples > MAX_RUNS {
                    return Err(format!("design {s}: more than {MAX_RUNS} runs"));
                }
                if matches!(self, Design::Sobol { .. }) {
                    sobol::check(*samples, dims, sensitivity)
                        .map_err(|e| format!("design {s}: {e}"))?;
                }
            }
        }
        Ok(())
    }

    /// The runs, in run-index order. `seed` scrambles or draws; the same seed gives the same
    /// plan.
    pub fn plan(&self, dims: usize, seed: u64, sensitivity: bool) -> Vec<Planned> {
        let plain = |u: Vec<Vec<f64>>| {
            u.into_iter()
                .map(|u| Planned {
                    u,
                    block: String::new(),
                })
                .collect()
        };
        match self {
            Design::Grid { .. } => plain(grid::points(&self.grid_levels(dims).unwrap_or_default())),
            Design::Lhs { samples } => plain(latin_hypercube(*samples, dims, seed)),
            Design::MonteCarlo { samples } => plain(monte_carlo::points(*samples, dims, seed)),
            Design::Sobol { samples } if sensitivity => sobol::saltelli(*samples, dims, seed),
            Design::Sobol { samples } => plain(sobol::points(*samples, dims, seed)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_spells() {
        for s in ["grid:15", "grid:15x10", "lhs:200", "sobol:1024", "mc:500"] {
            assert_eq!(Design::parse(s).unwrap().spelling(), s);
        }
        assert!(Design::parse("grid").is_err());
        assert!(Design::parse("halton:5").is_err());
    }

    #[test]
    fn checks_name_the_shortfall() {
        let e = Design::parse("sobol:20")
            .unwrap()
            .check(3, true)
            .unwrap_err();
        assert!(e.contains("need at least") && e.contains("given 20"), "{e}");
        assert!(Design::parse("grid:1").unwrap().check(2, false).is_err());
        assert!(Design::parse("grid:3x3").unwrap().check(3, false).is_err());
        assert!(Design::parse("lhs:10").unwrap().check(2, true).is_err());
        assert!(Design::parse("mc:1").unwrap().check(2, false).is_err());
        Design::parse("sobol:80").unwrap().check(3, true).unwrap();
    }
}
