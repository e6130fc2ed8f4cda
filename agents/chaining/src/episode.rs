//! Running a skill-chaining agent for one episode on any [`Env`] — an in-process simulator or
//! a `RemoteEnv` on another host, with the same code — optionally recording the path and the
//! option that chose each step (for figures such as the seed's Fig. 3.5).

use skillbus_bus::Env;
use skillbus_bus::msg::Action;
use skillbus_learn::harness::EpisodeRecord;

use crate::agent::{ChainingAgent, TreeChanges};
use crate::error::ChainingError;

/// One visited state and the option that chose the action taken there (`None`: a primitive
/// chosen by the task policy).
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    pub state: Vec<f64>,
    pub option: Option<usize>,
}

/// What one episode did.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeReport {
    /// Return, steps and executions per skill id.
    pub record: EpisodeRecord,
    pub changes: TreeChanges,
    /// Every state with its option, and the final state with `None`, if asked for.
    pub trace: Option<Vec<TracePoint>>,
}

impl ChainingAgent {
    /// Runs one episode on `env` (reset with `reset_seed`), learning and growing the tree, for
    /// at most `config().task.max_steps` steps.
    ///
    /// # Errors
    /// The environment failed or a learning update did.
    pub fn episode<E: Env + ?Sized>(
        &mut self,
        env: &mut E,
        reset_seed: Option<u64>,
        trace: bool,
    ) -> Result<EpisodeReport, ChainingError> {
        let obs = env.reset(reset_seed)?;
        let mut path = trace.then(Vec::new);
        let (mut action, mut option) = self.begin(&obs.state)?;
        let mut state = obs.state;
        let (mut ret, mut steps) = (0.0, 0u64);
        let max_steps = self.config().task.max_steps;
        loop {
            let tr = env.step(&Action::Discrete(action))?;
            if let Some(p) = path.as_mut() {
                p.push(TracePoint {
                    state: std::mem::take(&mut state),
                    option,
                });
            }
            ret += tr.reward;
            steps += 1;
            let cut = !tr.terminal && (tr.truncated || steps >= max_steps);
            let next = self.observe(tr.reward, &tr.next_state, tr.terminal)?;
            state = tr.next_state;
            match next {
                Some((a, o)) if !cut => (action, option) = (a, o),
                _ => break,
            }
        }
        if let Some(p) = path.as_mut() {
            p.push(TracePoint {
                state,
                option: None,
            });
        }
        let (changes, used) = self.end_episode()?;
        let options_used = used
            .iter()
            .enumerate()
            .filter(|&(_, &n)| n > 0)
            .map(|(i, &n)| (self.tree().nodes[i].id.clone(), n))
            .collect();
        Ok(EpisodeReport {
            record: EpisodeRecord::new(ret, steps).with_options(options_used),
            changes,
            trace: path,
        })
    }
}
