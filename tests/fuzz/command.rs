//! Generated command lines: every command with every flag, values small
//! and valid, zero, past every limit, or not numbers; input files mutated,
//! missing or folders; outputs that exist, are folders, or name one file twice.

use crate::mutate::{cheap_numbers, edit, mutate_with, Edit};
use crate::seeds::{copy_dir, seeds, Seeds};
use proptest::prelude::*;
use std::path::Path;

#[rustfmt::skip]
const KEYS: &[&str] = &[
    "learner", "modules", "episodes", "steps", "order", "mode", "observation", "prescreen",
    "support", "init", "init_scale", "partial_policy", "partial_strength", "incremental",
    "stage_episodes", "gamma", "alpha", "beta", "test", "test.steps", "test.runs", "test.order",
    "alpha.start", "alpha.end", "alpha.episodes", "beta.start", "bogus", "test.bogus", "", "a.b.c",
];

#[rustfmt::skip]
const VALUES: &[&str] = &[
    "\"gaps\"", "\"llgaps\"", "\"q-learning\"", "\"sarsa\"", "\"bogus\"", "\"centralized\"",
    "\"distributed\"", "\"moore\"", "\"extended\"", "\"one-hop\"", "\"multi-hop\"", "\"none\"",
    "\"by-module\"", "\"by-side\"", "\"zeros\"", "\"uniform\"", "\"shuffled\"", "\"fixed\"",
    "\"random\"", "true", "false", "0", "1", "2", "3", "4", "9", "-1", "0.5", "1e6", "1e7",
    "1e308", "10000001", "18446744073709551615", "\"\"", "[]", "{}",
    "{ start = 0.01, end = 0.001, episodes = 10 }", "{ start = 1e9 }", "{ steps = 3, runs = 1 }",
    "{ steps = 0 }", "nan", "inf", "[[1]]",
];

pub fn config_table() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec((0..KEYS.len(), 0..VALUES.len()), 0..6).prop_map(|pairs| {
        let mut t = String::from("episodes = 3\nsteps = 4\nmodules = 4\n");
        for (k, v) in pairs {
            t += &format!("{} = {}\n", KEYS[k], VALUES[v]);
        }
        t.into_bytes()
    })
}

pub fn override_flag(numbers: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        (0..KEYS.len(), 0..VALUES.len()).prop_map(|(k, v)| format!("{}={}", KEYS[k], VALUES[v])),
        (0..KEYS.len(), 0..numbers.len())
            .prop_map(move |(k, v)| format!("{}={}", KEYS[k], numbers[v])),
        Just("novalue".to_string()),
        Just("=1".to_string()),
    ]
}

/// One argument of a generated command line: text, or a file made for the case.
#[derive(Clone, Debug)]
pub enum Arg {
    Text(String),
    /// An input file: which kind, and the edits to its seed.
    Input(Kind, usize, Vec<Edit>),
    /// An output path in the case's folder (already there, with content).
    Output(&'static str),
    /// The case's folder itself, or a path in a folder that does not exist.
    Folder,
    Missing,
    /// A results directory (a copy of the seeds'), and the mini catalogue.
    Results,
    Catalogue,
}

#[derive(Clone, Copy, Debug)]
pub enum Kind {
    Shape,
    Rules,
    Config,
    Policy,
    Adapt,
    /// JSON cell lists, 2D and 3D.
    Cells,
}

/// Whole numbers that are small and valid, zero, past `limit`, and not
/// numbers (never the limit itself or below it: such runs are valid, and long).
fn count(small: u64, limit: u64) -> impl Strategy<Value = Arg> {
    let past = vec![
        (limit + 1).to_string(),
        (limit * 1000).to_string(),
        u64::MAX.to_string(),
        "18446744073709551616".into(),
    ];
    prop_oneof![
        8 => (1..=small).prop_map(|n| Arg::Text(n.to_string())),
        1 => Just(Arg::Text("0".into())),
        1 => prop::sample::select(past).prop_map(Arg::Text),
        1 => prop::sample::select(vec!["-1", "1e3", "", "abc", "0x10", "99999999999999999999999"])
            .prop_map(|s| Arg::Text(s.into())),
    ]
}

const MODULES: u64 = srmr_lattice::limits::MAX_MODULES as u64;
const STEPS: u64 = srmr_lattice::limits::MAX_STEPS as u64;

fn input(kind: Kind) -> impl Strategy<Value = Arg> {
    let seeds = match kind {
        Kind::Shape => seeds().shapes.len(),
        Kind::Rules => seeds().rules.len(),
        Kind::Config => seeds().configs.len(),
        Kind::Policy => seeds().policies.len(),
        Kind::Adapt => seeds().adapts.len(),
        Kind::Cells => seeds().cell_lists.len(),
    };
    prop_oneof![
        8 => (0..seeds, prop::collection::vec(edit(), 0..3)).prop_map(move |(k, e)| Arg::Input(kind, k, e)),
        1 => Just(Arg::Missing),
        1 => Just(Arg::Folder),
    ]
}

fn output(name: &'static str) -> impl Strategy<Value = Arg> {
    prop_oneof![
        8 => Just(Arg::Output(name)),
        1 => Just(Arg::Folder),
        1 => Just(Arg::Missing),
        1 => Just(Arg::Output("same.out")),
    ]
}

fn flag(name: &'static str, value: impl Strategy<Value = Arg>) -> impl Strategy<Value = Vec<Arg>> {
    value.prop_map(move |v| vec![Arg::Text(name.into()), v])
}

fn text_arg(options: &'static [&'static str]) -> impl Strategy<Value = Arg> {
    prop::sample::select(options).prop_map(|s| Arg::Text(s.into()))
}

