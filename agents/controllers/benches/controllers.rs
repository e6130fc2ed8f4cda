//! The navigation controller's step: reading the pose and the feature, the phase logic and the
//! drive law (no QP), on a Red Room task-1 state.

use criterion::{Criterion, criterion_group, criterion_main};
use skillbus_controllers::{Innate, RobotView};
use skillbus_sim::redroom::{self, RedRoom, RedRoomOptions};
use skillbus_wire::Env;

fn navigate(c: &mut Criterion) {
    let Some(room) = redroom::builtin("task1") else {
        return;
    };
    let mut env = RedRoom::new(room, RedRoomOptions::default());
    let Ok(obs) = env.reset(Some(1)) else {
        return;
    };
    let Ok(view) = RobotView::from_spec(env.spec()) else {
        return;
    };
    c.bench_function("controllers/navigate_step", |b| {
        let mut nav = Innate::navigate("button");
        b.iter(|| std::hint::black_box(nav.step(&view, &obs.state, 0.1)));
    });
}

criterion_group!(benches, navigate);
criterion_main!(benches);
