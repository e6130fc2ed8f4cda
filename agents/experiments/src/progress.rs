//! The experiment progress bar (indicatif): episodes done out of the total, rate and ETA, on
//! stderr.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};

/// Whether to draw the progress bar.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Progress {
    /// Draw on stderr when it is a terminal (hidden when redirected, in CI, or with
    /// `TERM=dumb`).
    #[default]
    Auto,
    /// Never draw.
    Hidden,
}

const TEMPLATE: &str =
    "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} episodes  {rate}  ETA {eta}";

/// Episodes per second with a precision that suits the rate.
fn rate(state: &ProgressState, w: &mut dyn std::fmt::Write) {
    let r = state.per_sec();
    let _ = if r >= 100.0 {
        write!(w, "{r:.0} ep/s")
    } else {
        write!(w, "{r:.1} ep/s")
    };
}

/// A bar counting `total` episodes, labelled `label`.
pub(super) fn bar(total: u64, mode: Progress, label: &str) -> ProgressBar {
    let target = match mode {
        Progress::Auto => ProgressDrawTarget::stderr(),
        Progress::Hidden => ProgressDrawTarget::hidden(),
    };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    if let Ok(style) = ProgressStyle::with_template(TEMPLATE) {
        bar.set_style(style.with_key("rate", rate).progress_chars("=> "));
    }
    bar.set_prefix(label.to_owned());
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_is_valid_and_hidden_bar_counts() {
        assert!(ProgressStyle::with_template(TEMPLATE).is_ok());
        let b = bar(10, Progress::Hidden, "x");
        assert!(b.is_hidden());
        b.inc(3);
        assert_eq!(b.position(), 3);
        assert_eq!(b.length(), Some(10));
    }
}
