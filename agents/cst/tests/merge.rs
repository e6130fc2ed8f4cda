//! Merging (seed §5.2.2): two noisy demonstrations through the same skills merge into one
//! chain; demonstrations that share only their last skills merge at the end and branch before.
#![allow(clippy::unwrap_used)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use skillbus_cst::synthetic::{Skill, abstraction_models, demonstration};
use skillbus_cst::{
    AlignmentBias, MergeConfig, NoisePrior, Segment, Segmenter, SegmenterConfig, SkillTree,
    StepControl, merge_chains,
};

const VARS: usize = 4;

fn segment(skills: &[Skill], seed: u64) -> Vec<Segment> {
    let inst = demonstration(&mut ChaCha8Rng::seed_from_u64(seed), skills, VARS, 150, 0.3);
    let config = SegmenterConfig {
        seed,
        ..SegmenterConfig::regression(
            100.0,
            NoisePrior::from_variance(0.09, 0.001, 100.0).unwrap(),
        )
    };
    let mut seg = Segmenter::new(abstraction_models(VARS, 2, 5).unwrap(), config).unwrap();
    for (x, &y) in inst.states.iter().zip(&inst.targets) {
        seg.step(x, y).unwrap();
    }
    let segs = seg.segments();
    assert_eq!(
        segs.len(),
        skills.len(),
        "seed {seed}: {:?}",
        seg.changepoints()
    );
    for (s, skill) in segs.iter().zip(skills) {
        assert_eq!(s.model, skill.model);
    }
    segs
}

fn merge_config() -> MergeConfig {
    MergeConfig {
        prior: NoisePrior::from_variance(0.09, 0.001, 100.0).unwrap(),
        require_overlap: true,
    }
}

#[test]
fn demonstrations_through_the_same_skills_merge_into_one_chain() {
    for seed in 0..10u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let skills = [
            Skill::random(&mut rng, 0),
            Skill::random(&mut rng, 2),
            Skill::random(&mut rng, 1),
        ];
        let (a, b) = (segment(&skills, 2 * seed), segment(&skills, 2 * seed + 1));
        let m = merge_chains(&a, &b, &merge_config()).unwrap();
        assert_eq!(m.merged, 3, "seed {seed}: {m:?}");
        let mut tree = SkillTree::new(merge_config());
        tree.add_chain(&a).unwrap();
        let nodes = tree.add_chain(&b).unwrap();
        assert_eq!(tree.nodes().len(), 3, "seed {seed}");
        assert_eq!(nodes, vec![2, 1, 0]);
        assert!(tree.nodes().iter().all(|n| n.members.len() == 2));
        assert_eq!(tree.roots(), vec![0]);
    }
}

#[test]
fn demonstrations_sharing_their_last_skills_branch_before_them() {
    for seed in 0..10u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(2000 + seed);
        let (first_a, first_b) = (Skill::random(&mut rng, 0), Skill::random(&mut rng, 0));
        let shared = [Skill::random(&mut rng, 3), Skill::random(&mut rng, 1)];
        let a = segment(&[first_a, shared[0], shared[1]], 2 * seed);
        let b = segment(&[first_b, shared[0], shared[1]], 2 * seed + 1);
        let m = merge_chains(&a, &b, &merge_config()).unwrap();
        assert_eq!(m.merged, 2, "seed {seed}: {m:?}");
        assert!(m.log_odds[2] <= 0.0);
        let mut tree = SkillTree::new(merge_config());
        assert_eq!(tree.add_chain(&a).unwrap(), vec![2, 1, 0]);
        // b's first skill is a new node under the shared middle skill: a branch.
        assert_eq!(tree.add_chain(&b).unwrap(), vec![3, 1, 0], "seed {seed}");
        assert_eq!(tree.children(Some(1)), vec![2, 3]);
        // A third chain like a merges into a's branch, not b's (all candidates compared).
        let c = segment(&[first_a, shared[0], shared[1]], 100 + seed);
        assert_eq!(tree.add_chain(&c).unwrap(), vec![2, 1, 0], "seed {seed}");
        assert_eq!(tree.nodes()[2].members.len(), 2);
        assert_eq!(tree.nodes()[3].members.len(), 1);
    }
}

#[test]
fn different_models_do_not_merge() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let a = segment(&[Skill::random(&mut rng, 0), Skill::random(&mut rng, 1)], 1);
    let b = segment(&[Skill::random(&mut rng, 0), Skill::random(&mut rng, 2)], 2);
    let m = merge_chains(&a, &b, &merge_config()).unwrap();
    assert_eq!(m.merged, 0);
    assert!(m.log_odds.is_empty());
}

#[test]
fn the_alignment_bias_is_centred_at_earlier_changepoints() {
    // A bias centred at the first segmentation's changepoint states; every changepoint of
    // the first trajectory is such a centre, so its density there is high.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let skills = [Skill::random(&mut rng, 0), Skill::random(&mut rng, 1)];
    let a = segment(&skills, 3);
    let bias = AlignmentBias::from_segments(&a, 0.25).unwrap();
    assert_eq!(bias.centers().len(), 1);
    assert!(bias.log_density(&a[1].start_state) > bias.log_density(&[5.0; VARS]));
    // Segmenting with the bias applied still finds the skills.
    let inst = demonstration(&mut ChaCha8Rng::seed_from_u64(4), &skills, VARS, 150, 0.3);
    let config = SegmenterConfig::regression(
        100.0,
        NoisePrior::from_variance(0.09, 0.001, 100.0).unwrap(),
    );
    let mut seg = Segmenter::new(abstraction_models(VARS, 2, 5).unwrap(), config).unwrap();
    for (x, &y) in inst.states.iter().zip(&inst.targets) {
        let control = StepControl {
            changepoint_log_bias: bias.log_density(x),
            ..StepControl::default()
        };
        seg.step_with(x, y, &control).unwrap();
    }
    assert_eq!(seg.segments().len(), 2);
}
