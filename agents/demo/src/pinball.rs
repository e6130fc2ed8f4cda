//! Pinball demonstrations (seed §5.3): the cross-entropy planner on the simulator, with the
//! table's shortest-path distance to the goal as the value where a rollout stops short of it.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_sim::pinball::{Pinball, PinballConfig, PinballOptions, Rules};
use skillbus_wire::Env;
use skillbus_wire::msg::{Action, Trajectory};

use crate::distance::DistanceField;
use crate::error::DemoError;
use crate::planner::{Planner, PlannerConfig};
use crate::table::free_space;

/// Who made the trajectories (their `source`).
pub const SOURCE: &str = "skillbus-demo/cem";

/// The demonstrator's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemoConfig {
    /// The planner.
    pub planner: PlannerConfig,
    /// Step budget of a demonstration (the episode's step cap).
    pub max_steps: u64,
    /// Cells per side of the distance field.
    pub grid: usize,
    /// Cost charged per unit of shortest-path distance left at the end of a rollout.
    /// Default: a thrust (5) per ball radius, the distance a step covers at full speed.
    pub cost_per_unit: Option<f64>,
}

impl Default for DemoConfig {
    fn default() -> Self {
        DemoConfig {
            planner: PlannerConfig::default(),
            max_steps: 2_000,
            grid: 200,
            cost_per_unit: None,
        }
    }
}

/// One demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// Index of the start point it began at.
    pub start: usize,
    /// Its number among the demonstrations from that start.
    pub index: usize,
    /// The episode.
    pub trajectory: Trajectory,
}

impl Demonstration {
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.trajectory.actions.len()
    }

    /// Sum of the rewards.
    pub fn total_return(&self) -> f64 {
        self.trajectory.rewards.iter().sum()
    }

    /// Whether it reached the goal.
    pub fn reached_goal(&self) -> bool {
        self.trajectory.terminal
    }
}

/// Produces solution trajectories on one Pinball table.
#[derive(Debug, Clone)]
pub struct PinballDemonstrator {
    table: PinballConfig,
    rules: Rules,
    config: DemoConfig,
    field: DistanceField,
    cost_per_unit: f64,
    /// Value of a state the field cannot reach (a little worse than the worst reachable one).
    floor: f64,
}

impl PinballDemonstrator {
    /// A demonstrator for `table` under `rules`; computes the distance field once.
    ///
    /// # Errors
    /// [`DemoError::Config`] for settings out of range, [`DemoError::NoPath`] when a start point
    /// is not joined to the goal through the free space.
    pub fn new(
        table: PinballConfig,
        rules: Rules,
        config: DemoConfig,
    ) -> Result<PinballDemonstrator, DemoError> {
        Planner::new(config.planner, 5)?;
        if config.grid < 2 || config.max_steps == 0 {
            return Err(DemoError::Config(
                "grid must be at least 2 and max_steps at least 1".to_owned(),
            ));
        }
        let cost_per_unit = config.cost_per_unit.unwrap_or(5.0 / table.ball_radius());
        if !(cost_per_unit.is_finite() && cost_per_unit >= 0.0) {
            return Err(DemoError::Config(
                "cost_per_unit must be finite and ≥ 0".to_owned(),
            ));
        }
        let [tx, ty] = table.target();
        let tr = table.target_radius();
        let field = DistanceField::new(config.grid, free_space(&table), |x, y| {
            (x - tx).hypot(y - ty) < tr
        });
        for (start, &[x, y]) in table.starts().iter().enumerate() {
            if !field.distance(x, y).is_finite() {
                return Err(DemoError::NoPath { start, x, y });
            }
        }
        let floor = -cost_per_unit * (field.max_finite() + 1.0);
        Ok(PinballDemonstrator {
            table,
            rules,
            config,
            field,
            cost_per_unit,
            floor,
        })
    }

    /// The table.
    pub fn table(&self) -> &PinballConfig {
        &self.table
    }

    /// The distance field.
    pub fn field(&self) -> &DistanceField {
        &self.field
    }

    /// The settings.
    pub fn config(&self) -> &DemoConfig {
        &self.config
    }

    /// The rollout value of a state `[x, y, ẋ, ẏ]`: minus the cost of the distance left.
    pub fn value(&self, state: &[f64]) -> f64 {
        let (x, y) = (
            state.first().copied().unwrap_or(f64::NAN),
            state.get(1).copied().unwrap_or(f64::NAN),
        );
        let d = self.field.distance(x, y);
        if d.is_finite() {
            -self.cost_per_unit * d
        } else {
            self.floor
        }
    }

