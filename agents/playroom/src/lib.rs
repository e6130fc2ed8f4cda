//! skillbus-playroom: agents for the Continuous Playroom (seed §4.2.1–4.2.2): options for
//! moving each effector over each object, learned with no abstraction, the correct one given,
//! or one chosen by abstraction selection. No I/O.
