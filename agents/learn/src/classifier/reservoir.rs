//! A class-balanced reservoir of training examples (Vitter's Algorithm R per class): at most
//! `per_class` examples of each class, every example seen so far of a class equally likely to
//! be among them, so that k sweeps over the reservoir (plus a new batch) approximate k sweeps
//! over all the examples seen at a bounded cost.
//!
//! The seed (§3.3.1) retrains on all the data for every new point; it does not bound the data.
//! [`Reservoir`] only decides where an example goes; [`super::LabelledSet`] keeps the rows.
//! The random draws come from a SplitMix64 stream with a fixed start, so the sample depends
//! only on the examples offered (runs stay reproducible, in process or over the bus).

use crate::run::splitmix64_mix;

/// Fixed start of the draw stream.
const STREAM: u64 = 0x7265_7365_7276_6f69;

/// Where an offered example goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// Appended at the row index offered (the class is not yet full).
    Append,
    /// Overwrites this row, which holds an example of the same class.
    Replace(usize),
    /// Not kept.
    Drop,
}

/// See the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct Reservoir {
    per_class: usize,
    /// Examples offered so far, [negatives, positives].
    seen: [u64; 2],
    /// Rows holding each class's sample, [negatives, positives].
    slots: [Vec<usize>; 2],
    draws: u64,
}

impl Reservoir {
    /// An empty reservoir of at most `per_class` (≥ 1) examples of each class.
    pub fn new(per_class: usize) -> Reservoir {
        Reservoir {
            per_class: per_class.max(1),
            seen: [0; 2],
            slots: [Vec::new(), Vec::new()],
            draws: STREAM,
        }
    }

    /// The capacity per class.
    pub fn per_class(&self) -> usize {
        self.per_class
    }

    /// Examples of the class offered so far.
    pub fn seen(&self, positive: bool) -> u64 {
        self.seen[usize::from(positive)]
    }

    /// Examples of the class held.
    pub fn held(&self, positive: bool) -> usize {
        self.slots[usize::from(positive)].len()
    }

    /// Offers the next example of a class; `next_row` is the row it gets if appended.
    pub fn offer(&mut self, positive: bool, next_row: usize) -> Place {
        let c = usize::from(positive);
        self.seen[c] += 1;
        if self.slots[c].len() < self.per_class {
            self.slots[c].push(next_row);
            return Place::Append;
        }
        self.draws = self.draws.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let j = splitmix64_mix(self.draws) % self.seen[c];
        match usize::try_from(j).ok().and_then(|j| self.slots[c].get(j)) {
            Some(&row) => Place::Replace(row),
            None => Place::Drop,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fills_then_samples_each_class_uniformly() {
        let mut r = Reservoir::new(3);
        // The first three of each class are appended.
        let mut next = 0;
        for i in 0..6 {
            assert_eq!(r.offer(i % 2 == 0, next), Place::Append);
            next += 1;
        }
        assert_eq!((r.held(true), r.held(false)), (3, 3));
        // Later ones replace a row of their own class, or are dropped; the size stays 3.
        for _ in 0..100 {
            match r.offer(true, next) {
                Place::Replace(row) => assert!([0, 2, 4].contains(&row)),
                Place::Drop => {}
                Place::Append => panic!("appended to a full class"),
            }
        }
        assert_eq!((r.held(true), r.held(false), r.seen(true)), (3, 3, 103));
    }

    #[test]
    fn the_sample_is_uniform_over_history() {
        // Rows hold example ids 0..n; a uniform sample of 200 from 2000 has mean id ≈ 1000
        // (sd ≈ 41); a window of the latest would have ≈ 1900, the first 200 ≈ 100.
        let (k, n) = (200, 2000);
        let mut r = Reservoir::new(k);
        let mut rows: Vec<usize> = Vec::new();
        for id in 0..n {
            match r.offer(true, rows.len()) {
                Place::Append => rows.push(id),
                Place::Replace(row) => rows[row] = id,
                Place::Drop => {}
            }
        }
        assert_eq!(rows.len(), k);
        let mean = rows.iter().sum::<usize>() as f64 / k as f64;
        assert!((mean - 1000.0).abs() < 200.0, "mean id {mean}");
        assert!(rows.iter().any(|&id| id < 500) && rows.iter().any(|&id| id >= 1500));
    }
}
