//! The report of `library check`: a database's store, contents and integrity, as text or JSON.

use std::path::Path;

use skillbus_bus::msg::LibraryStats;

/// The check of database `db`: `problems` from the integrity check (`["ok"]` when sound) and
/// the store's statistics, as four `key  value` lines.
pub fn check(db: &Path, problems: &[String], st: &LibraryStats) -> String {
    format!(
        "database   {}\nstore      {}\ncontents   {} skills ({} retired), {} versions, {} envs, log at {}\nintegrity  {}\n",
        db.display(),
        st.store,
        st.skills,
        st.retired,
        st.versions,
        st.envs,
        st.log_head,
        problems.join("; ")
    )
}

/// The same check as one JSON object.
pub fn check_json(db: &Path, problems: &[String], st: &LibraryStats) -> serde_json::Value {
    serde_json::json!({
        "db": db.display().to_string(),
        "store": st.store,
        "integrity": problems,
        "skills": st.skills,
        "retired": st.retired,
        "versions": st.versions,
        "envs": st.envs,
        "log_head": st.log_head,
    })
}
