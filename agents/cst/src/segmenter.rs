//! The online MAP changepoint detector of seed Fig. 5.3 (Fearnhead & Liu 2007) over the models
//! of an abstraction library: a particle per (changepoint, model), the Viterbi recursion of
//! eq. 5.1–5.2 in log space, and Stratified Optimal Resampling to M particles whenever N exist,
//! so each step costs O(N) model evaluations whatever the trajectory's length.
//!
//! Step t (0-based) with state x_t and reward r_t:
//! 1. new particles for a segment starting at t, one per allowed model q, with
//!    ln P^MAP_{t−1} + ln p(q) (P^MAP_{−1} = 1) and the MAP path ending at t − 1;
//! 2. every particle's statistics take (φ_q(x_t), r_t) (Fig. 5.4), then eq. 5.1:
//!    ln P_t(j, q) = (n − 1) ln(1 − p) + ln P(j, t, q) + ln p(q) + ln P^MAP_j, n = t − j;
//! 3. eq. 5.2: ln P^MAP_t = max over particles of ln P_t(j, q) + ln p (the segment ends at t),
//!    and the MAP path ending at t is that particle's path plus its segment;
//! 4. with N or more particles, SOR keeps M of them (weights P_t(j, q)).
//!
//! Resampling only selects: the kept particles keep their exact probabilities, which is what
//! the max of eq. 5.2 needs. Ties in the max and the order of the stratified walk go by
//! (changepoint, model), so results do not depend on how the particles are stored. A forced
//! changepoint (seed §5.4.1: the motor abstraction switched) drops every particle that would
//! continue a segment across it.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::Trajectory;

use crate::config::SegmenterConfig;
use crate::error::CstError;
use crate::marginal::{Workspace, log_marginal};
use crate::merge_stats::MergeTotals;
use crate::model::{Encoded, Model};
use crate::particle::Particle;
use crate::prior::LengthPrior;
use crate::region::Region;
use crate::resample;
use crate::segment::{PathNode, Segment};
use crate::stats::SegmentStats;

/// Per-step options of [`Segmenter::step_with`].
#[derive(Debug, Clone, Copy, Default)]
pub struct StepControl<'a> {
    /// A changepoint just before this step: no segment continues across it.
    pub force_changepoint: bool,
    /// The models a segment starting at this step may use (`None`: every model).
    pub models: Option<&'a [usize]>,
    /// Added to the log probability of a changepoint just before this step (seed §5.2.2's
    /// alignment bias: the log of the mixture density at this state).
    pub changepoint_log_bias: f64,
}

/// Online MAP segmentation of one trajectory at a time.
#[derive(Debug)]
pub struct Segmenter {
    models: Vec<Model>,
    log_priors: Vec<f64>,
    config: SegmenterConfig,
    length: LengthPrior,
    state_dim: usize,
    particles: Vec<Particle>,
    t: usize,
    /// ln P^MAP_{t−1}, including the hazard of ending at t − 1.
    log_map: f64,
    /// The MAP segmentation of steps 0..t.
    map_path: Option<Arc<PathNode>>,
    encoded: Vec<Encoded>,
    /// Per model with a merge basis, its running totals (see [`crate::merge_stats`]).
    merge_totals: Vec<Option<MergeTotals>>,
    ws: Workspace,
    rng_sigma: ChaCha8Rng,
    rng_resample: ChaCha8Rng,
    resamples: u64,
}

impl Segmenter {
    /// A segmenter over `models` (all reading states of one dimension).
    ///
    /// # Errors
    /// No models, models reading states of different dimensions, or a bad configuration.
    pub fn new(models: Vec<Model>, config: SegmenterConfig) -> Result<Segmenter, CstError> {
        config.validate()?;
        let length = LengthPrior::with_expected_length(config.expected_length)?;
        let first = models.first().ok_or(CstError::NoModels)?;
        let state_dim = first.state_dim();
        if let Some(bad) = models.iter().find(|m| m.state_dim() != state_dim) {
            return Err(CstError::Model {
                model: bad.name().to_owned(),
                reason: format!(
                    "reads states of {} variables, model {:?} reads {state_dim}",
                    bad.state_dim(),
                    first.name()
                ),
            });
        }
        let total: f64 = models.iter().map(Model::prior).sum();
        let log_priors = models.iter().map(|m| (m.prior() / total).ln()).collect();
        let merge_totals = models
            .iter()
            .map(|m| {
                m.merge_basis()
                    .map(|b| MergeTotals::new(b.len(), config.gamma))
            })
            .collect();
        Ok(Segmenter {
            encoded: vec![Encoded::default(); models.len()],
            merge_totals,
            rng_sigma: ChaCha8Rng::seed_from_u64(config.seed ^ 0x9e37_79b9_7f4a_7c15),
            rng_resample: ChaCha8Rng::seed_from_u64(config.seed),
            models,
            log_priors,
            length,
            state_dim,
            particles: Vec::with_capacity(config.max_particles + 1),
            t: 0,
            log_map: 0.0,
            map_path: None,
            ws: Workspace::new(),
            resamples: 0,
            config,
        })
    }

