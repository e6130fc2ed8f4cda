//! The flat Sarsa learner on Pinball (seed §3.3.1's baseline), one condition `flat`.

use skillbus_learn::{FlatConfig, FlatLearner};
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;

use crate::{
    Condition, EpisodeRecord, ExperimentError, ExperimentResult, HarnessConfig, RunContext,
    run_experiment,
};

/// The flat learner on one table: runs × episodes as `harness` says.
#[derive(Debug, Clone)]
pub struct PinballFlat {
    pub table: PinballConfig,
    pub rules: Rules,
    pub learner: FlatConfig,
    pub harness: HarnessConfig,
}

impl PinballFlat {
    /// Runs every run of the `flat` condition.
    ///
    /// # Errors
    /// A bad harness or learner configuration, or a failed run.
    pub fn run(&self) -> Result<ExperimentResult, ExperimentError> {
        let condition = Condition::from_fn(
            "flat",
            |ctx: RunContext, emit: &mut dyn FnMut(EpisodeRecord)| {
                let mut env = Pinball::new(
                    self.table.clone(),
                    PinballOptions {
                        rules: self.rules,
                        seed: ctx.seed,
                        max_steps: None,
                    },
                );
                let mut learner = FlatLearner::new(env.spec(), self.learner, ctx.seed)?;
                for _ in 0..ctx.episodes {
                    emit(learner.episode(&mut env, None)?);
                }
                Ok::<(), skillbus_learn::FlatError>(())
            },
        );
        Ok(run_experiment(&[condition], &self.harness)?)
    }
}
