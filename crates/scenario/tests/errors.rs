//! Every kind of bad input is refused with the file, the line and the dotted key.

use escapefield_scenario::*;

/// Three lines: a valid minimal scenario. Lines added after it start at line 4.
const HEAD: &str = "name = \"bad\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n";

/// Parses `text`, which must be refused at `line` for `key` with a message containing `says`.
fn refused_at(text: &str, line: usize, key: &str, says: &str) -> ScenarioError {
    let e = match parse_str(text, "bad.toml") {
        Ok(s) => panic!("accepted, expected an error at line {line} for {key}: {s:?}"),
        Err(e) => e,
    };
    assert_eq!((e.line, e.key.as_str()), (line, key), "wrong place: {e}");
    assert!(e.message.contains(says), "message lacks {says:?}: {e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("bad.toml:{line}:{}: key `{key}`: ", e.column)),
        "{shown}"
    );
    e
}

fn with(extra: &str) -> String {
    format!("{HEAD}{extra}")
}

/// Top-level keys must come before the first table header: `extra` is line 1.
fn top(extra: &str) -> String {
    format!("{extra}{HEAD}")
}

#[test]
fn negative_radius_reads_like_the_documented_example() {
    let e = refused_at(
        &with("[drone]\nradius_m = -0.3\n"),
        5,
        "drone.radius_m",
        "must be positive",
    );
    assert_eq!(e.column, 1);
    assert_eq!(
        e.to_string(),
        "bad.toml:5:1: key `drone.radius_m`: must be positive, got -0.3"
    );
}

#[test]
fn unknown_keys_name_the_key_and_its_table() {
    refused_at(
        &top("colour = \"red\"\n"),
        1,
        "colour",
        "unknown key `colour` at the top level",
    );
    refused_at(
        &with("[drone]\nradius = 0.3\n"),
        5,
        "drone.radius",
        "unknown key `radius` in table `drone`",
    );
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\nspeed = 3.0\n",
        4,
        "gme.speed",
        "in table `gme`",
    );
    refused_at(
        &with("[sensor.extra]\na = 1\n"),
        4,
        "sensor.extra",
        "unknown key `extra`",
    );
    let obstacles = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 10.0]\nradius_m = 1.0\n\
                     [[obstacle]]\nshape = \"sphere\"\ncenter = [60.0, 0.0, 10.0]\nradius_m = 1.0\n\
                     [[obstacle]]\nshape = \"sphere\"\ncenter = [70.0, 0.0, 10.0]\nradious_m = 1.0\n";
    // lines 4-7, 8-11, 12-15: the typo is on line 15, in the third obstacle (index 2)
    refused_at(
        &with(obstacles),
        15,
        "obstacle[2].radious_m",
        "unknown key `radious_m` in table `obstacle[2]`",
    );
}

#[test]
fn wrong_types_are_refused() {
    refused_at(
        &top("duration_s = \"60\"\n"),
        1,
        "duration_s",
        "expected a number, got a string",
    );
    refused_at(
        &with("[follow]\nclimb_first = 1\n"),
        5,
        "follow.climb_first",
        "expected a boolean",
    );
    refused_at(
        &top("seed = 1.5\n"),
        1,
        "seed",
        "expected an integer, got a float",
    );
    refused_at(&top("seed = -1\n"), 1, "seed", "must be an integer in [0, ");
    refused_at(
        &with("[drone]\nstart = [0.0, 0.0]\n"),
        5,
        "drone.start",
        "expected an array of 3 numbers, got 2 items",
    );
    refused_at(
        &with("[drone]\nstart = [0.0, \"a\", 0.0]\n"),
        5,
        "drone.start[1]",
        "expected a number",
    );
    refused_at(
        &with("[drone]\ndynamics = \"helicopter\"\n"),
        5,
        "drone.dynamics",
        "must be one of \"quadrotor\", \"point-mass\"",
    );
    refused_at(
        &with("[sensor]\nkind = \"radar\"\n"),
        5,
        "sensor.kind",
        "got \"radar\"",
    );
    refused_at(
        &with("[follow]\nyaw = 3\n"),
        5,
        "follow.yaw",
        "expected a string",
    );
    refused_at(&top("wind = 3\n"), 1, "wind", "expected a table");
    refused_at(&top("planner = 3\n"), 1, "planner", "expected a table");
    refused_at(
        &with("[planner]\nescape = 3\n"),
        5,
        "planner.escape",
        "expected a table",
    );
    refused_at(&top("obstacle = 3\n"), 1, "obstacle", "expected an array");
    refused_at(&top("name2 = 1\n"), 1, "name2", "unknown key");
    refused_at(
        "name = 5\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\n",
        1,
        "name",
        "expected a string",
    );
}

