//! The session's files: the atomic output (whole on commit, nothing on drop, never over an input or
//! without --force), the bounded input reader, exporting a log, reading a recording back from its
//! places.

/// `src/session/export.rs`, unit by unit.
mod export {
    use crate::support::TempDir;
    use cablescope::session::export::*;

    #[test]
    fn a_log_file_is_exported_whole_or_by_note() {
        let tmp = TempDir::new("export");
        let dir = tmp.path();
        let log = dir.join("log.csv");
        std::fs::write(&log, "timestamp,note,d1\nA,,1.0\nB,pulled,2.0\nC, ,3.0\n").unwrap();
        std::fs::write(dir.join("log.profile.toml"), "# the robot\n").unwrap();
        let all = dir.join("all.csv");
        assert_eq!(export_log_file(&log, &all, ExportFilter::All).unwrap(), 3);
        assert_eq!(std::fs::read_to_string(&all).unwrap().lines().count(), 4);
        let noted = dir.join("noted.csv");
        assert_eq!(
            export_log_file(&log, &noted, ExportFilter::WithNote).unwrap(),
            1
        );
        let text = std::fs::read_to_string(&noted).unwrap();
        assert_eq!(text, "timestamp,note,d1\nB,pulled,2.0\n");
        assert!(
            export_log_file(&log, &noted, ExportFilter::All).is_err(),
            "never overwrites"
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("noted.profile.toml")).unwrap(),
            "# the robot\n"
        );
        assert!(
            export_log_file(&log, &log, ExportFilter::All).is_err(),
            "nor its input"
        );
        assert_eq!(std::fs::read_to_string(&log).unwrap().lines().count(), 4);
    }
}

/// `src/session/output.rs`, unit by unit.
mod output {
    use crate::support::TempDir;
    use cablescope::session::output::*;

    #[test]
    fn the_target_appears_whole_on_commit_and_not_at_all_on_drop() {
        let tmp = TempDir::new("out-commit");
        let d = tmp.path();
        let target = d.join("o.csv");
        let mut out = AtomicOutput::create(&target, &[], false).unwrap();
        out.write_record(["a", "b,c"]).unwrap();
        assert!(!target.exists(), "nothing before the commit");
        out.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "a,\"b,c\"\n");
        let err = AtomicOutput::create(&target, &[], false).err().unwrap();
        assert!(err.to_string().contains("--force"), "{err}");
        let mut out = AtomicOutput::create(&target, &[], true).unwrap();
        out.write_bytes(b"half").unwrap();
        drop(out);
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "a,\"b,c\"\n");
        assert_eq!(
            std::fs::read_dir(d).unwrap().count(),
            1,
            "no temporary file left"
        );
        let err = AtomicOutput::create(&target, &[&target], true)
            .err()
            .unwrap();
        assert!(err.to_string().contains("input"), "{err}");
    }
}

/// `src/session/input.rs`, unit by unit.
mod input {
    use cablescope::session::input::*;
    use std::io::Cursor;
    use std::io::Read;
    use std::path::Path;

    #[test]
    fn lines_end_at_lf_cr_lf_or_cr_and_long_ones_are_cut() {
        let mut long = vec![b'x'; MAX_LINE_BYTES + 5];
        long.extend_from_slice(b"\nlast");
        let mut text = b"a,b\r\nc\rd\n".to_vec();
        text.extend_from_slice(&long);
        let mut r = Cursor::new(text);
        let mut line = Vec::new();
        let mut got = Vec::new();
        while let Some(l) = read_line(&mut r, &mut line).unwrap() {
            if l.ended_by_cr {
                skip_lf(&mut r).unwrap();
            }
            got.push((line.len(), l.too_long));
        }
        assert_eq!(
            got,
            [
                (3, None),
                (1, None),
                (1, None),
                (MAX_LINE_BYTES, Some(MAX_LINE_BYTES as u64 + 5)),
                (4, None)
            ]
        );
    }

