//! Playroom agent speed: 1000 agent steps (task-level Sarsa(λ) over 1320 × (13 + options)
//! weights, the running option's Sarsa(λ), and the simulator step) for each option kind,
//! after a warm-up episode that creates the options.

use std::fmt::Debug;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use skillbus_playroom::{OptionKind, PlayroomAgent, PlayroomConfig, local_sessions};
use skillbus_sim::playroom::{Playroom, PlayroomOptions};
use skillbus_wire::Env;
use skillbus_wire::msg::Action;

/// Steps per iteration.
const BATCH: u64 = 1000;

fn ok<T, E: Debug>(r: Result<T, E>) -> T {
    match r {
        Ok(v) => v,
        Err(e) => panic!("{e:?}"),
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("playroom_agent");
    group.throughput(Throughput::Elements(BATCH));
    group.sample_size(10);
    for kind in [
        OptionKind::None,
        OptionKind::Given,
        OptionKind::Optimal,
        OptionKind::Selection,
    ] {
        let mut env = Playroom::new(PlayroomOptions {
            seed: 1,
            max_steps: None,
        });
        let cfg = PlayroomConfig {
            max_steps: 20_000,
            ..PlayroomConfig::default()
        };
        let sessions = (kind == OptionKind::Selection)
            .then(|| local_sessions(env.spec().abstractions.clone(), cfg.selection.selector));
        let mut agent = ok(PlayroomAgent::new(env.spec(), kind, cfg, 1, sessions));
        ok(agent.episode(&mut env, None));
        let obs = ok(env.reset(None));
        let mut a = ok(agent.begin(&obs.state));
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                for _ in 0..BATCH {
                    let tr = ok(env.step(&Action::Discrete(a)));
                    a = match ok(agent.observe(tr.reward, &tr.next_state, tr.terminal, false)) {
                        Some(next) => next,
                        None => {
                            agent.end_episode();
                            let obs = ok(env.reset(None));
                            ok(agent.begin(&obs.state))
                        }
                    };
                }
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
