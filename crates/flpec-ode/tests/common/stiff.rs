//! The standard stiff problems of the Test Set for IVP Solvers (F. Mazzia and C. Magherini,
//! University of Bari, release 2.4, 2008) and of Hairer & Wanner, *Solving ODEs II*, IV.10:
//! HIRES, VDPOL (eps = 1e-6), ROBER (to t = 1e11) and POLLU, each transcribed from the test
//! set's problem description (its `feval` and `jeval`), with the reference solution at the end
//! of the interval from its `solut` (RADAU5 or RADAU in extended precision, uround 1.01e-19,
//! rtol = atol = h0 = 1.1e-18).
//!
//! Each problem gives its analytic Jacobian when `analytic_jacobian` is set, else none (the
//! solver then differentiates numerically), so that one suite runs both. Accuracy is measured
//! as the test set does: `scd`, the significant correct digits
//! `-log10(max_i |y_i - ref_i| / |ref_i|)`, or for ROBER, whose `y2` is of order 1e-13, the
//! mixed measure `mescd = -log10(max_i |y_i - ref_i| / (atol/rtol + |ref_i|))`.

use flpec_ode::{NonPhysical, System};

/// How a problem's accuracy is measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Digits {
    /// Significant correct digits, relative in every component.
    Scd,
    /// The mixed measure with `atol/rtol` (the test set's for ROBER).
    Mescd,
}

/// One problem of the test set as the suite runs it.
pub struct StiffProblem {
    pub name: &'static str,
    pub system: Box<dyn System>,
    pub y0: Vec<f64>,
    pub t_end: f64,
    pub reference: &'static [f64],
    /// The test set's `atol` relative to `rtol`.
    pub atol_per_rtol: f64,
    pub digits: Digits,
}

impl StiffProblem {
    /// The digits that `y` (at `t_end`) has, by the problem's measure.
    pub fn digits(&self, y: &[f64]) -> f64 {
        let worst = y
            .iter()
            .zip(self.reference)
            .map(|(y, r)| match self.digits {
                Digits::Scd => ((y - r) / r).abs(),
                Digits::Mescd => (y - r).abs() / (self.atol_per_rtol + r.abs()),
            })
            .fold(0.0, f64::max);
        -worst.log10()
    }
}

/// The four problems, with or without their analytic Jacobians.
pub fn stiff_problems(analytic_jacobian: bool) -> Vec<StiffProblem> {
    vec![
        StiffProblem {
            name: "HIRES",
            system: Box::new(Hires { analytic_jacobian }),
            y0: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
            t_end: 321.8122,
            reference: &HIRES_REFERENCE,
            atol_per_rtol: 1e-4,
            digits: Digits::Scd,
        },
        StiffProblem {
            name: "VDPOL",
            system: Box::new(VanDerPol { analytic_jacobian }),
            y0: vec![2.0, 0.0],
            t_end: 2.0,
            reference: &VDPOL_REFERENCE,
            atol_per_rtol: 1.0,
            digits: Digits::Scd,
        },
        StiffProblem {
            name: "ROBER",
            system: Box::new(Rober { analytic_jacobian }),
            y0: vec![1.0, 0.0, 0.0],
            t_end: 1e11,
            reference: &ROBER_REFERENCE,
            atol_per_rtol: 1e-4,
            digits: Digits::Mescd,
        },
        StiffProblem {
            name: "POLLU",
            system: Box::new(Pollu { analytic_jacobian }),
            y0: pollu_initial_state(),
            t_end: 60.0,
            reference: &POLLU_REFERENCE,
            atol_per_rtol: 1e-4,
            digits: Digits::Scd,
        },
    ]
}

// ---------------------------------------------------------------------------------------------
// HIRES: "High Irradiance RESponse", photomorphogenesis (Schäfer 1975), 8 species, t in
// [0, 321.8122].
// ---------------------------------------------------------------------------------------------

/// HIRES (`hires.f`, with the test set's constants k1 = 1.71, k2 = 0.43, k3 = 8.32,
/// k4 = 0.69, k5 = 0.035, k6 = 8.32, k7 = 280, k8 = 0.69, k9 = 0.69, oks = 0.0007).
pub struct Hires {
    pub analytic_jacobian: bool,
}

/// `hires.f`'s `solut` at t = 321.8122 (RADAU5 on a Cray C90).
pub const HIRES_REFERENCE: [f64; 8] = [
    0.7371312573325668e-3,
    0.1442485726316185e-3,
    0.5888729740967575e-4,
    0.1175651343283149e-2,
    0.2386356198831331e-2,
    0.6238968252742796e-2,
    0.2849998395185769e-2,
    0.2850001604814231e-2,
];