#[test]
fn nan_and_infinity_are_refused_anywhere() {
    refused_at(
        &with("[drone]\nradius_m = nan\n"),
        5,
        "drone.radius_m",
        "must be a finite number, got nan",
    );
    refused_at(&top("duration_s = inf\n"), 1, "duration_s", "got inf");
    refused_at(
        &with("[wind]\nmean_mps = [1.0, -inf, 0.0]\n"),
        5,
        "wind.mean_mps[1]",
        "got -inf",
    );
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [+nan, 0.0]]\n",
        3,
        "gme.path[1][0]",
        "got +nan",
    );
    refused_at(
        &with("[planner.escape]\nk6 = nan\n"),
        5,
        "planner.escape.k6",
        "finite",
    );
}

#[test]
fn non_positive_sizes_speeds_rates_and_steps_are_refused() {
    refused_at(
        &top("duration_s = 0.0\n"),
        1,
        "duration_s",
        "must be positive, got 0",
    );
    refused_at(
        &with("[drone]\nmax_speed_mps = 0\n"),
        5,
        "drone.max_speed_mps",
        "must be positive",
    );
    refused_at(
        &with("[drone]\ncontrol_rate_hz = -20.0\n"),
        5,
        "drone.control_rate_hz",
        "must be positive",
    );
    refused_at(
        &with("[drone]\nmax_tilt_deg = 90.0\n"),
        5,
        "drone.max_tilt_deg",
        "must be in (0, 90)",
    );
    refused_at(
        &with("[follow]\nreport_period_s = 0.0\n"),
        5,
        "follow.report_period_s",
        "must be positive",
    );
    refused_at(
        &with("[follow]\nreport_latency_s = -0.1\n"),
        5,
        "follow.report_latency_s",
        "zero or positive",
    );
    refused_at(
        &with("[sensor]\nrate_hz = 0.0\n"),
        5,
        "sensor.rate_hz",
        "must be positive",
    );
    refused_at(
        &with("[sensor]\nazimuth_step_deg = 0.0\n"),
        5,
        "sensor.azimuth_step_deg",
        "must be positive, got 0",
    );
    refused_at(
        &with("[sensor]\nrange_m = -40.0\n"),
        5,
        "sensor.range_m",
        "must be positive",
    );
    refused_at(
        &with("[sensor]\nelevation_deg = [10.0, -10.0]\n"),
        5,
        "sensor.elevation_deg",
        "must not exceed",
    );
    refused_at(
        &with("[wind]\ngust_std_mps = -1.0\n"),
        5,
        "wind.gust_std_mps",
        "zero or positive",
    );
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\nspeed_mps = 0.0\n",
        4,
        "gme.speed_mps",
        "must be in (0, 40]",
    );
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\nturn_radius_m = -1.0\n",
        4,
        "gme.turn_radius_m",
        "zero or positive",
    );
    let box_ =
        "[[obstacle]]\nshape = \"box\"\ncenter = [50.0, 0.0, 5.0]\nsize_m = [10.0, 0.0, 10.0]\n";
    refused_at(
        &with(box_),
        7,
        "obstacle[0].size_m[1]",
        "must be positive, got 0",
    );
    let cyl = "[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 2.0\nlength_m = -1.0\n";
    refused_at(&with(cyl), 8, "obstacle[0].length_m", "must be positive");
    let sph = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 0.0\n";
    refused_at(&with(sph), 7, "obstacle[0].radius_m", "must be positive");
    let moving = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\n\
                  path = [[50.0, 0.0, 5.0], [60.0, 0.0, 5.0]]\nspeed_mps = 0.0\n";
    refused_at(
        &with(moving),
        9,
        "obstacle[0].speed_mps",
        "must be positive",
    );
}

#[test]
fn probabilities_outside_zero_one_are_refused() {
    refused_at(
        &with("[follow]\nreport_loss = 1.5\n"),
        5,
        "follow.report_loss",
        "probability in [0, 1], got 1.5",
    );
    refused_at(
        &with("[sensor]\ndropout = -0.1\n"),
        5,
        "sensor.dropout",
        "probability in [0, 1], got -0.1",
    );
}

#[test]
fn zero_axis_is_refused() {
    let cyl = "[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 2.0\nlength_m = 4.0\n\
               axis = [0.0, 0.0, 0.0]\n";
    refused_at(&with(cyl), 9, "obstacle[0].axis", "non-zero");
}

