//! The numbers a figure states: status counts, the time span, and the errors of the estimates
//! against the applied tensions. Always over every row in range, never over the decimated
//! points that are drawn.

use super::data::{SessionData, Status};

/// How many rows had each status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StatusCounts {
    /// Rows `converged`: the fit passed the fit test, or could not be tested.
    pub converged: usize,
    /// Rows with a poor fit.
    pub poor: usize,
    /// Rows that failed.
    pub failed: usize,
    /// Rows not estimated.
    pub not_estimated: usize,
}

impl StatusCounts {
    /// The counts over the rows of `data`.
    pub fn of(data: &SessionData) -> StatusCounts {
        let mut c = StatusCounts::default();
        for s in &data.status {
            match s {
                Status::Converged => c.converged += 1,
                Status::Poor => c.poor += 1,
                Status::Failed => c.failed += 1,
                Status::NotEstimated => c.not_estimated += 1,
            }
        }
        c
    }

    /// `converged 590 · poor fit 8 · failed 2` (zero counts of the last two left out).
    pub fn text(&self) -> String {
        let mut parts = vec![
            format!("converged {}", self.converged),
            format!("poor fit {}", self.poor),
            format!("failed {}", self.failed),
        ];
        if self.not_estimated > 0 {
            parts.push(format!("not estimated {}", self.not_estimated));
        }
        parts.join(" · ")
    }
}

/// The smallest and largest finite value of the iterator.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Errors of one cable's estimates against its applied tension \[N\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableErrors {
    /// Rows with a fit and an applied tension for this cable.
    pub rows: usize,
    /// Mean of |estimated - applied|.
    pub mean_abs: f64,
    /// 95th percentile of |estimated - applied| (nearest rank).
    pub p95_abs: f64,
    /// Largest |estimated - applied|.
    pub max_abs: f64,
}

/// The errors of cable `j`, over the rows with a fit; None without such rows.
pub fn cable_errors(data: &SessionData, j: usize) -> Option<CableErrors> {
    let applied = data.applied.as_ref()?.get(j)?;
    let mut errs: Vec<f64> = (0..data.rows())
        .filter(|&i| data.status[i].has_fit())
        .map(|i| (data.tension[j][i] - applied[i]).abs())
        .filter(|e| e.is_finite())
        .collect();
    if errs.is_empty() {
        return None;
    }
    let n = errs.len();
    let mean_abs = errs.iter().sum::<f64>() / n as f64;
    let max_abs = errs.iter().copied().fold(0.0, f64::max);
    // Nearest rank: the smallest value with at least 95 % of the values at or below it.
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1;
    let (_, p95, _) = errs.select_nth_unstable_by(rank, f64::total_cmp);
    Some(CableErrors {
        rows: n,
        mean_abs,
        p95_abs: *p95,
        max_abs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(est: &[f64], applied: &[f64]) -> SessionData {
        SessionData {
            t: (0..est.len()).map(|i| i as f64).collect(),
            tension: vec![est.to_vec()],
            applied: Some(vec![applied.to_vec()]),
            status: vec![Status::Converged; est.len()],
            ..SessionData::default()
        }
    }

    #[test]
    fn errors_are_mean_nearest_rank_p95_and_max_of_absolute_errors() {
        // Errors 1..=20 (alternating sign): mean 10.5, p95 = 19 (rank 19 of 20), max 20.
        let applied = vec![0.0; 20];
        let est: Vec<f64> = (1..=20)
            .map(|k| if k % 2 == 0 { k as f64 } else { -(k as f64) })
            .collect();
        let e = cable_errors(&data(&est, &applied), 0).unwrap();
        assert_eq!(e.rows, 20);
        assert!((e.mean_abs - 10.5).abs() < 1e-12);
        assert_eq!(e.p95_abs, 19.0);
        assert_eq!(e.max_abs, 20.0);
    }

    #[test]
    fn rows_without_a_fit_or_applied_tension_are_left_out() {
        let mut d = data(&[1.0, 5.0, f64::NAN], &[1.5, f64::NAN, 0.0]);
        d.status[2] = Status::Failed;
        let e = cable_errors(&d, 0).unwrap();
        assert_eq!((e.rows, e.max_abs), (1, 0.5));
        d.status[0] = Status::Failed;
        assert_eq!(cable_errors(&d, 0), None);
    }
}