impl System for Hires {
    fn dimension(&self) -> usize {
        8
    }
    fn state_name(&self, i: usize) -> &str {
        ["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        f[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
        f[1] = 1.71 * y[0] - 8.75 * y[1];
        f[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
        f[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
        f[4] = -1.745 * y[4] + 0.43 * (y[5] + y[6]);
        f[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
        f[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
        f[7] = -f[6];
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        if !self.analytic_jacobian {
            return None;
        }
        let n = 8;
        jac.fill(0.0);
        let mut set = |i: usize, j: usize, v: f64| jac[i * n + j] = v;
        set(0, 0, -1.71);
        set(0, 1, 0.43);
        set(0, 2, 8.32);
        set(1, 0, 1.71);
        set(1, 1, -8.75);
        set(2, 2, -10.03);
        set(2, 3, 0.43);
        set(2, 4, 0.035);
        set(3, 1, 8.32);
        set(3, 2, 1.71);
        set(3, 3, -1.12);
        set(4, 4, -1.745);
        set(4, 5, 0.43);
        set(4, 6, 0.43);
        set(5, 3, 0.69);
        set(5, 4, 1.71);
        set(5, 5, -280.0 * y[7] - 0.43);
        set(5, 6, 0.69);
        set(5, 7, -280.0 * y[5]);
        set(6, 5, 280.0 * y[7]);
        set(6, 6, -1.81);
        set(6, 7, 280.0 * y[5]);
        set(7, 5, -280.0 * y[7]);
        set(7, 6, 1.81);
        set(7, 7, -280.0 * y[5]);
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

// ---------------------------------------------------------------------------------------------
// VDPOL: van der Pol's equation in the scaled form of Hairer & Wanner, eps = 1e-6, t in [0, 2].
// ---------------------------------------------------------------------------------------------

/// VDPOL (`vdpol.f`): `y1' = y2`, `y2' = ((1 - y1^2) y2 - y1) / eps`, `eps = 1e-6`.
pub struct VanDerPol {
    pub analytic_jacobian: bool,
}

/// `vdpol.f`'s `solut` at t = 2 (RADAU on an Alphaserver DS20E).
pub const VDPOL_REFERENCE: [f64; 2] = [0.1706167732170483e1, -0.8928097010247975e0];

const VDPOL_EPS: f64 = 1e-6;

impl System for VanDerPol {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        ["y1", "y2"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        f[0] = y[1];
        f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / VDPOL_EPS;
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        if !self.analytic_jacobian {
            return None;
        }
        jac[0] = 0.0;
        jac[1] = 1.0;
        jac[2] = (-2.0 * y[0] * y[1] - 1.0) / VDPOL_EPS;
        jac[3] = (1.0 - y[0] * y[0]) / VDPOL_EPS;
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

// ---------------------------------------------------------------------------------------------
// ROBER: Robertson's chemical reaction (Hairer & Wanner II, IV.1, eq. (1.4)), t in [0, 1e11].
// ---------------------------------------------------------------------------------------------

/// ROBER (`rober.f`): `y1' = -0.04 y1 + 1e4 y2 y3`, `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2`,
/// `y3' = 3e7 y2^2`. Late in the run `y2` is of order 1e-13.
pub struct Rober {
    pub analytic_jacobian: bool,
}

/// `rober.f`'s `solut` at t = 1e11 (RADAU on an Alphaserver DS20E).
#[allow(clippy::excessive_precision)] // digit for digit as published
pub const ROBER_REFERENCE: [f64; 3] = [
    0.2083340149701255e-7,
    0.8333360770334713e-13,
    0.9999999791665050e0,
];

impl System for Rober {
    fn dimension(&self) -> usize {
        3
    }
    fn state_name(&self, i: usize) -> &str {
        ["y1", "y2", "y3"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        f[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        f[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        f[2] = 3e7 * y[1] * y[1];
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        if !self.analytic_jacobian {
            return None;
        }
        jac.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

// ---------------------------------------------------------------------------------------------
// POLLU: the air pollution model of the Dutch National Institute of Public Health (Verwer
// 1994), 20 species, 25 reactions, t in [0, 60].
// ---------------------------------------------------------------------------------------------

/// POLLU (`pollu.f`): species `y1..y20`, reaction rates `r1..r25` with the constants `k1..k25`.
pub struct Pollu {
    pub analytic_jacobian: bool,
}

/// `pollu.f`'s `k1..k25`.
const POLLU_K: [f64; 25] = [
    0.35, 0.266e2, 0.123e5, 0.86e-3, 0.82e-3, 0.15e5, 0.13e-3, 0.24e5, 0.165e5, 0.9e4, 0.22e-1,
    0.12e5, 0.188e1, 0.163e5, 0.48e7, 0.35e-3, 0.175e-1, 0.1e9, 0.444e12, 0.124e4, 0.21e1, 0.578e1,
    0.474e-1, 0.178e4, 0.312e1,
];

/// `pollu.f`'s `init`: every species zero but y2 = 0.2, y4 = 0.04, y7 = 0.1, y8 = 0.3,
/// y9 = 0.01, y17 = 0.007.
pub fn pollu_initial_state() -> Vec<f64> {
    let mut y = vec![0.0; 20];
    y[1] = 0.2;
    y[3] = 0.04;
    y[6] = 0.1;
    y[7] = 0.3;
    y[8] = 0.01;
    y[16] = 0.007;
    y
}

/// `pollu.f`'s `solut` at t = 60 (RADAU5 on a Cray C90).
#[allow(clippy::excessive_precision)] // digit for digit as published
pub const POLLU_REFERENCE: [f64; 20] = [
    0.5646255480022769e-1,
    0.1342484130422339e0,
    0.4139734331099427e-8,
    0.5523140207484359e-2,
    0.2018977262302196e-6,
    0.1464541863493966e-6,
    0.7784249118997964e-1,
    0.3245075353396018e0,
    0.7494013383880406e-2,
    0.1622293157301561e-7,
    0.1135863833257075e-7,
    0.2230505975721359e-2,
    0.2087162882798630e-3,
    0.1396921016840158e-4,
    0.8964884856898295e-2,
    0.4352846369330103e-17,
    0.6899219696263405e-2,
    0.1007803037365946e-3,
    0.1772146513969984e-5,
    0.5682943292316392e-4,
];

const POLLU_NAMES: [&str; 20] = [
    "y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8", "y9", "y10", "y11", "y12", "y13", "y14", "y15",
    "y16", "y17", "y18", "y19", "y20",
];

impl System for Pollu {
    fn dimension(&self) -> usize {
        20
    }
    fn state_name(&self, i: usize) -> &str {
        POLLU_NAMES[i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        // 1-based as in pollu.f: k(i) = POLLU_K[i - 1], y(i) = y[i - 1], r(i) = r[i].
        let k = |i: usize| POLLU_K[i - 1];
        let y = |i: usize| y[i - 1];
        let mut r = [0.0; 26];
        r[1] = k(1) * y(1);
        r[2] = k(2) * y(2) * y(4);
        r[3] = k(3) * y(5) * y(2);
        r[4] = k(4) * y(7);
        r[5] = k(5) * y(7);
        r[6] = k(6) * y(7) * y(6);
        r[7] = k(7) * y(9);
        r[8] = k(8) * y(9) * y(6);
        r[9] = k(9) * y(11) * y(2);
        r[10] = k(10) * y(11) * y(1);
        r[11] = k(11) * y(13);
        r[12] = k(12) * y(10) * y(2);
        r[13] = k(13) * y(14);
        r[14] = k(14) * y(1) * y(6);
        r[15] = k(15) * y(3);
        r[16] = k(16) * y(4);
        r[17] = k(17) * y(4);
        r[18] = k(18) * y(16);
        r[19] = k(19) * y(16);
        r[20] = k(20) * y(17) * y(6);
        r[21] = k(21) * y(19);
        r[22] = k(22) * y(19);
        r[23] = k(23) * y(1) * y(4);
        r[24] = k(24) * y(19) * y(1);
        r[25] = k(25) * y(20);
        f[0] = -r[1] - r[10] - r[14] - r[23] - r[24]
            + r[2]
            + r[3]
            + r[9]
            + r[11]
            + r[12]
            + r[22]
            + r[25];
        f[1] = -r[2] - r[3] - r[9] - r[12] + r[1] + r[21];
        f[2] = -r[15] + r[1] + r[17] + r[19] + r[22];
        f[3] = -r[2] - r[16] - r[17] - r[23] + r[15];
        f[4] = -r[3] + r[4] + r[4] + r[6] + r[7] + r[13] + r[20];
        f[5] = -r[6] - r[8] - r[14] - r[20] + r[3] + r[18] + r[18];
        f[6] = -r[4] - r[5] - r[6] + r[13];
        f[7] = r[4] + r[5] + r[6] + r[7];
        f[8] = -r[7] - r[8];
        f[9] = -r[12] + r[7] + r[9];
        f[10] = -r[9] - r[10] + r[8] + r[11];
        f[11] = r[9];
        f[12] = -r[11] + r[10];
        f[13] = -r[13] + r[12];
        f[14] = r[14];
        f[15] = -r[18] - r[19] + r[16];
        f[16] = -r[20];
        f[17] = r[20];
        f[18] = -r[21] - r[22] - r[24] + r[23] + r[25];
        f[19] = -r[25] + r[24];
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        if !self.analytic_jacobian {
            return None;
        }
        let k = |i: usize| POLLU_K[i - 1];
        let y = |i: usize| y[i - 1];
        jac.fill(0.0);
        // dfdy(i, j), 1-based, as pollu.f's jeval writes it.
        let mut d = |i: usize, j: usize, v: f64| jac[(i - 1) * 20 + (j - 1)] = v;
        d(
            1,
            1,
            -k(1) - k(10) * y(11) - k(14) * y(6) - k(23) * y(4) - k(24) * y(19),
        );
        d(1, 11, -k(10) * y(1) + k(9) * y(2));
        d(1, 6, -k(14) * y(1));
        d(1, 4, -k(23) * y(1) + k(2) * y(2));
        d(1, 19, -k(24) * y(1) + k(22));
        d(
            1,
            2,
            k(2) * y(4) + k(9) * y(11) + k(3) * y(5) + k(12) * y(10),
        );
        d(1, 13, k(11));
        d(1, 20, k(25));
        d(1, 5, k(3) * y(2));
        d(1, 10, k(12) * y(2));

        d(2, 4, -k(2) * y(2));
        d(2, 5, -k(3) * y(2));
        d(2, 11, -k(9) * y(2));
        d(2, 10, -k(12) * y(2));
        d(2, 19, k(21));
        d(2, 1, k(1));
        d(
            2,
            2,
            -k(2) * y(4) - k(3) * y(5) - k(9) * y(11) - k(12) * y(10),
        );

        d(3, 1, k(1));
        d(3, 4, k(17));
        d(3, 16, k(19));
        d(3, 19, k(22));
        d(3, 3, -k(15));

        d(4, 4, -k(2) * y(2) - k(16) - k(17) - k(23) * y(1));
        d(4, 2, -k(2) * y(4));
        d(4, 1, -k(23) * y(4));
        d(4, 3, k(15));

        d(5, 5, -k(3) * y(2));
        d(5, 2, -k(3) * y(5));
        d(5, 7, 2.0 * k(4) + k(6) * y(6));
        d(5, 6, k(6) * y(7) + k(20) * y(17));
        d(5, 9, k(7));
        d(5, 14, k(13));
        d(5, 17, k(20) * y(6));

        d(
            6,
            6,
            -k(6) * y(7) - k(8) * y(9) - k(14) * y(1) - k(20) * y(17),
        );
        d(6, 7, -k(6) * y(6));
        d(6, 9, -k(8) * y(6));
        d(6, 1, -k(14) * y(6));
        d(6, 17, -k(20) * y(6));
        d(6, 2, k(3) * y(5));
        d(6, 5, k(3) * y(2));
        d(6, 16, 2.0 * k(18));

        d(7, 7, -k(4) - k(5) - k(6) * y(6));
        d(7, 6, -k(6) * y(7));
        d(7, 14, k(13));

        d(8, 7, k(4) + k(5) + k(6) * y(6));
        d(8, 6, k(6) * y(7));
        d(8, 9, k(7));

        d(9, 9, -k(7) - k(8) * y(6));
        d(9, 6, -k(8) * y(9));

        d(10, 10, -k(12) * y(2));
        d(10, 2, -k(12) * y(10) + k(9) * y(11));
        d(10, 9, k(7));
        d(10, 11, k(9) * y(2));

        d(11, 11, -k(9) * y(2) - k(10) * y(1));
        d(11, 2, -k(9) * y(11));
        d(11, 1, -k(10) * y(11));
        d(11, 9, k(8) * y(6));
        d(11, 6, k(8) * y(9));
        d(11, 13, k(11));

        d(12, 11, k(9) * y(2));
        d(12, 2, k(9) * y(11));

        d(13, 13, -k(11));
        d(13, 11, k(10) * y(1));
        d(13, 1, k(10) * y(11));

        d(14, 14, -k(13));
        d(14, 10, k(12) * y(2));
        d(14, 2, k(12) * y(10));

        d(15, 1, k(14) * y(6));
        d(15, 6, k(14) * y(1));

        d(16, 16, -k(18) - k(19));
        d(16, 4, k(16));

        d(17, 17, -k(20) * y(6));
        d(17, 6, -k(20) * y(17));

        d(18, 17, k(20) * y(6));
        d(18, 6, k(20) * y(17));

        d(19, 19, -k(21) - k(22) - k(24) * y(1));
        d(19, 1, -k(24) * y(19) + k(23) * y(4));
        d(19, 4, k(23) * y(1));
        d(19, 20, k(25));

        d(20, 20, -k(25));
        d(20, 1, k(24) * y(19));
        d(20, 19, k(24) * y(1));
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}
