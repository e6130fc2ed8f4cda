//! Synthetic environments and skills, deterministic from a seed, for tests, the Python
//! example's test and the library benchmark.

use skillbus_bus::msg::{
    Abstraction, ActionSpace, Classifier, ClassifierKind, EnvSpec, FourierKind, FourierSpec,
    LinearPolicy, Provenance, SkillDef, StateFeature, Termination, VarSpec,
};

/// A Pinball-like spec: state `x, y, xdot, ydot` (positions in [0, 1], velocities in
/// [-1, 1]) and five discrete actions.
pub fn pinball_spec() -> EnvSpec {
    let var = |name: &str, low: f64, high: f64| VarSpec {
        name: name.to_owned(),
        low,
        high,
    };
    EnvSpec {
        envs: 1,
        kind: "pinball".to_owned(),
        variables: vec![
            var("x", 0.0, 1.0),
            var("y", 0.0, 1.0),
            var("xdot", -1.0, 1.0),
            var("ydot", -1.0, 1.0),
        ],
        actions: ActionSpace::Discrete {
            names: ["+x", "+y", "-x", "-y", "none"]
                .iter()
                .map(|s| (*s).to_owned())
                .collect(),
        },
        abstractions: vec![],
        geometry: None,
        max_steps: None,
        dt: None,
    }
}

/// The bounds of [`pinball_spec`]'s variables.
pub fn pinball_bounds() -> Vec<(f64, f64)> {
    pinball_spec()
        .variables
        .iter()
        .map(|v| (v.low, v.high))
        .collect()
}

/// A degree-2 logistic-style classifier over `bounds` accepting the ball of `radius` around
/// `center`, both in scaled (`[0, 1]`) coordinates: `r² − Σ (x_i − c_i)² ≥ 0`.
pub fn ball_classifier(bounds: Vec<(f64, f64)>, center: &[f64], radius: f64) -> Classifier {
    let m = bounds.len();
    let mut weights = vec![0.0; 3usize.pow(m as u32)];
    weights[0] = radius * radius - center.iter().map(|c| c * c).sum::<f64>();
    for (j, &c) in center.iter().enumerate() {
        let stride = 3usize.pow((m - 1 - j) as u32);
        weights[stride] = 2.0 * c;
        weights[2 * stride] = -1.0;
    }
    Classifier {
        kind: ClassifierKind::Logistic,
        degree: 2,
        bounds,
        weights,
        max_distance: None,
        positives: vec![],
    }
}

/// A valid Pinball skill: abstraction over all four variables with a first-order full Fourier
/// basis (16 features), five actions, and an initiation ball of radius 0.5 around the centre
/// of the scaled state space.
pub fn skill(id: &str, version: u32) -> SkillDef {
    skill_at(id, version, &[0.5; 4], 0.5)
}

/// Like [`skill`], with the initiation ball at `center` (scaled coordinates) of `radius`.
pub fn skill_at(id: &str, version: u32, center: &[f64], radius: f64) -> SkillDef {
    let fourier = FourierSpec {
        order: 1,
        kind: FourierKind::Full,
    };
    let n = fourier.num_features(4).unwrap_or(16);
    let weights = (0..5)
        .map(|a| {
            (0..n)
                .map(|i| f64::from(version) * 0.01 + a as f64 * 0.1 + i as f64 * 1e-3)
                .collect()
        })
        .collect();
    SkillDef {
        id: id.to_owned(),
        name: format!("{id} skill"),
        version,
        env: "pinball".to_owned(),
        abstraction: Abstraction {
            name: "full".to_owned(),
            features: (0..4).map(StateFeature::Var).collect(),
            bounds: pinball_bounds(),
            actions: None,
            fourier,
        },
        policy: LinearPolicy { fourier, weights },
        initiation: ball_classifier(pinball_bounds(), center, radius),
        termination: Termination::Goal,
        parent: None,
        tags: vec![],
        provenance: Provenance {
            agent: "synth".to_owned(),
            trajectories: vec![],
            note: String::new(),
        },
        created_ms: 1_700_000_000_000 + u64::from(version),
        replay: None,
    }
}

/// A deterministic pseudo-random skill number `i` of a population: its initiation ball has a
/// random centre and a radius in [0.15, 0.45].
pub fn random_skill(id: &str, i: u64) -> SkillDef {
    let mut s = SplitMix(i.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03);
    let center: Vec<f64> = (0..4).map(|_| s.unit()).collect();
    let radius = 0.15 + 0.3 * s.unit();
    let mut def = skill_at(id, 1, &center, radius);
    def.tags = vec![format!("group{}", i % 10)];
    def
}

/// SplitMix64: a tiny deterministic generator (no dependency).
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ball_classifier_accepts_its_ball() {
        let c = ball_classifier(pinball_bounds(), &[0.5; 4], 0.2);
        let inside = skillbus_learn::classifier::accepts(&c, &[0.55, 0.5, 0.0, 0.0]).unwrap();
        let outside = skillbus_learn::classifier::accepts(&c, &[0.9, 0.5, 0.0, 0.0]).unwrap();
        assert!(inside && !outside);
    }
}
