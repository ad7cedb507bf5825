//! The integration method and the solver settings.

use crate::OdeError;

/// The integration method, chosen per run (`simulation.method` in a scenario).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// Dormand-Prince 5(4) (Hairer, Norsett & Wanner I, II.5, Table 5.2): explicit, 7 stages
    /// with FSAL (6 right-hand sides per step), 4th-order dense output, PI step-size control
    /// (ibid. II.4). Cheap per step; its step is bounded by stability (`|h lambda| <~ 3.3`),
    /// so it is the wrong choice when fast, uninteresting modes are present: on the test
    /// set's stiff problems ([`crate::test_set`]) it takes about 10,400 to 11,900 steps on
    /// HIRES at any rtol from 1e-4 to 1e-8 (Rodas4: 90 to 2100) and 1.16 million on VDPOL
    /// (eps = 1e-6), and ROBER (to t = 1e11) and POLLU are out of its reach. It is correct
    /// where it finishes.
    DormandPrince5,
    /// Rodas4 (Hairer & Wanner II, VI.4, the coefficients of `rodas.f`): a stiffly accurate,
    /// L-stable linearly implicit Rosenbrock method of order 4 with an embedded order-3 error
    /// estimate and 3rd-order dense output. Six stages, one Jacobian and one LU factorisation of
    /// `I/(h gamma) - J` per step; five right-hand sides per attempt, and one at the end of
    /// an accepted step (with the event functions, [`crate::System::derivatives_and_events`]),
    /// which the next step's first stage uses. The step is bounded by accuracy only.
    Rodas4,
    /// Rodas5 (G. A. Di Marzo's RODAS5(4), Geneva 1993, with the coefficients of
    /// OrdinaryDiffEq.jl's `Rodas5Tableau` and G. Steinebach's 4th-order dense output from the
    /// same place, OrdinaryDiffEq.jl pull request 1607; see the crate's `tableau` module): a
    /// stiffly accurate, L-stable linearly implicit Rosenbrock method of order 5 with an
    /// embedded order-4 error estimate and 4th-order dense output. Eight stages (seven
    /// right-hand sides per attempt against Rodas4's five, and one at the end of an accepted
    /// step), one Jacobian and one LU
    /// factorisation of `I/(h gamma) - J` per step; step-size control as Rodas4's (`rodas.f`
    /// with Gustafsson's predictive correction) with the exponent 1/5.
    ///
    /// On the test set's stiff problems ([`crate::test_set`]) it reaches the tolerance in 1.2
    /// to 3.1 times fewer steps than Rodas4, and with fewer right-hand sides in all but two
    /// runs.
    ///
    /// **Blind spot.** For a right-hand side of `t` alone (`y' = g(t)`, so `J = 0`) its
    /// embedded solution weights `g(t + c_i h)` and `g'(t)` exactly as the solution does: the
    /// error estimate is zero to round-off and the step grows by the controller's largest
    /// factor each step (`y' = cos t`: 8 steps and an error of 0.34 to t = 10 at rtol 1e-10;
    /// Rodas4 958 steps, 1.6e-11). Bound the step ([`Options::max_step_s`]) or use Rodas4
    /// when a component's derivative is a function of time alone.
    ///
    /// **On the engine** (`flpec run closed-loop`, 1 s simulated, rtol = atol; steps, rejected
    /// attempts, right-hand sides and LU factorisations from `summary.json`'s `solver` block;
    /// instructions from `valgrind --tool=callgrind`, whole process; the residuals
    /// `energy_balance.relative` and `mass_balance.relative`; the pumped-mass error against
    /// Rodas4 at rtol 1e-11, to which Rodas4 at 1e-9 and Rodas5 at 1e-11 agree within 1.1e-10
    /// and 4.4e-9; measured before a rejected attempt stopped evaluating its end point and
    /// before the solves were held in registers, which lower both methods' counts alike):
    ///
    /// | method | rtol | steps | rejected | RHS | LU | instructions | 1st law | mass | pumped |
    /// |--------|------|-------|----------|-----|----|--------------|---------|------|--------|
    /// | rodas4 | 3e-7 | 10978 | 1083 | 72563 | 12061 | 775.2e6 | 5.6e-8 | 2.6e-14 | 6.0e-6 |
    /// | rodas4 | 1e-6 | 7612 | 890 | 51209 | 8502 | 588.2e6 | 2.4e-8 | 7.3e-14 | 4.3e-5 |
    /// | rodas4 | 3e-6 | 5537 | 895 | 38785 | 6432 | 477.0e6 | 1.1e-6 | 1.3e-13 | 3.3e-5 |
    /// | rodas4 | 1e-5 | 3992 | 862 | 29313 | 4854 | 392.7e6 | 6.6e-6 | 4.3e-13 | 1.2e-4 |
    /// | rodas4 | 3e-5 | 3095 | 761 | 23309 | 3856 | 340.5e6 | 8.0e-6 | 7.7e-14 | 1.1e-4 |
    /// | rodas4 | 1e-4 | 2379 | 689 | 18510 | 3068 | 299.7e6 | 1.9e-6 | 6.0e-14 | 1.1e-3 |
    /// | rodas5 | 1e-7 | 7128 | 1138 | 66325 | 8266 | 656.3e6 | 9.1e-8 | 2.3e-12 | 8.6e-7 |
    /// | rodas5 | 3e-7 | 5537 | 1059 | 52958 | 6596 | 551.7e6 | 2.7e-7 | 9.6e-13 | 4.2e-5 |
    /// | rodas5 | 1e-6 | 4289 | 963 | 42173 | 5252 | 467.5e6 | 8.4e-7 | 2.0e-12 | 9.0e-5 |
    /// | rodas5 | 3e-6 | 3408 | 904 | 34630 | 4312 | 408.6e6 | 1.3e-6 | 1.7e-12 | 2.8e-4 |
    /// | rodas5 | 1e-5 | 2756 | 909 | 29446 | 3665 | 366.9e6 | 5.0e-7 | 2.6e-13 | 1.7e-4 |
    /// | rodas5 | 3e-5 | 2358 | 880 | 25985 | 3238 | 339.9e6 | 3.1e-6 | 1.7e-14 | 3.5e-4 |
    /// | rodas5 | 1e-4 | 1959 | 779 | 21928 | 2738 | 310.7e6 | 6.3e-6 | 6.9e-13 | 5.4e-2 |
    ///
    /// At the same tolerance Rodas5 takes 1.2 to 2.0 times fewer steps and, from 3e-7 to
    /// 1e-5, 7 to 29 % fewer instructions (the same at 3e-5, 4 % more at 1e-4), but it is
    /// less accurate: the pumped mass is off by 1.4 to 8.5 times more (49 times at 1e-4,
    /// where the closed loop settles on another injection). Rodas5 needs rtol 3e-7 (552e6
    /// instructions) for Rodas4's 4e-5 at 1e-6 (588e6), and 1e-7 (656e6) to beat Rodas4 at
    /// 3e-7 (775e6), while Rodas4 at 3e-6 (477e6) beats Rodas5 at 3e-7. So at equal accuracy
    /// the two cost within about 15 % of each other. Both reject about 700 to 1150 attempts
    /// per run, whatever the method and the tolerance, at the plant's non-smooth points (at
    /// 1e-6, 888 of Rodas4's 890 and 952 of Rodas5's 963 in the error test, the rest
    /// non-physical trial states); the share is larger for Rodas5's fewer steps. The mass
    /// residual stays at round-off with either (Rodas5's ~1e-12, Rodas4's ~1e-13). Rodas5 is
    /// therefore offered as a choice (`simulation.method = "rodas5"`), not as a default: it
    /// does not pay on the engine at equal accuracy, and its error estimate tracks the
    /// engine's error less well than Rodas4's (Rodas4's overshoots the tolerance, Rodas5's
    /// does not).
    Rodas5,
}

