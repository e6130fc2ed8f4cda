//! `skillbus schema [TYPE]`: the JSON Schema of each bus message (`skillbus_wire::msg::json_schemas`).

use anyhow::{Result, bail};
use clap::Args;

#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// A message type: `Transition`, `skillbus.Transition` or `skillbus.Transition/v1`
    /// (default: list them all).
    pub r#type: Option<String>,
    /// Every schema, as one JSON object keyed by schema id.
    #[arg(long, conflicts_with = "type")]
    pub all: bool,
}

pub fn run(a: SchemaArgs) -> Result<()> {
    let schemas = skillbus_bus::msg::json_schemas();
    if a.all {
        let all: serde_json::Map<String, serde_json::Value> = schemas
            .into_iter()
            .map(|(id, s)| (id, s.to_value()))
            .collect();
        println!("{}", serde_json::to_string_pretty(&all)?);
        return Ok(());
    }
    let Some(wanted) = a.r#type else {
        for (id, _) in &schemas {
            println!("{id}");
        }
        return Ok(());
    };
    let name = wanted.split("/v").next().unwrap_or(&wanted);
    let name = name.strip_prefix("skillbus.").unwrap_or(name);
    match schemas
        .iter()
        .find(|(id, _)| id.split("/v").next() == Some(&format!("skillbus.{name}")))
    {
        Some((_, s)) => println!("{}", serde_json::to_string_pretty(s)?),
        None => bail!(
            "no message type {wanted}; `skillbus schema` lists them ({} in all)",
            schemas.len()
        ),
    }
    Ok(())
}
