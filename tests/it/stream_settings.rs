//! The remembered settings file: where it is (XDG), saved and loaded again, and a broken file is
//! one line and never overwritten.

use crate::support::TempDir;
use cablescope::stream::formats::DeviceFormat;
use cablescope::stream::serial::{Framing, Parity};
use cablescope::stream::settings::*;
use std::ffi::OsString;
use std::path::PathBuf;

fn two_gauges() -> Settings {
    Settings {
        ports: vec![
            RememberedPort {
                channel: Some("d1".into()),
                path: "/dev/ttyUSB0".into(),
                format: DeviceFormat::Sylvac,
                baud: 4800,
                framing: Framing {
                    data_bits: 7,
                    parity: Parity::Even,
                    stop_bits: 2,
                },
            },
            RememberedPort {
                channel: Some("d2".into()),
                path: "/dev/ttyUSB1".into(),
                format: DeviceFormat::Mitutoyo,
                baud: 9600,
                framing: Framing::EIGHT_N_ONE,
            },
        ],
    }
}

#[test]
fn the_file_is_in_the_xdg_config_folder_else_in_home() {
    let p = |x: Option<&str>, h: Option<&str>| {
        settings_path_from(x.map(OsString::from), h.map(OsString::from))
    };
    assert_eq!(
        p(Some("/x"), Some("/home/u")),
        Some(PathBuf::from("/x/cablescope/settings.toml"))
    );
    // A relative XDG_CONFIG_HOME is ignored, as the XDG rules say.
    assert_eq!(
        p(Some("rel"), Some("/home/u")),
        Some(PathBuf::from("/home/u/.config/cablescope/settings.toml"))
    );
    assert_eq!(p(None, None), None);
}

#[test]
fn saved_settings_load_again_and_a_missing_file_is_none() {
    let tmp = TempDir::new("settings-round");
    // A folder not made yet: saving makes it.
    let d = tmp.path().join("config");
    let path = d.join(SETTINGS_FILE);
    assert_eq!(load(&path), Ok(None));
    save(&path, &two_gauges()).unwrap();
    assert_eq!(load(&path).unwrap(), Some(two_gauges()));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# What cablescope remembers"), "{text}");
    assert_eq!(
        two_gauges().ports[0].port_spec(),
        "d1=/dev/ttyUSB0,format=sylvac,baud=4800,bits=7,parity=even,stop=2"
    );
    // Saved again over itself, with nothing left beside it.
    let one = Settings {
        ports: two_gauges().ports[1..].to_vec(),
    };
    save(&path, &one).unwrap();
    assert_eq!(load(&path).unwrap(), Some(one));
    let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["settings.toml"]);
}

#[test]
fn a_broken_file_is_one_line_and_never_overwritten() {
    let tmp = TempDir::new("settings-broken");
    let d = tmp.path().join("config");
    let path = d.join(SETTINGS_FILE);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let good = text_of(&two_gauges()).unwrap();
    for (text, says) in [
        ("[[port]]\npath = 3\n", "line 2: "),
        ("colour = \"red\"\n", "line 1: unknown field `colour`"),
        (
            &good.replace("\"sylvac\"", "\"rs232\"")[..],
            "[[port]] 1: format = \"rs232\": must be csv, mitutoyo, sylvac or plotter",
        ),
        (
            &good.replace("baud = 9600", "baud = 7")[..],
            "[[port]] 2: baud = 7: must be from 50 to 4000000",
        ),
        (
            &good.replace("data_bits = 7", "data_bits = 9")[..],
            "[[port]] 1: data_bits = 9: must be 5, 6, 7 or 8",
        ),
        (
            &good.replace("parity = \"even\"", "parity = \"mark\"")[..],
            "parity = \"mark\": must be none, even or odd",
        ),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains(says), "{text:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        let refused = save(&path, &two_gauges()).unwrap_err();
        assert!(
            matches!(refused, SettingsError::NotOverwritten { .. }),
            "{refused}"
        );
        assert!(refused.to_string().contains("not overwritten"), "{refused}");
        assert_eq!(std::fs::read(&path).unwrap(), text.as_bytes());
    }
    std::fs::write(&path, b"\xff\xfe").unwrap();
    assert!(
        load(&path)
            .unwrap_err()
            .to_string()
            .contains("not UTF-8 text")
    );
}

#[test]
fn a_single_port_is_remembered_with_the_framing_it_was_opened_with() {
    let profile = cablescope::model::Profile::builtin("single-3").unwrap();
    let options = cablescope::stream::spec::PortOptions {
        defaults: cablescope::stream::gauges::PortDefaults {
            baud: Some(9600),
            data_bits: Some(7),
            parity: Some(Parity::Odd),
            stop_bits: Some(2),
            ..Default::default()
        },
        ..Default::default()
    };
    let source = options.source(&["/dev/ttyACM0".into()], &profile).unwrap();
    let settings = Settings::of_source(&source).unwrap();
    let port = &settings.ports[0];
    assert_eq!((port.baud, port.framing.label()), (9600, "7O2".to_string()));
    assert_eq!(port.channel, None);
    // What a port of every channel says nothing of is its format's: csv 115200 8N1.
    let plain = cablescope::stream::spec::PortOptions::default()
        .source(&["/dev/ttyACM0".into()], &profile)
        .unwrap();
    let port = &Settings::of_source(&plain).unwrap().ports[0];
    assert_eq!(
        (port.baud, port.framing.label()),
        (115_200, "8N1".to_string())
    );
}
