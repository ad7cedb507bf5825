//! The engine's vocabulary: what is assembled, what the actuators hold, which parts move, and
//! what the reset map and a spark report.

use crate::mechanics::Contact;

/// Which parts of the device are assembled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Configuration {
    /// The combustion chamber alone, its valve held shut (the injection test, figure 5).
    Chamber,
    /// The chamber venting through the combustion valve to the atmosphere (figure 6).
    OpenChamber,
    /// The whole device (figure 8).
    Device,
}

/// Actuator inputs, held constant between integration segments by the run loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Inputs {
    /// The injector is open.
    pub injector_open: bool,
    /// The exhaust solenoid is energised.
    pub exhaust_solenoid_on: bool,
    /// The combustion valve is held on its seat whatever the pressures.
    pub combustion_valve_held_shut: bool,
}

/// The moving parts, in the order of their event functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// The combustion valve.
    CombustionValve,
    /// The liquid piston.
    Piston,
    /// The exhaust valve.
    ExhaustValve,
}

impl Part {
    /// Every part, in the order of their event functions.
    pub const ALL: [Part; 3] = [Part::CombustionValve, Part::Piston, Part::ExhaustValve];

    /// Name used in event logs.
    pub fn name(self) -> &'static str {
        match self {
            Part::CombustionValve => "combustion_valve",
            Part::Piston => "piston",
            Part::ExhaustValve => "exhaust_valve",
        }
    }

    /// The mode of paper 4.2's initial state: the valves shut, the piston free at rest.
    pub fn initial_contact(self) -> Contact {
        match self {
            Part::CombustionValve | Part::ExhaustValve => Contact::Lower,
            Part::Piston => Contact::Free,
        }
    }
}

/// What kind of change a [`Transition`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TransitionKind {
    /// Left the lower stop (a valve lifts off its seat; the piston leaves `V_e,min`).
    LiftOff,
    /// Left the upper stop (a valve leaves full lift; the piston leaves `V_e,max`).
    LeaveStop,
    /// Came to rest on the lower stop (a valve seats; the piston at `V_e,min`).
    Seat,
    /// Came to rest on the upper stop (a valve at full lift; the piston at `V_e,max`).
    Stop,
    /// Hit a stop inelastically and stays free (the net force already pulls it away): an
    /// impact velocity zeroed without a mode change.
    Impact,
}

impl TransitionKind {
    /// The kind of a change from mode `from` to mode `to`.
    pub fn of(from: Contact, to: Contact) -> TransitionKind {
        match (from, to) {
            (Contact::Lower, Contact::Free) => TransitionKind::LiftOff,
            (Contact::Upper, Contact::Free) => TransitionKind::LeaveStop,
            (_, Contact::Lower) => TransitionKind::Seat,
            (_, Contact::Upper) => TransitionKind::Stop,
            (Contact::Free, Contact::Free) => TransitionKind::Impact,
        }
    }

    /// The label in event logs: `lift_off`, `leave_stop`, `seat`, `stop`, `impact`.
    pub fn as_str(self) -> &'static str {
        match self {
            TransitionKind::LiftOff => "lift_off",
            TransitionKind::LeaveStop => "leave_stop",
            TransitionKind::Seat => "seat",
            TransitionKind::Stop => "stop",
            TransitionKind::Impact => "impact",
        }
    }
}

/// A discrete change of a part's mode, reported by [`super::Engine::settle`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Which part.
    pub part: Part,
    /// Mode before.
    pub from: Contact,
    /// Mode after.
    pub to: Contact,
    /// Velocity before an inelastic impact (position unit per second), if one happened.
    pub impact_velocity: Option<f64>,
    /// Kinetic energy lost in that impact \[J\].
    pub impact_loss_j: f64,
}

impl Transition {
    /// What kind of change this is.
    pub fn kind(&self) -> TransitionKind {
        TransitionKind::of(self.from, self.to)
    }

    /// A short label for event logs: [`TransitionKind::as_str`] of [`Transition::kind`].
    pub fn label(&self) -> &'static str {
        self.kind().as_str()
    }
}

/// What a spark started.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spark {
    /// Spark time \[s\].
    pub t_s: f64,
    /// Charge mass the energy was computed from \[kg\].
    pub charge_kg: f64,
    /// `E_c` \[J\].
    pub charge_energy_j: f64,
    /// `m_c(t_s)` \[kg\].
    pub chamber_mass_kg: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transition_kinds_and_labels() {
        use Contact::*;
        let t = |from, to| Transition {
            part: Part::Piston,
            from,
            to,
            impact_velocity: None,
            impact_loss_j: 0.0,
        };
        let cases = [
            (Lower, Free, TransitionKind::LiftOff, "lift_off"),
            (Upper, Free, TransitionKind::LeaveStop, "leave_stop"),
            (Free, Lower, TransitionKind::Seat, "seat"),
            (Upper, Lower, TransitionKind::Seat, "seat"),
            (Free, Upper, TransitionKind::Stop, "stop"),
            (Lower, Upper, TransitionKind::Stop, "stop"),
            (Free, Free, TransitionKind::Impact, "impact"),
        ];
        for (from, to, kind, label) in cases {
            assert_eq!(t(from, to).kind(), kind);
            assert_eq!(t(from, to).label(), label);
        }
    }
}
