//! Issue 21, an honest estimator on a real bench: the paper's measured rows with the built-in
//! profiles (their model error found by `calibrate` on those rows), and simulated benches
//! whose readings carry a model error of their own (seeds of this file).
//!
//! The measure of the paper's rows is the paper's own: over the driven cables (applied > 0),
//! `|estimated - applied| / applied`, its mean and largest per profile.

use crate::support::{Rng, forward};
use crate::support::{estimator, floats};
use cablescope::estimate::{
    Estimate, Estimator, EstimatorOptions, ModelError, Quality, SlackChoice, Tracker,
};
use cablescope::model::Profile;
use serde_json::Value;

/// The half-width of a 95 % interval in sd.
const Z95: f64 = 1.959964;

/// What the estimator made of the paper's rows of one profile.
#[derive(Debug, Default)]
struct PaperScore {
    /// Relative errors of the driven cables [%].
    errors_pct: Vec<f64>,
    rows: usize,
    flagged: usize,
    /// Rows where every driven cable's error is inside its 95 % interval.
    rows_covered: usize,
    driven: usize,
    covered: usize,
}

impl PaperScore {
    fn mean(&self) -> f64 {
        self.errors_pct.iter().sum::<f64>() / self.errors_pct.len() as f64
    }

    fn max(&self) -> f64 {
        self.errors_pct.iter().cloned().fold(0.0, f64::max)
    }
}

/// The paper's rows of `profile`, estimated with `slack` (None: the row's driven cables, as
/// `--driven`).
fn paper(profile: &str, driven: bool) -> PaperScore {
    let root: Value = serde_json::from_str(include_str!("../fixtures/paper_tables.json")).unwrap();
    let est = estimator(profile, EstimatorOptions::default());
    let mut score = PaperScore::default();
    for table in ["table2", "table3"] {
        for row in root[table].as_array().unwrap() {
            if row["profile"] != profile {
                continue;
            }
            let applied = floats(&row["applied_n"]);
            let measured = floats(&row["measured_mm"]);
            let slack = if driven {
                SlackChoice::Driven((0..applied.len()).filter(|&j| applied[j] > 0.0).collect())
            } else {
                SlackChoice::Auto
            };
            let e = est.estimate(&measured, &slack, None).unwrap();
            assert!(e.converged(), "{profile} {applied:?}: {:?}", e.reason());
            score.rows += 1;
            if matches!(e.quality, Quality::Poor(_)) {
                score.flagged += 1;
            }
            let mut all_inside = true;
            for (j, &a) in applied.iter().enumerate() {
                if a <= 0.0 {
                    continue;
                }
                let err = (e.tensions_n[j] - a).abs();
                score.errors_pct.push(100.0 * err / a);
                score.driven += 1;
                let inside = e.tensions_sd_n[j].is_some_and(|sd| err <= Z95 * sd);
                score.covered += usize::from(inside);
                all_inside &= inside;
            }
            score.rows_covered += usize::from(all_inside);
            println!(
                "{profile} applied {applied:?}: T {:.3?} sd {:.3?} slack {:?} pinned {:?} \
                 chi2 {:.2}/{} {}",
                e.tensions_n,
                e.tensions_sd_n,
                e.slack_numbers(),
                e.pinned_numbers(),
                e.chi2,
                e.dof,
                e.quality.label()
            );
        }
    }
    score
}

#[test]
fn the_built_in_profiles_carry_the_model_error_calibrate_finds_on_the_paper_rows() {
    use cablescope::estimate::calibrate::{CalibrateOptions, RunRow, calibrate};
    let root: Value = serde_json::from_str(include_str!("../fixtures/paper_tables.json")).unwrap();
    for name in ["single-3", "single-4", "two-6"] {
        let profile = Profile::builtin(name).unwrap();
        let rows: Vec<RunRow> = ["table2", "table3"]
            .iter()
            .flat_map(|t| root[*t].as_array().unwrap().iter())
            .filter(|r| r["profile"] == name)
            .map(|r| RunRow {
                readings_mm: floats(&r["measured_mm"]),
                applied_n: floats(&r["applied_n"]),
                origin: name.into(),
            })
            .collect();
        let options = CalibrateOptions {
            fit: Vec::new(),
            ..CalibrateOptions::default()
        };
        let c = calibrate(&profile, &rows, &options, &mut |_, _| {}).unwrap();
        let found = c.profile.measurement.model_error_mm;
        assert!(found > 0.1, "{name}: {found}");
        assert_eq!(
            profile.measurement.model_error_mm, found,
            "{name}: the profile's model error is calibrate's, to three digits"
        );
        assert!(c.model_error.low_mm < found && found < c.model_error.high_mm);
    }
}

