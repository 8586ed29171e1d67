//! The paper's experiments: which scenario
//! file of `scenarios/paper/` each uses, with which planners, and what the
//! paper shows with it.

use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{MotionCfg, Scenario};

/// One experiment of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ExperimentId {
    /// Experiment 1 (Fig. 6): shapes met at a constant 10 m/s.
    Exp1,
    /// Experiment 2 (Fig. 7): the head-on box at 5, 10, 15 and 20 m/s.
    Exp2,
    /// Experiment 3 (Fig. 8): a quadrotor flying head-on at 3 m/s.
    Exp3,
    /// Section IV-B (Fig. 9): the escape force against D-APF and the general APF.
    Comparison,
}

impl ExperimentId {
    /// Every experiment, in the paper's order.
    pub const ALL: [ExperimentId; 4] = [
        ExperimentId::Exp1,
        ExperimentId::Exp2,
        ExperimentId::Exp3,
        ExperimentId::Comparison,
    ];

    /// A short name for file names and anchors: `exp1`, `exp2`, `exp3`, `comparison`.
    pub fn slug(&self) -> &'static str {
        match self {
            ExperimentId::Exp1 => "exp1",
            ExperimentId::Exp2 => "exp2",
            ExperimentId::Exp3 => "exp3",
            ExperimentId::Comparison => "comparison",
        }
    }

    /// The heading of its section of the report.
    pub fn title(&self) -> &'static str {
        match self {
            ExperimentId::Exp1 => "Experiment 1: shapes, GME at a constant 10 m/s",
            ExperimentId::Exp2 => "Experiment 2: head-on box at GME speeds from 5 to 20 m/s",
            ExperimentId::Exp3 => "Experiment 3: a dynamic obstacle",
            ExperimentId::Comparison => "Section IV-B: comparison with D-APF and a general APF",
        }
    }

    /// The paper's figure it corresponds to.
    pub fn paper_figure(&self) -> &'static str {
        match self {
            ExperimentId::Exp1 => "Fig. 6",
            ExperimentId::Exp2 => "Fig. 7",
            ExperimentId::Exp3 => "Fig. 8",
            ExperimentId::Comparison => "Fig. 9",
        }
    }

    /// What the paper shows with it, in a few sentences.
    pub fn summary(&self) -> &'static str {
        match self {
            ExperimentId::Exp1 => {
                "The GME drives along +x at 10 m/s past an upright cylinder whose surface is 1.5 m \
                 beside the path, a bridge-shaped box head-on (its edge at y = -4 m is the nearest \
                 way round), a lying cylinder head-on and a symmetric pair of upright cylinders \
                 with 1.5 m on each side. The paper's drone keeps its path past the first \
                 cylinder, side-steps the box in y at constant altitude, climbs over the lying cylinder and \
                 flies straight through the pair, smoothly and without collision."
            }
            ExperimentId::Exp2 => {
                "The same bridge-shaped box (15 m wide here), head-on, with the GME at 5, 10, 15 \
                 and 20 m/s. The paper's drone avoids it at every speed, and the distance before \
                 the box at which it starts to turn grows with the speed, because the escape \
                 force's activation distance grows with the closing speed."
            }
            ExperimentId::Exp3 => {
                "Another quadrotor flies toward the drone's path at 3 m/s at 10 m altitude while \
                 the GME drives at 5 m/s (here head-on from (150, 0, 10) m along -x). The paper's \
                 drone side-steps horizontally, and where it starts to turn follows from the \
                 relative velocity. To measure that, the same sphere is also flown past held \
                 still (closing speed 5 m/s instead of 8 m/s)."
            }
            ExperimentId::Comparison => {
                "GME at 5 m/s; a symmetric pair of cylinders (2 m between each surface and the \
                 path), then the bridge-shaped box. The paper's escape force passes straight \
                 between the pair and side-steps the box horizontally (4 m in the paper), \
                 smoothly; D-APF passes the pair and climbs about 6 m over the box with some \
                 oscillation; the general APF cannot get through the pair and loses the GME."
            }
        }
    }
}

impl std::fmt::Display for ExperimentId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.slug())
    }
}

/// How a run's scenario is made from its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The file as written.
    AsWritten,
    /// The file with every obstacle held still at its starting position (the
    /// control of experiment 3: the same intruder, a lower closing speed).
    ObstaclesStill,
    /// The file flown by `escape` as published: our additions to the paper
    /// off ([`AS_PUBLISHED`] in its `[planner.escape]` table, over what the
    /// file sets, and `[shield] enabled = false`), to show each experiment
    /// next to the default.
    AsPublished,
}

