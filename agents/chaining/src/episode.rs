//! Running a skill-chaining agent for one episode on any [`Env`] — an in-process simulator or
//! a `RemoteEnv` on another host, with the same code — optionally recording the path and the
//! option that chose each step (for figures such as the seed's Fig. 3.5).

use skillbus_learn::run::EpisodeRecord;
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

use crate::agent::{ChainingAgent, TreeChanges};
use crate::error::ChainingError;

/// One visited state and the option that chose the action taken there (`None`: a primitive
/// chosen by the task policy).
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    pub state: Vec<f64>,
    pub option: Option<usize>,
}

/// Where one episode's steps went.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepSplit {
    /// Primitive steps taken where no admitted option could start.
    pub outside: u64,
    /// Primitive steps taken where some admitted option could have started.
    pub inside: u64,
    /// Steps chosen by an option's policy.
    pub options: u64,
    /// Option executions that ended in the episode.
    pub executions: u32,
    /// Those that did not reach their target (within s_max, or before the episode ended).
    pub failures: u32,
}

/// What one episode did.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeReport {
    /// Return, steps and executions per skill id.
    pub record: EpisodeRecord,
    /// Where the steps went.
    pub split: StepSplit,
    pub changes: TreeChanges,
    /// Every state with its option, and the final state with `None`, if asked for.
    pub trace: Option<Vec<TracePoint>>,
}

impl ChainingAgent {
    /// Executions and successes of every option so far.
    fn outcomes(&self) -> (u32, u32) {
        self.tree()
            .nodes
            .iter()
            .fold((0, 0), |(x, s), n| (x + n.executions, s + n.successes))
    }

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
        let mut split = StepSplit::default();
        let before = self.outcomes();
        let max_steps = self.config().task.max_steps;
        loop {
            match option {
                Some(_) => split.options += 1,
                None if self.options().option_available() => split.inside += 1,
                None => split.outside += 1,
            }
            let tr = match env.step(&Action::Discrete(action)) {
                Ok(tr) => tr,
                Err(e) => {
                    // The episode is cut where the environment failed (a lost remote simulator):
                    // end it as a step cap would, so that the next one starts clean.
                    let _ = self.end_episode();
                    return Err(e.into());
                }
            };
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
        let after = self.outcomes();
        split.executions = after.0 - before.0;
        split.failures = split.executions - (after.1 - before.1);
        let options_used = used
            .iter()
            .enumerate()
            .filter(|&(_, &n)| n > 0)
            .map(|(i, &n)| (self.tree().nodes[i].id.clone(), n))
            .collect();
        Ok(EpisodeReport {
            record: EpisodeRecord::new(ret, steps).with_options(options_used),
            split,
            changes,
            trace: path,
        })
    }
}
