//! The live-stream line protocol: parsing of both line formats, what is ignored and what is an
//! error, framing with the 4 KiB cap, counts to mm, taring; never a panic on arbitrary bytes.

use crate::support::rng::Rng;
use cablescope::estimate::{Estimator, EstimatorOptions};
use cablescope::model::{Profile, Robot};
use cablescope::session::{Tare, TareKind, Units};
use cablescope::stream::protocol::{
    Frame, LineError, LineFramer, MAX_LINE, Parsed, Sample, parse_line,
};

fn sample(line: &str, channels: usize) -> Sample {
    match parse_line(line.as_bytes(), channels) {
        Ok(Parsed::Sample(s)) => s,
        other => panic!("{line:?}: {other:?}"),
    }
}

fn error(line: &[u8], channels: usize) -> LineError {
    match parse_line(line, channels) {
        Err(e) => e,
        other => panic!("{line:?} should be an error, got {other:?}"),
    }
}

#[test]
fn plain_numbers_with_any_separator() {
    for line in [
        "9.17,-4.48,-4.34",
        "9.17;-4.48;-4.34\r",
        "9.17\t-4.48\t-4.34",
        "9.17 -4.48 -4.34",
        "  9.17, -4.48,  -4.34  ",
    ] {
        let s = sample(line, 3);
        assert_eq!(s.values, vec![9.17, -4.48, -4.34], "{line:?}");
        assert_eq!(s.device_time, None);
    }
}

#[test]
fn key_value_pairs_in_any_order_with_device_time() {
    let s = sample("t=12.345 d2=-4.48 d1=9.17 d3=-4.34", 3);
    assert_eq!(s.values, vec![9.17, -4.48, -4.34]);
    assert_eq!(s.device_time, Some(12.345));
    assert_eq!(sample("d1=1,d2=2,d3=3", 3).values, vec![1.0, 2.0, 3.0]);
}

#[test]
fn comments_headers_and_empty_lines_are_ignored() {
    for line in ["# encoder v2", "d1,d2,d3", "t d1 d2 d3", "", "\r", "   "] {
        assert_eq!(
            parse_line(line.as_bytes(), 3),
            Ok(Parsed::Ignored),
            "{line:?}"
        );
    }
}

#[test]
fn bad_lines_name_their_problem() {
    assert_eq!(
        error(b"9.17,-4.48", 3),
        LineError::FieldCount {
            expected: 3,
            got: 2,
            names: "d1..d3".into()
        }
    );
    assert!(matches!(
        error(b"1,x2,3", 3),
        LineError::NotANumber { field: 2, .. }
    ));
    assert!(matches!(
        error(b"1,NaN,3", 3),
        LineError::NotFinite { field: 2, .. }
    ));
    assert!(matches!(
        error(b"inf,1,3", 3),
        LineError::NotFinite { field: 1, .. }
    ));
    assert!(matches!(
        error(b"nan,nan,nan", 3),
        LineError::NotFinite { .. }
    ));
    assert_eq!(error(b"1,\xff,3", 3), LineError::NotUtf8);
    assert_eq!(
        error(b"d1=1 d2=2 d4=3", 3),
        LineError::UnknownKey("d4".into(), "d1..d3".into())
    );
    assert_eq!(
        error(b"d1=1 d1=2 d3=3", 3),
        LineError::DuplicateKey("d1".into())
    );
    assert_eq!(error(b"d1=1 2 3", 3), LineError::Mixed);
    assert_eq!(
        error(b"d1=1 d3=3", 3),
        LineError::Missing("d2".into(), "d1..d3".into())
    );
}

#[test]
fn an_over_long_line_is_one_error_and_the_next_line_is_clean() {
    let mut framer = LineFramer::new();
    let mut frames = Vec::new();
    let mut data = vec![b'1'; 3 * MAX_LINE];
    data.extend_from_slice(b"\n1,2,3\n");
    // In small chunks, as a serial port delivers them.
    for chunk in data.chunks(100) {
        framer.feed(chunk, |f| frames.push(f));
        assert!(framer.pending() <= MAX_LINE);
    }
    assert_eq!(frames.len(), 2, "{:?}", frames.len());
    assert!(
        matches!(&frames[0], Frame::TooLong { start, length } if start.len() <= 200 && *length > MAX_LINE)
    );
    assert_eq!(frames[1], Frame::Line(b"1,2,3".to_vec()));
    // A line of exactly the cap is still a line.
    let mut exact = vec![b' '; MAX_LINE];
    exact.push(b'\n');
    let mut got = Vec::new();
    framer.feed(&exact, |f| got.push(f));
    assert!(matches!(&got[..], [Frame::Line(l)] if l.len() == MAX_LINE));
}

