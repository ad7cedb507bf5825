//! The moving parts: the combustion valve (19)-(20), the exhaust valve (21)-(22), the liquid
//! piston (23), the end stops they share, and the valves' common geometry ([`Poppet`]).
//!
//! Each moving part is one degree of freedom between two stops. Seats and stops are **modes**
//! ([`Contact`]), not penalty springs: at a stop the position and velocity are frozen until the
//! net force pulls the part away; an impact is inelastic (the velocity goes to zero and its
//! kinetic energy is booked as an impact loss). [`Travel`] owns the event functions that find
//! the instants of lift-off and impact and the reset applied there.

mod combustion_valve;
mod exhaust_valve;
mod piston;
mod poppet;

pub use combustion_valve::CombustionValve;
pub use exhaust_valve::ExhaustValve;
pub use piston::LiquidPiston;
pub use poppet::Poppet;

/// Where a part with two end stops is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// Resting on the lower stop (a valve on its seat; the piston at `V_e,min`).
    Lower,
    /// Moving freely between the stops.
    Free,
    /// Resting on the upper stop (a valve at full lift; the piston at `V_e,max`).
    Upper,
}

/// The result of [`Travel::settle`]: the consistent mode and state, and the impact if any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settled {
    /// The new mode.
    pub contact: Contact,
    /// Position (clamped onto the stop on impact).
    pub position: f64,
    /// Velocity (zero on impact or at a stop).
    pub velocity: f64,
    /// `Some(velocity before)` when an inelastic impact happened.
    pub impact_velocity: Option<f64>,
}

/// Which of a part's two event functions the integrator has just located a crossing of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Crossed {
    /// The `lower` function crossed (lift-off from the lower stop, or arrival at it).
    pub lower: bool,
    /// The `upper` function crossed (leaving the upper stop, or arrival at it).
    pub upper: bool,
}

/// The travel of a one-degree-of-freedom part between a lower and an upper stop.
///
/// Event functions (fixed directions, so the integrator's direction filter never changes):
/// - `lower` (reported when **falling** through zero): at the lower stop `-F_net` (lift-off when
///   the net force turns positive); moving, `position - lower` (impact); at the upper stop `+1`.
/// - `upper` (reported when **rising** through zero): at the upper stop `-F_net` (leaves when the
///   net force turns negative); moving, `position - upper` (impact); at the lower stop `-1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Travel {
    /// Lower stop, in the part's position unit.
    pub lower: f64,
    /// Upper stop.
    pub upper: f64,
}

impl Travel {
    /// The two event functions `[lower, upper]` for mode `contact`.
    pub fn event_functions(&self, contact: Contact, position: f64, net_force: f64) -> [f64; 2] {
        match contact {
            Contact::Lower => [-net_force, -1.0],
            Contact::Free => [position - self.lower, position - self.upper],
            Contact::Upper => [1.0, -net_force],
        }
    }

    /// The mode consistent with the state, applied after an event or a change of inputs.
    ///
    /// A part at a stop leaves it when the net force points away from it, or when the
    /// integrator has just located that crossing (`crossed`: the root finder may land exactly
    /// on `F_net = 0`, where the force alone cannot tell; the located crossing says it is
    /// rising). A moving part that has reached a stop (within `1e-9` of the travel, or as
    /// located) while moving into it stops inelastically, and then rests there unless the net
    /// force already points away.
    pub fn settle(
        &self,
        contact: Contact,
        position: f64,
        velocity: f64,
        net_force: f64,
        crossed: Crossed,
    ) -> Settled {
        let slack = 1e-9 * (self.upper - self.lower);
        let free = |position, velocity| Settled {
            contact: Contact::Free,
            position,
            velocity,
            impact_velocity: None,
        };
        match contact {
            Contact::Lower if net_force > 0.0 || crossed.lower => free(self.lower, 0.0),
            Contact::Upper if net_force < 0.0 || crossed.upper => free(self.upper, 0.0),
            Contact::Lower | Contact::Upper => Settled {
                contact,
                position,
                velocity: 0.0,
                impact_velocity: None,
            },
            Contact::Free => {
                if crossed.lower || (position <= self.lower + slack && velocity <= 0.0) {
                    let contact = if net_force > 0.0 {
                        Contact::Free
                    } else {
                        Contact::Lower
                    };
                    Settled {
                        contact,
                        position: self.lower,
                        velocity: 0.0,
                        impact_velocity: Some(velocity),
                    }
                } else if crossed.upper || (position >= self.upper - slack && velocity >= 0.0) {
                    let contact = if net_force < 0.0 {
                        Contact::Free
                    } else {
                        Contact::Upper
                    };
                    Settled {
                        contact,
                        position: self.upper,
                        velocity: 0.0,
                        impact_velocity: Some(velocity),
                    }
                } else {
                    free(position, velocity)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lift_off_and_impact() {
        let t = Travel {
            lower: 0.0,
            upper: 3e-3,
        };
        // On the seat, pushed closed: stays; pushed open: lifts off.
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, -5.0, Crossed::default())
                .contact,
            Contact::Lower
        );
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, 5.0, Crossed::default())
                .contact,
            Contact::Free
        );
        // Arriving at the stop: inelastic, velocity zeroed, rests if pushed into it.
        let s = t.settle(Contact::Free, 3e-3, 2.0, 1.0, Crossed::default());
        assert_eq!(
            (s.contact, s.velocity, s.impact_velocity),
            (Contact::Upper, 0.0, Some(2.0))
        );
        // Arriving at the seat while the force already pulls away: stays free, at rest.
        let s = t.settle(Contact::Free, -1e-15, -0.5, 3.0, Crossed::default());
        assert_eq!(
            (s.contact, s.position, s.velocity),
            (Contact::Free, 0.0, 0.0)
        );
        // Moving away from a stop it is at: no impact.
        assert_eq!(
            t.settle(Contact::Free, 0.0, 0.1, -1.0, Crossed::default())
                .impact_velocity,
            None
        );
        // Event functions change sign exactly at lift-off and at impact.
        assert!(t.event_functions(Contact::Lower, 0.0, -1.0)[0] > 0.0);
        assert!(t.event_functions(Contact::Lower, 0.0, 1.0)[0] < 0.0);
        assert!(t.event_functions(Contact::Free, 3.1e-3, 0.0)[1] > 0.0);
    }

    #[test]
    fn a_located_lift_off_at_exactly_zero_force_lifts_off() {
        // The root finder can return the point where F_net is exactly 0: the located crossing
        // decides (otherwise the part stays at the stop and its event, now at zero, is
        // disarmed: the valve would never open).
        let t = Travel {
            lower: 0.0,
            upper: 3e-3,
        };
        let crossed = Crossed {
            lower: true,
            upper: false,
        };
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, 0.0, Crossed::default())
                .contact,
            Contact::Lower
        );
        assert_eq!(
            t.settle(Contact::Lower, 0.0, 0.0, 0.0, crossed).contact,
            Contact::Free
        );
        assert_eq!(
            t.settle(
                Contact::Upper,
                3e-3,
                0.0,
                0.0,
                Crossed {
                    lower: false,
                    upper: true
                }
            )
            .contact,
            Contact::Free
        );
        // Arrival located a hair above the seat: an impact all the same.
        let s = t.settle(Contact::Free, 1e-12, -1.0, -2.0, crossed);
        assert_eq!(
            (s.contact, s.position, s.impact_velocity),
            (Contact::Lower, 0.0, Some(-1.0))
        );
    }
}