/// Some of `flags`, each at most once, in random order.
fn some_of(flags: Vec<BoxedStrategy<Vec<Arg>>>) -> impl Strategy<Value = Vec<Arg>> {
    let n = flags.len();
    (
        flags
            .into_iter()
            .map(|f| prop::option::weighted(0.4, f))
            .collect::<Vec<_>>(),
        prop::collection::vec(any::<u32>(), n).prop_map(|keys| {
            let mut order: Vec<usize> = (0..keys.len()).collect();
            order.sort_by_key(|&i| keys[i]);
            order
        }),
    )
        .prop_map(|(chosen, order)| {
            order
                .into_iter()
                .filter_map(|i| chosen[i].clone())
                .flatten()
                .collect()
        })
}

/// `--world` and `--task`, good and bad.
fn world_flags() -> Vec<BoxedStrategy<Vec<Arg>>> {
    vec![
        flag(
            "--world",
            text_arg(&[
                "flat",
                "step:height=2",
                "step:height=1,at=0",
                "stairs:rise=1,run=2,count=3",
                "wall:height=3,thickness=2",
                "tunnel:height=2,length=3",
                "rough:height=2,seed=7",
                "rough:height=100000,length=100000",
                "step:height=0",
                "step:height=x",
                "step:width=2",
                "hill",
                "step:height=-3,at=-200000",
                "",
            ]),
        )
        .boxed(),
        flag(
            "--task",
            text_arg(&[
                "locomotion",
                "locomotion:direction=W",
                "locomotion:direction=Q",
                "goal:x=12,y=2",
                "goal:x=6,y=0",
                "goal:x=3,y=-1",
                "goal:x=0,y=0,x2=-5,y2=0",
                "goal:x=2147483647,y=2147483647,x2=-2147483648",
                "goal:x=1",
                "shape:missing.shape",
                "dance",
            ]),
        )
        .boxed(),
    ]
}

fn controller_flags() -> Vec<BoxedStrategy<Vec<Arg>>> {
    let mut flags = world_flags();
    flags.extend(vec![
        flag("--controller", text_arg(&["hand", "random", "bogus", ""])).boxed(),
        flag("--rules", input(Kind::Rules)).boxed(),
        flag("--policy", input(Kind::Policy)).boxed(),
        flag("--modules", count(8, MODULES)).boxed(),
        flag("--shape", input(Kind::Shape)).boxed(),
        flag("--steps", count(6, STEPS)).boxed(),
        flag(
            "--seed",
            prop_oneof![
                any::<u64>().prop_map(|s| Arg::Text(s.to_string())),
                Just(Arg::Text("-3".into()))
            ],
        )
        .boxed(),
        flag(
            "--order",
            text_arg(&["shuffled", "fixed", "random", "bogus"]),
        )
        .boxed(),
    ]);
    flags
}

