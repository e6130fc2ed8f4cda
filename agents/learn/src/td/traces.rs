//! Eligibility traces (seed eq. 2.7–2.8) with the weight update fused into the trace pass.
//!
//! Traces are stored pre-multiplied by the per-feature step sizes, ẽ_i = α_i e_i, so the
//! update w ← w + δ ẽ needs no extra multiply; since the trace recursion is linear this is the
//! same as w_i ← w_i + α_i δ e_i.
//!
//! The decay is lazy: the stored values are ẽ / σ for one scale σ shared by all actions, so
//! e ← (γλ)^τ e is σ ← (γλ)^τ σ, the weight update of an action's block is a plain axpy
//! w += (δσ)·stored, and only the next action's block is rewritten (stored += α⊙φ(s')/σ, fused
//! with the accumulation of the new Q(s', a') = w·φ(s')). When σ falls below 1e-100 the stored
//! values are multiplied by it and σ reset to 1. A decay of 0 (λ = 0, or Watkins's cut) or
//! below 1e-50 is applied eagerly instead. This is the same recursion as eq. 2.7 reassociated,
//! so results agree with the textbook update to rounding (a proptest in `td/tests.rs`
//! compares them step by step).
//!
//! Two bookkeeping tricks skip work:
//! * a block whose traces are all zero ("not live") is skipped, as w + δ·0 = w; blocks become
//!   live when their action is taken and stop being live when cut (decay 0), so one-step
//!   methods touch one block per step;
//! * each block carries an upper bound on its true |ẽ|; once that falls below [`FLUSH`] the
//!   block is zeroed and dropped, which keeps subnormal numbers (very slow on x86) out of the
//!   hot loop. Its remaining contributions δẽ_i are under |δ|·1e-290, lost in rounding unless
//!   |w_i| is itself below |δ|·1e-274.

use super::config::TraceKind;
use crate::kernels::axpy;

/// Blocks whose traces are all below this in magnitude are zeroed.
pub const FLUSH: f64 = 1e-290;

/// Below this the shared scale is folded into the stored values.
const RENORMALISE: f64 = 1e-100;

/// Decays below this (or 0) are applied eagerly.
const LAZY_MIN: f64 = 1e-50;

#[derive(Debug, Clone)]
pub(crate) struct Traces {
    features: usize,
    /// ẽ / scale, action-major like the weights.
    e: Vec<f64>,
    scale: f64,
    live: Vec<bool>,
    /// Upper bound on the true |ẽ| of each block.
    bound: Vec<f64>,
}

/// What the pass adds for the next action.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Visit<'a> {
    pub action: usize,
    pub steps: &'a [f64],
    pub phi: &'a [f64],
    pub kind: TraceKind,
    /// Upper bound on |α_i φ_i|.
    pub max_add: f64,
}

impl Traces {
    pub fn new(features: usize, actions: usize) -> Traces {
        Traces {
            features,
            e: vec![0.0; features * actions],
            scale: 1.0,
            live: vec![false; actions],
            bound: vec![0.0; actions],
        }
    }

    pub fn push_action(&mut self) {
        self.e.extend(std::iter::repeat_n(0.0, self.features));
        self.live.push(false);
        self.bound.push(0.0);
    }

    /// The true traces of action `a` (ẽ, i.e. already multiplied by α_i).
    pub fn block(&self, a: usize) -> Vec<f64> {
        self.e[a * self.features..(a + 1) * self.features]
            .iter()
            .map(|v| v * self.scale)
            .collect()
    }

    /// Zeroes every trace.
    pub fn clear(&mut self) {
        let f = self.features;
        for (a, live) in self.live.iter_mut().enumerate() {
            if *live {
                self.e[a * f..(a + 1) * f].fill(0.0);
                *live = false;
                self.bound[a] = 0.0;
            }
        }
        self.scale = 1.0;
    }

    fn add_bound(&mut self, v: &Visit<'_>) {
        let b = &mut self.bound[v.action];
        *b = match v.kind {
            TraceKind::Accumulating => *b + v.max_add,
            TraceKind::Replacing => b.max(v.max_add),
        };
        self.live[v.action] = true;
    }

    /// Adds the visit of `v.action` (after a [`clear`](Self::clear), this starts an episode).
    pub fn visit(&mut self, v: Visit<'_>) {
        let f = self.features;
        let inv = 1.0 / self.scale;
        let e = &mut self.e[v.action * f..(v.action + 1) * f];
        for ((ei, &s), &p) in e.iter_mut().zip(v.steps).zip(v.phi) {
            match v.kind {
                TraceKind::Accumulating => *ei += inv * (s * p),
                TraceKind::Replacing => {
                    if p != 0.0 {
                        *ei = inv * (s * p);
                    }
                }
            }
        }
        self.add_bound(&v);
    }

