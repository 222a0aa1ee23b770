//! Profile loading: every way a hand-written profile can be rejected, and the message the user
//! gets for it. Each rejection starts from the shipped `profiles/single-3.toml` and changes one
//! thing; the message must name the file and the offending key, and, where the TOML parser
//! knows a position, the right line.

use crate::support::TempDir;
use cablescope::model::{Profile, ProfileError};
use std::path::{Path, PathBuf};

/// The base every rejection test edits.
const SINGLE_3: &str = include_str!("../../profiles/single-3.toml");

/// The origin passed to `from_toml_str`; it appears nowhere in the profile text itself.
const ORIGIN: &str = "lab/bench-robot.toml";

/// `SINGLE_3` with `from` (which must occur exactly once) replaced by `to`.
fn edit(from: &str, to: &str) -> String {
    edit_text(SINGLE_3, from, to)
}

/// `text` with `from` (which must occur exactly once) replaced by `to`.
fn edit_text(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "the edit target {from:?} must occur exactly once"
    );
    text.replacen(from, to, 1)
}

/// `SINGLE_3` without the text from `start` (inclusive) up to `end` (exclusive, or to the end
/// of the file when `None`).
fn cut(start: &str, end: Option<&str>) -> String {
    let a = SINGLE_3.find(start).expect("cut start is in the profile");
    let b = end.map_or(SINGLE_3.len(), |e| {
        SINGLE_3.find(e).expect("cut end is in the profile")
    });
    assert!(a < b);
    format!("{}{}", &SINGLE_3[..a], &SINGLE_3[b..])
}

/// The 1-based number of the one line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    let hits: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(hits.len(), 1, "{needle:?} must be on exactly one line");
    hits[0]
}

/// Loads `text`, which must be rejected.
fn reject(text: &str) -> ProfileError {
    match Profile::from_toml_str(text, ORIGIN) {
        Ok(p) => panic!("the profile was accepted: {p:?}"),
        Err(e) => e,
    }
}

/// A parse-time rejection: the message names the file, mentions `key` (as the parser quotes
/// it, in backticks) and says `line N`.
fn assert_parse_error(text: &str, key: &str, line: usize) -> String {
    let err = reject(text);
    let msg = err.to_string();
    assert!(
        matches!(err, ProfileError::Parse { .. }),
        "expected a parse error, got {err:?}"
    );
    assert!(
        msg.starts_with(&format!("{ORIGIN}: ")),
        "message does not name the file: {msg}"
    );
    assert!(
        msg.contains(&format!("`{key}`")),
        "message does not name the key `{key}`: {msg}"
    );
    assert!(
        msg.contains(&format!("line {line}:")),
        "message does not say line {line}: {msg}"
    );
    msg
}

/// A check-time rejection: the error is about `key`, and the message names the file and the key.
fn assert_invalid(text: &str, key: &str) -> String {
    let err = reject(text);
    let msg = err.to_string();
    assert!(
        matches!(err, ProfileError::Invalid { .. }),
        "expected a check failure, got {err:?}"
    );
    assert_eq!(err.key(), Some(key), "wrong key in {msg}");
    assert!(
        msg.starts_with(&format!("{ORIGIN}: {key}: ")),
        "message does not name the file and the key {key}: {msg}"
    );
    msg
}

// Cable blocks of single-3 that are unique in the file (actuating radius 12.5, sensing 8.5).
const ACTUATING_2: &str = "radius_mm = 12.5\nangle_deg = 120.0\nend_disk = 8";
const ACTUATING_3: &str = "radius_mm = 12.5\nangle_deg = 240.0\nend_disk = 8";
const SENSING_1: &str = "radius_mm = 8.5\nangle_deg = 0.0\nend_disk = 8";
const SENSING_2: &str = "radius_mm = 8.5\nangle_deg = 120.0\nend_disk = 8";
const SENSING_3: &str = "radius_mm = 8.5\nangle_deg = 240.0\nend_disk = 8";

#[test]
fn the_unedited_base_loads() {
    let p = Profile::from_toml_str(SINGLE_3, ORIGIN).expect("single-3 loads");
    assert_eq!(p.name, "single-3");
    assert_eq!(p.disks.count, 8);
    assert_eq!(p.actuating.len(), 3);
    assert_eq!(p.sensing.len(), 3);
}

// ---- TOML and serde rejections ----

#[test]
fn unknown_top_level_key() {
    let text = edit(
        "name = \"single-3\"\n",
        "name = \"single-3\"\ncolour = \"red\"\n",
    );
    assert_parse_error(&text, "colour", line_of(&text, "colour"));
}

