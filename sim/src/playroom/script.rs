//! A scripted policy that solves every Playroom layout (for tests, demonstrations and the
//! optimal-policy trajectories of seed Fig. 4.5).
//!
//! The sub-goals come in the only order that works: light on (eye and hand over the switch,
//! interact), music on (eye and hand over the green button, interact), marker over the bell,
//! then eye and hand over the ball and interact. Each effector reaches its object by
//! [`toward`], the step-optimal single-target policy; the eye moves before the hand. The whole
//! episode takes the sum of those shortest paths plus three interactions. (That is optimal for
//! each option; the episode could be shortened by a step or two by choosing where inside a disc
//! to stop with the next object in mind.)

use super::rules::PlayAction;
use super::state::{Effector, Object, Room};
use super::targets::{is_over, toward};

/// The scripted action in `room`.
pub fn scripted_action(room: &Room) -> PlayAction {
    let goal = if !room.light {
        Object::LightSwitch
    } else if !room.music {
        Object::GreenButton
    } else if !is_over(room, Effector::Marker, Object::Bell) {
        return toward(room, Effector::Marker, Object::Bell).unwrap_or(PlayAction::Interact);
    } else {
        Object::Ball
    };
    toward(room, Effector::Eye, goal)
        .or_else(|| toward(room, Effector::Hand, goal))
        .unwrap_or(PlayAction::Interact)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::playroom::rules::{Event, apply};

    #[test]
    fn script_reaches_the_squeak_in_order() {
        let mut room = Room {
            effectors: [[0.5, 0.5], [0.1, 0.9], [0.9, 0.1]],
            objects: crate::playroom::layout::fallback_objects(),
            light: false,
            music: false,
        };
        let mut events = Vec::new();
        for _ in 0..500 {
            let a = scripted_action(&room);
            let e = apply(&mut room, a);
            if e != Event::Moved {
                events.push(e);
            }
            if e.terminal() {
                break;
            }
        }
        assert_eq!(
            events,
            [Event::LightOn, Event::MusicOn, Event::MonkeySqueaked]
        );
    }
}
