//! Reference problems with exact (or published reference) solutions, shared by the
//! conformance suite and the benchmark.
#![allow(dead_code)]

pub mod stiff;

use flpec_ode::{Direction, NonPhysical, OdeError, Options, Solver, StepOutcome, System};

/// Standard gravity [m/s^2].
pub const G: f64 = 9.81;

/// `y_i' = -k_i y_i`, exact `y_i(t) = y_i(0) exp(-k_i t)`.
pub struct ExponentialDecay {
    pub rates_per_s: [f64; 3],
}

impl ExponentialDecay {
    pub fn standard() -> Self {
        ExponentialDecay {
            rates_per_s: [0.5, 1.0, 2.0],
        }
    }
    pub fn exact(&self, t: f64, y0: &[f64]) -> Vec<f64> {
        y0.iter()
            .zip(&self.rates_per_s)
            .map(|(y, k)| y * (-k * t).exp())
            .collect()
    }
}

impl System for ExponentialDecay {
    fn dimension(&self) -> usize {
        3
    }
    fn state_name(&self, i: usize) -> &str {
        ["y0", "y1", "y2"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        for i in 0..3 {
            dydt[i] = -self.rates_per_s[i] * y[i];
        }
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// `x'' = -omega^2 x` as `y = [x, v]`, exact `x = cos(omega t)`, `v = -omega sin(omega t)` from
/// `[1, 0]`. Gives its analytic Jacobian.
pub struct HarmonicOscillator {
    pub omega_rad_per_s: f64,
}

impl HarmonicOscillator {
    pub fn exact(&self, t: f64) -> [f64; 2] {
        let w = self.omega_rad_per_s;
        [(w * t).cos(), -w * (w * t).sin()]
    }
}

impl System for HarmonicOscillator {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        ["x_m", "v_m_per_s"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = y[1];
        dydt[1] = -self.omega_rad_per_s.powi(2) * y[0];
        Ok(())
    }
    fn jacobian(&self, _t: f64, _y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        jac.copy_from_slice(&[0.0, 1.0, -self.omega_rad_per_s.powi(2), 0.0]);
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// A non-autonomous scalar problem `y' = -y + sin t`, exact
/// `y = (sin t - cos t)/2 + (y0 + 1/2) exp(-t)`. Finite-difference Jacobian and `df/dt`.
pub struct ForcedDecay;

impl ForcedDecay {
    pub fn exact(t: f64, y0: f64) -> f64 {
        0.5 * (t.sin() - t.cos()) + (y0 + 0.5) * (-t).exp()
    }
}

impl System for ForcedDecay {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "y"
    }
    fn derivatives(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = -y[0] + t.sin();
        Ok(())
    }
}

/// A ball in free fall above a floor at height 0: `y = [height_m, velocity_m_per_s]`, one event
/// function `g = height` with the given direction. Restitution is applied by the caller
/// through `reset`.
pub struct Ball {
    pub direction: Direction,
}

impl System for Ball {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        ["height_m", "velocity_m_per_s"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = y[1];
        dydt[1] = -G;
        Ok(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_name(&self, _i: usize) -> &str {
        "floor contact"
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
}

/// Closed-form impact times of a ball dropped from rest at `h0` with restitution `e`.
pub fn ball_impact_times(h0: f64, e: f64, count: usize) -> Vec<f64> {
    let t1 = (2.0 * h0 / G).sqrt();
    let v1 = G * t1;
    let mut times = vec![t1];
    let mut v = v1;
    for _ in 1..count {
        v *= e;
        let last = *times.last().expect("non-empty");
        times.push(last + 2.0 * v / G);
    }
    times
}

/// Run the bouncing ball until `count` impacts, applying restitution `e` through `reset`.
/// Returns the impact times, or the first error.
pub fn bounce(
    solver: &mut Solver,
    ball: &Ball,
    e: f64,
    count: usize,
) -> Result<Vec<f64>, OdeError> {
    let mut impacts = Vec::new();
    while impacts.len() < count {
        match solver.step(ball)? {
            StepOutcome::Stepped => {}
            StepOutcome::Event => {
                let located = solver.located_events();
                assert_eq!(located.len(), 1);
                impacts.push(solver.t());
                let (t, y) = (solver.t(), solver.y().to_vec());
                solver.reset(ball, t, &[y[0], -e * y[1]])?;
            }
            StepOutcome::StopTime => panic!("no stop time was set"),
        }
    }
    Ok(impacts)
}

/// `y = sin t` through `y' = cos t`, `y(0) = 0`, with the event `g = y` (zeros at `k pi`).
pub struct Sine {
    pub direction: Direction,
}

impl System for Sine {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "y"
    }
    fn derivatives(&self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = t.cos();
        Ok(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
}

/// `y' = y`, `y(0) = 1`: three event functions cross zero at `t = ln 2` (computed three
/// different ways, one falling), a fourth at `t = ln 3`.
pub struct Coincident;

impl System for Coincident {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "y"
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = y[0];
        Ok(())
    }
    fn event_count(&self) -> usize {
        4
    }
    fn event_name(&self, i: usize) -> &str {
        ["y = 2", "2 = y (falling)", "ln y = ln 2", "y = 3"][i]
    }
    fn event_direction(&self, i: usize) -> Direction {
        [
            Direction::Rising,
            Direction::Falling,
            Direction::Either,
            Direction::Rising,
        ][i]
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0] - 2.0;
        g[1] = 2.0 - y[0];
        g[2] = y[0].ln() - 2f64.ln();
        g[3] = y[0] - 3.0;
    }
}

/// `y' = 1` from `y(0) = 0` with the event `g = y - level` (crossing at `t = level`).
pub struct Ramp {
    pub level: f64,
}

impl System for Ramp {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "y"
    }
    fn derivatives(&self, _t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = 1.0;
        Ok(())
    }
    fn event_count(&self) -> usize {
        1
    }
    fn event_name(&self, _i: usize) -> &str {
        "level reached"
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0] - self.level;
    }
}

/// Robertson's chemical kinetics (Hairer & Wanner II, IV.1, eq. (1.3)), stiff.
pub struct Robertson;

/// Reference solution of Robertson at t = 40 (Hairer & Wanner II, IV.10, computed with
/// tolerance 1e-14 in their test set).
pub const ROBERTSON_T40: [f64; 3] = [0.7158270687193433, 9.185534764557e-6, 0.2841637457458921];

impl System for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn state_name(&self, i: usize) -> &str {
        ["y1", "y2", "y3"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dydt[2] = 3e7 * y[1] * y[1];
        dydt[1] = -dydt[0] - dydt[2];
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// Integrate a problem without events from `t0` to `t_end` (landing on it exactly).
pub fn integrate<S: System + ?Sized>(
    sys: &S,
    options: Options,
    t0: f64,
    y0: &[f64],
    t_end: f64,
) -> Result<Solver, OdeError> {
    let mut solver = Solver::new(sys, options, t0, y0)?;
    solver.set_stop_time(t_end)?;
    loop {
        match solver.step(sys)? {
            StepOutcome::Stepped => {}
            StepOutcome::StopTime => return Ok(solver),
            StepOutcome::Event => panic!("unexpected event at t = {}", solver.t()),
        }
    }
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// An engine-like stiff hybrid problem with the plant's shape: 25 states, a slow mechanical
/// self-excited oscillator (`omega = 2 pi 50 Hz`, eigenvalues ~3e2 1/s) coupled to a chain of 23 small
/// "dead volumes" between a piston-driven source and a reservoir, exchanging mass through
/// orifice-like laws (linear near zero, square-root at large differences) at a rate
/// `k = 2.5e4 1/s`: the chain's eigenvalues reach ~1e5 1/s. Events: the position crossing
/// `+-0.5` (a valve, 4 per period: every 5 ms) and an end stop at `x = -1.2` (a bounce with
/// restitution, applied by the caller).
///
/// y = [x, v, p_1 .. p_23] (dimensionless).
pub struct DeadVolumeChain {
    pub relaxation_rate_per_s: f64,
    /// Give the analytic Jacobian (else the solver differentiates numerically).
    pub analytic_jacobian: bool,
}

pub const CHAIN_VOLUMES: usize = 23;

impl DeadVolumeChain {
    pub fn standard() -> Self {
        DeadVolumeChain {
            relaxation_rate_per_s: 2.5e4,
            analytic_jacobian: false,
        }
    }
    pub fn initial_state() -> Vec<f64> {
        let mut y = vec![1.0; 2 + CHAIN_VOLUMES];
        y[1] = 0.0;
        y
    }
    /// The orifice-like law: `dp` for `|dp| << w^2`, `~ w sqrt(|dp|)` for `|dp| >> w^2`.
    fn flow(dp: f64) -> f64 {
        let w = 0.05;
        let w2 = w * w;
        dp.signum() * ((w2 * w2 + 4.0 * w2 * dp.abs()).sqrt() - w2) / 2.0
    }
    fn flow_slope(dp: f64) -> f64 {
        let w2 = 0.05 * 0.05;
        w2 / (w2 * w2 + 4.0 * w2 * dp.abs()).sqrt()
    }
}

impl System for DeadVolumeChain {
    fn dimension(&self) -> usize {
        2 + CHAIN_VOLUMES
    }
    fn state_name(&self, i: usize) -> &str {
        match i {
            0 => "x",
            1 => "v",
            _ => "p",
        }
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        let omega = 2.0 * std::f64::consts::PI * 50.0;
        let k = self.relaxation_rate_per_s;
        let (x, v) = (y[0], y[1]);
        let p = &y[2..];
        let source = 1.0 + 0.5 * x;
        let reservoir = 1.0;
        let mut q_in = Self::flow(source - p[0]);
        for i in 0..CHAIN_VOLUMES {
            let downstream = if i + 1 < CHAIN_VOLUMES {
                p[i + 1]
            } else {
                reservoir
            };
            let q_out = Self::flow(p[i] - downstream);
            dydt[2 + i] = k * (q_in - q_out);
            q_in = q_out;
        }
        dydt[0] = v;
        // A self-excited (van der Pol, mu = 50 1/s) oscillator with limit-cycle amplitude ~2,
        // weakly loaded by the middle volume.
        dydt[1] =
            50.0 * (1.0 - x * x) * v - omega * omega * (x - 0.5 * (p[CHAIN_VOLUMES / 2] - 1.0));
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        if !self.analytic_jacobian {
            return None;
        }
        let n = 2 + CHAIN_VOLUMES;
        let omega = 2.0 * std::f64::consts::PI * 50.0;
        let k = self.relaxation_rate_per_s;
        let (x, v) = (y[0], y[1]);
        let p = &y[2..];
        jac.fill(0.0);
        jac[1] = 1.0;
        jac[n] = -100.0 * x * v - omega * omega;
        jac[n + 1] = 50.0 * (1.0 - x * x);
        jac[n + 2 + CHAIN_VOLUMES / 2] = 0.5 * omega * omega;
        for i in 0..CHAIN_VOLUMES {
            let row = (2 + i) * n;
            let upstream = if i == 0 { 1.0 + 0.5 * x } else { p[i - 1] };
            let downstream = if i + 1 < CHAIN_VOLUMES { p[i + 1] } else { 1.0 };
            let s_in = Self::flow_slope(upstream - p[i]);
            let s_out = Self::flow_slope(p[i] - downstream);
            jac[row + 2 + i] = -k * (s_in + s_out);
            if i == 0 {
                jac[row] = 0.5 * k * s_in;
            } else {
                jac[row + 2 + i - 1] = k * s_in;
            }
            if i + 1 < CHAIN_VOLUMES {
                jac[row + 2 + i + 1] = k * s_out;
            }
        }
        Some(Ok(()))
    }
    fn event_count(&self) -> usize {
        3
    }
    fn event_name(&self, i: usize) -> &str {
        [
            "valve opens (x = 0.5)",
            "valve closes (x = -0.5)",
            "end stop",
        ][i]
    }
    fn event_direction(&self, i: usize) -> Direction {
        [Direction::Either, Direction::Either, Direction::Falling][i]
    }
    fn events(&self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0] - 0.5;
        g[1] = y[0] + 0.5;
        g[2] = y[0] + 1.2;
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// Run the chain to `t_end` with an optional sample period (a stop time at every sample
/// instant, as a run loop with a 10 kHz controller would). Bounces at the end stop with
/// restitution 0.5. Returns the solver (for its statistics and final state) and the events.
pub fn run_chain(
    sys: &DeadVolumeChain,
    method: flpec_ode::Method,
    t_end: f64,
    sample_period_s: Option<f64>,
) -> Result<(Solver, usize), OdeError> {
    let mut solver = Solver::new(
        sys,
        Options {
            method,
            ..Options::default()
        },
        0.0,
        &DeadVolumeChain::initial_state(),
    )?;
    let mut events = 0;
    let mut k = 1u32;
    let next_stop = |k: u32| match sample_period_s {
        Some(p) => (f64::from(k) * p).min(t_end),
        None => t_end,
    };
    solver.set_stop_time(next_stop(k))?;
    loop {
        match solver.step(sys)? {
            StepOutcome::Stepped => {}
            StepOutcome::Event => {
                events += 1;
                let (t, mut y) = (solver.t(), solver.y().to_vec());
                if solver.located_events().iter().any(|e| e.index == 2) {
                    y[1] *= -0.5;
                }
                solver.reset(sys, t, &y)?;
            }
            StepOutcome::StopTime => {
                if solver.t() >= t_end {
                    return Ok((solver, events));
                }
                k += 1;
                solver.set_stop_time(next_stop(k))?;
            }
        }
    }
}
