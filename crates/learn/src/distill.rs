//! Distilling a policy into the rules that matter (the paper's Table 1):
//! run the policy's test runs, count the observations its modules meet, and
//! read the preferred action off the most frequent ones.
//!
//! The rule text ([`Distilled::to_text`]) is in the rule-file format of
//! `srmr-control` (3×3 patterns, `#` module, `.` empty, `@` the module, the
//! action after `->` on the middle row), so it loads back as a rule set;
//! probabilities and frequencies sit in `//` comments.
//!
//! A rule file sees only the Moore neighbourhood. When the policy's space
//! has extra bits (the support bit, the far bits of the extended
//! observation), two distilled observations can share one pattern; the
//! later, rarer one is then written commented out (and marked with
//! [`DistilledRule::duplicate_of`]), so that the file still has one rule
//! per pattern and loads back without dead rules.

use crate::config::TestProtocol;
use crate::evaluate::{mean_sd, test_run, PolicyController, TestRun};
use crate::file::PolicyFile;
use crate::policy::Policy;
use crate::space::ObservationSpace;
use rand::Rng;
use serde::Serialize;
use srmr_lattice::{geometric_moves, Action, Controller, Turn, World};
use std::fmt::Write as _;

/// The most frequent observations of a policy's test runs and what the
/// policy does there.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Distilled {
    /// The observation space of the policies (which extra bits exist).
    pub space: ObservationSpace,
    /// 1 for a centralized file, the number of modules for a distributed one.
    pub policies: usize,
    /// Test runs counted, and steps per run.
    pub runs: u64,
    pub steps: usize,
    /// The seed of the test runs (the same runs as `test_policies` with it).
    pub seed: u64,
    /// Mean reward of the counted runs.
    pub mean_reward: f64,
    /// Turns taken in all counted runs, by all modules.
    pub turns: u64,
    /// Distinct observations met at least once.
    pub distinct: usize,
    /// Fraction of all turns whose observation is one of `rules`.
    pub coverage: f64,
    /// The most frequent observations, most frequent first (ties: lower
    /// observation index first). Never more than `distinct`.
    pub rules: Vec<DistilledRule>,
}

/// One frequently met observation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DistilledRule {
    /// Position in the list, from 1 (the "rule 1" of the text).
    pub rank: usize,
    /// Observation index in the policy's space.
    pub observation: usize,
    /// The Moore bits: bit `k - 1` set when position `k` (1 N, 2 NE, 3 E,
    /// 4 SE, 5 S, 6 SW, 7 W, 8 NW) holds a module.
    pub moore: u8,
    /// The support bit, when the space has one.
    pub support: Option<bool>,
    /// The far bits of an extended observation (bit 0 2N, 1 2E, 2 2S, 3 2W).
    pub far: Option<u8>,
    /// The solid bits of a `moore-blocked` observation: bit `k - 1` set
    /// when position `k` is ground or an obstacle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blocked: Option<u8>,
    /// Turns on which a module met this observation.
    pub count: u64,
    /// `count` over all turns.
    pub fraction: f64,
    /// The policy the action comes from: 0 for a centralized file; for a
    /// distributed one, the module whose policy met the observation most
    /// often (ties: lower module).
    pub policy: usize,
    /// The most probable allowed action (ties: lower action index).
    pub action: Action,
    /// Its probability.
    pub probability: f64,
    /// The action is a move that the slide and convex rules never allow
    /// from this neighbourhood (into a module, or with no module to slide
    /// along or pivot on): it always fails and the module stays put, as
    /// with NOP. A policy learned without pre-screening often prefers such
    /// moves where staying is best.
    pub always_fails: bool,
    /// `pi(. | observation)` in action order NOP, N, NE, E, SE, S, SW, W, NW.
    pub probabilities: [f64; 9],
    /// The rank of an earlier rule with the same Moore bits (this one
    /// differs in its extra bits); the rule text comments this rule out.
    pub duplicate_of: Option<usize>,
}

