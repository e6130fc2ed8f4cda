//! Parameters of skill chaining, grouped as the seed's Table 3.1 groups them; `Default` is the
//! first Pinball instance, [`ChainingConfig::pinball_hard`] the second. Every field can be set
//! from a TOML file ([`ChainingConfig::from_toml`]) whose errors name the file, line and column.

use serde::{Deserialize, Serialize};
use skillbus_learn::td::TraceKind;
use skillbus_learn::{ClassWeighting, FlatConfig};

use crate::error::ChainingError;

/// Task value-function learning: Sarsa over a full Fourier basis of the whole state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Fourier order: 4 → 625 features per action over Pinball's 4 variables (5 → 1296).
    pub order: u32,
    /// α: 0.001 (0.0005).
    pub alpha: f64,
    pub gamma: f64,
    /// The seed says "Sarsa" with no λ; 0 is that literal reading.
    pub lambda: f64,
    /// ε: 0.01.
    pub epsilon: f64,
    /// Step cap per episode (cut, not terminal).
    pub max_steps: u64,
}

impl Default for TaskConfig {
    fn default() -> TaskConfig {
        TaskConfig {
            order: 4,
            alpha: 0.001,
            gamma: 1.0,
            lambda: 0.0,
            epsilon: 0.01,
            max_steps: 10_000,
        }
    }
}

impl TaskConfig {
    /// The flat learner with these settings (Sarsa, replacing traces): the task learner of a
    /// chaining agent, and the flat condition it is compared with.
    #[must_use]
    pub fn flat(&self) -> FlatConfig {
        FlatConfig {
            order: self.order,
            alpha: self.alpha,
            gamma: self.gamma,
            lambda: self.lambda,
            epsilon: self.epsilon,
            traces: TraceKind::Replacing,
            max_steps: self.max_steps,
        }
    }
}

/// Option value-function learning: Q-learning over each option's own Fourier basis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptionConfig {
    /// Fourier order: 3 → 256 features per action.
    pub order: u32,
    /// α_o: 0.0005.
    pub alpha: f64,
    pub gamma: f64,
    /// ε_o: 0.01.
    pub epsilon: f64,
    /// c of R_o = R + c·T (eq. 3.2). The seed gives no value; 0 makes every option a
    /// shortest-path problem to its target under the task's own step costs.
    pub completion_reward: f64,
    /// What Q(s, o) is initialised from, per transition that triggered the option's target
    /// during gestation (the largest is used).
    pub initial_value: InitialValue,
    /// Which of the agent's transitions an option's policy learns from off-policy.
    pub off_policy: OffPolicy,
    /// κ in (0, 1]: after a failed execution the task's Q(s, o) moves at the start state a
    /// fraction κ of the way to the execution's return (a normalised step); 0: the task's α
    /// (the seed).
    pub failure_step: f64,
    /// The same after a successful execution (0: off, the seed).
    pub success_step: f64,
    /// A converged option's execution ends, failed, on the first step out of its initiation
    /// set instead of running on to s_max (not in the seed, whose options end at their target
    /// or after s_max steps). Every state of a successful execution is a positive example,
    /// so a converged set holds the paths the option has succeeded along; off them it is
    /// stopped near the set rather than after carrying the ball elsewhere.
    pub end_outside: bool,
    /// A converged option may be started only within this distance (raw state) of one of its
    /// positive examples, less than the δ_max that bounds its set (not in the seed; `None`:
    /// anywhere in its set). The set stays the target of its children, so they hand the
    /// ball over at the set's rim, and the task starts the option further in.
    pub start_distance: Option<f64>,
}

