//! `skillbus skills …`: the skill library from any host, over the bus: list, show, trees,
//! applicability at a state, retire, environments, store statistics, export and import.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_library::export::Export;
use skillbus_library::params::{Filter, parse_state};
use skillbus_library::render::{self, listing};
use skillbus_library::service::LibraryClient;

use super::BusArgs;

/// `skillbus skills`: the options every subcommand takes, and the subcommand.
#[derive(Debug, Args)]
pub struct SkillsArgs {
    #[command(flatten)]
    pub common: Common,
    #[command(subcommand)]
    pub command: SkillsCommand,
}

#[derive(Debug, Subcommand)]
pub enum SkillsCommand {
    /// List skills (latest versions), filtered.
    Ls(LsArgs),
    /// Show one skill (latest version, or --version N).
    #[command(disable_version_flag = true)]
    Show(ShowArgs),
    /// Show the skill tree under ROOT, or every tree of --env (or of every env).
    Tree(TreeArgs),
    /// The skills whose initiation set contains a state, best first.
    Applicable(ApplicableArgs),
    /// Retire a skill (it leaves listings and applicability; its history is kept).
    Retire(RetireArgs),
    /// The environments the library knows.
    Envs(JsonArgs),
    /// What each store holds and has refused.
    Stats(JsonArgs),
    /// Write every version of every skill (and the environments) to a JSON file.
    Export(ExportArgs),
    /// Store every version of a JSON export (already stored versions are skipped).
    Import(ImportArgs),
}

/// Options every `skills` subcommand takes.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// Seconds to wait for the stores' answers.
    #[arg(long, default_value_t = 5.0, global = true)]
    pub timeout: f64,
}

#[derive(Debug, Args)]
pub struct LsArgs {
    /// Only skills of this env.
    #[arg(long)]
    pub env: Option<String>,
    /// Only skills over this abstraction.
    #[arg(long)]
    pub abstraction: Option<String>,
    /// Only skills with this tag.
    #[arg(long)]
    pub tag: Option<String>,
    /// Only the children of this skill.
    #[arg(long)]
    pub parent: Option<String>,
    /// Include retired skills.
    #[arg(long)]
    pub retired: bool,
    /// At most this many (default: all).
    #[arg(long)]
    pub limit: Option<usize>,
    /// One JSON object per line (no weights).
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Skill id.
    pub id: String,
    /// The version to show (default: the latest).
    #[arg(long)]
    pub version: Option<u32>,
    /// The whole stored record as JSON (with weights).
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct TreeArgs {
    /// The root skill (default: every tree of --env, or of every env).
    pub root: Option<String>,
    /// Every tree of this env.
    #[arg(long)]
    pub env: Option<String>,
    /// One JSON object per line, parents first.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ApplicableArgs {
    /// The environment the state belongs to.
    #[arg(long)]
    pub env: String,
    /// The state, comma-separated (e.g. 0.2,0.9,0,0).
    #[arg(long, allow_hyphen_values = true)]
    pub state: String,
    /// Only skills over this abstraction.
    #[arg(long)]
    pub abstraction: Option<String>,
    /// Only skills with this tag.
    #[arg(long)]
    pub tag: Option<String>,
    /// At most this many, best first.
    #[arg(long, default_value_t = 20)]
    pub limit: usize,
    /// One JSON object per line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct RetireArgs {
    /// Skill id.
    pub id: String,
}

#[derive(Debug, Args)]
pub struct JsonArgs {
    /// One JSON object per line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The JSON file to write.
    pub file: PathBuf,
    /// Only the skills of this env.
    #[arg(long)]
    pub env: Option<String>,
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// A JSON file written by `skills export`.
    pub file: PathBuf,
}

pub fn run(bus_args: &BusArgs, args: SkillsArgs) -> Result<ExitCode> {
    let timeout = Duration::from_secs_f64(args.common.timeout);
    let bus = bus_args.open()?;
    // A fresh session learns the other peers by gossip: let that finish before asking.
    bus.settle(timeout.min(Duration::from_secs(2)));
    let client = LibraryClient::new(&bus, timeout);
    let ok = |done: Result<()>| done.map(|()| ExitCode::SUCCESS);
    let code = match args.command {
        SkillsCommand::Ls(a) => ok(ls(&client, a)),
        SkillsCommand::Show(a) => ok(show(&client, a)),
        SkillsCommand::Tree(a) => ok(tree(&client, a)),
        SkillsCommand::Applicable(a) => ok(applicable(&client, a)),
        SkillsCommand::Retire(a) => ok(retire(&client, a)),
        SkillsCommand::Envs(a) => ok(envs(&client, a)),
        SkillsCommand::Stats(a) => ok(stats(&client, a)),
        SkillsCommand::Export(a) => ok(export(&client, a)),
        SkillsCommand::Import(a) => import(&client, a),
    };
    bus.close()?;
    code
}

fn ls(client: &LibraryClient, a: LsArgs) -> Result<()> {
    let filter = Filter {
        env: a.env,
        abstraction: a.abstraction,
        tag: a.tag,
        parent: a.parent,
        retired: a.retired,
        versions: false,
    };
    let skills = client.list_sorted(&filter, a.limit)?;
    print!("{}", listing::skills(&skills, a.json));
    Ok(())
}

fn show(client: &LibraryClient, a: ShowArgs) -> Result<()> {
    let r = client
        .get(&a.id, a.version)
        .with_context(|| format!("looking up skill {}", a.id))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", render::show(&r, &client.stored_versions(&a.id)));
    }
    Ok(())
}

