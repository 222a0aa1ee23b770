//! Profiles from files in the app (issue 26): `p` lists the profiles folder's files, the
//! built-in profiles and a path to type; a typed path loads that file, and a file that is no
//! usable profile is refused in one line while the profile in use stays.

use crate::support::{TempDir, app_with, press, screen, type_text};
use cablescope::model::Profile;
use cablescope::tui::mode::Mode;
use cablescope::tui::{App, AppOptions, ProfileSource};
use crossterm::event::KeyCode;
use std::path::Path;

/// The app on single-3 with `profiles` as its profiles folder, at the commands.
fn app_in(dir: &Path, profiles: &Path) -> App {
    let options = AppOptions {
        log_dir: dir.join("logs"),
        profiles_dir: profiles.to_path_buf(),
        ..AppOptions::default()
    };
    let mut app = app_with("single-3", options);
    press(&mut app, KeyCode::Esc);
    app
}

/// `p`, then the last item: the path prompt.
fn open_path_prompt(app: &mut App) {
    press(app, KeyCode::Char('p'));
    let Mode::Profiles(picker) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    let last = picker.labels().last().unwrap().to_string();
    assert_eq!(last, "another file: type its path...");
    for _ in 0..picker.items.len() {
        press(app, KeyCode::Down);
    }
    press(app, KeyCode::Enter);
    assert!(
        matches!(app.mode(), Mode::ProfilePath(_)),
        "{:?}",
        app.mode()
    );
}

#[test]
fn p_lists_the_folder_s_files_and_loads_a_typed_path() {
    let dir = TempDir::new("profiles-typed");
    let folder = dir.path().join("profiles");
    std::fs::create_dir_all(&folder).unwrap();
    let four = Profile::builtin("single-4").unwrap().to_toml_string();
    std::fs::write(folder.join("bench.toml"), &four).unwrap();
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let two_6 = Profile::builtin("two-6").unwrap().to_toml_string();
    let typed = elsewhere.join("rig-b.toml");
    std::fs::write(&typed, &two_6).unwrap();

    let mut app = app_in(dir.path(), &folder);
    press(&mut app, KeyCode::Char('p'));
    let Mode::Profiles(picker) = app.mode() else {
        panic!("{:?}", app.mode());
    };
    let labels: Vec<&str> = picker.labels().collect();
    assert!(labels[0].ends_with("bench.toml"), "{labels:?}");
    assert!(labels.contains(&"built-in two-6"), "{labels:?}");
    press(&mut app, KeyCode::Esc);

    open_path_prompt(&mut app);
    for (w, h) in [(80, 24), (120, 40)] {
        let text = screen(&app, w, h);
        assert!(text.contains("Load a profile file"), "{text}");
    }
    type_text(&mut app, &typed.display().to_string());
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.mode(), &Mode::Normal);
    assert_eq!(app.profile().name, "two-6");
    assert_eq!(app.profile_source(), &ProfileSource::File(typed.clone()));
    assert!(app.message().unwrap().text.contains("rig-b.toml"));
}

#[test]
fn a_broken_or_missing_file_is_refused_in_one_line_and_the_profile_stays() {
    let dir = TempDir::new("profiles-refused");
    let broken = dir.path().join("broken.toml");
    let good = Profile::builtin("single-4").unwrap().to_toml_string();
    std::fs::write(
        &broken,
        good.replace("spacing_mm = 30.0", "spacing_mm = \"thirty\""),
    )
    .unwrap();
    let mut app = app_in(dir.path(), &dir.path().join("none"));
    open_path_prompt(&mut app);
    for (path, says) in [
        (broken.display().to_string(), "spacing_mm"),
        (
            dir.path().join("gone.toml").display().to_string(),
            "no such file",
        ),
        (String::new(), "type the path"),
    ] {
        app.on_key(crossterm::event::KeyEvent::new(
            KeyCode::Char('u'),
            crossterm::event::KeyModifiers::CONTROL,
        ));
        type_text(&mut app, &path);
        press(&mut app, KeyCode::Enter);
        let Mode::ProfilePath(prompt) = app.mode() else {
            panic!("{path}: {:?}", app.mode());
        };
        let error = prompt.error.clone().expect("a refusal");
        assert!(error.contains(says), "{error}");
        assert!(!error.contains('\n'), "one line: {error}");
        assert_eq!(app.profile().name, "single-3");
        let text = screen(&app, 80, 24);
        let first: String = error.chars().take(30).collect();
        assert!(text.contains(&first), "{text}");
    }
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode(), &Mode::Normal);
    assert_eq!(app.profile().name, "single-3");
}
