//! Bounded mutation fuzz on the stable toolchain (the long coverage-guided
//! runs are `cargo fuzz`, see docs/fuzzing.md): thousands of seeded
//! mutations of the encoded frames of a flight and of `fly`'s configuration
//! files. No case panics or hangs (each is bounded), the decoder and the
//! message decoders give finite inputs, the pilot finite setpoints within
//! the limits, and every refused configuration names a line of its text.
//! Also: the committed seeds of the `mavlink` fuzz target are the frames
//! the project's encoder writes.

mod fuzz_support;

use std::sync::mpsc;
use std::time::Duration;

use escapefield_mavlink::codec::{Decoder, Encoder, Msg};
use escapefield_mavlink::fly::config::FlyConfig;
use mavlink::Message;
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

/// What the worker reports of a case.
enum Report {
    /// Case `i` starts; what it is.
    Start(usize, String),
    /// Case `i` ended, without a panic or with one.
    Done(usize, bool),
}

/// Runs `n` cases made by `make` in a worker thread, each bounded by
/// [`CASE_LIMIT`]; a panic or a hang fails the test naming the case.
fn bounded<T: 'static>(
    name: &str,
    n: usize,
    mut make: impl FnMut(usize) -> T + Send + 'static,
    describe: fn(&T) -> String,
    run: fn(&T),
) {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        for i in 0..n {
            let case = make(i);
            if tx.send(Report::Start(i, describe(&case))).is_err() {
                return;
            }
            let ok = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&case))).is_ok();
            if tx.send(Report::Done(i, ok)).is_err() {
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
            Ok(Report::Done(i, false)) => panic!("{name}: case {i} panicked: {current}"),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                panic!("the worker died after case {done}: {current}")
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                panic!("{name}: case {done} took over {CASE_LIMIT:?}: {current}")
            }
        }
    }
    let _ = worker.join();
}

/// Bit patterns that break naive number handling: f32 NaN, inf, -inf,
/// 1e308 as f64, -1 and 0 (as i32), i32::MAX, u32::MAX.
const NUMBERS: [[u8; 4]; 8] = [
    0x7fc0_0000u32.to_le_bytes(),
    0x7f80_0000u32.to_le_bytes(),
    0xff80_0000u32.to_le_bytes(),
    [0x1c, 0xd2, 0xe1, 0x7f], // the high half of 1e308 as f64
    (-1i32).to_le_bytes(),
    0i32.to_le_bytes(),
    i32::MAX.to_le_bytes(),
    u32::MAX.to_le_bytes(),
];

/// The frames of the seed flight, one by one.
fn flight_frames() -> Vec<Vec<u8>> {
    let mut enc = [Encoder::new(1, 1), Encoder::new(2, 1)];
    fuzz_support::flight_messages()
        .iter()
        .map(|(sys, m)| enc[usize::from(*sys == 2)].encode(m))
        .collect()
}

/// Overwrites a number in the payload of one MAVLink 2 frame and fixes its
/// checksum, so that the garbage reaches the message decoders.
fn replace_number(frame: &mut [u8], rng: &mut ChaCha8Rng) {
    let Some(&len) = frame.get(1) else {
        return;
    };
    let len = usize::from(len);
    if len < 4 || frame.len() < 10 + len + 2 {
        return;
    }
    let at = 10 + 4 * rng.random_range(0..len / 4);
    let n = NUMBERS[rng.random_range(0..NUMBERS.len())];
    frame[at..at + 4].copy_from_slice(&n);
    let msgid = u32::from(frame[7]) | (u32::from(frame[8]) << 8) | (u32::from(frame[9]) << 16);
    let crc = mavlink::calculate_crc(&frame[1..10 + len], Msg::extra_crc(msgid));
    frame[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
}

/// One mutated input of the `mavlink` fuzz target's format.
fn mutate_frames(frames: &[Vec<u8>], rng: &mut ChaCha8Rng) -> (String, Vec<u8>) {
    let mut frames: Vec<Vec<u8>> = frames.to_vec();
    let mut ops = Vec::new();
    for _ in 0..rng.random_range(1..6) {
        let i = rng.random_range(0..frames.len());
        if frames[i].is_empty() {
            continue;
        }
        match rng.random_range(0..7) {
            0 => {
                let f = &mut frames[i];
                let b = rng.random_range(0..f.len());
                f[b] ^= 1 << rng.random_range(0..8);
                ops.push(format!("flip frame {i} byte {b}"));
            }
            1 => {
                let cut = rng.random_range(0..frames[i].len());
                frames[i].truncate(cut);
                ops.push(format!("truncate frame {i} at {cut}"));
            }
            2 => {
                let j = rng.random_range(0..frames.len());
                let (a, b) = (frames[j].clone(), rng.random_range(0..frames[i].len()));
                let s = rng.random_range(0..a.len());
                frames[i].splice(b..b, a[s..].iter().copied());
                ops.push(format!("splice frame {j} from {s} into frame {i} at {b}"));
            }
            3 | 4 => {
                replace_number(&mut frames[i], rng);
                ops.push(format!("number in frame {i}"));
            }
            5 => {
                let f = frames[i].clone();
                let j = rng.random_range(0..frames.len());
                frames.insert(j, f);
                ops.push(format!("duplicate frame {i} at {j}"));
            }
            _ => {
                let j = rng.random_range(0..frames.len());
                frames.swap(i, j);
                ops.push(format!("swap frames {i} and {j}"));
            }
        }
    }
    let mode: u8 = rng.random();
    let chunk: u8 = rng.random();
    let mut bytes = vec![mode, chunk];
    bytes.extend(frames.iter().flatten());
    if rng.random_bool(0.2) {
        let cut = rng.random_range(2..bytes.len());
        bytes.truncate(cut);
        ops.push(format!("truncate input at {cut}"));
    }
    (
        format!("mode {mode} chunk {chunk}: {}", ops.join(", ")),
        bytes,
    )
}

#[test]
fn mutated_frames_never_panic_or_hang_and_decode_to_finite_inputs() {
    let frames = flight_frames();
    let mut rng = rng(0x0012_0007);
    bounded(
        "frames",
        case_count(3000),
        move |_| mutate_frames(&frames, &mut rng),
        |(d, _)| d.clone(),
        |(_, bytes)| {
            fuzz_support::run_input(bytes);
        },
    );
}

#[test]
fn every_frame_with_a_garbage_number_and_a_valid_checksum_is_handled() {
    // Each frame of the flight, each number slot, each pattern: the
    // checksum is right, so the garbage reaches the message decoders.
    let frames = flight_frames();
    let n = frames.len().min(30) * 40;
    let mut rng = rng(7);
    bounded(
        "numbers",
        n,
        move |k| {
            let i = k / 40;
            let mut g = frames[i].clone();
            replace_number(&mut g, &mut rng);
            // the flight up to this frame, then the garbage frame, then the rest
            let mut bytes = vec![1, 0];
            bytes.extend(frames[..i].iter().flatten());
            bytes.extend(&g);
            bytes.extend(frames[i + 1..].iter().flatten());
            (i, bytes)
        },
        |(i, b)| format!("frame {i}: {b:02x?}"),
        |(_, bytes)| {
            assert!(fuzz_support::run_input(bytes) > 0);
        },
    );
}

#[test]
fn the_decoder_decodes_the_unmutated_flight_whole() {
    let frames = flight_frames();
    let bytes: Vec<u8> = frames.iter().flatten().copied().collect();
    let mut d = Decoder::new();
    let got = d.decode(&bytes, true);
    assert_eq!(got.len(), frames.len());
    assert_eq!(d.counters().malformed(), 0);
    assert_eq!(
        fuzz_support::run_input(&[[0u8, 61].as_slice(), &bytes].concat()),
        frames.len() as u64
    );
}

/// The fly configuration seeds (the fuzz target's, committed).
fn fly_seeds() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/seeds/fly_config");
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| {
            let p = e.unwrap_or_else(|e| panic!("{dir}: {e}")).path();
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            (p.display().to_string(), text)
        })
        .collect();
    out.sort();
    assert!(out.len() >= 2, "fly seeds in {dir}");
    out
}

