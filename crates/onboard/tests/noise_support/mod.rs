//! Shared by the tests that feed the GME filter noisy reports: standard
//! normal deviates from a fixed seed, so that a test sees the same reports
//! every run.

/// Deterministic normal noise (xorshift64* and Box-Muller).
pub struct Noise(pub u64);

impl Noise {
    /// A uniform deviate in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal deviate.
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}
