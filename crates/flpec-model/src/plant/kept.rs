//! The engine as the solver sees it during one step, keeping the evaluation the solver makes
//! of the accepted step's end.
//!
//! At the end of each step that passes its error test the solver asks for the right-hand side
//! and the event functions together ([`System::derivatives_and_events`]), which the engine
//! computes from one [`Evaluation`]. The plant's own report of the step's end
//! ([`super::PlantEvent::StepEnd`], which observers read for peaks, and the check-valve scan)
//! needs that same evaluation: [`KeepingEnd`] passes every call to the engine and keeps the
//! last such evaluation with the state it is of, so the plant reads it instead of evaluating
//! the state again. It is used only where it is of the state the step ended on (bitwise):
//! after a step truncated at an event, or a stop caught inside the step, it is not.

use std::cell::RefCell;

use flpec_ode::{Direction, NonPhysical, System};

use crate::engine::Evaluation;
use crate::Engine;

/// The most dynamic states a kept state holds (the device with a finite reservoir has 16); a
/// larger layout keeps nothing and the plant evaluates as before.
const MAX_DYNAMIC: usize = 24;

/// An evaluation and the dynamic states it is of (`len == 0`: none).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct KeptEnd {
    y: [f64; MAX_DYNAMIC],
    len: usize,
    evaluation: Evaluation,
}

impl KeptEnd {
    /// The evaluation, if it is of the dynamic states `y` (compared bit for bit, so that a
    /// signed zero counts).
    pub(super) fn of(&self, y: &[f64]) -> Option<&Evaluation> {
        let same = self.len > 0
            && y.len() == self.len
            && y.iter()
                .zip(&self.y[..self.len])
                .all(|(a, b)| a.to_bits() == b.to_bits());
        same.then_some(&self.evaluation)
    }
}

/// [`Engine`] for [`flpec_ode::Solver::step`], keeping the step end's evaluation in the
/// plant's [`KeptEnd`] (written in place: an evaluation is a few hundred bytes, and the point
/// is to save work).
pub(super) struct KeepingEnd<'a> {
    engine: &'a Engine,
    kept: RefCell<&'a mut KeptEnd>,
}

impl<'a> KeepingEnd<'a> {
    /// `kept` is emptied, then holds the last evaluation made for
    /// [`System::derivatives_and_events`], with its state.
    pub(super) fn new(engine: &'a Engine, kept: &'a mut KeptEnd) -> Self {
        kept.len = 0;
        KeepingEnd {
            engine,
            kept: RefCell::new(kept),
        }
    }
}

impl System for KeepingEnd<'_> {
    fn dimension(&self) -> usize {
        self.engine.dimension()
    }

    fn state_name(&self, i: usize) -> &str {
        self.engine.state_name(i)
    }

    fn derivatives(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        self.engine.derivatives(t, y, dydt)
    }

    fn event_count(&self) -> usize {
        self.engine.event_count()
    }

    fn event_name(&self, i: usize) -> &str {
        self.engine.event_name(i)
    }

    fn event_direction(&self, i: usize) -> Direction {
        self.engine.event_direction(i)
    }

    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        self.engine.events(t, y, g)
    }

    fn derivatives_and_events(
        &self,
        _t: f64,
        y: &[f64],
        dydt: &mut [f64],
        g: &mut [f64],
    ) -> Result<(), NonPhysical> {
        let mut kept = self.kept.borrow_mut();
        kept.len = 0;
        kept.evaluation = self.engine.end_point(y, dydt, g)?;
        let n = self.engine.layout().accumulators;
        if n <= MAX_DYNAMIC {
            kept.y[..n].copy_from_slice(&y[..n]);
            kept.len = n;
        }
        Ok(())
    }

    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        self.engine.jacobian(t, y, jac)
    }

    fn jacobian_column_major(
        &self,
        t: f64,
        y: &[f64],
        jac: &mut [f64],
    ) -> Option<Result<(), NonPhysical>> {
        self.engine.jacobian_column_major(t, y, jac)
    }

    fn absolute_tolerance_scale(&self, i: usize) -> f64 {
        self.engine.absolute_tolerance_scale(i)
    }

    fn is_autonomous(&self) -> bool {
        self.engine.is_autonomous()
    }

    fn is_quadrature(&self, i: usize) -> bool {
        self.engine.is_quadrature(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Configuration, PlantParams};

    #[test]
    fn keeps_the_end_evaluation_only_for_the_state_it_is_of() {
        let mut engine = Engine::new(PlantParams::default(), Configuration::Device).unwrap();
        let mut y = engine.initial_state();
        y[engine.layout().accumulators - 1] = 0.0; // a velocity, +0.0
        let (n, m, nd) = (y.len(), engine.event_count(), engine.layout().accumulators);
        let mut kept = KeptEnd::default();
        let (mut f, mut g) = (vec![0.0; n], vec![0.0; m]);
        {
            let system = KeepingEnd::new(&engine, &mut kept);
            system
                .derivatives_and_events(0.0, &y, &mut f, &mut g)
                .unwrap();
        }
        // What the solver got is what the engine gives apart, and the kept evaluation is the
        // engine's evaluation of that state, bit for bit.
        let (mut f2, mut g2) = (vec![0.0; n], vec![0.0; m]);
        engine.derivatives(0.0, &y, &mut f2).unwrap();
        engine.events(0.0, &y, &mut g2);
        assert_eq!(f, f2);
        assert_eq!(g, g2);
        let ev = kept.of(&y[..nd]).expect("kept for the state it is of");
        assert_eq!(*ev, engine.evaluate(&y).unwrap());
        // Another state, even one equal as a number (-0.0): not used.
        let mut other = y.clone();
        other[nd - 1] = -0.0;
        assert!(kept.of(&other[..nd]).is_none());
        other[nd - 1] = 0.0;
        other[0] *= 1.0 + f64::EPSILON;
        assert!(kept.of(&other[..nd]).is_none());
        // A new step empties it; an end point outside the domain keeps nothing.
        let mut bad = y.clone();
        bad[0] = -1.0; // a negative chamber mass
        {
            let system = KeepingEnd::new(&engine, &mut kept);
            assert!(system
                .derivatives_and_events(0.0, &bad, &mut f, &mut g)
                .is_err());
        }
        assert!(kept.of(&y[..nd]).is_none());
        assert!(kept.of(&bad[..nd]).is_none());
    }
}
