//! skillbus-record: the bus recorded into MCAP files and read back.
//!
//! * [`file`]: the recording format — one MCAP channel per key (its topic the key relative to
//!   the namespace), the payload bytes exactly as they travelled, the skillbus schema of each
//!   message as the channel's schema name, joins and leaves on `_liveliness`;
//! * [`recorder`]: [`Recorder`], which subscribes and writes a file as messages arrive
//!   (zstd chunks, closed at least every second so a crash loses at most the last one);
//! * [`info`]: [`Info`], what a recording holds (also of a file cut short by a crash);
//! * [`replay`]: a recording published again, at a rate or as fast as possible, losslessly;
//! * [`foxglove`]: [`foxglove::Views`], the JSON channels Foxglove and Lichtblick decode
//!   (scenes of the environments, episode statistics, a log), derived while recording;
//! * [`read`]: [`Experience`], the trajectories and whole episodes of a recording, for
//!   learners offline (`skillbus cst segment run.mcap`).

pub mod file;
pub mod foxglove;
pub mod info;
pub mod read;
pub mod recorder;
pub mod replay;

pub use file::{LIVELINESS_TOPIC, RecordError, Recording};
pub use foxglove::ViewConfig;
pub use info::{ChannelInfo, Info};
pub use read::{Experience, experience};
pub use recorder::{RecordConfig, RecordStats, Recorder, split_path};
pub use replay::{ReplayConfig, ReplayStats, replay};
