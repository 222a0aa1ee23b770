//! How soon the app's main loop answers a key while a burst of samples waits to be estimated
//! (it estimates for at most half a frame, 16 ms, before it looks at the keys again): the time
//! from the loop's start, with 500 single-3 samples queued and q behind them, to the loop
//! stopping on q. `tests/it/tui_live.rs` streams such a burst and only catches a hang; its old
//! bound was 200 ms. `CABLESCOPE_BENCH=app_keys cargo bench --bench speed`.

use cablescope::model::Profile;
use cablescope::stream::protocol::Sample;
use cablescope::stream::source::SourceEvent;
use cablescope::tui::{App, AppOptions, Event, LiveSpec, ProfileSource, SteppingClock, run_loop};
use criterion::{Criterion, criterion_group};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::time::{Duration, Instant};
use time::OffsetDateTime;

/// The single-3 app streaming the demo, no thread (the bench hands the samples over).
fn streaming(dir: &std::path::Path) -> App {
    let start = OffsetDateTime::from_unix_timestamp(1_740_837_909).unwrap();
    let clock = SteppingClock::new(start, Duration::from_micros(1500));
    let options = AppOptions {
        log_dir: dir.to_path_buf(),
        profiles_dir: dir.join("no-profiles-here"),
        ..AppOptions::default()
    };
    let mut app = App::new(
        Profile::builtin("single-3").unwrap(),
        ProfileSource::BuiltIn("single-3".into()),
        options,
        Box::new(clock),
    )
    .unwrap();
    assert!(
        app.start_source(LiveSpec::Demo { rate_hz: 500.0 })
            .source()
            .is_some()
    );
    app.handle(Event::Source(SourceEvent::Connected("demo".into())));
    app
}

fn sample(line_no: u64, start: OffsetDateTime) -> Event {
    Event::Source(SourceEvent::Sample {
        received: start + time::Duration::milliseconds(2 * line_no as i64),
        line_no,
        sample: Sample {
            device_time: None,
            values: vec![9.17, -4.48, -4.34],
            received_each: Vec::new(),
        },
        applied_n: None,
    })
}

fn keys(c: &mut Criterion) {
    let start = OffsetDateTime::from_unix_timestamp(1_740_837_909).unwrap();
    c.bench_function("q behind a burst of 500 samples: loop start to stop", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let dir = std::env::temp_dir()
                    .join(format!("cablescope-bench-keys-{}", std::process::id()));
                let _ = std::fs::remove_dir_all(&dir);
                let mut app = streaming(&dir);
                let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
                let (tx, rx) = std::sync::mpsc::channel();
                for k in 1..=500 {
                    tx.send(sample(k, start)).unwrap();
                }
                tx.send(Event::Key(KeyEvent::new(
                    KeyCode::Char('q'),
                    KeyModifiers::NONE,
                )))
                .unwrap();
                let t0 = Instant::now();
                let stats = run_loop(&mut terminal, &mut app, &rx).unwrap();
                assert!(app.should_quit());
                total += stats.stopped.unwrap().saturating_duration_since(t0);
                drop(tx);
                let _ = std::fs::remove_dir_all(&dir);
            }
            total
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = keys
}
