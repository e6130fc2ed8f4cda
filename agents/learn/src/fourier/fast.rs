//! Fast Fourier features by angle addition: one `sin_cos` per variable, then products of
//! per-variable cos/sin tables combined in the enumeration order (no `cos` per feature).

use std::f64::consts::PI;

use super::FourierBasis;
use crate::scale::unit;

/// Fills `cos_t[k] = cos(kπu)`, `sin_t[k] = sin(kπu)` for k = 0..len by the rotation
/// recurrence cos((k+1)a) = cos(ka)cos a − sin(ka)sin a, sin((k+1)a) = sin(ka)cos a + cos(ka)sin a.
#[inline]
fn tables(u: f64, cos_t: &mut [f64], sin_t: &mut [f64]) {
    let (s1, c1) = (PI * u).sin_cos();
    let (mut c, mut s) = (1.0, 0.0);
    for (ct, st) in cos_t.iter_mut().zip(sin_t.iter_mut()) {
        *ct = c;
        *st = s;
        let cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
}

/// Full basis. Scratch layout: per-variable cos tables (m·p), sin tables (m·p), then the cos
/// and sin of every prefix sum over variables 0..m−1 (p^(m−1) each), with p = n + 1.
pub(super) fn full(basis: &FourierBasis, x: &[f64], out: &mut [f64], scratch: &mut Vec<f64>) {
    let m = x.len();
    let p = basis.order() as usize + 1;
    if m == 0 || p == 1 {
        out.fill(1.0);
        return;
    }
    if m == 1 {
        independent(basis, x, out, scratch);
        return;
    }
    let prefix = out.len() / p; // p^(m-1)
    let need = 2 * m * p + 2 * prefix;
    if scratch.len() < need {
        scratch.resize(need, 0.0);
    }
    let (ct, rest) = scratch.split_at_mut(m * p);
    let (st, rest) = rest.split_at_mut(m * p);
    let (pc, rest) = rest.split_at_mut(prefix);
    let ps = &mut rest[..prefix];
    for (j, (&xj, &b)) in x.iter().zip(basis.bounds()).enumerate() {
        tables(
            unit(xj, b),
            &mut ct[j * p..(j + 1) * p],
            &mut st[j * p..(j + 1) * p],
        );
    }
    // Prefix level over variable 0, then expand in place over variables 1..m-1 (backwards, so
    // every entry is read before the expansion of a lower entry could overwrite it).
    pc[..p].copy_from_slice(&ct[..p]);
    ps[..p].copy_from_slice(&st[..p]);
    let mut filled = p;
    for j in 1..m - 1 {
        let (cj, sj) = (&ct[j * p..(j + 1) * p], &st[j * p..(j + 1) * p]);
        for q in (0..filled).rev() {
            let (cq, sq) = (pc[q], ps[q]);
            for k in 0..p {
                pc[q * p + k] = cq * cj[k] - sq * sj[k];
                ps[q * p + k] = sq * cj[k] + cq * sj[k];
            }
        }
        filled *= p;
    }
    // Last variable: only the cosine is needed.
    let (cl, sl) = (&ct[(m - 1) * p..], &st[(m - 1) * p..]);
    for ((o, &cq), &sq) in out.chunks_exact_mut(p).zip(pc.iter()).zip(ps.iter()) {
        for k in 0..p {
            o[k] = cq * cl[k] - sq * sl[k];
        }
    }
}

/// Independent basis: block j is cos(kπu_j), k = 0..n. The rotation recurrence runs for all
/// variables side by side (k outer, j inner) so the m dependency chains overlap.
pub(super) fn independent(
    basis: &FourierBasis,
    x: &[f64],
    out: &mut [f64],
    scratch: &mut Vec<f64>,
) {
    let m = x.len();
    let p = basis.order() as usize + 1;
    if scratch.len() < 4 * m {
        scratch.resize(4 * m, 0.0);
    }
    let (c1, rest) = scratch.split_at_mut(m);
    let (s1, rest) = rest.split_at_mut(m);
    let (c, rest) = rest.split_at_mut(m);
    let s = &mut rest[..m];
    for j in 0..m {
        let (sj, cj) = (PI * unit(x[j], basis.bounds()[j])).sin_cos();
        c1[j] = cj;
        s1[j] = sj;
        c[j] = 1.0;
        s[j] = 0.0;
    }
    for k in 0..p {
        for j in 0..m {
            out[j * p + k] = c[j];
            let cn = c[j] * c1[j] - s[j] * s1[j];
            s[j] = s[j] * c1[j] + c[j] * s1[j];
            c[j] = cn;
        }
    }
}
