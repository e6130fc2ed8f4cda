//! Soft-margin linear SVM initiation classifier over the same polynomial features as the
//! logistic one (seed §3.3.1 names SVMs as the alternative with fewer parameters), solved as a
//! QP with clarabel.
//!
//! We solve the **primal** (N examples, d features, class weights c_i):
//!
//! minimise ½‖w‖² + C Σ c_i ξ_i over w ∈ ℝ^d, b ∈ ℝ, ξ ∈ ℝ^N
//! subject to y_i (w·φ_i + b) ≥ 1 − ξ_i, ξ_i ≥ 0, with y_i ∈ {−1, +1}.
//!
//! The primal has d + 1 + N variables and 2N sparse constraints, while the dual's quadratic
//! term is a dense N×N kernel matrix; with d = 81 and N up to thousands the primal is the
//! smaller problem. The bias b is unregularised; the exported weights fold it into the
//! constant feature's weight (feature 0 is the constant 1), so w·φ(s) ≥ 0 is the decision.
//! Retraining re-solves from scratch on the examples held.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use skillbus_bus::msg::{Classifier, ClassifierKind};

use super::data::LabelledSet;
use super::learner::InitiationClassifier;
use super::linear::LinearSet;
use super::weighting::ClassWeighting;
use crate::error::LearnError;

/// Parameters of the SVM classifier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SvmConfig {
    /// Polynomial degree (2, as the logistic classifier).
    pub degree: u32,
    /// Slack penalty C.
    pub c: f64,
    pub weighting: ClassWeighting,
    /// δ_max, as for the logistic classifier.
    pub max_distance: Option<f64>,
}

impl Default for SvmConfig {
    fn default() -> SvmConfig {
        SvmConfig {
            degree: 2,
            c: 100.0,
            weighting: ClassWeighting::Balanced,
            max_distance: None,
        }
    }
}

/// The SVM initiation classifier.
#[derive(Debug, Clone)]
pub struct SvmClassifier {
    cfg: SvmConfig,
    set: LinearSet,
}

impl SvmClassifier {
    /// An untrained classifier over states with these bounds.
    ///
    /// # Errors
    /// Bad bounds, too many features, or C not finite and > 0.
    pub fn new(bounds: Vec<(f64, f64)>, cfg: SvmConfig) -> Result<SvmClassifier, LearnError> {
        if !(cfg.c.is_finite() && cfg.c > 0.0) {
            return Err(LearnError::Parameter {
                name: "c",
                value: cfg.c,
                reason: "must be finite and > 0",
            });
        }
        let data = LabelledSet::new(bounds, cfg.degree)?;
        Ok(SvmClassifier {
            cfg,
            set: LinearSet::new(data),
        })
    }

    pub fn data(&self) -> &LabelledSet {
        &self.set.data
    }

    /// Solves the QP on the examples held (all of them unless bounded).
    ///
    /// # Errors
    /// The solver did not reach a (possibly reduced-accuracy) solution.
    pub fn fit(&mut self) -> Result<(), LearnError> {
        let n = self.set.data.len();
        if n == 0 {
            return Ok(());
        }
        let d = self.set.data.poly().len();
        let vars = d + 1 + n;
        let (fp, fneg) = self.set.data.fractions();
        let (cp, cn) = self.cfg.weighting.weights(fp, fneg);

        // P = diag(1 on w, 0 on b and ξ), upper triangular CSC.
        let mut p_colptr = Vec::with_capacity(vars + 1);
        let mut p_rows = Vec::with_capacity(d);
        p_colptr.push(0);
        for j in 0..vars {
            if j < d {
                p_rows.push(j);
            }
            p_colptr.push(p_rows.len());
        }
        let p = CscMatrix::new(vars, vars, p_colptr, p_rows, vec![1.0; d]);
        let mut q = vec![0.0; vars];
        for i in 0..n {
            q[d + 1 + i] = self.cfg.c * if self.set.data.example(i).1 { cp } else { cn };
        }

        // Rows 0..n: −y_i φ_i·w − y_i b − ξ_i + s = −1; rows n..2n: −ξ_i + s = 0; s ≥ 0.
        let mut colptr = Vec::with_capacity(vars + 1);
        let mut rows = Vec::new();
        let mut vals = Vec::new();
        colptr.push(0);
        let sign = |y: bool| if y { 1.0 } else { -1.0 };
        for j in 0..d {
            for i in 0..n {
                let (phi, y) = self.set.data.example(i);
                if phi[j] != 0.0 {
                    rows.push(i);
                    vals.push(-sign(y) * phi[j]);
                }
            }
            colptr.push(rows.len());
        }
        for i in 0..n {
            rows.push(i);
            vals.push(-sign(self.set.data.example(i).1));
        }
        colptr.push(rows.len());
        for i in 0..n {
            rows.extend([i, n + i]);
            vals.extend([-1.0, -1.0]);
            colptr.push(rows.len());
        }
        let a = CscMatrix::new(2 * n, vars, colptr, rows, vals);
        let mut b = vec![-1.0; n];
        b.resize(2 * n, 0.0);
        let cones = [SupportedConeT::NonnegativeConeT(2 * n)];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .map_err(|e| LearnError::Solver {
                status: e.to_string(),
            })?;
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| {
            LearnError::Solver {
                status: e.to_string(),
            }
        })?;
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            other => {
                return Err(LearnError::Solver {
                    status: format!("{other:?} on {n} examples"),
                });
            }
        }
        self.set.w.copy_from_slice(&sol.x[..d]);
        self.set.w[0] += sol.x[d];
        Ok(())
    }
}

impl InitiationClassifier for SvmClassifier {
    /// Adds the point and re-solves the QP.
    fn add_example(&mut self, state: &[f64], positive: bool) -> Result<(), LearnError> {
        self.set.data.push(state, positive)?;
        let fitted = self.fit();
        self.set.data.settle();
        fitted
    }

    /// Adds every point and re-solves once (the same result as adding them one by one).
    fn add_examples(&mut self, examples: &[(Vec<f64>, bool)]) -> Result<(), LearnError> {
        let pushed = examples
            .iter()
            .try_for_each(|(s, y)| self.set.data.push(s, *y));
        let fitted = self.fit();
        self.set.data.settle();
        fitted.and(pushed)
    }

    fn predict(&mut self, state: &[f64]) -> Result<bool, LearnError> {
        self.set.predict(state, self.cfg.max_distance)
    }

    fn score(&mut self, state: &[f64]) -> Result<f64, LearnError> {
        self.set.score(state)
    }

    fn examples(&self) -> usize {
        self.set.data.seen()
    }

    fn weights(&self) -> &[f64] {
        self.set.weights()
    }

    fn to_msg(&self) -> Classifier {
        self.set
            .to_msg(ClassifierKind::Svm, self.cfg.degree, self.cfg.max_distance)
    }

    fn bound_training(&mut self, per_class: Option<usize>) {
        self.set.data.bound(per_class);
    }

    fn near_negative(&mut self, state: &[f64], d: f64) -> bool {
        self.set.data.near_negative(state, d)
    }

    fn near_positive(&mut self, state: &[f64], d: f64) -> bool {
        self.set.data.near_positive(state, d)
    }

    fn forget_positives_near(&mut self, state: &[f64], d: f64) -> usize {
        self.set.data.forget_positives_within(state, d)
    }

    fn set_max_distance(&mut self, d: Option<f64>) {
        self.cfg.max_distance = d;
    }

    fn mark(&mut self) {
        self.set.mark();
    }

    fn weight_change(&self) -> f64 {
        self.set.weight_change()
    }
}