#[test]
fn on_the_paper_rows_the_driven_cables_pull_and_the_readings_are_explained() {
    let single3 = paper("single-3", false);
    let single4 = paper("single-4", false);
    let two6 = paper("two-6", false);
    let two6_driven = paper("two-6", true);
    for (name, s) in [
        ("single-3", &single3),
        ("single-4", &single4),
        ("two-6", &two6),
        ("two-6 --driven", &two6_driven),
    ] {
        println!(
            "{name}: mean {:.2} % max {:.2} %, {} of {} rows flagged, {} of {} driven tensions \
             inside their 95 % interval ({} of {} rows)",
            s.mean(),
            s.max(),
            s.flagged,
            s.rows,
            s.covered,
            s.driven,
            s.rows_covered,
            s.rows
        );
    }
    // Before the model error and the rule of parsimony: two-6 6.30 % (T1 0.20, T5 0.18, T6
    // 0.37 N on undriven cables), single-3 4.97 %, single-4 2.63 %; 8 of 9 rows flagged.
    assert!(two6.mean() <= 3.0, "two-6 {:.2} %", two6.mean());
    assert!(
        two6_driven.mean() <= 2.2,
        "two-6 driven {:.2} %",
        two6_driven.mean()
    );
    assert!(
        single3.mean() <= 4.97 + 0.1,
        "single-3 {:.2} %",
        single3.mean()
    );
    // single-4's first row pins T2 (0.088 N, 1.6 sd: it does not earn its place), which moves
    // T1 from 4.963 to 4.922 N (the paper's own estimate): 2.79 % against 2.63 % before.
    assert!(single4.mean() <= 2.8, "single-4 {:.2} %", single4.mean());
    let flagged = single3.flagged + single4.flagged + two6.flagged;
    assert!(flagged <= 1, "{flagged} of 9 rows flagged");
    // 10 of the 12 driven tensions lie inside their 95 % interval; the two outside (single-3
    // T3 of row 3, single-4 T1 of row 3) are 2.2 sd off.
    let covered = single3.covered + single4.covered + two6.covered;
    let driven = single3.driven + single4.driven + two6.driven;
    assert!(covered >= 10, "{covered} of {driven}");
}

/// A simulated bench: `rows` readings of `profile` with 1 or 2 driven cables per row at 1-6 N
/// (never every cable of a segment), each reading off the model by a model error of
/// `model_error_mm` (drawn anew per reading) and 0.02 mm of noise.
fn bench_rows(
    est: &Estimator,
    rows: usize,
    model_error_mm: f64,
    seed: u64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let robot = est.robot();
    let r = robot.actuating.len();
    let mut rng = Rng::raw(seed);
    let mut out = Vec::with_capacity(rows);
    while out.len() < rows {
        let count = 1 + usize::from(rng.uniform() < 0.5);
        let mut t = vec![0.0; r];
        for _ in 0..count {
            let j = (rng.uniform() * r as f64) as usize % r;
            t[j] = 1.0 + 5.0 * rng.uniform();
        }
        // One cable of each segment at zero.
        if robot
            .segments
            .iter()
            .any(|seg| seg.iter().all(|&j| t[j] > 0.0))
        {
            continue;
        }
        let d: Vec<f64> = forward(est, &t, None)
            .eval
            .sensing_mm()
            .iter()
            .map(|d| d + model_error_mm * rng.normal() + 0.02 * rng.normal())
            .collect();
        out.push((t, d));
    }
    out
}

/// What the estimator made of a simulated bench.
#[derive(Debug)]
struct BenchScore {
    rows: usize,
    /// Rows where a cable not driven pulls above 0.5 N.
    undriven_pulling: usize,
    flagged: usize,
    driven: usize,
    covered: usize,
}

fn score_bench(est: &Estimator, rows: &[(Vec<f64>, Vec<f64>)]) -> BenchScore {
    let mut s = BenchScore {
        rows: rows.len(),
        undriven_pulling: 0,
        flagged: 0,
        driven: 0,
        covered: 0,
    };
    for (t, d) in rows {
        let e = est.estimate(d, &SlackChoice::Auto, None).unwrap();
        assert!(e.converged(), "{t:?}: {:?}", e.reason());
        if matches!(e.quality, Quality::Poor(_)) {
            s.flagged += 1;
        }
        if (0..t.len()).any(|j| t[j] == 0.0 && e.tensions_n[j] > 0.5) {
            s.undriven_pulling += 1;
        }
        for j in (0..t.len()).filter(|&j| t[j] > 0.0) {
            s.driven += 1;
            let err = (e.tensions_n[j] - t[j]).abs();
            if e.tensions_sd_n[j].is_some_and(|sd| err <= Z95 * sd) {
                s.covered += 1;
            } else if std::env::var("DBG").is_ok() {
                println!(
                    "MISS {t:.2?} est {:.2?} sd {:.2?} cable {}",
                    e.tensions_n,
                    e.tensions_sd_n,
                    j + 1
                );
            }
        }
    }
    s
}