#[test]
fn a_reset_drops_the_partial_line() {
    let mut framer = LineFramer::new();
    let mut frames = Vec::new();
    framer.feed(b"1.0,2.0", |f| frames.push(f));
    framer.reset();
    framer.feed(b"3,4,5\n", |f| frames.push(f));
    assert_eq!(frames, vec![Frame::Line(b"3,4,5".to_vec())]);
}

#[test]
fn counts_become_mm_with_the_encoders_sign() {
    let mut profile = Profile::default_builtin();
    profile.sensing[0].counts_per_mm = Some(200.0);
    profile.sensing[1].counts_per_mm = Some(-400.0);
    let units = Units::for_profile(&profile);
    assert!(units.any_counts());
    assert_eq!(
        units.to_mm(&[1834.0, 1792.0, -4.34]),
        vec![9.17, -4.48, -4.34]
    );
    assert_eq!(
        units.from_mm(&[9.17, -4.48, -4.34]),
        vec![1834.0, 1792.0, -4.34]
    );
}

#[test]
fn tare_unloaded_adds_back_the_models_zero_tension_displacement() {
    let robot = Robot::from_profile(&Profile::default_builtin());
    let estimator = Estimator::new(robot, EstimatorOptions::default()).unwrap();
    let rest_mm: Vec<f64> = estimator.rest().eval.sensing_mm();
    // docs/model.md: single-3 hanging unloaded reads delta(0) = (-1.0497, 0.5309, 0.5309) mm.
    assert!((rest_mm[0] + 1.0497).abs() < 1e-3 && (rest_mm[1] - 0.5309).abs() < 1e-3);
    let tared = [0.3, 0.1, -0.2];
    let unloaded = Tare::new(TareKind::Unloaded, &tared, &rest_mm);
    let at_tare = unloaded.apply(&tared);
    for (a, b) in at_tare.iter().zip(&rest_mm) {
        assert!((a - b).abs() < 1e-12);
    }
    let straight = Tare::new(TareKind::Straight, &tared, &rest_mm);
    assert_eq!(straight.apply(&[1.3, 0.1, -0.2]), vec![1.0, 0.0, 0.0]);
    assert!(
        unloaded
            .note()
            .starts_with("tare unloaded: reading 0.300000;")
    );
}

#[test]
fn arbitrary_bytes_never_panic_and_memory_stays_bounded() {
    let mut rng = Rng::raw(0x13_B17E);
    for _ in 0..256 {
        let chunks: Vec<Vec<u8>> = (0..rng.below(12))
            .map(|_| {
                let n = rng.below(3000);
                rng.bytes(n)
            })
            .collect();
        let channels = rng.within(1, 8);
        let mut framer = LineFramer::new();
        for chunk in &chunks {
            framer.feed(chunk, |frame| {
                if let Frame::Line(bytes) = frame {
                    assert!(bytes.len() <= MAX_LINE);
                    let _ = parse_line(&bytes, channels);
                }
            });
            assert!(framer.pending() <= MAX_LINE, "{chunks:?}");
        }
    }
}

#[test]
fn well_formed_lines_parse_back_exactly() {
    let mut rng = Rng::raw(0x13_F00D);
    for _ in 0..256 {
        let values: Vec<f64> = (0..rng.within(1, 8))
            .map(|_| rng.range(-50.0, 50.0))
            .collect();
        let text: Vec<String> = values.iter().map(|v| v.to_string()).collect();
        let plain = sample(&text.join(","), values.len());
        assert_eq!(&plain.values, &values);
        let keyed: Vec<String> = text
            .iter()
            .enumerate()
            .map(|(j, v)| format!("d{}={v}", j + 1))
            .collect();
        assert_eq!(&sample(&keyed.join(" "), values.len()).values, &values);
    }
}

