//! The data model of the bus (DESIGN.md §3): every message type, with its schema name and version.
//!
//! Messages are plain serde structs. Each implements [`Message`], which names its schema
//! (`skillbus.<Type>`) and version; the codec puts both on the wire and refuses a payload whose
//! schema or version differs from the one the receiver expects.

mod abstraction;
mod batch;
mod cst;
mod env;
mod library;
mod process;
mod skill;
mod stat;

pub use abstraction::{
    AbstractionScore, FitScore, InitialWeights, LibrarySource, SampleCount, SelectionParams,
    SelectionReply, SelectionRequest, SelectionSetup,
};
pub use batch::{
    BatchActions, BatchReply, BatchRequest, BatchSteps, BatchTransitions, SlotObservation,
    SlotRefusal, SlotReset,
};
pub use cst::{
    Modality, ModelLibrary, NoisePriorReading, SegmentInfo, SegmentParams, SegmentReply,
    SegmentRequest, TrajectorySegments,
};
pub use env::{
    Action, ActionSpace, EnvSpec, Feature, Geometry, Observation, Polygon, Reset, StepRequest,
    Trajectory, TrajectoryError, Transition, VarSpec,
};
pub use library::{
    ApplicableList, ApplicableSkill, EnvEntry, EnvList, LibraryStats, LogEntry, LogPage, PutAck,
    SkillPage, SkillRecord,
};
pub use process::ProcessInfo;
pub use skill::{
    Abstraction, Classifier, ClassifierKind, FourierKind, FourierSpec, LinearPolicy, Provenance,
    SkillDef, SkillTree, SplinePolicy, StateFeature, Termination,
};
pub use stat::EpisodeStat;

use serde::{Serialize, de::DeserializeOwned};

/// A type that travels on the bus: serde plus a schema name and version.
pub trait Message: Serialize + DeserializeOwned {
    /// Schema name without version, `skillbus.<Type>`.
    const SCHEMA: &'static str;
    /// Schema version; bumped on any incompatible change.
    const VERSION: u32;

    /// `skillbus.<Type>/v<N>`, the string carried in the Zenoh encoding's schema.
    fn schema_id() -> String {
        format!("{}/v{}", Self::SCHEMA, Self::VERSION)
    }
}

macro_rules! message {
    ($($ty:ty => $name:literal / $ver:literal),* $(,)?) => {
        $(impl Message for $ty {
            const SCHEMA: &'static str = $name;
            const VERSION: u32 = $ver;
        })*

        /// The JSON Schema of every bus message, by schema id (`skillbus.<Type>/v<N>`): the
        /// shape of its CBOR payload, for clients in other languages (`skillbus schema`).
        pub fn json_schemas() -> Vec<(String, schemars::Schema)> {
            vec![$((
                format!("{}/v{}", $name, $ver),
                schemars::generate::SchemaSettings::draft2020_12()
                    .into_generator()
                    .into_root_schema_for::<$ty>(),
            )),*]
        }
    };
}

message! {
    Observation => "skillbus.Observation" / 1,
    Action => "skillbus.Action" / 1,
    Reset => "skillbus.Reset" / 1,
    StepRequest => "skillbus.StepRequest" / 1,
    BatchRequest => "skillbus.BatchRequest" / 1,
    BatchReply => "skillbus.BatchReply" / 1,
    Transition => "skillbus.Transition" / 1,
    Trajectory => "skillbus.Trajectory" / 1,
    EnvSpec => "skillbus.EnvSpec" / 1,
    Abstraction => "skillbus.Abstraction" / 1,
    LinearPolicy => "skillbus.LinearPolicy" / 1,
    Classifier => "skillbus.Classifier" / 1,
    SkillDef => "skillbus.SkillDef" / 1,
    Termination => "skillbus.Termination" / 1,
    SkillTree => "skillbus.SkillTree" / 1,
    EpisodeStat => "skillbus.EpisodeStat" / 1,
    ProcessInfo => "skillbus.ProcessInfo" / 1,
    String => "skillbus.Text" / 1,
    SkillRecord => "skillbus.SkillRecord" / 1,
    SkillPage => "skillbus.SkillPage" / 1,
    ApplicableList => "skillbus.ApplicableList" / 1,
    PutAck => "skillbus.PutAck" / 1,
    EnvEntry => "skillbus.EnvEntry" / 1,
    EnvList => "skillbus.EnvList" / 1,
    LogPage => "skillbus.LogPage" / 1,
    LibraryStats => "skillbus.LibraryStats" / 1,
    SelectionRequest => "skillbus.SelectionRequest" / 1,
    SelectionReply => "skillbus.SelectionReply" / 1,
    SegmentRequest => "skillbus.SegmentRequest" / 1,
    SegmentReply => "skillbus.SegmentReply" / 1,
}
