//! The slack cable of each segment and the cables held at zero: the choices there are, an
//! operator's fixed choice or driven cables, and the rules by which tracking keeps a choice.
//!
//! The rules for tracking (docs/model.md, "Tracking a stream"): a stream's next sample is first
//! fitted with the previous slack choice and the cables it held at zero, from the previous
//! estimate. Every choice is fitted again (a search) when
//! - a cable `c` at zero (held, or pinned by the bound) would pull: with `s_c` its sensitivity
//!   column and `s~_c = s_c - S (S^T W S)^-1 S^T W s_c` the part of it the free cables cannot
//!   produce, raising `T_c` lowers `chi2` by `g_c = (s~_c^T W r)^2 / (s~_c^T W s~_c)` when
//!   `s~_c^T W r > 0`. When `max_c g_c` exceeds 10.83 (the 0.999 quantile of chi-square with
//!   one degree of freedom), another choice fits better; or
//! - the fit test fails (`dof >= 1` and `p < 1e-3`) and it did not already fail at the last
//!   search: a reading that no choice explains is searched once, then tracked until its `chi2`
//!   rises by more than 10.83 above that search's, or the test passes again.
//!
//! A pulling cable whose `z^2 = T^2 / C_ii` falls below `tau` (the rule of parsimony) is pinned
//! at zero and the choice fitted again, without a search: the gap between `tau` (6.63, to stop
//! pulling) and 10.83 (to start again) keeps a cable near zero from flapping. Without the
//! projection the gain is overestimated by the share the other cables absorb (on two-6 the
//! distal cable at the same angle takes about 90 % of a proximal cable's column) and the
//! search comes an order of magnitude too late.

use super::uncertainty::{Analysis, FIT_TEST_ALPHA, p_value};
use super::{EstimateError, TRACKING_GAIN_LIMIT};
use crate::model::Robot;

/// One choice of a search: the slack cable of each segment (0-based, proximal segment first)
/// and every cable held at zero (the slack ones, those pinned by parsimony, and with
/// `--driven` every cable not driven).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Choice {
    /// The slack cable of each segment (0-based), proximal segment first.
    pub slack: Vec<usize>,
    /// Every cable held at zero (0-based): the `base` ones the choice holds first, then those
    /// pinned by parsimony.
    pub held: Vec<usize>,
    /// How many of `held` the choice itself holds (the slack cables, or every cable not
    /// driven); the rest were pinned by the rule of parsimony.
    pub base: usize,
}

impl Choice {
    /// The choice of slack cables `slack`, nothing else held.
    pub fn fixed(slack: Vec<usize>) -> Choice {
        Choice {
            held: slack.clone(),
            base: slack.len(),
            slack,
        }
    }

    /// The cables pinned by the rule of parsimony.
    pub fn pins(&self) -> &[usize] {
        &self.held[self.base.min(self.held.len())..]
    }
}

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

/// [`all_choices`] as choices of a search.
pub fn choices(robot: &Robot) -> Vec<Choice> {
    all_choices(robot).into_iter().map(Choice::fixed).collect()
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
                return Err(EstimateError::Slack(format!(
                    "give exactly one slack cable for segment {} (cables {})",
                    s + 1,
                    numbers(seg)
                )));
            }
        }
    }
    Ok(())
}

/// `1, 2, 3` of 0-based cables.
fn numbers(cables: &[usize]) -> String {
    let names: Vec<String> = cables.iter().map(|j| (j + 1).to_string()).collect();
    names.join(", ")
}

/// Checks an operator's driven cables (0-based) and gives the choice that holds every other
/// cable at zero: its slack cable per segment is the first one not driven. Refuses a cable
/// that does not exist or is named twice, no cable at all, and every cable of one segment
/// (equal extra tension on all of a segment's cables only compresses the core: one of them
/// must be held at zero).
pub fn check_driven(robot: &Robot, driven: &[usize]) -> Result<Choice, EstimateError> {
    let mut choice = Choice {
        slack: Vec::with_capacity(robot.segments.len()),
        held: Vec::with_capacity(robot.actuating.len()),
        base: 0,
    };
    driven_into(robot, driven, &mut choice.slack, &mut choice.held)?;
    choice.base = choice.held.len();
    Ok(choice)
}

