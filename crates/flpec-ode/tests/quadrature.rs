//! `System::is_quadrature`: the Rosenbrock method's block solve must give the solution of the
//! full linear solve (to round-off) while saving one finite-difference column per quadrature.

mod common;

use common::*;
use flpec_ode::{Method, NonPhysical, Options, System};

/// A slot of the extended state vector.
#[derive(Clone, Copy)]
enum Slot {
    /// State `k` of the inner system.
    Inner(usize),
    /// Quadrature `k`.
    Quad(usize),
}

/// An inner system extended by quadratures of nonlinear functions of its state (the integral
/// of `y_0^2`, of `y_1 y_{n-1}`, of `sin(y_0) + y_1`, ...), at the positions `slots`.
struct WithQuadratures<'a, S: System> {
    inner: &'a S,
    slots: Vec<Slot>,
    /// Positions of the inner states in the extended vector.
    inner_at: Vec<usize>,
    /// Report the quadratures through `is_quadrature` (else the solver treats every state as
    /// dynamic: the reference).
    flag: bool,
    y_in: std::cell::RefCell<(Vec<f64>, Vec<f64>)>,
}

impl<'a, S: System> WithQuadratures<'a, S> {
    fn new(inner: &'a S, slots: Vec<Slot>, flag: bool) -> Self {
        let n_in = inner.dimension();
        let mut inner_at = vec![0; n_in];
        for (p, s) in slots.iter().enumerate() {
            if let Slot::Inner(k) = s {
                inner_at[*k] = p;
            }
        }
        WithQuadratures {
            inner,
            slots,
            inner_at,
            flag,
            y_in: std::cell::RefCell::new((vec![0.0; n_in], vec![0.0; n_in])),
        }
    }
    /// The inner states first, then `nq` quadratures.
    fn appended(inner: &'a S, nq: usize, flag: bool) -> Self {
        let n_in = inner.dimension();
        Self::new(
            inner,
            (0..n_in)
                .map(Slot::Inner)
                .chain((0..nq).map(Slot::Quad))
                .collect(),
            flag,
        )
    }
    /// Quadratures interleaved with the inner states (first, between, last).
    fn interleaved(inner: &'a S, nq: usize, flag: bool) -> Self {
        let n_in = inner.dimension();
        let mut slots = Vec::new();
        let mut q = 0;
        for k in 0..n_in {
            if k % 2 == 0 && q < nq {
                slots.push(Slot::Quad(q));
                q += 1;
            }
            slots.push(Slot::Inner(k));
        }
        while q < nq {
            slots.push(Slot::Quad(q));
            q += 1;
        }
        Self::new(inner, slots, flag)
    }
    fn initial_state(&self, inner_y0: &[f64]) -> Vec<f64> {
        self.slots
            .iter()
            .map(|s| match s {
                Slot::Inner(k) => inner_y0[*k],
                Slot::Quad(q) => 0.1 * (*q as f64 + 1.0),
            })
            .collect()
    }
    fn inner_state(&self, y: &[f64]) -> Vec<f64> {
        self.inner_at.iter().map(|&p| y[p]).collect()
    }
}

impl<S: System> System for WithQuadratures<'_, S> {
    fn dimension(&self) -> usize {
        self.slots.len()
    }
    fn state_name(&self, i: usize) -> &str {
        match self.slots[i] {
            Slot::Inner(k) => self.inner.state_name(k),
            Slot::Quad(_) => "quadrature",
        }
    }
    fn derivatives(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        let mut buf = self.y_in.borrow_mut();
        let (yi, fi) = &mut *buf;
        for (k, &p) in self.inner_at.iter().enumerate() {
            yi[k] = y[p];
        }
        self.inner.derivatives(t, yi, fi)?;
        let last = yi.len() - 1;
        for (p, s) in self.slots.iter().enumerate() {
            dydt[p] = match *s {
                Slot::Inner(k) => fi[k],
                Slot::Quad(q) => match q % 3 {
                    0 => yi[0] * yi[0],
                    1 => (q as f64) * yi[1 % yi.len()] * yi[last] - fi[0],
                    _ => yi[0].sin() + yi[q % yi.len()],
                },
            };
        }
        Ok(())
    }
    /// The inner system's analytic Jacobian, if it gives one, with the quadratures' rows.
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        let (n, m) = (self.slots.len(), self.inner_at.len());
        let mut buf = self.y_in.borrow_mut();
        let (yi, _) = &mut *buf;
        for (k, &p) in self.inner_at.iter().enumerate() {
            yi[k] = y[p];
        }
        let mut inner = vec![0.0; m * m];
        if let Err(e) = self.inner.jacobian(t, yi, &mut inner)? {
            return Some(Err(e));
        }
        let last = m - 1;
        jac.fill(0.0);
        for (p, s) in self.slots.iter().enumerate() {
            // Row p: d(dydt[p]) / d(inner state k), at column inner_at[k].
            for k in 0..m {
                jac[p * n + self.inner_at[k]] = match *s {
                    Slot::Inner(i) => inner[i * m + k],
                    Slot::Quad(q) => match q % 3 {
                        0 => {
                            if k == 0 {
                                2.0 * yi[0]
                            } else {
                                0.0
                            }
                        }
                        1 => {
                            let a = if k == 1 % m { yi[last] } else { 0.0 };
                            let b = if k == last { yi[1 % m] } else { 0.0 };
                            (q as f64) * (a + b) - inner[k]
                        }
                        _ => {
                            let a = if k == 0 { yi[0].cos() } else { 0.0 };
                            a + if k == q % m { 1.0 } else { 0.0 }
                        }
                    },
                };
            }
        }
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        self.inner.is_autonomous()
    }
    fn is_quadrature(&self, i: usize) -> bool {
        self.flag && matches!(self.slots[i], Slot::Quad(_))
    }
}

