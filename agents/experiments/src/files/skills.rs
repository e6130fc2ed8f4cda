//! A skill tree written out: every skill as `DIR/ID.cbor` and `DIR/ID.json`, the tree as
//! `DIR/tree.json`.

use std::path::Path;

use skillbus_wire::msg::SkillTree;

use super::{FileError, write};

/// Writes `tree` into `dir` (created if missing); returns how many skills it wrote.
pub fn write_skills(dir: &Path, tree: &SkillTree) -> Result<usize, FileError> {
    std::fs::create_dir_all(dir).map_err(|source| FileError::Write {
        path: dir.to_owned(),
        source,
    })?;
    let encode = |what: String, e: Box<dyn std::error::Error + Send + Sync>| FileError::Encode {
        what,
        source: e,
    };
    for d in &tree.skills {
        let cbor = skillbus_wire::codec::encode(d).map_err(|e| encode(d.id.clone(), e.into()))?;
        write(&dir.join(format!("{}.cbor", d.id)), cbor)?;
        let json = serde_json::to_string_pretty(d).map_err(|e| encode(d.id.clone(), e.into()))?;
        write(&dir.join(format!("{}.json", d.id)), json)?;
    }
    let json =
        serde_json::to_string_pretty(tree).map_err(|e| encode("the tree".into(), e.into()))?;
    write(&dir.join("tree.json"), json)?;
    Ok(tree.skills.len())
}