pub fn command_line() -> impl Strategy<Value = Vec<Arg>> {
    let play = {
        let mut f = controller_flags();
        f.extend([
            Just(vec![Arg::Text("--show".into())]).boxed(),
            flag("--svg", output("f.svg")).boxed(),
            flag("--gif", output("a.gif")).boxed(),
            flag("--trace", output("t.jsonl")).boxed(),
            flag(
                "--frames",
                text_arg(&["0,1,2", "0", "99", "1,,2", "-1", "0,3,6"]),
            )
            .boxed(),
        ]);
        some_of(f).prop_map(|a| [vec![Arg::Text("play".into())], a].concat())
    };
    let eval = {
        let mut f = controller_flags();
        f.extend([
            flag("--runs", count(3, srmr_learn::MAX_RUNS)).boxed(),
            Just(vec![Arg::Text("--json".into())]).boxed(),
        ]);
        some_of(f).prop_map(|a| [vec![Arg::Text("eval".into())], a].concat())
    };
    let train = some_of(vec![
        flag("--config", input(Kind::Config)).boxed(),
        flag("--set", override_flag(cheap_numbers()).prop_map(Arg::Text)).boxed(),
        flag("--set", override_flag(cheap_numbers()).prop_map(Arg::Text)).boxed(),
        flag(
            "--learner",
            text_arg(&["gaps", "llgaps", "q-learning", "sarsa", "bogus"]),
        )
        .boxed(),
        flag("--mode", text_arg(&["centralized", "distributed", "bogus"])).boxed(),
        flag("--modules", count(6, MODULES)).boxed(),
        flag(
            "--seed",
            any::<u64>().prop_map(|s| Arg::Text(s.to_string())),
        )
        .boxed(),
        flag("--curve", output("c.csv")).boxed(),
        Just(vec![Arg::Text("--check".into())]).boxed(),
    ])
    .prop_flat_map(|a| {
        // Always a small learning run: --episodes and --steps given.
        (
            Just(a),
            count(4, srmr_learn::MAX_EPISODES),
            count(5, STEPS),
            output("out.json"),
        )
    })
    .prop_map(|(a, e, t, o)| {
        [
            vec![Arg::Text("train".into()), Arg::Text("--quiet".into())],
            vec![
                Arg::Text("--episodes".into()),
                e,
                Arg::Text("--steps".into()),
                t,
            ],
            vec![Arg::Text("--out".into()), o],
            a,
        ]
        .concat()
    });
    let shape_or_cells = prop_oneof![input(Kind::Shape), input(Kind::Cells)];
    let inspect = (shape_or_cells, prop::bool::ANY).prop_map(|(s, json)| {
        let mut a = vec![Arg::Text("inspect".into()), s];
        if json {
            a.push(Arg::Text("--json".into()));
        }
        a
    });
    let rules = (
        input(Kind::Policy),
        some_of(vec![
            flag("--top", count(9, u32::MAX as u64)).boxed(),
            flag("--runs", count(2, srmr_learn::MAX_RUNS)).boxed(),
            flag(
                "--seed",
                any::<u64>().prop_map(|s| Arg::Text(s.to_string())),
            )
            .boxed(),
            flag("--svg", output("r.svg")).boxed(),
            Just(vec![Arg::Text("--json".into())]).boxed(),
        ]),
    )
        .prop_map(|(p, a)| [vec![Arg::Text("rules".into()), p], a].concat());
    let reproduce = some_of(vec![
        flag("--scale", text_arg(&["tiny", "quick", "paper", "bogus"])).boxed(),
        flag("--threads", count(3, srmr::MAX_THREADS as u64)).boxed(),
        flag(
            "--shard",
            text_arg(&[
                "0/2",
                "1/2",
                "2/2",
                "0/0",
                "a/b",
                "1",
                "0/18446744073709551616",
            ]),
        )
        .boxed(),
        Just(vec![Arg::Text("mini".into())]).boxed(),
        Just(vec![Arg::Text("fig99".into())]).boxed(),
    ])
    .prop_map(|a| {
        [
            vec![
                Arg::Text("reproduce".into()),
                Arg::Text("--quiet".into()),
                Arg::Text("--out".into()),
                Arg::Results,
                Arg::Text("--catalogue".into()),
                Arg::Catalogue,
            ],
            a,
        ]
        .concat()
    });
    // Always cheap points: the first grids set few episodes and steps.
    let sweep = (
        input(Kind::Config),
        some_of(vec![
            flag("--grid", override_flag(cheap_numbers()).prop_map(Arg::Text)).boxed(),
            flag("--trials", count(2, srmr_lab::catalogue::MAX_TRIALS)).boxed(),
            flag("--threads", count(2, srmr::MAX_THREADS as u64)).boxed(),
            flag("--shard", text_arg(&["0/2", "1/2", "2/2", "a/b"])).boxed(),
            // Submits nothing, needs no Slurm; the other Slurm flags alone
            // are usage errors.
            Just(vec![
                Arg::Text("--slurm".into()),
                Arg::Text("--dry-run".into()),
            ])
            .boxed(),
            flag("--array", count(4, 2_000)).boxed(),
            flag("--time", text_arg(&["30", "1-12:00:00", "soon", ""])).boxed(),
        ]),
        prop_oneof![
            Just(Arg::Output("sweep")),
            Just(Arg::Results),
            Just(Arg::Folder)
        ],
    )
        .prop_map(|(c, a, out)| {
            [
                vec![Arg::Text("sweep".into()), c, Arg::Text("--quiet".into())],
                vec![Arg::Text("--grid".into()), Arg::Text("episodes=2,3".into())],
                vec![Arg::Text("--grid".into()), Arg::Text("steps=4".into())],
                vec![Arg::Text("--out".into()), out],
                a,
            ]
            .concat()
        });
    let report = prop_oneof![
        Just(vec![
            Arg::Text("report".into()),
            Arg::Results,
            Arg::Text("--catalogue".into()),
            Arg::Catalogue
        ]),
        Just(vec![
            Arg::Text("report".into()),
            Arg::Folder,
            Arg::Text("--catalogue".into()),
            Arg::Catalogue
        ]),
        Just(vec![Arg::Text("report".into()), Arg::Missing]),
    ];
    let status = prop_oneof![
        Just(vec![Arg::Text("status".into()), Arg::Results]),
        Just(vec![Arg::Text("status".into()), Arg::Folder]),
        Just(vec![Arg::Text("status".into()), Arg::Missing]),
    ];
    let export = (
        input(Kind::Policy),
        prop_oneof![
            Just(Arg::Output("c")),
            Just(Arg::Output("out.json")),
            Just(Arg::Folder),
            Just(Arg::Missing)
        ],
        some_of(vec![flag("--module", count(2, u32::MAX as u64)).boxed()]),
    )
        .prop_map(|(p, dir, a)| {
            [
                vec![Arg::Text("export".into()), p, Arg::Text("--c".into()), dir],
                a,
            ]
            .concat()
        });
    let adapt = (
        input(Kind::Adapt),
        prop_oneof![
            Just(Arg::Output("adapt")),
            Just(Arg::Output("out.json")),
            Just(Arg::Folder),
            Just(Arg::Missing)
        ],
        some_of(vec![
            flag("--threads", count(2, srmr::MAX_THREADS as u64)).boxed(),
            flag(
                "--seed",
                text_arg(&[
                    "0",
                    "7",
                    "18446744073709551615",
                    "18446744073709551616",
                    "-1",
                    "x",
                ]),
            )
            .boxed(),
            flag("--set", override_flag(cheap_numbers()).prop_map(Arg::Text)).boxed(),
            Just(vec![Arg::Text("--check".into())]).boxed(),
        ]),
    )
        .prop_map(|(c, out, a)| {
            [
                vec![Arg::Text("adapt".into()), c, Arg::Text("--quiet".into())],
                vec![Arg::Text("--out".into()), out],
                a,
            ]
            .concat()
        });
    let odd = prop_oneof![
        Just(vec![Arg::Text("--help".into())]),
        Just(vec![Arg::Text("--version".into())]),
        Just(vec![Arg::Text("bogus".into())]),
        Just(vec![]),
        Just(vec![Arg::Text("play".into()), Arg::Text("--bogus".into())]),
        Just(vec![Arg::Text("play".into()), Arg::Text("--help".into())]),
    ];
    prop_oneof![
        6 => play,
        4 => eval,
        6 => train,
        2 => inspect,
        3 => rules,
        1 => reproduce,
        1 => sweep,
        1 => report,
        1 => status,
        1 => export,
        2 => adapt,
        1 => odd,
    ]
}

