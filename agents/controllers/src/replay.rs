//! Replaying an acquired skill's fitted policy: a linear spline of endpoint positions in the
//! frame of a feature (the `endpoint-{f}` abstraction's variables), tracked knot by knot.

use crate::endpoint::MoveEndpoint;
use crate::status::Status;
use crate::view::RobotView;

/// How near an intermediate knot the endpoint must come before heading for the next, m.
pub const PASS: f64 = 0.02;
/// How near the end it must come to finish, m.
pub const FINISH: f64 = 0.01;
/// How far the replay carries on past the last knot along the last piece, m: a demonstration
/// ends at the moment its effect happens (a press ends the episode), so the demonstrated path
/// stops at the edge of the effect, and replaying only up to it may fall just short.
pub const OVERSHOOT: f64 = 0.03;

/// Replays a skill on a feature: moves the endpoint at full speed through each knot in turn,
/// from wherever it starts to the first (where the demonstration's segment began, relative to
/// the feature), along the path and [`OVERSHOOT`] past its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    name: String,
    feature: String,
    knots: Vec<[f64; 3]>,
    next: usize,
    inner: Option<MoveEndpoint>,
}

impl Replay {
    pub fn new(name: &str, feature: &str, mut knots: Vec<[f64; 3]>) -> Replay {
        if let [.., a, b] = knots.as_slice() {
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            if len > 1e-9 {
                let k = OVERSHOOT / len;
                knots.push([b[0] + d[0] * k, b[1] + d[1] * k, b[2] + d[2] * k]);
            }
        }
        Replay {
            name: name.to_owned(),
            feature: feature.to_owned(),
            next: 0,
            knots,
            inner: None,
        }
    }

    /// The skill's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn step(&mut self, view: &RobotView, state: &[f64], dt: f64) -> Status {
        loop {
            let Some(knot) = self.knots.get(self.next).copied() else {
                return Status::Done;
            };
            let inner = self
                .inner
                .get_or_insert_with(|| MoveEndpoint::to_offset(&self.feature, knot));
            let goal = match inner.goal(view, state) {
                Ok(g) => g,
                Err(f) => return Status::Failed(f),
            };
            let error = goal - view.endpoint(state);
            let last = self.next + 1 == self.knots.len();
            if error.norm() < if last { FINISH } else { PASS } {
                self.next += 1;
                self.inner = None;
                continue;
            }
            let v = error / error.norm() * view.endpoint_speed;
            // Rounding must not step over the per-axis limit.
            let s = view.endpoint_speed;
            let v = v.map(|c| c.clamp(-s, s));
            // A knot the endpoint cannot reach (no progress) ends the replay: done if that was
            // the end, failed otherwise.
            if let Status::Failed(f) = inner.step(view, state, dt) {
                return if last {
                    Status::Done
                } else {
                    Status::Failed(f)
                };
            }
            return Status::Running([0.0, 0.0, v.x, v.y, v.z]);
        }
    }
}