    pub fn models(&self) -> &[Model] {
        &self.models
    }

    pub fn config(&self) -> &SegmenterConfig {
        &self.config
    }

    /// Steps seen since the last reset.
    pub fn steps(&self) -> usize {
        self.t
    }

    /// Live particles.
    pub fn particles(&self) -> usize {
        self.particles.len()
    }

    /// How many times the filter resampled.
    pub fn resamples(&self) -> u64 {
        self.resamples
    }

    /// ln of the MAP segmentation's probability (its last segment ending at the last step).
    pub fn log_map(&self) -> f64 {
        self.log_map
    }

    /// Starts a new trajectory (the models, configuration and random streams carry on).
    pub fn reset(&mut self) {
        self.particles.clear();
        self.t = 0;
        self.log_map = 0.0;
        self.map_path = None;
        for totals in self.merge_totals.iter_mut().flatten() {
            totals.clear();
        }
    }

    /// One step: state x_t and reward r_t (with γ = 0, the regression target y_t).
    ///
    /// # Errors
    /// A state of the wrong dimension, non-finite data, or a failed factorisation; after a
    /// factorisation error the segmenter is mid-step and must be [`Segmenter::reset`].
    pub fn step(&mut self, state: &[f64], reward: f64) -> Result<(), CstError> {
        self.step_with(state, reward, &StepControl::default())
    }

    /// [`Segmenter::step`] with a forced changepoint, a model restriction or a changepoint
    /// bias.
    ///
    /// # Errors
    /// As [`Segmenter::step`], and an unknown or empty model restriction or a NaN / +∞ bias.
    pub fn step_with(
        &mut self,
        state: &[f64],
        reward: f64,
        control: &StepControl<'_>,
    ) -> Result<(), CstError> {
        self.check(state, reward, control)?;
        for (model, buf) in self.models.iter().zip(&mut self.encoded) {
            model.encode(state, buf, &mut self.rng_sigma)?;
        }
        let t = self.t;
        if control.force_changepoint {
            self.particles.clear();
        }
        let base = if t == 0 { 0.0 } else { self.log_map } + control.changepoint_log_bias;
        let all: Vec<usize>;
        let allowed = match control.models {
            Some(list) => list,
            None => {
                all = (0..self.models.len()).collect();
                &all
            }
        };
        for &q in allowed {
            let model = &self.models[q];
            self.particles.push(Particle {
                start: t,
                model: q,
                log_prev: base + self.log_priors[q],
                path: self.map_path.clone(),
                stats: SegmentStats::new(model.segment_basis().len(), self.config.gamma),
                merge: self.merge_totals[q].as_ref().map(MergeTotals::start),
                region: Region::empty(self.encoded[q].sigma.len()),
                start_state: state.to_vec(),
                log_weight: f64::NEG_INFINITY,
            });
        }
        for (totals, enc) in self.merge_totals.iter_mut().zip(&self.encoded) {
            if let Some(totals) = totals {
                totals.push(&enc.merge, reward);
            }
        }
        for p in &mut self.particles {
            let enc = &self.encoded[p.model];
            p.stats.push(&enc.segment, reward);
            p.region.extend(&enc.sigma);
            if let Some(merge) = &mut p.merge {
                merge.push(reward, self.config.gamma);
            }
            let n = t - p.start + 1;
            let fit = log_marginal(&p.stats, &self.config.prior, &mut self.ws)?;
            p.log_weight = self.length.ln_survival(n) + fit + p.log_prev;
        }
        let best = self.best().ok_or(CstError::NonFinite {
            what: "every particle's probability",
        })?;
        let best = &self.particles[best];
        self.log_map = best.log_weight + self.length.ln_hazard();
        self.map_path = Some(Arc::new(PathNode {
            segment: best.segment(t + 1, self.merge_totals[best.model].as_ref()),
            prev: best.path.clone(),
        }));
        if self.particles.len() >= self.config.max_particles {
            self.resample();
        }
        self.t += 1;
        Ok(())
    }

