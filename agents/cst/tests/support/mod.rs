//! Shared fixture of the CST skill tests: segmentation parameters and two demonstrations through
//! three known skills over a 4-variable state.
#![allow(dead_code)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_cst::synthetic::{Skill, located_demonstration};
use skillbus_wire::msg::{FourierKind, FourierSpec, SegmentParams, Trajectory};

pub const VARS: usize = 4;
pub const GAMMA: f64 = 0.9;

pub fn params() -> SegmentParams {
    SegmentParams {
        segment_order: 2,
        merge: Some(FourierSpec {
            order: 5,
            kind: FourierKind::Full,
        }),
        expected_length: 100.0,
        max_particles: 100,
        kept_particles: 50,
        noise_variance: 0.09,
        noise_scale: 0.001,
        weight_scale: 100.0,
        noise_prior: Default::default(),
        merge_prior: None,
        gamma: GAMMA,
        alignment_variance: Some(0.25),
        require_overlap: true,
        seed: 3,
    }
}

pub fn skills(seed: u64) -> Vec<Skill> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    vec![
        Skill::random(&mut rng, 0),
        Skill::random(&mut rng, 2),
        Skill::random(&mut rng, 1),
    ]
}

pub fn demos(skills: &[Skill], seed: u64) -> Vec<Trajectory> {
    (0..2)
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed * 10 + i);
            located_demonstration(&mut rng, skills, VARS, 150, 0.3, GAMMA, &format!("d{i}")).0
        })
        .collect()
}
