//! Deterministic random numbers: SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable
//! pseudorandom number generators", OOPSLA), self-written so that a run's numbers never change
//! with a dependency's version.
//!
//! Every spray event draws from its own stream, seeded from the scene seed, the particle id
//! and the event kind ([`SplitMix64::for_event`]): the numbers an event gets do not depend on
//! the order in which events are processed, on threads, or on where a run was resumed.

/// The SplitMix64 generator: a 64-bit state advanced by the golden-ratio increment and mixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The generator of one event: seed, particle id and event kind mixed together.
    pub fn for_event(seed: u64, id: u64, kind: u64) -> Self {
        let mut g = Self::new(seed ^ 0x6a09_e667_f3bc_c909);
        let a = g.next_u64() ^ id.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        let mut g = Self::new(a);
        let b = g.next_u64() ^ kind.wrapping_mul(0xbf58_476d_1ce4_e5b9);
        Self::new(b)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number (Box–Muller; one of the pair is used).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A log-normal number with median `median` and geometric standard deviation `spread`
    /// (≥ 1): `median × spread^N(0,1)`.
    pub fn log_normal(&mut self, median: f64, spread: f64) -> f64 {
        median * (spread.ln() * self.normal()).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // Reference values of SplitMix64 seeded with 0 (as in Vigna's splitmix64.c).
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(g.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn log_normal_median_and_spread_are_recovered() {
        // Sample median of 20 000 draws is within 3 % of the set median, and the standard
        // deviation of ln D is ln(spread) within 3 %.
        let mut g = SplitMix64::new(7);
        let mut v: Vec<f64> = (0..20_000).map(|_| g.log_normal(4e-4, 1.6)).collect();
        let logs: Vec<f64> = v.iter().map(|d| d.ln()).collect();
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        let sd = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
        v.sort_by(f64::total_cmp);
        let median = v[v.len() / 2];
        assert!((median / 4e-4 - 1.0).abs() < 0.03, "{median}");
        assert!((sd / 1.6f64.ln() - 1.0).abs() < 0.03, "{sd}");
    }
}