#[test]
fn unknown_key_in_disks() {
    let text = edit("count = 8\n", "count = 8\nwidth_mm = 3.0\n");
    assert_parse_error(&text, "width_mm", line_of(&text, "width_mm"));
}

#[test]
fn unknown_key_in_an_actuating_entry() {
    let text = edit(ACTUATING_2, &format!("{ACTUATING_2}\nstiffness = 1.0"));
    let msg = assert_parse_error(&text, "stiffness", line_of(&text, "stiffness"));
    // The line is the one inside the second [[actuating]] table (after the model error's
    // six lines of [measurement]).
    assert_eq!(line_of(&text, "stiffness"), 45, "{msg}");
}

#[test]
fn missing_spacing_mm() {
    let text = edit("spacing_mm = 30.0\n", "");
    // The parser places a missing field at the header of the table that lacks it.
    assert_parse_error(&text, "spacing_mm", line_of(&text, "[disks]"));
}

#[test]
fn missing_core_table() {
    let text = cut("[core]", Some("[environment]"));
    assert!(!text.contains("youngs_modulus_pa"));
    // A missing top-level table is reported at the start of the document.
    assert_parse_error(&text, "core", 1);
}

#[test]
fn wrong_type_for_spacing_mm() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = \"thirty\"");
    let err = reject(&text);
    let msg = err.to_string();
    assert!(matches!(err, ProfileError::Parse { .. }), "{err:?}");
    assert!(msg.starts_with(&format!("{ORIGIN}: ")), "{msg}");
    assert!(
        msg.contains(&format!("line {}:", line_of(&text, "spacing_mm"))),
        "{msg}"
    );
    assert!(msg.contains("\"thirty\""), "{msg}");
    assert!(msg.contains("f64"), "{msg}");
}

/// The required behaviour, which the loader does not have yet: a wrong-typed value's message
/// names its key. Today it is `lab/bench-robot.toml: line 8: invalid type: string "thirty",
/// expected f64` because `parse_message` keeps only `toml::de::Error::message()`, and for
/// serde type errors that text does not contain the key (the span covers the value only).
#[test]
fn wrong_type_message_names_the_key() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = \"thirty\"");
    let msg = reject(&text).to_string();
    assert!(
        msg.contains("line 11: disks.spacing_mm: "),
        "key not named: {msg}"
    );
    let text = edit(
        "radius_mm = 12.5\nangle_deg = 120.0",
        "radius_mm = \"big\"\nangle_deg = 120.0",
    );
    let msg = reject(&text).to_string();
    assert!(
        msg.contains("actuating[2].radius_mm: "),
        "key not named: {msg}"
    );
}

#[test]
fn broken_toml_syntax_reports_the_line() {
    let text = edit("mass_kg = 1.669e-3", "mass_kg = = 1.669e-3");
    let err = reject(&text);
    let msg = err.to_string();
    assert!(matches!(err, ProfileError::Parse { .. }), "{err:?}");
    assert!(msg.starts_with(&format!("{ORIGIN}: ")), "{msg}");
    assert_eq!(line_of(&text, "mass_kg"), 12);
    assert!(msg.contains("line 12:"), "{msg}");
}

#[test]
fn unclosed_table_header_reports_the_line() {
    let text = edit("[environment]", "[environment");
    let err = reject(&text);
    let msg = err.to_string();
    assert!(matches!(err, ProfileError::Parse { .. }), "{err:?}");
    assert!(msg.starts_with(&format!("{ORIGIN}: ")), "{msg}");
    assert!(
        msg.contains(&format!("line {}:", line_of(&text, "[environment"))),
        "{msg}"
    );
}

// ---- non-finite values ----

