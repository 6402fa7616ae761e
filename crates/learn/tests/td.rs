//! Q-learning and Sarsa (SPEC 7, paper section 4.2.1): a module's
//! transition runs from its observation at one turn to its observation at its
//! next turn, with its own East displacement as the reward; the last
//! transition of an episode is terminal (no bootstrap).

use rand::{Rng, RngExt};
use srmr_lattice::{stream, Action, Controller, Episode, Robot, Turn, TurnOrder};
use srmr_learn::{boltzmann, sample, ObservationSpace, TdKind, TdLearner};

// Moore observation indices (position k is bit k-1).
const N: usize = 1;
const E: usize = 4;
const S: usize = 16;

fn q(o: usize, a: Action) -> usize {
    o * 9 + a.index()
}

/// Two modules side by side, fixed order, two steps. Q values of 50 make the
/// choices certain (every other action has probability ~e^-50), so the
/// whole episode can be followed by hand:
///
/// step 0: module 0 at (0,0) sees E, rolls NE to (1,1);
///         module 1 at (1,0) now sees N, waits (NOP);
/// step 1: module 0 at (1,1) sees S, rolls SE to (2,0), reward 1 for its
///         first transition; module 1 at (1,0) sees E, rolls NE to (2,1),
///         reward 0 for its first transition.
#[test]
fn two_modules_by_hand() {
    let (alpha, gamma) = (0.5, 0.9);
    for kind in [TdKind::QLearning, TdKind::Sarsa] {
        let mut q0 = vec![0.0; 256 * 9];
        q0[q(E, Action::NE)] = 50.0;
        q0[q(N, Action::Nop)] = 50.0;
        q0[q(S, Action::SE)] = 50.0;
        let mut td = TdLearner::new(kind, ObservationSpace::MOORE, q0, gamma);
        let mut robot = Robot::block(2).unwrap();
        let episode = Episode {
            steps: 2,
            order: TurnOrder::Fixed,
        };
        let result = td.learn(&mut robot, &episode, alpha, 1.0, &mut stream(1, 0));
        assert_eq!(result.modules, [2.0, 1.0]);

        // Step 1, module 0: (E, NE) -> S with reward 1. The bootstrap is
        // max_a Q(S, a) = Q(S, SE) = 50 for Q-learning, and Q(S, SE) = 50
        // for Sarsa (SE is taken): target 1 + 0.9 * 50 = 46, Q(E, NE) =
        // 50 + 0.5 * (46 - 50) = 48.
        // Step 1, module 1: (N, NOP) -> E with reward 0, bootstrap Q(E, NE) =
        // 48 (just updated): target 43.2, Q(N, NOP) = 50 + 0.5 * (43.2 - 50) = 46.6.
        // End, module 0: (S, SE) terminal with reward 1: 50 + 0.5 * (1 - 50) = 25.5.
        // End, module 1: (E, NE) terminal with reward 1: 48 + 0.5 * (1 - 48) = 24.5.
        let want = [
            ((E, Action::NE), 24.5),
            ((N, Action::Nop), 46.6),
            ((S, Action::SE), 25.5),
        ];
        for ((o, a), v) in want {
            assert!(
                (td.q[q(o, a)] - v).abs() < 1e-12,
                "{kind:?}: Q({o}, {a:?}) = {}, want {v}",
                td.q[q(o, a)]
            );
        }
        // Nothing else was visited, so nothing else changed.
        let changed = td.q.iter().filter(|&&v| v != 0.0).count();
        assert_eq!(changed, 3, "{kind:?}");
    }
}

/// One turn as the learner saw it.
#[derive(Clone, Copy)]
struct Step {
    module: usize,
    o: usize,
    a: Action,
    x: i32,
}

/// At beta = 0 the learner's Boltzmann choice is uniform over the allowed
/// actions whatever Q is, so this recorder, drawing the same way from the
/// same random numbers, lives exactly the learner's episode.
struct Recorder {
    space: ObservationSpace,
    steps: Vec<Step>,
}

