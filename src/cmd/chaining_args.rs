//! The skill-chaining agent's parameters on the command line, shared by `agent chaining` and
//! `experiment pinball-chaining`: a preset (the seed's first or second Pinball instance), an
//! optional TOML file over it, then any single flag over both.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use skillbus_chaining::ChainingConfig;
use skillbus_chaining::config::{InitialValue, OffPolicy, Weighting};

/// Which of the seed's settings to start from (Table 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// First instance: 4th-order task basis, α = 0.001.
    First,
    /// Second instance: 5th-order task basis, α = 0.0005.
    Second,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WeightingArg {
    Seed,
    Balanced,
    Uniform,
}

impl From<WeightingArg> for Weighting {
    fn from(w: WeightingArg) -> Weighting {
        match w {
            WeightingArg::Seed => Weighting::Seed,
            WeightingArg::Balanced => Weighting::Balanced,
            WeightingArg::Uniform => Weighting::Uniform,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InitialValueArg {
    Q,
    Backup,
}

impl From<InitialValueArg> for InitialValue {
    fn from(v: InitialValueArg) -> InitialValue {
        match v {
            InitialValueArg::Q => InitialValue::Q,
            InitialValueArg::Backup => InitialValue::Backup,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OffPolicyArg {
    Set,
    Everywhere,
    UntilConverged,
}

impl From<OffPolicyArg> for OffPolicy {
    fn from(v: OffPolicyArg) -> OffPolicy {
        match v {
            OffPolicyArg::Set => OffPolicy::Set,
            OffPolicyArg::Everywhere => OffPolicy::Everywhere,
            OffPolicyArg::UntilConverged => OffPolicy::UntilConverged,
        }
    }
}

/// Skill-chaining parameters (defaults: seed Table 3.1).
#[derive(Debug, Clone, Args)]
pub struct ChainingArgs {
    /// Base settings.
    #[arg(long, value_enum, default_value = "first")]
    pub preset: Preset,
    /// TOML file over the preset: sections [task], [option], [tree], [initiation].
    #[arg(long, value_name = "FILE")]
    pub chaining_config: Option<PathBuf>,
    /// Task: Fourier order.
    #[arg(long)]
    pub task_order: Option<u32>,
    /// Task: α.
    #[arg(long)]
    pub task_alpha: Option<f64>,
    /// Task: ε.
    #[arg(long)]
    pub task_epsilon: Option<f64>,
    /// Task: Sarsa λ.
    #[arg(long)]
    pub task_lambda: Option<f64>,
    /// Step cap per episode.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Options: Fourier order.
    #[arg(long)]
    pub option_order: Option<u32>,
    /// Options: α_o.
    #[arg(long)]
    pub option_alpha: Option<f64>,
    /// Options: ε_o.
    #[arg(long)]
    pub option_epsilon: Option<f64>,
    /// Options: completion reward c of R + c·T.
    #[arg(long)]
    pub completion_reward: Option<f64>,
    /// Options: learn off-policy from the transitions out of their initiation set only, or
    /// from every transition outside the sets they must not overlap.
    #[arg(long, value_enum)]
    pub option_off_policy: Option<OffPolicyArg>,
    /// b_max (0: unbounded).
    #[arg(long)]
    pub max_branching: Option<u32>,
    /// Gestation period g, in episodes.
    #[arg(long)]
    pub gestation: Option<u32>,
    /// s_max, steps before an option execution fails.
    #[arg(long)]
    pub skill_steps: Option<u32>,
    /// Initiation classifier: polynomial degree.
    #[arg(long)]
    pub init_degree: Option<u32>,
    /// Initiation classifier: η.
    #[arg(long)]
    pub init_rate: Option<f64>,
    /// Initiation classifier: sweeps per new data point k.
    #[arg(long)]
    pub init_sweeps: Option<u32>,
    /// Initiation classifier: ε_I.
    #[arg(long)]
    pub init_convergence: Option<f64>,
    /// Initiation classifier: δ_max.
    #[arg(long)]
    pub init_distance: Option<f64>,
    /// Initiation classifier: apply δ_max while still learning (true) or only once converged
    /// (false, the seed's wording).
    #[arg(long)]
    pub init_restrict_early: Option<bool>,
    /// Q(s, o) at admission from the task's Q(s, a) of the triggering transitions (`q`, the
    /// seed's wording) or from their one-step backups r + max Q(s', ·) (`backup`).
    #[arg(long, value_enum)]
    pub initial_value: Option<InitialValueArg>,
    /// κ in (0, 1]: after a failed option execution the task's Q(s, o) moves at its start
    /// state a fraction κ of the way to the execution's return; 0 (default): the task's α.
    #[arg(long)]
    pub option_failure_step: Option<f64>,
    /// κ in (0, 1] after a successful option execution, as `--option-failure-step`; 0
    /// (default): the task's α.
    #[arg(long)]
    pub option_success_step: Option<f64>,
    /// A converged option's execution ends, failed, on its first step out of its initiation
    /// set (default false: at its target or after s_max steps, the seed).
    #[arg(long)]
    pub option_end_outside: Option<bool>,
    /// A converged option may be started only within this distance of one of its positive
    /// examples (default: anywhere in its set, the seed).
    #[arg(long)]
    pub option_start_distance: Option<f64>,
    /// Initiation classifier: keep training a set after it has converged (true, the seed's
    /// reading, default) or freeze it then (false).
    #[arg(long)]
    pub init_keep_learning: Option<bool>,
    /// Initiation classifier, with `--init-keep-learning true`: older examples per class a
    /// converged set is retrained over with each new batch (a uniform sample); 0: all of them.
    #[arg(long)]
    pub init_keep_reservoir: Option<usize>,
    /// Initiation classifier, with `--init-keep-learning true`: a converged set's second failure
    /// within δ_max of a start also drops the positives within δ_max of it (not in the seed;
    /// default true).
    #[arg(long)]
    pub init_forget_failed: Option<bool>,
    /// Initiation set before its first success: the last N states up to every gestation
    /// trigger of its target (1: the triggering state alone).
    #[arg(long)]
    pub init_trigger_window: Option<u32>,
    /// Initiation set before its first success: leave out the δ_max neighbourhood of the
    /// states it failed from (true, default) or let failures change nothing until then.
    #[arg(long)]
    pub init_early_negatives: Option<bool>,
    /// Initiation classifier: the convergence test also needs a failed execution (default
    /// false).
    #[arg(long)]
    pub init_converge_after_failure: Option<bool>,
    /// Initiation classifier: class weights.
    #[arg(long, value_enum)]
    pub weighting: Option<WeightingArg>,
}

impl ChainingArgs {
    /// The configuration: preset, then the TOML file, then the flags.
    pub fn config(&self) -> Result<ChainingConfig> {
        let mut c = match self.preset {
            Preset::First => ChainingConfig::pinball(),
            Preset::Second => ChainingConfig::pinball_hard(),
        };
        if let Some(path) = &self.chaining_config {
            c = with_file(c, path)?;
        }
        set(&mut c.task.order, self.task_order);
        set(&mut c.task.alpha, self.task_alpha);
        set(&mut c.task.epsilon, self.task_epsilon);
        set(&mut c.task.lambda, self.task_lambda);
        set(&mut c.task.max_steps, self.max_steps);
        set(&mut c.option.order, self.option_order);
        set(&mut c.option.alpha, self.option_alpha);
        set(&mut c.option.epsilon, self.option_epsilon);
        set(&mut c.option.completion_reward, self.completion_reward);
        set(
            &mut c.option.off_policy,
            self.option_off_policy.map(Into::into),
        );
        if let Some(b) = self.max_branching {
            c.tree.max_branching = (b > 0).then_some(b);
        }
        set(&mut c.tree.gestation, self.gestation);
        set(&mut c.tree.max_skill_steps, self.skill_steps);
        set(&mut c.initiation.degree, self.init_degree);
        set(&mut c.initiation.learning_rate, self.init_rate);
        set(&mut c.initiation.sweeps, self.init_sweeps);
        set(&mut c.initiation.convergence, self.init_convergence);
        set(&mut c.initiation.max_distance, self.init_distance);
        set(&mut c.initiation.restrict_early, self.init_restrict_early);
        set(&mut c.initiation.keep_learning, self.init_keep_learning);
        set(&mut c.initiation.keep_reservoir, self.init_keep_reservoir);
        set(&mut c.initiation.forget_failed, self.init_forget_failed);
        set(&mut c.initiation.trigger_window, self.init_trigger_window);
        set(&mut c.initiation.early_negatives, self.init_early_negatives);
        set(
            &mut c.initiation.converge_after_failure,
            self.init_converge_after_failure,
        );
        set(
            &mut c.option.initial_value,
            self.initial_value.map(Into::into),
        );
        set(&mut c.initiation.weighting, self.weighting.map(Into::into));
        set(&mut c.option.failure_step, self.option_failure_step);
        set(&mut c.option.success_step, self.option_success_step);
        set(&mut c.option.end_outside, self.option_end_outside);
        if let Some(d) = self.option_start_distance {
            c.option.start_distance = Some(d);
        }
        Ok(c)
    }
}

/// `base` with the settings of the TOML file at `path` over it (the `--chaining-config`
/// format); its errors name the file, line and column.
pub fn with_file(base: ChainingConfig, path: &Path) -> Result<ChainingConfig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(ChainingConfig::from_toml(
        &text,
        &path.display().to_string(),
        base,
    )?)
}

fn set<T>(field: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *field = v;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_file_changes_only_the_settings_it_names_and_its_errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("given.toml");
        std::fs::write(&good, "[option]\nend_outside = true\n").unwrap();
        let base = ChainingConfig::pinball();
        let mut expected = base;
        expected.option.end_outside = true;
        assert_eq!(with_file(base, &good).unwrap(), expected);

        let bad = dir.path().join("bad.toml");
        std::fs::write(
            &bad,
            "[option]\nend_outside = true\nstart_distanse = 0.05\n",
        )
        .unwrap();
        let e = format!("{:#}", with_file(base, &bad).unwrap_err());
        assert!(e.contains(&format!("{}:3:", bad.display())), "{e}");
        assert!(e.contains("start_distanse"), "{e}");
        let missing = dir.path().join("none.toml");
        let e = format!("{:#}", with_file(base, &missing).unwrap_err());
        assert!(e.contains("none.toml"), "{e}");
    }
}
