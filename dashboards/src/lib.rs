//! skillbus-dashboards: static figures (learning curves, trajectories, heatmaps) and dashboards.

pub mod figures;
