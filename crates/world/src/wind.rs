//! The wind: a mean velocity plus gusts.
//!
//! Each gust component is a first-order Gauss–Markov process (an
//! Ornstein–Uhlenbeck process) with time constant [`GUST_TIME_CONSTANT_S`]
//! and stationary standard deviation `wind.gust_std_mps` on x and y, half of
//! it on z. It is sampled exactly, whatever the step:
//! `g(t + dt) = g(t) e^(-dt/τ) + σ √(1 - e^(-2 dt/τ)) n`, with n standard
//! normal, and starts in its stationary distribution. Deterministic for a seed
//! and a sequence of sample times.

use escapefield_scenario::WindCfg;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Correlation time τ of the gusts, s.
pub const GUST_TIME_CONSTANT_S: f64 = 2.0;

/// The wind at the drone, as a function of (increasing) time.
#[derive(Debug, Clone)]
pub struct Wind {
    mean_mps: DVec3,
    /// Stationary standard deviation of the gusts per axis, m/s.
    std_mps: DVec3,
    gust_mps: DVec3,
    last_t_s: f64,
    rng: ChaCha8Rng,
}

impl Wind {
    /// The wind of `cfg`, its gusts seeded with `seed`.
    pub fn new(cfg: &WindCfg, seed: u64) -> Wind {
        let sigma = cfg.gust_std_mps.max(0.0);
        let std_mps = DVec3::new(sigma, sigma, 0.5 * sigma);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let gust_mps = std_mps * normal3(&mut rng);
        Wind {
            mean_mps: cfg.mean_mps,
            std_mps,
            gust_mps,
            last_t_s: 0.0,
            rng,
        }
    }

    /// Wind velocity at `t_s`, m/s (ENU, the way the air moves). Call at
    /// non-decreasing times; a repeated or earlier time returns the last value.
    pub fn sample(&mut self, t_s: f64) -> DVec3 {
        let dt_s = t_s - self.last_t_s;
        if dt_s > 0.0 && dt_s.is_finite() {
            self.last_t_s = t_s;
            if self.std_mps != DVec3::ZERO {
                let decay = (-dt_s / GUST_TIME_CONSTANT_S).exp();
                let spread = (1.0 - decay * decay).max(0.0).sqrt();
                let n = normal3(&mut self.rng);
                self.gust_mps = self.gust_mps * decay + self.std_mps * spread * n;
            }
        }
        self.mean_mps + self.gust_mps
    }
}

/// Three independent standard normal numbers.
fn normal3(rng: &mut ChaCha8Rng) -> DVec3 {
    DVec3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(mean: DVec3, std: f64) -> WindCfg {
        WindCfg {
            mean_mps: mean,
            gust_std_mps: std,
        }
    }

    #[test]
    fn no_gusts_is_the_mean_exactly() {
        let mut w = Wind::new(&cfg(DVec3::new(3.0, -1.0, 0.0), 0.0), 1);
        for i in 0..100 {
            assert_eq!(w.sample(i as f64 * 0.1), DVec3::new(3.0, -1.0, 0.0));
        }
    }

    #[test]
    fn gusts_have_the_stationary_std_and_time_constant() {
        // 200 000 samples every 0.05 s (10 000 s, 5 000 time constants)
        let mut w = Wind::new(&cfg(DVec3::new(2.0, 0.0, 0.0), 1.5), 4);
        let dt = 0.05;
        let n = 200_000;
        let g: Vec<DVec3> = (1..=n)
            .map(|i| w.sample(i as f64 * dt) - DVec3::new(2.0, 0.0, 0.0))
            .collect();
        let mean = g.iter().copied().sum::<DVec3>() / n as f64;
        let var = g.iter().map(|x| (*x - mean) * (*x - mean)).sum::<DVec3>() / n as f64;
        assert!(mean.abs().max_element() < 0.1, "mean {mean}");
        assert!((var.x.sqrt() - 1.5).abs() < 0.1, "std x {}", var.x.sqrt());
        assert!((var.y.sqrt() - 1.5).abs() < 0.1, "std y {}", var.y.sqrt());
        assert!((var.z.sqrt() - 0.75).abs() < 0.05, "std z {}", var.z.sqrt());
        // correlation after one time constant (40 steps) is e^-1 = 0.368
        let lag = 40;
        let c = (0..n - lag)
            .map(|i| (g[i].x - mean.x) * (g[i + lag].x - mean.x))
            .sum::<f64>()
            / (n - lag) as f64;
        let rho = c / var.x;
        assert!((rho - (-1.0f64).exp()).abs() < 0.05, "rho {rho}");
    }

    #[test]
    fn deterministic_for_a_seed() {
        let run = |seed| {
            let mut w = Wind::new(&cfg(DVec3::ZERO, 1.0), seed);
            (1..100)
                .map(|i| w.sample(i as f64 * 0.01))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn repeated_time_holds_the_value() {
        let mut w = Wind::new(&cfg(DVec3::ZERO, 1.0), 2);
        let a = w.sample(1.0);
        assert_eq!(w.sample(1.0), a);
        assert_eq!(w.sample(0.5), a);
        assert_ne!(w.sample(1.1), a);
    }
}