#[test]
fn nan_spacing_mm() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = nan");
    let msg = assert_invalid(&text, "disks.spacing_mm");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn infinite_spacing_mm() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = inf");
    let msg = assert_invalid(&text, "disks.spacing_mm");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn infinite_youngs_modulus() {
    let text = edit("youngs_modulus_pa = 2.1e11", "youngs_modulus_pa = inf");
    let msg = assert_invalid(&text, "core.youngs_modulus_pa");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn nan_youngs_modulus() {
    let text = edit("youngs_modulus_pa = 2.1e11", "youngs_modulus_pa = nan");
    let msg = assert_invalid(&text, "core.youngs_modulus_pa");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn nan_gravity_component() {
    let text = edit("[-9.81, 0.0, 0.0]", "[-9.81, nan, 0.0]");
    let msg = assert_invalid(&text, "environment.gravity_mps2");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn negative_infinite_gravity_component() {
    let text = edit("[-9.81, 0.0, 0.0]", "[-inf, 0.0, 0.0]");
    assert_invalid(&text, "environment.gravity_mps2");
}

#[test]
fn infinite_actuating_radius() {
    let text = edit(ACTUATING_2, &ACTUATING_2.replace("12.5", "inf"));
    let msg = assert_invalid(&text, "actuating[2].radius_mm");
    assert!(msg.contains("finite"), "{msg}");
}

#[test]
fn nan_sensing_radius() {
    let text = edit(SENSING_3, &SENSING_3.replace("8.5", "nan"));
    let msg = assert_invalid(&text, "sensing[3].radius_mm");
    assert!(msg.contains("finite"), "{msg}");
}

// ---- values out of range ----

#[test]
fn zero_spacing_mm() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = 0.0");
    let msg = assert_invalid(&text, "disks.spacing_mm");
    assert!(msg.contains("greater than 0"), "{msg}");
}

#[test]
fn negative_spacing_mm() {
    let text = edit("spacing_mm = 30.0", "spacing_mm = -30.0");
    let msg = assert_invalid(&text, "disks.spacing_mm");
    assert!(msg.contains("greater than 0"), "{msg}");
}

#[test]
fn zero_actuating_radius() {
    let text = edit(ACTUATING_3, &ACTUATING_3.replace("12.5", "0.0"));
    assert_invalid(&text, "actuating[3].radius_mm");
}

#[test]
fn negative_sensing_radius() {
    let text = edit(SENSING_2, &SENSING_2.replace("8.5", "-8.5"));
    assert_invalid(&text, "sensing[2].radius_mm");
}

#[test]
fn negative_disk_mass() {
    let text = edit("mass_kg = 1.669e-3", "mass_kg = -1.669e-3");
    let msg = assert_invalid(&text, "disks.mass_kg");
    assert!(msg.contains(">= 0"), "{msg}");
}

#[test]
fn zero_disk_mass_is_allowed() {
    let text = edit("mass_kg = 1.669e-3", "mass_kg = 0.0");
    let p = Profile::from_toml_str(&text, ORIGIN).expect("a massless robot is allowed");
    assert_eq!(p.disks.mass_kg, 0.0);
}

#[test]
fn zero_youngs_modulus() {
    let text = edit("youngs_modulus_pa = 2.1e11", "youngs_modulus_pa = 0.0");
    assert_invalid(&text, "core.youngs_modulus_pa");
}

#[test]
fn negative_shear_modulus() {
    let text = edit("shear_modulus_pa = 8.0e10", "shear_modulus_pa = -8.0e10");
    assert_invalid(&text, "core.shear_modulus_pa");
}

#[test]
fn zero_second_moment() {
    let text = edit("second_moment_m4 = 5.743e-14", "second_moment_m4 = 0.0");
    assert_invalid(&text, "core.second_moment_m4");
}

#[test]
fn negative_polar_moment() {
    let text = edit(
        "polar_moment_m4 = 1.149e-13",
        "polar_moment_m4 = -1.149e-13",
    );
    assert_invalid(&text, "core.polar_moment_m4");
}

#[test]
fn zero_disk_count() {
    let text = edit("count = 8", "count = 0");
    let msg = assert_invalid(&text, "disks.count");
    assert!(msg.contains("at least 1"), "{msg}");
}

#[test]
fn negative_friction_coefficient() {
    let text = edit(
        "friction_coefficient = 0.15",
        "friction_coefficient = -0.15",
    );
    assert_invalid(&text, "environment.friction_coefficient");
}

// ---- cable end disks ----

#[test]
fn actuating_cable_ending_at_disk_0() {
    let text = edit(
        ACTUATING_2,
        &ACTUATING_2.replace("end_disk = 8", "end_disk = 0"),
    );
    let msg = assert_invalid(&text, "actuating[2].end_disk");
    assert!(msg.contains("from 1 to 8 (got 0)"), "{msg}");
}

#[test]
fn actuating_cable_ending_past_the_last_disk() {
    let text = edit(
        ACTUATING_3,
        &ACTUATING_3.replace("end_disk = 8", "end_disk = 9"),
    );
    let msg = assert_invalid(&text, "actuating[3].end_disk");
    assert!(msg.contains("from 1 to 8 (got 9)"), "{msg}");
}

#[test]
fn sensing_cable_ending_at_disk_0() {
    let text = edit(
        SENSING_1,
        &SENSING_1.replace("end_disk = 8", "end_disk = 0"),
    );
    let msg = assert_invalid(&text, "sensing[1].end_disk");
    assert!(msg.contains("from 1 to 8 (got 0)"), "{msg}");
}

#[test]
fn sensing_cable_ending_past_the_last_disk() {
    let text = edit(
        SENSING_2,
        &SENSING_2.replace("end_disk = 8", "end_disk = 9"),
    );
    let msg = assert_invalid(&text, "sensing[2].end_disk");
    assert!(msg.contains("from 1 to 8 (got 9)"), "{msg}");
}

#[test]
fn cable_ends_are_checked_against_the_disk_count() {
    // With 4 disks, the shipped cables (ending at disk 8) are past the last disk.
    let text = edit("count = 8", "count = 4");
    let msg = assert_invalid(&text, "actuating[1].end_disk");
    assert!(msg.contains("from 1 to 4 (got 8)"), "{msg}");
}

// ---- cable sets ----

#[test]
fn no_sensing_cable_tables() {
    let text = cut("[[sensing]]", None);
    assert!(!text.contains("sensing]]"));
    // Without any [[sensing]] table the robot has no reading at all (no encoder, load cell or
    // tracker either): refused naming sensing, with the count it needs.
    let msg = assert_invalid(&text, "sensing");
    assert!(
        msg.contains("0 readings for 2 free tensions") && msg.contains("at least 3"),
        "{msg}"
    );
    // With encoders on all three cables and a tracker instead it is a valid robot.
    let mut with_others = text.replace(
        "[[actuating]]\n",
        "[[actuating]]\nencoder_noise_mm = 0.01\n",
    );
    with_others.push_str("\n[tracker]\nnoise_mm = 0.5\n");
    let p = Profile::from_toml_str(&with_others, ORIGIN).expect("encoders and a tracker suffice");
    assert!(p.sensing.is_empty());
    assert_eq!(p.channels().len(), 6);
}

#[test]
fn empty_sensing_cable_list() {
    let text = cut("[[sensing]]", None);
    let text = edit_text(
        &text,
        "name = \"single-3\"\n",
        "name = \"single-3\"\nsensing = []\n",
    );
    let msg = assert_invalid(&text, "sensing");
    assert!(msg.contains("0 readings for 2 free tensions"), "{msg}");
}

#[test]
fn no_actuating_cable_tables() {
    let text = cut("[[actuating]]", Some("[[sensing]]"));
    assert!(!text.contains("[[actuating]]"));
    assert_parse_error(&text, "actuating", 1);
}

#[test]
fn empty_actuating_cable_list() {
    let text = cut("[[actuating]]", Some("[[sensing]]"));
    let text = edit_text(
        &text,
        "name = \"single-3\"\n",
        "name = \"single-3\"\nactuating = []\n",
    );
    let msg = assert_invalid(&text, "actuating");
    assert!(msg.contains("at least one actuating cable"), "{msg}");
}

#[test]
fn zero_counts_per_mm() {
    let text = edit(SENSING_2, &format!("{SENSING_2}\ncounts_per_mm = 0.0"));
    let msg = assert_invalid(&text, "sensing[2].counts_per_mm");
    assert!(msg.contains("non-zero"), "{msg}");
}

#[test]
fn negative_counts_per_mm_is_allowed() {
    let text = edit(SENSING_2, &format!("{SENSING_2}\ncounts_per_mm = -40.0"));
    let p = Profile::from_toml_str(&text, ORIGIN).expect("a flipped encoder is allowed");
    assert_eq!(p.sensing[1].counts_per_mm, Some(-40.0));
    assert_eq!(p.sensing[0].counts_per_mm, None);
}

// ---- files and names ----

fn profiles_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
}

#[test]
fn from_file_on_a_missing_path_names_the_path() {
    let dir = TempDir::new("profile-loading");
    let path = dir.path().join("does-not-exist.toml");
    assert!(!path.exists());
    let err = Profile::from_file(&path).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, ProfileError::Read { .. }), "{err:?}");
    assert!(
        msg.starts_with(&format!("{}: ", path.display())),
        "message does not name the path: {msg}"
    );
}