impl Method {
    /// Every method, in a stable order (used by the conformance suite and the benchmark).
    pub const ALL: [Method; 3] = [Method::DormandPrince5, Method::Rodas4, Method::Rodas5];

    /// The short name used in settings files: `"dopri5"`, `"rodas4"` or `"rodas5"`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::DormandPrince5 => "dopri5",
            Method::Rodas4 => "rodas4",
            Method::Rodas5 => "rodas5",
        }
    }

    /// The method with short name `s` (ASCII case-insensitive), or `None`.
    ///
    /// ```
    /// use flpec_ode::Method;
    /// assert_eq!(Method::from_name("rodas4"), Some(Method::Rodas4));
    /// assert_eq!(Method::from_name("Rodas5"), Some(Method::Rodas5));
    /// assert_eq!(Method::from_name("DOPRI5"), Some(Method::DormandPrince5));
    /// assert_eq!(Method::from_name("euler"), None);
    /// ```
    pub fn from_name(s: &str) -> Option<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
    }

    /// The classical order of the propagated solution.
    pub fn order(&self) -> u32 {
        match self {
            Method::DormandPrince5 => 5,
            Method::Rodas4 => 4,
            Method::Rodas5 => 5,
        }
    }
}

impl Method {
    /// The order of the continuous extension ([`crate::Solver::interpolate`]): its error inside
    /// a step of size `h` is `O(h^(order + 1))`. 4 for Dormand-Prince and Rodas5, 3 for Rodas4.
    pub fn dense_output_order(&self) -> u32 {
        match self {
            Method::DormandPrince5 => 4,
            Method::Rodas4 => 3,
            Method::Rodas5 => 4,
        }
    }
}

