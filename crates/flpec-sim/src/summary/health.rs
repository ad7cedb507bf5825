//! Health warnings: a run that finished, and whose balances close, can still report numbers
//! that mislead a reader who takes them at face value. Each check here names what it saw, in
//! the units a user reads, and the bar it judged against; they go to `summary.json`'s
//! `warnings` and are printed, and the run still exits 0.
//!
//! - [`engine_stopped`]: the engine kept sparking but stopped firing (a spark rate that counts
//!   dead sparks).
//! - [`reservoir_out_of_band`]: a finite reservoir held within +-5 % of its set point for less
//!   than [`WITHIN_BAR`] of the time after its start-up, or ended below the controller's band.
//! - [`injection_at_bound`]: the controller's injection sat at one of its bounds for many cycles
//!   (it asked for more, or less, fuel than it may give).

use super::supply::{SupplySummary, WITHIN_FRACTION};
use super::{CombustionSummary, CycleSummary};

/// A spark whose charge energy `E_c` is below this fired nothing worth the name \[J\] (a
/// healthy cycle of the built-in scenarios has 40 to 100 J).
pub const DEAD_SPARK_J: f64 = 1.0;

/// This many dead sparks in a row at the end of a run is an engine that stopped firing.
pub const DEAD_SPARKS_AT_END: usize = 3;

/// The share of the time after start-up a reservoir should spend within +-5 % of its set point
/// \[-\] (the bar docs/AIR_SUPPLY.md judges the air supply by).
pub const WITHIN_BAR: f64 = 0.95;

/// The share of the cycles at an injection bound above which the bound is reported \[-\].
pub const AT_BOUND_SHARE: f64 = 0.2;

/// At least this many cycles at a bound before it is reported.
pub const AT_BOUND_MIN_CYCLES: usize = 3;

/// The engine stopped firing: the last [`DEAD_SPARKS_AT_END`] or more sparks each had
/// `E_c` below [`DEAD_SPARK_J`].
pub fn engine_stopped(combustion: &[CombustionSummary]) -> Option<String> {
    let dead = combustion
        .iter()
        .rev()
        .take_while(|c| c.ec_j < DEAD_SPARK_J)
        .count();
    if dead < DEAD_SPARKS_AT_END {
        return None;
    }
    let first = &combustion[combustion.len() - dead];
    Some(format!(
        "the engine stopped firing: the last {dead} of {} sparks (from t = {:.3} s) had a \
         charge energy E_c below {DEAD_SPARK_J} J; the spark rate counts them, the air made \
         does not",
        combustion.len(),
        first.t_spark_s
    ))
}

/// The reservoir's band: the share of the samples after start-up within +-5 % of the set
/// point (`within_after_start_up`, `None` if it never reached the band), and where it ended
/// against the controller's lower edge `lower_edge_pa` \[Pa\].
pub fn reservoir_out_of_band(
    supply: &SupplySummary,
    within_after_start_up: Option<f64>,
    lower_edge_pa: f64,
) -> Vec<String> {
    let kpa = |p: f64| p / 1e3;
    let mut w = Vec::new();
    match within_after_start_up {
        None => w.push(format!(
            "the reservoir never reached the band: it peaked at {:.0} kPa, the lower edge is \
             {:.0} kPa",
            kpa(supply.reservoir_max_pa),
            kpa(lower_edge_pa)
        )),
        Some(f) if f < WITHIN_BAR => w.push(format!(
            "the reservoir was within +-{:.0} % of {:.0} kPa for {:.0} % of the time after its \
             start-up (bar {:.0} %; it ranged {:.0} to {:.0} kPa after 2 s)",
            100.0 * WITHIN_FRACTION,
            kpa(supply.set_point_pa),
            100.0 * f,
            100.0 * WITHIN_BAR,
            kpa(supply.reservoir_min_pa),
            kpa(supply.reservoir_max_pa)
        )),
        Some(_) => {}
    }
    if supply.reservoir_end_pa < lower_edge_pa {
        w.push(format!(
            "the reservoir ended at {:.0} kPa, below the controller's band (lower edge {:.0} kPa)",
            kpa(supply.reservoir_end_pa),
            kpa(lower_edge_pa)
        ));
    }
    w
}

