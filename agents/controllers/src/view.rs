//! The robot as the controllers read it: where each variable sits in the state vector, the
//! room's features from the spec's geometry, and the action limits; built once from an
//! [`EnvSpec`] and then applied to each state.

use nalgebra::{Vector2, Vector3};
use skillbus_wire::msg::{ActionSpace, EnvSpec};

/// Why a spec is not a Red Room robot's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewError {
    #[error("the spec has no variable `{0}`")]
    MissingVariable(String),
    #[error("the spec has no geometry with features")]
    NoFeatures,
    #[error("the spec's actions are not the robot's five continuous components")]
    Actions,
}

/// A feature of the room with the index of its `visible` variable.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureView {
    pub name: String,
    pub kind: String,
    pub position: Vector2<f64>,
    /// Unit normal pointing into the room.
    pub normal: Vector2<f64>,
    pub height: f64,
    visible: usize,
}

impl FeatureView {
    /// Unit vector along the wall (the normal turned a quarter anticlockwise).
    pub fn tangent(&self) -> Vector2<f64> {
        Vector2::new(-self.normal.y, self.normal.x)
    }

    /// Whether it is in sight in `state`.
    pub fn visible(&self, state: &[f64]) -> bool {
        state.get(self.visible).is_some_and(|v| *v > 0.5)
    }
}

/// Where the robot's variables are, its features and its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotView {
    x: usize,
    y: usize,
    heading: usize,
    endpoint: usize,
    pub features: Vec<FeatureView>,
    bits: Vec<(String, usize)>,
    /// Largest wheel speed, m/s.
    pub wheel_speed: f64,
    /// Largest endpoint speed per axis, m/s.
    pub endpoint_speed: f64,
}

/// The robot's pose in a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: Vector2<f64>,
    pub heading: f64,
}

impl Pose {
    pub fn forward(&self) -> Vector2<f64> {
        Vector2::new(libm::cos(self.heading), libm::sin(self.heading))
    }

    /// A room point in the torso's frame (x forward, y left).
    pub fn to_local(&self, p: Vector2<f64>) -> Vector2<f64> {
        let f = self.forward();
        let d = p - self.position;
        Vector2::new(d.dot(&f), f.x * d.y - f.y * d.x)
    }
}

impl RobotView {
    /// The object types of the room's features, each once, in feature order.
    pub fn kinds(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for f in &self.features {
            if !out.contains(&f.kind) {
                out.push(f.kind.clone());
            }
        }
        out
    }

    /// Reads the layout off a Red Room spec.
    ///
    /// # Errors
    /// A variable the controllers need is missing, the geometry has no features, or the
    /// actions are not five continuous components.
    pub fn from_spec(spec: &EnvSpec) -> Result<RobotView, ViewError> {
        let index = |name: &str| {
            spec.variables
                .iter()
                .position(|v| v.name == name)
                .ok_or_else(|| ViewError::MissingVariable(name.to_owned()))
        };
        let geometry = spec.geometry.as_ref().ok_or(ViewError::NoFeatures)?;
        if geometry.features.is_empty() {
            return Err(ViewError::NoFeatures);
        }
        let features = geometry
            .features
            .iter()
            .map(|f| {
                Ok(FeatureView {
                    name: f.name.clone(),
                    kind: f.kind.clone(),
                    position: Vector2::new(f.position[0], f.position[1]),
                    normal: Vector2::new(f.normal[0], f.normal[1]),
                    height: f.height,
                    visible: index(&format!("{}.visible", f.name))?,
                })
            })
            .collect::<Result<Vec<_>, ViewError>>()?;
        let bits = spec
            .variables
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.name.strip_prefix("bit.").map(|b| (b.to_owned(), i)))
            .collect();
        let ActionSpace::Continuous { dims } = &spec.actions else {
            return Err(ViewError::Actions);
        };
        if dims.len() != 5 {
            return Err(ViewError::Actions);
        }
        Ok(RobotView {
            x: index("x")?,
            y: index("y")?,
            heading: index("heading")?,
            endpoint: index("endpoint.x")?,
            features,
            bits,
            wheel_speed: dims[0].high,
            endpoint_speed: dims[2].high,
        })
    }

    pub fn pose(&self, state: &[f64]) -> Pose {
        Pose {
            position: Vector2::new(state[self.x], state[self.y]),
            heading: state[self.heading],
        }
    }

    /// The endpoint in the torso's frame (forward, left, up).
    pub fn endpoint(&self, state: &[f64]) -> Vector3<f64> {
        Vector3::new(
            state[self.endpoint],
            state[self.endpoint + 1],
            state[self.endpoint + 2],
        )
    }

    /// A feature by name.
    pub fn feature(&self, name: &str) -> Option<&FeatureView> {
        self.features.iter().find(|f| f.name == name)
    }

    /// The value of bit `name` (an object, or `{door}.open`).
    pub fn bit(&self, state: &[f64], name: &str) -> Option<bool> {
        self.bits
            .iter()
            .find(|(b, _)| b == name)
            .map(|(_, i)| state[*i] > 0.5)
    }

    /// The room's bits in order, as 0/1 flags.
    pub fn bits(&self, state: &[f64]) -> Vec<bool> {
        self.bits.iter().map(|(_, i)| state[*i] > 0.5).collect()
    }

    /// Names of the bits in order.
    pub fn bit_names(&self) -> Vec<&str> {
        self.bits.iter().map(|(b, _)| b.as_str()).collect()
    }
}
