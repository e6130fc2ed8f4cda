//! Where selection options get their [`SelectionSession`]s: a factory called once per option
//! when it is created, so the agent does not care whether sessions run in process
//! ([`local_sessions`]) or in the abstraction-selection service on the bus.

use skillbus_abstraction::{
    LocalSession, SelectionSession, Selector, SelectorConfig, SessionError,
};
use skillbus_sim::playroom::{NUM_ACTIONS, OptionTarget, STATE_DIM};
use skillbus_wire::msg::Abstraction;

/// Opens a selection session for a new option.
pub type SessionFactory =
    Box<dyn FnMut(OptionTarget) -> Result<Box<dyn SelectionSession>, SessionError> + Send>;

/// Sessions run in process by a fresh [`Selector`] over `library` with `config`; each option's
/// selector draws its random features from `config.seed` mixed with the option's place in
/// [`OptionTarget::all`].
pub fn local_sessions(library: Vec<Abstraction>, config: SelectorConfig) -> SessionFactory {
    Box::new(move |target: OptionTarget| {
        let index = OptionTarget::all()
            .iter()
            .position(|t| *t == target)
            .unwrap_or(0) as u64;
        let cfg = SelectorConfig {
            seed: config.seed ^ (index + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            ..config
        };
        let selector = Selector::new(&library, STATE_DIM, NUM_ACTIONS, cfg)?;
        Ok(Box::new(LocalSession::new(selector)) as Box<dyn SelectionSession>)
    })
}