fn tree(client: &LibraryClient, a: TreeArgs) -> Result<()> {
    let skills = client.trees(a.root.as_deref(), a.env.as_deref())?;
    print!("{}", listing::trees(&skills, a.json));
    Ok(())
}

fn applicable(client: &LibraryClient, a: ApplicableArgs) -> Result<()> {
    let state = parse_state(&a.state).map_err(anyhow::Error::msg)?;
    let filter = Filter {
        abstraction: a.abstraction,
        tag: a.tag,
        ..Filter::default()
    };
    let list = client
        .applicable(&a.env, &state, &filter, a.limit)
        .with_context(|| format!("asking for skills of {} applicable at {}", a.env, a.state))?;
    print!("{}", listing::applicable(&list, a.json));
    if !a.json {
        eprintln!("{}", listing::applicable_note(&list));
    }
    Ok(())
}

fn retire(client: &LibraryClient, a: RetireArgs) -> Result<()> {
    let ack = client
        .retire(&a.id)
        .with_context(|| format!("retiring {}", a.id))?;
    println!("{}", listing::retired(&ack));
    Ok(())
}

fn envs(client: &LibraryClient, a: JsonArgs) -> Result<()> {
    print!("{}", listing::envs(&client.envs()?.envs, a.json)?);
    Ok(())
}

fn stats(client: &LibraryClient, a: JsonArgs) -> Result<()> {
    print!("{}", listing::stats(&client.stats()?, a.json)?);
    Ok(())
}

fn export(client: &LibraryClient, a: ExportArgs) -> Result<()> {
    let exported = client.export(a.env.as_deref())?;
    let file = &a.file;
    std::fs::write(file, exported.doc.to_json()?)
        .with_context(|| format!("writing {}", file.display()))?;
    println!("{}", exported.line(file));
    Ok(())
}

/// Exit code 1 when a version was refused.
fn import(client: &LibraryClient, a: ImportArgs) -> Result<ExitCode> {
    let file = &a.file;
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let doc = Export::from_json(&text).with_context(|| format!("reading {}", file.display()))?;
    let done = client.import(&doc)?;
    for r in &done.refused {
        eprintln!("{r}");
    }
    println!("{}", done.line(file));
    Ok(if done.refused.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_command_line_is_consistent() {
        use clap::CommandFactory;
        crate::cmd::Cli::command().debug_assert();
    }
}
