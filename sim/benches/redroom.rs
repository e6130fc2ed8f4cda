//! The Red Room's control step (physics, rules and perception) and perception alone, on
//! task 1 with default noise.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions, perception};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

fn redroom(c: &mut Criterion) {
    let Some(room) = redroom::builtin("task1") else {
        return;
    };
    let mut env = RedRoom::new(room, RedRoomOptions::default());
    if env.reset(Some(1)).is_err() {
        return;
    }
    // A slow curve with the arm moving: contacts, door and perception all exercised.
    let action = Action::Continuous(vec![0.12, 0.1, 0.01, 0.0, 0.01]);
    let mut seed = 1;
    c.bench_function("redroom/step", |b| {
        b.iter(|| match env.step(&action) {
            Ok(t) if !t.done() => {}
            _ => {
                seed += 1;
                let _ = env.reset(Some(seed));
            }
        })
    });
    let features = env.features().to_vec();
    let mut held = vec![[0.0; 6]; features.len()];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let noise = env.options().noise.sensor;
    c.bench_function("redroom/perception", |b| {
        b.iter(|| {
            std::hint::black_box(perception::observe(
                env.world(),
                &features,
                &mut held,
                noise,
                &mut rng,
            ))
        })
    });
}

criterion_group!(benches, redroom);
criterion_main!(benches);