/// `src/stream/formats.rs`, unit by unit.
mod formats {
    use cablescope::stream::formats::*;
    use cablescope::stream::protocol::{LineError, LineLayout, Parsed};

    fn one(format: DeviceFormat, line: &str) -> Result<Parsed, LineError> {
        format.parse_line(line.as_bytes(), &LineLayout::sensing(1))
    }

    fn value(p: Result<Parsed, LineError>) -> f64 {
        match p {
            Ok(Parsed::Sample(s)) => s.values[0],
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn gauges_lines_give_their_reading_or_say_what_the_device_said() {
        assert_eq!(value(one(DeviceFormat::Mitutoyo, "01A+0000.123\r")), 0.123);
        assert_eq!(value(one(DeviceFormat::Mitutoyo, "02A-0012.500")), -12.5);
        let e = one(DeviceFormat::Mitutoyo, "01B+0000.000").unwrap_err();
        assert_eq!(
            e.to_string(),
            "device error: Mitutoyo status B in 01B+0000.000"
        );
        assert!(matches!(
            one(DeviceFormat::Mitutoyo, "+0000.1"),
            Err(LineError::NotANumber { .. })
        ));
        assert!(matches!(
            one(DeviceFormat::Mitutoyo, "01Anan"),
            Err(LineError::NotFinite { .. }) | Err(LineError::NotANumber { .. })
        ));
        assert_eq!(value(one(DeviceFormat::Sylvac, "+12.345")), 12.345);
        assert_eq!(value(one(DeviceFormat::Sylvac, "-0.005 mm")), -0.005);
        assert!((value(one(DeviceFormat::Sylvac, "+0.5000 in")) - 12.7).abs() < 1e-12);
        assert_eq!(
            one(DeviceFormat::Sylvac, "ERR3").unwrap_err(),
            LineError::Device("Sylvac ERR3".into())
        );
        assert_eq!(one(DeviceFormat::Sylvac, "  ").unwrap(), Parsed::Ignored);
    }

    #[test]
    fn plotter_pairs_are_the_channels_by_name() {
        let layout = LineLayout::sensing(3);
        let p = DeviceFormat::Plotter
            .parse_line(b"d1:9.17\td2:-4.48,d3:-4.34", &layout)
            .unwrap();
        let Parsed::Sample(s) = p else { panic!() };
        assert_eq!(s.values, [9.17, -4.48, -4.34]);
        let e = DeviceFormat::Plotter
            .parse_line(b"enc1:9.17 d2:1 d3:2", &layout)
            .unwrap_err();
        assert!(matches!(e, LineError::UnknownKey(..)), "{e}");
    }

    #[test]
    fn a_gauge_format_on_a_port_of_several_channels_is_a_count_error() {
        let e = DeviceFormat::Sylvac
            .parse_line(b"+1.0", &LineLayout::sensing(3))
            .unwrap_err();
        assert!(e.to_string().starts_with("expected 3 values"), "{e}");
        assert_eq!(
            DeviceFormat::parse("Mitutoyo").unwrap(),
            DeviceFormat::Mitutoyo
        );
        assert!(
            DeviceFormat::parse("rs232")
                .unwrap_err()
                .to_string()
                .contains("known: csv")
        );
    }
}

/// `src/stream/protocol.rs`, unit by unit.
mod protocol {
    use cablescope::stream::protocol::*;

    fn lines(framer: &mut LineFramer, data: &[u8]) -> Vec<Frame> {
        let mut v = Vec::new();
        framer.feed(data, |f| v.push(f));
        v
    }

    #[test]
    fn framer_joins_chunks_and_caps_long_lines() {
        let mut f = LineFramer::new();
        assert!(lines(&mut f, b"1,2").is_empty());
        assert_eq!(
            lines(&mut f, b",3\r\n4"),
            vec![Frame::Line(b"1,2,3".to_vec())]
        );
        let long = vec![b'x'; MAX_LINE + 10];
        let got = lines(&mut f, &long);
        assert!(matches!(&got[..], [Frame::TooLong { length, .. }] if *length > MAX_LINE));
        assert!(f.pending() == 0);
        assert!(lines(&mut f, &long).is_empty(), "reported once");
        assert_eq!(lines(&mut f, b"xx\n5\n"), vec![Frame::Line(b"5".to_vec())]);
    }
}
