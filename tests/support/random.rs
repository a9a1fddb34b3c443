//! Deterministic random numbers for the integration tests.
#![allow(dead_code)]

/// A deterministic stream of numbers in [0, 1) (64-bit LCG, top 53 bits).
pub struct Stream(pub u64);

impl Stream {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A standard normal deviate (Box–Muller).
pub fn gauss(rng: &mut impl rand::Rng) -> f64 {
    let u: f64 = rng.gen_range(f64::EPSILON..1.0);
    let v: f64 = rng.gen();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}
