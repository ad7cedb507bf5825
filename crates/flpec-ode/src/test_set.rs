//! The standard stiff problems: what the conformance suite runs, and what it costs.
//!
//! HIRES, VDPOL (eps = 1e-6), ROBER (to t = 1e11) and POLLU of the Test Set for IVP Solvers
//! (F. Mazzia and C. Magherini, University of Bari; Hairer & Wanner, *Solving ODEs II*,
//! IV.10), transcribed from the test set's problem descriptions with their reference
//! solutions (`tests/common/stiff.rs`), are solved by Rodas4 with the problem's analytic
//! Jacobian and with the finite-difference one ([`crate::System::jacobian`]), and by
//! Dormand-Prince where it can finish. Tolerances as the test set sets them: `atol = 1e-4
//! rtol` for HIRES, ROBER and POLLU, `atol = rtol` for VDPOL; the first step estimated.
//!
//! *Digits* are the test set's significant correct digits `scd = -log10(max_i |y_i - ref_i| /
//! | problem | method | Jacobian | rtol  | digits |   steps | rej |     RHS |   Jac |    LU | wid |
//! |---------|--------|----------|-------|--------|---------|-----|---------|-------|-------|-----|
//! | HIRES   | rodas4 | analytic |  1e-4 |   4.89 |      90 |   1 |     548 |    90 |    91 |   0 |
//! | HIRES   | rodas4 | analytic |  1e-6 |   6.99 |     366 |   1 |    2204 |   366 |   367 |   0 |
//! | HIRES   | rodas4 | analytic |  1e-8 |   9.97 |    2100 |   0 |   12602 |  2100 |  2100 |   0 |
//! | HIRES   | rodas4 | analytic | 1e-10 |  12.17 |   12298 |   0 |   73790 | 12298 | 12298 |   0 |
//! | HIRES   | rodas4 | FD       |  1e-4 |   4.89 |      90 |   1 |    1268 |    90 |    91 |   0 |
//! | HIRES   | rodas4 | FD       |  1e-6 |   6.98 |     366 |   1 |    5132 |   366 |   367 |   0 |
//! | HIRES   | rodas4 | FD       |  1e-8 |   9.00 |    2100 |   1 |   29408 |  2100 |  2101 |   0 |
//! | HIRES   | rodas4 | FD       | 1e-10 |  12.14 |   12309 |   5 |  172358 | 12309 | 12314 |   0 |
//! | HIRES   | dopri5 | -        |  1e-4 |   3.96 |   10427 |   2 |   62576 |     0 |     0 |   0 |
//! | HIRES   | dopri5 | -        |  1e-6 |   6.50 |   10596 |   1 |   63584 |     0 |     0 |   0 |
//! | HIRES   | dopri5 | -        |  1e-8 |   8.44 |   11865 |   0 |   71192 |     0 |     0 |   0 |
//! | HIRES   | dopri5 | -        | 1e-10 |  10.44 |   19199 |   0 |  115196 |     0 |     0 |   0 |
//! | VDPOL   | rodas4 | analytic |  1e-4 |   4.71 |     311 |  17 |    1970 |   311 |   328 |   0 |
//! | VDPOL   | rodas4 | analytic |  1e-6 |   6.65 |    1060 |  11 |    6428 |  1060 |  1071 |   0 |
//! | VDPOL   | rodas4 | analytic |  1e-8 |   8.79 |    5003 |   9 |   30074 |  5003 |  5012 |   0 |
//! | VDPOL   | rodas4 | analytic | 1e-10 |  10.72 |   31775 |   8 |  190700 | 31775 | 31783 |   0 |
//! | VDPOL   | rodas4 | FD       |  1e-4 |   4.71 |     311 |  17 |    2592 |   311 |   328 |   0 |
//! | VDPOL   | rodas4 | FD       |  1e-6 |   6.64 |    1060 |  11 |    8548 |  1060 |  1071 |   0 |
//! | VDPOL   | rodas4 | FD       |  1e-8 |   8.91 |    5003 |  10 |   40086 |  5003 |  5013 |   0 |
//! | VDPOL   | rodas4 | FD       | 1e-10 |  10.94 |   31783 |  10 |  254326 | 31783 | 31793 |   0 |
//! | VDPOL   | dopri5 | -        |  1e-4 |   3.74 | 1160977 |  42 | 6966116 |     0 |     0 |   0 |
//! | VDPOL   | dopri5 | -        |  1e-6 |   6.17 | 1161263 |  45 | 6967850 |     0 |     0 |   0 |
//! | VDPOL   | dopri5 | -        |  1e-8 |   8.58 | 1163343 |  40 | 6980300 |     0 |     0 |   0 |
//! | VDPOL   | dopri5 | -        | 1e-10 |  10.65 | 1179381 | 366 | 7078484 |     0 |     0 |   0 |
//! | ROBER   | rodas4 | analytic |  1e-4 |   5.79 |     111 |   3 |     686 |   111 |   114 |   0 |
//! | ROBER   | rodas4 | analytic |  1e-6 |   6.96 |     323 |   2 |    1952 |   323 |   325 |   0 |
//! | ROBER   | rodas4 | analytic |  1e-8 |   9.41 |     995 |   2 |    5984 |   995 |   997 |   0 |
//! | ROBER   | rodas4 | analytic | 1e-10 |  11.32 |    5128 |   3 |   30788 |  5128 |  5131 |   0 |
//! | ROBER   | rodas4 | FD       |  1e-4 |   5.70 |     112 |   3 |    1029 |   112 |   115 |   1 |
//! | ROBER   | rodas4 | FD       |  1e-6 |   6.92 |     323 |   2 |    2922 |   323 |   325 |   1 |
//! | ROBER   | rodas4 | FD       |  1e-8 |   9.41 |     996 |   2 |    8979 |   996 |   998 |   1 |
//! | ROBER   | rodas4 | FD       | 1e-10 |  11.33 |    5129 |   3 |   46182 |  5129 |  5132 |   1 |
//! | POLLU   | rodas4 | analytic |  1e-4 |   4.64 |      27 |   0 |     164 |    27 |    27 |   0 |
//! | POLLU   | rodas4 | analytic |  1e-6 |   6.94 |      77 |   0 |     464 |    77 |    77 |   0 |
//! | POLLU   | rodas4 | analytic |  1e-8 |   8.52 |     294 |   8 |    1814 |   294 |   302 |   0 |
//! | POLLU   | rodas4 | analytic | 1e-10 |   9.99 |    1074 |   3 |    6464 |  1074 |  1077 |   0 |
//! | POLLU   | rodas4 | FD       |  1e-4 |   4.64 |      27 |   0 |     715 |    27 |    27 |  11 |
//! | POLLU   | rodas4 | FD       |  1e-6 |   6.94 |      77 |   0 |    2015 |    77 |    77 |  11 |
//! | POLLU   | rodas4 | FD       |  1e-8 |   8.48 |     294 |   8 |    7714 |   294 |   302 |  20 |
//! | POLLU   | rodas4 | FD       | 1e-10 |   9.42 |    1075 |   3 |   28010 |  1075 |  1078 |  40 |
//! measure `mescd = -log10(max_i |y_i - ref_i| / (atol/rtol + |ref_i|))`. *FD*: the
//! finite-difference Jacobian; *wid*: its columns differenced a second time
//! ([`crate::Stats::jacobian_columns_widened`]); no column was left to rounding
//! ([`crate::Stats::jacobian_columns_round_off`] is 0 in every run).
//!
//! The conformance suite (`tests/conformance/test_set.rs`) asserts, at rtol 1e-4, 1e-6 and
//! 1e-8 and with either Jacobian, at least `-log10(rtol) - 1` digits; ROBER's
//! finite-difference run within 1.5 digits and 1.5 times the steps of the analytic one; and
//! Dormand-Prince's step count on HIRES nearly independent of the tolerance. Regenerate the
//! table with `cargo run --release -p flpec-ode --example stiff_table`, and update it here
//! when a change moves a number.
//!
//!
//! Read from it:
//!
//! - **Rodas4** reaches `-log10(rtol)` digits or better with either Jacobian (0.6 to 2 digits
//!   better on HIRES, ROBER and POLLU), with 0 to 17 rejections per run. The finite-difference
//!   Jacobian costs one right-hand side per state and Jacobian and gives the same steps.
//! - **ROBER with finite differences, before and after.** The former increment,
//!   `sqrt(eps) max(|y_j|, 1)`, gave 1.51, 2.30, 3.36 and 5.37 digits at rtol 1e-4, 1e-6,
//!   1e-8, 1e-10, in 1040, 17738, 259545 and 3380782 steps (`y1(1e11)` 3.1e-6 against
//!   2.08e-8 at 1e-4); the increment that follows the state gives the analytic run's digits
//!   and steps.
//! - **Dormand-Prince is stability-bound** ([`crate::Method::DormandPrince5`]): about 10,400
//!   to 11,900 steps on HIRES whatever the tolerance from 1e-4 to 1e-8 (Rodas4: 90 to 2100),
//!   1.16 million on VDPOL; ROBER and POLLU (eigenvalues to about -1e4 and -4e11) are out of
//!   its reach (ROBER takes 1.7 million steps to t = 1e3 of its 1e11), so the table does not
//!   run them.
