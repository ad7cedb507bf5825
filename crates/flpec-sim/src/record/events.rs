//! `events.csv`: one line per discrete event, `t_s,event,detail`.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use flpec_control::Event;
use flpec_model::plant::{Ignition, PlantEvent};

use super::create;
use crate::run::{Observer, RunEvent};
use crate::summary::Summary;

/// The `events.csv` line of `event`, `(t_s, name, detail)`, or `None` for what is not a
/// discrete event (samples, rows, step ends, progress). Names: `<part>_<transition>`
/// (`combustion_valve_lift_off`, `piston_stop`, ...), `<check valve>_open` / `_close`,
/// the controller's detections (`end_of_pumping`, `recovery`, ...), the command edges
/// (`injection_start`, ...), `spark`, `misfire`, `run_incomplete`.
pub fn event_line(event: &RunEvent<'_>) -> Option<(f64, String, String)> {
    Some(match *event {
        RunEvent::Plant(PlantEvent::Transition {
            t_s,
            part,
            kind,
            impact_velocity,
            impact_loss_j,
            ..
        }) => {
            let detail = match impact_velocity {
                Some(v) => {
                    format!("impact velocity {v:.4e}, kinetic energy lost {impact_loss_j:.4e} J")
                }
                None => String::new(),
            };
            (*t_s, format!("{}_{}", part.name(), kind.as_str()), detail)
        }
        RunEvent::Plant(PlantEvent::CheckValve { t_s, valve, open }) => {
            let edge = if *open { "open" } else { "close" };
            (*t_s, format!("{}_{edge}", valve.as_str()), String::new())
        }
        RunEvent::Plant(_) => return None,
        RunEvent::Detected {
            t_s,
            event,
            recovery,
            sensed,
        } => {
            let detail = match event {
                Event::EndOfPumping => format!(
                    "sensed P_e {:.0} Pa, P_p {:.0} Pa",
                    sensed.pe_pa, sensed.pp_pa
                ),
                Event::Recovery => recovery.map_or(String::new(), |r| r.as_str().to_string()),
                _ => String::new(),
            };
            (t_s, event.as_str().to_string(), detail)
        }
        RunEvent::Command { t_s, edge } => (t_s, edge.as_str().to_string(), String::new()),
        RunEvent::Spark(s) => match s.ignition {
            Ignition::Fired(sp) => (
                s.t_s,
                "spark".into(),
                format!(
                    "E_c {:.3} J from {:.4e} kg",
                    sp.charge_energy_j, sp.charge_kg
                ),
            ),
            Ignition::Misfired => (
                s.t_s,
                "misfire".into(),
                "spark commanded, no ignition (faults.misfire_sparks)".into(),
            ),
        },
        RunEvent::Incomplete { t_s, reason } => (t_s, "run_incomplete".into(), reason.into()),
        RunEvent::Start { .. }
        | RunEvent::Sample { .. }
        | RunEvent::Decision { .. }
        | RunEvent::Row { .. }
        | RunEvent::Probe { .. }
        | RunEvent::Cycle(_)
        | RunEvent::Progress { .. } => return None,
    })
}

/// Writes `events.csv`: `t_s,event,detail`.
pub struct EventsCsv {
    out: BufWriter<File>,
}

impl EventsCsv {
    /// Create `path` and write the header.
    pub fn create(path: &Path) -> io::Result<Self> {
        let mut out = create(path)?;
        writeln!(out, "t_s,event,detail")?;
        Ok(EventsCsv { out })
    }
}

impl Observer for EventsCsv {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        if let Some((t_s, name, detail)) = event_line(event) {
            let detail = detail.replace('"', "'");
            writeln!(self.out, "{t_s:.9},{name},\"{detail}\"")?;
        }
        Ok(())
    }
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        self.out.flush()
    }
}
