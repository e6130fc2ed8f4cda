//! skillbus-learn: the linear-function-approximation machinery every learner uses (seed §2.1,
//! §2.1.3, §3.3.1). Pure library: no I/O, no bus transport.

pub mod classifier;
pub mod poly;
pub mod scale;
