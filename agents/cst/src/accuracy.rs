//! Scoring a segmentation against known answers, and the accuracy scenarios (generator,
//! models, parameters) that the accuracy test and the `cst_accuracy` example both run.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillbus_wire::msg::NoisePriorReading;

use crate::config::SegmenterConfig;
use crate::error::CstError;
use crate::model::Model;
use crate::prior::NoisePrior;
use crate::segment::Segment;
use crate::segmenter::Segmenter;
use crate::synthetic::{self, Instance};

/// How a segmentation compares with the truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Score {
    /// True changepoints with a detected one within the tolerance.
    pub found: usize,
    pub truth: usize,
    /// Detected changepoints matching no true one.
    pub spurious: usize,
    /// Sum of |detected − true| over the found ones.
    pub abs_error: usize,
    /// True segments whose matched segment has the generating model.
    pub models_right: usize,
    pub segments: usize,
    /// Segments detected, and how many of them are one step long.
    pub detected: usize,
    pub one_step: usize,
    /// Everything right: each changepoint within the tolerance, none spurious, every model.
    pub exact: bool,
}

/// Scores `segments` against `truth` with a tolerance of `tol` steps; a true segment's model
/// is checked on the detected segment covering its middle.
pub fn score(truth: &Instance, segments: &[Segment], tol: usize) -> Score {
    let detected: Vec<usize> = segments.iter().skip(1).map(|s| s.start).collect();
    let mut used = vec![false; detected.len()];
    let mut s = Score {
        truth: truth.changepoints.len(),
        segments: truth.models.len(),
        detected: segments.len(),
        one_step: segments.iter().filter(|seg| seg.len() == 1).count(),
        ..Score::default()
    };
    for &c in &truth.changepoints {
        let best = detected
            .iter()
            .enumerate()
            .filter(|&(i, &d)| !used[i] && d.abs_diff(c) <= tol)
            .min_by_key(|&(_, &d)| d.abs_diff(c));
        if let Some((i, &d)) = best {
            used[i] = true;
            s.found += 1;
            s.abs_error += d.abs_diff(c);
        }
    }
    s.spurious = used.iter().filter(|&&u| !u).count();
    let mut starts = vec![0];
    starts.extend_from_slice(&truth.changepoints);
    starts.push(truth.targets.len());
    for (k, &model) in truth.models.iter().enumerate() {
        let mid = (starts[k] + starts[k + 1]) / 2;
        if segments
            .iter()
            .any(|seg| seg.start <= mid && mid < seg.end && seg.model == model)
        {
            s.models_right += 1;
        }
    }
    s.exact = s.found == s.truth && s.spurious == 0 && s.models_right == s.segments;
    s
}

/// Scores summed over instances.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tally {
    pub instances: u64,
    /// Instances with everything right.
    pub exact: u64,
    /// Instances segmented into as many segments as they have.
    pub count_right: u64,
    /// Over those instances: true segments, and those with the generating model.
    pub counted_segments: usize,
    pub counted_models_right: usize,
    pub score: Score,
    pub steps: u64,
}

impl Tally {
    pub fn add(&mut self, s: &Score, steps: usize) {
        self.instances += 1;
        self.exact += u64::from(s.exact);
        if s.detected == s.segments {
            self.count_right += 1;
            self.counted_segments += s.segments;
            self.counted_models_right += s.models_right;
        }
        self.steps += steps as u64;
        let t = &mut self.score;
        t.found += s.found;
        t.truth += s.truth;
        t.spurious += s.spurious;
        t.abs_error += s.abs_error;
        t.models_right += s.models_right;
        t.segments += s.segments;
        t.detected += s.detected;
        t.one_step += s.one_step;
    }

    pub fn exact_rate(&self) -> f64 {
        self.exact as f64 / self.instances.max(1) as f64
    }

    pub fn found_rate(&self) -> f64 {
        self.score.found as f64 / self.score.truth.max(1) as f64
    }

    pub fn count_rate(&self) -> f64 {
        self.count_right as f64 / self.instances.max(1) as f64
    }

    /// The generating model's share of the segments of instances whose count is right.
    pub fn counted_model_rate(&self) -> f64 {
        self.counted_models_right as f64 / self.counted_segments.max(1) as f64
    }

    pub fn model_rate(&self) -> f64 {
        self.score.models_right as f64 / self.score.segments.max(1) as f64
    }

    pub fn spurious_per_instance(&self) -> f64 {
        self.score.spurious as f64 / self.instances.max(1) as f64
    }

    pub fn mean_abs_error(&self) -> f64 {
        self.score.abs_error as f64 / self.score.found.max(1) as f64
    }
}

/// A family of random instances with the models and parameters to segment them.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: &'static str,
    pub generate: fn(&mut ChaCha8Rng) -> Instance,
    pub models: fn() -> Result<Vec<Model>, CstError>,
    pub config: SegmenterConfig,
    /// Feed the returns to the end with this γ as targets ([`crate::returns`]) instead of
    /// the generated values themselves.
    pub returns_gamma: Option<f64>,
    /// Whether the accuracy test holds the scenario to its floor.
    pub asserted: bool,
}

