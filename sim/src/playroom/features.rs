//! The Playroom's task features and abstraction library (seed §4.2, §4.2.1, §4.2.2).
//!
//! **30 differences.** For each of the 5 featured objects (the monkey is left out: nothing
//! moves an effector to it) and each of the 3 effectors, `Δx = effector_x − object_x` and
//! `Δy = effector_y − object_y`: 5 × 3 × 2 = 30, ordered effector-major then object then
//! coordinate (`eye−red Δx, eye−red Δy, eye−green Δx, …, hand−ball Δy`), so pair `p` of
//! [`OptionTarget::all`] owns differences `2p` and `2p + 1`.
//!
//! **120 task features.** The 30 differences once for each of the four light/music settings
//! `k = 2·light + music` (off/off, off/on, on/off, on/on): feature `30k + d` is difference `d`
//! while the light and music are in setting `k`, and [`GATED_OFF`] otherwise
//! ([`StateFeature::Gated`], one gate on the light inside one on the music). Exactly 30 of the
//! 120 are live in any state.
//!
//! **Bounds.** Effectors lie in `[0, 1]` and object centres in `[0.05, 0.95]`, so a difference
//! lies in `[−0.95, 0.95]`; every feature is declared over `[−1, 1]`. A gated-off feature takes
//! the low bound −1, a value no live difference reaches: scaled to `[0, 1]` it is 0, where every
//! Fourier term `cos(π c x)` is 1, so the features of inactive settings add a constant per
//! setting (a per-setting bias) instead of aliasing a real position such as "right over it".
//!
//! **17 abstractions** (seed §4.2.1): the 15 effector–object pairs (Δx and Δy of the pair,
//! full 10th-order Fourier basis, 121 terms), a random abstraction (two uniform random
//! features, same basis) and the null abstraction (all 120 task features, 10th-order
//! independent basis, 1320 terms, the overall task's representation of §4.2.2). None restricts
//! the actions: the seed's Playroom abstractions are state abstractions only.

use skillbus_wire::msg::{Abstraction, FourierKind, FourierSpec, StateFeature};

use super::state::{Effector, LIGHT, MUSIC, Object};
use super::targets::OptionTarget;

/// Number of effector–object differences.
pub const DIFFERENCES: usize = 30;
/// Number of task features: 4 light/music settings × 30 differences.
pub const TASK_FEATURES: usize = 4 * DIFFERENCES;
/// Number of abstractions in the library: 15 pairs, random, null.
pub const LIBRARY_SIZE: usize = 17;
/// Declared bounds of every difference and task feature.
pub const DIFF_BOUNDS: (f64, f64) = (-1.0, 1.0);
/// Value of a task feature whose light/music setting is not the current one.
pub const GATED_OFF: f64 = -1.0;

/// Fourier basis of the overall task and of the null abstraction: 10th-order independent.
pub const TASK_FOURIER: FourierSpec = FourierSpec {
    order: 10,
    kind: FourierKind::Independent,
};
/// Fourier basis of an option learning with its own two-feature abstraction: full 10th order.
pub const OPTION_FOURIER: FourierSpec = FourierSpec {
    order: 10,
    kind: FourierKind::Full,
};

/// `[Δx, Δy]` of effector `e` and object `o`: `state[e] − state[o]`.
pub fn pair_differences(e: Effector, o: Object) -> [StateFeature; 2] {
    let (ex, ox) = (e.x_index() as u32, o.x_index() as u32);
    [
        StateFeature::Diff(ex, ox),
        StateFeature::Diff(ex + 1, ox + 1),
    ]
}

/// The 30 differences, in the order of the module docs.
pub fn differences() -> Vec<StateFeature> {
    OptionTarget::all()
        .into_iter()
        .flat_map(|t| pair_differences(t.effector, t.object))
        .collect()
}

/// The light/music setting `k = 2·light + music` of a state, if its flags are 0 or 1.
pub fn setting(state: &[f64]) -> Option<usize> {
    let flag = |v: f64| {
        if v == 0.0 {
            Some(0)
        } else if v == 1.0 {
            Some(1)
        } else {
            None
        }
    };
    Some(2 * flag(*state.get(LIGHT)?)? + flag(*state.get(MUSIC)?)?)
}

/// The 120 task features, in the order of the module docs.
pub fn task_features() -> Vec<StateFeature> {
    let diffs = differences();
    (0..4)
        .flat_map(|k: usize| {
            let (light, music) = ((k / 2) as f64, (k % 2) as f64);
            diffs.iter().map(move |d| {
                let lit = StateFeature::gated_eq(d.clone(), LIGHT as u32, light, GATED_OFF);
                StateFeature::gated_eq(lit, MUSIC as u32, music, GATED_OFF)
            })
        })
        .collect()
}

