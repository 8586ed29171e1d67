//! Every number of the scenario file has a range (docs/scenario-bounds.md),
//! and a run that would need too much memory or time is refused before it
//! starts, with the limit in the message. One test per defect of issue 12.

use escapefield_scenario::bounds::*;
use escapefield_scenario::*;

/// Three lines: a valid minimal scenario. Lines added after it start at line 4.
const HEAD: &str = "name = \"bad\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n";

fn with(extra: &str) -> String {
    format!("{HEAD}{extra}")
}

/// Top-level keys must come before the first table header: `extra` is line 1.
fn top(extra: &str) -> String {
    format!("{extra}{HEAD}")
}

/// Parses `text`, which must be refused at `line` for `key` with a message
/// containing every one of `says`.
fn refused_at(text: &str, line: usize, key: &str, says: &[&str]) -> ScenarioError {
    let e = match parse_str(text, "bad.toml") {
        Ok(_) => panic!("accepted, expected an error at line {line} for {key}"),
        Err(e) => e,
    };
    assert_eq!((e.line, e.key.as_str()), (line, key), "wrong place: {e}");
    for s in says {
        assert!(e.message.contains(s), "message lacks {s:?}: {e}");
    }
    assert!(
        e.to_string()
            .starts_with(&format!("bad.toml:{line}:{}: key `{key}`: ", e.column)),
        "{e}"
    );
    e
}

fn accepted(text: &str) -> Scenario {
    match parse_str(text, "ok.toml") {
        Ok(s) => s,
        Err(e) => panic!("refused: {e}\n{text}"),
    }
}

#[test]
fn azimuth_step_of_1e_minus_9_is_refused_not_an_abort() {
    refused_at(
        &with("[sensor]\nazimuth_step_deg = 1e-9\n"),
        5,
        "sensor.azimuth_step_deg",
        &["must be in [0.1, 360], got 1e-9 deg"],
    );
}

#[test]
fn elevation_step_of_1e_minus_9_is_refused_not_an_abort() {
    refused_at(
        &with("[sensor]\nelevation_step_deg = 1e-9\n"),
        5,
        "sensor.elevation_step_deg",
        &["must be in [0.1, 180]"],
    );
}

#[test]
fn elevation_step_of_1e_minus_4_is_refused_not_grown_past_7_gb() {
    refused_at(
        &with("[sensor]\nelevation_step_deg = 1e-4\n"),
        5,
        "sensor.elevation_step_deg",
        &["must be in [0.1, 180]"],
    );
}

#[test]
fn duration_of_1e7_s_is_refused_not_an_abort() {
    refused_at(
        &top("duration_s = 1e7\n"),
        1,
        "duration_s",
        &["must be at most 3600 s, got 10000000"],
    );
}

#[test]
fn duration_of_1e5_s_is_refused_not_run_on() {
    refused_at(
        &top("duration_s = 1e5\n"),
        1,
        "duration_s",
        &["must be at most 3600 s"],
    );
}

#[test]
fn report_period_of_1e_minus_9_s_is_refused_not_a_memory_growth_without_end() {
    refused_at(
        &with("[follow]\nreport_period_s = 1e-9\n"),
        5,
        "follow.report_period_s",
        &["must be in [0.001, 60]"],
    );
}

#[test]
fn control_rate_of_1e_minus_9_hz_is_refused_not_one_step_and_completed() {
    refused_at(
        &with("[drone]\ncontrol_rate_hz = 1e-9\n"),
        5,
        "drone.control_rate_hz",
        &["must be in [1, 1000]", "Hz"],
    );
}

#[test]
fn wind_mean_of_1e308_is_refused_not_reported_completed() {
    refused_at(
        &with("[wind]\nmean_mps = [1e308, 0, 0]\n"),
        5,
        "wind.mean_mps[0]",
        &["must be in [-40, 40], got 1e308 m/s"],
    );
    // each component within the limit, the speed not
    refused_at(
        &with("[wind]\nmean_mps = [30.0, 30.0, 0.0]\n"),
        5,
        "wind.mean_mps",
        &["at most 40 m/s"],
    );
}

#[test]
fn gust_std_of_1e308_is_refused_not_reported_completed() {
    refused_at(
        &with("[wind]\ngust_std_mps = 1e308\n"),
        5,
        "wind.gust_std_mps",
        &["must be at most 20 m/s"],
    );
}