/// [`check_driven`] into `slack` and `held` (replacing their contents): allocates only to say
/// what is wrong.
pub fn driven_into(
    robot: &Robot,
    driven: &[usize],
    slack: &mut Vec<usize>,
    held: &mut Vec<usize>,
) -> Result<(), EstimateError> {
    let n = robot.actuating.len();
    let refuse = |m: String| Err(EstimateError::Driven(m));
    if driven.is_empty() {
        return refuse("name at least one driven cable".into());
    }
    if let Some(&j) = driven.iter().find(|&&j| j >= n) {
        return refuse(format!(
            "cable {} does not exist (the robot has {n} actuating cables)",
            j + 1
        ));
    }
    if let Some((_, &j)) = driven
        .iter()
        .enumerate()
        .find(|(k, j)| driven[..*k].contains(j))
    {
        return refuse(format!("cable {} is named twice", j + 1));
    }
    slack.clear();
    for (s, seg) in robot.segments.iter().enumerate() {
        match seg.iter().find(|j| !driven.contains(j)) {
            Some(&j) => slack.push(j),
            None => {
                return refuse(format!(
                    "every cable of segment {} (cables {}) is driven: hold one of them at zero \
                     (an equal pull on all of a segment's cables only compresses the core)",
                    s + 1,
                    numbers(seg)
                ));
            }
        }
    }
    held.clear();
    held.extend((0..n).filter(|j| !driven.contains(j)));
    Ok(())
}

/// What tracking does with a tracked fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Keep it; `unexplained_chi2` carries on the `chi2` of the search that found no choice
    /// explaining the stream (None when the fit test passes).
    Keep {
        /// The `chi2` of the search that found no choice explaining the stream, carried on;
        /// None when the fit test passes.
        unexplained_chi2: Option<f64>,
    },
    /// Pin this pulling cable at zero (parsimony) and fit the choice again.
    Pin(usize),
    /// Fit every choice again.
    Search,
}

/// What the tracking rules know besides the fit.
#[derive(Debug, Clone, Copy)]
pub struct Rules<'a> {
    /// Whether a search may change anything (false with `--driven`).
    pub may_search: bool,
    /// The operator's slack cables, which no gain can release (empty when automatic).
    pub fixed_slack: &'a [usize],
    /// `tau` of the rule of parsimony (0: off).
    pub tau: f64,
    /// The previous estimate's [`super::Estimate::unexplained_chi2`].
    pub unexplained_chi2: Option<f64>,
    /// The robot's segments: the actuating cables of each (0-based).
    pub segments: &'a [Vec<usize>],
}

/// The tracking rules (see the module documentation) on a tracked fit with `analysis` (its
/// linearization over its free cables) and `tensions`.
pub fn verdict(analysis: &mut Analysis, tensions: &[f64], rules: &Rules) -> Verdict {
    let r = tensions.len();
    if rules.may_search {
        let mut free = std::mem::take(&mut analysis.free);
        let zero = (0..r).filter(|&c| {
            !free.contains(&c)
                && !rules.fixed_slack.contains(&c)
                && !segment_pulls_without(rules.segments, &free, c)
        });
        // A NaN gain counts as too large.
        let gain = analysis.max_gain(zero);
        std::mem::swap(&mut analysis.free, &mut free);
        if !(gain.is_finite() && gain <= TRACKING_GAIN_LIMIT) {
            return Verdict::Search;
        }
    }
    let chi2 = analysis.chi2();
    let poor = fit_fails(chi2, analysis.dof());
    let explained_before = rules
        .unexplained_chi2
        .is_some_and(|c| chi2 <= c + TRACKING_GAIN_LIMIT);
    if poor && rules.may_search && !explained_before {
        return Verdict::Search;
    }
    if rules.tau > 0.0
        && let Some((c, z2)) = analysis.weakest_pulling(tensions)
        && z2 < rules.tau
    {
        return Verdict::Pin(c);
    }
    Verdict::Keep {
        unexplained_chi2: if poor && rules.may_search {
            rules.unexplained_chi2
        } else {
            None
        },
    }
}

/// Whether `c` is held at zero while every other cable of its segment pulls (is in `free`):
/// then its column is what those cables produce together (an equal pull on all of a
/// segment's cables only compresses the core), raising it alone is no choice of a search, and
/// its gain is skipped (docs/model.md, "Tracking a stream"). The model's compression leaves
/// `1e-9`-`1e-8` of such a column's weight outside the others' span, which at 0.02 mm of
/// noise is a gain of tens on every reading the model cannot explain: tested by the segment,
/// not by that share.
fn segment_pulls_without(segments: &[Vec<usize>], free: &[usize], c: usize) -> bool {
    segments
        .iter()
        .find(|seg| seg.contains(&c))
        .is_some_and(|seg| seg.iter().all(|j| *j == c || free.contains(j)))
}

/// Whether the fit test fails (`dof >= 1` and `p < 1e-3`), without composing its message.
fn fit_fails(chi2: f64, dof: usize) -> bool {
    dof >= 1 && p_value(chi2, dof).is_none_or(|p| p < FIT_TEST_ALPHA)
}