    /// w += δ ẽ, then ẽ ← decay·ẽ, then the visit of `next` (if any) is added to its block.
    /// Returns w·φ for the visited block after its update (0 without a visit).
    pub fn update(
        &mut self,
        w: &mut [f64],
        delta: f64,
        decay: f64,
        next: Option<Visit<'_>>,
    ) -> f64 {
        let f = self.features;
        let c = delta * self.scale;
        let lazy = decay >= LAZY_MIN;
        // Stored values become stored·keep + add·α⊙φ (visited block).
        let (keep, add, new_scale) = if lazy {
            let s = self.scale * decay;
            (1.0, 1.0 / s, s)
        } else {
            (self.scale * decay, 1.0, 1.0)
        };
        let mut q_next = 0.0;
        let next_action = next.map(|v| v.action);
        for a in 0..self.live.len() {
            let visited = next_action == Some(a);
            if !self.live[a] && !visited {
                continue;
            }
            let wb = &mut w[a * f..(a + 1) * f];
            let eb = &mut self.e[a * f..(a + 1) * f];
            self.bound[a] *= decay.abs();
            match next {
                Some(v) if visited => {
                    q_next = update_visit(wb, eb, c, keep, add, v);
                }
                _ if lazy => axpy(c, eb, wb),
                _ => {
                    update_decay(wb, eb, c, keep);
                    if keep == 0.0 {
                        self.live[a] = false;
                        self.bound[a] = 0.0;
                    }
                }
            }
            if self.live[a] && !visited && self.bound[a] < FLUSH {
                eb.fill(0.0);
                self.live[a] = false;
                self.bound[a] = 0.0;
            }
        }
        if let Some(v) = next {
            self.add_bound(&v);
        }
        self.scale = new_scale;
        if self.scale < RENORMALISE {
            for (a, &live) in self.live.iter().enumerate() {
                if live {
                    for x in &mut self.e[a * f..(a + 1) * f] {
                        *x *= new_scale;
                    }
                }
            }
            self.scale = 1.0;
        }
        q_next
    }

    /// w += δ ẽ and every trace zeroed (the update into a terminal state).
    pub fn update_terminal(&mut self, w: &mut [f64], delta: f64) {
        self.update(w, delta, 0.0, None);
    }
}

/// w += c·e; e ← keep·e.
#[inline]
fn update_decay(w: &mut [f64], e: &mut [f64], c: f64, keep: f64) {
    if keep == 0.0 {
        for (wi, ei) in w.iter_mut().zip(e.iter_mut()) {
            *wi += c * *ei;
            *ei = 0.0;
        }
    } else {
        for (wi, ei) in w.iter_mut().zip(e.iter_mut()) {
            *wi += c * *ei;
            *ei *= keep;
        }
    }
}