/// Which transitions (taken by the task policy or by another option) an option learns from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OffPolicy {
    /// Those from a state in its initiation set (seed §3.3.1: "off-policy updates to an
    /// option for states outside its initiation set were ignored"). The seed's sets start
    /// "true everywhere"; ours start as a small neighbourhood (see [`crate::initiation`]), so
    /// read this way an option's policy learns only there.
    Set,
    /// Every transition from a state outside the sets it must not overlap (its target's,
    /// ancestors' and siblings'): everything the seed's "true everywhere" set would let it
    /// learn from, for the whole run.
    Everywhere,
    /// `Everywhere` until the option's initiation set has converged, then `Set`: the seed's
    /// rule over a set that is "true everywhere" until it has been learned (not in the seed
    /// as such; ours start small, see [`crate::initiation`]). A converged option's policy then
    /// learns from where it can be executed only.
    #[serde(rename = "until-converged")]
    UntilConverged,
}

/// The value of a transition s –a→ s' that triggered an option's target (seed §3.3.1: "we
/// sampled the Q values of transitions that triggered the option's target event during its
/// gestation, and initialized Q(s, o) to the maximum of these values").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitialValue {
    /// The task's Q(s, a) (the literal reading, default).
    Q,
    /// Its one-step backup r + γ max_b Q(s', b): for the goal option the goal reward itself.
    /// Q(s, a) near the goal is still far below it after a few episodes, and keeps rising
    /// after admission, so an option admitted with it is soon below the primitives there and,
    /// at ε = 0.01, is hardly ever executed.
    Backup,
}

impl Default for OptionConfig {
    fn default() -> OptionConfig {
        OptionConfig {
            order: 3,
            alpha: 0.0005,
            gamma: 1.0,
            epsilon: 0.01,
            completion_reward: 0.0,
            initial_value: InitialValue::Q,
            off_policy: OffPolicy::Set,
            failure_step: 0.0,
            success_step: 0.0,
            end_outside: false,
            start_distance: None,
        }
    }
}

/// The skill-chaining parameters proper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TreeConfig {
    /// b_max, options per target event (3); `None` is unbounded.
    pub max_branching: Option<u32>,
    /// g, episodes of off-policy learning before an option can be executed (10): whole
    /// episodes after the one it was created in.
    pub gestation: u32,
    /// s_max, steps before an execution counts as failed (250).
    pub max_skill_steps: u32,
    /// Create new options (false: only use and refine the options the agent was given).
    pub discover: bool,
}

impl Default for TreeConfig {
    fn default() -> TreeConfig {
        TreeConfig {
            max_branching: Some(3),
            gestation: 10,
            max_skill_steps: 250,
            discover: true,
        }
    }
}

