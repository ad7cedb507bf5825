//! The standard stiff problems: what the conformance suite runs, and what it costs.
//!
//! HIRES, VDPOL (eps = 1e-6), ROBER (to t = 1e11) and POLLU of the Test Set for IVP Solvers
//! (F. Mazzia and C. Magherini, University of Bari; Hairer & Wanner, *Solving ODEs II*,
//! IV.10), transcribed from the test set's problem descriptions with their reference
//! solutions (`tests/common/stiff.rs`), are solved by Rodas4 and Rodas5 with the problem's
//! analytic Jacobian and with the finite-difference one ([`crate::System::jacobian`]), and by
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
//! | HIRES   | rodas5 | analytic |  1e-4 |   4.54 |      58 |   4 |     498 |    58 |    62 |   0 |
//! | HIRES   | rodas5 | analytic |  1e-6 |   6.88 |     149 |   7 |    1250 |   149 |   156 |   0 |
//! | HIRES   | rodas5 | analytic |  1e-8 |   8.96 |     791 |   3 |    6354 |   791 |   794 |   0 |
//! | HIRES   | rodas5 | analytic | 1e-10 |  10.84 |    4671 |   1 |   37378 |  4671 |  4672 |   0 |
//! | HIRES   | rodas5 | FD       |  1e-4 |   4.54 |      58 |   4 |     962 |    58 |    62 |   0 |
//! | HIRES   | rodas5 | FD       |  1e-6 |   7.14 |     153 |  11 |    2538 |   153 |   164 |   0 |
//! | HIRES   | rodas5 | FD       |  1e-8 |   8.41 |     791 |   2 |   12674 |   791 |   793 |   0 |
//! | HIRES   | rodas5 | FD       | 1e-10 |  10.02 |    4671 |   1 |   74746 |  4671 |  4672 |   0 |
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
//! | VDPOL   | rodas5 | analytic |  1e-4 |   4.10 |     181 |  18 |    1594 |   181 |   199 |   0 |
//! | VDPOL   | rodas5 | analytic |  1e-6 |   6.75 |     459 |  18 |    3818 |   459 |   477 |   0 |
//! | VDPOL   | rodas5 | analytic |  1e-8 |   7.84 |    1621 |  33 |   13234 |  1621 |  1654 |   0 |
//! | VDPOL   | rodas5 | analytic | 1e-10 |   9.50 |   11264 |  18 |   90258 | 11264 | 11282 |   0 |
//! | VDPOL   | rodas5 | FD       |  1e-4 |   3.96 |     181 |  19 |    1964 |   181 |   200 |   0 |
//! | VDPOL   | rodas5 | FD       |  1e-6 |   6.65 |     458 |  15 |    4702 |   458 |   473 |   0 |
//! | VDPOL   | rodas5 | FD       |  1e-8 |   7.86 |    1632 |  36 |   16610 |  1632 |  1668 |   0 |
//! | VDPOL   | rodas5 | FD       | 1e-10 |   9.51 |   11264 |  15 |  112762 | 11264 | 11279 |   0 |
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
//! | ROBER   | rodas5 | analytic |  1e-4 |   5.80 |      89 |   2 |     730 |    89 |    91 |   0 |
//! | ROBER   | rodas5 | analytic |  1e-6 |   7.29 |     179 |   2 |    1450 |   179 |   181 |   0 |
//! | ROBER   | rodas5 | analytic |  1e-8 |   8.79 |     404 |   4 |    3266 |   404 |   408 |   0 |
//! | ROBER   | rodas5 | analytic | 1e-10 |  10.40 |    1780 |   4 |   14274 |  1780 |  1784 |   0 |
//! | ROBER   | rodas5 | FD       |  1e-4 |   5.77 |      89 |   2 |     998 |    89 |    91 |   1 |
//! | ROBER   | rodas5 | FD       |  1e-6 |   7.29 |     179 |   2 |    1988 |   179 |   181 |   1 |
//! | ROBER   | rodas5 | FD       |  1e-8 |   8.79 |     404 |   4 |    4479 |   404 |   408 |   1 |
//! | ROBER   | rodas5 | FD       | 1e-10 |  10.44 |    1781 |   4 |   19626 |  1781 |  1785 |   1 |
//! | POLLU   | rodas4 | analytic |  1e-4 |   4.64 |      27 |   0 |     164 |    27 |    27 |   0 |
//! | POLLU   | rodas4 | analytic |  1e-6 |   6.94 |      77 |   0 |     464 |    77 |    77 |   0 |
//! | POLLU   | rodas4 | analytic |  1e-8 |   8.52 |     294 |   8 |    1814 |   294 |   302 |   0 |
//! | POLLU   | rodas4 | analytic | 1e-10 |   9.99 |    1074 |   3 |    6464 |  1074 |  1077 |   0 |
//! | POLLU   | rodas4 | FD       |  1e-4 |   4.64 |      27 |   0 |     715 |    27 |    27 |  11 |
//! | POLLU   | rodas4 | FD       |  1e-6 |   6.94 |      77 |   0 |    2015 |    77 |    77 |  11 |
//! | POLLU   | rodas4 | FD       |  1e-8 |   8.48 |     294 |   8 |    7714 |   294 |   302 |  20 |
//! | POLLU   | rodas4 | FD       | 1e-10 |   9.42 |    1075 |   3 |   28010 |  1075 |  1078 |  40 |
//! | POLLU   | rodas5 | analytic |  1e-4 |   4.89 |      22 |   0 |     178 |    22 |    22 |   0 |
//! | POLLU   | rodas5 | analytic |  1e-6 |   6.56 |      49 |   1 |     402 |    49 |    50 |   0 |
//! | POLLU   | rodas5 | analytic |  1e-8 |   8.39 |     139 |   0 |    1114 |   139 |   139 |   0 |
//! | POLLU   | rodas5 | analytic | 1e-10 |   9.26 |     435 |   6 |    3530 |   435 |   441 |   0 |
//! | POLLU   | rodas5 | FD       |  1e-4 |   4.89 |      22 |   0 |     626 |    22 |    22 |   8 |
//! | POLLU   | rodas5 | FD       |  1e-6 |   6.56 |      49 |   1 |    1388 |    49 |    50 |   6 |
//! | POLLU   | rodas5 | FD       |  1e-8 |   8.39 |     139 |   0 |    3899 |   139 |   139 |   5 |
//! | POLLU   | rodas5 | FD       | 1e-10 |   9.26 |     435 |   6 |   12258 |   435 |   441 |  28 |
//! measure `mescd = -log10(max_i |y_i - ref_i| / (atol/rtol + |ref_i|))`. *FD*: the
//! finite-difference Jacobian; *wid*: its columns differenced a second time
//! ([`crate::Stats::jacobian_columns_widened`]); no column was left to rounding
//! ([`crate::Stats::jacobian_columns_round_off`] is 0 in every run).
//!
//! The conformance suite (`tests/conformance/test_set.rs`) asserts, at rtol 1e-4, 1e-6 and
//! 1e-8 and with either Jacobian, at least `-log10(rtol) - 1` digits for Rodas4 and Rodas5;
//! Rodas5 in fewer steps and right-hand sides than Rodas4 at 1e-8; ROBER's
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
//! - **Rodas5** reaches `-log10(rtol) - 1` digits or better with either Jacobian (3.96 to 5.80
//!   at 1e-4, 6.56 to 7.29 at 1e-6, 7.84 to 8.96 at 1e-8, 9.26 to 10.84 at 1e-10), closer to
//!   the tolerance than Rodas4, which overshoots it, in 1.2 to 3.1 times fewer steps
//!   (HIRES 791 against 2100 at 1e-8, VDPOL 1621 against 5003, ROBER 404 against 995, POLLU
//!   139 against 294) and, eight right-hand sides per step against six, fewer right-hand
//!   sides in every run but ROBER and POLLU at 1e-4 with the analytic Jacobian (730 and 178
//!   against 686 and 164). VDPOL's fast transitions cost it about as many rejections as
//!   Rodas4 (15 to 36 per run), a larger share of its fewer steps.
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
