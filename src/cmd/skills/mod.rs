//! `skillbus skills …`: the skill library from any host, over the bus: list, show, trees,
//! applicability at a state, retire, environments, store statistics, export and import.

mod render;
mod transfer;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use skillbus_library::params::{Filter, Page, parse_state};
use skillbus_library::service::LibraryClient;

use super::BusArgs;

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
    #[command(flatten)]
    pub common: Common,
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
    #[command(flatten)]
    pub common: Common,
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
    #[command(flatten)]
    pub common: Common,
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
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct RetireArgs {
    /// Skill id.
    pub id: String,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct JsonArgs {
    /// One JSON object per line.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The JSON file to write.
    pub file: PathBuf,
    /// Only the skills of this env.
    #[arg(long)]
    pub env: Option<String>,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// A JSON file written by `skills export`.
    pub file: PathBuf,
    #[command(flatten)]
    pub common: Common,
}

pub fn run(bus_args: &BusArgs, cmd: SkillsCommand) -> Result<ExitCode> {
    let timeout = Duration::from_secs_f64(match &cmd {
        SkillsCommand::Ls(a) => a.common.timeout,
        SkillsCommand::Show(a) => a.common.timeout,
        SkillsCommand::Tree(a) => a.common.timeout,
        SkillsCommand::Applicable(a) => a.common.timeout,
        SkillsCommand::Retire(a) => a.common.timeout,
        SkillsCommand::Envs(a) | SkillsCommand::Stats(a) => a.common.timeout,
        SkillsCommand::Export(a) => a.common.timeout,
        SkillsCommand::Import(a) => a.common.timeout,
    });
    let bus = bus_args.open()?;
    // A fresh session learns the other peers by gossip: let that finish before asking.
    bus.settle(timeout.min(Duration::from_secs(2)));
    let client = LibraryClient::new(&bus, timeout);
    let code = match cmd {
        SkillsCommand::Ls(a) => ls(&client, a),
        SkillsCommand::Show(a) => show(&client, a),
        SkillsCommand::Tree(a) => tree(&client, a),
        SkillsCommand::Applicable(a) => applicable(&client, a),
        SkillsCommand::Retire(a) => {
            let ack = client
                .retire(&a.id)
                .with_context(|| format!("retiring {}", a.id))?;
            println!(
                "retired {} (up to version {}{}) on store {}",
                ack.id,
                ack.version,
                if ack.duplicate {
                    ", already retired"
                } else {
                    ""
                },
                ack.store
            );
            Ok(ExitCode::SUCCESS)
        }
        SkillsCommand::Envs(a) => envs(&client, a),
        SkillsCommand::Stats(a) => stats(&client, a),
        SkillsCommand::Export(a) => transfer::export(&client, &a.file, a.env),
        SkillsCommand::Import(a) => transfer::import(&client, &a.file),
    };
    bus.close()?;
    code
}

fn ls(client: &LibraryClient, a: LsArgs) -> Result<ExitCode> {
    let filter = Filter {
        env: a.env,
        abstraction: a.abstraction,
        tag: a.tag,
        parent: a.parent,
        retired: a.retired,
    };
    let mut skills = match a.limit {
        Some(limit) => {
            client
                .list(
                    &filter,
                    &Page {
                        limit,
                        ..Page::default()
                    },
                )?
                .skills
        }
        None => client.list_all(&filter)?,
    };
    skills.sort_by(|x, y| x.skill.id.cmp(&y.skill.id));
    if a.json {
        for r in &skills {
            println!("{}", render::summary(r));
        }
    } else {
        let rows: Vec<Vec<String>> = skills.iter().map(render::list_row).collect();
        render::table(render::LIST_HEADER, &rows);
    }
    Ok(ExitCode::SUCCESS)
}

fn show(client: &LibraryClient, a: ShowArgs) -> Result<ExitCode> {
    let r = client
        .get(&a.id, a.version)
        .with_context(|| format!("looking up skill {}", a.id))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        let versions: Vec<u32> = client
            .versions(&a.id)
            .map(|p| p.skills.iter().map(|r| r.skill.version).collect())
            .unwrap_or_default();
        render::show(&r, &versions);
    }
    Ok(ExitCode::SUCCESS)
}

