//! Test support: the direct batch computation that Fig. 4.2 must reproduce — explicit Monte
//! Carlo targets, ρ̄ weights and design matrix, solved with nalgebra — and small libraries.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{DMatrix, DVector};
use skillbus_abstraction::SampleCount;
use skillbus_wire::msg::{Abstraction, Action, FourierKind, FourierSpec, StateFeature, Trajectory};

/// One trajectory in feature space: φ per step, reward per step, ρ per step.
#[derive(Debug, Clone)]
pub struct FeatTraj {
    pub phi: Vec<Vec<f64>>,
    pub rewards: Vec<f64>,
    pub rho: Vec<f64>,
}

/// The batch weighted least-squares answer.
#[derive(Debug, Clone)]
pub struct Batch {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub rc: f64,
    pub w: DVector<f64>,
    pub e: f64,
    pub bic: f64,
    pub m: usize,
    pub log_rho_bar: f64,
    /// ρ̄_j of every sample, trajectory after trajectory.
    pub weights: Vec<f64>,
}

impl Batch {
    /// n of `count` from the weights themselves: m, Σ ρ̄, (Σ ρ̄)²/Σ ρ̄².
    pub fn sample_size(&self, count: SampleCount) -> f64 {
        let sum: f64 = self.weights.iter().sum();
        let sq: f64 = self.weights.iter().map(|w| w * w).sum();
        match count {
            SampleCount::Samples => self.m as f64,
            SampleCount::WeightSum => sum,
            SampleCount::Kish => sum * sum / sq,
        }
    }

    /// The BIC under `count`: −n/2 + (n/2) ln(N/e) − ½ q ln n, N = m or Σ ρ̄.
    pub fn bic_with(&self, count: SampleCount) -> f64 {
        let n = self.sample_size(count);
        let big_n = match count {
            SampleCount::Samples => self.m as f64,
            _ => self.weights.iter().sum(),
        };
        0.5 * n * (big_n.ln() - self.e.ln() - 1.0) - 0.5 * self.w.len() as f64 * n.ln()
    }
}

/// R_k = Σ_{j≥k} γ^{j−k} r_j.
pub fn returns(rewards: &[f64], gamma: f64) -> Vec<f64> {
    let mut out = vec![0.0; rewards.len()];
    let mut acc = 0.0;
    for k in (0..rewards.len()).rev() {
        acc = rewards[k] + gamma * acc;
        out[k] = acc;
    }
    out
}

/// ρ̄_k = Π_{j=k}^{n} ρ_j.
pub fn rho_bar(rho: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; rho.len()];
    let mut acc = 1.0;
    for k in (0..rho.len()).rev() {
        acc *= rho[k];
        out[k] = acc;
    }
    out
}

/// Builds X (rows φ_k), the targets R_k and the weights ρ̄_k over all trajectories, then
/// w = (XᵀWX + ηI)⁻¹ XᵀWR, e = Σ ρ̄ (x·w − R)², BIC = (m/2)(ln m − ln e − 1) − (q/2) ln m.
pub fn batch(trajs: &[FeatTraj], gamma: f64, eta: f64) -> Batch {
    let q = trajs[0].phi[0].len();
    let mut rows = Vec::new();
    let mut targets = Vec::new();
    let mut weights = Vec::new();
    for t in trajs {
        rows.extend(t.phi.iter().cloned());
        targets.extend(returns(&t.rewards, gamma));
        weights.extend(rho_bar(&t.rho));
    }
    let m = rows.len();
    let x = DMatrix::from_fn(m, q, |i, j| rows[i][j]);
    let r = DVector::from_vec(targets);
    let wdiag = DMatrix::from_diagonal(&DVector::from_vec(weights.clone()));
    let a = x.transpose() * &wdiag * &x;
    let b = x.transpose() * &wdiag * &r;
    let rc: f64 = weights.iter().zip(r.iter()).map(|(w, r)| w * r * r).sum();
    let reg = &a + DMatrix::<f64>::identity(q, q) * eta;
    let w = reg.lu().solve(&b).unwrap();
    let resid = &x * &w - &r;
    let e: f64 = weights
        .iter()
        .zip(resid.iter())
        .map(|(w, d)| w * d * d)
        .sum();
    let mf = m as f64;
    let bic = 0.5 * mf * (mf.ln() - e.ln() - 1.0) - 0.5 * q as f64 * mf.ln();
    let log_rho_bar = weights.iter().map(|w| w.ln()).sum();
    Batch {
        a,
        b,
        rc,
        w,
        e,
        bic,
        m,
        log_rho_bar,
        weights,
    }
}

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

pub fn spec(order: u32, kind: FourierKind) -> FourierSpec {
    FourierSpec { order, kind }
}

/// An abstraction with features on [0, 1] bounds.
pub fn abstraction(name: &str, features: Vec<StateFeature>, fourier: FourierSpec) -> Abstraction {
    Abstraction {
        name: name.to_owned(),
        bounds: vec![(0.0, 1.0); features.len()],
        features,
        actions: None,
        fourier,
    }
}

/// A bus trajectory over raw states (actions all 0).
pub fn trajectory(id: &str, states: Vec<Vec<f64>>, rewards: Vec<f64>) -> Trajectory {
    assert_eq!(states.len(), rewards.len() + 1);
    Trajectory {
        id: id.to_owned(),
        source: "test".to_owned(),
        env: "synthetic".to_owned(),
        actions: vec![Action::Discrete(0); rewards.len()],
        states,
        rewards,
        terminal: true,
        modes: vec![],
    }
}
