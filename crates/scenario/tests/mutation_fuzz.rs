//! Bounded mutation fuzz of the scenario loader on the stable toolchain (the
//! long coverage-guided runs are `cargo fuzz`, see docs/fuzzing.md):
//! thousands of seeded mutations (bit flips, truncations, splices, numbers
//! replaced with NaN, 1e308, -1, 0 and the like, lines deleted or
//! duplicated) of the repository's scenario files. No case panics or hangs
//! (each is bounded); every refusal is an error naming a line and column
//! inside the text; every accepted file writes back to one that parses to
//! the same scenario.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use escapefield_scenario::{load, parse_str, to_toml_string, ScenarioError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A case taking longer than this is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(10);

/// How many cases: `ESCAPEFIELD_MUTATION_CASES` when set (a long run on a
/// machine without the nightly toolchain), else `default`.
fn case_count(default: usize) -> usize {
    std::env::var("ESCAPEFIELD_MUTATION_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The generator's seed: `default` mixed with `ESCAPEFIELD_MUTATION_SEED`
/// when set (another run explores other mutations).
fn rng(default: u64) -> ChaCha8Rng {
    let extra: u64 = std::env::var("ESCAPEFIELD_MUTATION_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    ChaCha8Rng::seed_from_u64(default ^ extra.rotate_left(17))
}

/// The repository's scenario files (`scenarios/**/*.toml`), with their text.
fn seeds() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{dir:?}: {e}"));
        for e in entries {
            let p = e.unwrap_or_else(|e| panic!("{dir:?}: {e}")).path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let mut paths = Vec::new();
    walk(root, &mut paths);
    paths.sort();
    assert!(paths.len() >= 5, "scenario files under {root:?}");
    paths
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            (p.display().to_string(), text)
        })
        .collect()
}

/// Replacements for a number.
const NUMBERS: [&str; 14] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "-1",
    "0",
    "1e-9",
    "-0.0",
    "1e7",
    "1e-300",
    "4294967296",
    "\"5\"",
    "[]",
];

/// One mutated file (as bytes: a bit flip may leave it not UTF-8) and what
/// was done.
fn mutate(text: &str, other: &str, rng: &mut ChaCha8Rng) -> (String, Vec<u8>) {
    let mut b = text.as_bytes().to_vec();
    let mut ops = Vec::new();
    for _ in 0..rng.random_range(1..4) {
        if b.is_empty() {
            break;
        }
        match rng.random_range(0..7) {
            0 => {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
                ops.push(format!("flip byte {i}"));
            }
            1 => {
                let i = rng.random_range(0..b.len());
                b.truncate(i);
                ops.push(format!("truncate at {i}"));
            }
            2 => {
                let o = other.as_bytes();
                let s = rng.random_range(0..o.len());
                let e = rng.random_range(s..o.len().min(s + 300) + 1);
                let at = rng.random_range(0..b.len());
                b.splice(at..at, o[s..e].iter().copied());
                ops.push(format!("splice other {s}..{e} at {at}"));
            }
            3..=5 => {
                let starts: Vec<usize> = (0..b.len())
                    .filter(|&i| {
                        b[i].is_ascii_digit()
                            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'.')
                    })
                    .collect();
                if starts.is_empty() {
                    continue;
                }
                let s = starts[rng.random_range(0..starts.len())];
                let s = if s > 0 && b[s - 1] == b'-' { s - 1 } else { s };
                let e = (s + 1..b.len())
                    .find(|&i| !(b[i].is_ascii_digit() || b".eE+-_".contains(&b[i])))
                    .unwrap_or(b.len());
                let n = NUMBERS[rng.random_range(0..NUMBERS.len())];
                b.splice(s..e, n.bytes());
                ops.push(format!("number at {s} -> {n}"));
            }
            _ => {
                let lines: Vec<usize> = std::iter::once(0)
                    .chain((0..b.len()).filter(|&i| b[i] == b'\n').map(|i| i + 1))
                    .filter(|&i| i < b.len())
                    .collect();
                let s = lines[rng.random_range(0..lines.len())];
                let e = (s..b.len())
                    .find(|&i| b[i] == b'\n')
                    .map_or(b.len(), |i| i + 1);
                if rng.random_bool(0.5) {
                    b.drain(s..e);
                    ops.push(format!("delete line at {s}"));
                } else {
                    let line = b[s..e].to_vec();
                    b.splice(s..s, line);
                    ops.push(format!("duplicate line at {s}"));
                }
            }
        }
    }
    (ops.join(", "), b)
}

