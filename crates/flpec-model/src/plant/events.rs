//! What the plant reports while it advances: typed, each with its located time.

pub use crate::engine::TransitionKind;
use crate::engine::{Evaluation, Part, Spark, Transition};
use crate::mechanics::Contact;

/// The device's three check valves, each a one-way orifice (MODEL.md 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CheckValve {
    /// Breathe-in valve, atmosphere -> combustion chamber (`mdot_1`).
    BreatheIn,
    /// Pump inlet, atmosphere -> pump chamber (`mdot_4`).
    PumpInlet,
    /// Pump outlet, pump chamber -> reservoir (`mdot_5`): the pump delivers while it is open.
    PumpOutlet,
}

impl CheckValve {
    /// All three, in a fixed order.
    pub const ALL: [CheckValve; 3] = [
        CheckValve::BreatheIn,
        CheckValve::PumpInlet,
        CheckValve::PumpOutlet,
    ];

    /// A stable snake_case name for logs.
    pub fn as_str(self) -> &'static str {
        match self {
            CheckValve::BreatheIn => "breathe_in",
            CheckValve::PumpInlet => "pump_inlet",
            CheckValve::PumpOutlet => "pump_outlet",
        }
    }

    /// Whether it flows at `ev`: its mass flow is positive (the upstream pressure exceeds the
    /// downstream one by the cracking pressure). A valve absent from the configuration never
    /// flows.
    pub fn is_open(self, ev: &Evaluation) -> bool {
        match self {
            CheckValve::BreatheIn => ev.mdot_1 > 0.0,
            CheckValve::PumpInlet => ev.mdot_4 > 0.0,
            CheckValve::PumpOutlet => ev.mdot_5 > 0.0,
        }
    }
}

/// What the plant reports as it advances, in time order.
#[derive(Clone, Copy, Debug, PartialEq)]
// `StepEnd` carries a whole evaluation (it grew with the reservoir's fields); events are
// queued in a reused buffer, so the size costs no allocation.
#[allow(clippy::large_enum_variant)]
pub enum PlantEvent {
    /// A moving part changed mode, located by the integrator (an event function's zero) or
    /// found by the reset map after a command change.
    Transition {
        /// When \[s\].
        t_s: f64,
        /// Which part.
        part: Part,
        /// Mode before.
        from: Contact,
        /// Mode after.
        to: Contact,
        /// What happened.
        kind: TransitionKind,
        /// Velocity before an inelastic impact (the part's position unit per second).
        impact_velocity: Option<f64>,
        /// Kinetic energy lost in that impact \[J\].
        impact_loss_j: f64,
    },
    /// A check valve started or stopped flowing. Located on the integrator's dense output by
    /// bisection to [`CHECK_VALVE_TIME_RESOLUTION_S`](super::CHECK_VALVE_TIME_RESOLUTION_S)
    /// between the instants the plant was advanced to; these valves have no event function
    /// (their flow is continuous), so the integration is not stopped for them.
    CheckValve {
        /// When \[s\].
        t_s: f64,
        /// Which valve.
        valve: CheckValve,
        /// `true`: started flowing; `false`: stopped.
        open: bool,
    },
    /// An accepted integration step ended here (before the reset map, if the step ended on an
    /// event). Observers that want extrema between samples (peak `P_c`) read these.
    StepEnd {
        /// When \[s\].
        t_s: f64,
        /// Every derived quantity at the step end.
        evaluation: Evaluation,
    },
    /// A spark ignited the charge ([`super::Plant::apply`]).
    Ignition(Spark),
    /// A spark was commanded and did not ignite (an ignition fault was set).
    Misfire {
        /// When \[s\].
        t_s: f64,
    },
}

impl PlantEvent {
    /// When it happened \[s\].
    pub fn t_s(&self) -> f64 {
        match *self {
            PlantEvent::Transition { t_s, .. }
            | PlantEvent::CheckValve { t_s, .. }
            | PlantEvent::StepEnd { t_s, .. }
            | PlantEvent::Misfire { t_s } => t_s,
            PlantEvent::Ignition(s) => s.t_s,
        }
    }

    pub(crate) fn transition(t_s: f64, tr: &Transition) -> PlantEvent {
        PlantEvent::Transition {
            t_s,
            part: tr.part,
            from: tr.from,
            to: tr.to,
            kind: tr.kind(),
            impact_velocity: tr.impact_velocity,
            impact_loss_j: tr.impact_loss_j,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_agree_with_the_engines_labels() {
        let modes = [Contact::Lower, Contact::Free, Contact::Upper];
        for from in modes {
            for to in modes {
                let tr = Transition {
                    part: Part::Piston,
                    from,
                    to,
                    impact_velocity: None,
                    impact_loss_j: 0.0,
                };
                assert_eq!(TransitionKind::of(from, to).as_str(), tr.label());
            }
        }
    }
}
