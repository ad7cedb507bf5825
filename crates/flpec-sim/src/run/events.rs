//! The typed stream a run emits: every output (trace, events.csv, summary.json, plots, a
//! progress bar) is an [`Observer`] of it.

use std::io;

use flpec_control::{Commands, CycleRecord, Event, Recovery, Sample};
use flpec_model::engine::Evaluation;
use flpec_model::plant::{Ignition, PlantEvent};

use crate::summary::Summary;

/// A change of a held command, at the sample instant it was commanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CommandEdge {
    /// The injector opened.
    InjectionStart,
    /// The injector closed.
    InjectionStop,
    /// The exhaust solenoid was energised.
    ExhaustOpen,
    /// The exhaust solenoid was released.
    ExhaustClose,
}

impl CommandEdge {
    /// The name used in `events.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            CommandEdge::InjectionStart => "injection_start",
            CommandEdge::InjectionStop => "injection_stop",
            CommandEdge::ExhaustOpen => "exhaust_open",
            CommandEdge::ExhaustClose => "exhaust_close",
        }
    }
}

/// What a spark found, read from the plant at the spark instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SparkRecord {
    /// When \[s\].
    pub t_s: f64,
    /// Ignited, or misfired (`[faults] misfire_sparks`).
    pub ignition: Ignition,
    /// `P_c` just before the spark \[Pa\].
    pub pc_pa: f64,
    /// Mass delivered to the reservoir up to the spark \[kg\].
    pub reservoir_mass_out_kg: f64,
    /// Heat released up to the spark \[J\].
    pub heat_released_j: f64,
    /// `sum E_c` of the sparks before this one \[J\].
    pub fuel_energy_before_j: f64,
    /// The plant's cumulative energy terms at the spark (the per-cycle breakdown's marks).
    pub ledger: flpec_model::engine::EnergyLedger,
}

/// One item of a run's stream, in time order.
#[derive(Clone, Copy, Debug)]
pub enum RunEvent<'a> {
    /// Before anything else: the trace's column names (first `t_s`, units in every name).
    Start {
        /// The columns of every [`RunEvent::Row`].
        columns: &'a [String],
    },
    /// A sensor sample instant: the plant's true state there and what the sensors read.
    Sample {
        /// The plant's derived quantities at the sample instant.
        truth: &'a Evaluation,
        /// The sample handed to the controller (noisy, filtered, possibly missing values).
        sensed: &'a Sample,
    },
    /// What the controller returned for the sample of the [`RunEvent::Sample`] just before
    /// (the commands held on `[t_k, t_k + dt)`), emitted right after the controller's step and
    /// before anything it detected: the sample and the commands together are the controller's
    /// whole input/output stream (`samples.csv`, `commands.csv`).
    Decision {
        /// The sample the controller was handed.
        sensed: &'a Sample,
        /// What it returned.
        commands: Commands,
    },
    /// A trace row at an output instant (`values[0]` is `t_s`).
    Row {
        /// One value per column of [`RunEvent::Start`].
        values: &'a [f64],
    },
    /// The trace's columns at a requested instant ([`super::RunOptions::probes_s`]).
    Probe {
        /// One value per column of [`RunEvent::Start`].
        values: &'a [f64],
    },
    /// Something the plant reported (a valve lift-off, an impact, a check valve, a step end).
    Plant(&'a PlantEvent),
    /// What the controller detected at a sample (end of pumping, a recovery, ...).
    Detected {
        /// When \[s\].
        t_s: f64,
        /// What.
        event: Event,
        /// Why, for [`Event::Recovery`].
        recovery: Option<Recovery>,
        /// The sample it was detected on.
        sensed: &'a Sample,
    },
    /// A held command changed.
    Command {
        /// When \[s\].
        t_s: f64,
        /// Which.
        edge: CommandEdge,
    },
    /// A spark was commanded.
    Spark(&'a SparkRecord),
    /// The controller completed a cycle (spark to spark).
    Cycle(&'a CycleRecord),
    /// Simulated time reached \[s\], after every sample.
    Progress {
        /// Reached \[s\].
        t_s: f64,
        /// The end of the run \[s\].
        t_end_s: f64,
    },
    /// The run stopped before its end: what was emitted so far is partial.
    Incomplete {
        /// Reached \[s\].
        t_s: f64,
        /// Why, in words.
        reason: &'a str,
    },
}

/// An observer of a run: fed every [`RunEvent`], then the summary.
pub trait Observer {
    /// One item of the stream.
    fn on_event(&mut self, _event: &RunEvent<'_>) -> io::Result<()> {
        Ok(())
    }
    /// The run is over (complete or not).
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        Ok(())
    }
}
