//! Seeded random numbers for the disturbance and friction draws.
//!
//! SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): 64 bits of state, passes BigCrush, and its
//! stream is fixed by this file alone, so a scenario's seed reproduces the same realisation on
//! every machine and every version of the tool — which a generic RNG crate does not promise
//! across its own releases. Trial i uses the seed `seed + i`, hashed by the first output.

/// A seeded stream of uniform numbers.
#[derive(Debug, Clone)]
pub struct Noise {
    state: u64,
}

impl Noise {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> Self {
        let mut n = Self { state: seed };
        // decorrelate neighbouring seeds (trial i and i + 1)
        n.state = n.next_u64();
        n
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi].
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproducible_and_uniform() {
        let (mut a, mut b) = (Noise::new(7), Noise::new(7));
        assert_eq!(a.next_u64(), b.next_u64());
        let mut n = Noise::new(1);
        let xs: Vec<f64> = (0..20000).map(|_| n.uniform(-2.0, 2.0)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.05, "{mean}");
        assert!((var - 16.0 / 12.0).abs() < 0.05, "{var}");
        assert!(xs.iter().all(|x| (-2.0..=2.0).contains(x)));
        assert_ne!(Noise::new(1).next_u64(), Noise::new(2).next_u64());
    }
}
