//! The random start of a Playroom episode: a non-overlapping layout of the six objects and
//! uniformly placed effectors, drawn from a seeded RNG.
//!
//! Objects are discs of radius [`OBJECT_RADIUS`] lying wholly inside the room: centres are drawn
//! uniformly from `[r, 1 − r]²` and a draw closer than [`MIN_SEPARATION`] (= 2r) to an object
//! already placed is rejected and drawn again, so no two discs overlap (seed §4.2: "the objects
//! are arranged randomly in the room so that they do not overlap"). The seed does not say where
//! the effectors start; here each starts uniformly in the whole room `[0, 1]²`, independently
//! of the objects (it may start over one). The light and the music start off, as in the
//! original Playroom (Singh et al., 2004).

use rand::Rng;

use super::state::Room;
use super::targets::OBJECT_RADIUS;

/// Smallest distance between two object centres: the discs may touch but not overlap.
pub const MIN_SEPARATION: f64 = 2.0 * OBJECT_RADIUS;

/// Draws per object before the whole layout is started again.
const DRAWS_PER_OBJECT: usize = 1000;
/// Layout restarts before falling back to [`fallback_objects`].
const RESTARTS: usize = 100;

/// A random start: layout, effector positions, light and music off.
pub fn random_room<R: Rng + ?Sized>(rng: &mut R) -> Room {
    let objects = random_objects(rng);
    let effectors = [(); 3].map(|()| [rng.random::<f64>(), rng.random::<f64>()]);
    Room {
        effectors,
        objects,
        light: false,
        music: false,
    }
}

/// Six non-overlapping object centres.
///
/// With six discs of radius 0.05 in the unit room, five placed discs forbid at most a fifth of
/// the centre square, so a thousand rejections in a row never happen in practice; the restarts
/// and the fallback exist only to make the function total. It returns the same layout for the
/// same RNG state.
pub fn random_objects<R: Rng + ?Sized>(rng: &mut R) -> [[f64; 2]; 6] {
    let (low, high) = (OBJECT_RADIUS, 1.0 - OBJECT_RADIUS);
    'restart: for _ in 0..RESTARTS {
        let mut placed: Vec<[f64; 2]> = Vec::with_capacity(6);
        for _ in 0..6 {
            let fits = (0..DRAWS_PER_OBJECT).find_map(|_| {
                let c = [rng.random_range(low..high), rng.random_range(low..high)];
                placed
                    .iter()
                    .all(|p| distance(*p, c) >= MIN_SEPARATION)
                    .then_some(c)
            });
            match fits {
                Some(c) => placed.push(c),
                None => continue 'restart,
            }
        }
        let mut out = [[0.0; 2]; 6];
        out.copy_from_slice(&placed);
        return out;
    }
    fallback_objects()
}

/// A fixed 3 × 2 grid of centres, used only if rejection sampling keeps failing.
pub fn fallback_objects() -> [[f64; 2]; 6] {
    [
        [0.2, 0.3],
        [0.5, 0.3],
        [0.8, 0.3],
        [0.2, 0.7],
        [0.5, 0.7],
        [0.8, 0.7],
    ]
}

/// Euclidean distance.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Whether a layout is valid: every centre in `[r, 1 − r]²` and no two closer than
/// [`MIN_SEPARATION`].
pub fn is_valid_layout(objects: &[[f64; 2]]) -> bool {
    let inside = |v: f64| (OBJECT_RADIUS..=1.0 - OBJECT_RADIUS).contains(&v);
    objects.iter().all(|c| inside(c[0]) && inside(c[1]))
        && objects.iter().enumerate().all(|(i, a)| {
            objects[i + 1..]
                .iter()
                .all(|b| distance(*a, *b) >= MIN_SEPARATION)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn layouts_are_valid_and_seeded() {
        for seed in 0..200 {
            let a = random_room(&mut ChaCha8Rng::seed_from_u64(seed));
            assert!(is_valid_layout(&a.objects), "seed {seed}: {:?}", a.objects);
            assert!(a.effectors.iter().flatten().all(|v| (0.0..1.0).contains(v)));
            assert!(!a.light && !a.music);
            assert_eq!(a, random_room(&mut ChaCha8Rng::seed_from_u64(seed)));
        }
        let a = random_room(&mut ChaCha8Rng::seed_from_u64(1));
        let b = random_room(&mut ChaCha8Rng::seed_from_u64(2));
        assert_ne!(a.objects, b.objects);
        assert!(is_valid_layout(&fallback_objects()));
    }

    #[test]
    fn validity_check_catches_overlap_and_walls() {
        let mut objects = fallback_objects();
        objects[1] = [objects[0][0] + 0.09, objects[0][1]];
        assert!(!is_valid_layout(&objects));
        let mut objects = fallback_objects();
        objects[5] = [0.97, 0.7];
        assert!(!is_valid_layout(&objects));
    }
}
