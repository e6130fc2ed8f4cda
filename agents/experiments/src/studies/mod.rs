//! The seed's experiments as library calls: each study is a plain configuration struct whose
//! `run` runs its conditions through the harness and returns the results; writing them is
//! [`crate::write_results`] and the study's own writers. The CLI (`skillbus experiment …`)
//! only turns flags into these structs and prints what they return.

pub mod abstraction_figures;
pub mod abstraction_selection;
pub mod chaining_figures;
pub mod chaining_trees;
pub mod cst_initiation;
pub mod cst_segment;
pub mod demo_pinball;
pub mod given_steps;
pub mod pinball_chaining;
pub mod pinball_cst;
pub mod pinball_cst_agents;
pub mod pinball_flat;
pub mod playroom;
pub mod playroom_skill;
pub mod redroom;
pub mod redroom_demo;
pub mod redroom_output;
pub mod starts;
pub mod steps;

/// What a study returns.
pub(crate) type Result<T> = std::result::Result<T, crate::ExperimentError>;

/// Writes `text` to `path`.
///
/// # Errors
/// The file cannot be written (named in the error).
pub fn write_text(path: &std::path::Path, text: &str) -> Result<()> {
    use crate::Context;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
