//! The skill-chaining agent (seed §3.2, §3.3.1): a task-level Sarsa agent over primitives and
//! options that creates an option whenever a target event on its list fires, lets it gestate
//! for g episodes, admits it with the largest task Q seen on its triggering transitions, learns
//! its initiation set from its executions, and — once that has converged — puts the set on the
//! target-event list, so that chains and trees of options grow back from the goal.

use std::collections::VecDeque;

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_learn::InitiationClassifier;
use skillbus_learn::flat::sarsa_agent;
use skillbus_learn::options::{
    Choice, EpisodeEnd, OptionAgent, OptionAgentConfig, OptionEnd, OptionLinks, OptionPolicy,
    OptionPolicyConfig, SkillOption,
};
use skillbus_learn::{AbstractionMap, ConvergenceTest, LogisticClassifier};
use skillbus_wire::msg::{Abstraction, ActionSpace, EnvSpec};

use crate::config::{ChainingConfig, InitialValue, OffPolicy};
use crate::error::ChainingError;
use crate::initiation::ChainInitiation;
use crate::tree::{SkillNode, SkillTree, Stage, Target, TargetEvent};

/// The ChaCha stream (of the run's seed) the options' own seeds come from; the task learner
/// draws from stream 0.
const OPTION_STREAM: u64 = 1;

/// What changed in the tree at the end of an episode.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TreeChanges {
    /// Nodes created during the episode.
    pub created: Vec<usize>,
    /// Nodes whose gestation ended (now executable).
    pub admitted: Vec<usize>,
    /// Nodes whose initiation set converged (now target events).
    pub converged: Vec<usize>,
}

impl TreeChanges {
    pub fn is_empty(&self) -> bool {
        self.created.is_empty() && self.admitted.is_empty() && self.converged.is_empty()
    }
}

/// Options learned by one agent, to hand to another ([`ChainingAgent::with_options`]).
#[derive(Debug)]
pub struct LearnedOptions {
    pub(crate) tree: SkillTree,
    pub(crate) options: Vec<skillbus_learn::options::TakenOption>,
}

impl LearnedOptions {
    pub fn tree(&self) -> &SkillTree {
        &self.tree
    }

    /// Only the options whose initiation sets have converged — the skills an agent announces —
    /// renumbered in their order, with the links among them. Every ancestor of a converged
    /// option has converged (an option targets a set only once it has), so the tree stays
    /// whole; the dropped options are leaves, and only their exclusions go with them.
    pub fn converged_only(self) -> LearnedOptions {
        let LearnedOptions { tree, options } = self;
        let mut renumber = vec![None; tree.nodes.len()];
        let mut next = 0;
        for (i, n) in tree.nodes.iter().enumerate() {
            if n.converged() {
                renumber[i] = Some(next);
                next += 1;
            }
        }
        let map = |i: usize| renumber.get(i).copied().flatten();
        let events = tree
            .events
            .into_iter()
            .filter_map(|e| {
                let target = match e.target {
                    Target::Goal => Target::Goal,
                    Target::Initiation(n) => Target::Initiation(map(n)?),
                };
                let options = e.options.into_iter().filter_map(map).collect();
                Some(TargetEvent { target, options })
            })
            .collect::<Vec<_>>();
        let mut nodes = Vec::new();
        let mut kept = Vec::new();
        for (i, (mut node, mut taken)) in tree.nodes.into_iter().zip(options).enumerate() {
            if map(i).is_none() {
                continue;
            }
            node.parent = node.parent.and_then(map);
            node.event = events
                .iter()
                .position(|e| match (e.target, node.parent) {
                    (Target::Goal, None) => true,
                    (Target::Initiation(p), Some(q)) => p == q,
                    _ => false,
                })
                .unwrap_or(0);
            taken.links.target = taken.links.target.and_then(map);
            taken.links.excluded = taken
                .links
                .excluded
                .iter()
                .filter_map(|&j| map(j))
                .collect();
            nodes.push(node);
            kept.push(taken);
        }
        LearnedOptions {
            tree: SkillTree { nodes, events },
            options: kept,
        }
    }
}

