//! skillbus-chaining: skill chaining (seed ch. 3, §3.2–3.3.1): options created to reach target
//! events, chained and branched into skill trees. No I/O.
