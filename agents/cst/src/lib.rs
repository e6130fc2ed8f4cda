//! skillbus-cst: CST (seed ch. 5): segmenting trajectories into chains of skills by online MAP
//! changepoint detection, and merging chains into skill trees. No I/O.
//!
//! * [`model`]: a model q = an abstraction's σ with a low-order segmentation basis and the
//!   higher-order merge basis ([`basis`]: Fourier or polynomial).
//! * [`stats`]: Fig. 5.4's incremental statistics (returns as targets through traces);
//!   [`returns`]: exact returns to the end of a whole trajectory (eq. 5.5).
//! * [`marginal`]: the segment log marginal likelihood of DESIGN §5 (eq. 5.3, Cholesky).
//! * [`prior`]: the noise/weight prior (σ_v², β_v, δ) and the geometric length prior.
//! * [`resample`]: Stratified Optimal Resampling (Fearnhead & Liu 2007).
//! * [`segmenter`]: the online MAP changepoint filter of Fig. 5.3 ([`config`]: its
//!   parameters; [`segment`]: the segments of the Viterbi path it returns).
//! * [`merge`]: the merge test (eq. 5.6, 5.7) and merging two chains; [`tree`]: merging
//!   chains into a skill tree at branches; [`region`]: the overlap boxes; [`alignment`]: the
//!   changepoint alignment bias for a second trajectory.
//! * [`synthetic`]: data with known changepoints and models (seed Fig. 5.1 and more);
//!   [`accuracy`]: scoring segmentations against them, the accuracy scenarios.
//! * [`ridge`]: ridge regression with λ by k-fold cross-validation (a segment's policy fit to
//!   continuous actions, seed §5.4.1).
//! * [`skills`]: a merged tree's nodes as wire `SkillDef`s (value fit or policy fit,
//!   initiation classifier, parent links); [`pipeline`]: trajectories → segments → tree →
//!   skills under wire `SegmentParams` (what the service and the CLI run).
//! * [`chaining_options`]: a merged tree's nodes as skill-chaining options (CST agents, seed
//!   §5.3.1): demonstration-trained initiation sets, policies by experience replay.

pub mod accuracy;
pub mod alignment;
pub mod basis;
pub mod chaining_options;
pub mod config;
pub mod error;
pub mod marginal;
pub mod merge;
mod merge_stats;
pub mod model;
mod particle;
pub mod pipeline;
pub mod prior;
pub mod region;
pub mod resample;
pub mod returns;
pub mod ridge;
pub mod segment;
pub mod segmenter;
pub mod skills;
pub mod stats;
pub mod synthetic;
pub mod tree;

pub use alignment::AlignmentBias;
pub use basis::SegmentBasis;
pub use chaining_options::{CstOptions, CstOptionsConfig, chaining_options};
pub use config::SegmenterConfig;
pub use error::CstError;
pub use marginal::{Workspace, log_marginal, log_marginal_parts, posterior_mean};
pub use merge::{ChainMerge, MergeConfig, log_partition, merge_chains, merge_log_odds};
pub use model::Model;
pub use pipeline::{CstSetup, EnvShape, TreeBuilder, prepare};
pub use prior::{LengthPrior, NoisePrior};
pub use region::Region;
pub use ridge::{RidgeConfig, RidgeError, RidgeFit, fit_ridge};
pub use segment::Segment;
pub use segmenter::{Segmenter, StepControl};
pub use skills::{ActionShape, Demonstration, SkillsConfig, skill_defs};
pub use stats::SegmentStats;
pub use tree::{SkillTree, TreeNode};
