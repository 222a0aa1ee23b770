//! The model error a calibration leaves (docs/model.md, "Calibration", "The model error"): fitted
//! with the instrument noise alone, the residual the best parameters leave is what the model
//! cannot explain. When `chi2_min` exceeds its 0.999 quantile at `dof = readings - fitted
//! parameters`, the one model error `m` (mm, shared by every channel) with
//! `sum r_j^2 / (noise_j^2 + m^2) = dof` is found by bisection; its 95 % interval comes from
//! the chi-square quantiles at that `dof` in place of `dof`.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The model error of a calibration, with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelErrorEstimate {
    /// The model error \[mm\]: 0 when the instrument noise explains the residuals.
    pub model_error_mm: f64,
    /// Its 95 % interval \[mm\] (the lower end 0 where even no model error fits the quantile).
    pub low_mm: f64,
    /// The upper end of that interval \[mm\].
    pub high_mm: f64,
    /// Readings minus fitted parameters.
    pub dof: usize,
    /// `chi2` of the residuals with the instrument noise alone.
    pub chi2_noise_only: f64,
    /// The 0.999 quantile of chi-square at `dof`: above it, a model error is needed.
    pub limit: f64,
}

/// The chi-square quantile `p` at `dof` degrees of freedom (NaN for `dof = 0`).
pub fn chi2_quantile(p: f64, dof: usize) -> f64 {
    ChiSquared::new(dof as f64).map_or(f64::NAN, |d| d.inverse_cdf(p))
}

/// `sum r^2 / (noise^2 + m^2)` over the residuals `residual_mm` (channel `k % n` of `n`
/// noises).
fn weighted_chi2(residual_mm: &[f64], noise_mm: &[f64], m: f64) -> f64 {
    let n = noise_mm.len().max(1);
    residual_mm
        .iter()
        .enumerate()
        .map(|(k, r)| r * r / (noise_mm[k % n].powi(2) + m * m))
        .sum()
}

/// The model error `m >= 0` with `sum r^2 / (noise^2 + m^2) = target` (0 when even `m = 0`
/// gives no more than `target`), by bisection to 1e-9 of its size.
pub fn solve(residual_mm: &[f64], noise_mm: &[f64], target: f64) -> f64 {
    if target.is_nan() || target <= 0.0 || weighted_chi2(residual_mm, noise_mm, 0.0) <= target {
        return 0.0;
    }
    // With m above sqrt(sum r^2 / target) the weighted chi2 is below target.
    let ss: f64 = residual_mm.iter().map(|r| r * r).sum();
    let (mut lo, mut hi) = (0.0, (ss / target).sqrt().max(f64::MIN_POSITIVE));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if weighted_chi2(residual_mm, noise_mm, mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-9 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The model error of residuals `residual_mm` (mm, row-major over `noise_mm.len()` channels)
/// left by a fit with `dof` degrees of freedom.
pub fn estimate(residual_mm: &[f64], noise_mm: &[f64], dof: usize) -> ModelErrorEstimate {
    let chi2_noise_only = weighted_chi2(residual_mm, noise_mm, 0.0);
    let limit = chi2_quantile(0.999, dof);
    let needed = dof >= 1 && chi2_noise_only > limit;
    let (model_error_mm, low_mm, high_mm) = if needed {
        (
            solve(residual_mm, noise_mm, dof as f64),
            solve(residual_mm, noise_mm, chi2_quantile(0.975, dof)),
            solve(residual_mm, noise_mm, chi2_quantile(0.025, dof)),
        )
    } else {
        let high = if dof >= 1 {
            solve(residual_mm, noise_mm, chi2_quantile(0.025, dof))
        } else {
            f64::INFINITY
        };
        (0.0, 0.0, high)
    };
    ModelErrorEstimate {
        model_error_mm,
        low_mm,
        high_mm,
        dof,
        chi2_noise_only,
        limit,
    }
}
