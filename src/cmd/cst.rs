//! `skillbus cst segment FILE…`: the flags of CST in process on trajectories read from files
//! (`skillbus_experiments::segment`), the tree printed and its skills written (CBOR and JSON).
//!
//! Trajectory files: `*.cbor` holds one `Trajectory` as `skillbus_wire::codec` writes it;
//! anything else is CSV in the format of `skillbus_experiments::trajectory_csv`.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use skillbus_bus::Name;
use skillbus_bus::msg::EnvSpec;
use skillbus_cst::EnvShape;
use skillbus_experiments::files;
use skillbus_experiments::segment::{Segmentation, reply_lines};

use super::BusArgs;

#[derive(Debug, Subcommand)]
pub enum CstCommand {
    /// Segment trajectories from files into a skill tree, print it and write its skills.
    #[command(after_long_help = FILE_FORMATS)]
    Segment(SegmentArgs),
}

/// The trajectory and parameter file formats, shown by `skillbus cst segment --help`.
const FILE_FORMATS: &str = "\
Trajectory files:
  *.cbor  one Trajectory, as skillbus_bus::codec writes it.
  other   CSV with a header row:
          episode             rows of one episode are consecutive and form one trajectory
          t                   (optional) the step index, not a state variable
          action              a discrete action index, or
          action_0, action_1  the components of a continuous action
          reward              the reward of the step
          every other column  a state variable, in header order
          One row per state; the last row of an episode is its final state (its action and
          reward are ignored and may be empty). `skillbus demo pinball` writes this format.
  Example:
          episode,x,y,xdot,ydot,action,reward
          0,0.2,0.9,0,0,3,-5
          0,0.2,0.9,0,0.05,3,-5
          0,0.21,0.88,0,0.1,,

Parameters (--params): JSON SegmentParams; a field left out takes its default, e.g.
  {\"noise_variance\": 25.0, \"noise_scale\": 1e-4, \"expected_length\": 50}
  noise_variance, noise_scale  σ_v² and β_v of the noise prior (seed footnote 2)
  noise_prior                  \"mode\" (default: σ_v² is the prior's mode, v = β_v/σ_v²) or
                               \"literal\" (the footnote as printed; improper, over-segments)
  weight_scale                 δ of the weight prior w ~ N(0, σ²δ²I)
  The Fourier bases scale each abstraction's variables over its bounds; the cosine basis is
  flat at both ends, so give bounds a margin (about a quarter of the range) beyond the values
  a variable takes where a value function is still sloped. See docs/decisions/cst-noise-prior.md.";

#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// Trajectory files: CSV or CBOR `Trajectory` (formats below).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The models are the abstractions of this env's spec (asked on `sim/{env}/spec`).
    #[arg(long, conflicts_with = "library")]
    pub env: Option<String>,
    /// The models are the abstractions in this JSON file (a list of Abstractions).
    #[arg(long)]
    pub library: Option<PathBuf>,
    /// Env name of the skills with --library (default: the trajectories' env).
    #[arg(long)]
    pub skills_env: Option<String>,
    /// Segmenter/merge parameters (JSON SegmentParams; default: the seed's Pinball values).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Skill ids are PREFIX-nK.
    #[arg(long, default_value = "cst")]
    pub prefix: String,
    /// Write every skill as DIR/ID.cbor and DIR/ID.json, and the tree as DIR/tree.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(bus: &BusArgs, cmd: CstCommand) -> Result<()> {
    match cmd {
        CstCommand::Segment(a) => segment(bus, a),
    }
}

fn segment(bus_args: &BusArgs, a: SegmentArgs) -> Result<()> {
    let mut trajectories = Vec::new();
    for f in &a.files {
        trajectories.extend(files::read_trajectory_file(f)?);
    }
    if trajectories.is_empty() {
        bail!("no trajectories in {:?}", a.files);
    }
    let params = files::read_segment_params(a.params.as_deref())?;
    // The bus is only needed to ask an env's spec.
    let (abstractions, shape, env) = match (&a.env, &a.library) {
        (Some(env), None) => {
            let bus = bus_args.open()?;
            let name = Name::new("env", env.as_str())?;
            let spec: EnvSpec = bus
                .get(&bus.keys().sim_spec(&name), Duration::from_secs(5))
                .with_context(|| format!("asking sim/{env}/spec"))?;
            bus.close()?;
            if spec.abstractions.is_empty() {
                bail!("env {env} offers no abstractions");
            }
            let shape = EnvShape::from_spec(&spec);
            (spec.abstractions, shape, env.clone())
        }
        (None, Some(path)) => {
            let env = a
                .skills_env
                .clone()
                .unwrap_or_else(|| trajectories[0].env.clone());
            let library = files::read_abstractions(path)?;
            (library, EnvShape::infer(&trajectories)?, env)
        }
        _ => bail!("give the models: --env NAME or --library FILE"),
    };
    let reply = Segmentation {
        env,
        abstractions,
        shape,
        params,
        prefix: a.prefix,
        created_ms: skillbus_services::cst::unix_ms(),
    }
    .run(&trajectories)?;
    for line in reply_lines(&reply) {
        println!("{line}");
    }
    if let Some(dir) = &a.out {
        let n = files::write_skills(dir, &reply.tree)?;
        println!("wrote {n} skills to {}", dir.display());
    }
    Ok(())
}
