//! Running rms: exponential time weighting (DIN 4150-2 "F", ISO 2631 MTVV) and the linear
//! sliding window (FTA 1 s rms). Both start from rest (zero before the record).

/// Exponential running rms
/// r(t) = sqrt((1/tau) int_0^t x^2(xi) exp(-(t - xi)/tau) dxi),
/// with x^2 held constant over each step, which makes the recursion exact:
/// r_n^2 = alpha r_{n-1}^2 + (1 - alpha) x_n^2, alpha = exp(-dt/tau).
pub fn exponential_rms(x: &[f64], dt: f64, tau: f64) -> Vec<f64> {
    let alpha = (-dt / tau).exp();
    let mut mean_square = 0.0;
    x.iter()
        .map(|&v| {
            mean_square = alpha * mean_square + (1.0 - alpha) * v * v;
            mean_square.sqrt()
        })
        .collect()
}

/// Linear running rms over the last `window` seconds (rounded to whole samples, at least 1),
/// counting samples before the record as zero.
pub fn sliding_rms(x: &[f64], dt: f64, window: f64) -> Vec<f64> {
    let w = ((window / dt).round() as usize).max(1);
    let mut sum = 0.0;
    (0..x.len())
        .map(|n| {
            sum += x[n] * x[n];
            if n >= w {
                sum -= x[n - w] * x[n - w];
            }
            (sum.max(0.0) / w as f64).sqrt()
        })
        .collect()
}

/// Overall rms of a record.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Index and value of the largest element of a non-negative series (first one on ties);
/// (0, 0) when empty.
pub fn argmax(x: &[f64]) -> (usize, f64) {
    x.iter().enumerate().fold(
        (0, 0.0),
        |best, (i, &v)| if v > best.1 { (i, v) } else { best },
    )
}