fn tree(client: &LibraryClient, a: TreeArgs) -> Result<ExitCode> {
    let mut skills = Vec::new();
    match (&a.root, &a.env) {
        (Some(root), _) => skills = client.tree(root)?.skills,
        (None, Some(env)) => skills = client.forest(env)?.skills,
        (None, None) => {
            for e in client.envs()?.envs {
                skills.extend(client.forest(&e.name)?.skills);
            }
        }
    }
    if a.json {
        for r in &skills {
            println!("{}", render::summary(r));
        }
    } else {
        render::tree(&skills);
    }
    Ok(ExitCode::SUCCESS)
}

fn applicable(client: &LibraryClient, a: ApplicableArgs) -> Result<ExitCode> {
    let state = parse_state(&a.state).map_err(anyhow::Error::msg)?;
    let filter = Filter {
        abstraction: a.abstraction,
        tag: a.tag,
        ..Filter::default()
    };
    let list = client
        .applicable(&a.env, &state, &filter, a.limit)
        .with_context(|| format!("asking for skills of {} applicable at {}", a.env, a.state))?;
    if a.json {
        for s in &list.skills {
            let mut v = render::summary(&s.record);
            v["score"] = if s.score.is_finite() {
                serde_json::json!(s.score)
            } else {
                serde_json::json!("inf")
            };
            println!("{v}");
        }
    } else {
        let rows: Vec<Vec<String>> = list
            .skills
            .iter()
            .map(|s| {
                let k = &s.record.skill;
                vec![
                    format!("{:.4}", s.score),
                    k.id.clone(),
                    k.version.to_string(),
                    k.name.clone(),
                    k.abstraction.name.clone(),
                    k.parent.clone().unwrap_or_else(|| "-".into()),
                ]
            })
            .collect();
        render::table(
            &["SCORE", "ID", "VER", "NAME", "ABSTRACTION", "PARENT"],
            &rows,
        );
        eprintln!(
            "{} of {} active skills of {} accept the state",
            list.accepted, list.candidates, list.env
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn envs(client: &LibraryClient, a: JsonArgs) -> Result<ExitCode> {
    let envs = client.envs()?.envs;
    if a.json {
        for e in &envs {
            println!("{}", serde_json::to_string(e)?);
        }
    } else {
        let rows: Vec<Vec<String>> = envs
            .iter()
            .map(|e| {
                vec![
                    e.name.clone(),
                    e.spec.kind.clone(),
                    e.spec
                        .variables
                        .iter()
                        .map(|v| v.name.as_str())
                        .collect::<Vec<_>>()
                        .join(","),
                    render::time(e.updated_ms),
                ]
            })
            .collect();
        render::table(&["ENV", "KIND", "VARIABLES", "UPDATED"], &rows);
    }
    Ok(ExitCode::SUCCESS)
}

fn stats(client: &LibraryClient, a: JsonArgs) -> Result<ExitCode> {
    let stats = client.stats()?;
    if a.json {
        for s in &stats {
            println!("{}", serde_json::to_string(s)?);
        }
    } else {
        let rows: Vec<Vec<String>> = stats
            .iter()
            .map(|s| {
                let refused: Vec<String> = s
                    .rejected
                    .iter()
                    .filter(|(_, n)| *n > 0)
                    .map(|(k, n)| format!("{k}={n}"))
                    .collect();
                vec![
                    s.store.clone(),
                    s.skills.to_string(),
                    s.retired.to_string(),
                    s.versions.to_string(),
                    s.envs.to_string(),
                    s.duplicates.to_string(),
                    if refused.is_empty() {
                        "-".into()
                    } else {
                        refused.join(",")
                    },
                ]
            })
            .collect();
        render::table(
            &[
                "STORE",
                "SKILLS",
                "RETIRED",
                "VERSIONS",
                "ENVS",
                "DUPLICATES",
                "REFUSED",
            ],
            &rows,
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_command_line_is_consistent() {
        use clap::CommandFactory;
        crate::cmd::Cli::command().debug_assert();
    }
}
