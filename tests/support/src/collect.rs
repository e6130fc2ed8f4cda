//! A subscriber that keeps every value put on a key expression, to look at and wait on.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use skillbus_bus::endpoints::{Subscriber, Update};
use skillbus_bus::{Bus, Message};

/// What a [`collect`] subscriber has heard, in arrival order.
#[derive(Debug)]
pub struct Collected<T> {
    values: Arc<Mutex<Vec<T>>>,
    subscriber: Subscriber<T>,
}

impl<T: Clone> Collected<T> {
    /// Everything heard so far.
    pub fn all(&self) -> Vec<T> {
        self.values.lock().unwrap().clone()
    }

    pub fn len(&self) -> usize {
        self.values.lock().unwrap().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Samples on the key that could not be decoded as `T`.
    pub fn bad_messages(&self) -> u64 {
        self.subscriber.bad_messages()
    }

    /// Waits until `done` holds of what was heard; panics with `what` after `timeout`.
    pub fn wait_until(&self, what: &str, timeout: Duration, done: impl Fn(&[T]) -> bool) -> Vec<T> {
        crate::eventually(what, timeout, || {
            let v = self.values.lock().unwrap();
            done(&v).then(|| v.clone())
        })
    }
}

/// Subscribes on `key` and keeps every put value (deletes are ignored).
pub fn collect<T: Message + Clone + Send + 'static>(bus: &Bus, key: String) -> Collected<T> {
    let values: Arc<Mutex<Vec<T>>> = Arc::default();
    let sink = values.clone();
    let subscriber = bus
        .subscribe::<T, _>(key, move |u| {
            if let Update::Put { value, .. } = u {
                sink.lock().unwrap().push(value);
            }
        })
        .unwrap();
    Collected { values, subscriber }
}
