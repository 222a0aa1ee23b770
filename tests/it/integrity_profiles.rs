//! Issue 9: profiles that cannot work are refused at load, naming the key; rates and bauds
//! outside sane bounds are refused; never a panic. A property test mutates the built-ins
//! (1200 mutants a run; issue 22 added cables, optional keys, names and gravity lengths).

use crate::ensure;
use crate::support::rng::Rng;
use crate::support::{TempDir, one_line, run_cli};
use cablescope::estimate::{Estimator, EstimatorOptions, SlackChoice};
use cablescope::model::{BUILTIN_PROFILES, Profile, Robot, SolverOptions, solve_equilibrium};
use std::time::{Duration, Instant};

const SINGLE3: &str = include_str!("../../profiles/single-3.toml");
const TWO6: &str = include_str!("../../profiles/two-6.toml");

/// Refuses `text` at load with an error about `key`, from the library and the command line.
fn refused(text: &str, key: &str) {
    let err = Profile::from_toml_str(text, "p.toml").expect_err("refused");
    assert!(err.to_string().contains(key), "{key}: {err}");
    let dir = TempDir::new("int-prof");
    let path = dir.path().join("p.toml");
    std::fs::write(&path, text).unwrap();
    for args in [
        vec![
            "simulate",
            "--profile",
            path.to_str().unwrap(),
            "--tensions",
            "1,0,0",
        ],
        vec![
            "estimate",
            "--profile",
            path.to_str().unwrap(),
            "--displacements",
            "1,0,0",
        ],
        vec![
            "stream",
            "--demo",
            "--samples",
            "3",
            "--profile",
            path.to_str().unwrap(),
            "--log-dir",
            dir.path().join("logs").to_str().unwrap(),
        ],
    ] {
        let (code, _, err) = run_cli(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(one_line(&err).contains(key), "{args:?}: {err}");
    }
    assert!(!dir.path().join("logs").exists(), "nothing logged");
}

/// `two-6` with its distal segment's cables 5 and 6 ending at disk 6 (a segment of one).
#[test]
fn a_segment_with_one_actuating_cable_is_refused() {
    let mut t: toml::Table = toml::from_str(TWO6).unwrap();
    let act = t["actuating"].as_array_mut().unwrap();
    act[4]["end_disk"] = toml::Value::Integer(6);
    act[5]["end_disk"] = toml::Value::Integer(6);
    refused(&toml::to_string(&t).unwrap(), "actuating[4]");
    let one = SINGLE3.replacen("end_disk = 8", "end_disk = 4", 1);
    refused(&one, "actuating[1].end_disk");
}

#[test]
fn duplicate_cables_and_shared_holes_are_refused() {
    let mut t: toml::Table = toml::from_str(SINGLE3).unwrap();
    let first = t["actuating"].as_array().unwrap()[0].clone();
    t["actuating"].as_array_mut().unwrap().push(first);
    refused(&toml::to_string(&t).unwrap(), "actuating[4]");
    // Same hole, written differently (360 degrees on).
    let same = SINGLE3.replacen("angle_deg = 120.0", "angle_deg = 360.0", 1);
    refused(&same, "actuating[2]");
    // A sensing cable in an actuating cable's hole.
    let shared = SINGLE3.replacen("radius_mm = 8.5", "radius_mm = 12.5", 1);
    refused(&shared, "sensing[1]");
}

#[test]
fn disk_counts_beyond_the_solver_are_refused_and_the_limit_solves() {
    let limit = cablescope::model::MAX_DISKS;
    let with = |n: usize, spacing: f64| {
        SINGLE3
            .replace("count = 8", &format!("count = {n}"))
            .replace("spacing_mm = 30.0", &format!("spacing_mm = {spacing:?}"))
            .replace("end_disk = 8", &format!("end_disk = {n}"))
    };
    refused(&with(limit + 1, 5.0), "disks.count");
    refused(&with(200, 1.0), "disks.count");
    // The limit works on a robot that holds its own weight...
    let p = Profile::from_toml_str(&with(limit, 5.0), "limit").unwrap();
    works(&p, false);
    // ...and a robot that cannot (31 disks of the bench's at 30 mm) is refused at load.
    refused(&with(31, 30.0), "core");
    works(
        &Profile::from_toml_str(&with(24, 30.0), "long").unwrap(),
        false,
    );
}

/// The zero-tension solve and one estimate of the model's own displacements succeed (when
/// `timed`, before a deadline that only a hang meets: the bound of 2 s on a profile
/// that loads is `CABLESCOPE_BENCH=profile_limits cargo bench --bench speed`'s measure).
fn works(p: &Profile, timed: bool) {
    let started = Instant::now();
    let robot = Robot::from_profile(p);
    let mut tensions = vec![0.0; robot.actuating.len()];
    for seg in &robot.segments {
        tensions[seg[0]] = 1.0;
    }
    let eq = solve_equilibrium(&robot, &tensions, None, &SolverOptions::default())
        .unwrap_or_else(|e| panic!("{}: cannot simulate: {e}", p.name));
    let d = eq.eval.sensing_mm();
    let estimator = Estimator::new(robot, EstimatorOptions::default())
        .unwrap_or_else(|e| panic!("{}: zero-tension solve: {e}", p.name));
    let e = estimator
        .estimate(&d, &SlackChoice::Auto, None)
        .unwrap_or_else(|e| panic!("{}: estimate refused: {e}", p.name));
    assert!(e.converged(), "{}: {:?}", p.name, e.quality);
    // A profile that loads works (in 2 s, the bound, measured by the benchmark);
    // here only a hang fails.
    assert!(
        !timed || started.elapsed() < Duration::from_secs(60),
        "{}: {:?}",
        p.name,
        started.elapsed()
    );
}

#[test]
fn rates_and_bauds_outside_sane_bounds_are_refused() {
    let dir = TempDir::new("int-rate");
    let logs = dir.path().join("logs");
    let logs = logs.to_str().unwrap();
    for rate in ["1e-30", "1e-19", "0", "-5", "nan", "inf", "-inf", "1e9"] {
        for args in [
            vec!["fake-device", "--lines", "2", "--rate", rate],
            vec![
                "stream",
                "--demo",
                "--samples",
                "3",
                "--rate",
                rate,
                "--log-dir",
                logs,
            ],
            vec!["--demo", "--rate", rate],
        ] {
            let (code, out, err) = run_cli(&args);
            assert_eq!(code, 2, "{args:?}: {out} {err}");
            assert!(one_line(&err).contains("--rate"), "{args:?}: {err}");
        }
    }
    for baud in ["0", "-9600", "1", "99999999999"] {
        for args in [
            vec![
                "stream",
                "--port",
                "/dev/null",
                "--baud",
                baud,
                "--samples",
                "1",
            ],
            vec!["--port", "/dev/null", "--baud", baud],
        ] {
            let (code, _, err) = run_cli(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(one_line(&err).contains("--baud"), "{args:?}: {err}");
        }
    }
    assert!(!std::path::Path::new(logs).exists());
}

// ---- the property test ----

/// A mutation of a profile's TOML.
#[derive(Debug, Clone)]
enum Mutation {
    /// Deletes the k-th leaf key (in a walk of the table).
    Delete(usize),
    /// Gives the k-th leaf another type.
    WrongType(usize, u8),
    /// Sets the k-th numeric leaf to an extreme number.
    Extreme(usize, f64),
    /// Copies cable k of the list (actuating or sensing) onto its end.
    Duplicate(bool, usize),
    /// Issue 22: appends `count` cables to a list (actuating or sensing), in new holes, ending
    /// at disk `end` (at most the disk count).
    AddCables(bool, usize, i64),
    /// Issue 22: sets an optional cable key (`gain`, `offset_mm`, ...) of cable k.
    SetOptional(&'static str, usize, f64),
    /// Issue 22: a name or description with a line break, an escape, or too long.
    Text(&'static str, &'static str),
    /// Issue 22: a gravity vector of this many components.
    Gravity(usize),
}

/// Optional keys of a cable: (list, key).
const OPTIONAL: [(&str, &str); 6] = [
    ("sensing", "gain"),
    ("sensing", "offset_mm"),
    ("sensing", "counts_per_mm"),
    ("sensing", "noise_mm"),
    ("sensing", "model_error_mm"),
    ("actuating", "friction_coefficient"),
];

/// A number a profile should never take quietly: zeros, signs, the tiniest and largest, NaN,
/// the infinities, 2^53 + 1, or (as often as each of those) any in -1e4..1e4.
fn extreme(r: &mut Rng) -> f64 {
    const FIXED: [f64; 14] = [
        0.0,
        -1.0,
        -0.0,
        1e-300,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e-9,
        1e9,
        9.007_199_254_740_993e15,
        3.0,
        65.0,
        100.0,
    ];
    match r.below(FIXED.len() + 1) {
        k if k < FIXED.len() => FIXED[k],
        _ => r.range(-1e4, 1e4),
    }
}

fn mutation(r: &mut Rng) -> Mutation {
    match r.below(8) {
        0 => Mutation::Delete(r.below(64)),
        1 => Mutation::WrongType(r.below(64), r.below(4) as u8),
        2 => Mutation::Extreme(r.below(64), extreme(r)),
        3 => Mutation::Duplicate(r.chance(0.5), r.below(6)),
        4 => {
            let count = match r.below(3) {
                0 => r.within(1, 4),
                1 => r.within(4, 70),
                _ => 1000,
            };
            Mutation::AddCables(r.chance(0.5), count, r.within(1, 9) as i64)
        }
        5 => {
            let key = r.pick(&OPTIONAL).1;
            let k = r.below(6);
            let x = match r.below(5) {
                0 => extreme(r),
                1 => 1e-300,
                2 => -1e300,
                3 => 0.5,
                _ => 1.01,
            };
            Mutation::SetOptional(key, k, x)
        }
        6 => Mutation::Text(
            r.pick(&["name", "description"]),
            r.pick(&[
                "two\nlines",
                "esc\u{1b}[2J",
                "bell\u{7}",
                "c1\u{9b}",
                "tab\tbed",
                "",
                "fine name",
                "\u{e9}l\u{e8}ve",
            ]),
        ),
        _ => Mutation::Gravity(r.below(7)),
    }
}

/// Visits every leaf (a value that is not a table or an array of tables), with a closure
/// that may replace (Some) or delete (None) it; `k` counts down to the one to touch.
fn touch_leaf(
    table: &mut toml::Table,
    k: &mut usize,
    numeric_only: bool,
    f: &mut dyn FnMut(&toml::Value) -> Option<toml::Value>,
) -> bool {
    let keys: Vec<String> = table.keys().cloned().collect();
    for key in keys {
        let value = table.get_mut(&key).unwrap();
        match value {
            toml::Value::Table(t) => {
                if touch_leaf(t, k, numeric_only, f) {
                    return true;
                }
            }
            toml::Value::Array(items)
                if items.iter().all(|v| v.is_table()) && !items.is_empty() =>
            {
                for item in items.iter_mut() {
                    if touch_leaf(item.as_table_mut().unwrap(), k, numeric_only, f) {
                        return true;
                    }
                }
            }
            leaf => {
                let numeric = leaf.is_integer() || leaf.is_float() || leaf.is_array();
                if numeric_only && !numeric {
                    continue;
                }
                if *k == 0 {
                    match f(leaf) {
                        Some(v) => *leaf = v,
                        None => {
                            table.remove(&key);
                        }
                    }
                    return true;
                }
                *k -= 1;
            }
        }
    }
    false
}

fn apply(table: &mut toml::Table, m: &Mutation) {
    match *m {
        Mutation::Delete(k) => {
            let mut k = k;
            touch_leaf(table, &mut k, false, &mut |_| None);
        }
        Mutation::WrongType(k, t) => {
            let mut k = k;
            touch_leaf(table, &mut k, false, &mut |v| {
                Some(match (t, v) {
                    (0, _) => toml::Value::String("12".into()),
                    (1, _) => toml::Value::Boolean(true),
                    (2, toml::Value::Array(_)) => toml::Value::Float(1.0),
                    (2, _) => toml::Value::Array(vec![toml::Value::Float(1.0)]),
                    (_, toml::Value::Integer(i)) => toml::Value::Float(*i as f64 + 0.5),
                    _ => toml::Value::Integer(-3),
                })
            });
        }
        Mutation::Extreme(k, x) => {
            let mut k = k;
            touch_leaf(table, &mut k, true, &mut |v| {
                Some(match v {
                    toml::Value::Integer(_) if x.is_finite() && x.fract() == 0.0 => {
                        toml::Value::Integer(x.clamp(-1e18, 1e18) as i64)
                    }
                    toml::Value::Array(items) => {
                        let mut items = items.clone();
                        if let Some(first) = items.first_mut() {
                            *first = toml::Value::Float(x);
                        }
                        toml::Value::Array(items)
                    }
                    _ => toml::Value::Float(x),
                })
            });
        }
        Mutation::AddCables(actuating, count, end) => {
            let list = if actuating { "actuating" } else { "sensing" };
            if let Some(toml::Value::Array(items)) = table.get_mut(list) {
                for c in 0..count {
                    let mut cable = toml::Table::new();
                    cable.insert("radius_mm".into(), toml::Value::Float(20.0 + c as f64));
                    cable.insert(
                        "angle_deg".into(),
                        toml::Value::Float(37.0 * c as f64 + 11.0),
                    );
                    cable.insert("end_disk".into(), toml::Value::Integer(end));
                    items.push(toml::Value::Table(cable));
                }
            }
        }
        Mutation::SetOptional(key, k, x) => {
            let list = OPTIONAL
                .iter()
                .find(|o| o.1 == key)
                .map_or("sensing", |o| o.0);
            if let Some(toml::Value::Array(items)) = table.get_mut(list)
                && !items.is_empty()
            {
                let n = items.len();
                if let Some(cable) = items[k % n].as_table_mut() {
                    cable.insert(key.into(), toml::Value::Float(x));
                }
            }
        }
        Mutation::Text(key, text) => {
            let text = if text == "fine name" && key == "description" {
                "x".repeat(2000)
            } else {
                text.to_string()
            };
            table.insert(key.into(), toml::Value::String(text));
        }
        Mutation::Gravity(n) => {
            if let Some(toml::Value::Table(env)) = table.get_mut("environment") {
                env.insert(
                    "gravity_mps2".into(),
                    toml::Value::Array(vec![toml::Value::Float(-1.0); n]),
                );
            }
        }
        Mutation::Duplicate(actuating, k) => {
            let list = if actuating { "actuating" } else { "sensing" };
            if let Some(toml::Value::Array(items)) = table.get_mut(list)
                && !items.is_empty()
            {
                let copy = items[k % items.len()].clone();
                items.push(copy);
            }
        }
    }
}

/// Every key a profile has, for "the message names a key".
const KEYS: [&str; 28] = [
    "gain",
    "offset_mm",
    "model_error_mm",
    "estimation",
    "pull_threshold_chi2",
    "name",
    "description",
    "max_tension_n",
    "disks",
    "count",
    "spacing_mm",
    "mass_kg",
    "core",
    "youngs_modulus_pa",
    "shear_modulus_pa",
    "second_moment_m4",
    "polar_moment_m4",
    "environment",
    "gravity_mps2",
    "friction_coefficient",
    "actuating",
    "sensing",
    "radius_mm",
    "angle_deg",
    "end_disk",
    "counts_per_mm",
    "measurement",
    "noise_mm",
];

#[test]
fn mutated_builtins_are_refused_naming_a_key_or_work() {
    let mut rng = Rng::raw(0x22_9F0);
    for _ in 0..1200 {
        let which = rng.below(3);
        let mutations: Vec<Mutation> = (0..rng.within(1, 3)).map(|_| mutation(&mut rng)).collect();
        if let Err(e) = mutated_case(which, &mutations) {
            panic!("{e}");
        }
    }
}

/// One case of [`mutated_builtins_are_refused_naming_a_key_or_work`]: built-in profile `which`
/// with `mutations` applied.
fn mutated_case(which: usize, mutations: &[Mutation]) -> Result<(), String> {
    let mut table: toml::Table = toml::from_str(BUILTIN_PROFILES[which].1).unwrap();
    for m in mutations {
        apply(&mut table, m);
    }
    let text = toml::to_string(&table).unwrap();
    let loaded = std::panic::catch_unwind(|| Profile::from_toml_str(&text, "mutated.toml"));
    let loaded = loaded.map_err(|_| format!("panic loading {text}"))?;
    match loaded {
        Err(e) => {
            let msg = e.to_string();
            ensure!(
                e.key().is_some() || KEYS.iter().any(|k| msg.contains(k)),
                "no key named: {msg}"
            );
            ensure!(!msg.contains('\n'), "one line: {msg}");
        }
        Ok(p) => {
            // What loads is text for one line and small enough to estimate (issue 22).
            ensure!(
                !p.name
                    .chars()
                    .chain(p.description.chars())
                    .any(char::is_control),
                "{mutations:?}: a control character in the name or description"
            );
            ensure!(
                p.sensing.len() <= cablescope::model::profile::MAX_SENSING,
                "{} sensing cables",
                p.sensing.len()
            );
            ensure!(
                p.actuating.len() <= 9,
                "{} actuating cables",
                p.actuating.len()
            );
            let run = std::panic::catch_unwind(|| works(&p, true));
            ensure!(
                run.is_ok(),
                "{mutations:?} loads but does not work:\n{text}"
            );
        }
    }
    Ok(())
}
