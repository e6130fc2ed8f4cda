//! skillbus-learn: the linear-function-approximation machinery every learner uses (seed §2.1,
//! §2.1.3, §3.3.1). No bus transport and no I/O.
//!
//! * [`fourier`]: the Fourier basis (eq. 2.3), full and independent, fast evaluation by angle
//!   addition, per-feature step sizes α/‖c‖; [`basis`]: the [`Basis`] trait and a one-hot basis.
//! * [`abstraction`]: σ and τ of a wire [`skillbus_wire::msg::Abstraction`]; [`encoder`]: state →
//!   (σ) → φ without allocating.
//! * [`qfunction`]: one weight vector per action, Q(s, ·), wire `LinearPolicy` conversion.
//! * [`td`]: Sarsa(λ) and Watkins's Q(λ), accumulating or replacing traces, ε-greedy with a
//!   seeded ChaCha8 RNG, SMDP updates (eq. 2.14); [`agent`]: the same on raw states.
//! * [`options`]: options with their own abstraction, initiation classifier, termination and
//!   reward R + c·T (eq. 3.2), and an agent whose action set grows as options are admitted.
//! * [`lstd`]: LSTD(λ) (eq. 2.9) with the regularised solve (A + ηI) w = b.
//! * [`classifier`]: evaluating wire classifiers, and learning initiation sets by weighted
//!   logistic regression or a clarabel soft-margin SVM over polynomial features ([`poly`]).
//! * [`kernels`]: the dense dot/axpy kernels of the hot path; [`scale`]: bounds → `[0, 1]`.
//! * [`flat`]: the flat Sarsa learner on any `Env` (the seed's baseline).
//! * [`run`]: what an experiment run gives a learner and what it reports per episode (the
//!   [`run::Learner`] interface; the harness that runs them is `skillbus-experiments`).

pub mod abstraction;
pub mod agent;
pub mod basis;
pub mod classifier;
pub mod encoder;
pub mod error;
pub mod flat;
pub mod fourier;
pub mod kernels;
pub mod lstd;
pub mod options;
pub mod poly;
pub mod qfunction;
pub mod run;
pub mod scale;
pub mod td;

pub use abstraction::AbstractionMap;
pub use agent::Agent;
pub use basis::{Basis, Indicator};
pub use classifier::{
    ClassWeighting, ConvergenceTest, InitiationClassifier, LogisticClassifier, LogisticConfig,
    SvmClassifier, SvmConfig,
};
pub use encoder::StateEncoder;
pub use error::LearnError;
pub use flat::{FlatConfig, FlatError, FlatLearner};
pub use fourier::FourierBasis;
pub use lstd::{Lstd, LstdError};
pub use qfunction::QFunction;
pub use td::{Method, SmdpReturn, TdConfig, TdControl, TraceKind};
