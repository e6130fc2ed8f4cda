//! skillbus-stats: the statistics of experiment results, pure and shared by the learning core,
//! the experiments and the dashboards: summaries with t-based confidence intervals, Student's t
//! distribution, Welch's and the paired t-test, Wilcoxon's signed-rank test, and the
//! Brown–Forsythe test of spread.

mod paired;
mod spread;
mod summary;
mod tdist;
mod welch;

pub use paired::{PairedTest, paired};
pub use spread::smaller_spread;
pub use summary::{Stats, SummaryRow, median, summarize};
pub use tdist::{t_cdf, t_quantile};
pub use welch::{WelchTest, welch};
