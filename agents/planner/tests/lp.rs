//! The planner's dynamic programming against the exact solution of its model as a linear
//! program (clarabel): for random learned models, value iteration's V equals the LP's
//! `min Σ V(s)` subject to `V(s) ≥ Q(s, a)` for every offered action (a tried one:
//! −seconds + Σ p(s') V(s'); an untried one: its prior).
#![allow(clippy::unwrap_used)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use proptest::prelude::*;
use skillbus_controllers::EndpointTarget;
use skillbus_planner::{Planner, PlannerConfig, Position, TaskAction, TaskState};

fn state(i: usize) -> TaskState {
    TaskState {
        bits: i as u32,
        position: Position::Free,
        endpoint: EndpointTarget::Withdrawn,
    }
}

/// The LP's values of every state the planner has seen.
fn lp_values(p: &Planner) -> Vec<f64> {
    let states = p.states();
    let n = states.len();
    let index = |s: &TaskState| states.iter().position(|t| t == s);
    // Rows of A x ≤ b, built as dense rows then stored by column.
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for (i, s) in states.iter().enumerate() {
        for a in p.offered(s) {
            let mut row = vec![0.0; n];
            row[i] -= 1.0;
            let b = match p.model().get(s, a) {
                None => -p.prior(*a),
                Some(o) => {
                    for (next, prob) in o.probabilities() {
                        if let Some(j) = next.as_ref().and_then(index) {
                            // A next state that offers nothing is worth 0: no term.
                            if !p.offered(&states[j]).is_empty() {
                                row[j] += prob;
                            }
                        }
                    }
                    o.seconds
                }
            };
            rows.push((row, b));
        }
        if p.offered(s).is_empty() {
            // V(s) = 0: two inequalities.
            let mut up = vec![0.0; n];
            up[i] = 1.0;
            rows.push((up.clone(), 0.0));
            up[i] = -1.0;
            rows.push((up, 0.0));
        }
    }
    let m = rows.len();
    let (mut colptr, mut ri, mut vals) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        for (r, (row, _)) in rows.iter().enumerate() {
            if row[j] != 0.0 {
                ri.push(r);
                vals.push(row[j]);
            }
        }
        colptr.push(ri.len());
    }
    let a = CscMatrix::new(m, n, colptr, ri, vals);
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    let pm = CscMatrix::new(n, n, vec![0; n + 1], vec![], vec![]);
    let q = vec![1.0; n];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .unwrap();
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    assert!(
        matches!(solver.solution.status, SolverStatus::Solved),
        "{:?}",
        solver.solution.status
    );
    solver.solution.x.clone()
}

/// One transition: (state, action, next state or the goal, seconds).
type Step = (usize, u16, Option<usize>, f64);

/// A random experience: the number of states and the transitions.
fn experience() -> impl Strategy<Value = (usize, Vec<Step>)> {
    (2usize..7).prop_flat_map(|n| {
        let step = (
            0..n,
            0u16..3,
            prop::option::weighted(0.8, 0..n),
            1.0f64..120.0,
        );
        (Just(n), prop::collection::vec(step, 1..40))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn value_iteration_equals_the_linear_program((n, steps) in experience(), prior in -500.0f64..0.0) {
        let config = PlannerConfig { untried: prior, tolerance: 1e-10, max_sweeps: 100_000, ..PlannerConfig::default() };
        let mut p = Planner::new(config);
        // Every state offers three navigations and one more that is never tried, so every
        // policy can stop paying (the values are finite).
        for i in 0..n {
            p.offer(state(i), (0..4).map(TaskAction::Navigate).collect());
        }
        for (s, a, next, seconds) in steps {
            p.update(state(s), TaskAction::Navigate(a), next.map(state), seconds);
        }
        let lp = lp_values(&p);
        for (i, s) in p.states().iter().enumerate() {
            let dp = p.value(s);
            prop_assert!((dp - lp[i]).abs() <= 1e-5 * (1.0 + dp.abs()), "state {i}: DP {dp}, LP {}", lp[i]);
        }
    }
}
