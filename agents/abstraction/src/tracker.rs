//! One abstraction's side of the selector: σ and the selection basis turn a full state into
//! φ_i(s) (Fig. 4.2 line 8), feeding the open trajectory's statistics and, at each trajectory's
//! end, the sums of §4.1.2.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_learn::{AbstractionMap, FourierBasis};
use skillbus_wire::msg::{Abstraction, FourierSpec};

use crate::error::SelectError;
use crate::statistics::Statistics;
use crate::trajectory::TrajectoryStats;

/// σ_i, Φ_i and the statistics of one abstraction.
#[derive(Debug, Clone)]
pub(crate) struct Tracker {
    map: AbstractionMap,
    basis: FourierBasis,
    /// Draws `StateFeature::Random` values; seeded from the selector's seed and the name, so
    /// the draws do not depend on the abstraction's place in the library.
    rng: ChaCha8Rng,
    abstract_state: Vec<f64>,
    phi: Vec<f64>,
    scratch: Vec<f64>,
    open: TrajectoryStats,
    totals: Statistics,
}

impl Tracker {
    /// Resolves `abs`; `order` replaces its basis order for selection when given.
    pub(crate) fn new(
        abs: &Abstraction,
        state_dim: usize,
        num_actions: usize,
        gamma: f64,
        order: Option<u32>,
        seed: u64,
    ) -> Result<Tracker, SelectError> {
        let invalid = |source| SelectError::InvalidAbstraction {
            name: abs.name.clone(),
            source,
        };
        let map = AbstractionMap::new(abs, state_dim, num_actions).map_err(invalid)?;
        let spec = FourierSpec {
            order: order.unwrap_or(abs.fourier.order),
            kind: abs.fourier.kind,
        };
        let basis = FourierBasis::new(spec, map.bounds().to_vec()).map_err(invalid)?;
        let q = basis.len();
        Ok(Tracker {
            rng: ChaCha8Rng::seed_from_u64(seed ^ fnv1a(abs.name.as_bytes())),
            abstract_state: vec![0.0; map.inputs()],
            phi: vec![0.0; q],
            scratch: Vec::new(),
            open: TrajectoryStats::new(q, gamma),
            totals: Statistics::new(q),
            map,
            basis,
        })
    }

    pub(crate) fn name(&self) -> &str {
        self.map.name()
    }

    pub(crate) fn map(&self) -> &AbstractionMap {
        &self.map
    }

    /// The basis the statistics are over (the selection basis).
    pub(crate) fn spec(&self) -> FourierSpec {
        self.basis.spec()
    }

    pub(crate) fn features(&self) -> usize {
        self.basis.len()
    }

    /// Lines 8–14 for a checked sample.
    pub(crate) fn push(&mut self, state: &[f64], reward: f64, rho: f64) -> Result<(), SelectError> {
        self.map
            .map_into(state, &mut self.abstract_state, &mut self.rng)
            .map_err(|source| SelectError::InvalidAbstraction {
                name: self.map.name().to_owned(),
                source,
            })?;
        self.basis
            .eval_into(&self.abstract_state, &mut self.phi, &mut self.scratch);
        self.open.push(&self.phi, reward, rho);
        Ok(())
    }

    /// Closes the open trajectory into the sums and starts a new one.
    pub(crate) fn end_trajectory(&mut self) {
        self.totals.add_trajectory(&self.open);
        self.open.clear();
    }

    /// Samples of the open (unfinished) trajectory.
    pub(crate) fn open_samples(&self) -> u64 {
        self.open.samples()
    }

    pub(crate) fn open(&self) -> &TrajectoryStats {
        &self.open
    }

    pub(crate) fn totals(&self) -> &Statistics {
        &self.totals
    }
}

/// FNV-1a, a fixed hash (the standard library's is randomised per process).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}