/// The task features evaluated directly (without an abstraction map); `None` for a state of the
/// wrong length or with flags other than 0 and 1.
pub fn task_feature_values(state: &[f64]) -> Option<Vec<f64>> {
    if state.len() != super::state::STATE_DIM {
        return None;
    }
    let k = setting(state)?;
    let mut out = vec![GATED_OFF; TASK_FEATURES];
    for (d, f) in differences().iter().enumerate() {
        if let StateFeature::Diff(a, b) = f {
            out[DIFFERENCES * k + d] = state[*a as usize] - state[*b as usize];
        }
    }
    Some(out)
}

/// The abstraction of an option target: its pair's Δx and Δy, full 10th-order basis.
pub fn pair_abstraction(target: OptionTarget) -> Abstraction {
    Abstraction {
        name: target.name(),
        features: pair_differences(target.effector, target.object).to_vec(),
        bounds: vec![DIFF_BOUNDS; 2],
        actions: None,
        fourier: OPTION_FOURIER,
    }
}

/// Two uniform random features over `[0, 1]`, full 10th-order basis.
pub fn random_abstraction() -> Abstraction {
    Abstraction {
        name: "random".to_owned(),
        features: vec![StateFeature::Random; 2],
        bounds: vec![(0.0, 1.0); 2],
        actions: None,
        fourier: OPTION_FOURIER,
    }
}

/// The null abstraction: all 120 task features, 10th-order independent basis.
pub fn null_abstraction() -> Abstraction {
    Abstraction {
        name: "null".to_owned(),
        features: task_features(),
        bounds: vec![DIFF_BOUNDS; TASK_FEATURES],
        actions: None,
        fourier: TASK_FOURIER,
    }
}

/// What an option learns over "without an abstraction" (seed §4.2.2): the 30 differences with
/// the light and music dropped, 10th-order independent basis (330 terms). Not in the library.
pub fn differences_abstraction() -> Abstraction {
    Abstraction {
        name: "differences".to_owned(),
        features: differences(),
        bounds: vec![DIFF_BOUNDS; DIFFERENCES],
        actions: None,
        fourier: TASK_FOURIER,
    }
}

/// The 17 abstractions: the 15 pairs in [`OptionTarget::all`] order, then `random`, then
/// `null`.
pub fn abstraction_library() -> Vec<Abstraction> {
    let mut library: Vec<Abstraction> = OptionTarget::all()
        .into_iter()
        .map(pair_abstraction)
        .collect();
    library.push(random_abstraction());
    library.push(null_abstraction());
    library
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_names() {
        assert_eq!(differences().len(), 30);
        assert_eq!(task_features().len(), 120);
        let lib = abstraction_library();
        assert_eq!(lib.len(), LIBRARY_SIZE);
        assert_eq!(lib[0].name, "eye-red_button");
        assert_eq!(lib[5].name, "marker-red_button");
        assert_eq!(lib[15].name, "random");
        assert_eq!(lib[16].name, "null");
        for a in &lib {
            assert_eq!(a.bounds.len(), a.features.len(), "{}", a.name);
        }
        assert_eq!(TASK_FOURIER.num_features(120), Some(1320));
        assert_eq!(OPTION_FOURIER.num_features(2), Some(121));
        assert_eq!(TASK_FOURIER.num_features(30), Some(330));
    }

    #[test]
    fn pair_and_gate_indices() {
        // Hand (x at 4) and ball (x at 14).
        let hand_ball = pair_differences(Effector::Hand, Object::Ball);
        assert_eq!(
            hand_ball,
            [StateFeature::Diff(4, 14), StateFeature::Diff(5, 15)]
        );
        assert_eq!(differences()[28..], hand_ball);
        // Feature 30·2 + 0: eye − red Δx while the light is on and the music off.
        let f = &task_features()[60];
        assert_eq!(
            f.to_string(),
            "((s0-s6 if s16 in [1, 1] else -1) if s17 in [0, 0] else -1)"
        );
        assert_eq!(f.variables(), vec![0, 6, 16, 17]);
    }

    #[test]
    fn setting_of_flags() {
        let mut s = [0.0; 20];
        assert_eq!(setting(&s), Some(0));
        s[MUSIC] = 1.0;
        assert_eq!(setting(&s), Some(1));
        s[LIGHT] = 1.0;
        assert_eq!(setting(&s), Some(3));
        s[LIGHT] = 0.5;
        assert_eq!(setting(&s), None);
        assert_eq!(task_feature_values(&s), None);
        assert_eq!(task_feature_values(&s[..19]), None);
    }
}
