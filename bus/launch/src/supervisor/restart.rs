//! The restart timing of `skillbus up`: what counts as a quick failure, and the backoff.

use std::time::Duration;

/// A run shorter than this counts as a quick failure for the restart limit.
pub const STABLE_RUN: Duration = Duration::from_secs(30);
const BACKOFF_START: Duration = Duration::from_millis(500);
const BACKOFF_MAX: Duration = Duration::from_secs(30);

/// The wait before restarting after the `quick_failures`-th quick failure in a row (≥ 1):
/// doubling from half a second, at most 30 s.
pub fn backoff(quick_failures: u32) -> Duration {
    BACKOFF_START
        .saturating_mul(1 << quick_failures.saturating_sub(1).min(16))
        .min(BACKOFF_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_backoff_doubles_up_to_its_cap() {
        assert_eq!(backoff(1), Duration::from_millis(500));
        assert_eq!(backoff(2), Duration::from_secs(1));
        assert_eq!(backoff(4), Duration::from_secs(4));
        assert_eq!(backoff(7), Duration::from_secs(30));
        assert_eq!(backoff(100), Duration::from_secs(30));
    }
}
