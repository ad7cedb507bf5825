//! Helpers shared by the unit tests (compiled for tests only).

/// Classical RK4 with `n` fixed steps of `h` from `y0` at `t = 0`; returns `(t, y)` after each
/// step, the initial point first. The component tests integrate their closed-form cases with
/// it, at steps small enough that its error is far below what they assert.
pub(crate) fn rk4<const N: usize>(
    y0: [f64; N],
    h: f64,
    n: usize,
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
) -> Vec<(f64, [f64; N])> {
    let stage = |y: &[f64; N], k: &[f64; N], a: f64| {
        let mut s = *y;
        for i in 0..N {
            s[i] += a * k[i];
        }
        s
    };
    let mut out = Vec::with_capacity(n + 1);
    let (mut t, mut y) = (0.0, y0);
    out.push((t, y));
    for _ in 0..n {
        let k1 = f(t, &y);
        let k2 = f(t + 0.5 * h, &stage(&y, &k1, 0.5 * h));
        let k3 = f(t + 0.5 * h, &stage(&y, &k2, 0.5 * h));
        let k4 = f(t + h, &stage(&y, &k3, h));
        for i in 0..N {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += h;
        out.push((t, y));
    }
    out
}
