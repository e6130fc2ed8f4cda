//! [`Experience`]: what a recording holds for learners offline — the trajectories published
//! under `trajectories/**` (each id once, the first copy, as the CST stream keeps them), the
//! transitions of `sim/{env}/transitions` grouped into whole episodes, and the specs of the
//! environments the recorder fetched (`_spec/{env}`).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::PathBuf;

use skillbus_bus::codec;
use skillbus_bus::msg::{EnvSpec, Trajectory, Transition};

use crate::file::{RecordError, SPEC_TOPIC, load, messages};

/// A recording's experience, in the order it was recorded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Experience {
    pub trajectories: Vec<Trajectory>,
    /// One trajectory per whole episode of transitions (`{env}-e{episode}`, source
    /// `recording`): its first step is `t = 0`, no step is missing, and it ended.
    pub episodes: Vec<Trajectory>,
    /// Episodes left out because the recording holds only part of them.
    pub partial: u64,
    /// Repeated trajectories left out (same env and id).
    pub duplicates: u64,
    /// Messages of those channels that did not decode.
    pub undecodable: u64,
    pub specs: BTreeMap<String, EnvSpec>,
}

/// The episode being gathered for one env.
#[derive(Default)]
struct Open {
    /// Episode and step of the last transition of an unfinished episode.
    last: Option<(u64, u64)>,
    /// The episode began at `t = 0` and lost no step so far.
    whole: bool,
    steps: Vec<Transition>,
}

/// Reads the experience of `paths` (the files of one recording, in order).
///
/// # Errors
/// A file cannot be read or is not MCAP.
pub fn experience(paths: &[PathBuf]) -> Result<Experience, RecordError> {
    let mut x = Experience::default();
    let mut seen: HashSet<(String, String)> = HashSet::new();
    let mut open: HashMap<String, Open> = HashMap::new();
    for path in paths {
        let (name, bytes) = load(path)?;
        for m in messages(&name, &bytes)? {
            let Ok(m) = m else { break };
            let topic = m.channel.topic.as_str();
            let schema = m.channel.schema.as_ref().map(|s| s.name.as_str());
            if topic.starts_with("trajectories/") {
                match codec::decode::<Trajectory>(schema, &m.data) {
                    Ok(t) if seen.insert((t.env.clone(), t.id.clone())) => {
                        x.trajectories.push(t);
                    }
                    Ok(_) => x.duplicates += 1,
                    Err(_) => x.undecodable += 1,
                }
            } else if let Some(env) = topic
                .strip_prefix("sim/")
                .and_then(|r| r.strip_suffix("/transitions"))
            {
                match codec::decode::<Transition>(schema, &m.data) {
                    Ok(t) => gather(&mut x, &mut open, env, t),
                    Err(_) => x.undecodable += 1,
                }
            } else if let Some(env) = topic.strip_prefix(SPEC_TOPIC) {
                match codec::decode::<EnvSpec>(schema, &m.data) {
                    Ok(spec) => {
                        x.specs.insert(env.to_owned(), spec);
                    }
                    Err(_) => x.undecodable += 1,
                }
            }
        }
    }
    x.partial += open.values().filter(|o| o.last.is_some()).count() as u64;
    Ok(x)
}

fn gather(x: &mut Experience, open: &mut HashMap<String, Open>, env: &str, t: Transition) {
    let o = open.entry(env.to_owned()).or_default();
    let continues = t.t > 0 && o.last == Some((t.episode, t.t - 1));
    if !continues {
        if o.last.is_some() {
            x.partial += 1;
        }
        o.steps.clear();
        o.whole = t.t == 0;
    }
    o.last = Some((t.episode, t.t));
    let (done, episode) = (t.done(), t.episode);
    if o.whole {
        o.steps.push(t);
    }
    if done {
        if o.whole {
            x.episodes.push(Trajectory::from_transitions(
                format!("{env}-e{episode}"),
                "recording".to_owned(),
                env.to_owned(),
                &o.steps,
            ));
        } else {
            x.partial += 1;
        }
        o.last = None;
        o.steps.clear();
    }
}