#[test]
fn obstacle_velocity_of_minus_1e307_is_refused_not_a_figure_hang() {
    let o = "[[obstacle]]\nshape = \"sphere\"\ncenter = [150.0, 0.0, 10.0]\nradius_m = 0.5\n\
             velocity_mps = [-1e307, 0, 0]\n";
    refused_at(
        &with(o),
        8,
        "obstacle[0].velocity_mps[0]",
        &["must be in [-100, 100], got -1e307"],
    );
}

#[test]
fn non_utf8_bytes_on_line_18_are_reported_at_line_18_not_1() {
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n");
    for i in 0..13 {
        bytes.extend_from_slice(format!("# comment {i}\n").as_bytes());
    }
    // lines 1-3, 4-16 comments, 17 a header, 18 the bad line
    bytes.extend_from_slice(b"[drone]\nradius_m = 0.3 # \xff\xfe\n");
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("non-utf8-line-18.toml");
    std::fs::write(&path, &bytes).unwrap();
    let e = load(&path).unwrap_err();
    assert_eq!((e.line, e.column), (18, 18), "{e}");
    assert_eq!(e.key, "drone.radius_m", "{e}");
    assert!(e.message.contains("not UTF-8"), "{e}");
}

/// One key: its text on a line of its own in `table` ("" for the top level),
/// a value just past its bound and the bound itself.
struct Case {
    table: &'static str,
    key: &'static str,
    past: &'static str,
    limit: &'static str,
}

const fn c(
    table: &'static str,
    key: &'static str,
    past: &'static str,
    limit: &'static str,
) -> Case {
    Case {
        table,
        key,
        past,
        limit,
    }
}

/// Every number of the file just past its documented bound, and at it.
const CASES: &[Case] = &[
    c("", "duration_s", "3600.5", "3600.0"),
    c(
        "world",
        "origin_lat_lon_alt",
        "[47.0, 8.0, 9001.0]",
        "[47.0, 8.0, 9000.0]",
    ),
    c(
        "world",
        "origin_lat_lon_alt",
        "[47.0, 8.0, -501.0]",
        "[47.0, 8.0, -500.0]",
    ),
    c(
        "drone",
        "start",
        "[100000.5, 0.0, 0.0]",
        "[-100000.0, 0.0, 0.0]",
    ),
    c("drone", "radius_m", "5.01", "5.0"),
    c("drone", "min_altitude_m", "10000.5", "10.0"),
    c("drone", "max_altitude_m", "10000.5", "10000.0"),
    c("drone", "clearance_m", "100.5", "100.0"),
    c("drone", "sideways_speed_mps", "50.5", "50.0"),
    c("drone", "max_speed_mps", "50.5", "50.0"),
    c("drone", "climb_speed_mps", "20.5", "20.0"),
    c("drone", "descent_speed_mps", "20.5", "20.0"),
    c("drone", "max_accel_mps2", "50.5", "50.0"),
    c("drone", "max_tilt_deg", "90.0", "89.9"),
    c("drone", "control_rate_hz", "1000.5", "1000.0"),
    c("drone", "control_rate_hz", "0.99", "1.0"),
    c(
        "follow",
        "offset_m",
        "[0.0, 0.0, 1000.5]",
        "[0.0, 0.0, 1000.0]",
    ),
    c("follow", "report_period_s", "60.5", "60.0"),
    c("follow", "report_period_s", "0.0009", "0.001"),
    c("follow", "report_latency_s", "10.5", "10.0"),
    c("follow", "report_loss", "1.01", "1.0"),
    c("follow", "report_noise_m", "100.5", "100.0"),
    c("sensor", "range_m", "1000.5", "1000.0"),
    c("sensor", "rate_hz", "100.5", "100.0"),
    c("sensor", "rate_hz", "0.09", "0.1"),
    c("sensor", "azimuth_fov_deg", "360.5", "360.0"),
    c("sensor", "azimuth_step_deg", "0.09", "0.5"),
    c("sensor", "azimuth_step_deg", "360.5", "360.0"),
    c("sensor", "elevation_deg", "[-90.5, 0.0]", "[-90.0, 90.0]"),
    c("sensor", "elevation_step_deg", "0.09", "0.5"),
    c("sensor", "elevation_step_deg", "180.5", "180.0"),
    c("sensor", "noise_std_m", "10.5", "10.0"),
    c("sensor", "dropout", "1.01", "1.0"),
    c("wind", "mean_mps", "[0.0, 0.0, 40.5]", "[0.0, 0.0, 40.0]"),
    c("wind", "gust_std_mps", "20.5", "20.0"),
    c("gme", "speed_mps", "40.5", "40.0"),
    c("gme", "max_accel_mps2", "20.5", "20.0"),
    c("gme", "turn_radius_m", "10000.5", "10000.0"),
    c("gme", "speed_profile", "[[3600.5, 5.0]]", "[[3600.0, 5.0]]"),
];