fn with_model_error(name: &str, model_error_mm: f64) -> Estimator {
    estimator(
        name,
        EstimatorOptions {
            model_error: ModelError::Uniform(model_error_mm),
            ..EstimatorOptions::default()
        },
    )
}

fn check_bench(name: &str, rows: usize, seed: u64) {
    let declared = with_model_error(name, 0.2);
    let bench = bench_rows(&declared, rows, 0.2, seed);
    let s = score_bench(&declared, &bench);
    let undeclared = score_bench(&with_model_error(name, 0.0), &bench);
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b as f64;
    println!(
        "{name}, {rows} rows, 0.2 mm model error: declared: {:.1} % rows with an undriven cable \
         above 0.5 N, coverage {:.1} %, {:.1} % flagged; undeclared: {:.1} %, coverage {:.1} %, \
         {:.1} % flagged",
        pct(s.undriven_pulling, s.rows),
        pct(s.covered, s.driven),
        pct(s.flagged, s.rows),
        pct(undeclared.undriven_pulling, undeclared.rows),
        pct(undeclared.covered, undeclared.driven),
        pct(undeclared.flagged, undeclared.rows)
    );
    assert!(
        s.undriven_pulling * 100 <= 3 * s.rows,
        "{name}: {} of {} rows pull an undriven cable",
        s.undriven_pulling,
        s.rows
    );
    let coverage = pct(s.covered, s.driven);
    assert!(
        (93.0..=97.0).contains(&coverage),
        "{name}: coverage {coverage:.1} %"
    );
    assert!(s.flagged * 100 < s.rows, "{name}: {} flagged", s.flagged);
    // Undeclared, the sd is 10 times too small: the intervals miss most tensions.
    assert!(pct(undeclared.covered, undeclared.driven) < 50.0);
}

#[test]
fn a_single_3_bench_with_a_declared_model_error_is_honest() {
    check_bench("single-3", 1200, 0x21_0003);
}

#[test]
fn a_two_6_bench_with_a_declared_model_error_is_honest() {
    check_bench("two-6", 1500, 0x21_0006);
}

#[test]
fn three_cables_truly_pulling_all_pull() {
    let est = with_model_error("two-6", 0.2);
    let mut rng = Rng::raw(0x21_3333);
    for _ in 0..40 {
        // One proximal and two distal cables, or two proximal and one distal, >= 1.5 N each.
        let mut t = vec![0.0; 6];
        let picks: [usize; 3] = if rng.uniform() < 0.5 {
            [0, 4, 5]
        } else {
            [1, 2, 3]
        };
        for &j in &picks {
            t[j] = 1.5 + 3.5 * rng.uniform();
        }
        let d: Vec<f64> = forward(&est, &t, None)
            .eval
            .sensing_mm()
            .iter()
            .map(|d| d + 0.2 * rng.normal() + 0.02 * rng.normal())
            .collect();
        let e = est.estimate(&d, &SlackChoice::Auto, None).unwrap();
        for &j in &picks {
            assert!(
                e.tensions_n[j] > 0.0 && !e.pinned.contains(&j) && !e.slack.contains(&j),
                "{t:?}: cable {} dropped: {:?} pinned {:?}",
                j + 1,
                e.tensions_n,
                e.pinned_numbers()
            );
        }
    }
}

/// A stream that goes through `tensions` one sample each (tracked), its readings off the
/// model by `offset_mm` (a systematic error of each channel: a zero or a model error that
/// stays) and by `model_error_mm` drawn anew per reading, plus 0.02 mm of noise.
fn stream(
    est: &Estimator,
    tensions: &[Vec<f64>],
    offset_mm: &[f64],
    model_error_mm: f64,
    seed: u64,
) -> Tracker {
    let mut rng = Rng::raw(seed);
    let mut tracker = Tracker::new();
    let mut warm = None;
    for t in tensions {
        let eq = forward(est, t, warm.as_ref());
        let d: Vec<f64> = eq
            .eval
            .sensing_mm()
            .iter()
            .zip(offset_mm)
            .map(|(d, o)| d + o + model_error_mm * rng.normal() + 0.02 * rng.normal())
            .collect();
        warm = Some(eq);
        let e = tracker.estimate(est, &d, &SlackChoice::Auto).unwrap();
        assert!(e.converged());
    }
    tracker
}

