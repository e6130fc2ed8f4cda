//! [`Bank`]: the polynomial initiation classifiers of one environment that share a degree and
//! bounds, their weights side by side in single precision, so an `applicable` query reads 4
//! bytes per weight in one stream instead of chasing each skill's own vector. A row's single
//! precision decision value is off the exact one by at most its `slack` (a rounding bound), so
//! a row whose value plus slack is below zero cannot accept and is skipped; every other row is
//! decided exactly, in double precision, by the caller. The answers are the exact ones.

use std::collections::HashMap;

use skillbus_bus::msg::{Classifier, ClassifierKind};

/// The classifiers of one (degree, bounds) group.
#[derive(Debug, Clone, Default)]
pub struct Bank {
    pub degree: u32,
    pub bounds: Vec<(f64, f64)>,
    /// Features per row.
    width: usize,
    weights: Vec<f32>,
    slack: Vec<f32>,
    ids: Vec<String>,
    slot: HashMap<String, usize>,
}

/// The key of a classifier's bank: its degree and the bits of its bounds; `None` for the
/// classifiers decided one by one (`Always`, or weights that do not fit the degree).
pub fn bank_key(c: &Classifier) -> Option<(u32, Vec<(u64, u64)>)> {
    let width = c.num_features()?;
    // Weights beyond single precision's range are decided one by one.
    let fits = c.weights.iter().all(|w| w.is_finite() && w.abs() < 1e30);
    (c.kind != ClassifierKind::Always && c.weights.len() == width && fits).then(|| {
        (
            c.degree,
            c.bounds
                .iter()
                .map(|(a, b)| (a.to_bits(), b.to_bits()))
                .collect(),
        )
    })
}

impl Bank {
    /// Puts (or replaces) the row of `id`.
    pub fn upsert(&mut self, id: &str, c: &Classifier) {
        if self.ids.is_empty() {
            self.width = c.weights.len();
            self.degree = c.degree;
            self.bounds.clone_from(&c.bounds);
        }
        debug_assert_eq!(c.weights.len(), self.width);
        // Every feature lies in [0, 1] (scaled inputs, products of powers), so the rounding of
        // weights, features and a sum of `width` products in any order stays within
        // (width + 4) · 2⁻²³ · Σ|w|.
        let slack = (self.width as f64 + 4.0)
            * f64::from(f32::EPSILON)
            * c.weights.iter().map(|w| w.abs()).sum::<f64>();
        let row: Vec<f32> = c.weights.iter().map(|&w| w as f32).collect();
        match self.slot.get(id) {
            Some(&s) => {
                self.weights[s * self.width..(s + 1) * self.width].copy_from_slice(&row);
                self.slack[s] = slack as f32 * 2.0;
            }
            None => {
                self.slot.insert(id.to_owned(), self.ids.len());
                self.ids.push(id.to_owned());
                self.weights.extend_from_slice(&row);
                self.slack.push(slack as f32 * 2.0);
            }
        }
    }

    /// Takes the row of `id` out (the last row moves into its place).
    pub fn remove(&mut self, id: &str) {
        let Some(s) = self.slot.remove(id) else {
            return;
        };
        let last = self.ids.len() - 1;
        if s != last {
            let (w, moved) = (self.width, self.ids[last].clone());
            self.weights.copy_within(last * w..(last + 1) * w, s * w);
            self.slack[s] = self.slack[last];
            self.ids[s] = moved.clone();
            self.slot.insert(moved, s);
        }
        self.ids.pop();
        self.slack.pop();
        self.weights.truncate(last * self.width);
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The ids of the rows that may accept a state with features `phi` (exact ones, as the
    /// group's classifiers compute them).
    pub fn may_accept<'a>(&'a self, phi: &[f64]) -> impl Iterator<Item = &'a str> + 'a {
        let phi32: Vec<f32> = phi.iter().map(|&f| f as f32).collect();
        let width = self.width;
        self.weights
            .chunks_exact(width.max(1))
            .zip(&self.slack)
            .zip(&self.ids)
            .filter(move |((row, slack), _)| dot(row, &phi32) + **slack >= 0.0)
            .map(|(_, id)| id.as_str())
    }
}

/// A dot product in eight lanes (so it vectorises; the slack covers any order of the sum).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            lanes[k] += x[k] * y[k];
        }
    }
    let mut sum: f32 = lanes.iter().sum();
    for (x, y) in ra.iter().zip(rb) {
        sum += x * y;
    }
    sum
}
