//! Eq. 2.3 verbatim: φ_c(x) = cos(π c·x), one `cos` per feature, walking the coefficient
//! vectors in enumeration order.

use std::f64::consts::PI;

use skillbus_wire::msg::FourierKind;

use super::FourierBasis;
use crate::scale::unit;

pub(super) fn eval(basis: &FourierBasis, x: &[f64], out: &mut [f64]) {
    let u: Vec<f64> = x
        .iter()
        .zip(basis.bounds())
        .map(|(&xi, &b)| unit(xi, b))
        .collect();
    let per = basis.order() as usize + 1;
    match basis.spec().kind {
        FourierKind::Full => {
            // Odometer over c ∈ {0..n}^m, last variable fastest.
            let mut c = vec![0usize; u.len()];
            for o in out.iter_mut() {
                let dot: f64 = c.iter().zip(&u).map(|(&k, &uj)| k as f64 * uj).sum();
                *o = (PI * dot).cos();
                for cj in c.iter_mut().rev() {
                    *cj += 1;
                    if *cj < per {
                        break;
                    }
                    *cj = 0;
                }
            }
        }
        FourierKind::Independent => {
            for (i, o) in out.iter_mut().enumerate() {
                let (j, k) = (i / per, i % per);
                *o = (PI * k as f64 * u[j]).cos();
            }
        }
    }
}
