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
use skillbus_wire::msg::ClassifierKind;

use super::data::LabelledSet;
use super::linear::{LinearClassifier, LinearFit};
use super::weighting::ClassWeighting;
use crate::error::{LearnError, check_positive};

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
pub type SvmClassifier = LinearClassifier<SvmConfig>;

impl LinearFit for SvmConfig {
    const KIND: ClassifierKind = ClassifierKind::Svm;

    fn degree(&self) -> u32 {
        self.degree
    }

    fn max_distance(&self) -> Option<f64> {
        self.max_distance
    }

    fn set_max_distance(&mut self, d: Option<f64>) {
        self.max_distance = d;
    }

    /// C must be finite and > 0.
    fn check(&self) -> Result<(), LearnError> {
        check_positive("c", self.c)
    }

    /// Solves the QP on the examples held (all of them unless bounded), from scratch: adding
    /// a batch gives the same set as adding its points one by one.
    ///
    /// # Errors
    /// The solver did not reach a (possibly reduced-accuracy) solution.
    fn fit(&self, data: &LabelledSet, w: &mut [f64]) -> Result<(), LearnError> {
        let n = data.len();
        if n == 0 {
            return Ok(());
        }
        let d = data.poly().len();
        let vars = d + 1 + n;
        let (fp, fneg) = data.fractions();
        let (cp, cn) = self.weighting.weights(fp, fneg);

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
            q[d + 1 + i] = self.c * if data.example(i).1 { cp } else { cn };
        }

        // Rows 0..n: −y_i φ_i·w − y_i b − ξ_i + s = −1; rows n..2n: −ξ_i + s = 0; s ≥ 0.
        let mut colptr = Vec::with_capacity(vars + 1);
        let mut rows = Vec::new();
        let mut vals = Vec::new();
        colptr.push(0);
        let sign = |y: bool| if y { 1.0 } else { -1.0 };
        for j in 0..d {
            for i in 0..n {
                let (phi, y) = data.example(i);
                if phi[j] != 0.0 {
                    rows.push(i);
                    vals.push(-sign(y) * phi[j]);
                }
            }
            colptr.push(rows.len());
        }
        for i in 0..n {
            rows.push(i);
            vals.push(-sign(data.example(i).1));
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
        w.copy_from_slice(&sol.x[..d]);
        w[0] += sol.x[d];
        Ok(())
    }
}
