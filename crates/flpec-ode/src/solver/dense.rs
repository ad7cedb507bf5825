//! Dense output: the continuous extension of the last accepted step, for interpolation and
//! event location.

use crate::tableau::{dp5, rodas4 as ro, rodas5 as ro5};

/// What the coefficient buffer holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A single point (after a start or a reset): `coefficients[0..n]` is `y`.
    Constant,
    /// Dormand-Prince continuous extension, 5 coefficient vectors.
    Dopri,
    /// Rodas4 continuous extension, 4 coefficient vectors.
    Rodas,
    /// Rodas5 continuous extension, 5 coefficient vectors.
    Rodas5,
}

/// The continuous extension of the step `[t0, t0 + h]`.
#[derive(Clone, Debug)]
pub(super) struct DenseOutput {
    kind: Kind,
    n: usize,
    t0: f64,
    h: f64,
    /// Coefficients of the continuous extension, `5 n`.
    coefficients: Vec<f64>,
}

impl DenseOutput {
    /// The single point `(t0, y0)` for `n` states.
    pub(super) fn new(t0: f64, y0: &[f64]) -> DenseOutput {
        let n = y0.len();
        let mut d = DenseOutput {
            kind: Kind::Constant,
            n,
            t0,
            h: 0.0,
            coefficients: vec![0.0; 5 * n],
        };
        d.set_point(t0, y0);
        d
    }

    /// The single point `(t, y)` (after a start, a reset or a restart).
    pub(super) fn set_point(&mut self, t: f64, y: &[f64]) {
        self.kind = Kind::Constant;
        self.t0 = t;
        self.h = 0.0;
        self.coefficients[..self.n].copy_from_slice(y);
    }

    /// The five coefficient vectors, `r1..r5`.
    fn split(&mut self) -> [&mut [f64]; 5] {
        let n = self.n;
        let (r1, rest) = self.coefficients.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        [r1, r2, r3, r4, r5]
    }