impl core::fmt::Display for Method {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for Method {
    type Err = OdeError;
    fn from_str(s: &str) -> Result<Method, OdeError> {
        Method::from_name(s).ok_or_else(|| OdeError::InvalidOption {
            field: "method",
            value: s.to_string(),
            allowed: "\"dopri5\", \"rodas4\" or \"rodas5\"",
        })
    }
}

/// Solver settings. Every field documents its default and the trade-off.
///
/// The error test of a step accepts when the root-mean-square over the states of
/// `err_i / (atol * scale_i + rtol * max(|y_i(t)|, |y_i(t + h)|))` is at most 1, where `err_i`
/// is the embedded error estimate and `scale_i` is [`crate::System::absolute_tolerance_scale`].
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The method. Default [`Method::DormandPrince5`], chosen by `cargo bench -p flpec-ode`:
    /// on the engine-shaped problem (25 states, eigenvalues up to 1e5 1/s, events every few
    /// ms, rtol 1e-6) Dormand-Prince needs ~1.8x (free) to ~3x (10 kHz stop times) more steps
    /// than Rodas4 but each costs 6 right-hand sides against Rodas4's 6 + 26 (finite-difference
    /// Jacobian) plus an LU, so it is 3-4x faster (2.6 ms against 11.2 ms per simulated 0.1 s
    /// with 10 kHz stops; 7.3 ms for Rodas4 with an analytic Jacobian). Choose
    /// [`Method::Rodas4`] when the stiffness ratio is far larger (Robertson: 443x fewer steps,
    /// 130x faster), when steps can be long, or when the system gives an analytic Jacobian and
    /// declares its quadrature states: the FLPEC plant does both, and there Rodas4 takes 4.6x
    /// fewer steps and about 25 % less time than Dormand-Prince, so flpec's scenarios default to
    /// it (`simulation.method`).
    pub method: Method,
    /// Relative tolerance [-], in `[0, 1)`. Default `1e-6`. Smaller is more accurate and
    /// costs more steps (about `rtol^(-1/5)` for Dormand-Prince and Rodas5, `rtol^(-1/4)` for
    /// Rodas4).
    pub rtol: f64,
    /// Absolute tolerance [unit of the state, times its scale], `>= 0`; `rtol` and `atol` may
    /// not both be zero. Default `1e-9`. Governs states passing through zero.
    pub atol: f64,
    /// First step size \[s\]; `None` (the default) estimates it from `f(t0, y0)` (Hairer,
    /// Norsett & Wanner I, II.4, "starting step size"). Must be `> 0` when given.
    pub initial_step_s: Option<f64>,
    /// Largest step \[s\], `> 0`. Default `f64::INFINITY`. A finite value guarantees that event
    /// functions are sampled at least this often (a sign change that starts and ends inside
    /// one step is not seen).
    pub max_step_s: f64,
    /// Smallest step \[s\] that a rejection may shrink to before the solver gives up with
    /// [`OdeError::StepSizeUnderflow`], `>= 0` and below `max_step_s`. Default `0.0`: only the
    /// round-off limit `h < 16 eps |t|` applies. Steps shortened to hit a stop time or an
    /// event are never limited by it.
    pub min_step_s: f64,
    /// How many rejected attempts in a row a single `step()` may make before it fails with
    /// [`OdeError::TooManyRejections`], `>= 1`. Default `40` (each rejection shrinks `h` by a
    /// factor 0.25 to 0.9, so 40 rejections span at least a factor 1e-2 and usually far more).
    pub max_rejections_in_a_row: usize,
    /// The chattering guard: more than this many events of one event function within
    /// `chatter_window_s` stop the run with [`OdeError::Chattering`], `>= 1`. Default `20`.
    pub chatter_max_events: usize,
    /// The window of the chattering guard \[s\], `>= 0` and finite. Default `1e-3` (the plant's
    /// events are a few ms apart; 21 events of one function in 1 ms is a Zeno cascade).
    pub chatter_window_s: f64,
    /// Fixed step size \[s\] without error control: `None` (the default) is adaptive stepping.
    /// `Some(h)` takes steps of exactly `h` (the last one before a stop time shortened); meant
    /// for order-of-convergence tests. A rejected step (non-physical trial state) is an error.
    pub fixed_step_s: Option<f64>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            method: Method::DormandPrince5,
            rtol: 1e-6,
            atol: 1e-9,
            initial_step_s: None,
            max_step_s: f64::INFINITY,
            min_step_s: 0.0,
            max_rejections_in_a_row: 40,
            chatter_max_events: 20,
            chatter_window_s: 1e-3,
            fixed_step_s: None,
        }
    }
}

