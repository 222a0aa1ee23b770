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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_up_and_down() {
        let up = [
            (0.3, 0.5),
            (1.0, 1.0),
            (4.2, 5.0),
            (5.0, 5.0),
            (7.5, 10.0),
            (12.0, 20.0),
        ];
        for (x, want) in up {
            assert_eq!(round_up(x), want, "{x}");
        }
        let down = [
            (100.0, 100.0),
            (75.0, 50.0),
            (22.5, 20.0),
            (0.75, 0.5),
            (1.5, 1.0),
        ];
        for (x, want) in down {
            assert_eq!(round_down(x), want, "{x}");
        }
        assert_eq!(round_up(f64::NAN), 1.0);
        assert_eq!(round_down(0.0), 1.0);
    }
}
