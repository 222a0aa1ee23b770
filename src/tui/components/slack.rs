//! The slack picker (`a`): automatic, or one slack cable per segment of the robot, in the
//! list of [`Picker`]; and how a slack choice is named.

use super::picker::Picker;
use crate::estimate::SlackChoice;
use crate::model::Robot;

/// The picker of `a`: automatic, or one slack cable per segment of `robot` (every
/// combination), with `current` highlighted.
pub fn slack_picker(robot: &Robot, current: &SlackChoice) -> Picker<SlackChoice> {
    let mut combos: Vec<Vec<usize>> = vec![Vec::new()];
    for segment in &robot.segments {
        combos = combos
            .iter()
            .flat_map(|c| {
                segment.iter().map(move |&j| {
                    let mut next = c.clone();
                    next.push(j);
                    next
                })
            })
            .collect();
    }
    let items: Vec<(String, SlackChoice)> = std::iter::once(SlackChoice::Auto)
        .chain(combos.into_iter().map(SlackChoice::Fixed))
        .map(|c| (slack_label(&c), c))
        .collect();
    Picker::new("Slack cables", items, current)
}

/// `automatic`, or the 1-based cable numbers: `cable 2`, `cables 2 and 5`, `driven 2 and 6`.
pub fn slack_label(choice: &SlackChoice) -> String {
    let cables = |v: &[usize]| {
        let numbers: Vec<String> = v.iter().map(|j| (j + 1).to_string()).collect();
        match numbers.as_slice() {
            [one] => format!("cable {one}"),
            _ => format!("cables {}", numbers.join(" and ")),
        }
    };
    match choice {
        SlackChoice::Auto => "automatic".to_string(),
        SlackChoice::Fixed(v) => cables(v),
        SlackChoice::Driven(v) => format!("driven: {}", cables(v)),
    }
}
