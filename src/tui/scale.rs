//! Round numbers for scales and bars: 1, 2 or 5 times a power of ten.

const STEPS: [f64; 3] = [1.0, 2.0, 5.0];

/// The decade of a finite positive `x`, or None.
fn decade(x: f64) -> Option<f64> {
    (x.is_finite() && x > 0.0).then(|| 10f64.powf(x.log10().floor()))
}

/// The smallest round number at least `x` (1 for anything not finite and positive).
pub fn round_up(x: f64) -> f64 {
    let Some(p) = decade(x) else {
        return 1.0;
    };
    STEPS
        .iter()
        .chain(&[10.0])
        .map(|m| m * p)
        .find(|v| *v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

/// The largest round number at most `x` (1 for anything not finite and positive).
pub fn round_down(x: f64) -> f64 {
    let Some(p) = decade(x) else {
        return 1.0;
    };
    STEPS
        .iter()
        .rev()
        .map(|m| m * p)
        .find(|v| *v <= x * (1.0 + 1e-12))
        .unwrap_or(p)
}
