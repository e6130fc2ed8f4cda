//! The innate controllers as one type: what the planner sequences and the agent runs to
//! completion, each with its name and motor modality.

use crate::endpoint::{EndpointTarget, MoveEndpoint};
use crate::navigate::{Navigate, align_point};
use crate::orient::Orient;
use crate::replay::Replay;
use crate::scan::Scan;
use crate::status::{Failure, Modality, Status};
use crate::view::RobotView;

/// One innate controller, started and stepped until it is done or fails.
#[derive(Debug, Clone, PartialEq)]
pub enum Innate {
    Scan(Scan),
    /// Turns towards where navigating to the named feature starts.
    Orient {
        feature: String,
        inner: Option<Orient>,
    },
    Navigate(Navigate),
    Endpoint(MoveEndpoint),
    /// An acquired skill's policy.
    Replay(Replay),
}

impl Innate {
    pub fn scan() -> Innate {
        Innate::Scan(Scan::new())
    }

    pub fn orient(feature: impl Into<String>) -> Innate {
        Innate::Orient {
            feature: feature.into(),
            inner: None,
        }
    }

    pub fn navigate(feature: impl Into<String>) -> Innate {
        Innate::Navigate(Navigate::new(feature))
    }

    pub fn endpoint(target: EndpointTarget, feature: Option<&str>) -> Innate {
        Innate::Endpoint(MoveEndpoint::new(target, feature.map(str::to_owned)))
    }

    /// A name such as `navigate(button)` or `endpoint(extended, button)`.
    pub fn name(&self) -> String {
        match self {
            Innate::Scan(_) => "scan".to_owned(),
            Innate::Orient { feature, .. } => format!("orient({feature})"),
            Innate::Navigate(n) => format!("navigate({})", n.target),
            Innate::Replay(r) => format!("skill({})", r.name()),
            Innate::Endpoint(e) => match &e.feature {
                Some(f) => format!("endpoint({}, {f})", e.target.name()),
                None => format!("endpoint({})", e.target.name()),
            },
        }
    }

    pub fn modality(&self) -> Modality {
        match self {
            Innate::Scan(_) => Modality::Scan,
            Innate::Orient { .. } => Modality::Orient,
            Innate::Navigate(_) => Modality::Wheels,
            Innate::Endpoint(_) | Innate::Replay(_) => Modality::Endpoint,
        }
    }

    /// One control step of `dt` seconds.
    pub fn step(&mut self, view: &RobotView, state: &[f64], dt: f64) -> Status {
        match self {
            Innate::Scan(s) => s.step(view, state),
            Innate::Orient { feature, inner } => {
                if inner.is_none() {
                    let Some(f) = view.feature(feature) else {
                        return Status::Failed(Failure::UnknownFeature(feature.clone()));
                    };
                    *inner = Some(Orient {
                        toward: align_point(f, view.pose(state).position),
                    });
                }
                match inner {
                    Some(o) => o.step(view, state),
                    None => Status::Done,
                }
            }
            Innate::Navigate(n) => n.step(view, state, dt),
            Innate::Endpoint(e) => e.step(view, state, dt),
            Innate::Replay(r) => r.step(view, state, dt),
        }
    }
}
