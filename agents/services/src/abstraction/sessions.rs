//! The open selection sessions of a service: one [`Selector`] per session id with the setup
//! it was opened with, dropped after an idle timeout, and at most a fixed number at a time, so
//! the service never grows without bound.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use skillbus_bus::msg::SelectionSetup;

use skillbus_abstraction::Selector;

/// One open session.
#[derive(Debug)]
pub struct Session {
    pub setup: SelectionSetup,
    pub selector: Selector,
    last_used: Instant,
}

/// Sessions by id.
#[derive(Debug)]
pub struct Sessions {
    open: HashMap<String, Session>,
    idle_timeout: Duration,
    max: usize,
    opened: u64,
    expired: u64,
}

impl Sessions {
    pub fn new(idle_timeout: Duration, max: usize) -> Sessions {
        Sessions {
            open: HashMap::new(),
            idle_timeout,
            max,
            opened: 0,
            expired: 0,
        }
    }

    /// Drops every session idle for longer than the timeout at `now`.
    pub fn expire(&mut self, now: Instant) {
        let timeout = self.idle_timeout;
        let before = self.open.len();
        self.open
            .retain(|_, s| now.saturating_duration_since(s.last_used) <= timeout);
        let dropped = before - self.open.len();
        if dropped > 0 {
            self.expired += dropped as u64;
            tracing::info!("dropped {dropped} selection sessions idle for over {timeout:?}");
        }
    }

    /// Session `id`, marked used at `now`.
    pub fn get_mut(&mut self, id: &str, now: Instant) -> Option<&mut Session> {
        let s = self.open.get_mut(id)?;
        s.last_used = now;
        Some(s)
    }

    /// Stores a new session; refused (with the reason) when the table is full.
    pub fn insert(
        &mut self,
        id: String,
        setup: SelectionSetup,
        selector: Selector,
        now: Instant,
    ) -> Result<(), String> {
        if !self.open.contains_key(&id) {
            self.check_room()?;
            self.opened += 1;
        }
        self.open.insert(
            id,
            Session {
                setup,
                selector,
                last_used: now,
            },
        );
        Ok(())
    }

    /// Refuses (with the reason) when no new session fits.
    pub fn check_room(&self) -> Result<(), String> {
        if self.open.len() >= self.max {
            return Err(format!(
                "too many open selection sessions ({}); finish some, or wait for idle ones to expire after {:?}",
                self.max, self.idle_timeout
            ));
        }
        Ok(())
    }

    pub fn remove(&mut self, id: &str) -> Option<Session> {
        self.open.remove(id)
    }

    pub fn len(&self) -> usize {
        self.open.len()
    }

    /// Sessions opened so far.
    pub fn opened(&self) -> u64 {
        self.opened
    }

    /// Sessions dropped for idleness so far.
    pub fn expired(&self) -> u64 {
        self.expired
    }

    pub fn idle_timeout(&self) -> Duration {
        self.idle_timeout
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use skillbus_bus::msg::{
        Abstraction, FourierKind, FourierSpec, LibrarySource, SelectionParams, StateFeature,
    };

    fn setup() -> (SelectionSetup, Selector) {
        let lib = vec![Abstraction {
            name: "x".into(),
            features: vec![StateFeature::Var(0)],
            bounds: vec![(0.0, 1.0)],
            actions: None,
            fourier: FourierSpec {
                order: 1,
                kind: FourierKind::Full,
            },
        }];
        let sel =
            Selector::new(&lib, 1, 1, skillbus_abstraction::SelectorConfig::default()).unwrap();
        let setup = SelectionSetup {
            library: LibrarySource::Inline(lib),
            state_dim: None,
            num_actions: None,
            params: SelectionParams::default(),
        };
        (setup, sel)
    }

    #[test]
    fn idle_sessions_expire_and_the_table_is_bounded() {
        let t0 = Instant::now();
        let mut s = Sessions::new(Duration::from_secs(10), 2);
        let (setup, sel) = setup();
        s.insert("a".into(), setup.clone(), sel.clone(), t0)
            .unwrap();
        s.insert("b".into(), setup.clone(), sel.clone(), t0)
            .unwrap();
        let full = s
            .insert("c".into(), setup.clone(), sel.clone(), t0)
            .unwrap_err();
        assert!(
            full.contains("too many open selection sessions (2)"),
            "{full}"
        );
        assert!(s.check_room().is_err());
        // "a" is used at 8 s, so only "b" is idle for over 10 s at 12 s.
        assert!(s.get_mut("a", t0 + Duration::from_secs(8)).is_some());
        s.expire(t0 + Duration::from_secs(12));
        assert_eq!((s.len(), s.expired(), s.opened()), (1, 1, 2));
        assert!(s.get_mut("b", t0).is_none());
        s.insert("c".into(), setup, sel, t0).unwrap();
        assert!(s.remove("c").is_some() && s.len() == 1);
        s.expire(t0 + Duration::from_secs(19));
        assert_eq!(s.len(), 0);
    }
}