/// Counts the observation of every turn, then lets `inner` choose.
struct Counting<'a, C> {
    inner: C,
    policies: &'a [Policy],
    /// `counts[k][o]`: turns on which policy `k` met observation `o`.
    counts: Vec<Vec<u64>>,
    /// The test's `T`: the steps after it, which only decide the shape
    /// criterion, are not counted.
    steps: usize,
}

impl<C: Controller> Controller for Counting<'_, C> {
    fn choose<R: Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        if turn.t < self.steps {
            // The policy that acts, as `PolicyController` picks it.
            let k = if self.policies.len() == 1 {
                0
            } else {
                turn.module
            };
            self.counts[k][self.policies[k].space.observe(turn)] += 1;
        }
        self.inner.choose(turn, rng)
    }
}

/// Runs the test runs of `file`'s policies in `world` under `protocol`
/// (sampling at the policies' beta, exactly the runs `test_policies` makes
/// with `seed`; the greedy freeze checks are not counted) and distills the
/// `top` most frequently met observations.
///
/// Distributed files are counted over all modules: a row's frequency is the
/// sum over modules, and its action and probabilities are those of the
/// module that met the observation most often (see
/// [`DistilledRule::policy`]).
///
/// Works for any representation (tabular or log-linear), since it only asks
/// the policy for `pi(. | o)`. Panics when `file` has no policies, or
/// distributed ones that are not one per module of the world's start, which
/// [`PolicyFile::read`] refuses.
pub fn distill(
    file: &PolicyFile,
    world: &World,
    protocol: &TestProtocol,
    seed: u64,
    top: usize,
) -> Distilled {
    distill_with(file, world, protocol, seed, top, &mut || {})
}

/// [`distill`], calling `on_run` after each test run (for progress bars).
pub fn distill_with(
    file: &PolicyFile,
    world: &World,
    protocol: &TestProtocol,
    seed: u64,
    top: usize,
    on_run: &mut dyn FnMut(),
) -> Distilled {
    let policies = &file.policies[..];
    let space = policies[0].space;
    let mut sampled = Counting {
        inner: PolicyController::new(policies.to_vec(), false),
        policies,
        counts: policies.iter().map(|p| vec![0; p.space.size()]).collect(),
        steps: protocol.steps,
    };
    let mut greedy = PolicyController::new(policies.to_vec(), true);
    let permute = policies.len() > 1;
    let runs: Vec<TestRun> = (0..protocol.runs)
        .map(|k| {
            let run = test_run(&mut sampled, &mut greedy, world, protocol, seed, permute, k);
            on_run();
            run
        })
        .collect();
    let counts = sampled.counts;

    let size = counts.iter().map(Vec::len).max().unwrap_or(0);
    let total: Vec<u64> = (0..size)
        .map(|o| counts.iter().map(|c| c.get(o).copied().unwrap_or(0)).sum())
        .collect();
    let turns: u64 = total.iter().sum();
    let mut met: Vec<usize> = (0..size).filter(|&o| total[o] > 0).collect();
    let distinct = met.len();
    met.sort_by_key(|&o| (std::cmp::Reverse(total[o]), o));
    met.truncate(top);

    let share = |n: u64| {
        if turns == 0 {
            0.0
        } else {
            n as f64 / turns as f64
        }
    };
    let mut rules: Vec<DistilledRule> = Vec::with_capacity(met.len());
    for o in met {
        // The module that met `o` most often; the first on ties.
        let k = (0..counts.len()).fold(0, |best, k| {
            if counts[k].get(o) > counts[best].get(o) {
                k
            } else {
                best
            }
        });
        let policy = &policies[k];
        let probabilities = policy.probabilities(o);
        let action = policy.greedy(o);
        let moore = policy.space.moore(o).bits();
        let duplicate_of = rules.iter().find(|r| r.moore == moore).map(|r| r.rank);
        rules.push(DistilledRule {
            rank: rules.len() + 1,
            observation: o,
            moore,
            support: policy.space.support.map(|_| policy.space.support_bit(o)),
            far: policy.space.extended.then(|| policy.space.far_bits(o)),
            blocked: policy.space.blocked.then(|| policy.space.blocked_bits(o)),
            count: total[o],
            fraction: share(total[o]),
            policy: k,
            action,
            probability: probabilities[action.index()],
            always_fails: action != Action::Nop
                && !geometric_moves(moore, moore | policy.space.blocked_bits(o)).contains(action),
            probabilities,
            duplicate_of,
        });
    }
    Distilled {
        space,
        policies: policies.len(),
        runs: protocol.runs,
        steps: protocol.steps,
        seed,
        mean_reward: if runs.is_empty() {
            0.0
        } else {
            mean_sd(&runs).0
        },
        turns,
        distinct,
        coverage: share(rules.iter().map(|r| r.count).sum()),
        rules,
    }
}

