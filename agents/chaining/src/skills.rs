//! The skills a chaining agent announces: each option with a converged initiation set as a
//! wire [`SkillDef`] (abstraction, greedy policy weights, initiation classifier, target,
//! parent, provenance).
//!
//! The wire classifier is the option's own; that it excludes the sets of its siblings and
//! ancestors (seed §3.2.3) is a rule of the tree, carried by `parent` and the sibling links.

use skillbus_wire::msg::{Provenance, SkillDef, Termination};

use crate::agent::ChainingAgent;
use crate::tree::Stage;

/// Who is announcing, for ids and provenance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Announcer<'a> {
    /// Environment name the skills were learned in.
    pub env: &'a str,
    /// Agent name (provenance).
    pub agent: &'a str,
    /// Free-form provenance note (e.g. the run's seed).
    pub note: &'a str,
}

impl ChainingAgent {
    /// The skill definition of `node` at version `version`, if its initiation set has
    /// converged. `created_ms` is the caller's clock (this crate does no I/O).
    pub fn skill_def(
        &self,
        node: usize,
        version: u32,
        who: &Announcer<'_>,
        created_ms: u64,
    ) -> Option<SkillDef> {
        let n = self.tree().nodes.get(node)?;
        let Stage::Converged { episode } = n.stage else {
            return None;
        };
        let option = self.options().option(node).ok()?;
        let termination = match n.parent {
            None => Termination::Goal,
            Some(p) => Termination::InitiationOf(self.tree().nodes.get(p)?.id.clone()),
        };
        Some(SkillDef {
            id: n.id.clone(),
            name: option.name().to_owned(),
            version,
            env: who.env.to_owned(),
            abstraction: self.option_abstraction().clone(),
            policy: option.policy().to_policy(),
            initiation: option.initiation().to_msg(),
            termination,
            parent: n
                .parent
                .and_then(|p| self.tree().nodes.get(p))
                .map(|p| p.id.clone()),
            tags: vec!["skill-chaining".to_owned()],
            provenance: Provenance {
                agent: who.agent.to_owned(),
                trajectories: Vec::new(),
                note: format!(
                    "{}; created in episode {}, converged in episode {episode}, {} of {} executions succeeded",
                    who.note, n.created, n.successes, n.executions
                ),
            },
            created_ms,
            replay: None,
        })
    }
}
