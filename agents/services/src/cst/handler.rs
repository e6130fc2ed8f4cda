//! Answering one segmentation: resolve the model library (inline, or the env's spec fetched
//! from `sim/{env}/spec`) and the environment's shape, segment and merge every trajectory,
//! make the skills. Every refusal is a message naming the problem.

use std::time::{Duration, SystemTime, UNIX_EPOCH};

use skillbus_bus::Bus;
use skillbus_bus::keys::Name;
use skillbus_bus::msg::{
    Abstraction, EnvSpec, ModelLibrary, SegmentParams, SegmentReply, SegmentRequest, Trajectory,
};

use skillbus_cst::pipeline::{EnvShape, TreeBuilder, prepare};
use skillbus_cst::skills::SkillsConfig;

/// Milliseconds since the Unix epoch (0 if the clock is before it).
pub fn unix_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_millis()).unwrap_or(u64::MAX))
}

/// A resolved setup: the builder (no trajectories yet) and the skills' configuration.
#[derive(Debug, Clone)]
pub struct SegmentSetup {
    pub builder: TreeBuilder,
    pub skills: SkillsConfig,
}

/// Resolves libraries and answers requests as service `name`.
#[derive(Debug, Clone)]
pub struct Handler {
    name: String,
    bus: Bus,
    spec_timeout: Duration,
    answered: u64,
}

impl Handler {
    pub fn new(name: String, bus: Bus, spec_timeout: Duration) -> Handler {
        Handler {
            name,
            bus,
            spec_timeout,
            answered: 0,
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The spec `env` serves on `sim/{env}/spec`.
    ///
    /// # Errors
    /// A bad env name, or no (or a failing) simulator.
    pub fn env_spec(&self, env: &str) -> Result<EnvSpec, String> {
        let name = Name::new("env", env).map_err(|e| e.to_string())?;
        self.bus
            .get_waiting::<EnvSpec>(
                &self.bus.keys().sim_spec(&name),
                self.spec_timeout,
                self.spec_timeout,
            )
            .map_err(|e| format!("library of env {env}: sim/{env}/spec: {e}"))
    }

    /// The builder and skills configuration for `library` (or the env's spec's abstractions)
    /// over environment `env`; without a spec the environment's shape comes from `sample`.
    ///
    /// # Errors
    /// A bad env name or id prefix, an unreachable or empty library, bad parameters.
    pub fn setup(
        &self,
        env: &str,
        library: &ModelLibrary,
        params: &SegmentParams,
        sample: &[Trajectory],
        id_prefix: &str,
    ) -> Result<SegmentSetup, String> {
        let (abstractions, shape): (Vec<Abstraction>, EnvShape) = match library {
            ModelLibrary::Inline(list) => (
                list.clone(),
                EnvShape::infer(sample).map_err(|e| e.to_string())?,
            ),
            ModelLibrary::Env(e) => {
                if e != env {
                    return Err(format!(
                        "the library names env {e}, the request is for env {env}"
                    ));
                }
                let spec = self.env_spec(e)?;
                if spec.abstractions.is_empty() {
                    return Err(format!("env {e} offers no abstractions"));
                }
                (spec.abstractions.clone(), EnvShape::from_spec(&spec))
            }
        };
        let (builder, skills) = prepare(env, &abstractions, shape, params, id_prefix, &self.name)
            .map_err(|e| e.to_string())?;
        Ok(SegmentSetup { builder, skills })
    }

    /// Answers one request.
    ///
    /// # Errors
    /// Why the request was refused (names the trajectory or parameter).
    pub fn handle(&mut self, req: &SegmentRequest) -> Result<SegmentReply, String> {
        if req.trajectories.is_empty() {
            return Err("a segment request needs at least one trajectory".to_owned());
        }
        let prefix = match &req.id_prefix {
            Some(p) => p.clone(),
            None => format!("{}-{}-{}", self.name, unix_ms(), self.answered),
        };
        let SegmentSetup {
            mut builder,
            mut skills,
        } = self.setup(
            &req.env,
            &req.library,
            &req.params,
            &req.trajectories,
            &prefix,
        )?;
        for t in &req.trajectories {
            builder
                .add(t.clone())
                .map_err(|e| format!("trajectory {}: {e}", t.id))?;
        }
        skills.created_ms = unix_ms();
        let reply = builder
            .reply(&self.name, &skills)
            .map_err(|e| e.to_string())?;
        self.answered += 1;
        Ok(reply)
    }
}
