//! `skillbus cst segment FILE…`: CST in process on trajectories read from files, the tree
//! printed and its skills written (CBOR and JSON).
//!
//! Trajectory files:
//! * `*.cbor`: one `Trajectory` as `skillbus_bus::codec` writes it.
//! * anything else is CSV with a header row: an `episode` column (rows of one episode are
//!   consecutive and form one trajectory), either an `action` column (a discrete action index)
//!   or `action_0`, `action_1`, … (the components of a continuous action), a `reward` column,
//!   and every other column a state variable, in header order. One row per state; the last row
//!   of an episode is its final state, whose action and reward are ignored (they may be empty).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use skillbus_bus::Name;
use skillbus_bus::msg::{Abstraction, Action, EnvSpec, SegmentParams, SkillDef, Trajectory};
use skillbus_cst::{EnvShape, prepare};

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
    parse_csv(&text, &stem)
}

/// CSV trajectories (the module's format); trajectory ids are `{stem}-e{episode}`.
pub fn parse_csv(text: &str, stem: &str) -> Result<Vec<Trajectory>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        bail!("empty CSV");
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let episode = find("episode").context("no `episode` column")?;
    let reward = find("reward").context("no `reward` column")?;
    let discrete = find("action");
    let continuous: BTreeMap<usize, usize> = cols
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.strip_prefix("action_")?.parse().ok().map(|k| (k, i)))
        .collect();
    if discrete.is_some() != continuous.is_empty() {
        bail!("give either an `action` column or `action_0`, `action_1`, … columns");
    }
    if continuous.keys().copied().ne(0..continuous.len()) {
        bail!(
            "continuous action columns must be action_0 … action_{}",
            continuous.len() - 1
        );
    }
    let action_cols: Vec<usize> = discrete
        .into_iter()
        .chain(continuous.values().copied())
        .collect();
    let state_cols: Vec<usize> = (0..cols.len())
        .filter(|i| *i != episode && *i != reward && !action_cols.contains(i))
        .collect();
    if state_cols.is_empty() {
        bail!("no state columns");
    }
    let mut episodes: Vec<(String, Vec<Vec<String>>)> = Vec::new();
    for (n, line) in lines {
        let fields: Vec<String> = line.split(',').map(|f| f.trim().to_owned()).collect();
        if fields.len() != cols.len() {
            bail!(
                "line {}: {} fields, the header has {}",
                n + 1,
                fields.len(),
                cols.len()
            );
        }
        match episodes.last_mut() {
            Some((e, rows)) if *e == fields[episode] => rows.push(fields),
            _ => episodes.push((fields[episode].clone(), vec![fields])),
        }
    }
    let num = |f: &str, line: &str| -> Result<f64> {
        f.parse::<f64>()
            .with_context(|| format!("{line}: {f:?} is not a number"))
    };
    let mut out = Vec::new();
    for (e, rows) in episodes {
        let mut t = Trajectory {
            id: format!("{stem}-e{e}"),
            source: stem.to_owned(),
            env: stem.to_owned(),
            states: Vec::with_capacity(rows.len()),
            actions: Vec::new(),
            rewards: Vec::new(),
            terminal: true,
        };
        for (k, row) in rows.iter().enumerate() {
            let at = format!("episode {e} row {k}");
            t.states.push(
                state_cols
                    .iter()
                    .map(|&i| num(&row[i], &at))
                    .collect::<Result<_>>()?,
            );
            if k + 1 == rows.len() {
                break;
            }
            t.rewards.push(num(&row[reward], &at)?);
            t.actions.push(match discrete {
                Some(i) => Action::Discrete(
                    row[i]
                        .parse()
                        .with_context(|| format!("{at}: action {:?} is not an index", row[i]))?,
                ),
                None => Action::Continuous(
                    action_cols
                        .iter()
                        .map(|&i| num(&row[i], &at))
                        .collect::<Result<_>>()?,
                ),
            });
        }
        t.validate().with_context(|| format!("episode {e}"))?;
        out.push(t);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn csv_episodes_become_trajectories() {
        let text = "episode,x,y,action,reward\n0,0.1,0.2,1,-1\n0,0.3,0.4,0,-1\n0,0.5,0.6,,\n1,1,2,2,0.5\n1,3,4,,\n";
        let ts = parse_csv(text, "demo").unwrap();
        assert_eq!(ts.len(), 2);
        assert_eq!(ts[0].id, "demo-e0");
        assert_eq!(
            ts[0].states,
            vec![vec![0.1, 0.2], vec![0.3, 0.4], vec![0.5, 0.6]]
        );
        assert_eq!(
            ts[0].actions,
            vec![Action::Discrete(1), Action::Discrete(0)]
        );
        assert_eq!(ts[0].rewards, vec![-1.0, -1.0]);
        assert_eq!(ts[1].states.len(), 2);
        let c = parse_csv(
            "episode,action_1,s,action_0,reward\n0,2,0.5,1,3\n0,,0.6,,\n",
            "c",
        )
        .unwrap();
        assert_eq!(c[0].actions, vec![Action::Continuous(vec![1.0, 2.0])]);
        assert_eq!(c[0].states, vec![vec![0.5], vec![0.6]]);
    }

    #[test]
    fn bad_csv_is_refused_with_the_line() {
        assert!(
            parse_csv("x,action,reward\n1,0,0\n", "a")
                .unwrap_err()
                .to_string()
                .contains("episode")
        );
        let e = parse_csv("episode,x,action,reward\n0,abc,0,0\n0,1,,\n", "a").unwrap_err();
        assert!(
            format!("{e:#}").contains("\"abc\" is not a number"),
            "{e:#}"
        );
        let e = parse_csv("episode,x,action,reward\n0,1,0\n", "a").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }
}