impl Controller for Recorder {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        let o = self.space.observe(turn);
        let a = sample(&boltzmann(&[0.0; 9], 0.0, self.space.allowed(o)), rng);
        self.steps.push(Step {
            module: turn.module,
            o,
            a,
            x: turn.cell().x,
        });
        a
    }
}

/// The update rules of SPEC 7 applied to a recorded episode, written out
/// plainly: each module's transitions in turn order, bootstrapping on the
/// greedy value over the allowed actions (Q-learning) or on the value of the
/// action taken next (Sarsa), and a terminal update at the end.
fn replay(
    kind: TdKind,
    space: &ObservationSpace,
    q: &mut [f64],
    steps: &[Step],
    end: &[i32],
    alpha: f64,
    gamma: f64,
) {
    let mut last: Vec<Option<Step>> = vec![None; end.len()];
    for s in steps {
        if let Some(p) = last[s.module] {
            let next = match kind {
                TdKind::QLearning => space
                    .allowed(s.o)
                    .iter()
                    .map(|b| q[s.o * 9 + b.index()])
                    .fold(f64::NEG_INFINITY, f64::max),
                TdKind::Sarsa => q[s.o * 9 + s.a.index()],
            };
            let target = (s.x - p.x) as f64 + gamma * next;
            let k = p.o * 9 + p.a.index();
            q[k] += alpha * (target - q[k]);
        }
        last[s.module] = Some(*s);
    }
    for (m, p) in last.iter().enumerate() {
        if let Some(p) = p {
            let k = p.o * 9 + p.a.index();
            q[k] += alpha * ((end[m] - p.x) as f64 - q[k]);
        }
    }
}

#[test]
fn episodes_match_the_update_rule() {
    let (alpha, gamma) = (0.3, 0.9);
    let spaces = [
        ObservationSpace::MOORE,
        ObservationSpace {
            prescreen: true,
            ..ObservationSpace::MOORE
        },
    ];
    for space in spaces {
        for (n, order, seed) in [
            (3, TurnOrder::Fixed, 1),
            (4, TurnOrder::Shuffled, 2),
            (5, TurnOrder::Random, 3),
        ] {
            let start = Robot::block(n).unwrap();
            let episode = Episode { steps: 12, order };
            // Random initial values, so that bootstraps matter and the two
            // rules (and a max over all actions instead of the allowed ones)
            // give different answers.
            let mut rng = stream(seed, 0);
            let q0: Vec<f64> = (0..space.size() * 9)
                .map(|_| rng.random::<f64>() * 4.0 - 2.0)
                .collect();

            let mut recorder = Recorder {
                space,
                steps: Vec::new(),
            };
            let mut robot = start.clone();
            let recorded = episode.run(&mut robot, &mut recorder, &mut stream(seed, 1), &mut ());
            let end: Vec<i32> = robot.cells().iter().map(|c| c.x).collect();
            assert!(recorder.steps.iter().any(|s| s.a != Action::Nop));

            let mut learned = Vec::new();
            for kind in [TdKind::QLearning, TdKind::Sarsa] {
                let mut td = TdLearner::new(kind, space, q0.clone(), gamma);
                let result = td.learn(
                    &mut start.clone(),
                    &episode,
                    alpha,
                    0.0,
                    &mut stream(seed, 1),
                );
                assert_eq!(
                    result,
                    recorded.east_rewards(),
                    "the learner lived the recorded episode"
                );
                let mut want = q0.clone();
                replay(kind, &space, &mut want, &recorder.steps, &end, alpha, gamma);
                for (k, (got, want)) in td.q.iter().zip(&want).enumerate() {
                    assert!(
                        (got - want).abs() < 1e-12,
                        "{kind:?} {space:?} n={n}: Q[{k}] = {got}, want {want}"
                    );
                }
                // Only the (o, a) pairs that were taken changed.
                for (k, (got, initial)) in td.q.iter().zip(&q0).enumerate() {
                    let taken = recorder.steps.iter().any(|s| s.o * 9 + s.a.index() == k);
                    assert!(
                        taken || got == initial,
                        "Q[{k}] changed without being taken"
                    );
                }
                learned.push(td.q);
            }
            assert_ne!(learned[0], learned[1], "Q-learning and Sarsa differ");
        }
    }
}