#[test]
fn min_altitude_above_max_altitude_is_refused() {
    refused_at(
        &with("[drone]\nmin_altitude_m = 50.0\nmax_altitude_m = 40.0\n"),
        5,
        "drone.min_altitude_m",
        "must not exceed max_altitude_m (40)",
    );
    // against the default maximum of 120 m
    refused_at(
        &with("[drone]\n\nmin_altitude_m = 130.0\n"),
        6,
        "drone.min_altitude_m",
        "(120)",
    );
}

#[test]
fn gme_path_of_fewer_than_two_points_is_refused() {
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0]]\n",
        3,
        "gme.path",
        "needs at least 2 points, got 1",
    );
    refused_at("name = \"x\"\n[gme]\npath = []\n", 3, "gme.path", "got 0");
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [5.0, 0.0]]\n",
        3,
        "gme.path",
        "no length",
    );
    refused_at(
        "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [1.0, 2.0, 3.0]]\n",
        3,
        "gme.path[1]",
        "2 numbers",
    );
}

#[test]
fn speed_profile_must_increase_in_time_with_speeds_in_range() {
    let gme = "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\n";
    refused_at(
        &format!("{gme}speed_profile = [[0.0, 5.0], [10.0, 8.0], [10.0, 9.0]]\n"),
        4,
        "gme.speed_profile[2]",
        "times must increase strictly, got 10 after 10",
    );
    refused_at(
        &format!("{gme}speed_profile = [[0.0, 5.0], [10.0, 41.0]]\n"),
        4,
        "gme.speed_profile[1]",
        "speed must be in (0, 40], got 41",
    );
    refused_at(
        &format!("{gme}speed_profile = [[0.0, 0.0]]\n"),
        4,
        "gme.speed_profile[0]",
        "got 0",
    );
    refused_at(
        &format!("{gme}speed_profile = [[-1.0, 5.0]]\n"),
        4,
        "gme.speed_profile[0]",
        "negative",
    );
    refused_at(
        &format!("{gme}speed_profile = []\n"),
        4,
        "gme.speed_profile",
        "at least 1",
    );
}

#[test]
fn gme_start_off_the_first_path_point_is_refused() {
    let text = "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\nstart = [0.0, 0.0, 0.0]\n";
    refused_at(
        text,
        4,
        "gme.start",
        "must lie on the first path point [5, 0], got [0, 0]",
    );
    let text = "name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\nstart = [5.0, 0.0, 1.0]\n";
    refused_at(text, 4, "gme.start", "z must be 0");
    // on it: accepted, in both forms
    for start in ["[5.0, 0.0, 0.0]", "[5.0, 0.0]"] {
        let ok =
            format!("name = \"x\"\n[gme]\npath = [[5.0, 0.0], [800.0, 0.0]]\nstart = {start}\n");
        assert!(parse_str(&ok, "ok.toml").is_ok(), "{start}");
    }
}

#[test]
fn obstacle_paths_need_two_points_and_exclude_velocity() {
    let short = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\n\
                 path = [[50.0, 0.0, 5.0]]\n";
    refused_at(
        &with(short),
        8,
        "obstacle[0].path",
        "needs at least 2 points, got 1",
    );
    let both = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\n\
                velocity_mps = [1.0, 0.0, 0.0]\npath = [[50.0, 0.0, 5.0], [60.0, 0.0, 5.0]]\n";
    refused_at(&with(both), 8, "obstacle[0].velocity_mps", "not both");
    let off = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\n\
               path = [[51.0, 0.0, 5.0], [60.0, 0.0, 5.0]]\n";
    refused_at(
        &with(off),
        8,
        "obstacle[0].path",
        "must be the obstacle's center",
    );
    let lone_speed = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\nspeed_mps = 2.0\n";
    refused_at(
        &with(lone_speed),
        8,
        "obstacle[0].speed_mps",
        "only applies",
    );
}

