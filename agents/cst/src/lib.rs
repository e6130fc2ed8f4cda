//! skillbus-cst: CST (seed ch. 5): segmenting trajectories into chains of skills by online MAP
//! changepoint detection, and merging chains into skill trees. No I/O.