/// The `[planner.escape]` settings that turn our additions to the paper off
/// (docs/method.md): the paper's activation `d1 <= a_m V_o / V_m`, no braking
/// cap, no wait for unknown edges, no urgent side-step faster than V_m, the
/// virtual goal at `d0 + r` beyond the far edge, the straight line to the
/// follow point in the GME's heading frame, movers described where they are
/// now (not on their predicted path), a head-on escape started when due even
/// for a face beyond the GME, a side-step straight along its side's direction
/// even where that closes on the face, a crosser's every side an option, no
/// braking for a face off the travel axis in the drone's own path, the trail
/// (unused without `follow_track`) laid from the extrapolated estimate, a
/// face beside the drone counted by the side-step's braking as one ahead,
/// a group's top and bottom and its sides' far edges over every member and
/// point, the turn rate alone deciding that the GME turns, no flight through a
/// group's narrow passage, the side that clears soonest even where the road
/// passes the obstacle on the other, the next obstacle on a side-step's path
/// left until the first is passed.
pub const AS_PUBLISHED: [(&str, AsPublishedValue); 19] = [
    ("activation", AsPublishedValue::Text("paper")),
    ("braking", AsPublishedValue::Flag(false)),
    ("decide_within_s", AsPublishedValue::Number(0.0)),
    ("urgent_speed_factor", AsPublishedValue::Number(1.0)),
    ("goal_margin_m", AsPublishedValue::Number(0.0)),
    ("follow_track", AsPublishedValue::Flag(false)),
    ("trail_from_fixes", AsPublishedValue::Flag(false)),
    ("beside_is_not_ahead", AsPublishedValue::Flag(false)),
    ("predict_movers", AsPublishedValue::Flag(false)),
    ("wait_for_the_road", AsPublishedValue::Flag(false)),
    ("slide_along_face", AsPublishedValue::Flag(false)),
    ("pass_behind_crossers", AsPublishedValue::Flag(false)),
    ("brake_in_path", AsPublishedValue::Flag(false)),
    ("climb_what_is_in_the_way", AsPublishedValue::Flag(false)),
    ("beside_blocks_side", AsPublishedValue::Flag(false)),
    ("turn_swing_rad", AsPublishedValue::Number(0.0)),
    ("thread_narrow_passage", AsPublishedValue::Flag(false)),
    ("round_toward_road", AsPublishedValue::Flag(false)),
    ("clear_the_next", AsPublishedValue::Flag(false)),
];

/// A value of [`AS_PUBLISHED`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AsPublishedValue {
    /// A string.
    Text(&'static str),
    /// A boolean.
    Flag(bool),
    /// A number.
    Number(f64),
}

impl Variant {
    /// Applies the variant to a scenario loaded from the file.
    pub fn apply(&self, mut scenario: Scenario) -> Scenario {
        match self {
            Variant::AsWritten => scenario,
            Variant::ObstaclesStill => {
                for o in &mut scenario.obstacles {
                    o.motion = MotionCfg::Still;
                }
                scenario.name.push_str("-still");
                scenario
            }
            Variant::AsPublished => {
                let table = scenario.planner.entry("escape".to_string()).or_default();
                for (key, value) in AS_PUBLISHED {
                    let v = match value {
                        AsPublishedValue::Text(t) => toml::Value::String(t.to_string()),
                        AsPublishedValue::Flag(b) => toml::Value::Boolean(b),
                        AsPublishedValue::Number(x) => toml::Value::Float(x),
                    };
                    table.insert(key.to_string(), v);
                }
                // The braking guarantee and the range speed are ours too:
                // the paper's planner alone.
                scenario.shield.enabled = false;
                scenario.shield.range_speed = false;
                scenario.name.push_str("-as-published");
                scenario
            }
        }
    }

    /// A suffix for folder names: empty, `-still` or `-as-published`.
    pub fn suffix(&self) -> &'static str {
        match self {
            Variant::AsWritten => "",
            Variant::ObstaclesStill => "-still",
            Variant::AsPublished => "-as-published",
        }
    }
}

/// One run of the reproduction: a scenario file, a variant of it, a planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RunSpec {
    /// The experiment it belongs to.
    pub experiment: ExperimentId,
    /// The scenario file's stem in `scenarios/paper/` (e.g. `exp1-shapes`).
    pub file: &'static str,
    /// How the scenario is made from the file.
    pub variant: Variant,
    /// The planner flown.
    pub planner: PlannerKind,
}

impl RunSpec {
    /// A run of `file` as written.
    pub const fn new(experiment: ExperimentId, file: &'static str, planner: PlannerKind) -> Self {
        RunSpec {
            experiment,
            file,
            variant: Variant::AsWritten,
            planner,
        }
    }

