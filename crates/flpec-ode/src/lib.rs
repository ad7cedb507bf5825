//! flpec-ode: integrators for hybrid systems (smooth flows interrupted by discrete events).
//!
//! A model implements [`System`] (dimension, derivatives, state names, event functions, an
//! optional Jacobian); a [`Solver`] advances it one step per call of [`Solver::step`], which
//! returns *why* it stopped ([`StepOutcome`]). The run loop lives in the caller: it reads the
//! located events, changes the system's discrete state, edits the continuous state and calls
//! [`Solver::reset`]. The crate knows no physics.
//!
//! Three methods ([`Method`]): Dormand-Prince 5(4) ([`Method::DormandPrince5`], explicit, for
//! non-stiff problems), Rodas4 and Rodas5 ([`Method::Rodas4`], [`Method::Rodas5`], L-stable
//! linearly implicit Rosenbrock methods of order 4 and 5, for stiff ones), with the same
//! event machinery and the same API. The Rosenbrock methods use the system's Jacobian,
//! analytic or by finite differences ([`System::jacobian`] documents the increment, its error
//! and the check of its rounding); [`test_set`] has the standard stiff problems' table of
//! digits and cost. A system may declare structure that makes their linear algebra smaller
//! without changing the solution beyond round-off: quadrature states, on which no rate
//! depends ([`System::is_quadrature`]), and states whose rate is another state times a
//! constant, `x' = v` ([`System::rate_is_state`]); and it may share the work of its
//! right-hand side and its event functions at a step's end
//! ([`System::derivatives_and_events`]).
//!
//! # Event semantics
//!
//! After every accepted step from `t0` to `t1` the event functions are evaluated at `t1`, and
//! every function whose sign differs from its sign at `t0` (a value of exactly zero at `t1`
//! counts as changed) is a candidate, if its crossing direction — *rising* from negative to
//! `>= 0`, *falling* from positive to `<= 0` — passes [`System::event_direction`]. A sign change
//! that starts and ends inside one step is not seen (bound the step with
//! [`Options::max_step_s`] if that matters). Each candidate's crossing is located on the step's
//! dense output by Anderson-Björck regula falsi, which keeps a bracket; the reported time is the
//! end of the final bracket on the side where `g` has already changed sign (or is exactly zero),
//! the bracket being narrower than `4 eps max(|t1|, h)`. The earliest crossing wins; every
//! candidate located within twice that width of it is reported at the same instant, in
//! ascending index order ([`Solver::located_events`]) with its actual direction. A crossing
//! within that width of the step end is reported *at* the step end, exactly. The step is then
//! truncated: [`Solver::t`] and [`Solver::y`] are the event point (the state from the dense
//! output), [`StepOutcome::Event`] is returned, and the dense output stays valid on
//! `[last_step_start, t]`. Later crossings in the truncated part are found again by the next
//! steps, and the next step is at most ten times the part of the truncated step before the
//! event (the event functions' time scale is then known to be short). The caller may then call [`Solver::reset`] with an edited state (possibly after
//! changing the system's mode, so that the event functions change meaning); if it calls
//! [`Solver::step`] without a reset, the solver restarts from the event point itself. Either
//! way the derivative and the event functions are re-evaluated there, and every function that
//! was reported, or that is exactly zero, is *disarmed*: its reference sign is taken just after
//! the restart (at `t + 100 eps (|t| + h)` on the next step's dense output), so it cannot fire
//! again at the instant where it fired, but fires at its next genuine crossing. **Time events**
//! are never root-found: with [`Solver::set_stop_time`] no step passes the stop time, the step
//! that reaches it ends on it bitwise and returns [`StepOutcome::StopTime`]. If a state event
//! and the stop time coincide (the function has changed sign at the stop time, or would within
//! the location tolerance after it), the event is reported first with `t == t_stop` exactly,
//! and the next `step()` returns `StopTime` without stepping; the reported functions stay
//! disarmed through it. The **chattering guard** stops the run
//! with [`OdeError::Chattering`], naming the event function and the time, when one function
//! fires more than [`Options::chatter_max_events`] times within [`Options::chatter_window_s`].
//!
//! ```
//! use flpec_ode::{Direction, NonPhysical, Options, Method, Solver, StepOutcome, System};
//!
//! /// A ball dropped from 1 m onto a floor at 0, restitution 0.5 (y = [height_m, velocity_m_per_s]).
//! struct Ball;
//! impl System for Ball {
//!     fn dimension(&self) -> usize { 2 }
//!     fn state_name(&self, i: usize) -> &str { ["height_m", "velocity_m_per_s"][i] }
//!     fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
//!         dydt[0] = y[1];
//!         dydt[1] = -9.81;
//!         Ok(())
//!     }
//!     fn event_count(&self) -> usize { 1 }
//!     fn event_name(&self, _i: usize) -> &str { "floor contact" }
//!     fn event_direction(&self, _i: usize) -> Direction { Direction::Falling }
//!     fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) { g[0] = y[0]; }
//! }
//!
//! let mut solver = Solver::new(&Ball, Options::with_method(Method::DormandPrince5), 0.0, &[1.0, 0.0])?;
//! solver.set_stop_time(1.0)?;
//! let mut impacts = Vec::new();
//! loop {
//!     match solver.step(&Ball)? {
//!         StepOutcome::Stepped => {}
//!         StepOutcome::Event => {
//!             impacts.push(solver.t());
//!             let (t, y) = (solver.t(), solver.y().to_vec());
//!             solver.reset(&Ball, t, &[y[0], -0.5 * y[1]])?;
//!         }
//!         StepOutcome::StopTime => break,
//!     }
//! }
//! assert_eq!(solver.t(), 1.0);
//! let t1 = (2.0_f64 / 9.81).sqrt();
//! assert!((impacts[0] - t1).abs() < 1e-12 && (impacts[1] - 2.0 * t1).abs() < 1e-12);
//! # Ok::<(), flpec_ode::OdeError>(())
//! ```
#![warn(missing_docs)]

mod error;
mod linalg;
mod options;
mod solver;
mod system;
mod tableau;
pub mod test_set;

pub use error::{NonFiniteQuantity, OdeError, RejectionCause};
pub use options::{Method, Options};
pub use solver::{LocatedEvent, Solver, Stats, StepOutcome};
pub use system::{Direction, NonPhysical, System};
