//! Converting between a stored version row and a [`SkillDef`]: indexed columns, JSON lists, and
//! CBOR blobs for the abstraction, policy, classifier and termination.

use rusqlite::{Row, Transaction, params};
use skillbus_bus::codec;
use skillbus_bus::msg::{Message, Provenance, SkillDef, SkillRecord};

use crate::LibraryError;

/// The `versions` columns [`record_from_row`] reads, in order, prefixed by `v.`.
pub const VERSION_COLUMNS: &str = "v.skill, v.version, v.name, v.env, v.abstraction, v.parent, \
     v.tags, v.agent, v.trajectories, v.note, v.created_ms, v.stored_ms, v.abstraction_def, \
     v.policy, v.initiation, v.termination, v.replay";

/// Number of columns in [`VERSION_COLUMNS`].
pub const VERSION_COLUMN_COUNT: usize = 17;

/// `u64` as SQLite's `i64`, bit for bit (read back with [`from_i64`]).
pub fn to_i64(x: u64) -> i64 {
    x as i64
}

/// The inverse of [`to_i64`].
pub fn from_i64(x: i64) -> u64 {
    x as u64
}

fn blob<T: Message>(
    row: &Row<'_>,
    idx: usize,
    id: &str,
    version: u32,
    what: &'static str,
) -> Result<T, LibraryError> {
    let bytes: Vec<u8> = row.get(idx)?;
    codec::decode_unchecked(&bytes).map_err(|e| LibraryError::Corrupt {
        id: id.to_owned(),
        version,
        what,
        reason: e.to_string(),
    })
}

fn json_list(
    text: &str,
    id: &str,
    version: u32,
    what: &'static str,
) -> Result<Vec<String>, LibraryError> {
    serde_json::from_str(text).map_err(|e| LibraryError::Corrupt {
        id: id.to_owned(),
        version,
        what,
        reason: e.to_string(),
    })
}

/// Reads a [`SkillDef`] from a row whose columns start at `base` in [`VERSION_COLUMNS`] order;
/// returns it with its `stored_ms`.
pub fn def_from_row(row: &Row<'_>, base: usize) -> Result<(SkillDef, u64), LibraryError> {
    let id: String = row.get(base)?;
    let version: u32 = row.get(base + 1)?;
    let tags: String = row.get(base + 6)?;
    let trajectories: String = row.get(base + 8)?;
    let replay: Option<String> = row.get(base + 16)?;
    let replay = match replay {
        None => None,
        Some(text) => Some(
            serde_json::from_str(&text).map_err(|e| LibraryError::Corrupt {
                id: id.clone(),
                version,
                what: "replay policy",
                reason: e.to_string(),
            })?,
        ),
    };
    let def = SkillDef {
        name: row.get(base + 2)?,
        version,
        env: row.get(base + 3)?,
        abstraction: blob(row, base + 12, &id, version, "abstraction")?,
        policy: blob(row, base + 13, &id, version, "policy")?,
        initiation: blob(row, base + 14, &id, version, "initiation classifier")?,
        termination: blob(row, base + 15, &id, version, "termination")?,
        parent: row.get(base + 5)?,
        tags: json_list(&tags, &id, version, "tags")?,
        provenance: Provenance {
            agent: row.get(base + 7)?,
            trajectories: json_list(&trajectories, &id, version, "trajectories")?,
            note: row.get(base + 9)?,
        },
        created_ms: from_i64(row.get(base + 10)?),
        id,
        replay,
    };
    let stored_ms = from_i64(row.get(base + 11)?);
    Ok((def, stored_ms))
}

/// Reads a [`SkillRecord`]: [`VERSION_COLUMNS`] followed by the `retired` flag.
pub fn record_from_row(row: &Row<'_>) -> Result<SkillRecord, LibraryError> {
    let (skill, stored_ms) = def_from_row(row, 0)?;
    let retired: bool = row.get(VERSION_COLUMN_COUNT)?;
    Ok(SkillRecord {
        skill,
        retired,
        stored_ms,
    })
}

/// Inserts `def` as a version row with log position `seq`.
pub fn insert_version(
    tx: &Transaction<'_>,
    def: &SkillDef,
    seq: i64,
    stored_ms: u64,
) -> Result<(), LibraryError> {
    let mut stmt = tx.prepare_cached(
        "INSERT INTO versions (skill, version, seq, name, env, abstraction, parent, tags, agent, \
         trajectories, note, created_ms, stored_ms, abstraction_def, policy, initiation, termination, \
         replay) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)",
    )?;
    stmt.execute(params![
        def.id,
        def.version,
        seq,
        def.name,
        def.env,
        def.abstraction.name,
        def.parent,
        serde_json::to_string(&def.tags)?,
        def.provenance.agent,
        serde_json::to_string(&def.provenance.trajectories)?,
        def.provenance.note,
        to_i64(def.created_ms),
        to_i64(stored_ms),
        codec::encode(&def.abstraction).map_err(encode_err)?,
        codec::encode(&def.policy).map_err(encode_err)?,
        codec::encode(&def.initiation).map_err(encode_err)?,
        codec::encode(&def.termination).map_err(encode_err)?,
        def.replay.as_ref().map(serde_json::to_string).transpose()?,
    ])?;
    Ok(())
}

fn encode_err(e: codec::CodecError) -> LibraryError {
    LibraryError::Encode(e.to_string())
}