#[test]
fn from_file_rejection_names_the_path_and_key() {
    let dir = TempDir::new("profile-loading");
    let path = dir.path().join("bad-spacing.toml");
    std::fs::write(&path, edit("spacing_mm = 30.0", "spacing_mm = -1.0")).unwrap();
    let result = Profile::from_file(&path);
    std::fs::remove_file(&path).unwrap();
    let err = result.unwrap_err();
    assert_eq!(err.key(), Some("disks.spacing_mm"));
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}: disks.spacing_mm: ", path.display())),
        "{msg}"
    );
}

#[test]
fn each_builtin_loads_from_its_file_and_equals_the_builtin() {
    for name in ["single-3", "single-4", "two-6"] {
        let path = profiles_dir().join(format!("{name}.toml"));
        let from_file =
            Profile::from_file(&path).unwrap_or_else(|e| panic!("{name} does not load: {e}"));
        let builtin = Profile::builtin(name).unwrap_or_else(|| panic!("{name} is not built in"));
        assert_eq!(from_file, builtin, "{name}");
        assert_eq!(from_file.name, name);
    }
}

#[test]
fn resolve_an_unknown_name() {
    let err = Profile::resolve("no-such-profile").unwrap_err();
    assert_eq!(
        err,
        ProfileError::UnknownName("no-such-profile".to_string())
    );
    assert!(err.to_string().contains("'no-such-profile'"), "{err}");
}

