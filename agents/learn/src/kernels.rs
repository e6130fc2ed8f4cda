//! Dense f64 kernels of the hot path (dot product, axpy), written with independent accumulators
//! so they vectorise; the Sarsa bench measures its step against these as the arithmetic floor.

/// `Σ a_i b_i` over the common length, with 8 independent partial sums.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let mut acc = [0.0f64; 8];
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail
}

/// Four dot products sharing one vector, `[w0·x, w1·x, w2·x, w3·x]` over `x.len()` (every
/// `w` at least as long): `x` is loaded once for all four.
#[inline]
pub fn dot4(w: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
    let n = x.len();
    let w = [&w[0][..n], &w[1][..n], &w[2][..n], &w[3][..n]];
    let mut acc = [[0.0f64; 4]; 4];
    let split = n - n % 4;
    for base in (0..split).step_by(4) {
        let xc = &x[base..base + 4];
        for (a, wa) in acc.iter_mut().zip(&w) {
            let wc = &wa[base..base + 4];
            for k in 0..4 {
                a[k] += wc[k] * xc[k];
            }
        }
    }
    let mut out = [0.0; 4];
    for (o, (a, wa)) in out.iter_mut().zip(acc.iter().zip(&w)) {
        let mut tail = 0.0;
        for i in split..n {
            tail += wa[i] * x[i];
        }
        *o = (a[0] + a[1]) + (a[2] + a[3]) + tail;
    }
    out
}

/// `y += a x` over the common length.
#[inline]
pub fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_and_axpy_by_hand() {
        let a: Vec<f64> = (1..=11).map(f64::from).collect();
        let b = vec![2.0; 11];
        assert_eq!(dot(&a, &b), 132.0);
        let mut y = vec![1.0; 11];
        axpy(0.5, &a, &mut y);
        assert_eq!(y[0], 1.5);
        assert_eq!(y[10], 6.5);
        let ws: Vec<Vec<f64>> = (0..4)
            .map(|k| a.iter().map(|v| v * f64::from(k)).collect())
            .collect();
        let d = dot4([&ws[0], &ws[1], &ws[2], &ws[3]], &b);
        assert_eq!(d, [0.0, 132.0, 264.0, 396.0]);
    }
}
