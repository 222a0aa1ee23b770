//! The entry fields: which characters a number field takes, a fresh field replaced by typing and
//! kept by Backspace, a carried reading pending until edited, and parse errors naming the field.

use cablescope::tui::fields::*;

#[test]
fn number_fields_take_only_number_characters() {
    let mut f = Field::new(FieldKind::Displacement(0));
    for c in "-4x.4 8q".chars() {
        f.type_char(c);
    }
    assert_eq!(f.text, "-4.48");
    let mut note = Field::new(FieldKind::Note);
    for c in "q? 1".chars() {
        note.type_char(c);
    }
    assert_eq!(note.text, "q? 1");
}

#[test]
fn a_fresh_field_is_replaced_by_typing_and_kept_by_backspace() {
    let mut f = Field::new(FieldKind::Displacement(0));
    f.text = "9.17".into();
    f.fresh = true;
    f.type_char('3');
    assert_eq!(f.text, "3");
    f.text = "9.17".into();
    f.fresh = true;
    f.backspace();
    assert_eq!(f.text, "9.1");
}

#[test]
fn a_carried_reading_is_pending_until_it_is_edited() {
    let mut f = Field::new(FieldKind::Displacement(0));
    assert!(f.pending(), "empty");
    f.type_char('9');
    assert!(!f.pending());
    // The last row's reading: replaced by the first character typed, not appended to.
    f.text = "9.17".into();
    f.carried = true;
    assert!(f.pending());
    f.type_char('8');
    assert_eq!(f.text, "8");
    assert!(!f.pending());
    // Backspace edits it into a reading of the new row; a refused character does not.
    f.text = "9.17".into();
    f.carried = true;
    f.type_char('x');
    assert!(f.pending());
    f.backspace();
    assert_eq!(f.text, "9.1");
    assert!(!f.pending());
}

#[test]
fn parsing_names_the_field() {
    let d = FieldKind::Displacement(1);
    let refused = |text: &str, kind| parse_number(text, kind).unwrap_err().to_string();
    assert_eq!(refused("1.2.3", d), "d2: '1.2.3' is not a number");
    assert_eq!(refused("", d), "d2 is empty");
    assert_eq!(refused("-", d), "d2: '-' is not a number");
    assert_eq!(parse_number("-4.48", d).unwrap(), Some(-4.48));
    let a = FieldKind::Applied(0);
    assert_eq!(parse_number("", a).unwrap(), None);
    assert_eq!(
        refused("-1", a),
        "applied T1: a cable tension cannot be negative (-1 N)"
    );
}