/// Replacements for a number in a text file.
const TEXT_NUMBERS: [&str; 12] = [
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
    "4294967296",
    "\"5\"",
];

/// One mutation of a text file: bit flip, truncation, splice, number
/// replacement, line deletion or duplication.
fn mutate_text(text: &str, other: &str, rng: &mut ChaCha8Rng) -> (String, String) {
    let mut b = text.as_bytes().to_vec();
    let mut ops = Vec::new();
    for _ in 0..rng.random_range(1..4) {
        if b.is_empty() {
            break;
        }
        match rng.random_range(0..6) {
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
                let e = rng.random_range(s..o.len().min(s + 200) + 1);
                let at = rng.random_range(0..b.len());
                b.splice(at..at, o[s..e].iter().copied());
                ops.push(format!("splice other {s}..{e} at {at}"));
            }
            3 | 4 => {
                let starts: Vec<usize> = (0..b.len())
                    .filter(|&i| {
                        b[i].is_ascii_digit()
                            && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'.')
                    })
                    .collect();
                if let Some(&s) = starts.get(rng.random_range(0..starts.len().max(1))) {
                    let s = if s > 0 && b[s - 1] == b'-' { s - 1 } else { s };
                    let e = (s + 1..b.len())
                        .find(|&i| !(b[i].is_ascii_digit() || b".eE+-_".contains(&b[i])))
                        .unwrap_or(b.len());
                    let n = TEXT_NUMBERS[rng.random_range(0..TEXT_NUMBERS.len())];
                    b.splice(s..e, n.bytes());
                    ops.push(format!("number at {s} -> {n}"));
                }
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
    (ops.join(", "), String::from_utf8_lossy(&b).into_owned())
}

#[test]
fn mutated_fly_configs_never_panic_or_hang_and_every_refusal_names_a_line() {
    let seeds = fly_seeds();
    let mut rng = rng(0x0f17);
    let texts = seeds.clone();
    bounded(
        "fly config",
        case_count(3000),
        move |k| {
            let (_, text) = &texts[k % texts.len()];
            let (_, other) = &texts[(k / texts.len()) % texts.len()];
            mutate_text(text, other, &mut rng)
        },
        |(ops, t)| format!("{ops}:\n{t}"),
        |(_, t)| fuzz_support::check_fly_config(t),
    );
    for (name, text) in &seeds {
        if let Err(e) = FlyConfig::parse_str(text, name) {
            panic!("seed {name}: {e}");
        }
    }
}

#[test]
fn the_committed_mavlink_fuzz_seeds_are_the_encoder_s_frames() {
    // ESCAPEFIELD_WRITE_SEEDS=1 writes them (after a change of the seeds).
    let dir = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/seeds/mavlink"
    ));
    for (name, bytes) in fuzz_support::seeds() {
        let path = dir.join(&name);
        if std::env::var_os("ESCAPEFIELD_WRITE_SEEDS").is_some() {
            std::fs::write(&path, &bytes).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        }
        let committed = std::fs::read(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        assert_eq!(
            committed, bytes,
            "{name}: run with ESCAPEFIELD_WRITE_SEEDS=1"
        );
    }
}