impl Scenario {
    /// Instance `i` (seeded by `i`), segmented with the scenario's models; its score with a
    /// changepoint tolerance of `tol` steps.
    ///
    /// # Errors
    /// As [`Segmenter::new`] and [`Segmenter::step`].
    pub fn run_one(&self, i: u64, tol: usize) -> Result<(Score, usize), CstError> {
        let inst = (self.generate)(&mut ChaCha8Rng::seed_from_u64(i));
        let config = SegmenterConfig {
            seed: i,
            ..self.config.clone()
        };
        let mut seg = Segmenter::new((self.models)()?, config)?;
        let targets = match self.returns_gamma {
            Some(gamma) => crate::returns::returns(&inst.targets, gamma),
            None => inst.targets.clone(),
        };
        for (x, &y) in inst.states.iter().zip(&targets) {
            seg.step(x, y)?;
        }
        Ok((score(&inst, &seg.segments(), tol), inst.targets.len()))
    }

    /// Instances `0..instances`, tallied.
    ///
    /// # Errors
    /// As [`Scenario::run_one`].
    pub fn run(&self, instances: u64, tol: usize) -> Result<Tally, CstError> {
        let mut tally = Tally::default();
        for i in 0..instances {
            let (s, steps) = self.run_one(i, tol)?;
            tally.add(&s, steps);
        }
        Ok(tally)
    }
}

/// The scenarios of the accuracy report, their noise priors read as `reading` (the default,
/// [`NoisePriorReading::Mode`], or the footnote as printed, for comparison).
///
/// # Errors
/// Never for these parameters; typed for the caller's `?`.
pub fn scenarios(reading: NoisePriorReading) -> Result<Vec<Scenario>, CstError> {
    let prior = |s2, b, d| NoisePrior::read(reading, s2, b, d);
    Ok(vec![
        Scenario {
            name: "fig5.1 lin/quad/lin, 300 pts, sigma 0.1",
            generate: |rng| synthetic::fig51(rng, 300, 0.1),
            models: synthetic::fig51_models,
            config: SegmenterConfig::regression(100.0, prior(0.01, 0.001, 1000.0)?),
            returns_gamma: None,
            asserted: true,
        },
        Scenario {
            name: "4 abstractions of a 4-var state, 4 segs, sigma 0.3",
            generate: |rng| synthetic::abstraction_segments(rng, 4, 4, 150, 0.3),
            models: || synthetic::abstraction_models(4, 2, 5),
            config: SegmenterConfig::regression(100.0, prior(0.09, 0.001, 100.0)?),
            returns_gamma: None,
            asserted: true,
        },
        Scenario {
            name: "returns to the end (gamma 0.9, eq. 5.5) of 4 abstractions' skills, noise-free rewards",
            generate: |rng| synthetic::returns_to_end_segments(rng, 4, 4, 150, 0.0, 0.9),
            models: || synthetic::abstraction_models(4, 2, 5),
            config: SegmenterConfig::regression(100.0, prior(0.09, 0.001, 100.0)?),
            returns_gamma: Some(0.9),
            asserted: true,
        },
        Scenario {
            name: "returns to the end (gamma 0.9, eq. 5.5) of 4 abstractions' skills, reward noise 0.05",
            generate: |rng| synthetic::returns_to_end_segments(rng, 4, 4, 150, 0.05, 0.9),
            models: || synthetic::abstraction_models(4, 2, 5),
            config: SegmenterConfig::regression(100.0, prior(0.09, 0.001, 100.0)?),
            returns_gamma: Some(0.9),
            asserted: false,
        },
        Scenario {
            name: "online traces (gamma 0.9, Fig. 5.4: returns stop at each segment's end), reward noise 0.05",
            generate: |rng| synthetic::returns_segments(rng, 4, 4, 150, 0.05, 0.9),
            models: || synthetic::abstraction_models(4, 2, 5),
            config: SegmenterConfig {
                gamma: 0.9,
                ..SegmenterConfig::regression(100.0, prior(0.09, 0.001, 100.0)?)
            },
            returns_gamma: None,
            asserted: false,
        },
        Scenario {
            name: "continuous returns (reward -1, gamma 1): 2-4 controlled variables of a 4-var state, 3rd-order Fourier on [-0.25, 1.25]",
            generate: |rng| {
                let segments = rng.random_range(2..=4);
                synthetic::controlled_segments(rng, 4, segments, 150, 0.1)
            },
            models: || synthetic::controlled_models(4, 3, 0.25),
            config: SegmenterConfig::regression(100.0, prior(25.0, 1e-4, 100.0)?),
            returns_gamma: Some(1.0),
            asserted: true,
        },
    ])
}
