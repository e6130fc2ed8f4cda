//! The Playroom's actions and rules (seed §4.2): moving effectors, and what interacting does.
//!
//! Actions `0..12` move an effector 0.05 in one direction, `4·effector + direction` with
//! effectors eye, marker, hand and directions `+x, +y, −x, −y` (Pinball's order); action 12
//! interacts. A move is clamped to the room `[0, 1]²`.
//!
//! Interacting does something only when the eye and the hand are over the same object
//! ([`super::targets`] defines "over"), and then only with the light on, except for the light
//! switch, which works in the dark:
//! * light switch: toggles the light;
//! * green button: turns the music on; red button: turns it off (already on/off: no change);
//! * ball, with the marker over the bell: the ball hits the bell and the bell rings; with the
//!   light on and the music on that frightens the monkey, which squeaks: reward 100 000 and the
//!   episode ends. (The light is necessarily on here, since the ball needs light; in Singh et
//!   al.'s discrete Playroom the monkey cries out in the dark, the seed's version needs light.)
//! * the ball without the marker over the bell, the bell itself, the monkey: nothing.
//!
//! The seed gives the ball no motion and the bell no memory: the ball stays where it is, and a
//! ring with the music off is simply lost. Every step but the squeak costs −1.

use super::state::{Effector, Object, Room};
use super::targets::{is_over, object_under};

/// How far one move takes an effector.
pub const STEP: f64 = 0.05;
/// Number of actions: 3 effectors × 4 directions + interact.
pub const NUM_ACTIONS: usize = 13;
/// Index of the interact action.
pub const INTERACT: u32 = 12;
/// Reward of the step on which the monkey squeaks (it replaces the step cost).
pub const SQUEAK_REWARD: f64 = 100_000.0;
/// Reward of every other step.
pub const STEP_REWARD: f64 = -1.0;

/// A move direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    PlusX,
    PlusY,
    MinusX,
    MinusY,
}

impl Direction {
    pub const ALL: [Direction; 4] = [
        Direction::PlusX,
        Direction::PlusY,
        Direction::MinusX,
        Direction::MinusY,
    ];

    /// `(dx, dy)` of one move.
    pub fn delta(self) -> [f64; 2] {
        match self {
            Direction::PlusX => [STEP, 0.0],
            Direction::PlusY => [0.0, STEP],
            Direction::MinusX => [-STEP, 0.0],
            Direction::MinusY => [0.0, -STEP],
        }
    }

    fn suffix(self) -> &'static str {
        match self {
            Direction::PlusX => "+x",
            Direction::PlusY => "+y",
            Direction::MinusX => "-x",
            Direction::MinusY => "-y",
        }
    }
}

/// A Playroom action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlayAction {
    Move(Effector, Direction),
    Interact,
}

impl PlayAction {
    /// The action with discrete index `a`, if `a < 13`.
    pub fn from_index(a: u32) -> Option<PlayAction> {
        match a {
            INTERACT => Some(PlayAction::Interact),
            0..INTERACT => {
                let e = Effector::ALL[(a / 4) as usize];
                Some(PlayAction::Move(e, Direction::ALL[(a % 4) as usize]))
            }
            _ => None,
        }
    }

    /// The discrete index.
    pub fn index(self) -> u32 {
        match self {
            PlayAction::Interact => INTERACT,
            PlayAction::Move(e, d) => 4 * e.index() as u32 + d as u32,
        }
    }

    /// `eye+x`, …, `hand-y`, `interact`.
    pub fn name(self) -> String {
        match self {
            PlayAction::Interact => "interact".to_owned(),
            PlayAction::Move(e, d) => format!("{}{}", e.name(), d.suffix()),
        }
    }

    /// Names of all 13 actions, by index.
    pub fn names() -> Vec<String> {
        (0..NUM_ACTIONS as u32)
            .filter_map(PlayAction::from_index)
            .map(PlayAction::name)
            .collect()
    }
}

/// What a step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Event {
    /// An effector moved (possibly by less than a step, or not at all, against a wall).
    Moved,
    /// Interact with the eye and the hand not over one object.
    NothingThere,
    /// Interact with an object other than the light switch in the dark: refused.
    Dark(Object),
    LightOn,
    LightOff,
    MusicOn,
    MusicOff,
    /// The ball hit the bell, but the monkey was not frightened (the music is off).
    BellRang,
    /// The ball hit the bell with the light and music on: the monkey squeaks, the episode ends.
    MonkeySqueaked,
    /// Interact with an object that does nothing now (the bell, the monkey, or the ball with the
    /// marker not over the bell).
    NoEffect(Object),
}

impl Event {
    /// The episode ends (absorbing state).
    pub fn terminal(self) -> bool {
        self == Event::MonkeySqueaked
    }

    /// The step's reward.
    pub fn reward(self) -> f64 {
        if self.terminal() {
            SQUEAK_REWARD
        } else {
            STEP_REWARD
        }
    }
}

/// Applies one action to `room`.
pub fn apply(room: &mut Room, action: PlayAction) -> Event {
    match action {
        PlayAction::Move(e, d) => {
            let [dx, dy] = d.delta();
            let p = &mut room.effectors[e.index()];
            p[0] = (p[0] + dx).clamp(0.0, 1.0);
            p[1] = (p[1] + dy).clamp(0.0, 1.0);
            Event::Moved
        }
        PlayAction::Interact => interact(room),
    }
}

fn interact(room: &mut Room) -> Event {
    let Some(object) = object_under(room, Effector::Eye)
        .filter(|&o| object_under(room, Effector::Hand) == Some(o))
    else {
        return Event::NothingThere;
    };
    if object == Object::LightSwitch {
        room.light = !room.light;
        return if room.light {
            Event::LightOn
        } else {
            Event::LightOff
        };
    }
    if !room.light {
        return Event::Dark(object);
    }
    match object {
        Object::GreenButton => {
            room.music = true;
            Event::MusicOn
        }
        Object::RedButton => {
            room.music = false;
            Event::MusicOff
        }
        Object::Ball if is_over(room, Effector::Marker, Object::Bell) => {
            if room.music {
                Event::MonkeySqueaked
            } else {
                Event::BellRang
            }
        }
        other => Event::NoEffect(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirteen_actions_round_trip() {
        let names = PlayAction::names();
        assert_eq!(names.len(), NUM_ACTIONS);
        assert_eq!(
            &names[..5],
            ["eye+x", "eye+y", "eye-x", "eye-y", "marker+x"]
        );
        assert_eq!(names[11], "hand-y");
        assert_eq!(names[12], "interact");
        for a in 0..NUM_ACTIONS as u32 {
            assert_eq!(PlayAction::from_index(a).map(PlayAction::index), Some(a));
        }
        assert_eq!(PlayAction::from_index(13), None);
        assert_eq!(
            PlayAction::from_index(6),
            Some(PlayAction::Move(Effector::Marker, Direction::MinusX))
        );
    }

    #[test]
    fn rewards() {
        assert_eq!(Event::MonkeySqueaked.reward(), 100_000.0);
        assert!(Event::MonkeySqueaked.terminal());
        for e in [
            Event::Moved,
            Event::BellRang,
            Event::Dark(Object::Ball),
            Event::LightOn,
        ] {
            assert_eq!((e.reward(), e.terminal()), (-1.0, false));
        }
    }
}