    /// Every step of a trajectory: state s_t with reward r_t, t = 0..len (the final state has
    /// no reward and is not a step).
    ///
    /// # Errors
    /// A malformed trajectory, or as [`Segmenter::step`].
    pub fn observe(&mut self, trajectory: &Trajectory) -> Result<(), CstError> {
        trajectory.validate()?;
        for (state, &reward) in trajectory.states.iter().zip(&trajectory.rewards) {
            self.step(state, reward)?;
        }
        Ok(())
    }

    /// A whole trajectory with the returns to its end as targets (seed eq. 5.5:
    /// R_t = Σ_{k≥t} γ^{k−t} r_k with the task's `gamma`), computed by one backward pass and
    /// fed as regression targets; the segmenter must have γ = 0. Unlike [`Segmenter::observe`]
    /// (Fig. 5.4's traces, whose returns stop at each candidate segment's end), every
    /// hypothesis then sees the same targets.
    ///
    /// # Errors
    /// A segmenter with γ ≠ 0, a malformed trajectory, or as [`Segmenter::step`].
    pub fn observe_returns(&mut self, trajectory: &Trajectory, gamma: f64) -> Result<(), CstError> {
        if self.config.gamma != 0.0 {
            return Err(CstError::Parameter {
                name: "gamma",
                value: self.config.gamma,
                reason: "observe_returns feeds returns as targets: the segmenter's γ must be 0",
            });
        }
        trajectory.validate()?;
        let targets = crate::returns::returns(&trajectory.rewards, gamma);
        for (state, &y) in trajectory.states.iter().zip(&targets) {
            self.step(state, y)?;
        }
        Ok(())
    }

    /// The MAP segmentation of the steps so far, first segment first.
    pub fn segments(&self) -> Vec<Segment> {
        PathNode::segments(&self.map_path)
    }

    /// The MAP changepoints: the first step of every segment but the first.
    pub fn changepoints(&self) -> Vec<usize> {
        self.segments().iter().skip(1).map(|s| s.start).collect()
    }

    fn check(&self, state: &[f64], reward: f64, control: &StepControl<'_>) -> Result<(), CstError> {
        if state.len() != self.state_dim {
            return Err(CstError::Dimension {
                what: "state",
                got: state.len(),
                expected: self.state_dim,
            });
        }
        if state.iter().any(|x| !x.is_finite()) {
            return Err(CstError::NonFinite { what: "state" });
        }
        if !reward.is_finite() {
            return Err(CstError::NonFinite { what: "reward" });
        }
        if control.changepoint_log_bias.is_nan() || control.changepoint_log_bias == f64::INFINITY {
            return Err(CstError::Parameter {
                name: "changepoint_log_bias",
                value: control.changepoint_log_bias,
                reason: "must be finite or -inf",
            });
        }
        if let Some(list) = control.models {
            if list.is_empty() {
                return Err(CstError::Parameter {
                    name: "models",
                    value: 0.0,
                    reason: "a step needs at least one allowed model",
                });
            }
            if let Some(&index) = list.iter().find(|&&q| q >= self.models.len()) {
                return Err(CstError::UnknownModel {
                    index,
                    models: self.models.len(),
                });
            }
        }
        Ok(())
    }

    /// The most probable particle; ties go to the smallest (changepoint, model).
    fn best(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, p) in self.particles.iter().enumerate() {
            if p.log_weight.is_nan() {
                continue;
            }
            best = match best {
                None => Some(i),
                Some(b) => {
                    let q = &self.particles[b];
                    let better = p.log_weight > q.log_weight
                        || (p.log_weight == q.log_weight && p.key() < q.key());
                    Some(if better { i } else { b })
                }
            };
        }
        best.filter(|&b| self.particles[b].log_weight > f64::NEG_INFINITY)
    }

    fn resample(&mut self) {
        let weights: Vec<f64> = self.particles.iter().map(|p| p.log_weight).collect();
        let keys: Vec<(usize, usize)> = self.particles.iter().map(Particle::key).collect();
        let kept = resample::select(
            &weights,
            &keys,
            self.config.kept_particles,
            &mut self.rng_resample,
        );
        let mut keep = vec![false; self.particles.len()];
        for i in kept {
            keep[i] = true;
        }
        let mut i = 0;
        self.particles.retain(|_| {
            i += 1;
            keep[i - 1]
        });
        self.resamples += 1;
    }

    /// Reorders the particle storage (tests: results must not depend on it).
    #[cfg(test)]
    pub(crate) fn shuffle_storage(&mut self, seed: u64) {
        use rand::seq::SliceRandom;
        self.particles.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    }
}

#[cfg(test)]
mod tests;