    #[test]
    fn the_bounded_reader_cuts_long_lines_and_says_where() {
        let mut text = b"h\n".to_vec();
        text.extend(std::iter::repeat_n(0u8, MAX_LINE_BYTES * 2));
        text.extend_from_slice(b"\r\nok\n");
        let mut r = BoundedLines::new(std::io::BufReader::new(Cursor::new(text)));
        let mut out = Vec::new();
        r.read_to_end(&mut out).unwrap();
        assert_eq!(out.len(), 2 + MAX_LINE_BYTES + 2 + 3);
        assert_eq!(r.cut_lines(), [2]);
    }

    #[test]
    fn only_regular_files_are_opened() {
        let err = open_input(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(err.starts_with("/dev/zero: is a device"), "{err}");
        assert!(
            open_input(Path::new("/"))
                .unwrap_err()
                .to_string()
                .contains("folder")
        );
        assert!(open_input(Path::new("Cargo.toml")).is_ok());
    }
}

/// `src/session/recorded.rs`, unit by unit.
mod recorded {
    use cablescope::session::recorded::*;
    use cablescope::session::row::Columns;
    use std::path::PathBuf;

    fn file(tag: &str, text: &str) -> PathBuf {
        let path = std::env::temp_dir().join(format!(
            "cablescope-recorded-{tag}-{}.csv",
            std::process::id()
        ));
        std::fs::write(&path, text).unwrap();
        path
    }

    const LOG: &str = "elapsed_s,d1,d2,note,applied_T1\n\
        0.0,1.5,-0.5,first,2\n\
        \n\
        0.1,x,0.2,bad,\n\
        0.2,1.25,-0.25,\"a, quoted note\",\r\n\
        0.3,1.0,0.0,last,3";

    /// Rows are kept as places in the file and read back as they were, in any order; a line
    /// that cannot be replayed is named at once.
    #[test]
    fn rows_are_read_back_from_their_places() {
        let path = file("places", LOG);
        let mut rec = read_recording(&path, &Columns::sensing_only(2, 1, 0)).unwrap();
        assert_eq!(rec.len(), 3);
        assert_eq!(rec.unreadable, [(4, "d1 is not a number".to_string())]);
        assert_eq!(
            [
                rec.elapsed(0),
                rec.elapsed(1),
                rec.elapsed(2),
                rec.elapsed(3)
            ],
            [0.0, 0.2, 0.3, 0.0]
        );
        for i in [2, 0, 1, 2, 1] {
            let row = rec.row(i).unwrap().unwrap();
            let (line_no, d, note, applied) = [
                (2, [1.5, -0.5], "first", Some(2.0)),
                (5, [1.25, -0.25], "a, quoted note", None),
                (6, [1.0, 0.0], "last", Some(3.0)),
            ][i];
            assert_eq!(row.line_no, line_no);
            assert_eq!(row.readings_mm, d);
            assert_eq!(row.note, note);
            assert_eq!(row.applied_n, [applied]);
        }
        assert!(rec.row(3).is_none());
        std::fs::remove_file(&path).unwrap();
    }

    /// A file changed or cut short under a replay gives an error naming the line, never
    /// another row's values.
    #[test]
    fn a_changed_file_is_an_error_not_another_row() {
        let path = file("changed", LOG);
        let mut rec = read_recording(&path, &Columns::sensing_only(2, 1, 0)).unwrap();
        assert!(rec.row(0).unwrap().is_ok());
        // The same length, another reading.
        std::fs::write(&path, LOG.replace("1.25,-0.25", "1.75,-0.25")).unwrap();
        let err = rec.row(1).unwrap().unwrap_err().to_string();
        assert!(
            err.ends_with("line 5 changed since the replay read it"),
            "{err}"
        );
        assert!(rec.row(0).unwrap().is_ok());
        std::fs::write(&path, &LOG[..30]).unwrap();
        let err = rec.row(2).unwrap().unwrap_err().to_string();
        assert!(err.contains("line 6 changed"), "{err}");
        std::fs::remove_file(&path).unwrap();
    }
}