/// Integrate to `t_end`; returns the final state, the steps and the right-hand-side
/// evaluations.
fn run<S: System>(sys: &S, y0: &[f64], t_end: f64, o: Options) -> (Vec<f64>, flpec_ode::Stats) {
    let s = integrate(sys, o, 0.0, y0, t_end).unwrap();
    (s.y().to_vec(), s.stats())
}

/// The two runs agree to `bound`, relative, state by state.
fn assert_same_within(a: &[f64], b: &[f64], bound: f64, what: &str) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let rel = (x - y).abs() / x.abs().max(y.abs()).max(1e-300);
        assert!(
            rel < bound || (x - y).abs() < 1e-300,
            "{what}: state {i}: {x:e} vs {y:e} (relative {rel:e})"
        );
    }
}

/// With an analytic Jacobian the block solve and the full solve agree to round-off.
fn assert_same(a: &[f64], b: &[f64], what: &str) {
    assert_same_within(a, b, 1e-12, what);
}

/// With finite-difference Jacobians the two runs agree to the rounding of those Jacobians:
/// after the first step their states differ in the last bits, so their difference quotients
/// differ by their rounding, and a Rosenbrock solution carries its Jacobian's errors. That
/// rounding is about `eps F_i / delta_j` per entry, `F_i` the size of the terms that `f_i`
/// sums (Robertson's `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2` cancels terms of 0.03 to near 0).
/// With the former increment `sqrt(eps) max(|y_j|, 1)` the runs agreed to 3e-13..5e-13, its
/// truncation error (0.45 in `df3/dy2` late in ROBER) being the same in both; with the
/// increment that follows the state, `sqrt(eps) max(|y_j|, h |f_j|, atol_j)`, near the optimum
/// for `y2` (`delta* = sqrt(eps 0.03 / 3e7) ~ 5e-13`), measured 2.3e-11 (appended), 8.7e-11
/// (interleaved) and 3.0e-12 (forced decay), all below 1e-4 of the tolerance. The block solve
/// itself is checked to 1e-12 by `quadratures_with_an_analytic_jacobian_give_the_full_solve`.
fn assert_same_fd(a: &[f64], b: &[f64], what: &str) {
    assert_same_within(a, b, 1e-9, what);
}

#[test]
fn quadratures_give_the_full_solve_solution_with_fewer_right_hand_sides() {
    for method in [Method::Rodas4, Method::Rodas5] {
        let o = Options {
            method,
            rtol: 1e-6,
            atol: 1e-10,
            ..Options::default()
        };
        let nq = 4;
        for layout in ["appended", "interleaved"] {
            let make = |flag| match layout {
                "appended" => WithQuadratures::appended(&Robertson, nq, flag),
                _ => WithQuadratures::interleaved(&Robertson, nq, flag),
            };
            let (full, fast) = (make(false), make(true));
            let y0 = full.initial_state(&[1.0, 0.0, 0.0]);
            let (y_full, s_full) = run(&full, &y0, 40.0, o.clone());
            let (y_fast, s_fast) = run(&fast, &y0, 40.0, o.clone());
            assert_same_fd(&y_full, &y_fast, layout);
            // The inner states still agree with the reference.
            for (y, r) in fast.inner_state(&y_fast).iter().zip(&ROBERTSON_T40) {
                assert!(
                    ((y - r) / r).abs() < 1e-5,
                    "{method} {layout}: {y:e} vs {r:e}"
                );
            }
            // Same steps, and `nq` fewer evaluations per Jacobian.
            assert_eq!(
                (s_full.steps, s_full.rejected_steps),
                (s_fast.steps, s_fast.rejected_steps),
                "{method} {layout}"
            );
            assert_eq!(s_full.jacobian_evaluations, s_fast.jacobian_evaluations);
            assert_eq!(
                (s_full.rhs_evaluations - s_full.jacobian_columns_widened)
                    - (s_fast.rhs_evaluations - s_fast.jacobian_columns_widened),
                nq as u64 * s_fast.jacobian_evaluations,
                "{method} {layout}: {s_full:?} vs {s_fast:?}"
            );
            assert_eq!(s_fast.jacobian_evaluations, s_fast.steps);
        }
    }
}

