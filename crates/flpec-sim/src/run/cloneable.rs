//! Controllers that can be copied, state and all: what lets a [`super::Stepper`] be cloned
//! (an FMU's `fmi2GetFMUstate` / `fmi3GetFMUState`, a study's branch from a common state).
//! Every controller a scenario builds ([`super::controller_for`]) is one; a controller from
//! outside (a remote one over a link) need not be.

use flpec_control::Controller;

/// A [`Controller`] that can be copied into a new box (every `Controller + Clone` is one).
pub trait CloneableController: Controller {
    /// A copy of the controller in its current state.
    fn clone_box(&self) -> Box<dyn CloneableController>;
}

impl<T: Controller + Clone + 'static> CloneableController for T {
    fn clone_box(&self) -> Box<dyn CloneableController> {
        Box::new(self.clone())
    }
}
