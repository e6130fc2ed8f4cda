//! Per-run seeds derived from one base seed with SplitMix64, so that any single run can be
//! reproduced on its own.
//!
//! Run `k` of an experiment with base seed `b` gets the `(k+1)`-th output of a SplitMix64
//! generator seeded with `b` (Steele, Lea & Flood 2014; Vigna's `splitmix64.c`):
//!
//! ```text
//! run_seed(b, k) = mix(b + (k + 1) · 0x9E3779B97F4A7C15)      (wrapping arithmetic)
//! mix(z)         = z ^= z >> 30; z *= 0xBF58476D1CE4E5B9;
//!                  z ^= z >> 27; z *= 0x94D049BB133111EB; z ^ (z >> 31)
//! ```
//!
//! `mix` is a bijection, so the runs of one experiment never share a seed, and run `k` needs no
//! other run to be computed first. Every condition of an experiment gets the same seed for the
//! same run index (common random numbers: paired comparisons between conditions).

/// The SplitMix64 increment (2⁶⁴ / φ, odd).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (a bijection of `u64`).
#[must_use]
pub fn splitmix64_mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `run` of an experiment with base seed `base` (see the module docs).
#[must_use]
pub fn run_seed(base: u64, run: u64) -> u64 {
    splitmix64_mix(base.wrapping_add(run.wrapping_add(1).wrapping_mul(GAMMA)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plain SplitMix64 generator, as in Vigna's reference implementation.
    struct SplitMix64(u64);
    impl SplitMix64 {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(GAMMA);
            splitmix64_mix(self.0)
        }
    }

    #[test]
    fn matches_reference_outputs() {
        // Published test vector: SplitMix64 seeded with 1234567.
        let mut g = SplitMix64(1_234_567);
        let want = [
            6_457_827_717_110_365_317_u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(g.next(), w);
        }
        assert_eq!(run_seed(0, 0), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn run_k_is_the_k_plus_first_output_of_the_stream() {
        for base in [0_u64, 1, 42, u64::MAX] {
            let mut g = SplitMix64(base);
            for k in 0..100 {
                assert_eq!(run_seed(base, k), g.next(), "base {base}, run {k}");
            }
        }
    }

    #[test]
    fn runs_and_bases_get_distinct_seeds() {
        let mut seen = std::collections::HashSet::new();
        for base in 0..20 {
            for run in 0..50 {
                assert!(
                    seen.insert(run_seed(base, run)),
                    "collision at {base}/{run}"
                );
            }
        }
    }
}
