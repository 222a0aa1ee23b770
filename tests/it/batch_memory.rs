//! A batch holds one line at a time, never the file (an hour at 1 kHz is 3.6 million rows): the
//! peak heap of the test thread while a batch runs (the tracking global allocator of this test
//! binary) does not grow with the number of rows, and a file that grows while it is processed
//! is processed as it was when the batch started.

use crate::support::alloc::peak_of;
use crate::support::estimator;
use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{SolverOptions, solve_equilibrium};
use cablescope::session::{Units, run_batch};
use std::io::{Cursor, Read, Seek, SeekFrom};

/// A recorded single-3 session of `rows` rows, each with a 200-character note: the readings
/// of a slow tension ramp, cycled.
fn recording(est: &Estimator, rows: usize) -> Vec<u8> {
    let readings: Vec<Vec<f64>> = (0..20)
        .map(|i| {
            let t = [3.0 + 0.05 * i as f64, 1.0, 0.0];
            solve_equilibrium(est.robot(), &t, Some(est.rest()), &SolverOptions::default())
                .unwrap()
                .eval
                .sensing_mm()
        })
        .collect();
    let note = "n".repeat(200);
    let mut text = String::from("d1,d2,d3,note\n");
    for i in 0..rows {
        let d = &readings[i % 20];
        text.push_str(&format!("{:.5},{:.5},{:.5},{note}\n", d[0], d[1], d[2]));
    }
    text.into_bytes()
}

#[test]
fn a_batch_holds_a_line_at_a_time_not_the_file() {
    let est = estimator("single-3", EstimatorOptions::default());
    let mut peaks = Vec::new();
    for rows in [300, 1200] {
        let input = recording(&est, rows);
        let (summary, peak) = peak_of(|| {
            run_batch(
                &est,
                &Units::mm(3),
                &SlackChoice::Auto,
                Default::default(),
                Cursor::new(&input),
                std::io::sink(),
                |_, _| {},
            )
            .unwrap()
        });
        assert_eq!(summary.rows, rows);
        assert_eq!(summary.converged, rows, "{summary:?}");
        peaks.push((rows, input.len(), peak));
    }
    // Holding the file would add the 900 extra lines (about 200 kB); a line at a time adds
    // nothing but the summary's fixed part.
    let [(_, _, small), (_, big_len, big)] = peaks[..] else {
        unreachable!()
    };
    assert!(big_len > 200_000, "{peaks:?}");
    assert!(
        big < small + 16_384,
        "peak heap grew with the rows: {peaks:?}"
    );
}

/// An input that gains `extra` bytes at its end once it is rewound to a position: a log still
/// being written.
struct Growing {
    data: Cursor<Vec<u8>>,
    extra: Vec<u8>,
}

impl Read for Growing {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.data.read(buf)
    }
}

impl Seek for Growing {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        if let SeekFrom::Start(_) = to {
            let extra = std::mem::take(&mut self.extra);
            self.data.get_mut().extend_from_slice(&extra);
        }
        self.data.seek(to)
    }
}

#[test]
fn a_file_growing_during_a_batch_is_processed_as_it_was_at_the_start() {
    let est = estimator("single-3", EstimatorOptions::default());
    let input = recording(&est, 40);
    let more = recording(&est, 5);
    let body_start = more.iter().position(|&b| b == b'\n').unwrap() + 1;
    let growing = Growing {
        data: Cursor::new(input),
        extra: more[body_start..].to_vec(),
    };
    let mut out = Vec::new();
    let mut last = (0, 0);
    let summary = run_batch(
        &est,
        &Units::mm(3),
        &SlackChoice::Auto,
        Default::default(),
        growing,
        &mut out,
        |done, total| last = (done, total),
    )
    .unwrap();
    assert_eq!(summary.rows, 40);
    assert_eq!(last, (40, 40));
    // The header and the 40 rows.
    assert_eq!(out.iter().filter(|&&b| b == b'\n').count(), 41);
}