/// The initiation-set classifier: weighted logistic regression over polynomial features.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitiationConfig {
    /// Polynomial degree: 2 → 81 features over 4 variables.
    pub degree: u32,
    /// η: 0.1.
    pub learning_rate: f64,
    /// k, sweeps per new data point: 100.
    pub sweeps: u32,
    /// ε_I: converged when the mean weight change stays below it for two episodes (0.15).
    pub convergence: f64,
    /// Consecutive episodes below ε_I (2).
    pub convergence_episodes: u32,
    /// δ_max (0.1): the set is restricted to this distance of a positive example once
    /// converged (the seed), or from admission with `restrict_early`.
    pub max_distance: f64,
    /// Apply δ_max while the set is still being learned too, not only once it has converged
    /// (default on: on the first Pinball instance the over-general sets of options still
    /// learning cost many failed 250-step executions; see the README).
    pub restrict_early: bool,
    /// Keep training an initiation set with the examples of later executions once it has
    /// converged (true: the seed's reading — ch. 5 says CST's sets were "updated thereafter as
    /// in Chapter 3"). Default true; false freezes the set at convergence (the README has
    /// both measured).
    pub keep_learning: bool,
    /// With `keep_learning`: once converged, each new batch (one execution's examples) is
    /// trained by the k sweeps over the batch and a class-balanced uniform sample (reservoir)
    /// of at most this many older examples per class, instead of over all of them; 0: all (the
    /// seed's rule, whose cost grows with the thousands of positives a set collects). 500 by
    /// default: ≈ 6 per feature per class, and at least as many as most sets hold when they
    /// converge, so a set is first retrained on all of its data.
    pub keep_reservoir: usize,
    /// With `keep_learning`: once converged, an execution that fails from within δ_max of a
    /// state the option has failed from before also removes the positives within δ_max of its
    /// start from the δ_max restriction, so the start leaves the set (the logistic boundary
    /// over 2nd-order features cannot cut out such small regions). Not in the seed; default
    /// true (measured: the given options gain, chaining is unchanged; see the README).
    pub forget_failed: bool,
    /// States an option's set starts from before its first success: for every transition that
    /// triggered its target while it gestated, the last this-many states of the episode up to
    /// it (1: the triggering state alone, the default). Those states reached the target within
    /// that many steps, and the gestating policy learned off-policy along them; the seed
    /// starts the set "true everywhere" instead (see [`crate::initiation`]).
    pub trigger_window: u32,
    /// Before its first success, leave the δ_max neighbourhood of every state the option failed
    /// from out of its set (true, default: those starts are the seed's negative examples, and a
    /// negative shrinks the seed's set around it); false: failures change nothing until the
    /// first success, so an option can fail from the same place again and again.
    pub early_negatives: bool,
    /// The convergence test also needs a failed execution: a set that has only succeeded has
    /// no learned boundary yet (default false).
    pub converge_after_failure: bool,
    /// Class weights. Default [`Weighting::Balanced`]: the seed's wording (positives by f₊)
    /// amplifies the majority class, against its stated aim "to balance positive and negative
    /// examples"; on the first Pinball instance it also learned worse (see the README).
    pub weighting: Weighting,
}

impl Default for InitiationConfig {
    fn default() -> InitiationConfig {
        InitiationConfig {
            degree: 2,
            learning_rate: 0.1,
            sweeps: 100,
            convergence: 0.15,
            convergence_episodes: 2,
            max_distance: 0.1,
            restrict_early: true,
            keep_learning: true,
            keep_reservoir: 500,
            forget_failed: true,
            trigger_window: 1,
            early_negatives: true,
            converge_after_failure: false,
            weighting: Weighting::Balanced,
        }
    }
}

/// Class weights of the initiation classifier (see [`ClassWeighting`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// The seed's wording: positives by f₊, negatives by f₋.
    Seed,
    /// Positives by f₋, negatives by f₊ (balances the classes).
    Balanced,
    Uniform,
}

impl From<Weighting> for ClassWeighting {
    fn from(w: Weighting) -> ClassWeighting {
        match w {
            Weighting::Seed => ClassWeighting::Seed,
            Weighting::Balanced => ClassWeighting::Balanced,
            Weighting::Uniform => ClassWeighting::Uniform,
        }
    }
}

/// Everything a skill-chaining agent is configured by.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChainingConfig {
    pub task: TaskConfig,
    pub option: OptionConfig,
    pub tree: TreeConfig,
    pub initiation: InitiationConfig,
}

impl ChainingConfig {
    /// The first Pinball instance (Table 3.1).
    pub fn pinball() -> ChainingConfig {
        ChainingConfig::default()
    }

    /// The second instance: 5th-order task basis (1296 features per action), α = 0.0005.
    pub fn pinball_hard() -> ChainingConfig {
        let mut c = ChainingConfig::default();
        c.task.order = 5;
        c.task.alpha = 0.0005;
        c
    }