#[test]
fn every_key_is_refused_just_past_its_bound_and_accepted_at_it() {
    for case in CASES {
        let line = |v: &str| {
            if case.table.is_empty() {
                top(&format!("{} = {v}\n", case.key))
            } else if case.table == "gme" {
                format!(
                    "name = \"b\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n{} = {v}\n",
                    case.key
                )
            } else {
                with(&format!("[{}]\n{} = {v}\n", case.table, case.key))
            }
        };
        let bad = line(case.past);
        let e = match parse_str(&bad, "bad.toml") {
            Ok(_) => panic!("{}.{} = {} accepted", case.table, case.key, case.past),
            Err(e) => e,
        };
        let dotted = if case.table.is_empty() {
            case.key.to_string()
        } else {
            format!("{}.{}", case.table, case.key)
        };
        assert!(e.key.starts_with(&dotted), "{dotted}: wrong key: {e}");
        accepted(&line(case.limit));
    }
}

/// A scenario with one obstacle given by `body` (lines after `[[obstacle]]`).
fn obstacle(body: &str) -> String {
    with(&format!("[[obstacle]]\n{body}"))
}

#[test]
fn every_obstacle_number_is_refused_just_past_its_bound_and_accepted_at_it() {
    let sphere = |c: &str, r: &str| format!("shape = \"sphere\"\ncenter = {c}\nradius_m = {r}\n");
    let cases: &[(String, String, &str)] = &[
        (
            sphere("[100000.5, 0.0, 0.0]", "1.0"),
            sphere("[100000.0, 0.0, 0.0]", "1.0"),
            "obstacle[0].center[0]",
        ),
        (
            sphere("[50000.0, 0.0, 0.0]", "10000.5"),
            sphere("[50000.0, 0.0, 0.0]", "10000.0"),
            "obstacle[0].radius_m",
        ),
        (
            "shape = \"cylinder\"\ncenter = [50.0, 0.0, 0.0]\nradius_m = 1.0\nlength_m = 10000.5\n"
                .into(),
            "shape = \"cylinder\"\ncenter = [50.0, 0.0, 0.0]\nradius_m = 1.0\nlength_m = 10000.0\n"
                .into(),
            "obstacle[0].length_m",
        ),
        (
            "shape = \"cylinder\"\ncenter = [50.0, 0.0, 0.0]\nradius_m = 1.0\nlength_m = 2.0\naxis = [1e7, 0.0, 0.0]\n"
                .into(),
            "shape = \"cylinder\"\ncenter = [50.0, 0.0, 0.0]\nradius_m = 1.0\nlength_m = 2.0\naxis = [1e6, 0.0, 0.0]\n"
                .into(),
            "obstacle[0].axis[0]",
        ),
        (
            "shape = \"box\"\ncenter = [50.0, 0.0, 0.0]\nsize_m = [1.0, 10000.5, 1.0]\n".into(),
            "shape = \"box\"\ncenter = [50.0, 0.0, 0.0]\nsize_m = [1.0, 10000.0, 1.0]\n".into(),
            "obstacle[0].size_m[1]",
        ),
        (
            "shape = \"box\"\ncenter = [50.0, 0.0, 0.0]\nsize_m = [1.0, 1.0, 1.0]\nyaw_deg = 360.5\n"
                .into(),
            "shape = \"box\"\ncenter = [50.0, 0.0, 0.0]\nsize_m = [1.0, 1.0, 1.0]\nyaw_deg = -360.0\n"
                .into(),
            "obstacle[0].yaw_deg",
        ),
        (
            format!("{}velocity_mps = [0.0, 100.5, 0.0]\n", sphere("[50.0, 0.0, 5.0]", "1.0")),
            format!("{}velocity_mps = [0.0, -100.0, 0.0]\n", sphere("[50.0, 0.0, 5.0]", "1.0")),
            "obstacle[0].velocity_mps[1]",
        ),
        (
            format!(
                "{}path = [[50.0, 0.0, 5.0], [50.0, 100000.5, 5.0]]\n",
                sphere("[50.0, 0.0, 5.0]", "1.0")
            ),
            format!(
                "{}path = [[50.0, 0.0, 5.0], [50.0, 100000.0, 5.0]]\n",
                sphere("[50.0, 0.0, 5.0]", "1.0")
            ),
            "obstacle[0].path[1][1]",
        ),
        (
            format!(
                "{}path = [[50.0, 0.0, 5.0], [60.0, 0.0, 5.0]]\nspeed_mps = 100.5\n",
                sphere("[50.0, 0.0, 5.0]", "1.0")
            ),
            format!(
                "{}path = [[50.0, 0.0, 5.0], [60.0, 0.0, 5.0]]\nspeed_mps = 100.0\n",
                sphere("[50.0, 0.0, 5.0]", "1.0")
            ),
            "obstacle[0].speed_mps",
        ),
    ];
    for (bad, good, key) in cases {
        let e = parse_str(&obstacle(bad), "bad.toml").expect_err(key);
        assert_eq!(e.key, *key, "{e}");
        accepted(&obstacle(good));
    }
    // the GME's path too
    let e = parse_str(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [100000.5, 0.0]]\n",
        "bad.toml",
    )
    .unwrap_err();
    assert_eq!(e.key, "gme.path[1][0]", "{e}");
}