impl Options {
    /// The default settings with another method.
    pub fn with_method(method: Method) -> Options {
        Options {
            method,
            ..Options::default()
        }
    }

    /// Check every field against its allowed range; the error names the field, the value and
    /// the range.
    pub fn validate(&self) -> Result<(), OdeError> {
        fn bad(
            field: &'static str,
            value: impl core::fmt::Debug,
            allowed: &'static str,
        ) -> OdeError {
            OdeError::InvalidOption {
                field,
                value: format!("{value:?}"),
                allowed,
            }
        }
        if !(self.rtol.is_finite() && (0.0..1.0).contains(&self.rtol)) {
            return Err(bad("rtol", self.rtol, "finite, in [0, 1)"));
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return Err(bad("atol", self.atol, "finite, >= 0"));
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err(bad("atol", self.atol, "> 0 when rtol is 0"));
        }
        if let Some(h) = self.initial_step_s {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad("initial_step_s", h, "finite, > 0 (or None)"));
            }
        }
        if self.max_step_s.is_nan() || self.max_step_s <= 0.0 {
            return Err(bad("max_step_s", self.max_step_s, "> 0 (may be infinite)"));
        }
        if !(self.min_step_s.is_finite()
            && self.min_step_s >= 0.0
            && self.min_step_s < self.max_step_s)
        {
            return Err(bad(
                "min_step_s",
                self.min_step_s,
                "finite, >= 0 and < max_step_s",
            ));
        }
        if self.max_rejections_in_a_row < 1 {
            return Err(bad(
                "max_rejections_in_a_row",
                self.max_rejections_in_a_row,
                ">= 1",
            ));
        }
        if !(1..=100_000).contains(&self.chatter_max_events) {
            return Err(bad(
                "chatter_max_events",
                self.chatter_max_events,
                "in [1, 100000]",
            ));
        }
        if !(self.chatter_window_s.is_finite() && self.chatter_window_s >= 0.0) {
            return Err(bad(
                "chatter_window_s",
                self.chatter_window_s,
                "finite, >= 0",
            ));
        }
        if let Some(h) = self.fixed_step_s {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad("fixed_step_s", h, "finite, > 0 (or None)"));
            }
        }
        Ok(())
    }
}
