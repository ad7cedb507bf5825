//! The reset maps: the jumps the run loop applies between integration segments. A spark
//! resets the heat release; [`Engine::settle`] makes every part's mode consistent with the
//! state (lift-off, inelastic impact, rest at a stop).

use flpec_ode::NonPhysical;

use super::layout::acc;
use super::types::{Part, Spark, Transition};
use super::Engine;
use crate::mechanics::Crossed;
use crate::params::ChargeBasis;

impl Engine {
    /// A spark at `t_s`: compute `E_c` from the charge basis, reset `q = q' = 0`, and remember
    /// `m_c(t_s)`. The caller restarts the integrator.
    pub fn spark(&mut self, t_s: f64, y: &mut [f64]) -> Spark {
        let l = &self.layout;
        let injected = y[l.accumulators + acc::SUPPLY_MASS];
        let chamber_mass_kg = y[l.c];
        let charge_kg = match self.params.combustion.charge_basis {
            ChargeBasis::ChamberMass => chamber_mass_kg,
            ChargeBasis::InjectedMass => injected - self.injected_at_last_spark_kg,
        };
        self.injected_at_last_spark_kg = injected;
        self.charge_energy_j = self.heat.charge_energy_j(charge_kg);
        self.chamber_mass_at_spark_kg = chamber_mass_kg;
        y[l.q] = 0.0;
        y[l.q + 1] = 0.0;
        Spark {
            t_s,
            charge_kg,
            charge_energy_j: self.charge_energy_j,
            chamber_mass_kg,
        }
    }

    /// The reset map after a change of inputs (no event located): make every part's mode
    /// consistent with state `y` (lift off a stop when the net force points away, stop
    /// inelastically at a stop that is reached), editing `y` and booking impact losses.
    /// Returns the transitions (at most one per part).
    pub fn settle(&mut self, y: &mut [f64]) -> Result<Vec<Transition>, NonPhysical> {
        self.settle_after_events(y, &[])
    }

    /// The reset map at a located event: as [`Engine::settle`], with `fired` the indices of the
    /// event functions whose crossing the integrator located here
    /// ([`flpec_ode::Solver::located_events`]). A located crossing is taken as having happened
    /// even where the root finder landed exactly on zero.
    ///
    /// The parts settle one after the other in event order, each seeing the state as the ones
    /// before it left it.
    pub fn settle_after_events(
        &mut self,
        y: &mut [f64],
        fired: &[usize],
    ) -> Result<Vec<Transition>, NonPhysical> {
        let mut out = Vec::new();
        let mut k = 0; // index of the part among those present: its events are 2k and 2k + 1
        for part in Part::ALL {
            let Some(p) = self.parts.get(part) else {
                continue;
            };
            let (i, travel, from, impact_mass) = (p.state, p.travel, p.contact, p.impact_mass);
            let ev = self.evaluate(y)?;
            let force = self.net_force(part, Some(&ev));
            let crossed = Crossed {
                lower: fired.contains(&(2 * k)),
                upper: fired.contains(&(2 * k + 1)),
            };
            k += 1;
            let s = travel.settle(from, y[i], y[i + 1], force, crossed);
            y[i] = s.position;
            y[i + 1] = s.velocity;
            if let Some(p) = self.parts.get_mut(part) {
                p.contact = s.contact;
            }
            let impact_loss_j = s.impact_velocity.map_or(0.0, |v| 0.5 * impact_mass * v * v);
            y[self.layout.accumulators + acc::IMPACT_LOSSES] += impact_loss_j;
            if s.contact != from || s.impact_velocity.is_some() {
                out.push(Transition {
                    part,
                    from,
                    to: s.contact,
                    impact_velocity: s.impact_velocity,
                    impact_loss_j,
                });
            }
        }
        Ok(out)
    }
}

/// A free part found beyond one of its stops at the end of a step: the crossing of its
/// event function was missed (a part released at a stop with zero velocity starts on the
/// function's zero, where the sign that follows can be lost to round-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overshoot {
    /// The event function of the stop passed (its index in [`flpec_ode::System::events`]).
    pub event: usize,
    /// The part's position state index.
    pub state: usize,
    /// The stop's position (m, or m^3 for the piston).
    pub stop: f64,
    /// Whether it is the upper stop.
    pub upper: bool,
}

impl Engine {
    /// The first free part beyond a stop at state `y` (by more than 1e-9 of its travel), if
    /// any. The plant then locates where it reached the stop, rolls back there and settles.
    pub fn stop_overshoot(&self, y: &[f64]) -> Option<Overshoot> {
        for (k, p) in self.parts.iter().enumerate() {
            if p.contact != crate::mechanics::Contact::Free {
                continue;
            }
            let (lo, hi) = (p.travel.lower, p.travel.upper);
            let slack = 1e-9 * (hi - lo);
            let x = y[p.state];
            if x > hi + slack {
                return Some(Overshoot {
                    event: 2 * k + 1,
                    state: p.state,
                    stop: hi,
                    upper: true,
                });
            }
            if x < lo - slack {
                return Some(Overshoot {
                    event: 2 * k,
                    state: p.state,
                    stop: lo,
                    upper: false,
                });
            }
        }
        None
    }

    /// Whether a free part at state `y` is within `fraction` of its travel from a stop (where
    /// a step may carry it past the stop and back, unseen at the step's ends).
    pub fn near_a_stop(&self, y: &[f64], fraction: f64) -> bool {
        self.parts.iter().any(|p| {
            let (lo, hi) = (p.travel.lower, p.travel.upper);
            let band = fraction * (hi - lo);
            p.contact == crate::mechanics::Contact::Free
                && (y[p.state] > hi - band || y[p.state] < lo + band)
        })
    }
}
