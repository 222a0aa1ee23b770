//! Several gauges, a port each (`--port d1=PATH,...`): the ports named once in the profile's order,
//! each port's framing, the assembler mixing near readings into one sample, an unplugged gauge, and
//! what each port says it is doing.

/// `src/stream/gauges.rs`, unit by unit.
mod gauges {
    use cablescope::model::{ChannelKind, Profile};
    use cablescope::session::Sample;
    use cablescope::stream::formats::DeviceFormat;
    use cablescope::stream::gauges::*;
    use cablescope::stream::ports::describe_all;
    use cablescope::stream::ports::{Link, PortBoard};
    use cablescope::stream::protocol::LineError;
    use cablescope::stream::serial::{Buffered, Parity};
    use cablescope::stream::source::SourceEvent;
    use std::time::Duration;
    use time::OffsetDateTime;

    fn specs(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn ports_name_every_channel_once_in_the_profiles_order() {
        let p = Profile::builtin("single-3").unwrap();
        let ports = gauge_ports(
            &specs(&[
                "d3=/dev/c",
                "d1=/dev/a,format=sylvac,baud=4800",
                "d2=/dev/b",
            ]),
            &p,
            PortDefaults {
                format: DeviceFormat::Mitutoyo,
                baud: Some(9600),
                ..PortDefaults::default()
            },
        )
        .unwrap();
        let got: Vec<(String, u32, DeviceFormat)> = ports
            .iter()
            .map(|p| (p.label(), p.baud, p.format))
            .collect();
        assert_eq!(
            got,
            [
                ("d1=/dev/a".to_string(), 4800, DeviceFormat::Sylvac),
                ("d2=/dev/b".to_string(), 9600, DeviceFormat::Mitutoyo),
                ("d3=/dev/c".to_string(), 9600, DeviceFormat::Mitutoyo),
            ]
        );
        let err = |v: &[&str]| {
            gauge_ports(&specs(v), &p, PortDefaults::default())
                .unwrap_err()
                .to_string()
        };
        assert!(err(&["d1=/dev/a", "d2=/dev/b"]).starts_with("no port for d3"));
        assert!(err(&["d1=/dev/a", "d1=/dev/b", "d3=/dev/c"]).contains("has a port already"));
        assert!(err(&["d1=/dev/a", "d2=/dev/a", "d3=/dev/c"]).contains("is the port of d1"));
        assert!(err(&["d4=/dev/a"]).contains("d4 is not a reading of the profile single-3"));
        assert!(err(&["/dev/a", "/dev/b"]).contains("give each its channel"));
        assert!(err(&["d1=/dev/a,flow=rts"]).contains("'flow=rts' is not format=F, baud=N, bits="));
        assert!(err(&["d1=/dev/a,baud=7"]).contains("--baud must be"));
    }

    #[test]
    fn each_port_has_its_framing_from_its_own_keys_the_defaults_or_its_format() {
        let p = Profile::builtin("single-3").unwrap();
        let ports = gauge_ports(
            &specs(&[
                "d1=/dev/a,format=sylvac",
                "d2=/dev/b,format=mitutoyo",
                "d3=/dev/c,format=sylvac,baud=9600,bits=8,parity=none,stop=1,poll=100,request=dtr",
            ]),
            &p,
            PortDefaults::default(),
        )
        .unwrap();
        let got: Vec<(u32, String, bool)> = ports
            .iter()
            .map(|p| (p.baud, p.framing.label(), p.by_dtr))
            .collect();
        assert_eq!(
            got,
            [
                (4800, "7E2".to_string(), false),
                (9600, "8N1".to_string(), false),
                (9600, "8N1".to_string(), true),
            ]
        );
        // What reaches the port-opening code: the framing, and DTR as the request.
        let link = ports[2].link();
        assert_eq!(link.framing, ports[2].framing);
        assert_eq!(
            link.poll.map(|p| p.request),
            Some(cablescope::stream::serial::Request::DtrPulse)
        );
        assert_eq!(ports[0].link().buffered, Buffered::Discard);
        // The command line's defaults come before the format's, a port's own before both.
        let defaults = PortDefaults {
            format: DeviceFormat::Sylvac,
            data_bits: Some(8),
            parity: Some(Parity::Odd),
            ..PortDefaults::default()
        };
        let ports = gauge_ports(
            &specs(&["d1=/dev/a", "d2=/dev/b,parity=E", "d3=/dev/c,stop=1"]),
            &p,
            defaults,
        )
        .unwrap();
        let labels: Vec<String> = ports.iter().map(|p| p.framing.label()).collect();
        assert_eq!(labels, ["8O2", "8E2", "8O1"]);
        let err = |v: &str| {
            gauge_ports(&specs(&[v, "d2=/b", "d3=/c"]), &p, PortDefaults::default())
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("d1=/a,bits=9"),
            "--port d1=/a,bits=9: bits=9: data bits must be 5, 6, 7 or 8"
        );
        assert!(
            err("d1=/a,parity=mark").ends_with("parity=mark: parity must be none, even or odd")
        );
        assert!(err("d1=/a,stop=1.5").ends_with("stop=1.5: stop bits must be 1 or 2"));
        assert!(err("d1=/a,request=rts").ends_with("request=rts: request must be dtr or line"));
        for no_dtr in [
            "d1=/a,format=sylvac,request=dtr",
            "d1=/a,format=mitutoyo,poll=50,request=dtr",
        ] {
            assert!(
                err(no_dtr).contains("give it with format=sylvac and poll=MS"),
                "{no_dtr}"
            );
        }
    }

    /// Gauge `k`'s reading `value` received at `ms` after the epoch, through the assembler.
    fn read(a: &mut Assembler, k: usize, ms: i64, value: f64) -> Vec<SourceEvent> {
        let mut out = Vec::new();
        let event = SourceEvent::Sample {
            received: OffsetDateTime::UNIX_EPOCH + time::Duration::milliseconds(ms),
            line_no: 1,
            sample: Sample::of_line(None, vec![value]),
            applied_n: None,
        };
        a.take(k, event, &mut out);
        out
    }

    fn values(events: &[SourceEvent]) -> Vec<String> {
        events
            .iter()
            .map(|e| match e {
                SourceEvent::Sample { sample, .. } => format!("{:?}", sample.values),
                SourceEvent::BadLine { error, .. } => error.to_string(),
                SourceEvent::Disconnected(why) => format!("out: {why}"),
                other => format!("{other:?}"),
            })
            .collect()
    }

    fn three_gauges() -> Vec<GaugePort> {
        let p = Profile::builtin("single-3").unwrap();
        gauge_ports(
            &specs(&["d1=a", "d2=b", "d3=c"]),
            &p,
            PortDefaults::default(),
        )
        .unwrap()
    }

    #[test]
    fn readings_far_apart_are_refused_and_near_ones_make_a_sample() {
        let ports = three_gauges();
        let board = PortBoard::default();
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board);
        assert!(read(&mut a, 0, 0, 0.0).is_empty());
        assert!(read(&mut a, 1, 20, 20.0).is_empty());
        let made = read(&mut a, 2, 10, 10.0);
        assert_eq!(values(&made), ["[0.0, 20.0, 10.0]"]);
        let SourceEvent::Sample { sample, .. } = &made[0] else {
            unreachable!()
        };
        let ms: Vec<i128> = sample
            .received_each
            .iter()
            .map(|t| (t.unwrap() - OffsetDateTime::UNIX_EPOCH).whole_milliseconds())
            .collect();
        assert_eq!(ms, [0, 20, 10]);
        // Nothing new since from d2, d3: no second sample of the same readings.
        assert!(read(&mut a, 0, 1000, 1.0).is_empty());
        assert!(read(&mut a, 2, 1100, 3.0).is_empty());
        assert_eq!(
            values(&read(&mut a, 1, 1300, 2.0)),
            [
                "readings 300 ms apart (d1 to d2), more than --max-skew-ms 100: not mixed into one sample"
            ]
        );
        assert_eq!(a.samples, 2);
    }

