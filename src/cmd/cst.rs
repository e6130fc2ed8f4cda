//! `skillbus cst segment FILE…`: the flags of CST in process on trajectories read from files
//! (`skillbus_experiments::segment`), the tree printed and its skills written (CBOR and JSON).
//!
//! Trajectory files: `*.cbor` holds one `Trajectory` as `skillbus_wire::codec` writes it;
//! `*.mcap` is a recording (`skillbus_record::experience`); anything else is CSV in the
//! format of `skillbus_experiments::trajectory_csv`.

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
    #[command(after_long_help = files::SEGMENT_FORMATS)]
    Segment(SegmentArgs),
}

#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// Trajectory files: CSV, CBOR `Trajectory` (formats below) or an MCAP recording (its
    /// trajectories and its transitions' whole episodes).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The models are the abstractions of this env's spec (a recording's, or asked on
    /// `sim/{env}/spec`); of a recording, only this env's trajectories are used.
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
    let mut specs = std::collections::BTreeMap::new();
    for f in &a.files {
        if f.extension().is_none_or(|e| e != "mcap") {
            trajectories.extend(files::read_trajectory_file(f)?);
            continue;
        }
        let mut x = skillbus_record::experience(std::slice::from_ref(f))?;
        x.trajectories.append(&mut x.episodes);
        if let Some(env) = &a.env {
            x.trajectories.retain(|t| t.env == *env);
        }
        println!(
            "{}: {} trajectories ({} partial episodes and {} repeats left out)",
            f.display(),
            x.trajectories.len(),
            x.partial,
            x.duplicates
        );
        trajectories.append(&mut x.trajectories);
        specs.append(&mut x.specs);
    }
    if trajectories.is_empty() {
        bail!("no trajectories in {:?}", a.files);
    }
    let params = files::read_segment_params(a.params.as_deref())?;
    // The bus is only needed to ask an env's spec.
    let (abstractions, shape, env) = match (&a.env, &a.library) {
        (Some(env), None) => {
            let spec: EnvSpec = match specs.remove(env) {
                Some(spec) => spec,
                None => {
                    let bus = bus_args.open()?;
                    let name = Name::new("env", env.as_str())?;
                    let spec = bus
                        .get(&bus.keys().sim_spec(&name), Duration::from_secs(5))
                        .with_context(|| format!("asking sim/{env}/spec"))?;
                    bus.close()?;
                    spec
                }
            };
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