    /// Parses a TOML document over `base` (fields absent from the file keep `base`'s value);
    /// `path` names the file in errors.
    ///
    /// # Errors
    /// A syntax error, an unknown key or a wrongly typed value, with its line and column.
    pub fn from_toml(text: &str, path: &str, base: ChainingConfig) -> Result<Self, ChainingError> {
        let error = |line, column, message: String| ChainingError::Config {
            path: path.to_owned(),
            line,
            column,
            message,
        };
        // Parsing the text alone checks syntax, keys and types with positions in the text.
        toml::from_str::<ChainingConfig>(text).map_err(|e| {
            let (line, column) = e.span().map_or((0, 0), |s| line_col(text, s.start));
            error(line, column, e.message().to_owned())
        })?;
        let doc: toml::Table = toml::from_str(text).map_err(|e| error(0, 0, e.to_string()))?;
        let mut merged = toml::Table::try_from(base).map_err(|e| error(0, 0, e.to_string()))?;
        for (section, value) in doc {
            match (merged.get_mut(&section), value) {
                (Some(toml::Value::Table(into)), toml::Value::Table(from)) => into.extend(from),
                (_, value) => {
                    merged.insert(section, value);
                }
            }
        }
        toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| error(0, 0, e.message().to_owned()))
    }
}

/// 1-based (line, column) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_3_1() {
        let c = ChainingConfig::pinball();
        assert_eq!(
            (c.task.order, c.task.alpha, c.task.epsilon),
            (4, 0.001, 0.01)
        );
        assert_eq!(
            (c.option.order, c.option.alpha, c.option.epsilon),
            (3, 0.0005, 0.01)
        );
        assert_eq!(c.tree.max_branching, Some(3));
        assert_eq!((c.tree.gestation, c.tree.max_skill_steps), (10, 250));
        let i = c.initiation;
        assert_eq!((i.degree, i.learning_rate, i.sweeps), (2, 0.1, 100));
        assert_eq!((i.convergence, i.max_distance), (0.15, 0.1));
        let h = ChainingConfig::pinball_hard();
        assert_eq!((h.task.order, h.task.alpha), (5, 0.0005));
    }

    #[test]
    fn toml_overrides_and_errors() {
        let text = "[tree]\ngestation = 4\n\n[option]\nalpha = 0.001\noff_policy = \"everywhere\"\nfailure_step = 1.0\nsuccess_step = 0.5\nend_outside = true\nstart_distance = 0.05\n\n\
             [initiation]\nconverge_after_failure = true\n";
        let c = ChainingConfig::from_toml(text, "x.toml", ChainingConfig::pinball_hard()).unwrap();
        assert_eq!(c.tree.gestation, 4);
        assert_eq!(c.option.alpha, 0.001);
        assert_eq!(c.option.off_policy, OffPolicy::Everywhere);
        assert_eq!(c.option.failure_step, 1.0);
        assert_eq!(c.option.success_step, 0.5);
        assert!(c.option.end_outside);
        assert_eq!(c.option.start_distance, Some(0.05));
        assert!(!ChainingConfig::pinball().option.end_outside);
        assert!(c.initiation.converge_after_failure);
        assert_eq!(c.task.order, 5, "unset fields keep the base");
        assert_eq!(c.tree.max_skill_steps, 250);

        let bad = "[tree]\ngestation = 4\nbranching = 2\n";
        let e = ChainingConfig::from_toml(bad, "x.toml", ChainingConfig::default()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("x.toml:3:"), "{msg}");
        assert!(msg.contains("branching"), "{msg}");

        let unknown = "[option]\noff_policy = \"sometimes\"\n";
        let msg = ChainingConfig::from_toml(unknown, "z.toml", ChainingConfig::default())
            .unwrap_err()
            .to_string();
        assert!(msg.starts_with("z.toml:2:"), "{msg}");
        assert!(msg.contains("everywhere"), "names the choices: {msg}");
        let until = "[option]\noff_policy = \"until-converged\"\n";
        let c = ChainingConfig::from_toml(until, "u.toml", ChainingConfig::default()).unwrap();
        assert_eq!(c.option.off_policy, OffPolicy::UntilConverged);

        let typed = "[task]\norder = \"four\"\n";
        let msg = ChainingConfig::from_toml(typed, "y.toml", ChainingConfig::default())
            .unwrap_err()
            .to_string();
        assert!(msg.starts_with("y.toml:2:"), "{msg}");
    }
}
