//! `skills export` and `skills import` over the bus: the whole library (every version, the
//! environments, retirements) into an [`Export`] document and back into the stores.

use super::{ClientError, LibraryClient};
use crate::export::Export;
use crate::params::Filter;

/// Why an export or an import stopped.
#[derive(Debug, thiserror::Error)]
pub enum TransferError {
    #[error("listing the skills")]
    List(#[source] ClientError),
    #[error(transparent)]
    Envs(ClientError),
    #[error("registering env {env}")]
    Register {
        env: String,
        #[source]
        source: ClientError,
    },
    #[error("storing {id} version {version}")]
    Store {
        id: String,
        version: u32,
        #[source]
        source: ClientError,
    },
    #[error("retiring {id}")]
    Retire {
        id: String,
        #[source]
        source: ClientError,
    },
}

/// An export and how many skills (ids) it holds.
#[derive(Debug)]
pub struct Exported {
    pub doc: Export,
    pub skills: usize,
}

/// What an import did.
#[derive(Debug, Default)]
pub struct Imported {
    /// Versions newly stored.
    pub stored: usize,
    /// Versions a store already had.
    pub present: usize,
    /// The versions a store refused, one message each (`ID version N: why`).
    pub refused: Vec<String>,
    /// Skills retired after their versions were stored.
    pub retired: usize,
}

impl LibraryClient {
    /// Every version of every skill (of `env`, or of all), retired ones included, and the
    /// environments.
    pub fn export(&self, env: Option<&str>) -> Result<Exported, TransferError> {
        let filter = Filter {
            env: env.map(str::to_owned),
            retired: true,
            versions: true,
            ..Filter::default()
        };
        // Every version, a page of skills per query (not a query per skill).
        let all = self.list_all(&filter).map_err(TransferError::List)?;
        let skills = all
            .windows(2)
            .filter(|w| w[0].skill.id != w[1].skill.id)
            .count()
            + usize::from(!all.is_empty());
        let envs = self
            .envs()
            .map_err(TransferError::Envs)?
            .envs
            .into_iter()
            .filter(|e| env.is_none_or(|x| x == e.name))
            .collect();
        Ok(Exported {
            doc: Export::new(envs, all),
            skills,
        })
    }

    /// Registers the document's environments, stores every version (those already stored
    /// count as present, refused ones are reported, not fatal), then retires the skills marked
    /// retired.
    pub fn import(&self, doc: &Export) -> Result<Imported, TransferError> {
        for e in &doc.envs {
            self.register_env(&e.name, &e.spec)
                .map_err(|source| TransferError::Register {
                    env: e.name.clone(),
                    source,
                })?;
        }
        let mut done = Imported::default();
        let mut retire: Vec<&str> = Vec::new();
        for r in &doc.skills {
            match self.put(&r.skill) {
                Ok(ack) if ack.duplicate => done.present += 1,
                Ok(_) => done.stored += 1,
                Err(e) if e.refusal().is_some() => done
                    .refused
                    .push(format!("{} version {}: {e}", r.skill.id, r.skill.version)),
                Err(source) => {
                    return Err(TransferError::Store {
                        id: r.skill.id.clone(),
                        version: r.skill.version,
                        source,
                    });
                }
            }
            if r.retired && !retire.contains(&r.skill.id.as_str()) {
                retire.push(&r.skill.id);
            }
        }
        for id in &retire {
            self.retire(id).map_err(|source| TransferError::Retire {
                id: (*id).to_owned(),
                source,
            })?;
        }
        done.retired = retire.len();
        Ok(done)
    }
}
