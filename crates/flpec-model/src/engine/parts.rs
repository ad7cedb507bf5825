//! The table of moving parts: for each part the configuration has, where its state sits, its
//! travel between the stops, its mode and its impact mass. The reset map, the event functions
//! and the evaluation all read the same table.

use super::types::Part;
use super::Layout;
use crate::mechanics::{CombustionValve, Contact, ExhaustValve, LiquidPiston, Travel};

/// One moving part of the assembled engine.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MovingPart {
    /// Which part.
    pub part: Part,
    /// Index of its position in the state; its velocity is at `state + 1`.
    pub state: usize,
    /// Its stops (in the position's unit: m for a valve, m^3 for the piston).
    pub travel: Travel,
    /// Its mode now.
    pub contact: Contact,
    /// The mass an impact at velocity `v` loses `impact_mass v^2 / 2` \[J\] of: \[kg\] for a
    /// valve, `M / A^2` \[kg/m^4\] for the piston (its position is a volume).
    pub impact_mass: f64,
}

/// The parts present, indexed by [`Part`]; event functions `2k` (lower) and `2k + 1` (upper)
/// belong to the `k`-th present part in [`Part::ALL`] order.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct MovingParts {
    slots: [Option<MovingPart>; 3],
}

/// The slot of a part.
fn slot(part: Part) -> usize {
    match part {
        Part::CombustionValve => 0,
        Part::Piston => 1,
        Part::ExhaustValve => 2,
    }
}

impl MovingParts {
    /// The parts `layout` has, each in its initial mode.
    pub fn new(
        layout: &Layout,
        combustion_valve: &CombustionValve,
        piston: &LiquidPiston,
        exhaust_valve: &ExhaustValve,
    ) -> Self {
        let part = |part: Part, state: Option<usize>, travel: Travel, impact_mass: f64| {
            state.map(|state| MovingPart {
                part,
                state,
                travel,
                contact: part.initial_contact(),
                impact_mass,
            })
        };
        MovingParts {
            slots: [
                part(
                    Part::CombustionValve,
                    layout.combustion_valve,
                    combustion_valve.travel(),
                    combustion_valve.params.mass_kg,
                ),
                part(
                    Part::Piston,
                    layout.piston,
                    piston.travel(),
                    piston.params.mass_kg / piston.params.area_m2.powi(2),
                ),
                part(
                    Part::ExhaustValve,
                    layout.exhaust_valve,
                    exhaust_valve.travel(),
                    exhaust_valve.params.mass_kg,
                ),
            ],
        }
    }

    /// The part, if the configuration has it.
    pub fn get(&self, part: Part) -> Option<&MovingPart> {
        self.slots[slot(part)].as_ref()
    }

    /// Mode of a part; a part the configuration lacks reports its initial mode.
    pub fn contact(&self, part: Part) -> Contact {
        self.get(part).map_or(part.initial_contact(), |p| p.contact)
    }

    /// Whether a part moves freely (not at a stop). Its velocity is read as zero otherwise.
    pub fn is_free(&self, part: Part) -> bool {
        self.contact(part) == Contact::Free
    }

    /// The parts present, in event order.
    pub fn iter(&self) -> impl Iterator<Item = &MovingPart> {
        self.slots.iter().flatten()
    }

    /// The parts present, in event order, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut MovingPart> {
        self.slots.iter_mut().flatten()
    }

    /// Number of event functions (two per part present).
    pub fn event_count(&self) -> usize {
        2 * self.iter().count()
    }

    /// The part event function `k` belongs to, and whether it is the upper one.
    pub fn event(&self, k: usize) -> Option<(&MovingPart, bool)> {
        self.iter().nth(k / 2).map(|p| (p, k % 2 == 1))
    }

    /// Every part back in its initial mode.
    pub fn reset_modes(&mut self) {
        for p in self.iter_mut() {
            p.contact = p.part.initial_contact();
        }
    }
}

impl MovingParts {
    /// The part, mutably.
    pub fn get_mut(&mut self, part: Part) -> Option<&mut MovingPart> {
        self.slots[slot(part)].as_mut()
    }
}

impl super::Engine {
    /// The net force on `part`, positive away from its lower stop \[N; N m^2 for the piston\],
    /// as the reset map and the event functions read it (only its sign decides a mode). A
    /// combustion valve held shut reports `-1` (closing, whatever the pressures). Without an
    /// evaluation (a state outside the domain) a part reports the sign that keeps it where it
    /// is: `+1` at its upper stop, `-1` otherwise.
    pub(super) fn net_force(&self, part: Part, ev: Option<&super::Evaluation>) -> f64 {
        if part == Part::CombustionValve && self.inputs.combustion_valve_held_shut {
            return -1.0;
        }
        match ev {
            Some(ev) => match part {
                Part::CombustionValve => ev.combustion_valve_force_n,
                Part::Piston => ev.piston_force,
                Part::ExhaustValve => ev.exhaust_valve_force_n,
            },
            None if self.parts.contact(part) == Contact::Upper => 1.0,
            None => -1.0,
        }
    }
}