#[test]
fn a_path_of_more_than_100000_points_is_refused() {
    let points: Vec<String> = (0..=MAX_PATH_POINTS)
        .map(|i| format!("[{}.0, 0.0]", i % 1000))
        .collect();
    let text = format!("name = \"x\"\n[gme]\npath = [{}]\n", points.join(", "));
    refused_at(&text, 3, "gme.path", &["at most 100000"]);
}

#[test]
fn a_lidar_denser_than_300000_beams_per_scan_is_refused_with_the_limit() {
    // 3600 beams a ring x 181 rings = 651,600 beams
    let e = refused_at(
        &with("[sensor]\nazimuth_step_deg = 0.1\nelevation_step_deg = 0.5\n"),
        5,
        "sensor.azimuth_step_deg",
        &["651600 beams per scan", "the limit is 300000"],
    );
    assert!(e.message.contains("300000"), "{e}");
    // the finer of the two steps is named
    refused_at(
        &with("[sensor]\nazimuth_step_deg = 0.5\nelevation_step_deg = 0.1\n"),
        6,
        "sensor.elevation_step_deg",
        &["beams per scan", "the limit is 300000"],
    );
}

#[test]
fn a_log_of_more_than_a_million_rows_is_refused_with_the_limit() {
    // 3600 s at 1 kHz: 3.6 million rows
    refused_at(
        &format!("duration_s = 3600.0\n{HEAD}[drone]\ncontrol_rate_hz = 1000.0\n"),
        6,
        "drone.control_rate_hz",
        &["3600001 rows", "the limit is 1000000 rows (about 1000 MB)"],
    );
    // at the default rate the duration drives it: 3600 s x 20 Hz = 72,001 rows is fine
    accepted(&top("duration_s = 3600.0\n"));
}

#[test]
fn more_than_ten_billion_beams_in_a_run_are_refused_with_the_limit() {
    // 720 x 181 = 130,320 beams at 100 Hz for an hour: 4.7e10 beams
    refused_at(
        &format!(
            "duration_s = 3600.0\n{HEAD}[sensor]\nrate_hz = 100.0\nazimuth_step_deg = 0.5\nelevation_step_deg = 0.5\n"
        ),
        6,
        "sensor.rate_hz",
        &["lidar beams", "the limit is 10000000000 beams"],
    );
}

fn spheres(n: usize) -> String {
    (0..n)
        .map(|i| {
            format!(
                "[[obstacle]]\nshape = \"sphere\"\ncenter = [{}.0, {}.0, 5.0]\nradius_m = 1.0\n",
                50 + (i % 100) * 10,
                (i / 100) * 10
            )
        })
        .collect()
}

#[test]
fn more_than_10000_obstacles_are_refused_with_the_limit() {
    let e = parse_str(&with(&spheres(MAX_OBSTACLES + 1)), "bad.toml").unwrap_err();
    assert_eq!(e.key, "obstacle", "{e}");
    assert!(e.message.contains("10001 obstacles; at most 10000"), "{e}");
    accepted(&with(&spheres(MAX_OBSTACLES)));
}