#[test]
fn quadratures_with_an_analytic_jacobian_give_the_full_solve() {
    for method in [Method::Rodas4, Method::Rodas5] {
        // Robertson to t = 40 with its analytic Jacobian, the quadratures' rows analytic too: the
        // block solve against the full LU, nothing else differing.
        let o = Options {
            method,
            rtol: 1e-6,
            atol: 1e-10,
            ..Options::default()
        };
        let rober = stiff::Rober {
            analytic_jacobian: true,
        };
        for layout in ["appended", "interleaved"] {
            let make = |flag| match layout {
                "appended" => WithQuadratures::appended(&rober, 4, flag),
                _ => WithQuadratures::interleaved(&rober, 4, flag),
            };
            let (full, fast) = (make(false), make(true));
            let y0 = full.initial_state(&[1.0, 0.0, 0.0]);
            let (y_full, s_full) = run(&full, &y0, 40.0, o.clone());
            let (y_fast, s_fast) = run(&fast, &y0, 40.0, o.clone());
            assert_same(&y_full, &y_fast, layout);
            assert_eq!(s_full, s_fast, "{method} {layout}");
            for (y, r) in fast.inner_state(&y_fast).iter().zip(&ROBERTSON_T40) {
                assert!(
                    ((y - r) / r).abs() < 1e-5,
                    "{method} {layout}: {y:e} vs {r:e}"
                );
            }
        }
    }
}

#[test]
fn quadratures_of_a_non_autonomous_problem() {
    for method in [Method::Rodas4, Method::Rodas5] {
        // `df/dt` is differentiated numerically; its quadrature rows enter `b_Q`.
        let o = Options {
            method,
            rtol: 1e-8,
            atol: 1e-10,
            ..Options::default()
        };
        let (full, fast) = (
            WithQuadratures::interleaved(&ForcedDecay, 2, false),
            WithQuadratures::interleaved(&ForcedDecay, 2, true),
        );
        let y0 = full.initial_state(&[1.0]);
        let (y_full, s_full) = run(&full, &y0, 5.0, o.clone());
        let (y_fast, s_fast) = run(&fast, &y0, 5.0, o);
        assert_same_fd(&y_full, &y_fast, "forced decay");
        assert!(
            ((fast.inner_state(&y_fast)[0] - ForcedDecay::exact(5.0, 1.0))
                / ForcedDecay::exact(5.0, 1.0))
            .abs()
                < 1e-6
        );
        assert_eq!(
            (s_full.rhs_evaluations - s_full.jacobian_columns_widened)
                - (s_fast.rhs_evaluations - s_fast.jacobian_columns_widened),
            2 * s_fast.jacobian_evaluations
        );
    }
}

#[test]
fn quadratures_of_the_stiff_hybrid_chain() {
    for method in [Method::Rodas4, Method::Rodas5] {
        let stages = if method == Method::Rodas5 { 7 } else { 5 };
        // 25 dynamic states and 6 appended quadratures, eigenvalues up to ~1e5 1/s. This problem
        // amplifies round-off: a relative perturbation of 1e-15 of the initial state changes the
        // step sequence (rejections) and the state at t = 0.02 by ~5e-6. So the two runs agree
        // to the tolerance, and the count of evaluations is checked per Jacobian.
        let chain = DeadVolumeChain::standard();
        let nq = 6;
        let (full, fast) = (
            WithQuadratures::appended(&chain, nq, false),
            WithQuadratures::appended(&chain, nq, true),
        );
        let y0 = full.initial_state(&DeadVolumeChain::initial_state());
        let n = y0.len() as u64;
        let o = Options::with_method(method);
        let (y_full, s_full) = run(&full, &y0, 0.02, o.clone());
        let (y_fast, s_fast) = run(&fast, &y0, 0.02, o);
        assert!(
            max_abs_diff(&y_full, &y_fast) < 1e-4,
            "{y_full:?} vs {y_fast:?}"
        );
        // `f(t0, y0)` and the starting-step estimate, then per Jacobian one evaluation per
        // differentiated column, per attempt 5 stages (Rodas4) or 7 (Rodas5), per accepted
        // step one at its end.
        for (s, columns) in [(s_full, n), (s_fast, n - nq as u64)] {
            assert_eq!(
                s.rhs_evaluations,
                2 + columns * s.jacobian_evaluations
                    + s.jacobian_columns_widened
                    + stages * s.lu_factorisations
                    + s.steps,
                "{s:?}"
            );
        }
    }
}