    /// Demonstration `index` from start point `start`, a function of (`seed`, `start`,
    /// `index`) alone.
    ///
    /// # Errors
    /// [`DemoError::Config`] for a start index the table does not have; the environment's
    /// errors.
    pub fn demonstrate(
        &self,
        start: usize,
        index: usize,
        seed: u64,
    ) -> Result<Demonstration, DemoError> {
        let Some(&[x, y]) = self.table.starts().get(start) else {
            return Err(DemoError::Config(format!(
                "the table has {} start points, not {}",
                self.table.starts().len(),
                start + 1
            )));
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(((start as u64) << 32) | index as u64);
        let mut env = Pinball::new(
            self.table.clone(),
            PinballOptions {
                rules: self.rules,
                seed,
                max_steps: Some(self.config.max_steps),
            },
        );
        env.reset_to([x, y, 0.0, 0.0]);
        let mut planner = Planner::for_env(self.config.planner, &env)?;
        let value = |s: &[f64]| self.value(s);
        let mut steps = Vec::new();
        'episode: loop {
            for a in planner.next_actions(&mut env, value, &mut rng)? {
                let tr = env.step(&Action::Discrete(a))?;
                let done = tr.done();
                steps.push(tr);
                if done {
                    break 'episode;
                }
            }
        }
        let trajectory = Trajectory::from_transitions(
            format!("demo-s{start}-{index}"),
            SOURCE.to_owned(),
            env.spec().kind.clone(),
            &steps,
        );
        Ok(Demonstration {
            start,
            index,
            trajectory,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn value_falls_with_the_path_distance() {
        let table = PinballConfig::builtin("hard-two").unwrap();
        let d =
            PinballDemonstrator::new(table.clone(), Rules::Java, DemoConfig::default()).unwrap();
        let [tx, ty] = table.target();
        assert!(d.value(&[tx, ty, 0.0, 0.0]) > -1e-9);
        let [sx, sy] = table.starts()[0];
        let v = d.value(&[sx, sy, 0.0, 0.0]);
        // Further than the straight line, which is blocked.
        assert!(v < -d.cost_per_unit * (sx - tx).hypot(sy - ty), "{v}");
        assert_eq!(d.value(&[0.5, 0.5]), d.value(&[0.5, 0.5, 1.0, 1.0]));
        assert!(d.value(&[f64::NAN, 0.5]) == d.floor);
    }

    #[test]
    fn field_on_a_one_wall_table_is_the_way_round_the_wall() {
        // A wall x ∈ [0.45, 0.55], y ∈ [0, 0.7] between the start and the goal.
        let table = PinballConfig::parse(
            "ball 0.02\ntarget 0.9 0.1 0.05\nstart 0.1 0.1\n\
             polygon 0.45 0.0 0.55 0.0 0.55 0.7 0.45 0.7\n",
            "one-wall",
        )
        .unwrap();
        let d = PinballDemonstrator::new(table, Rules::Java, DemoConfig::default()).unwrap();
        let len = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let (s, g, r, big_r) = ([0.1, 0.1], [0.9, 0.1], 0.02, 0.05);
        // Through the corners themselves (shorter than any path that clears them by r) …
        let lower = len(s, [0.45, 0.7]) + 0.1 + len([0.55, 0.7], g) - big_r;
        // … and through points r beyond them diagonally (a path that clears the wall).
        let upper =
            len(s, [0.45 - r, 0.7 + r]) + 0.1 + 2.0 * r + len([0.55 + r, 0.7 + r], g) - big_r;
        let got = d.field().distance(s[0], s[1]);
        // The 8-connected metric is at most 1/cos(22.5°) ≈ 1.082 times the Euclidean one.
        assert!(
            got > lower && got < 1.083 * upper,
            "{lower} < {got} < {upper}"
        );
        assert!(got > 1.8 * len(s, g));
    }

    #[test]
    fn rejects_bad_settings_and_walled_in_starts() {
        let table = PinballConfig::builtin("hard-two").unwrap();
        let bad = DemoConfig {
            grid: 1,
            ..DemoConfig::default()
        };
        assert!(matches!(
            PinballDemonstrator::new(table.clone(), Rules::Java, bad),
            Err(DemoError::Config(_))
        ));
        let walled = PinballConfig::parse(
            "ball 0.02\ntarget 0.9 0.9 0.04\nstart 0.1 0.1\n\
             polygon 0.0 0.2 0.2 0.2 0.2 0.22 0.0 0.22\n\
             polygon 0.2 0.0 0.22 0.0 0.22 0.22 0.2 0.22\n",
            "walled",
        )
        .unwrap();
        assert!(matches!(
            PinballDemonstrator::new(walled, Rules::Java, DemoConfig::default()),
            Err(DemoError::NoPath { start: 0, .. })
        ));
        let d = PinballDemonstrator::new(table, Rules::Java, DemoConfig::default()).unwrap();
        assert!(matches!(d.demonstrate(2, 0, 1), Err(DemoError::Config(_))));
    }
}
