//! The slack cable of each segment: the choices there are, an operator's fixed choice, and
//! when tracking must search all choices again.
//!
//! The rule for tracking (MODEL.md, "Tracking a stream"): a stream's next sample is first
//! fitted with the previous slack choice, from the previous estimate. That fit is kept unless
//! - a cable `c` held at zero (the slack cable, or a free cable the active set pinned at zero)
//!   would pull: with `s_c` its sensitivity column and `s~_c = s_c - S (S^T W S)^-1 S^T W s_c`
//!   the part of it the free cables cannot produce, raising `T_c` lowers `chi2` by
//!   `g_c = (s~_c^T W r)^2 / (s~_c^T W s~_c)` when `s~_c^T W r > 0`. When `max_c g_c` exceeds
//!   10.83 (the 0.999 quantile of chi-square with one degree of freedom), another choice fits
//!   better; or
//! - the fit test fails (`dof >= 1` and `p < 1e-3`): the previous choice no longer explains the
//!   readings.
//!
//! In either case every choice is fitted again and the best is kept. Without the projection
//! the gain is overestimated by the share the other cables absorb (on two-6 the distal cable
//! at the same angle takes about 90 % of a proximal cable's column) and the search comes an
//! order of magnitude too late.

use super::uncertainty::{Analysis, FIT_TEST_ALPHA, p_value};
use super::{EstimateError, TRACKING_GAIN_LIMIT};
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
    let mut ordered = Vec::with_capacity(robot.segments.len());
    order_fixed_into(robot, slack, &mut ordered)?;
    Ok(ordered)
}

/// [`check_fixed`] into `ordered` (replacing its contents): allocates only to say what is
/// wrong.
pub fn order_fixed_into(
    robot: &Robot,
    slack: &[usize],
    ordered: &mut Vec<usize>,
) -> Result<(), EstimateError> {
    let n = robot.actuating.len();
    if let Some(&j) = slack.iter().find(|&&j| j >= n) {
        return Err(EstimateError::Slack(format!(
            "cable {} does not exist (the robot has {n} actuating cables)",
            j + 1
        )));
    }
    ordered.clear();
    for (s, seg) in robot.segments.iter().enumerate() {
        let mut in_seg = slack.iter().copied().filter(|j| seg.contains(j));
        match (in_seg.next(), in_seg.next()) {
            (Some(j), None) => ordered.push(j),
            _ => {
                let names: Vec<String> = seg.iter().map(|j| (j + 1).to_string()).collect();
                return Err(EstimateError::Slack(format!(
                    "give exactly one slack cable for segment {} (cables {})",
                    s + 1,
                    names.join(", ")
                )));
            }
        }
    }
    Ok(())
}

/// Whether a tracked fit (its `analysis`) may be kept, for a robot with `r` actuating cables:
/// no cable held at zero promises a gain above [`TRACKING_GAIN_LIMIT`] and the fit test does
/// not fail (see the module documentation).
pub fn keeps_tracking(analysis: &mut Analysis, r: usize) -> bool {
    if fit_fails(analysis.chi2(), analysis.dof()) {
        return false;
    }
    let mut free = std::mem::take(&mut analysis.free);
    let zero = (0..r).filter(|c| !free.contains(c));
    // A NaN gain counts as too large.
    let gain = analysis.max_gain(zero);
    std::mem::swap(&mut analysis.free, &mut free);
    gain.is_finite() && gain <= TRACKING_GAIN_LIMIT
}

/// Whether the fit test fails (`dof >= 1` and `p < 1e-3`), without composing its message.
fn fit_fails(chi2: f64, dof: usize) -> bool {
    dof >= 1 && p_value(chi2, dof).is_none_or(|p| p < FIT_TEST_ALPHA)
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
