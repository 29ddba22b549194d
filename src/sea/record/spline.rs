//! The natural cubic spline that bridges a record's gaps and gives its missing derivatives.

/// Natural cubic spline through (x, y) (Burden & Faires, Numerical Analysis, alg. 3.4):
/// value, first and second derivative, continuous everywhere.
pub(super) struct Spline<'a> {
    x: &'a [f64],
    y: &'a [f64],
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl<'a> Spline<'a> {
    pub(super) fn natural(x: &'a [f64], y: &'a [f64]) -> Self {
        let n = x.len();
        let mut m = vec![0.0; n];
        if n >= 3 {
            // Tridiagonal system for the inner second derivatives (Thomas algorithm).
            let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
            for i in 1..n - 1 {
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
                let diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
                c[i] = h1 / diag;
                d[i] = (rhs - h0 * d[i - 1]) / diag;
            }
            for i in (1..n - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        Spline { x, y, m }
    }

    /// [s(t), s'(t), s''(t)], clamped to the knots' range.
    pub(super) fn eval(&self, t: f64) -> [f64; 3] {
        let (x, y, m) = (self.x, self.y, &self.m);
        let n = x.len();
        let t = t.clamp(x[0], x[n - 1]);
        let i = match x.partition_point(|v| *v <= t) {
            0 => 0,
            k => (k - 1).min(n - 2),
        };
        let h = x[i + 1] - x[i];
        let (a, b) = ((x[i + 1] - t) / h, (t - x[i]) / h);
        let s = a * y[i]
            + b * y[i + 1]
            + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0;
        let ds = (y[i + 1] - y[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * m[i + 1];
        let dds = a * m[i] + b * m[i + 1];
        [s, ds, dds]
    }
}
