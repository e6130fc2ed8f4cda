//! `skills export` and `skills import`: the whole library (every version, the environments,
//! retirements) to and from a JSON file, over the bus.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result};
use skillbus_bus::msg::SkillRecord;
use skillbus_library::export::Export;
use skillbus_library::params::Filter;
use skillbus_library::service::LibraryClient;

pub fn export(client: &LibraryClient, file: &Path, env: Option<String>) -> Result<ExitCode> {
    let filter = Filter {
        env: env.clone(),
        retired: true,
        ..Filter::default()
    };
    let latest = client.list_all(&filter).context("listing the skills")?;
    let mut all: Vec<SkillRecord> = Vec::new();
    for r in &latest {
        let versions = client
            .versions(&r.skill.id)
            .with_context(|| format!("reading the versions of {}", r.skill.id))?;
        all.extend(versions.skills.into_iter().map(|mut v| {
            v.retired = r.retired;
            v
        }));
    }
    let envs = client
        .envs()?
        .envs
        .into_iter()
        .filter(|e| env.as_ref().is_none_or(|x| *x == e.name))
        .collect();
    let doc = Export::new(envs, all);
    std::fs::write(file, doc.to_json()?).with_context(|| format!("writing {}", file.display()))?;
    println!(
        "exported {} versions of {} skills and {} envs to {}",
        doc.skills.len(),
        latest.len(),
        doc.envs.len(),
        file.display()
    );
    Ok(ExitCode::SUCCESS)
}

pub fn import(client: &LibraryClient, file: &Path) -> Result<ExitCode> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let doc = Export::from_json(&text).with_context(|| format!("reading {}", file.display()))?;
    for e in &doc.envs {
        client
            .register_env(&e.name, &e.spec)
            .with_context(|| format!("registering env {}", e.name))?;
    }
    let (mut stored, mut present, mut refused) = (0, 0, 0);
    let mut retire: Vec<&str> = Vec::new();
    for r in &doc.skills {
        match client.put(&r.skill) {
            Ok(ack) if ack.duplicate => present += 1,
            Ok(_) => stored += 1,
            Err(e) if e.refusal().is_some() => {
                refused += 1;
                eprintln!("{} version {}: {e}", r.skill.id, r.skill.version);
            }
            Err(e) => {
                return Err(e).with_context(|| {
                    format!("storing {} version {}", r.skill.id, r.skill.version)
                });
            }
        }
        if r.retired && !retire.contains(&r.skill.id.as_str()) {
            retire.push(&r.skill.id);
        }
    }
    for id in &retire {
        client
            .retire(id)
            .with_context(|| format!("retiring {id}"))?;
    }
    println!(
        "imported {}: {stored} versions stored, {present} already present, {refused} refused, {} retired",
        file.display(),
        retire.len()
    );
    Ok(if refused == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
