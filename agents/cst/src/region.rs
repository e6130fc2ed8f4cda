//! An axis-aligned box over a model's inputs σ(x): the part of the abstract state space a
//! segment covered, for the merge test's fast overlap check (seed §5.2.2).

/// `lo[i]..=hi[i]` per input; empty until the first point.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Region {
    /// The empty box over `dims` inputs.
    pub fn empty(dims: usize) -> Region {
        Region {
            lo: vec![f64::INFINITY; dims],
            hi: vec![f64::NEG_INFINITY; dims],
        }
    }

    /// Grows the box to hold `x` (`x.len() == dims`).
    pub fn extend(&mut self, x: &[f64]) {
        for ((lo, hi), &v) in self.lo.iter_mut().zip(&mut self.hi).zip(x) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.lo.iter().zip(&self.hi).any(|(l, h)| l > h)
    }

    pub fn dims(&self) -> usize {
        self.lo.len()
    }

    pub fn lo(&self) -> &[f64] {
        &self.lo
    }

    pub fn hi(&self) -> &[f64] {
        &self.hi
    }

    /// Whether the boxes intersect in every input (two empty or differently sized boxes never
    /// do).
    pub fn overlaps(&self, other: &Region) -> bool {
        self.dims() == other.dims()
            && !self.is_empty()
            && !other.is_empty()
            && (0..self.dims()).all(|i| self.lo[i] <= other.hi[i] && other.lo[i] <= self.hi[i])
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Region) -> Region {
        Region {
            lo: self
                .lo
                .iter()
                .zip(&other.lo)
                .map(|(a, b)| a.min(*b))
                .collect(),
            hi: self
                .hi
                .iter()
                .zip(&other.hi)
                .map(|(a, b)| a.max(*b))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_grow_and_overlap() {
        let mut a = Region::empty(2);
        assert!(a.is_empty() && !a.overlaps(&a));
        a.extend(&[0.0, 0.0]);
        a.extend(&[1.0, 2.0]);
        let mut b = Region::empty(2);
        b.extend(&[0.5, 1.5]);
        b.extend(&[3.0, 4.0]);
        assert!(a.overlaps(&b) && b.overlaps(&a));
        let mut c = Region::empty(2);
        c.extend(&[2.0, 0.0]);
        assert!(!a.overlaps(&c));
        let u = a.union(&c);
        assert_eq!((u.lo(), u.hi()), (&[0.0, 0.0][..], &[2.0, 2.0][..]));
        assert!(!a.overlaps(&Region::empty(3)));
    }
}
