//! Trajectories as CSV, read and written in one place (`skillbus cst segment` reads it,
//! `skillbus demo pinball` writes it, users export their robots' logs to it).
//!
//! A header row, then one row per state:
//! * `episode`: rows of one episode are consecutive and form one trajectory;
//! * `t` (optional): the step index, ignored when read;
//! * `action` (a discrete action index) or `action_0`, `action_1`, … (the components of a
//!   continuous action);
//! * `reward`;
//! * every other column is a state variable, in header order.
//!
//! The last row of an episode is its final state: its action and reward are empty (and
//! ignored when read).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use skillbus_wire::msg::{Action, Trajectory};

/// Why a CSV could not be read: the line (1-based, counting the header) when one is to blame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct CsvError {
    pub line: Option<usize>,
    pub message: String,
}

fn err(line: Option<usize>, message: impl Into<String>) -> CsvError {
    CsvError {
        line,
        message: message.into(),
    }
}

/// The trajectories of `text`; trajectory `e` is `{stem}-e{e}` with source and env `stem`.
///
/// # Errors
/// A missing `episode` or `reward` column, both or neither kind of action column, no state
/// column, a row of the wrong length, a field that is not a number (or an action index), or
/// a trajectory that does not validate.
pub fn parse(text: &str, stem: &str) -> Result<Vec<Trajectory>, CsvError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(err(None, "empty CSV"));
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let episode = find("episode").ok_or_else(|| err(Some(1), "no `episode` column"))?;
    let reward = find("reward").ok_or_else(|| err(Some(1), "no `reward` column"))?;
    let step = find("t");
    let discrete = find("action");
    let continuous: BTreeMap<usize, usize> = cols
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.strip_prefix("action_")?.parse().ok().map(|k| (k, i)))
        .collect();
    if discrete.is_some() != continuous.is_empty() {
        return Err(err(
            Some(1),
            "give either an `action` column or `action_0`, `action_1`, … columns",
        ));
    }
    if continuous.keys().copied().ne(0..continuous.len()) {
        return Err(err(
            Some(1),
            format!(
                "continuous action columns must be action_0 … action_{}",
                continuous.len() - 1
            ),
        ));
    }
    let action_cols: Vec<usize> = discrete
        .into_iter()
        .chain(continuous.values().copied())
        .collect();
    let state_cols: Vec<usize> = (0..cols.len())
        .filter(|i| *i != episode && *i != reward && Some(*i) != step && !action_cols.contains(i))
        .collect();
    if state_cols.is_empty() {
        return Err(err(Some(1), "no state columns"));
    }
    // Per episode, its rows: (line number, fields).
    type Rows<'t> = Vec<(usize, Vec<&'t str>)>;
    let mut episodes: Vec<(String, Rows<'_>)> = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            return Err(err(
                Some(n + 1),
                format!("{} fields, the header has {}", fields.len(), cols.len()),
            ));
        }
        match episodes.last_mut() {
            Some((e, rows)) if *e == fields[episode] => rows.push((n + 1, fields)),
            _ => episodes.push((fields[episode].to_owned(), vec![(n + 1, fields)])),
        }
    }
    let num = |f: &str, line: usize| -> Result<f64, CsvError> {
        f.parse::<f64>()
            .map_err(|_| err(Some(line), format!("{f:?} is not a number")))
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
            modes: vec![],
        };
        for (k, (line, row)) in rows.iter().enumerate() {
            let line = *line;
            t.states.push(
                state_cols
                    .iter()
                    .map(|&i| num(row[i], line))
                    .collect::<Result<_, _>>()?,
            );
            if k + 1 == rows.len() {
                break;
            }
            t.rewards.push(num(row[reward], line)?);
            t.actions.push(match discrete {
                Some(i) => Action::Discrete(row[i].parse().map_err(|_| {
                    err(Some(line), format!("action {:?} is not an index", row[i]))
                })?),
                None => Action::Continuous(
                    action_cols
                        .iter()
                        .map(|&i| num(row[i], line))
                        .collect::<Result<_, _>>()?,
                ),
            });
        }
        t.validate()
            .map_err(|x| err(None, format!("episode {e}: {x}")))?;
        out.push(t);
    }
    Ok(out)
}

