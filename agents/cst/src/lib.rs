//! skillbus-cst: CST (seed ch. 5): segmenting trajectories into chains of skills by online MAP
//! changepoint detection, and merging chains into skill trees. No I/O.
//!
//! * [`ridge`]: ridge regression with λ by k-fold cross-validation (a segment's policy fit to
//!   continuous actions, seed §5.4.1).

pub mod ridge;

pub use ridge::{RidgeConfig, RidgeError, RidgeFit, fit_ridge};
