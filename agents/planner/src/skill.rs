//! Acquired manipulation skills (seed §6.1.1): a linear spline fitted to a demonstrated
//! endpoint path in the frame of a feature, replayed by tracking its knots
//! (`skillbus_controllers::Replay`); it binds to any feature of the same kind.

/// How far the spline may stray from the demonstrated points, m (four times the sensor noise).
pub const FIT_TOLERANCE: f64 = 0.02;

/// A manipulation skill: knots of the endpoint's path in the frame of a feature of `kind`
/// (along the normal, along the wall, height: the `endpoint-{f}` abstraction's variables).
#[derive(Debug, Clone, PartialEq)]
pub struct SplineSkill {
    pub name: String,
    /// The object type it acts on.
    pub kind: String,
    pub knots: Vec<[f64; 3]>,
}

impl SplineSkill {
    /// Fits a linear spline to `points` (a demonstrated path): the fewest knots, first and
    /// last included, with every point within `tolerance` of the polyline (Douglas–Peucker).
    pub fn fit(name: &str, kind: &str, points: &[[f64; 3]], tolerance: f64) -> SplineSkill {
        let mut keep = vec![false; points.len()];
        if let Some(last) = points.len().checked_sub(1) {
            keep[0] = true;
            keep[last] = true;
            simplify(points, 0, last, tolerance, &mut keep);
        }
        SplineSkill {
            name: name.to_owned(),
            kind: kind.to_owned(),
            knots: points
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(p, _)| *p)
                .collect(),
        }
    }
}

fn distance_to_segment(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let len2 = ab.iter().map(|x| x * x).sum::<f64>();
    let s = if len2 > 0.0 {
        (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (0..3)
        .map(|i| (ap[i] - s * ab[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn simplify(points: &[[f64; 3]], i: usize, j: usize, tol: f64, keep: &mut [bool]) {
    if j <= i + 1 {
        return;
    }
    let (mut worst, mut at) = (0.0, i);
    for k in i + 1..j {
        let d = distance_to_segment(&points[k], &points[i], &points[j]);
        if d > worst {
            worst = d;
            at = k;
        }
    }
    if worst > tol {
        keep[at] = true;
        simplify(points, i, at, tol, keep);
        simplify(points, at, j, tol, keep);
    }
}
