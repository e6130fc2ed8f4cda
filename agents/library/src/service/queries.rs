//! The library queries of `skills ls`, `skills tree` and `skills show` composed from the
//! client's requests.

use skillbus_bus::msg::SkillRecord;

use super::{ClientError, LibraryClient};
use crate::params::{Filter, Page};

impl LibraryClient {
    /// The skills matching `filter` (at most `limit`, else all), ordered by id.
    pub fn list_sorted(
        &self,
        filter: &Filter,
        limit: Option<usize>,
    ) -> Result<Vec<SkillRecord>, ClientError> {
        let mut skills = match limit {
            Some(limit) => {
                self.list(
                    filter,
                    &Page {
                        limit,
                        ..Page::default()
                    },
                )?
                .skills
            }
            None => self.list_all(filter)?,
        };
        skills.sort_by(|x, y| x.skill.id.cmp(&y.skill.id));
        Ok(skills)
    }

    /// The tree under `root`; without one, every tree of `env`; without either, every tree of
    /// every env the library knows. Parents come before their children.
    pub fn trees(
        &self,
        root: Option<&str>,
        env: Option<&str>,
    ) -> Result<Vec<SkillRecord>, ClientError> {
        Ok(match (root, env) {
            (Some(root), _) => self.tree(root)?.skills,
            (None, Some(env)) => self.forest(env)?.skills,
            (None, None) => {
                let mut skills = Vec::new();
                for e in self.envs()?.envs {
                    skills.extend(self.forest(&e.name)?.skills);
                }
                skills
            }
        })
    }

    /// The versions stored of skill `id`, oldest first (none when the stores cannot say).
    pub fn stored_versions(&self, id: &str) -> Vec<u32> {
        self.versions(id)
            .map(|p| p.skills.iter().map(|r| r.skill.version).collect())
            .unwrap_or_default()
    }
}