#[test]
fn missing_required_keys_are_refused() {
    refused_at(
        "[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\n",
        1,
        "name",
        "missing required key `name` at the top level",
    );
    refused_at(
        "name = \"x\"\n",
        1,
        "gme.path",
        "missing required key `gme.path`",
    );
    refused_at(
        "name = \"x\"\n\n[gme]\nspeed_mps = 3.0\n",
        3,
        "gme.path",
        "missing required key `path` in table `gme`",
    );
    refused_at(
        &with("[[obstacle]]\ncenter = [50.0, 0.0, 5.0]\n"),
        4,
        "obstacle[0].shape",
        "missing required key `shape`",
    );
    refused_at(
        &with("[[obstacle]]\nshape = \"sphere\"\nradius_m = 1.0\n"),
        4,
        "obstacle[0].center",
        "missing",
    );
    let cyl = "[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 2.0\n";
    refused_at(
        &with(cyl),
        4,
        "obstacle[0].length_m",
        "missing required key `length_m` in table `obstacle[0]`",
    );
    let cyl = "[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 5.0]\nlength_m = 2.0\n";
    refused_at(&with(cyl), 4, "obstacle[0].radius_m", "missing");
    refused_at(
        &with("[[obstacle]]\nshape = \"box\"\ncenter = [50.0, 0.0, 5.0]\n"),
        4,
        "obstacle[0].size_m",
        "missing",
    );
    refused_at(
        &with("[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\n"),
        4,
        "obstacle[0].radius_m",
        "missing",
    );
    refused_at(
        &with("[[obstacle]]\nshape = \"cone\"\ncenter = [50.0, 0.0, 5.0]\n"),
        5,
        "obstacle[0].shape",
        "got \"cone\"",
    );
}

#[test]
fn keys_of_another_shape_are_refused() {
    let sph = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\nsize_m = [1.0, 1.0, 1.0]\n";
    refused_at(
        &with(sph),
        8,
        "obstacle[0].size_m",
        "is not a key of a sphere (a sphere takes: radius_m)",
    );
    let b = "[[obstacle]]\nshape = \"box\"\ncenter = [50.0, 0.0, 5.0]\nsize_m = [1.0, 1.0, 1.0]\naxis = [1.0, 0.0, 0.0]\n";
    refused_at(&with(b), 8, "obstacle[0].axis", "is not a key of a box");
    let c = "[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\nlength_m = 2.0\nyaw_deg = 5.0\n";
    refused_at(
        &with(c),
        9,
        "obstacle[0].yaw_deg",
        "is not a key of a cylinder",
    );
}

#[test]
fn obstacle_containing_the_drone_start_is_refused() {
    // the drone starts at the origin with radius 0.3 m
    let first = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 5.0]\nradius_m = 1.0\n";
    // a box whose face is 0.2 m from the start: inside once inflated by 0.3 m
    let second =
        "[[obstacle]]\nshape = \"box\"\ncenter = [1.2, 0.0, 5.0]\nsize_m = [2.0, 2.0, 10.0]\n";
    let e = refused_at(
        &with(&format!("{first}{second}")),
        10,
        "obstacle[1].center",
        "contains the drone's start",
    );
    assert!(e.message.contains("0.200 m"), "{e}");
    // the same box 0.4 m away is fine
    let clear =
        "[[obstacle]]\nshape = \"box\"\ncenter = [1.4, 0.0, 5.0]\nsize_m = [2.0, 2.0, 10.0]\n";
    assert!(parse_str(&with(clear), "ok.toml").is_ok());
    // a lying cylinder right over a raised start
    let cyl = "[drone]\nstart = [0.0, 0.0, 10.0]\n[[obstacle]]\nshape = \"cylinder\"\ncenter = [0.0, 3.0, 10.0]\n\
               radius_m = 1.0\nlength_m = 10.0\naxis = [0.0, 1.0, 0.0]\n";
    refused_at(
        &with(cyl),
        8,
        "obstacle[0].center",
        "contains the drone's start",
    );
}

#[test]
fn syntax_errors_give_line_and_key() {
    let e = refused_at(
        &with("[drone]\nradius_m = 0.3 m\n"),
        5,
        "drone.radius_m",
        "invalid TOML",
    );
    assert!(e.column > 1, "{e}");
    refused_at(
        &with("[drone]\nradius_m = 0.3\nradius_m = 0.4\n"),
        6,
        "drone.radius_m",
        "duplicate key",
    );
    let obstacles = "[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 10.0]\nradius_m = 1.0\n\
                     [[obstacle]]\nshape = \"sphere\"\ncenter = [60.0, 0.0, 10.0]\nradius_m = 1.0.5\n";
    refused_at(&with(obstacles), 11, "obstacle[1].radius_m", "invalid TOML");
}

#[test]
fn names_that_are_not_folder_names_are_refused() {
    refused_at(
        "name = \"\"\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\n",
        1,
        "name",
        "must not be empty",
    );
    refused_at(
        "name = \"a/b\"\n[gme]\npath = [[5.0, 0.0], [9.0, 0.0]]\n",
        1,
        "name",
        "path separators",
    );
}

#[test]
fn drone_start_below_ground_is_refused() {
    refused_at(
        &with("[drone]\nstart = [0.0, 0.0, -1.0]\n"),
        5,
        "drone.start",
        "below the ground",
    );
}