#[test]
fn resolve_a_builtin_name() {
    let (profile, _path) = Profile::resolve("single-4").expect("single-4 resolves");
    assert_eq!(Some(profile), Profile::builtin("single-4"));
}

#[test]
fn resolve_a_missing_toml_path_names_it() {
    let dir = TempDir::new("profile-loading");
    let path = dir.path().join("resolve-missing.toml");
    let spec = path.display().to_string();
    let err = Profile::resolve(&spec).unwrap_err();
    assert!(matches!(err, ProfileError::Read { .. }), "{err:?}");
    assert!(err.to_string().starts_with(&format!("{spec}: ")), "{err}");
}

/// `src/model/profile.rs`, unit by unit.
mod profile {
    use cablescope::model::profile::*;

    #[test]
    fn builtins_load_and_match_model_md() {
        for (name, _) in BUILTIN_PROFILES {
            let p = Profile::builtin(name).unwrap();
            assert_eq!(p.name, name);
            assert_eq!(p.disks.count, 8);
            assert_eq!(p.disks.spacing_mm, 30.0);
            assert_eq!(p.environment.gravity_mps2, [-9.81, 0.0, 0.0]);
            assert_eq!(p.environment.friction_coefficient, 0.15);
            assert!(p.actuating.iter().all(|c| c.radius_mm == 12.5));
            assert!(p.sensing.iter().all(|c| c.radius_mm == 8.5));
        }
        let two = Profile::builtin("two-6").unwrap();
        let ends: Vec<usize> = two.actuating.iter().map(|c| c.end_disk).collect();
        assert_eq!(ends, [4, 4, 4, 8, 8, 8]);
        assert_eq!(Profile::builtin("single-4").unwrap().sensing.len(), 4);
    }

    #[test]
    fn the_bar_full_scale_is_checked_with_its_key_named() {
        for (name, _) in BUILTIN_PROFILES {
            assert_eq!(Profile::builtin(name).unwrap().max_tension_n, Some(10.0));
        }
        let text = BUILTIN_PROFILES[0].1;
        let with =
            |value: &str| text.replace("max_tension_n = 10.0", &format!("max_tension_n = {value}"));
        let err = Profile::from_toml_str(&with("-2.0"), "mine.toml").unwrap_err();
        assert_eq!(err.key(), Some("max_tension_n"));
        assert_eq!(
            err.to_string(),
            "mine.toml: max_tension_n: must be greater than 0 (got -2)"
        );
        let err = Profile::from_toml_str(&with("1e9"), "mine.toml").unwrap_err();
        assert_eq!(err.key(), Some("max_tension_n"));
        let err = Profile::from_toml_str(&with("\"ten\""), "mine.toml").unwrap_err();
        assert!(err.to_string().contains("max_tension_n"), "{err}");
        let without = text.replace("max_tension_n = 10.0", "");
        assert_eq!(
            Profile::from_toml_str(&without, "mine.toml")
                .unwrap()
                .max_tension_n,
            None
        );
    }

    #[test]
    fn round_trips_through_toml() {
        let p = Profile::default_builtin();
        let again = Profile::from_toml_str(&p.to_toml_string(), "copy").unwrap();
        assert_eq!(p, again);
    }
}
