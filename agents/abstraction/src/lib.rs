//! skillbus-abstraction: abstraction selection (seed ch. 4, §4.1, Fig. 4.2): picking, from a
//! library, the abstraction a new skill should learn in, from a few sample trajectories. No I/O.
