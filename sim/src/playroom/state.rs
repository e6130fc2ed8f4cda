//! The Playroom's entities (three effectors, six objects) and its state vector layout.
//!
//! The state is 20 numbers (see [`Room::to_state`]):
//!
//! | index | variable |
//! |---|---|
//! | 0–5 | `eye_x, eye_y, marker_x, marker_y, hand_x, hand_y` |
//! | 6–15 | `x, y` of the red button, green button, light switch, bell, ball |
//! | 16, 17 | `light`, `music` (exactly `0.0` off or `1.0` on) |
//! | 18, 19 | `monkey_x, monkey_y` |
//!
//! Indices 0–17 are the seed's 18-variable description (§4.2: "we may omit the position of the
//! monkey", which no rule reads); the monkey's position is appended so that a state alone is
//! enough to draw the room (a recording or a dashboard has no other record of the layout).

/// Number of state variables.
pub const STATE_DIM: usize = 20;
/// Index of the light flag.
pub const LIGHT: usize = 16;
/// Index of the music flag.
pub const MUSIC: usize = 17;

/// An effector: something the agent moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Effector {
    Eye,
    Marker,
    Hand,
}

impl Effector {
    /// All effectors, in state order.
    pub const ALL: [Effector; 3] = [Effector::Eye, Effector::Marker, Effector::Hand];

    /// Position in [`Effector::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Effector::Eye => "eye",
            Effector::Marker => "marker",
            Effector::Hand => "hand",
        }
    }

    /// State index of the effector's `x` (its `y` follows).
    pub fn x_index(self) -> usize {
        2 * self.index()
    }
}

/// An object in the room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Object {
    RedButton,
    GreenButton,
    LightSwitch,
    Bell,
    Ball,
    Monkey,
}

impl Object {
    /// All objects, in layout order.
    pub const ALL: [Object; 6] = [
        Object::RedButton,
        Object::GreenButton,
        Object::LightSwitch,
        Object::Bell,
        Object::Ball,
        Object::Monkey,
    ];

    /// The five objects an effector can usefully be over: the task features and the pair
    /// abstractions use these (seed §4.2: 5 objects × 3 effectors).
    pub const FEATURED: [Object; 5] = [
        Object::RedButton,
        Object::GreenButton,
        Object::LightSwitch,
        Object::Bell,
        Object::Ball,
    ];

    /// Position in [`Object::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Object::RedButton => "red_button",
            Object::GreenButton => "green_button",
            Object::LightSwitch => "light_switch",
            Object::Bell => "bell",
            Object::Ball => "ball",
            Object::Monkey => "monkey",
        }
    }

    /// State index of the object's `x` (its `y` follows).
    pub fn x_index(self) -> usize {
        match self {
            Object::Monkey => 18,
            o => 6 + 2 * o.index(),
        }
    }
}

/// The whole Playroom state, structured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Room {
    /// Effector positions, indexed by [`Effector::index`].
    pub effectors: [[f64; 2]; 3],
    /// Object centres, indexed by [`Object::index`].
    pub objects: [[f64; 2]; 6],
    pub light: bool,
    pub music: bool,
}

impl Room {
    pub fn effector(&self, e: Effector) -> [f64; 2] {
        self.effectors[e.index()]
    }

    pub fn object(&self, o: Object) -> [f64; 2] {
        self.objects[o.index()]
    }

    /// The state vector (layout in the module docs).
    pub fn to_state(&self) -> [f64; STATE_DIM] {
        let mut s = [0.0; STATE_DIM];
        for e in Effector::ALL {
            let [x, y] = self.effector(e);
            s[e.x_index()] = x;
            s[e.x_index() + 1] = y;
        }
        for o in Object::ALL {
            let [x, y] = self.object(o);
            s[o.x_index()] = x;
            s[o.x_index() + 1] = y;
        }
        s[LIGHT] = flag(self.light);
        s[MUSIC] = flag(self.music);
        s
    }

    /// The room a state vector describes; `None` if it has the wrong length. A flag is on when
    /// its value is at least 0.5.
    pub fn from_state(state: &[f64]) -> Option<Room> {
        if state.len() != STATE_DIM {
            return None;
        }
        let at = |i: usize| [state[i], state[i + 1]];
        Some(Room {
            effectors: Effector::ALL.map(|e| at(e.x_index())),
            objects: Object::ALL.map(|o| at(o.x_index())),
            light: state[LIGHT] >= 0.5,
            music: state[MUSIC] >= 0.5,
        })
    }
}

fn flag(on: bool) -> f64 {
    if on { 1.0 } else { 0.0 }
}

/// Names of the state variables, in order.
pub fn variable_names() -> Vec<String> {
    let mut names = vec![String::new(); STATE_DIM];
    for e in Effector::ALL {
        names[e.x_index()] = format!("{}_x", e.name());
        names[e.x_index() + 1] = format!("{}_y", e.name());
    }
    for o in Object::ALL {
        names[o.x_index()] = format!("{}_x", o.name());
        names[o.x_index() + 1] = format!("{}_y", o.name());
    }
    names[LIGHT] = "light".to_owned();
    names[MUSIC] = "music".to_owned();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_cover_the_state_once() {
        let mut seen = [0; STATE_DIM];
        for e in Effector::ALL {
            seen[e.x_index()] += 1;
            seen[e.x_index() + 1] += 1;
        }
        for o in Object::ALL {
            seen[o.x_index()] += 1;
            seen[o.x_index() + 1] += 1;
        }
        seen[LIGHT] += 1;
        seen[MUSIC] += 1;
        assert_eq!(seen, [1; STATE_DIM]);
        let names = variable_names();
        assert_eq!(&names[..2], ["eye_x", "eye_y"]);
        assert_eq!(
            &names[14..20],
            ["ball_x", "ball_y", "light", "music", "monkey_x", "monkey_y"]
        );
    }

    #[test]
    fn state_round_trips() {
        let room = Room {
            effectors: [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]],
            objects: [
                [0.15, 0.25],
                [0.35, 0.45],
                [0.55, 0.65],
                [0.75, 0.85],
                [0.2, 0.8],
                [0.9, 0.1],
            ],
            light: true,
            music: false,
        };
        let s = room.to_state();
        assert_eq!(&s[..6], &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
        assert_eq!(&s[14..], &[0.2, 0.8, 1.0, 0.0, 0.9, 0.1]);
        assert_eq!(Room::from_state(&s), Some(room));
        assert_eq!(Room::from_state(&s[..18]), None);
    }
}
