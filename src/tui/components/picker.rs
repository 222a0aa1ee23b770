//! A list to choose one item from (profiles, slack cables), and the slack-cable choices.

use super::super::keys::KeyHint;
use crate::estimate::SlackChoice;
use crate::model::Robot;

/// The items with their labels, and the highlighted one.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker<T> {
    pub title: String,
    pub items: Vec<(String, T)>,
    pub selected: usize,
}

impl<T: PartialEq> Picker<T> {
    /// The picker with `current` highlighted (the first item when it is not among them).
    pub fn new(title: impl Into<String>, items: Vec<(String, T)>, current: &T) -> Picker<T> {
        let selected = items.iter().position(|(_, t)| t == current).unwrap_or(0);
        Picker {
            title: title.into(),
            items,
            selected,
        }
    }
}

impl<T> Picker<T> {
    pub fn up(&mut self) {
        self.selected = self.selected.saturating_sub(1);
    }

    pub fn down(&mut self) {
        if self.selected + 1 < self.items.len() {
            self.selected += 1;
        }
    }

    pub fn current(&self) -> Option<&T> {
        self.items.get(self.selected).map(|(_, t)| t)
    }

    pub fn labels(&self) -> impl Iterator<Item = &str> {
        self.items.iter().map(|(l, _)| l.as_str())
    }
}

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("↑/↓", "choose"),
    KeyHint::new("Enter", "select"),
    KeyHint::new("Esc", "cancel"),
];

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slack_labels_are_one_based() {
        assert_eq!(slack_label(&SlackChoice::Auto), "automatic");
        assert_eq!(slack_label(&SlackChoice::Fixed(vec![1])), "cable 2");
        assert_eq!(
            slack_label(&SlackChoice::Fixed(vec![1, 4])),
            "cables 2 and 5"
        );
    }
}
