//! The Jacobian `df/dy` of the right-hand side by forward-mode differentiation of the same
//! code: [`Engine::evaluate`] and the rates evaluated on dual numbers ([`crate::scalar::Dual`])
//! seeded with one direction per dynamic state.
//!
//! Nothing depends on an accumulator (they come after the dynamic states), so their columns
//! are zero and only the dynamic states are seeded: the device's 14, the open chamber's 6, the
//! chamber's 4, each with its own gradient width: one evaluation gives every row, at about the
//! cost of the hand-written chain rule it replaces (one single-direction evaluation per
//! column, the other way to use dual numbers, measured 3.6 times slower). Every
//! branch is the one the right-hand side takes at `y` ([`crate::scalar`]): the orifice law's
//! zero, band, choked and subsonic branches, the flow directions, the valve areas' kinks, the
//! outflow factor; a part at a stop reads its velocity as a constant zero, so its velocity's
//! column is zero and so are its own rows.

use flpec_ode::NonPhysical;

use super::layout::{acc, supply_acc};
use super::Engine;
use crate::scalar::Dual;

impl Engine {
    /// The body of [`flpec_ode::System::jacobian`]: `jac[i * n + j] = df_i/dy_j`, row-major,
    /// every entry written (the accumulators' columns zero). `Ok(false)` when the layout has
    /// more dynamic states than any gradient width here (the solver then differentiates
    /// numerically).
    pub(super) fn jacobian_row_major(
        &self,
        y: &[f64],
        jac: &mut [f64],
    ) -> Result<bool, NonPhysical> {
        self.jacobian_into(y, jac, Layout::RowMajor)
    }

    /// [`Engine::jacobian_row_major`] column-major (`jac[j * n + i] = df_i/dy_j`), the
    /// dynamic states' columns only (the accumulators' columns are left as they are: the
    /// solver keeps them zero).
    pub(super) fn jacobian_columns(&self, y: &[f64], jac: &mut [f64]) -> Result<bool, NonPhysical> {
        self.jacobian_into(y, jac, Layout::ColumnMajor)
    }

    fn jacobian_into(
        &self,
        y: &[f64],
        jac: &mut [f64],
        layout: Layout,
    ) -> Result<bool, NonPhysical> {
        // A gradient as wide as the dynamic block, and room for its rows and the accumulators'.
        match self.layout.accumulators {
            0..=4 => self.jacobian_with::<4, { 4 + acc::COUNT }>(y, jac, layout),
            5..=6 => self.jacobian_with::<6, { 6 + acc::COUNT }>(y, jac, layout),
            7..=14 => self.jacobian_with::<14, { 14 + acc::COUNT }>(y, jac, layout),
            15..=24 => {
                self.jacobian_with::<24, { 24 + acc::COUNT + supply_acc::COUNT }>(y, jac, layout)
            }
            _ => Ok(false),
        }
    }

    /// [`Engine::jacobian_into`] with a gradient of width `N` (at least the dynamic
    /// states) and `M >= n` rows.
    fn jacobian_with<const N: usize, const M: usize>(
        &self,
        y: &[f64],
        jac: &mut [f64],
        layout: Layout,
    ) -> Result<bool, NonPhysical> {
        let n = self.layout.dimension;
        let nd = self.layout.accumulators;
        debug_assert!(nd <= N && n <= M);
        let x: [Dual<N>; N] = std::array::from_fn(|k| {
            if k < nd {
                Dual::variable(y[k], k)
            } else {
                Dual::default()
            }
        });
        let ev = self.evaluate_on(&x[..nd])?;
        let mut f = [Dual::<N>::default(); M];
        self.rates(&ev, &mut f[..n]);
        match layout {
            Layout::RowMajor => {
                for (row, fi) in jac[..n * n].chunks_exact_mut(n).zip(&f) {
                    row[..nd].copy_from_slice(&fi.gradient[..nd]);
                    row[nd..].fill(0.0);
                }
            }
            Layout::ColumnMajor => {
                for (j, col) in jac[..nd * n].chunks_exact_mut(n).enumerate() {
                    for (x, fi) in col.iter_mut().zip(&f[..n]) {
                        *x = fi.gradient[j];
                    }
                }
            }
        }
        Ok(true)
    }
}

/// How [`Engine::jacobian_with`] writes the matrix.
#[derive(Clone, Copy)]
enum Layout {
    RowMajor,
    ColumnMajor,
}