/// The injection sat at `injection_min_s` or `injection_max_s` \[s\] (the controller's bounds)
/// in at least [`AT_BOUND_MIN_CYCLES`] cycles and more than [`AT_BOUND_SHARE`] of them.
pub fn injection_at_bound(
    cycles: &[CycleSummary],
    injection_min_s: f64,
    injection_max_s: f64,
) -> Vec<String> {
    let at = |bound: f64| {
        cycles
            .iter()
            .filter(|c| (c.injection_duration_s - bound).abs() <= 1e-12 * bound.abs())
            .count()
    };
    let mut w = Vec::new();
    for (bound, key, what) in [
        (
            injection_max_s,
            "injection_max_s",
            "more fuel than it may give",
        ),
        (
            injection_min_s,
            "injection_min_s",
            "less fuel than it may give",
        ),
    ] {
        let n = at(bound);
        if n >= AT_BOUND_MIN_CYCLES && n as f64 > AT_BOUND_SHARE * cycles.len() as f64 {
            w.push(format!(
                "the injection sat at its bound controller.{key} = {bound} s in {n} of {} \
                 cycles: the controller asked for {what}",
                cycles.len()
            ));
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spark(t: f64, ec: f64) -> CombustionSummary {
        CombustionSummary {
            t_spark_s: t,
            charge_kg: 0.0,
            ec_j: ec,
            heat_released_j: 0.0,
            peak_pc_pa: 0.0,
            t_peak_pc_s: 0.0,
            valve_liftoff_s: None,
            valve_seat_s: None,
            max_valve_lift_m: 0.0,
        }
    }

    #[test]
    fn a_trailing_run_of_dead_sparks_is_an_engine_that_stopped() {
        let mut c: Vec<_> = (0..10).map(|i| spark(i as f64 * 0.1, 80.0)).collect();
        assert_eq!(engine_stopped(&c), None);
        c.push(spark(1.0, 0.5));
        c.push(spark(1.1, 0.0));
        assert_eq!(
            engine_stopped(&c),
            None,
            "two dead sparks are not yet a stop"
        );
        c.push(spark(1.2, 1e-12));
        let w = engine_stopped(&c).expect("three dead sparks at the end");
        assert!(w.contains("last 3 of 13 sparks (from t = 1.000 s)"), "{w}");
        // A misfire in the middle, the engine firing again after it: no warning.
        c.push(spark(1.3, 75.0));
        assert_eq!(engine_stopped(&c), None);
    }

    fn cycle(inj: f64) -> CycleSummary {
        CycleSummary {
            index: 0,
            t_spark_s: 0.0,
            period_s: None,
            injection_duration_s: inj,
            max_pp_pa: None,
            pe_at_pump_end_pa: None,
            pumped: None,
            pumped_mass_kg: None,
            next_injection_s: None,
            t_end_of_stroke_s: None,
            recovery: None,
            peak_pc_pa: 0.0,
            misfire: false,
            resparks: 0,
            sparks: 0,
            energy: None,
        }
    }

    #[test]
    fn cycles_at_a_bound_are_counted_against_a_share() {
        let mut c: Vec<_> = (0..20).map(|i| cycle(0.04 + 0.001 * i as f64)).collect();
        assert!(injection_at_bound(&c, 0.005, 0.08).is_empty());
        for x in c.iter_mut().take(4) {
            x.injection_duration_s = 0.08;
        }
        assert!(
            injection_at_bound(&c, 0.005, 0.08).is_empty(),
            "4 of 20 is 20 %, not above it"
        );
        c[4].injection_duration_s = 0.08;
        let w = injection_at_bound(&c, 0.005, 0.08);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("injection_max_s = 0.08 s in 5 of 20 cycles"),
            "{w:?}"
        );
    }
}