/// `trajectories` as CSV: `episode,t,{variables…},action,reward` (or `action_0`, … for
/// continuous actions, as many as the first action has), episodes numbered in order.
pub fn write(trajectories: &[Trajectory], variables: &[&str]) -> String {
    let width = trajectories
        .iter()
        .flat_map(|t| t.actions.first())
        .find_map(|a| match a {
            Action::Continuous(v) => Some(v.len()),
            Action::Discrete(_) => None,
        });
    let mut s = String::from("episode,t");
    for v in variables {
        let _ = write!(s, ",{v}");
    }
    match width {
        None => s.push_str(",action"),
        Some(n) => (0..n).for_each(|k| {
            let _ = write!(s, ",action_{k}");
        }),
    }
    s.push_str(",reward\n");
    let empty_actions = ",".repeat(width.unwrap_or(1) + 1);
    for (e, tr) in trajectories.iter().enumerate() {
        for (t, state) in tr.states.iter().enumerate() {
            let _ = write!(s, "{e},{t}");
            for v in state {
                let _ = write!(s, ",{v}");
            }
            match (tr.actions.get(t), tr.rewards.get(t)) {
                (Some(Action::Discrete(a)), Some(r)) => {
                    let _ = writeln!(s, ",{a},{r}");
                }
                (Some(Action::Continuous(a)), Some(r)) => {
                    for x in a {
                        let _ = write!(s, ",{x}");
                    }
                    let _ = writeln!(s, ",{r}");
                }
                _ => {
                    let _ = writeln!(s, "{empty_actions}");
                }
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn csv_episodes_become_trajectories() {
        let text = "episode,x,y,action,reward\n0,0.1,0.2,1,-1\n0,0.3,0.4,0,-1\n0,0.5,0.6,,\n1,1,2,2,0.5\n1,3,4,,\n";
        let ts = parse(text, "demo").unwrap();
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
        let c = parse(
            "episode,action_1,s,action_0,reward\n0,2,0.5,1,3\n0,,0.6,,\n",
            "c",
        )
        .unwrap();
        assert_eq!(c[0].actions, vec![Action::Continuous(vec![1.0, 2.0])]);
        assert_eq!(c[0].states, vec![vec![0.5], vec![0.6]]);
    }

    #[test]
    fn what_is_written_reads_back_the_same_and_t_is_not_a_state() {
        let tr = |id: &str, actions: Vec<Action>| Trajectory {
            id: id.into(),
            source: "s".into(),
            env: "s".into(),
            states: vec![vec![0.25, -1.5], vec![0.5, 1e-9], vec![0.75, 2.0]],
            actions,
            rewards: vec![-1.0, 10.5],
            terminal: true,
            modes: vec![],
        };
        for actions in [
            vec![Action::Discrete(3), Action::Discrete(0)],
            vec![
                Action::Continuous(vec![0.1, -0.2]),
                Action::Continuous(vec![1.0, 2.0]),
            ],
        ] {
            let original = vec![tr("a", actions.clone()), tr("b", actions)];
            let text = write(&original, &["x", "xdot"]);
            let back = parse(&text, "s").unwrap();
            assert_eq!(back.len(), 2);
            for (o, b) in original.iter().zip(&back) {
                assert_eq!(o.states, b.states, "{text}");
                assert_eq!(o.actions, b.actions);
                assert_eq!(o.rewards, b.rewards);
            }
        }
    }

    #[test]
    fn bad_csv_is_refused_with_the_line() {
        let e = parse("x,action,reward\n1,0,0\n", "a").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.to_string().contains("episode"), "{e}");
        let e = parse("episode,x,action,reward\n0,abc,0,0\n0,1,,\n", "a").unwrap_err();
        assert_eq!(e.to_string(), "line 2: \"abc\" is not a number");
        let e = parse("episode,x,action,reward\n0,1,0\n", "a").unwrap_err();
        assert!(e.to_string().starts_with("line 2: 3 fields"), "{e}");
        assert!(parse("", "a").is_err());
    }
}
