//! The slack choices: one slack cable per segment, driven cables (`--driven`) and a fixed choice,
//! with the message for each wrong list.

use cablescope::estimate::slack::*;
use cablescope::model::Profile;
use cablescope::model::Robot;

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
fn driven_cables_hold_every_other_and_leave_one_per_segment() {
    let two = robot("two-6");
    let c = check_driven(&two, &[1, 5]).unwrap();
    assert_eq!(c.slack, vec![0, 3]);
    assert_eq!(c.held, vec![0, 2, 3, 4]);
    let message = |d: &[usize]| check_driven(&two, d).unwrap_err().to_string();
    assert_eq!(
        message(&[0, 1, 2]),
        "driven cables: every cable of segment 1 (cables 1, 2, 3) is driven: hold one of \
         them at zero (an equal pull on all of a segment's cables only compresses the core)"
    );
    assert_eq!(
        message(&[6]),
        "driven cables: cable 7 does not exist (the robot has 6 actuating cables)"
    );
    assert_eq!(message(&[1, 1]), "driven cables: cable 2 is named twice");
    assert_eq!(
        message(&[]),
        "driven cables: name at least one driven cable"
    );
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
