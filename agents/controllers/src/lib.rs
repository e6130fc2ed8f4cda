//! skillbus-controllers: the Red Room robot's innate controllers (seed §6.1.1), pure functions
//! of the state (and their own progress) to an action; no I/O.
//!
//! * [`view`]: where the robot's variables are, read off the environment's spec;
//! * [`drive`]: the base's control laws (turn on the spot, go to a point);
//! * [`navigate`], [`orient`], [`scan`], [`endpoint`]: the controllers; [`replay`]: an
//!   acquired skill's spline policy;
//! * [`innate`]: them as one type with a name and a motor modality;
//! * [`run`]: running controllers on any `Env` to completion, and scripted sequences.

pub mod drive;
pub mod endpoint;
pub mod innate;
pub mod navigate;
pub mod orient;
pub mod replay;
pub mod run;
pub mod scan;
pub mod status;
pub mod view;
mod watch;

pub use endpoint::{EndpointTarget, MoveEndpoint};
pub use innate::Innate;
pub use navigate::Navigate;
pub use replay::Replay;
pub use run::{ControllerRun, Outcome, SequenceRun, StepRecord, run_controller, run_sequence};
pub use status::{Command, Failure, Modality, Status};
pub use view::{FeatureView, RobotView, ViewError};
