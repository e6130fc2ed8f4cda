//! CST in process on trajectories from files (`skillbus cst segment`): the pipeline of
//! `skillbus_cst` under one set of parameters, and the lines that show its answer.

use skillbus_cst::{EnvShape, prepare};
use skillbus_wire::msg::{Abstraction, SegmentParams, SegmentReply, SkillDef, Trajectory};

use crate::{Context, ExperimentError};

/// What to segment with.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// The env the skills are for.
    pub env: String,
    /// The models: one per abstraction.
    pub abstractions: Vec<Abstraction>,
    pub shape: EnvShape,
    pub params: SegmentParams,
    /// Skill ids are `PREFIX-nK`.
    pub prefix: String,
    /// The skills' creation time, milliseconds since the Unix epoch.
    pub created_ms: u64,
}

/// The agent (and service) name the skills' provenance gives.
const AGENT: &str = "cst-cli";

impl Segmentation {
    /// Segments every trajectory, merges the chains into a tree and makes its skills.
    ///
    /// # Errors
    /// Bad parameters or names, or a trajectory the models cannot take (named).
    pub fn run(&self, trajectories: &[Trajectory]) -> Result<SegmentReply, ExperimentError> {
        let (mut builder, mut skills) = prepare(
            &self.env,
            &self.abstractions,
            self.shape.clone(),
            &self.params,
            &self.prefix,
            AGENT,
        )?;
        for t in trajectories {
            builder
                .add(t.clone())
                .with_context(|| format!("segmenting trajectory {}", t.id))?;
        }
        skills.created_ms = self.created_ms;
        Ok(builder.reply(AGENT, &skills)?)
    }
}

/// A line per trajectory (its segments, each `[start..end) model → skill`), then the tree
/// indented by depth (`ID (ABSTRACTION) NOTE`).
pub fn reply_lines(reply: &SegmentReply) -> Vec<String> {
    let mut lines: Vec<String> = reply
        .segments
        .iter()
        .map(|s| {
            let parts: Vec<String> = s
                .segments
                .iter()
                .map(|x| format!("[{}..{}) {} → {}", x.start, x.end, x.model, x.skill))
                .collect();
            format!("trajectory {}: {}", s.trajectory, parts.join(", "))
        })
        .collect();
    tree_lines(&reply.tree.skills, None, 0, &mut lines);
    lines
}

fn tree_lines(skills: &[SkillDef], parent: Option<&str>, depth: usize, out: &mut Vec<String>) {
    for d in skills.iter().filter(|d| d.parent.as_deref() == parent) {
        out.push(format!(
            "{}{} ({}) {}",
            "  ".repeat(depth),
            d.id,
            d.abstraction.name,
            d.provenance.note
        ));
        tree_lines(skills, Some(&d.id), depth + 1, out);
    }
}
