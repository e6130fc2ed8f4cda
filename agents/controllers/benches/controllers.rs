//! The navigation controller's step: reading the pose and the feature, the phase logic and the
//! drive law (no QP), on a Red Room task-1 state; the time includes cloning a fresh controller.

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
    // A fresh controller each time (its clock would otherwise run out on the one state).
    let proto = Innate::navigate("button");
    c.bench_function("controllers/navigate_step", |b| {
        b.iter(|| {
            let mut nav = proto.clone();
            std::hint::black_box(nav.step(&view, &obs.state, 0.1))
        })
    });
}

criterion_group!(benches, navigate);
criterion_main!(benches);
