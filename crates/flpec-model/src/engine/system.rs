//! The engine as the integrator sees it: [`flpec_ode::System`] (dimension, names, tolerance
//! scales, right-hand side, Jacobian, and two event functions per moving part).

use flpec_ode::{Direction, NonPhysical, System};

use super::{Engine, Evaluation};

impl System for Engine {
    fn dimension(&self) -> usize {
        self.layout.dimension
    }

    fn state_name(&self, i: usize) -> &str {
        self.layout.names.get(i).copied().unwrap_or("?")
    }

    fn is_autonomous(&self) -> bool {
        true // inputs change only between integration segments
    }

    fn is_quadrature(&self, i: usize) -> bool {
        i >= self.layout.accumulators
    }

    fn rate_is_state(&self, i: usize) -> Option<usize> {
        // `q' = q'` (the state after it), and each part's position moves at its velocity
        // (read as a constant zero while the part is held at a stop).
        let l = &self.layout;
        let positions = [Some(l.q), l.combustion_valve, l.piston, l.exhaust_valve];
        positions.contains(&Some(i)).then_some(i + 1)
    }

    fn absolute_tolerance_scale(&self, i: usize) -> f64 {
        self.layout.scales.get(i).copied().unwrap_or(1.0)
    }

    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        let ev = self.evaluate(y)?;
        self.rates(&ev, dydt);
        Ok(())
    }

    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        match self.jacobian_row_major(y, jac) {
            Ok(true) => Some(Ok(())),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    }

    fn jacobian_column_major(
        &self,
        _t: f64,
        y: &[f64],
        jac: &mut [f64],
    ) -> Option<Result<(), NonPhysical>> {
        match self.jacobian_columns(y, jac) {
            Ok(true) => Some(Ok(())),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    }

    fn event_count(&self) -> usize {
        self.parts.event_count()
    }

    fn event_name(&self, i: usize) -> &str {
        use super::types::Part;
        match self.parts.event(i) {
            Some((p, upper)) => match (p.part, upper) {
                (Part::CombustionValve, false) => "combustion_valve_lower",
                (Part::CombustionValve, true) => "combustion_valve_upper",
                (Part::Piston, false) => "piston_lower",
                (Part::Piston, true) => "piston_upper",
                (Part::ExhaustValve, false) => "exhaust_valve_lower",
                (Part::ExhaustValve, true) => "exhaust_valve_upper",
            },
            None => "?",
        }
    }

    fn event_direction(&self, i: usize) -> Direction {
        match self.parts.event(i) {
            Some((_, false)) => Direction::Falling,
            _ => Direction::Rising,
        }
    }

    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        // A state outside the domain cannot be evaluated: a part at a stop is then reported as
        // held there (no crossing); a moving part's functions need only its position.
        self.event_functions(y, self.evaluate(y).ok().as_ref(), g);
    }

    fn derivatives_and_events(
        &self,
        _t: f64,
        y: &[f64],
        dydt: &mut [f64],
        g: &mut [f64],
    ) -> Result<(), NonPhysical> {
        self.end_point(y, dydt, g).map(|_| ())
    }
}

impl Engine {
    /// [`System::derivatives_and_events`], returning the evaluation both were computed from
    /// (the plant keeps it for its report of the step's end).
    pub(crate) fn end_point(
        &self,
        y: &[f64],
        dydt: &mut [f64],
        g: &mut [f64],
    ) -> Result<Evaluation, NonPhysical> {
        let ev = self.evaluate(y)?;
        self.rates(&ev, dydt);
        self.event_functions(y, Some(&ev), g);
        Ok(ev)
    }

    /// The event functions at `y`, the forces read from `ev` (`None`: `y` could not be
    /// evaluated, and a part at a stop is held there).
    fn event_functions(&self, y: &[f64], ev: Option<&Evaluation>, g: &mut [f64]) {
        for (p, g) in self.parts.iter().zip(g.chunks_exact_mut(2)) {
            let force = self.net_force(p.part, ev);
            g.copy_from_slice(&p.travel.event_functions(p.contact, y[p.state], force));
        }
    }
}
