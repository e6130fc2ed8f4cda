//! Skill trees from skill chains (seed §5.2.2, Fig. 5.5): a chain is merged into the tree from
//! its final segment back. At each level the candidates are the children of the node reached
//! so far (the roots at first); the hypotheses are "the segment is the same skill as candidate
//! c" for every candidate with its model and an overlapping box, and "it is a new skill", each
//! evaluated as eq. 5.3 over the same data (the segment and every candidate,
//! [`crate::merge::log_partition`]). The most probable wins; after a new skill, the rest of the
//! chain branches off as new nodes.

use crate::error::CstError;
use crate::marginal::Workspace;
use crate::merge::{MergeConfig, log_partition};
use crate::region::Region;
use crate::segment::Segment;
use crate::stats::SegmentStats;

/// A skill of the tree: the merged statistics of its segments.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeNode {
    pub model: usize,
    /// Summed merge statistics (merge basis, or the segmentation basis without one).
    pub stats: SegmentStats,
    pub region: Region,
    /// The skill executed after this one (towards the goal); `None` for a root.
    pub parent: Option<usize>,
    /// (chain, segment index) of every segment merged into the node.
    pub members: Vec<(usize, usize)>,
}

/// A forest of skills built chain by chain.
#[derive(Debug, Clone)]
pub struct SkillTree {
    config: MergeConfig,
    nodes: Vec<TreeNode>,
    chains: usize,
}

impl SkillTree {
    pub fn new(config: MergeConfig) -> SkillTree {
        SkillTree {
            config,
            nodes: Vec::new(),
            chains: 0,
        }
    }

    pub fn nodes(&self) -> &[TreeNode] {
        &self.nodes
    }

    /// Chains added so far.
    pub fn chains(&self) -> usize {
        self.chains
    }

    /// Nodes without a parent.
    pub fn roots(&self) -> Vec<usize> {
        self.children(None)
    }

    /// The nodes whose parent is `parent` (`None`: the roots).
    pub fn children(&self, parent: Option<usize>) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| self.nodes[i].parent == parent)
            .collect()
    }

    /// Merges a chain (segments in time order) into the tree; returns the node of each
    /// segment.
    ///
    /// # Errors
    /// As [`log_partition`].
    pub fn add_chain(&mut self, chain: &[Segment]) -> Result<Vec<usize>, CstError> {
        let id = self.chains;
        self.chains += 1;
        let mut ws = Workspace::new();
        let mut node_of = vec![0; chain.len()];
        let mut parent: Option<usize> = None;
        let mut branched = false;
        for (k, seg) in chain.iter().enumerate().rev() {
            let target = if branched {
                None
            } else {
                self.best_match(seg, parent, &mut ws)?
            };
            let node = match target {
                Some(c) => {
                    let n = &mut self.nodes[c];
                    n.stats = n.stats.combined(seg.merge_or_segment_stats())?;
                    n.region = n.region.union(&seg.region);
                    n.members.push((id, k));
                    c
                }
                None => {
                    branched = true;
                    self.nodes.push(TreeNode {
                        model: seg.model,
                        stats: seg.merge_or_segment_stats().clone(),
                        region: seg.region.clone(),
                        parent,
                        members: vec![(id, k)],
                    });
                    self.nodes.len() - 1
                }
            };
            node_of[k] = node;
            parent = Some(node);
        }
        Ok(node_of)
    }

    /// The candidate under `parent` that `seg` is most probably the same skill as, or `None`
    /// when a new skill is more probable.
    fn best_match(
        &self,
        seg: &Segment,
        parent: Option<usize>,
        ws: &mut Workspace,
    ) -> Result<Option<usize>, CstError> {
        let candidates = self.children(parent);
        let stats = seg.merge_or_segment_stats();
        let eligible: Vec<usize> = candidates
            .iter()
            .copied()
            .filter(|&c| {
                let n = &self.nodes[c];
                n.model == seg.model
                    && n.stats.features() == stats.features()
                    && (!self.config.require_overlap || n.region.overlaps(&seg.region))
            })
            .collect();
        if eligible.is_empty() {
            return Ok(None);
        }
        let separate: Vec<Vec<&SegmentStats>> = candidates
            .iter()
            .map(|&c| vec![&self.nodes[c].stats])
            .collect();
        let mut groups = separate.clone();
        groups.push(vec![stats]);
        let mut best = (log_partition(&groups, &self.config.prior, ws)?, None);
        for &c in &eligible {
            let mut groups = separate.clone();
            let at = candidates.iter().position(|&x| x == c).unwrap_or(0);
            groups[at].push(stats);
            let lp = log_partition(&groups, &self.config.prior, ws)?;
            if lp > best.0 {
                best = (lp, Some(c));
            }
        }
        Ok(best.1)
    }
}
