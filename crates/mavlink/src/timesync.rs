//! The link's round trip, measured with TIMESYNC as PX4 and ArduPilot
//! answer it: a request carries our clock (`tc1 = 0`, `ts1` ours, ns), the
//! answer carries it back with the autopilot's (`tc1`). The round trip on
//! our clock, times the rate of the autopilot's clock against ours (1 on a
//! real vehicle, the speed factor in a faster-than-real-time simulation),
//! is the round trip in autopilot seconds.

use std::collections::VecDeque;

/// Round trips kept; their median is the estimate.
const SAMPLES: usize = 7;
/// Requests whose answer is still awaited, at most.
const PENDING: usize = 16;
/// The clocks' rate is taken over answers at least this far apart on our clock, s.
const RATE_BASE_S: f64 = 0.5;
/// A rate of the autopilot's clock outside this range is not believed
/// (a reboot, a clock jump).
const RATE_RANGE: (f64, f64) = (0.05, 100.0);
/// A round trip longer than this on our clock is not a link's, s.
const MAX_ROUND_TRIP_S: f64 = 10.0;

/// Round trips measured with TIMESYNC.
#[derive(Debug, Clone, Default)]
pub struct RoundTrip {
    pending: VecDeque<i64>,
    samples_s: VecDeque<f64>,
    last_answer: Option<(f64, f64)>,
    rate: Option<f64>,
}

impl RoundTrip {
    /// Notes a request sent at `ours_ns` (our clock) and returns its
    /// `(tc1, ts1)`.
    pub fn request(&mut self, ours_ns: i64) -> (i64, i64) {
        if self.pending.len() == PENDING {
            self.pending.pop_front();
        }
        self.pending.push_back(ours_ns);
        (0, ours_ns)
    }

    /// Takes an answer `(tc1, ts1)` arriving at `ours_ns`; false (and
    /// nothing learnt) unless it answers one of our requests.
    ///
    /// ```
    /// use escapefield_mavlink::timesync::RoundTrip;
    /// let mut rt = RoundTrip::default();
    /// // The autopilot's clock runs twice as fast as ours (a simulator at 2x).
    /// for k in 0..5_i64 {
    ///     let sent = k * 1_000_000_000;
    ///     let (_, ts1) = rt.request(sent);
    ///     let arrived = sent + 50_000_000; // 50 ms on our clock
    ///     let tc1 = 2 * (sent + 25_000_000);
    ///     assert!(rt.answer(tc1, ts1, arrived));
    /// }
    /// assert!(!rt.answer(1, 123, 6_000_000_000));
    /// let s = rt.round_trip_s().unwrap();
    /// assert!((s - 0.1).abs() < 1e-9, "{s}");
    /// ```
    pub fn answer(&mut self, tc1: i64, ts1: i64, ours_ns: i64) -> bool {
        let Some(k) = self.pending.iter().position(|&t| t == ts1) else {
            return false;
        };
        if tc1 <= 0 {
            return false;
        }
        self.pending.remove(k);
        let trip_s = (ours_ns - ts1) as f64 * 1e-9;
        if !(0.0..=MAX_ROUND_TRIP_S).contains(&trip_s) {
            return false;
        }
        if self.samples_s.len() == SAMPLES {
            self.samples_s.pop_front();
        }
        self.samples_s.push_back(trip_s);
        // The answer was made halfway through the trip, on both clocks.
        let mid_s = (ts1 as f64 + 0.5 * (ours_ns - ts1) as f64) * 1e-9;
        let theirs_s = tc1 as f64 * 1e-9;
        match self.last_answer {
            Some((m0, t0)) if mid_s - m0 >= RATE_BASE_S => {
                let rate = (theirs_s - t0) / (mid_s - m0);
                if (RATE_RANGE.0..=RATE_RANGE.1).contains(&rate) {
                    self.rate = Some(rate);
                } else {
                    self.rate = None;
                }
                self.last_answer = Some((mid_s, theirs_s));
            }
            Some(_) => {}
            None => self.last_answer = Some((mid_s, theirs_s)),
        }
        true
    }

    /// The round trip in autopilot seconds: the median of the last
    /// answers' on our clock times the clocks' rate; `None` before two
    /// answers far enough apart to know the rate.
    pub fn round_trip_s(&self) -> Option<f64> {
        let rate = self.rate?;
        let mut s: Vec<f64> = self.samples_s.iter().copied().collect();
        if s.is_empty() {
            return None;
        }
        s.sort_by(f64::total_cmp);
        Some(s[s.len() / 2] * rate)
    }

    /// Forgets everything (the autopilot restarted: a new clock).
    pub fn reset(&mut self) {
        *self = RoundTrip::default();
    }
}