#[test]
fn a_stream_no_choice_explains_is_searched_once_not_every_sample() {
    // Every channel's zero is off by 0.1-0.3 mm and the profile declares no model error:
    // every reading is a poor fit, and a search on each would find the same choice.
    let est = with_model_error("single-3", 0.0);
    let tensions: Vec<Vec<f64>> = (0..300)
        .map(|i| vec![4.0 + 0.001 * i as f64, 1.5, 0.0])
        .collect();
    let tracker = stream(&est, &tensions, &[0.3, -0.2, 0.1], 0.0, 0x21_5005);
    let stats = tracker.stats();
    let last: &Estimate = tracker.warm().unwrap();
    assert!(
        matches!(last.quality, Quality::Poor(_)),
        "{:?}",
        last.quality
    );
    assert!(last.unexplained_chi2.is_some());
    // Before: every sample searched (299 of 300). Now once, and again each time the chi2 has
    // risen 10.83 above the last search's as the tension ramps (6 times here).
    assert!(
        stats.searched + stats.cold <= 10,
        "every poor sample searched again: {stats:?}"
    );
}

#[test]
fn a_cable_that_stops_pulling_is_pinned_without_a_search() {
    // Cable 2 ramps from 1.5 N to 0 while cable 1 holds 4 N; 0.2 mm model error declared.
    let est = with_model_error("single-3", 0.2);
    let tensions: Vec<Vec<f64>> = (0..200)
        .map(|i| vec![4.0, (1.5 - 0.01 * i as f64).max(0.0), 0.0])
        .collect();
    let tracker = stream(&est, &tensions, &[0.0; 3], 0.0, 0x21_2002);
    let stats = tracker.stats();
    let last = tracker.warm().unwrap();
    assert!(
        last.pinned.contains(&1) || last.slack.contains(&1),
        "cable 2 still pulls: {:?}",
        last.tensions_n
    );
    assert!(stats.pinned >= 1, "{stats:?}");
    assert!(stats.searched <= 2, "{stats:?}");
}

#[test]
fn tracking_gives_what_a_full_search_gives_but_for_the_gap_between_the_two_limits() {
    // A sweep of cable 2 down to zero and cable 3 up from it with a declared model error:
    // every tracked sample has the tensions of a full search (to 1e-3 N), except where a
    // cable is inside the gap the rules leave on purpose: pulling with 6.63 <= z^2 < 10.83
    // (the search keeps it pulling, tracking holds it at zero until it promises 10.83) or
    // the reverse.
    let est = with_model_error("single-3", 0.2);
    let tensions: Vec<Vec<f64>> = (0..160)
        .map(|i| {
            let a = 0.04 * i as f64;
            vec![3.0, (2.0 - a).max(0.0), (a - 4.0).max(0.0)]
        })
        .collect();
    let mut rng = Rng::raw(0x21_7007);
    let mut tracker = Tracker::new();
    let mut in_gap = 0;
    for t in &tensions {
        let d: Vec<f64> = forward(&est, t, None)
            .eval
            .sensing_mm()
            .iter()
            .map(|d| d + 0.02 * rng.normal())
            .collect();
        let tracked = tracker
            .estimate(&est, &d, &SlackChoice::Auto)
            .unwrap()
            .clone();
        let full = est.estimate(&d, &SlackChoice::Auto, None).unwrap();
        let same = (0..3).all(|j| (tracked.tensions_n[j] - full.tensions_n[j]).abs() < 1e-3);
        if same {
            continue;
        }
        // The cable one of them pulls and the other holds at zero, with its z^2 where it pulls.
        let gap = (0..3).any(|j| {
            let z2 = |e: &Estimate| e.tensions_sd_n[j].map(|sd| (e.tensions_n[j] / sd).powi(2));
            match (tracked.tensions_n[j] > 0.0, full.tensions_n[j] > 0.0) {
                (false, true) => z2(&full).is_some_and(|z| z < 10.83),
                (true, false) => z2(&tracked).is_some_and(|z| z >= 6.63 - 1.0),
                _ => false,
            }
        });
        assert!(
            gap,
            "{t:?}: tracked {:?} full {:?}",
            tracked.tensions_n, full.tensions_n
        );
        in_gap += 1;
    }
    assert!(in_gap < 40, "{in_gap} samples in the gap");
}