/// Pattern rows, top first: (row, column) → position 1..=8, 0 the centre.
const LAYOUT: [[usize; 3]; 3] = [[8, 1, 2], [7, 0, 3], [6, 5, 4]];

const FAR_NAMES: [&str; 4] = ["2N", "2E", "2S", "2W"];

impl DistilledRule {
    /// Whether position `k` (1..=8, N clockwise to NW) holds a module.
    fn occupied(&self, k: usize) -> bool {
        (1..=8).contains(&k) && self.moore >> (k - 1) & 1 == 1
    }

    /// Which neighbours hold a module, in the order N, NE, E, SE, S, SW,
    /// W, NW (as `srmr_draw::RulePicture::occupied` takes them).
    pub fn neighbours(&self) -> [bool; 8] {
        std::array::from_fn(|k| self.occupied(k + 1))
    }

    /// A short caption for a picture of the rule: `3. NE  p = 0.93, met
    /// 12.3%`, with a second line for the extra bits that tell rules
    /// sharing a pattern apart: `support bit set` (a clear bit, the usual
    /// case, goes unsaid) and the far cells of an extended observation.
    pub fn caption(&self) -> String {
        let mut caption = format!(
            "{}. {}  p = {:.2}, met {:.1}%",
            self.rank,
            self.action,
            self.probability,
            100.0 * self.fraction
        );
        let extras = self.describe_extras(false);
        if !extras.is_empty() {
            caption.push('\n');
            caption.push_str(&extras);
        }
        caption
    }

    /// The three pattern rows, cells separated by spaces (`# . @`).
    pub fn pattern(&self) -> [String; 3] {
        LAYOUT.map(|row| {
            row.map(|k| match k {
                0 => "@",
                k if self.occupied(k) => "#",
                _ => ".",
            })
            .join(" ")
        })
    }

    /// What the extra bits say, e.g. `support bit set, far: 2N ., 2E #`;
    /// empty when the space has none. Far cells are only listed behind a
    /// face neighbour, the only ones a module can learn about.
    pub fn extras(&self) -> String {
        self.describe_extras(true)
    }

    /// [`extras`](DistilledRule::extras), leaving out a clear support bit
    /// unless `clear_support`.
    fn describe_extras(&self, clear_support: bool) -> String {
        let mut parts = Vec::new();
        match self.support {
            Some(true) => parts.push("support bit set".to_string()),
            Some(false) if clear_support => parts.push("support bit clear".to_string()),
            _ => {}
        }
        if let Some(solid) = self.blocked {
            let names: Vec<&str> = Action::MOVES
                .iter()
                .filter(|a| solid >> (a.index() - 1) & 1 == 1)
                .map(|a| a.name())
                .collect();
            parts.push(if names.is_empty() {
                "solid: none".to_string()
            } else {
                format!("solid: {}", names.join(" "))
            });
        }
        if let Some(far) = self.far {
            let cells: Vec<String> = (0..4)
                .filter(|&j| self.occupied(2 * j + 1))
                .map(|j| {
                    let mark = if far >> j & 1 == 1 { '#' } else { '.' };
                    format!("{} {mark}", FAR_NAMES[j])
                })
                .collect();
            if cells.is_empty() {
                parts.push("far: none observable".into());
            } else {
                parts.push(format!("far: {}", cells.join(", ")));
            }
        }
        parts.join(", ")
    }

