//! skillbus-abstraction: abstraction selection (seed ch. 4, §4.1, Fig. 4.2): picking, from a
//! library, the abstraction a new skill should learn in, from a few sample trajectories. No I/O.
//!
//! * [`trajectory`]: Fig. 4.2 lines 1–14, the per-trajectory weighted LSTD(1) statistics
//!   A, b, z, g, R_c, R_z with a per-sample ρ; [`statistics`]: their sums over trajectories
//!   (§4.1.2).
//! * [`fit`](mod@fit): lines 15–21, w = (A + ηI)⁻¹ b by Cholesky with a pivot test for singularity,
//!   the weighted error e with its rounding bound, β, the log-likelihood (eq. 4.5) and the BIC
//!   (eq. 4.1), in log space.
//! * [`posterior`]: P(M_i | D) ∝ P(M_i) exp(BIC_i) by log-sum-exp; [`ranking`]: every
//!   abstraction's score and the choice.
//! * [`selector`]: the library, samples and trajectories in, rankings and selections out;
//!   [`sample`]: one incoming sample; `tracker` (private): σ and Φ of one abstraction.
//! * [`initial`]: the chosen fit as an initial value function (and as option Q weights).
//! * [`session`]: one skill's selection fed trajectory by trajectory, in process or remote.
//! * [`decision`]: commit after k episodes at 95 % confidence, switch only at 95 % (§4.2.2).
//! * [`accuracy`]: selection accuracy and confidence over sample trajectories (Fig. 4.5–4.7).
//! * [`config`]: γ, ρ, η (seed defaults), the selection basis order, the sample size n of the
//!   BIC ([`SampleCount`]: the seed's m or an effective size of the weights); [`error`]: typed
//!   errors.
//! * [`wire`]: the `abstraction/select` messages to and from the core types (pure);
//!   [`table`]: a reply as the text `skillbus abstraction select` prints.
//! * The bus service and its clients live in `skillbus-services` (this crate does no I/O).

pub mod accuracy;
pub mod config;
pub mod decision;
pub mod error;
pub mod fit;
pub mod initial;
pub mod posterior;
pub mod ranking;
pub mod sample;
pub mod selector;
pub mod session;
pub mod statistics;
pub mod table;
mod tracker;
pub mod trajectory;
pub mod wire;

pub use config::{DEFAULT_ETA, DEFAULT_GAMMA, DEFAULT_RHO, SampleCount, SelectorConfig};
pub use decision::{Commitment, Decision, DecisionRule};
pub use error::SelectError;
pub use fit::{Fit, fit};
pub use initial::InitialValue;
pub use posterior::{Prior, log_posterior, log_sum_exp};
pub use ranking::{RankEntry, Ranking, Selection};
pub use sample::Sample;
pub use selector::Selector;
pub use session::{LocalSession, SelectionSession, SessionError};
pub use statistics::Statistics;
pub use trajectory::TrajectoryStats;
