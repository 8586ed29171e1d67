//! `run_paper` end to end: every experiment is flown, every figure written,
//! and both reports hold the claims table.

use std::path::PathBuf;

use escapefield_report::{
    builtin_scenario, paper_runs, run_paper_with, ExperimentId, PaperOptions, ScenarioSource,
};

fn scenarios_dir() -> ScenarioSource {
    ScenarioSource::Dir(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper"))
}

#[test]
fn the_built_in_paper_scenarios_are_the_files_of_scenarios_paper() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper");
    for spec in paper_runs() {
        let on_disk = std::fs::read_to_string(dir.join(format!("{}.toml", spec.file)))
            .expect("scenario file");
        assert_eq!(
            builtin_scenario(spec.file),
            Some(on_disk.as_str()),
            "{}",
            spec.file
        );
    }
}

#[test]
fn the_paper_command_writes_both_reports_with_the_claims_table_and_every_figure() {
    let out = std::env::temp_dir().join(format!("escapefield-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let report = run_paper_with(&PaperOptions {
        out_dir: out.clone(),
        scenarios_dir: scenarios_dir(),
        progress: false,
    })
    .unwrap();

    // every run of every experiment, each with its own outputs
    assert_eq!(report.runs.0.len(), paper_runs().len());
    for r in &report.runs.0 {
        let dir = r.dir.as_ref().unwrap();
        assert!(dir.join("metrics.json").is_file(), "{}", dir.display());
        assert!(dir.join("trajectory.csv").is_file(), "{}", dir.display());
    }

    // 23 claims: 6 of experiment 1, 5 of experiment 2, 2 of experiment 3, 10 of the comparison
    let count = |e| report.claims.iter().filter(|c| c.experiment == e).count();
    assert_eq!(count(ExperimentId::Exp1), 6);
    assert_eq!(count(ExperimentId::Exp2), 5);
    assert_eq!(count(ExperimentId::Exp3), 2);
    assert_eq!(count(ExperimentId::Comparison), 10);
    for c in &report.claims {
        assert_eq!(c.reproduced, c.reason.is_none(), "{}: {:?}", c.id, c.reason);
        assert!(!c.measured.contains("NaN"), "{}: {}", c.id, c.measured);
    }

    // three views of each experiment's figure, as SVG and PNG
    assert_eq!(report.figures.len(), 4);
    for set in &report.figures {
        assert_eq!(set.files.len(), 3, "{:?}", set.experiment);
        for f in &set.files {
            let svg = std::fs::read_to_string(out.join(&f.svg)).unwrap();
            assert!(
                svg.starts_with("<svg") || svg.starts_with("<?xml"),
                "{}",
                f.svg.display()
            );
            let png = std::fs::read(out.join(&f.png)).unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{}", f.png.display());
        }
    }

    // the Markdown: the claims table with one row per claim, the figures linked
    let md = std::fs::read_to_string(&report.report_md).unwrap();
    assert!(md.contains(
        "| # | claim | claim of | the paper says | expected | measured | reproduced | why not |"
    ));
    for c in &report.claims {
        let verdict = if c.reproduced { "yes" } else { "no" };
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| {} | ", c.id)))
            .unwrap_or_else(|| panic!("no row for claim {}", c.id));
        assert!(row.contains(&format!(" | {verdict} | ")), "{row}");
    }
    assert!(
        md.contains("![Fig. 9, top view](figures/comparison-top.png)"),
        "no comparison figure"
    );

    // the HTML: self-contained, every figure embedded
    let html = std::fs::read_to_string(&report.report_html).unwrap();
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 12);
    assert_eq!(html.matches("src=\"").count(), 12);
    for fetch in ["http://", "https://", "<link", "<script"] {
        assert!(!html.contains(fetch), "{fetch}");
    }
    assert!(!md.contains("NaN") && !html.contains("NaN"));
    std::fs::remove_dir_all(&out).unwrap();
}