    /// `p = 0.93  (met 12.3% of turns)`, then `  always fails: stays put`
    /// for an [`always_fails`](DistilledRule::always_fails) move.
    pub fn annotation(&self) -> String {
        let mut note = format!(
            "p = {:.2}  (met {:.1}% of turns)",
            self.probability,
            100.0 * self.fraction
        );
        if self.always_fails {
            note.push_str("  always fails: stays put");
        }
        note
    }
}

impl Distilled {
    /// The rules as a rule file (see the module docs): a header comment,
    /// then per rule a comment naming it, its 3×3 pattern and `-> ACTION`
    /// with `// p = ...  (met ...% of turns)` beside the middle row. Rules
    /// that repeat an earlier rule's pattern are written commented out.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "// the {} most frequent of the {} observations met in {} test runs of {} steps (seed {}),",
            self.rules.len(),
            self.distinct,
            self.runs,
            self.steps,
            self.seed,
        );
        let _ = writeln!(
            out,
            "// covering {:.1}% of {} turns; mean reward of these runs {:.2}",
            100.0 * self.coverage,
            self.turns,
            self.mean_reward
        );
        if self.policies > 1 {
            let _ = writeln!(
                out,
                "// distributed: counted over {} modules' policies; each action is from the policy that met its observation most often",
                self.policies
            );
        }
        let _ = writeln!(
            out,
            "// as a rule file: a neighbourhood not listed here does NOP"
        );
        for rule in &self.rules {
            out.push('\n');
            let mut title = format!("rule {}: observation {}", rule.rank, rule.observation);
            let extras = rule.extras();
            if !extras.is_empty() {
                let _ = write!(title, " ({extras})");
            }
            if self.policies > 1 {
                let _ = write!(title, ", policy of module {}", rule.policy);
            }
            let prefix = match rule.duplicate_of {
                Some(first) => {
                    let _ = write!(
                        title,
                        ": rule {first}'s pattern, commented out (a rule file sees only the pattern)"
                    );
                    "// "
                }
                None => "",
            };
            let _ = writeln!(out, "// {title}");
            for (r, row) in rule.pattern().iter().enumerate() {
                if r == 1 {
                    let _ = writeln!(
                        out,
                        "{prefix}{row}  -> {:<3}  // {}",
                        rule.action.name(),
                        rule.annotation()
                    );
                } else {
                    let _ = writeln!(out, "{prefix}{row}");
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{LearnConfig, SupportKind};
    use crate::policy::Representation;
    use srmr_control::RuleSet;
    use srmr_lattice::Robot;
    use srmr_lattice::{stream, Observation, Support};

    /// A policy with strong random preferences, so that modules move about.
    fn random_file(space: ObservationSpace, seed: u64) -> PolicyFile {
        let mut policy = Policy::zeros(space, Representation::Tabular, 1.0);
        policy.randomize(3.0, &mut stream(seed, 0));
        let config = LearnConfig {
            modules: 6,
            support: match space.support {
                Some(Support::OneHop) => SupportKind::OneHop,
                Some(Support::MultiHop) => SupportKind::MultiHop,
                None => SupportKind::None,
            },
            ..LearnConfig::default()
        };
        PolicyFile::new(config, seed, vec![policy])
    }

    fn protocol() -> TestProtocol {
        TestProtocol {
            steps: 30,
            runs: 4,
            ..TestProtocol::default()
        }
    }

    #[test]
    fn rows_are_the_most_frequent_observations_in_order() {
        let file = random_file(ObservationSpace::MOORE, 3);
        let start = World::flat(Robot::block(6).unwrap());
        let all = distill(&file, &start, &protocol(), 9, usize::MAX);
        assert_eq!(all.turns, 4 * 30 * 6);
        assert_eq!(all.rules.len(), all.distinct);
        assert_eq!(all.rules.iter().map(|r| r.count).sum::<u64>(), all.turns);
        assert!((all.coverage - 1.0).abs() < 1e-12);
        for pair in all.rules.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            assert!(a.count > b.count || (a.count == b.count && a.observation < b.observation));
        }
        let top = distill(&file, &start, &protocol(), 9, 3);
        assert_eq!(top.rules[..], all.rules[..3]);
        for (i, rule) in top.rules.iter().enumerate() {
            assert_eq!(rule.rank, i + 1);
            let p = file.policies[0].probabilities(rule.observation);
            assert_eq!(rule.probabilities, p);
            assert!(p.iter().all(|&q| q <= rule.probability));
            assert_eq!(rule.support, None);
            assert_eq!(rule.far, None);
            assert_eq!(rule.duplicate_of, None);
        }
        // The same seed, the same runs.
        assert_eq!(distill(&file, &start, &protocol(), 9, 3), top);
        let runs = crate::evaluate::test_policies(&file.policies, &start, &protocol(), 9);
        assert_eq!(top.mean_reward, mean_sd(&runs).0);
    }

    #[test]
    fn text_shows_patterns_and_annotations() {
        let file = random_file(ObservationSpace::MOORE, 5);
        let d = distill(&file, &start_block(), &protocol(), 1, 4);
        let text = d.to_text();
        for rule in &d.rules {
            let [top, middle, bottom] = rule.pattern();
            let line = format!(
                "{middle}  -> {:<3}  // {}",
                rule.action.name(),
                rule.annotation()
            );
            let block = format!("{top}\n{line}\n{bottom}\n");
            assert!(text.contains(&block), "{block:?} in\n{text}");
            assert_eq!(top.len(), 5);
        }
        assert_eq!(text.matches(" @ ").count(), 4);
    }

    fn start_block() -> World {
        World::flat(Robot::block(6).unwrap())
    }

    #[test]
    fn repeated_patterns_are_commented_out() {
        let space = ObservationSpace {
            support: Some(Support::OneHop),
            ..ObservationSpace::MOORE
        };
        let file = random_file(space, 11);
        let d = distill(&file, &start_block(), &protocol(), 2, usize::MAX);
        let dup = d
            .rules
            .iter()
            .find(|r| r.duplicate_of.is_some())
            .expect("a block has modules with and without support");
        let first = &d.rules[dup.duplicate_of.unwrap() - 1];
        assert_eq!(first.moore, dup.moore);
        assert_ne!(first.support, dup.support);
        assert!(first.duplicate_of.is_none() && first.rank < dup.rank);
        // A set support bit allows only NOP.
        let supported = d.rules.iter().find(|r| r.support == Some(true)).unwrap();
        assert_eq!(
            (supported.action, supported.probability),
            (Action::Nop, 1.0)
        );
        let text = d.to_text();
        let [_, middle, _] = dup.pattern();
        assert!(text.contains(&format!("// {middle}  -> {:<3}", dup.action.name())));
        assert!(text.contains("support bit set"));
        // Moore bits are the observation's low bits.
        assert_eq!(Observation::from_bits(dup.moore).bits(), dup.moore);
    }

    #[test]
    fn distributed_rows_name_the_policy() {
        let space = ObservationSpace::MOORE;
        let policies: Vec<Policy> = (0..6)
            .map(|k| random_file(space, k).policies.remove(0))
            .collect();
        let config = LearnConfig {
            modules: 6,
            mode: crate::config::Mode::Distributed,
            ..LearnConfig::default()
        };
        let file = PolicyFile::new(config, 0, policies);
        let d = distill(&file, &start_block(), &protocol(), 4, 5);
        assert_eq!(d.policies, 6);
        assert_eq!(d.turns, 4 * 30 * 6);
        for rule in &d.rules {
            assert_eq!(
                rule.probabilities,
                file.policies[rule.policy].probabilities(rule.observation)
            );
        }
        assert!(d.to_text().contains("policy of module"));
    }

    /// The text loads back as a rule set that takes the distilled action
    /// on every distilled observation (the first rule's, for a repeated
    /// pattern), in a plain Moore space and one with the support bit.
    #[test]
    fn text_loads_back_as_a_rule_set() {
        let spaces = [
            ObservationSpace::MOORE,
            ObservationSpace {
                support: Some(Support::MultiHop),
                ..ObservationSpace::MOORE
            },
            ObservationSpace {
                extended: true,
                blocked: false,
                ..ObservationSpace::MOORE
            },
        ];
        for (s, space) in spaces.into_iter().enumerate() {
            let file = random_file(space, 20 + s as u64);
            let d = distill(&file, &start_block(), &protocol(), 6, 12);
            let text = d.to_text();
            let rules =
                RuleSet::parse(&text, "distilled.rules").unwrap_or_else(|e| panic!("{e}\n{text}"));
            let active: Vec<&DistilledRule> = d
                .rules
                .iter()
                .filter(|r| r.duplicate_of.is_none())
                .collect();
            assert_eq!(rules.rules().len(), active.len());
            for rule in &d.rules {
                let expected = match rule.duplicate_of {
                    None => rule.action,
                    Some(first) => d.rules[first - 1].action,
                };
                assert_eq!(
                    rules.action(Observation::from_bits(rule.moore)),
                    expected,
                    "rule {}\n{text}",
                    rule.rank
                );
            }
            for (parsed, rule) in rules.rules().iter().zip(&active) {
                assert!(parsed
                    .comment
                    .as_deref()
                    .unwrap()
                    .starts_with(&format!("rule {}:", rule.rank)));
            }
        }
    }

    #[test]
    fn moves_that_cannot_happen_are_flagged() {
        // Prefer SE everywhere: a module with a module at SE never gets there;
        // the top front corner of a block pivots on its South neighbour.
        let mut file = random_file(ObservationSpace::MOORE, 1);
        let policy = &mut file.policies[0];
        policy.theta.iter_mut().for_each(|t| *t = 0.0);
        (0..256).for_each(|o| policy.theta[o * 9 + Action::SE.index()] = 10.0);
        let d = distill(&file, &start_block(), &protocol(), 3, usize::MAX);
        assert!(d.rules.iter().all(|r| r.action == Action::SE));
        for rule in &d.rules {
            if rule.occupied(4) {
                assert!(rule.always_fails, "rule {}", rule.rank);
            }
        }
        let corner = d.rules.iter().find(|r| r.moore == 16 | 32 | 64).unwrap();
        assert!(!corner.always_fails);
        assert!(d.to_text().contains("always fails: stays put"));
    }

    #[test]
    fn extra_bits_are_spelled_out() {
        let space = ObservationSpace {
            extended: true,
            blocked: false,
            support: Some(Support::OneHop),
            ..ObservationSpace::MOORE
        };
        let file = random_file(space, 8);
        let d = distill(&file, &start_block(), &protocol(), 2, usize::MAX);
        for rule in &d.rules {
            assert_eq!(
                rule.moore as usize
                    | (rule.far.unwrap() as usize) << 8
                    | (rule.support.unwrap() as usize) << 12,
                rule.observation
            );
            let extras = rule.extras();
            assert!(extras.starts_with("support bit "), "{extras}");
            // A far cell is only listed behind a face neighbour.
            for (j, name) in FAR_NAMES.iter().enumerate() {
                assert_eq!(extras.contains(name), rule.neighbours()[2 * j], "{extras}");
            }
            let caption = rule.caption();
            assert!(caption.starts_with(&format!("{}. {}  p = ", rule.rank, rule.action)));
            let second = caption.lines().nth(1).unwrap();
            assert_eq!(
                second.contains("support bit set"),
                rule.support == Some(true)
            );
            assert!(
                !second.contains("clear") && extras.ends_with(second),
                "{second:?} {extras:?}"
            );
        }
        // The block's top West module: neighbours E and S, and 2E, 2S behind them.
        let top_west = d.rules.iter().find(|r| r.moore == 4 | 8 | 16).unwrap();
        assert!(
            top_west.extras().contains("far: 2E #, 2S ."),
            "{}",
            top_west.extras()
        );
        let moore = distill(
            &random_file(ObservationSpace::MOORE, 8),
            &start_block(),
            &protocol(),
            2,
            1,
        );
        assert_eq!(moore.rules[0].caption().lines().count(), 1);
    }
}