/// The argument list of a case, its files made in `dir` (outputs already
/// there with some content, so that a failed run could clobber them).
pub fn materialize(args: &[Arg], dir: &Path, s: &Seeds) -> Vec<String> {
    for name in [
        "f.svg", "a.gif", "t.jsonl", "out.json", "c.csv", "r.svg", "same.out",
    ] {
        std::fs::write(dir.join(name), "earlier\n").unwrap();
    }
    let mut made = 0;
    args.iter()
        .map(|a| match a {
            Arg::Text(t) => t.clone(),
            Arg::Output(name) => dir.join(name).display().to_string(),
            Arg::Folder => dir.display().to_string(),
            Arg::Missing => dir.join("no/such/file").display().to_string(),
            Arg::Results => {
                let r = dir.join("results");
                if !r.exists() {
                    copy_dir(&s.results, &r);
                }
                r.display().to_string()
            }
            Arg::Catalogue => s.catalogue.display().to_string(),
            Arg::Input(kind, k, edits) => {
                let (seeds, ext) = match kind {
                    Kind::Shape => (&s.shapes, "shape"),
                    Kind::Rules => (&s.rules, "rules"),
                    Kind::Config => (&s.configs, "toml"),
                    Kind::Policy => (&s.policies, "json"),
                    Kind::Adapt => (&s.adapts, "toml"),
                    Kind::Cells => (&s.cell_lists, "json"),
                };
                made += 1;
                let p = dir.join(format!("input{made}.{ext}"));
                std::fs::write(
                    &p,
                    mutate_with(&seeds[k % seeds.len()], edits, cheap_numbers()),
                )
                .unwrap();
                p.display().to_string()
            }
        })
        .collect()
}
