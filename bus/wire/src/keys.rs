//! The key space (DESIGN.md §3): every key expression is built here, from validated names.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Why a name cannot be part of a key expression.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("{what} name is empty")]
    Empty { what: &'static str },
    #[error(
        "{what} name {name:?} contains {ch:?}; names may not contain '/', '*', '$', '?', '#' or whitespace"
    )]
    BadChar {
        what: &'static str,
        name: String,
        ch: char,
    },
}

/// A validated name: one key-expression chunk (no `/`, `*`, `$`, `?`, `#`, whitespace; not empty).
///
/// Namespaces, environments, skills, roles and instances are all `Name`s; the kind shows in the
/// error message.
#[derive(
    Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(try_from = "String", into = "String")]
pub struct Name(String);

impl Name {
    /// Validates `name` as a key chunk; `what` names the kind of name in the error.
    pub fn new(what: &'static str, name: impl Into<String>) -> Result<Self, KeyError> {
        let name = name.into();
        if name.is_empty() {
            return Err(KeyError::Empty { what });
        }
        if let Some(ch) = name
            .chars()
            .find(|c| matches!(c, '/' | '*' | '$' | '?' | '#') || c.is_whitespace())
        {
            return Err(KeyError::BadChar { what, name, ch });
        }
        Ok(Name(name))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl TryFrom<String> for Name {
    type Error = KeyError;
    fn try_from(s: String) -> Result<Self, KeyError> {
        Name::new("key", s)
    }
}

impl From<Name> for String {
    fn from(n: Name) -> String {
        n.0
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::str::FromStr for Name {
    type Err = KeyError;
    fn from_str(s: &str) -> Result<Self, KeyError> {
        Name::new("key", s)
    }
}

/// The per-name query families under `library/` (`library/{item}/{name}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LibraryItem {
    /// `library/skill/{id}[?version=N]` → SkillRecord.
    Skill,
    /// `library/versions/{id}` → SkillPage of every version, oldest first.
    Versions,
    /// `library/retire/{id}`: acknowledged retirement → PutAck.
    Retire,
    /// `library/applicable/{env}?state=…` → ApplicableList.
    Applicable,
    /// `library/tree/{root}` → SkillPage, the root then its descendants.
    Tree,
    /// `library/forest/{env}` → SkillPage, every active skill of the env, parents first.
    Forest,
    /// `library/env/{env}`: the EnvEntry; with an EnvSpec body, registers it.
    Env,
    /// `library/log/{store}?after=N` → LogPage (replica catch-up).
    Log,
}

impl LibraryItem {
    pub fn as_str(self) -> &'static str {
        match self {
            LibraryItem::Skill => "skill",
            LibraryItem::Versions => "versions",
            LibraryItem::Retire => "retire",
            LibraryItem::Applicable => "applicable",
            LibraryItem::Tree => "tree",
            LibraryItem::Forest => "forest",
            LibraryItem::Env => "env",
            LibraryItem::Log => "log",
        }
    }
}

/// Key expressions of one namespace: `skillbus/{ns}/…`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    ns: Name,
}

/// The namespace used when none is given.
pub const DEFAULT_NAMESPACE: &str = "default";

impl Default for Keys {
    fn default() -> Self {
        Keys {
            ns: Name(DEFAULT_NAMESPACE.to_owned()),
        }
    }
}

impl Keys {
    pub fn new(namespace: Name) -> Self {
        Keys { ns: namespace }
    }

    pub fn namespace(&self) -> &Name {
        &self.ns
    }

    fn key(&self, rest: fmt::Arguments<'_>) -> String {
        format!("skillbus/{}/{}", self.ns, rest)
    }

    /// The full key of `rest`, a key expression relative to the namespace (`sim/*/transitions`).
    pub fn under(&self, rest: &str) -> String {
        self.key(format_args!("{rest}"))
    }