/// w += c·e; e ← keep·e + add·α⊙φ (or replaced by add·α⊙φ where φ ≠ 0); returns Σ w_i φ_i
/// with the updated weights.
#[inline]
fn update_visit(w: &mut [f64], e: &mut [f64], c: f64, keep: f64, add: f64, v: Visit<'_>) -> f64 {
    let n = w.len().min(e.len()).min(v.steps.len()).min(v.phi.len());
    let (w, e, s, p) = (&mut w[..n], &mut e[..n], &v.steps[..n], &v.phi[..n]);
    let mut acc = [0.0f64; 4];
    let mut tail = 0.0;
    let replacing = v.kind == TraceKind::Replacing;
    let split = n - n % 4;
    let (w4, wt) = w.split_at_mut(split);
    let (e4, et) = e.split_at_mut(split);
    let (s4, st) = s.split_at(split);
    let (p4, pt) = p.split_at(split);
    if replacing {
        for (((wc, ec), sc), pc) in w4
            .chunks_exact_mut(4)
            .zip(e4.chunks_exact_mut(4))
            .zip(s4.chunks_exact(4))
            .zip(p4.chunks_exact(4))
        {
            for k in 0..4 {
                let wn = wc[k] + c * ec[k];
                wc[k] = wn;
                ec[k] = if pc[k] != 0.0 {
                    add * (sc[k] * pc[k])
                } else {
                    keep * ec[k]
                };
                acc[k] += wn * pc[k];
            }
        }
    } else {
        for (((wc, ec), sc), pc) in w4
            .chunks_exact_mut(4)
            .zip(e4.chunks_exact_mut(4))
            .zip(s4.chunks_exact(4))
            .zip(p4.chunks_exact(4))
        {
            for k in 0..4 {
                let wn = wc[k] + c * ec[k];
                wc[k] = wn;
                ec[k] = keep * ec[k] + add * (sc[k] * pc[k]);
                acc[k] += wn * pc[k];
            }
        }
    }
    for (((wi, ei), &si), &pi) in wt.iter_mut().zip(et.iter_mut()).zip(st).zip(pt) {
        let wn = *wi + c * *ei;
        *wi = wn;
        *ei = if replacing && pi != 0.0 {
            add * (si * pi)
        } else if replacing {
            keep * *ei
        } else {
            keep * *ei + add * (si * pi)
        };
        tail += wn * pi;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    fn visit<'a>(action: usize, steps: &'a [f64], phi: &'a [f64], kind: TraceKind) -> Visit<'a> {
        Visit {
            action,
            steps,
            phi,
            kind,
            max_add: 1.0,
        }
    }

    #[test]
    fn accumulating_traces_by_hand() {
        // 2 features, 2 actions, α = (0.5, 0.25).
        let steps = [0.5, 0.25];
        let mut t = Traces::new(2, 2);
        let mut w = vec![0.0; 4];
        t.clear();
        t.visit(visit(0, &steps, &[1.0, 2.0], TraceKind::Accumulating));
        assert_eq!(t.block(0), &[0.5, 0.5]);
        // δ = 2, decay 0.5, next visit action 0 with φ = (2, 0):
        // w0 = 0 + 2·(0.5, 0.5) = (1, 1); e0 = 0.5·(0.5, 0.5) + (1, 0) = (1.25, 0.25); q = 2.
        let q = t.update(
            &mut w,
            2.0,
            0.5,
            Some(visit(0, &steps, &[2.0, 0.0], TraceKind::Accumulating)),
        );
        assert_eq!(&w[..2], &[1.0, 1.0]);
        assert_eq!(t.block(0), &[1.25, 0.25]);
        assert_eq!(q, 2.0);
        // Next: visit action 1 with φ = (1, 1), δ = -1, decay 0.5:
        // w0 = (1, 1) - (1.25, 0.25) = (-0.25, 0.75); e0 = (0.625, 0.125); e1 = (0.5, 0.25).
        let q = t.update(
            &mut w,
            -1.0,
            0.5,
            Some(visit(1, &steps, &[1.0, 1.0], TraceKind::Accumulating)),
        );
        assert_eq!(&w, &[-0.25, 0.75, 0.0, 0.0]);
        assert_eq!(t.block(0), &[0.625, 0.125]);
        assert_eq!(t.block(1), &[0.5, 0.25]);
        assert_eq!(q, 0.0);
        t.update_terminal(&mut w, 1.0);
        assert_eq!(&w, &[0.375, 0.875, 0.5, 0.25]);
        assert_eq!(t.block(0), &[0.0, 0.0]);
        assert_eq!(t.block(1), &[0.0, 0.0]);
    }

    #[test]
    fn replacing_traces_by_hand() {
        let steps = [1.0, 1.0, 1.0];
        let mut t = Traces::new(3, 1);
        let mut w = vec![0.0; 3];
        t.visit(visit(0, &steps, &[1.0, 0.0, 0.0], TraceKind::Replacing));
        t.update(
            &mut w,
            0.0,
            0.5,
            Some(visit(0, &steps, &[1.0, 1.0, 0.0], TraceKind::Replacing)),
        );
        // feature 0 was 1, decays to 0.5 and is replaced by 1 (accumulating would give 1.5);
        // feature 1 set to 1; feature 2 stays 0.
        assert_eq!(t.block(0), &[1.0, 1.0, 0.0]);
        t.update(
            &mut w,
            0.0,
            0.5,
            Some(visit(0, &steps, &[0.0, 0.0, 1.0], TraceKind::Replacing)),
        );
        assert_eq!(t.block(0), &[0.5, 0.5, 1.0]);
    }

    #[test]
    fn cut_and_flush_drop_blocks() {
        let steps = [1.0; 5];
        let phi = [1.0; 5];
        let mut t = Traces::new(5, 3);
        let mut w = vec![0.0; 15];
        t.visit(visit(0, &steps, &phi, TraceKind::Accumulating));
        t.update(
            &mut w,
            1.0,
            0.9,
            Some(visit(1, &steps, &phi, TraceKind::Accumulating)),
        );
        assert!(t.live[0] && t.live[1] && !t.live[2]);
        // A cut (decay 0) keeps only the visited block.
        t.update(
            &mut w,
            1.0,
            0.0,
            Some(visit(2, &steps, &phi, TraceKind::Accumulating)),
        );
        assert!(!t.live[0] && !t.live[1] && t.live[2]);
        assert_eq!(t.block(0), &[0.0; 5]);
        assert_eq!(&w[..5], &[1.9; 5]);
        // Tiny decays flush a block instead of going subnormal.
        for _ in 0..10 {
            t.update(&mut w, 0.0, 1e-40, None);
        }
        assert!(!t.live[2]);
        assert_eq!(t.block(2), &[0.0; 5]);
    }
}
