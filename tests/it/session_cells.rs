//! The log's cells: lines split into trimmed, unquoted cells, the reused writer quoting as a new
//! one, control characters escaped (in cells, on the console, in the errors log).

/// `src/session/cells.rs`, unit by unit.
mod cells {
    use cablescope::session::cells::*;

    fn split(line: &str) -> Vec<String> {
        LineSplitter::new()
            .cells(line.as_bytes())
            .into_iter()
            .map(|c| String::from_utf8(c).unwrap())
            .collect()
    }

    #[test]
    fn lines_split_into_trimmed_unquoted_cells() {
        assert_eq!(split(" a , b,c "), ["a", "b", "c"]);
        assert_eq!(split("\"x, \"\"y\"\"\",2"), ["x, \"y\"", "2"]);
        assert_eq!(split(",,"), ["", "", ""]);
        assert_eq!(split("\u{feff}t,d1"), ["t", "d1"]);
        assert!(split("").is_empty());
    }

    #[test]
    fn one_splitter_reads_many_lines_and_long_ones() {
        let mut s = LineSplitter::new();
        let long = vec!["12345.678901"; 200].join(",");
        for _ in 0..3 {
            let n = s.split(long.as_bytes());
            assert_eq!(n, 200);
            assert_eq!(s.cell(199, n), b"12345.678901");
            assert_eq!(s.cell(200, n), b"");
            let n = s.split(b"1,2");
            assert_eq!((n, s.cell(1, n)), (2, &b"2"[..]));
        }
    }

    #[test]
    fn control_characters_in_cells_are_escaped() {
        let mut w = LineWriter::new();
        assert_eq!(
            w.line(["line\nbreak", "\u{1b}[2J", "a\"b"]),
            b"line\\x0abreak,\\x1b[2J,\"a\"\"b\"\n"
        );
    }

    #[test]
    fn the_reused_writer_quotes_like_a_new_one() {
        let mut w = LineWriter::new();
        for cells in [
            vec!["a", "b,c", "say \"hi\""],
            vec!["", "x"],
            vec![""],
            vec!["", ""],
            vec![" lead", "trail ", "#", "'q'"],
            vec!["x"; 300],
            vec![&*"long cell ".repeat(100), "\"\"\""],
        ] {
            let mut fresh = csv::WriterBuilder::new().from_writer(Vec::new());
            fresh.write_record(&cells).unwrap();
            let expected = fresh.into_inner().unwrap();
            assert_eq!(w.line(&cells), &expected[..]);
        }
    }
}

/// `src/session/console.rs`, unit by unit.
mod console {
    use cablescope::session::console::*;
    use std::borrow::Cow;

    #[test]
    fn controls_are_escaped_and_the_rest_kept() {
        assert_eq!(
            escape_controls("a\u{1b}[2J\n\u{9b}é"),
            "a\\x1b[2J\\x0a\\u{9b}é"
        );
        assert!(matches!(escape_controls("plain é"), Cow::Borrowed(_)));
        assert_eq!(escape_controls_but("a\nb\tc", &['\n']), "a\nb\\x09c");
        assert_eq!(
            &*escape_cell("x\r\ny\u{1b}\u{9b}é".as_bytes()),
            "x\\x0d\\x0ay\\x1b\\u{9b}é".as_bytes()
        );
        assert!(matches!(escape_cell(b"9.17"), Cow::Borrowed(_)));
    }
}

/// `src/session/errors_log.rs`, unit by unit.
mod errors_log {
    use cablescope::session::errors_log::*;
    use time::OffsetDateTime;

    #[test]
    fn escape_keeps_text_readable() {
        assert_eq!(escape_bytes(b"a,\\\xff\x00"), "a,\\\\\\xff\\x00");
    }

    #[test]
    fn a_gauges_line_is_named_by_its_channel_before_its_number() {
        let dir = crate::support::TempDir::new("errors-from");
        let mut log = ErrorsLog::create(&dir.path().join("session-x.csv")).unwrap();
        let at = OffsetDateTime::UNIX_EPOCH;
        log.write_from(
            at,
            Some("d2"),
            7,
            "device error: Mitutoyo status B",
            b"01B+0000.000",
        )
        .unwrap();
        log.write(at, 8, "not UTF-8", b"\xff").unwrap();
        let text = std::fs::read_to_string(log.path()).unwrap();
        assert_eq!(
            text,
            "1970-01-01T00:00:00.000Z d2 line 7: device error: Mitutoyo status B: \"01B+0000.000\"\n\
             1970-01-01T00:00:00.000Z line 8: not UTF-8: \"\\xff\"\n"
        );
    }
}