    /// `key` relative to the namespace, if it lies in it.
    pub fn relative<'k>(&self, key: &'k str) -> Option<&'k str> {
        key.strip_prefix("skillbus/")?
            .strip_prefix(self.ns.as_str())?
            .strip_prefix('/')
    }

    /// `sim/{env}/spec`: queryable answering the EnvSpec.
    pub fn sim_spec(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/spec"))
    }
    /// `sim/{env}/reset`: queryable, Reset → Observation.
    pub fn sim_reset(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/reset"))
    }
    /// `sim/{env}/step`: queryable, StepRequest → Transition.
    pub fn sim_step(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/step"))
    }
    /// `sim/{env}/batch`: queryable, BatchRequest → BatchReply (the slots of `--envs N`).
    pub fn sim_batch(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/batch"))
    }
    /// `sim/{env}/batches`: every BatchReply of the environment (its batched transitions).
    pub fn sim_batches(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/batches"))
    }
    /// `sim/{env}/transitions`: every transition of the environment.
    pub fn sim_transitions(&self, env: &Name) -> String {
        self.key(format_args!("sim/{env}/transitions"))
    }
    /// `sim/*/transitions`: transitions of every environment.
    pub fn all_transitions(&self) -> String {
        self.key(format_args!("sim/*/transitions"))
    }
    /// `sim/*/spec`: the spec queryables of every environment (to list environments).
    pub fn all_specs(&self) -> String {
        self.key(format_args!("sim/*/spec"))
    }
    /// `trajectories/{source}/{id}`: a whole trajectory.
    pub fn trajectory(&self, source: &Name, id: &Name) -> String {
        self.key(format_args!("trajectories/{source}/{id}"))
    }
    /// `trajectories/**`.
    pub fn all_trajectories(&self) -> String {
        self.key(format_args!("trajectories/**"))
    }
    /// `skills/{skill}`: SkillDef announcements.
    pub fn skill(&self, skill: &Name) -> String {
        self.key(format_args!("skills/{skill}"))
    }
    /// `skills/**`.
    pub fn all_skills(&self) -> String {
        self.key(format_args!("skills/**"))
    }
    /// `library/{query}`: library queries (`query` may contain `/`, it is a path of names).
    pub fn library(&self, query: &[&Name]) -> String {
        let path: Vec<&str> = query.iter().map(|n| n.as_str()).collect();
        self.key(format_args!("library/{}", path.join("/")))
    }
    /// `library/**`.
    pub fn all_library(&self) -> String {
        self.key(format_args!("library/**"))
    }
    /// `library/put`: acknowledged write of a SkillDef (query) → PutAck.
    pub fn library_put(&self) -> String {
        self.key(format_args!("library/put"))
    }
    /// `library/skills`: filtered, paged listing → SkillPage.
    pub fn library_skills(&self) -> String {
        self.key(format_args!("library/skills"))
    }
    /// `library/envs`: the environments a store knows → EnvList.
    pub fn library_envs(&self) -> String {
        self.key(format_args!("library/envs"))
    }
    /// `library/stats`: every store's LibraryStats.
    pub fn library_stats(&self) -> String {
        self.key(format_args!("library/stats"))
    }
    /// `library/{item}/{name}`, e.g. `library/skill/{id}`.
    pub fn library_item(&self, item: LibraryItem, name: &Name) -> String {
        self.key(format_args!("library/{}/{name}", item.as_str()))
    }
    /// `library/{item}/*`: the key a store serves `item` queries on.
    pub fn library_items(&self, item: LibraryItem) -> String {
        self.key(format_args!("library/{}/*", item.as_str()))
    }
    /// Extracts `{name}` from a `library/{item}/{name}` key of this namespace.
    pub fn parse_library_item<'k>(&self, item: LibraryItem, key: &'k str) -> Option<&'k str> {
        let prefix = self.key(format_args!("library/{}/", item.as_str()));
        let name = key.strip_prefix(prefix.as_str())?;
        (!name.is_empty() && !name.contains('/')).then_some(name)
    }
    /// Extracts `{skill}` from a `skills/{skill}` key of this namespace.
    pub fn parse_skill<'k>(&self, key: &'k str) -> Option<&'k str> {
        let prefix = self.key(format_args!("skills/"));
        let name = key.strip_prefix(prefix.as_str())?;
        (!name.is_empty() && !name.contains('/')).then_some(name)
    }
    /// `abstraction/select`.
    pub fn abstraction_select(&self) -> String {
        self.key(format_args!("abstraction/select"))
    }
    /// `cst/segment`.
    pub fn cst_segment(&self) -> String {
        self.key(format_args!("cst/segment"))
    }
    /// `answers/{service}/{instance}`: every answer a service gives, published as it is
    /// given, for dashboards and recordings (`service` is `abstraction` or `cst`).
    pub fn answers(&self, service: &str, instance: &str) -> String {
        self.key(format_args!("answers/{service}/{instance}"))
    }
    /// `answers/**`.
    pub fn all_answers(&self) -> String {
        self.key(format_args!("answers/**"))
    }
    /// `metrics/{agent}/episodes`.
    pub fn episodes(&self, agent: &Name) -> String {
        self.key(format_args!("metrics/{agent}/episodes"))
    }
    /// `alive/{role}/{instance}`: liveliness token (and the ProcessInfo queryable beside it).
    pub fn alive(&self, role: &Name, instance: &Name) -> String {
        self.key(format_args!("alive/{role}/{instance}"))
    }
    /// `alive/**`.
    pub fn all_alive(&self) -> String {
        self.key(format_args!("alive/**"))
    }
    /// Splits an `alive/{role}/{instance}` key of this namespace into its role and instance.
    pub fn parse_alive<'k>(&self, key: &'k str) -> Option<(&'k str, &'k str)> {
        let prefix = self.key(format_args!("alive/"));
        let rest = key.strip_prefix(prefix.as_str())?;
        let (role, instance) = rest.split_once('/')?;
        (!instance.contains('/')).then_some((role, instance))
    }
    /// Extracts `{env}` from a `sim/{env}/…` key of this namespace.
    pub fn parse_env<'k>(&self, key: &'k str) -> Option<&'k str> {
        let prefix = self.key(format_args!("sim/"));
        key.strip_prefix(prefix.as_str())?.split('/').next()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_reject_key_expression_syntax() {
        for bad in ["", "a/b", "a*", "$x", "what?", "#1", "a b"] {
            let err = Name::new("env", bad).unwrap_err();
            let msg = err.to_string();
            assert!(msg.starts_with("env name"), "{msg}");
        }
        assert_eq!(
            Name::new("env", "pinball-1.a_b").unwrap().as_str(),
            "pinball-1.a_b"
        );
    }

    #[test]
    fn keys_follow_the_table() {
        let k = Keys::new(Name::new("namespace", "exp1").unwrap());
        let env = Name::new("env", "pinball").unwrap();
        assert_eq!(k.sim_step(&env), "skillbus/exp1/sim/pinball/step");
        assert_eq!(k.all_transitions(), "skillbus/exp1/sim/*/transitions");
        let role = Name::new("role", "sim").unwrap();
        let inst = Name::new("instance", "host-12").unwrap();
        let alive = k.alive(&role, &inst);
        assert_eq!(alive, "skillbus/exp1/alive/sim/host-12");
        assert_eq!(k.parse_alive(&alive), Some(("sim", "host-12")));
        assert_eq!(
            k.parse_env("skillbus/exp1/sim/pinball/spec"),
            Some("pinball")
        );
        assert_eq!(k.parse_env("skillbus/other/sim/pinball/spec"), None);
    }

    #[test]
    fn library_keys_build_and_parse() {
        let k = Keys::new(Name::new("namespace", "exp1").unwrap());
        let id = Name::new("skill", "reach-7").unwrap();
        assert_eq!(k.library_put(), "skillbus/exp1/library/put");
        assert_eq!(k.library_skills(), "skillbus/exp1/library/skills");
        let key = k.library_item(LibraryItem::Skill, &id);
        assert_eq!(key, "skillbus/exp1/library/skill/reach-7");
        assert_eq!(
            k.library_items(LibraryItem::Applicable),
            "skillbus/exp1/library/applicable/*"
        );
        assert_eq!(
            k.parse_library_item(LibraryItem::Skill, &key),
            Some("reach-7")
        );
        assert_eq!(k.parse_library_item(LibraryItem::Tree, &key), None);
        assert_eq!(
            k.parse_library_item(LibraryItem::Skill, "skillbus/exp1/library/skill/a/b"),
            None
        );
        assert_eq!(k.parse_skill(&k.skill(&id)), Some("reach-7"));
        assert_eq!(k.parse_skill("skillbus/other/skills/reach-7"), None);
    }

    #[test]
    fn deserializing_a_bad_name_fails() {
        let r: Result<Name, _> = serde_json::from_str("\"a/b\"");
        assert!(r.is_err());
    }
}