    #[test]
    fn an_unplugged_gauge_is_missing_from_the_samples_of_the_others_until_it_reads_again() {
        let ports = three_gauges();
        let board = board_of(&ports);
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board.clone());
        for k in 0..3 {
            read(&mut a, k, 0, k as f64);
        }
        // d1 and d3 read, then d2 goes: the sample waiting for it is made without it.
        assert!(read(&mut a, 0, 100, 1.5).is_empty());
        assert!(read(&mut a, 2, 101, 3.5).is_empty());
        let mut out = Vec::new();
        a.take(1, SourceEvent::Disconnected("b: gone".into()), &mut out);
        assert_eq!(values(&out), ["out: d2: b: gone", "[1.5, NaN, 3.5]"]);
        assert!(describe_all(&board.states()).contains("d2 OUT since"));
        // While it is out every pair of the others is a sample; reconnected, still out.
        assert!(read(&mut a, 0, 120, 1.6).is_empty());
        assert_eq!(values(&read(&mut a, 2, 121, 3.6)), ["[1.6, NaN, 3.6]"]);
        out.clear();
        a.take(1, SourceEvent::Connected("b".into()), &mut out);
        assert!(board.states()[1].describe().ends_with("reconnected"));
        assert!(read(&mut a, 0, 140, 1.7).is_empty());
        let SourceEvent::Sample { sample, .. } = &read(&mut a, 2, 141, 3.7)[0] else {
            panic!()
        };
        assert_eq!(sample.missing(), [1]);
        assert_eq!(sample.received_each[1], None);
        // Its first reading makes it live: the samples wait for it again.
        assert!(read(&mut a, 1, 150, 2.8).is_empty());
        assert_eq!(board.states()[1].link, Link::Live);
        assert!(read(&mut a, 0, 160, 1.8).is_empty());
        assert_eq!(values(&read(&mut a, 2, 161, 3.8)), ["[1.8, 2.8, 3.8]"]);
    }

    #[test]
    fn a_gauge_heard_from_for_longer_than_the_timeout_is_silent_until_it_reads_again() {
        let ports = three_gauges();
        let board = board_of(&ports);
        let mut a = Assembler::new(&ports, Duration::from_millis(100), board.clone());
        assert_eq!(
            silence_after(Duration::from_millis(100)),
            Duration::from_secs(1)
        );
        assert_eq!(
            silence_after(Duration::from_millis(500)),
            Duration::from_secs(5)
        );
        let mut out = Vec::new();
        for k in 0..3 {
            a.take(k, SourceEvent::Connected(format!("g{k}")), &mut out);
        }
        let start = std::time::Instant::now();
        a.watch(start + Duration::from_millis(900));
        assert!(board.states().iter().all(|s| s.link == Link::Opening));
        read(&mut a, 0, 0, 1.0);
        read(&mut a, 2, 0, 3.0);
        // d2 last heard from 2 s ago (its port opening), the others just now.
        let long_ago = std::time::Instant::now().checked_sub(Duration::from_secs(2));
        a.heard[1] = long_ago.map(|t| (t, OffsetDateTime::UNIX_EPOCH));
        a.watch(std::time::Instant::now());
        let states = board.states();
        assert_eq!(states[0].link, Link::Live);
        assert!(
            states[1].describe() == "d2 silent since 00:00:00 UTC",
            "{}",
            describe_all(&states)
        );
        assert!(states[1].link.waited_for(), "samples still wait for it");
        assert!(read(&mut a, 0, 10, 1.1).is_empty(), "nothing mixed");
        assert_eq!(values(&read(&mut a, 1, 20, 2.0)), ["[1.1, 2.0, 3.0]"]);
        assert_eq!(board.states()[1].link, Link::Live);
        // An out gauge is out, not silent.
        a.take(2, SourceEvent::Disconnected("c: gone".into()), &mut out);
        a.watch(std::time::Instant::now() + Duration::from_secs(60));
        assert!(matches!(board.states()[2].link, Link::Out { .. }));
    }

    #[test]
    fn a_gauges_bad_line_says_its_channel_in_a_field_of_its_own_its_bytes_as_sent() {
        let ports = three_gauges();
        let mut a = Assembler::new(&ports, Duration::from_millis(100), PortBoard::default());
        let mut out = Vec::new();
        let bad = SourceEvent::BadLine {
            received: OffsetDateTime::UNIX_EPOCH,
            line_no: 7,
            bytes: b"01B+0000.000".to_vec(),
            error: LineError::Device("Mitutoyo status B".into()),
            channel: None,
        };
        a.take(1, bad, &mut out);
        let [
            SourceEvent::BadLine {
                line_no,
                bytes,
                channel,
                ..
            },
        ] = out.as_slice()
        else {
            panic!("{out:?}")
        };
        assert_eq!((*line_no, bytes.as_slice()), (7, &b"01B+0000.000"[..]));
        assert_eq!(*channel, Some(ChannelKind::Sensing(1)));
    }
}

/// `src/stream/ports.rs`, unit by unit.
mod ports {
    use cablescope::stream::ports::*;
    use time::OffsetDateTime;

    #[test]
    fn each_port_says_what_it_is_doing() {
        let since = OffsetDateTime::from_unix_timestamp(1_740_837_909).unwrap();
        let port = |channel: &str, link| PortState {
            channel: channel.into(),
            path: format!("/dev/{channel}"),
            link,
        };
        let board = PortBoard::new(vec![
            port("d1", Link::Live),
            port("d2", Link::Opening),
            port("d3", Link::Live),
        ]);
        board.set(
            1,
            Link::Out {
                since,
                reconnected: false,
            },
        );
        board.set(7, Link::Live);
        assert_eq!(
            describe_all(&board.states()),
            "d1 live, d2 OUT since 14:05:09 UTC, d3 live"
        );
        board.set(
            1,
            Link::Out {
                since,
                reconnected: true,
            },
        );
        assert!(board.states()[1].describe().ends_with("UTC, reconnected"));
        assert!(!board.states()[1].link.waited_for());
        assert!(Link::Opening.waited_for() && Link::Live.waited_for());
    }
}
