//! Full tensor-product polynomial features (seed §3.3.1): all products `Π x_i^{a_i}` with
//! `a_i ∈ 0..=degree`, (degree+1)^m of them (81 for degree 2 over 4 variables), enumerated
//! lexicographically with the last variable fastest.

/// The polynomial feature map of a given degree over `inputs` variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PolyFeatures {
    degree: u32,
    inputs: usize,
    len: usize,
}

impl PolyFeatures {
    /// `None` when (degree+1)^inputs overflows.
    pub fn new(degree: u32, inputs: usize) -> Option<PolyFeatures> {
        let len = (degree as usize)
            .checked_add(1)?
            .checked_pow(u32::try_from(inputs).ok()?)?;
        Some(PolyFeatures {
            degree,
            inputs,
            len,
        })
    }

    /// Number of features.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: there is at least the constant feature.
    pub fn is_empty(&self) -> bool {
        false
    }

    pub fn inputs(&self) -> usize {
        self.inputs
    }

    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// Writes the features of `x` (already scaled; `x.len() == inputs`) into `out`
    /// (`out.len() == len()`). Built variable by variable: after variable `j`, the first
    /// (d+1)^(j+1) entries hold every product over variables `0..=j`, each earlier entry
    /// expanded in place into its d+1 multiples by `x_j^0..x_j^d`, so the last variable varies
    /// fastest.
    pub fn eval_into(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.inputs);
        debug_assert_eq!(out.len(), self.len);
        let per = self.degree as usize + 1;
        out[0] = 1.0;
        let mut filled = 1;
        for &xj in x {
            // Expand backwards so each source entry is read before it is overwritten.
            for i in (0..filled).rev() {
                let base = out[i];
                let mut p = base;
                for k in 0..per {
                    out[i * per + k] = p;
                    p *= xj;
                }
            }
            filled *= per;
        }
    }

    /// The features of `x` as a new vector.
    pub fn eval(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.len];
        self.eval_into(x, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        assert_eq!(PolyFeatures::new(2, 4).unwrap().len(), 81);
        assert_eq!(PolyFeatures::new(3, 2).unwrap().len(), 16);
        assert_eq!(PolyFeatures::new(0, 5).unwrap().len(), 1);
        assert!(PolyFeatures::new(u32::MAX, 3).is_none());
    }

    #[test]
    fn order_is_lexicographic_last_variable_fastest() {
        // degree 2 over (x, y): 1, y, y², x, xy, xy², x², x²y, x²y²
        let (x, y) = (2.0, 3.0);
        let f = PolyFeatures::new(2, 2).unwrap().eval(&[x, y]);
        assert_eq!(f, vec![1.0, 3.0, 9.0, 2.0, 6.0, 18.0, 4.0, 12.0, 36.0]);
    }

    proptest::proptest! {
        #[test]
        fn matches_the_direct_product(x in proptest::collection::vec(0.0f64..1.0, 1..5), degree in 0u32..4) {
            let p = PolyFeatures::new(degree, x.len()).unwrap();
            let f = p.eval(&x);
            let per = degree as usize + 1;
            for (idx, &v) in f.iter().enumerate() {
                // Decode idx into exponents, last variable fastest.
                let mut rest = idx;
                let mut direct = 1.0;
                for j in (0..x.len()).rev() {
                    let a = rest % per;
                    rest /= per;
                    direct *= x[j].powi(a as i32);
                }
                proptest::prop_assert!((v - direct).abs() <= 1e-12 * direct.abs().max(1.0));
            }
        }
    }
}
