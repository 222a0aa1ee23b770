//! The slack cable of each segment: the choices there are, an operator's fixed choice, and
//! when tracking must search all choices again.
//!
//! The rule for tracking: a stream's next sample is first fitted with the previous slack
//! choice, from the previous estimate. That fit is kept unless
//! - a cable held at zero (the slack cable, or a free cable the active set pinned at zero)
//!   would improve the fit if it pulled: to first order, raising its tension from zero lowers
//!   the sum of squared residuals by `(s_c . r)^2 / (s_c . s_c)` when `s_c . r < 0` (`s_c` the
//!   cable's sensitivity column, `r` model minus measured). When that gain exceeds
//!   `4 noise^2` (more than a parameter fitted to pure noise would gain), the bending
//!   direction has moved into another sector and another choice fits better; or
//! - the fit's RMS rose above `track_rms_factor` times the RMS of the last full search and
//!   above twice the measurement noise: the previous choice no longer explains the readings.
//!
//! In either case every choice is fitted again and the best is kept, so a wrong sector is
//! left as soon as the fit shows it, while a steady stream costs one fit per sample.

use super::fit::{Fit, sensitivities};
use super::{EstimateError, EstimatorOptions};
use crate::model::Robot;

/// Every slack choice: one cable per segment (3 for one segment of 3, 9 for two).
pub fn all_choices(robot: &Robot) -> Vec<Vec<usize>> {
    robot.segments.iter().fold(vec![Vec::new()], |acc, seg| {
        acc.iter()
            .flat_map(|prefix| {
                seg.iter().map(move |&j| {
                    let mut c = prefix.clone();
                    c.push(j);
                    c
                })
            })
            .collect()
    })
}

/// Checks an operator's choice (0-based cables): exactly one per segment.
pub fn check_fixed(robot: &Robot, slack: &[usize]) -> Result<Vec<usize>, EstimateError> {
    let n = robot.actuating.len();
    if let Some(&j) = slack.iter().find(|&&j| j >= n) {
        return Err(EstimateError::Slack(format!(
            "cable {} does not exist (the robot has {n} actuating cables)",
            j + 1
        )));
    }
    let mut ordered = Vec::with_capacity(robot.segments.len());
    for (s, seg) in robot.segments.iter().enumerate() {
        let in_seg: Vec<usize> = slack.iter().copied().filter(|j| seg.contains(j)).collect();
        if in_seg.len() != 1 {
            let names: Vec<String> = seg.iter().map(|j| (j + 1).to_string()).collect();
            return Err(EstimateError::Slack(format!(
                "give exactly one slack cable for segment {} (cables {})",
                s + 1,
                names.join(", ")
            )));
        }
        ordered.push(in_seg[0]);
    }
    Ok(ordered)
}

/// Whether a tracked fit must be replaced by a full search (see the module documentation).
pub fn needs_full_search(
    tracked: &Fit,
    measured_mm: &[f64],
    search_rms_mm: f64,
    opts: &EstimatorOptions,
) -> bool {
    let limit = (opts.track_rms_factor * search_rms_mm).max(2.0 * opts.noise_mm);
    // A NaN RMS counts as too large.
    if tracked.rms_mm.is_nan() || tracked.rms_mm > limit {
        return true;
    }
    let Some(s) = sensitivities(&tracked.equilibrium) else {
        return true;
    };
    let r: Vec<f64> = tracked
        .model_mm
        .iter()
        .zip(measured_mm)
        .map(|(m, d)| m - d)
        .collect();
    let threshold = 4.0 * opts.noise_mm * opts.noise_mm;
    (0..tracked.tensions.len())
        .filter(|&c| tracked.tensions[c] == 0.0)
        .any(|c| {
            let col: Vec<f64> = (0..s.nrows()).map(|i| s[(i, c)] * 1e3).collect();
            let sr: f64 = col.iter().zip(&r).map(|(a, b)| a * b).sum();
            let ss: f64 = col.iter().map(|a| a * a).sum();
            sr < 0.0 && ss > 0.0 && sr * sr / ss > threshold
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Profile;

    fn robot(name: &str) -> Robot {
        Robot::from_profile(&Profile::builtin(name).unwrap())
    }

    #[test]
    fn choices_per_segment() {
        assert_eq!(
            all_choices(&robot("single-3")),
            vec![vec![0], vec![1], vec![2]]
        );
        let two = all_choices(&robot("two-6"));
        assert_eq!(two.len(), 9);
        assert!(two.contains(&vec![2, 3]));
        assert!(two.iter().all(|c| c[0] < 3 && c[1] >= 3));
    }

    #[test]
    fn fixed_choice_needs_one_cable_per_segment() {
        let two = robot("two-6");
        assert_eq!(check_fixed(&two, &[4, 1]).unwrap(), vec![1, 4]);
        assert!(check_fixed(&two, &[1]).is_err());
        assert!(check_fixed(&two, &[0, 1, 4]).is_err());
        assert!(
            check_fixed(&two, &[7, 1])
                .unwrap_err()
                .to_string()
                .contains("cable 8")
        );
    }
}