/// The refusal names a line and a column inside `text`, and its message.
fn check_refusal(e: &ScenarioError, text: &str, file: &str) {
    let lines = text.split('\n').count();
    assert!(
        e.line >= 1 && e.line <= lines,
        "line {} of {lines}: {e}",
        e.line
    );
    assert!(e.column >= 1, "{e}");
    assert!(!e.message.is_empty(), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{file}:{}:{}: ", e.line, e.column)),
        "{e}"
    );
}

/// Parses one mutated file: a refusal names its line; an accepted file
/// writes back to the same scenario.
fn check(bytes: &[u8]) {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return check_not_utf8(bytes);
    };
    match parse_str(text, "mutated.toml") {
        Ok(s) => {
            let written = to_toml_string(&s);
            match parse_str(&written, "written.toml") {
                Ok(back) => assert_eq!(back, s, "written back:\n{written}"),
                Err(e) => panic!("an accepted scenario wrote back a refused file: {e}\n{written}"),
            }
        }
        Err(e) => check_refusal(&e, text, "mutated.toml"),
    }
}

/// A file that is not UTF-8 goes through [`load`] (from the tests' scratch
/// directory in `target/`): its refusal names the line of the bad byte.
fn check_not_utf8(bytes: &[u8]) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let name = format!("mutated-{:?}.toml", std::thread::current().id()).replace(
        |c: char| !c.is_ascii_alphanumeric() && c != '.' && c != '-',
        "",
    );
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let e = match load(&path) {
        Ok(_) => panic!("a file that is not UTF-8 was accepted"),
        Err(e) => e,
    };
    let at = match std::str::from_utf8(bytes) {
        Ok(_) => unreachable!("checked not UTF-8"),
        Err(u) => u.valid_up_to(),
    };
    let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    assert_eq!(e.line, line, "{e}");
    check_refusal(
        &e,
        &String::from_utf8_lossy(bytes),
        &path.display().to_string(),
    );
}

/// What the worker reports of a case.
enum Report {
    /// Case `i` starts; what it is.
    Start(usize, String),
    /// Case `i` ended, without a panic or with one.
    Done(usize, bool),
}

#[test]
fn mutated_scenarios_never_panic_or_hang_and_every_refusal_names_a_line() {
    let seeds = seeds();
    let mut rng = rng(0x0012_0007);
    let n = case_count(4000);
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        for k in 0..n {
            let (name, text) = &seeds[k % seeds.len()];
            let (_, other) = &seeds[rng.random_range(0..seeds.len())];
            let (ops, bytes) = mutate(text, other, &mut rng);
            let d = format!("{name}: {ops}:\n{}", String::from_utf8_lossy(&bytes));
            if tx.send(Report::Start(k, d)).is_err() {
                return;
            }
            let ok = std::panic::catch_unwind(|| check(&bytes)).is_ok();
            if tx.send(Report::Done(k, ok)).is_err() {
                return;
            }
        }
    });
    let mut current = String::new();
    let mut done = 0;
    while done < n {
        match rx.recv_timeout(CASE_LIMIT) {
            Ok(Report::Start(i, d)) => {
                assert_eq!(i, done, "cases run in order");
                current = d;
            }
            Ok(Report::Done(_, true)) => done += 1,
            Ok(Report::Done(i, false)) => panic!("case {i} panicked: {current}"),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                panic!("the worker died after case {done}: {current}")
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                panic!("case {done} took over {CASE_LIMIT:?}: {current}")
            }
        }
    }
    let _ = worker.join();
}

#[test]
fn the_unmutated_scenarios_load_and_write_back() {
    for (name, text) in seeds() {
        let s = parse_str(&text, &name).unwrap_or_else(|e| panic!("{e}"));
        let back = parse_str(&to_toml_string(&s), "written.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back, s, "{name}");
    }
}
