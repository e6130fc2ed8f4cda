//! `skillbus cst segment FILE…`: CST in process on trajectories read from files, the tree
//! printed and its skills written (CBOR and JSON).
//!
//! Trajectory files: `*.cbor` holds one `Trajectory` as `skillbus_wire::codec` writes it;
//! anything else is CSV in the format of `skillbus_experiments::trajectory_csv`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use skillbus_bus::Name;
use skillbus_bus::msg::{Abstraction, EnvSpec, SegmentParams, SkillDef, Trajectory};
use skillbus_cst::{EnvShape, prepare};
use skillbus_experiments::trajectory_csv;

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

/// A JSON list of abstractions.
pub fn read_library(path: &Path) -> Result<Vec<Abstraction>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a JSON list of abstractions", path.display()))
}

/// JSON SegmentParams, or the defaults.
pub fn read_params(path: Option<&Path>) -> Result<SegmentParams> {
    let Some(path) = path else {
        return Ok(SegmentParams::default());
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON SegmentParams", path.display()))
}

fn segment(bus_args: &BusArgs, a: SegmentArgs) -> Result<()> {
    let mut trajectories = Vec::new();
    for f in &a.files {
        trajectories
            .extend(read_trajectories(f).with_context(|| format!("reading {}", f.display()))?);
    }
    if trajectories.is_empty() {
        bail!("no trajectories in {:?}", a.files);
    }
    let params = read_params(a.params.as_deref())?;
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
            (read_library(path)?, EnvShape::infer(&trajectories)?, env)
        }
        _ => bail!("give the models: --env NAME or --library FILE"),
    };
    let (mut builder, mut skills) =
        prepare(&env, &abstractions, shape, &params, &a.prefix, "cst-cli")?;
    for t in &trajectories {
        builder
            .add(t.clone())
            .with_context(|| format!("segmenting trajectory {}", t.id))?;
    }
    skills.created_ms = skillbus_services::cst::unix_ms();
    let reply = builder.reply("cst-cli", &skills)?;
    for s in &reply.segments {
        let parts: Vec<String> = s
            .segments
            .iter()
            .map(|x| format!("[{}..{}) {} → {}", x.start, x.end, x.model, x.skill))
            .collect();
        println!("trajectory {}: {}", s.trajectory, parts.join(", "));
    }
    print_tree(&reply.tree.skills, None, 0);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for d in &reply.tree.skills {
            std::fs::write(
                dir.join(format!("{}.cbor", d.id)),
                skillbus_bus::codec::encode(d)?,
            )?;
            std::fs::write(
                dir.join(format!("{}.json", d.id)),
                serde_json::to_string_pretty(d)?,
            )?;
        }
        std::fs::write(
            dir.join("tree.json"),
            serde_json::to_string_pretty(&reply.tree)?,
        )?;
        println!(
            "wrote {} skills to {}",
            reply.tree.skills.len(),
            dir.display()
        );
    }
    Ok(())
}

fn print_tree(skills: &[SkillDef], parent: Option<&str>, depth: usize) {
    for d in skills.iter().filter(|d| d.parent.as_deref() == parent) {
        println!(
            "{}{} ({}) {}",
            "  ".repeat(depth),
            d.id,
            d.abstraction.name,
            d.provenance.note
        );
        print_tree(skills, Some(&d.id), depth + 1);
    }
}

fn read_trajectories(path: &Path) -> Result<Vec<Trajectory>> {
    let bytes = std::fs::read(path)?;
    if path.extension().is_some_and(|e| e == "cbor") {
        return Ok(vec![skillbus_bus::codec::decode_unchecked::<Trajectory>(
            &bytes,
        )?]);
    }
    let text = String::from_utf8(bytes).context("not UTF-8 text (CSV), nor a .cbor file")?;
    let stem = path
        .file_stem()
        .map_or_else(|| "csv".to_owned(), |s| s.to_string_lossy().into_owned());
    Ok(trajectory_csv::parse(&text, &stem)?)
}