/// A skill-chaining agent for one environment.
#[derive(Debug)]
pub struct ChainingAgent {
    cfg: ChainingConfig,
    inner: OptionAgent,
    tree: SkillTree,
    state_dim: usize,
    actions: usize,
    bounds: Vec<(f64, f64)>,
    option_abstraction: Abstraction,
    seeds: ChaCha8Rng,
    prefix: String,
    episode: u64,
    state: Vec<f64>,
    action: u32,
    running: Option<usize>,
    /// Executions started this episode, per node.
    used: Vec<u32>,
    /// The episode's last `trigger_window` states (kept only when it exceeds 1).
    recent: VecDeque<Vec<f64>>,
    changes: TreeChanges,
}

impl ChainingAgent {
    /// An agent with no options for environments with `spec`, seeded by `seed`.
    ///
    /// # Errors
    /// A continuous action space or bad parameters.
    pub fn new(spec: &EnvSpec, cfg: ChainingConfig, seed: u64) -> Result<Self, ChainingError> {
        let ActionSpace::Discrete { names } = &spec.actions else {
            return Err(ChainingError::NotDiscrete);
        };
        let step = |name: &str, kappa: f64| {
            if (0.0..=1.0).contains(&kappa) {
                Ok((kappa > 0.0).then_some(kappa))
            } else {
                Err(ChainingError::Parameter(format!(
                    "option {name} = {kappa}: must be within [0, 1] (0: off)"
                )))
            }
        };
        let failure_step = step("failure_step", cfg.option.failure_step)?;
        let success_step = step("success_step", cfg.option.success_step)?;
        if let Some(d) = cfg.option.start_distance
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(ChainingError::Parameter(format!(
                "option start_distance = {d}: must be finite and ≥ 0"
            )));
        }
        let actions = names.len();
        let bounds: Vec<(f64, f64)> = spec.variables.iter().map(|v| (v.low, v.high)).collect();
        // The task learner takes the seed itself, so that until its first option is admitted
        // the agent is exactly the flat learner with the same seed (common random numbers
        // across the conditions of an experiment); the options draw from a stream of their own.
        let task = sarsa_agent(bounds.clone(), actions, &cfg.task.flat(), seed)?;
        let mut seeds = ChaCha8Rng::seed_from_u64(seed);
        seeds.set_stream(OPTION_STREAM);
        let option_abstraction = crate::given::option_abstraction(&bounds, &cfg);
        AbstractionMap::new(&option_abstraction, bounds.len(), actions)?;
        Ok(ChainingAgent {
            inner: OptionAgent::new(
                task,
                OptionAgentConfig {
                    off_policy_everywhere: cfg.option.off_policy != OffPolicy::Set,
                    failure_step,
                    success_step,
                    ..OptionAgentConfig::default()
                },
            ),
            tree: SkillTree::new(),
            state_dim: bounds.len(),
            actions,
            bounds,
            option_abstraction,
            seeds,
            prefix: String::new(),
            episode: 0,
            state: Vec::new(),
            action: 0,
            running: None,
            used: Vec::new(),
            recent: VecDeque::new(),
            changes: TreeChanges::default(),
            cfg,
        })
    }

    /// An agent with a fresh task policy and the options (policies, initiation sets, tree)
    /// another agent learned. Options still gestating there are kept but never admitted when
    /// `cfg.tree.discover` is off.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_options(
        spec: &EnvSpec,
        cfg: ChainingConfig,
        seed: u64,
        learned: LearnedOptions,
    ) -> Result<Self, ChainingError> {
        let mut agent = ChainingAgent::new(spec, cfg, seed)?;
        for taken in learned.options {
            let slot = agent.inner.add_linked_option(taken.option, taken.links)?;
            agent.used.push(0);
            if taken.admitted {
                let q = learned
                    .tree
                    .nodes
                    .get(slot)
                    .and_then(|n| n.initial_value)
                    .unwrap_or(0.0);
                agent.inner.admit(slot, q)?;
            }
            let converged = learned
                .tree
                .nodes
                .get(slot)
                .is_some_and(SkillNode::converged);
            if converged {
                agent.settle(slot)?;
            }
        }
        agent.tree = learned.tree;
        Ok(agent)
    }

    /// What changes for an option once its initiation set has converged (here, or in the agent
    /// it was learned by): with `until-converged` it learns in its set only from now on, with
    /// `end_outside` its executions end where they leave the set, and with `start_distance`
    /// it is started only that near one of its positive examples.
    fn settle(&mut self, slot: usize) -> Result<(), ChainingError> {
        if self.cfg.option.off_policy == OffPolicy::UntilConverged {
            self.inner.set_off_policy_everywhere(slot, false)?;
        }
        if self.cfg.option.end_outside {
            self.inner.set_end_outside(slot, true)?;
        }
        if let Some(d) = self.cfg.option.start_distance {
            self.inner.set_start_distance(slot, Some(d))?;
        }
        Ok(())
    }

    /// Takes the learned options out (see [`with_options`](Self::with_options)).
    pub fn into_options(self) -> LearnedOptions {
        LearnedOptions {
            tree: self.tree,
            options: self.inner.into_options(),
        }
    }

    /// Prefix of the skill ids of options created from now on.
    pub fn set_skill_prefix(&mut self, prefix: impl Into<String>) {
        self.prefix = prefix.into();
    }

    pub fn config(&self) -> &ChainingConfig {
        &self.cfg
    }

    /// The abstraction every option learns in: the whole state, full Fourier basis of order
    /// `cfg.option.order`.
    pub fn option_abstraction(&self) -> &Abstraction {
        &self.option_abstraction
    }

    pub fn tree(&self) -> &SkillTree {
        &self.tree
    }

    /// The option agent underneath (task Q, the options themselves).
    pub fn options(&self) -> &OptionAgent {
        &self.inner
    }

    /// The admitted options whose initiation sets contain `state` (exclusions applied), the
    /// running episode untouched.
    ///
    /// # Errors
    /// A bad state.
    pub fn available_at(&mut self, state: &[f64]) -> Result<Vec<usize>, ChainingError> {
        Ok(self.inner.available_at(state)?)
    }

    /// Task-level Q(state, ·): primitives, then admitted options in admission order.
    ///
    /// # Errors
    /// A bad state.
    pub fn task_values(&mut self, state: &[f64]) -> Result<Vec<f64>, ChainingError> {
        Ok(self.inner.task_values(state)?)
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u64 {
        self.episode
    }

    /// Records that `node`'s current version has been announced; returns its version number.
    pub fn mark_announced(&mut self, node: usize) -> Option<u32> {
        let n = self.tree.nodes.get_mut(node)?;
        n.announced += 1;
        Some(n.announced)
    }

    /// Starts an episode in `state`; returns the first primitive action and the option it
    /// belongs to, if any.
    ///
    /// # Errors
    /// A bad state.
    pub fn begin(&mut self, state: &[f64]) -> Result<(u32, Option<usize>), ChainingError> {
        let d = self.inner.begin(state)?;
        self.running = None;
        self.recent.clear();
        self.take_decision(d.action, d.choice, true, state);
        Ok((d.action, self.running))
    }

    fn take_decision(&mut self, action: u32, choice: Choice, fresh: bool, state: &[f64]) {
        let option = match choice {
            Choice::Option(slot) => Some(slot),
            Choice::Primitive(_) => None,
        };
        if let Some(slot) = option
            && (fresh || self.running != Some(slot))
            && let Some(u) = self.used.get_mut(slot)
        {
            *u += 1;
        }
        self.running = option;
        self.action = action;
        self.state.clear();
        self.state.extend_from_slice(state);
    }

    /// The last primitive action gave `reward` and led to `next_state`. Returns the next
    /// primitive action and its option (`None` once the episode is over).
    ///
    /// # Errors
    /// No episode running, a bad state or reward, or a failed classifier update.
    pub fn observe(
        &mut self,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<Option<(u32, Option<usize>)>, ChainingError> {
        let s = std::mem::take(&mut self.state);
        let a = self.action;
        let running = self.running;
        let window = self.cfg.initiation.trigger_window as usize;
        if window > 1 {
            if self.recent.len() >= window {
                self.recent.pop_front();
            }
            self.recent.push_back(s.clone());
        }
        let obs = self.inner.observe(reward, next_state, terminal)?;
        let ended = obs.ended.is_some();
        if let Some(end) = obs.ended {
            self.learn_initiation(&end)?;
        }
        self.check_events(&s, a, reward, next_state, terminal, running)?;
        match obs.next {
            Some(d) => {
                self.take_decision(d.action, d.choice, ended, next_state);
                Ok(Some((d.action, self.running)))
            }
            None => {
                self.running = None;
                Ok(None)
            }
        }
    }

    /// Labels an execution's states for its initiation classifier (seed §3.3.1): every state
    /// of a successful execution is positive, the start state of a failed one negative.
    /// Converged sets are trained further only with `cfg.initiation.keep_learning`, over a
    /// bounded sample of their older examples (`cfg.initiation.keep_reservoir`), and with
    /// `forget_failed` a second failure near a start drops the δ_max positives around it.
    fn learn_initiation(&mut self, end: &OptionEnd) -> Result<(), ChainingError> {
        let keep_learning = self.cfg.initiation.keep_learning;
        let reservoir = self.cfg.initiation.keep_reservoir;
        let (forget, radius) = (
            self.cfg.initiation.forget_failed,
            self.cfg.initiation.max_distance,
        );
        let Some(node) = self.tree.nodes.get_mut(end.slot) else {
            return Ok(());
        };
        node.executions += 1;
        if end.succeeded() {
            node.successes += 1;
        }
        let converged = match &mut node.stage {
            Stage::Learning { fresh, .. } => {
                *fresh = true;
                false
            }
            Stage::Converged { .. } if keep_learning => true,
            _ => return Ok(()),
        };
        let classifier = self.inner.option_mut(end.slot)?.initiation_mut();
        if converged {
            // Given options arrive converged too, so the bound is set here, not at convergence.
            classifier.bound_training((reservoir > 0).then_some(reservoir));
        }
        if end.succeeded() {
            let examples: Vec<(Vec<f64>, bool)> =
                end.states.iter().map(|s| (s.clone(), true)).collect();
            node.positives += examples.len();
            classifier.add_examples(&examples)?;
        } else {
            let start = end.start_state();
            let again = converged && forget && classifier.near_negative(start, radius);
            classifier.add_example(start, false)?;
            if again {
                classifier.forget_positives_near(start, radius);
            }
        }
        Ok(())
    }

    /// Fires the target events of the step s → s' and creates options (seed §3.2.1–3.2.3).
    fn check_events(
        &mut self,
        s: &[f64],
        a: u32,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
        running: Option<usize>,
    ) -> Result<(), ChainingError> {
        for e in 0..self.tree.events.len() {
            let fired = match self.tree.events[e].target {
                Target::Goal => terminal,
                Target::Initiation(n) => {
                    !terminal
                        && self.inner.initiation_now()[n]
                        && !self.inner.initiation_before()[n]
                }
            };
            if !fired {
                continue;
            }
            let create = self.should_create(e, running);
            let gestating = self.tree.events[e]
                .options
                .iter()
                .any(|&n| self.tree.nodes[n].gestating());
            if !(create || gestating) {
                continue;
            }
            let q = self.trigger_value(s, a, reward, next_state, terminal)?;
            let seeds = self.trigger_states(s);
            for &n in &self.tree.events[e].options {
                let node = &mut self.tree.nodes[n];
                if let Stage::Gestating { best_q, .. } = &mut node.stage {
                    *best_q = best_q.max(q);
                    node.triggers.extend(seeds.iter().cloned());
                }
            }
            if create {
                self.create(e, q, seeds)?;
            }
        }
        Ok(())
    }

    /// The value sampled from a transition s –a→ s' that triggered a target (seed §3.3.1: Q(s, o)
    /// starts at the largest of these): the task's Q(s, a), or with
    /// [`InitialValue::Backup`] its one-step backup r + γ max_b Q(s', b) over the actions
    /// available at s' (r alone when s' is terminal).
    fn trigger_value(
        &mut self,
        s: &[f64],
        a: u32,
        reward: f64,
        next_state: &[f64],
        terminal: bool,
    ) -> Result<f64, ChainingError> {
        match self.cfg.option.initial_value {
            InitialValue::Q => Ok(self.inner.task_values(s)?[a as usize]),
            InitialValue::Backup if terminal => Ok(reward),
            InitialValue::Backup => {
                let q = self.inner.task_values(next_state)?;
                let mut best = q[..self.actions].iter().copied().fold(f64::MIN, f64::max);
                for (slot, &open) in self.inner.initiation_now().iter().enumerate() {
                    if let (true, Some(i)) = (open, self.inner.action_of(slot)?) {
                        best = best.max(q[i]);
                    }
                }
                Ok(reward + self.cfg.task.gamma * best)
            }
        }
    }

    /// A new option for event `e` (seed §3.2.3): discovery on, the event still open, not
    /// reached by an option targeting it, and s in no initiation set of one. An option whose
    /// set is not learned yet (gestating or learning) counts as covering every state — the
    /// seed's "initialised to be true everywhere" — so siblings are only created beside
    /// options whose extent is known.
    fn should_create(&self, e: usize, running: Option<usize>) -> bool {
        let event = &self.tree.events[e];
        if !self.cfg.tree.discover || !event.open(self.cfg.tree.max_branching) {
            return false;
        }
        let before = self.inner.initiation_before();
        !event
            .options
            .iter()
            .any(|&n| running == Some(n) || !self.tree.nodes[n].converged() || before[n])
    }

    /// The states a trigger at `s` seeds a gestating option's pre-success set with: the
    /// episode's last `trigger_window` states (which end with `s`), or `s` alone.
    fn trigger_states(&self, s: &[f64]) -> Vec<Vec<f64>> {
        if self.recent.is_empty() {
            vec![s.to_vec()]
        } else {
            self.recent.iter().cloned().collect()
        }
    }

    fn create(&mut self, e: usize, q: f64, triggers: Vec<Vec<f64>>) -> Result<(), ChainingError> {
        let index = self.tree.nodes.len();
        let parent = self.tree.events[e].owner();
        let map = AbstractionMap::new(&self.option_abstraction, self.state_dim, self.actions)?;
        let o = &self.cfg.option;
        let policy = OptionPolicy::new(
            map,
            OptionPolicyConfig {
                alpha: o.alpha,
                gamma: o.gamma,
                epsilon: o.epsilon,
            },
            self.seeds.next_u64(),
        )?;
        let classifier = self.classifier()?;
        let id = format!("{}o{index}", self.prefix);
        let name = match parent {
            None => format!("{id}: reach the goal"),
            Some(p) => format!("{id}: reach {}", self.tree.nodes[p].id),
        };
        let option = SkillOption::new(
            name,
            policy,
            Box::new(classifier),
            Box::new(EpisodeEnd),
            o.completion_reward,
            self.cfg.tree.max_skill_steps,
        )?;
        let links = OptionLinks {
            target: parent,
            excluded: self.tree.exclusions_for(e),
        };
        let slot = self.inner.add_linked_option(option, links)?;
        debug_assert_eq!(slot, index);
        self.used.push(0);
        self.tree.events[e].options.push(index);
        self.tree.nodes.push(SkillNode {
            id,
            event: e,
            parent,
            stage: Stage::Gestating {
                episodes_left: self.cfg.tree.gestation,
                best_q: q,
            },
            created: self.episode,
            triggers,
            initial_value: None,
            executions: 0,
            successes: 0,
            positives: 0,
            announced: 0,
        });
        self.changes.created.push(index);
        Ok(())
    }

    /// A fresh initiation classifier (true everywhere).
    fn classifier(&self) -> Result<LogisticClassifier, ChainingError> {
        crate::given::initiation_classifier(&self.bounds, &self.cfg.initiation)
    }

    /// Ends the episode: gestation countdowns, admissions, the convergence test of every
    /// initiation set that got new examples. Returns what changed in the tree during the
    /// episode and how often each node was executed.
    ///
    /// # Errors
    /// A failed admission.
    pub fn end_episode(&mut self) -> Result<(TreeChanges, Vec<u32>), ChainingError> {
        let i = self.cfg.initiation;
        for n in 0..self.tree.nodes.len() {
            match self.tree.nodes[n].stage {
                Stage::Gestating {
                    episodes_left,
                    best_q,
                } => {
                    // g whole episodes after the one it was created in (seed §3.3.1: "a
                    // gestation period g = 10 episodes"): a goal option is created on the last
                    // step of an episode, which gives it nothing to learn from.
                    let left = if self.tree.nodes[n].created == self.episode {
                        episodes_left
                    } else {
                        episodes_left.saturating_sub(1)
                    };
                    if left > 0 || !self.cfg.tree.discover {
                        self.tree.nodes[n].stage = Stage::Gestating {
                            episodes_left: left,
                            best_q,
                        };
                        continue;
                    }
                    self.inner.admit(n, best_q)?;
                    let triggers = std::mem::take(&mut self.tree.nodes[n].triggers);
                    let mut set =
                        ChainInitiation::new(self.classifier()?, triggers, i.max_distance);
                    set.set_early_negatives(i.early_negatives);
                    if i.restrict_early {
                        set.set_max_distance(Some(i.max_distance));
                    }
                    self.inner.option_mut(n)?.set_initiation(Box::new(set));
                    let node = &mut self.tree.nodes[n];
                    node.initial_value = Some(best_q);
                    node.stage = Stage::Learning {
                        test: ConvergenceTest::new(i.convergence, i.convergence_episodes),
                        fresh: false,
                    };
                    self.changes.admitted.push(n);
                }
                Stage::Learning { mut test, fresh } => {
                    if !fresh {
                        continue;
                    }
                    let classifier = self.inner.option_mut(n)?.initiation_mut();
                    let change = classifier.weight_change();
                    classifier.mark();
                    let passed = test.record(change);
                    let node = &self.tree.nodes[n];
                    let failed = node.executions > node.successes;
                    if passed && node.positives > 0 && (failed || !i.converge_after_failure) {
                        classifier.set_max_distance(Some(i.max_distance));
                        self.settle(n)?;
                        self.tree.nodes[n].stage = Stage::Converged {
                            episode: self.episode,
                        };
                        self.tree.events.push(TargetEvent {
                            target: Target::Initiation(n),
                            options: Vec::new(),
                        });
                        self.changes.converged.push(n);
                    } else {
                        self.tree.nodes[n].stage = Stage::Learning { test, fresh: false };
                    }
                }
                Stage::Converged { .. } => {}
            }
        }
        self.episode += 1;
        self.running = None;
        let used = std::mem::replace(&mut self.used, vec![0; self.tree.nodes.len()]);
        Ok((std::mem::take(&mut self.changes), used))
    }
}