    /// A short unique name: `file[-still]/planner`.
    pub fn key(&self) -> String {
        format!(
            "{}{}/{}",
            self.file,
            self.variant.suffix(),
            self.planner.name()
        )
    }
}

/// Experiment 1's scenario file stem.
pub const EXP1_FILE: &str = "exp1-shapes";
/// Experiment 2's scenario file stems, by GME speed: 5, 10, 15, 20 m/s.
pub const EXP2_FILES: [&str; 4] = [
    "exp2-box-5mps",
    "exp2-box-10mps",
    "exp2-box-15mps",
    "exp2-box-20mps",
];
/// Experiment 3's scenario file stem.
pub const EXP3_FILE: &str = "exp3-intruder";
/// Section IV-B's scenario file stem.
pub const COMPARISON_FILE: &str = "comparison";

/// Every run of the reproduction: each experiment with each planner it involves.
pub fn paper_runs() -> Vec<RunSpec> {
    use ExperimentId::*;
    let mut runs = vec![RunSpec::new(Exp1, EXP1_FILE, PlannerKind::Escape)];
    runs.extend(
        EXP2_FILES
            .iter()
            .map(|f| RunSpec::new(Exp2, f, PlannerKind::Escape)),
    );
    runs.push(RunSpec::new(Exp3, EXP3_FILE, PlannerKind::Escape));
    runs.push(RunSpec {
        variant: Variant::ObstaclesStill,
        ..RunSpec::new(Exp3, EXP3_FILE, PlannerKind::Escape)
    });
    for planner in [PlannerKind::Escape, PlannerKind::Dapf, PlannerKind::Apf] {
        runs.push(RunSpec::new(Comparison, COMPARISON_FILE, planner));
    }
    // Each escape run of a file as written, also as published.
    let published: Vec<RunSpec> = runs
        .iter()
        .filter(|r| r.planner == PlannerKind::Escape && r.variant == Variant::AsWritten)
        .map(|r| RunSpec {
            variant: Variant::AsPublished,
            ..*r
        })
        .collect();
    runs.extend(published);
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_experiment_has_runs_and_keys_are_unique() {
        let runs = paper_runs();
        for e in ExperimentId::ALL {
            assert!(runs.iter().any(|r| r.experiment == e), "{e}");
        }
        let mut keys: Vec<String> = runs.iter().map(RunSpec::key).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), runs.len());
        // 10 runs as written or held still, and the 7 escape runs of a file as
        // written once more as published.
        assert_eq!(runs.len(), 17);
        let published = runs
            .iter()
            .filter(|r| r.variant == Variant::AsPublished)
            .count();
        assert_eq!(published, 7);
    }

    #[test]
    fn as_published_turns_our_additions_off_over_what_the_file_sets() {
        let mut s = escapefield_scenario::parse_str(
            "name = \"t\"\n[gme]\npath = [[0.0, 0.0], [100.0, 0.0]]\n[planner.escape]\nbraking = true\nk7_mps = 3.0\n",
            "t.toml",
        )
        .expect("scenario");
        s = Variant::AsPublished.apply(s);
        let t = &s.planner["escape"];
        assert_eq!(t["braking"], toml::Value::Boolean(false));
        assert_eq!(t["activation"], toml::Value::String("paper".into()));
        assert_eq!(t["follow_track"], toml::Value::Boolean(false));
        assert_eq!(t["trail_from_fixes"], toml::Value::Boolean(false));
        assert_eq!(t["beside_is_not_ahead"], toml::Value::Boolean(false));
        assert_eq!(t["predict_movers"], toml::Value::Boolean(false));
        assert_eq!(t["wait_for_the_road"], toml::Value::Boolean(false));
        assert_eq!(t["slide_along_face"], toml::Value::Boolean(false));
        assert_eq!(t["pass_behind_crossers"], toml::Value::Boolean(false));
        assert_eq!(t["brake_in_path"], toml::Value::Boolean(false));
        for key in [
            "climb_what_is_in_the_way",
            "beside_blocks_side",
            "thread_narrow_passage",
            "round_toward_road",
            "clear_the_next",
        ] {
            assert_eq!(t[key], toml::Value::Boolean(false), "{key}");
        }
        assert_eq!(t["turn_swing_rad"], toml::Value::Float(0.0));
        assert_eq!(t["k7_mps"], toml::Value::Float(3.0)); // kept
        assert!(!s.shield.enabled);
        assert!(s.name.ends_with("-as-published"));
    }
}