    /// Dormand-Prince's extension of the step `[t0, t0 + h]` from `y` to `y_new`, with the
    /// stages `k1 = f(t0, y)`, `k[n..5n] = k3..k6` and `k7 = f(t0 + h, y_new)` (FSAL).
    pub(super) fn set_dopri5(
        &mut self,
        t0: f64,
        h: f64,
        (y, y_new): (&[f64], &[f64]),
        k1: &[f64],
        k: &[f64],
        k7: &[f64],
    ) {
        use dp5::*;
        let n = self.n;
        self.kind = Kind::Dopri;
        self.t0 = t0;
        self.h = h;
        let [r1, r2, r3, r4, r5] = self.split();
        let (k3, k4, k5, k6) = (
            &k[n..2 * n],
            &k[2 * n..3 * n],
            &k[3 * n..4 * n],
            &k[4 * n..5 * n],
        );
        for i in 0..n {
            let ydiff = y_new[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            r1[i] = y[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// Rodas4's extension of the step `[t0, t0 + h]` from `y` to `y_new`, with the stages
    /// `k[0..5n] = k1..k5`.
    pub(super) fn set_rodas4(&mut self, t0: f64, h: f64, (y, y_new): (&[f64], &[f64]), k: &[f64]) {
        use ro::*;
        let n = self.n;
        self.kind = Kind::Rodas;
        self.t0 = t0;
        self.h = h;
        let [r1, r2, r3, r4, _] = self.split();
        let (k1, k2, k3, k4, k5) = (
            &k[..n],
            &k[n..2 * n],
            &k[2 * n..3 * n],
            &k[3 * n..4 * n],
            &k[4 * n..5 * n],
        );
        for i in 0..n {
            r1[i] = y[i];
            r2[i] = y_new[i];
            r3[i] = D21 * k1[i] + D22 * k2[i] + D23 * k3[i] + D24 * k4[i] + D25 * k5[i];
            r4[i] = D31 * k1[i] + D32 * k2[i] + D33 * k3[i] + D34 * k4[i] + D35 * k5[i];
        }
    }

    /// Rodas5's extension of the step `[t0, t0 + h]` from `y` to `y_new`, with the stages
    /// `k[0..8n] = k1..k8`.
    pub(super) fn set_rodas5(&mut self, t0: f64, h: f64, (y, y_new): (&[f64], &[f64]), k: &[f64]) {
        use ro5::*;
        let n = self.n;
        self.kind = Kind::Rodas5;
        self.t0 = t0;
        self.h = h;
        let [r1, r2, r3, r4, r5] = self.split();
        let (k1, k2, k3, k4, k5, k6, k7, k8) = (
            &k[..n],
            &k[n..2 * n],
            &k[2 * n..3 * n],
            &k[3 * n..4 * n],
            &k[4 * n..5 * n],
            &k[5 * n..6 * n],
            &k[6 * n..7 * n],
            &k[7 * n..8 * n],
        );
        for i in 0..n {
            r1[i] = y[i];
            r2[i] = y_new[i];
            r3[i] = D21 * k1[i]
                + D22 * k2[i]
                + D23 * k3[i]
                + D24 * k4[i]
                + D25 * k5[i]
                + D26 * k6[i]
                + D27 * k7[i]
                + D28 * k8[i];
            r4[i] = D31 * k1[i]
                + D32 * k2[i]
                + D33 * k3[i]
                + D34 * k4[i]
                + D35 * k5[i]
                + D36 * k6[i]
                + D37 * k7[i]
                + D38 * k8[i];
            r5[i] = D41 * k1[i]
                + D42 * k2[i]
                + D43 * k3[i]
                + D44 * k4[i]
                + D45 * k5[i]
                + D46 * k6[i]
                + D47 * k7[i]
                + D48 * k8[i];
        }
    }

    /// The extension at `t` into `out` (extrapolated outside `[t0, t0 + h]`).
    pub(super) fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        // The first `out.len()` components (all of them, or a leading part).
        let m = out.len();
        let c = &self.coefficients;
        match self.kind {
            Kind::Constant => out.copy_from_slice(&c[..m]),
            Kind::Dopri => {
                // Hairer, Norsett & Wanner I, II.6:
                // y(t0 + s h) = r1 + s (r2 + (1-s) (r3 + s (r4 + (1-s) r5))).
                let s = (t - self.t0) / self.h;
                let s1 = 1.0 - s;
                let (r1, rest) = c.split_at(n);
                let (r2, rest) = rest.split_at(n);
                let (r3, rest) = rest.split_at(n);
                let (r4, r5) = rest.split_at(n);
                for i in 0..m {
                    out[i] = r1[i] + s * (r2[i] + s1 * (r3[i] + s * (r4[i] + s1 * r5[i])));
                }
            }
            Kind::Rodas => {
                // rodas.f CONTRO: y(t0 + s h) = (1-s) y0 + s (y1 + (1-s) (q1 + s q2)).
                let s = (t - self.t0) / self.h;
                let s1 = 1.0 - s;
                let (y0, rest) = c.split_at(n);
                let (y1, rest) = rest.split_at(n);
                let (q1, rest) = rest.split_at(n);
                let q2 = &rest[..n];
                for i in 0..m {
                    out[i] = y0[i] * s1 + s * (y1[i] + s1 * (q1[i] + s * q2[i]));
                }
            }
            Kind::Rodas5 => {
                // OrdinaryDiffEq.jl's Rodas5 interpolant:
                // y(t0 + s h) = (1-s) y0 + s (y1 + (1-s) (q1 + s (q2 + s q3))).
                let s = (t - self.t0) / self.h;
                let s1 = 1.0 - s;
                let (y0, rest) = c.split_at(n);
                let (y1, rest) = rest.split_at(n);
                let (q1, rest) = rest.split_at(n);
                let (q2, q3) = rest.split_at(n);
                for i in 0..m {
                    out[i] = y0[i] * s1 + s * (y1[i] + s1 * (q1[i] + s * (q2[i] + s * q3[i])));
                }
            }
        }
    }
}