#[test]
fn ten_thousand_obstacles_for_an_hour_are_refused_as_too_many_obstacle_checks() {
    // 1.8 million physics steps x 10,000 obstacles
    let e = parse_str(
        &format!("duration_s = 3600.0\n{HEAD}{}", spheres(MAX_OBSTACLES)),
        "bad.toml",
    )
    .unwrap_err();
    assert_eq!((e.line, e.key.as_str()), (1, "duration_s"), "{e}");
    assert!(e.message.contains("the limit is 5000000000"), "{e}");
}

#[test]
fn the_estimate_of_the_default_scenario_counts_its_beams_rows_and_steps() {
    let s = accepted(HEAD);
    let e = estimate(&s);
    assert_eq!(e.beams_per_scan, 360 * 31);
    assert_eq!(e.log_rows, 60 * 20 + 1);
    assert_eq!(e.physics_steps, 30_000);
    assert_eq!(e.scans, 601);
    assert_eq!(e.obstacle_checks, 0);
}

#[test]
fn every_scenario_file_of_the_repository_loads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut dirs = vec![root];
    let mut count = 0;
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|e| e == "toml") {
                if let Err(e) = load(&p) {
                    panic!("{e}");
                }
                count += 1;
            }
        }
    }
    assert!(count >= 8, "only {count} scenario files found");
}

#[test]
fn shield_numbers_out_of_range_are_refused_at_their_line() {
    refused_at(
        &with("[shield]\nbrake_fraction = 0.0\n"),
        5,
        "shield.brake_fraction",
        &["(0, 1]"],
    );
    refused_at(
        &with("[shield]\nenabled = true\nreaction_s = -1.0\n"),
        6,
        "shield.reaction_s",
        &["zero or positive"],
    );
    refused_at(
        &with("[shield]\nspeed = 1.0\n"),
        5,
        "shield.speed",
        &["unknown key"],
    );
    let s = accepted(&with("[shield]\nenabled = true\nsensor_range_m = 30.0\n"));
    assert!(s.shield.enabled);
    assert_eq!(s.shield.sensor_range_m, Some(30.0));
}

#[test]
fn fault_windows_are_read_checked_and_written_back() {
    let s = accepted(&with(
        "[follow]\nreport_outages_s = [[10.0, 13.0], [40.5, 41.0]]\noutlier_fraction = 0.01\noutlier_m = 30.0\nreport_latency_jitter_s = 0.05\n[sensor]\noutages_s = [[20.0, 21.0]]\n",
    ));
    assert_eq!(s.follow.report_outages_s, vec![[10.0, 13.0], [40.5, 41.0]]);
    assert_eq!(s.sensor.outages_s, vec![[20.0, 21.0]]);
    assert_eq!(s.follow.outlier_fraction, 0.01);
    assert_eq!(s.follow.report_latency_jitter_s, 0.05);
    assert!(in_windows(&s.sensor.outages_s, 20.5));
    assert!(!in_windows(&s.sensor.outages_s, 21.5));
    let again = parse_str(&to_toml_string(&s), "again.toml").expect("written back");
    assert_eq!(again, s);
    // Without them: none, and nothing is written for them.
    let plain = accepted(&with(""));
    assert!(plain.sensor.outages_s.is_empty() && plain.follow.report_outages_s.is_empty());
    assert!(!to_toml_string(&plain).contains("outages_s"));
}

#[test]
fn a_fault_window_that_ends_before_it_starts_or_past_the_longest_run_is_refused() {
    refused_at(
        &with("[sensor]\noutages_s = [[20.0, 19.0]]\n"),
        5,
        "sensor.outages_s[0]",
        &["must end after it starts", "[20, 19]"],
    );
    refused_at(
        &with("[follow]\nreport_outages_s = [[10.0, 1e9]]\n"),
        5,
        "follow.report_outages_s[0][1]",
        &["3600"],
    );
    refused_at(
        &with("[follow]\noutlier_fraction = 1.5\n"),
        5,
        "follow.outlier_fraction",
        &["1.5"],
    );
    refused_at(
        &with("[follow]\nreport_latency_jitter_s = -0.1\n"),
        5,
        "follow.report_latency_jitter_s",
        &["-0.1"],
    );
}
