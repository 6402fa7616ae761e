//! The `films` view: one test run per condition and test world, drawn as a
//! film strip with its obstacles and goal, so a reader sees how a gait
//! crosses a terrain, or where it gets stuck. 3D conditions get their
//! kept test runs drawn instead (`cube_films`): 3D trials keep no policy.

use crate::catalogue::{label, Experiment, Subject};
use crate::report::{best, figure, slug, Loaded};
use crate::store::StoreError;
use srmr_control::{builtin, RuleSet, Uniform};
use srmr_draw::{
    cube_strip_png, cube_strip_svg, film_strip_png, film_strip_svg, CubeFrame, Recorder, Scenery,
    Style,
};
use srmr_lattice::{stream, Controller, Episode, World};
use srmr_learn::{CubeFilm, PolicyController};
use std::fmt::Write as _;
use std::path::Path;

/// The seed of every film's run (figure 8's too): the same start for
/// every condition.
const FILM_SEED: u64 = 8;

pub(crate) fn films(dir: &Path, e: &Experiment, loaded: &[Loaded]) -> Result<String, StoreError> {
    let mut out = String::new();
    for l in loaded {
        let subject = &l.condition.subject;
        let (mut actor, from) = match subject {
            Subject::Learn(_) => {
                let Some(record) = best(e, l) else {
                    continue;
                };
                let file = record.policy.clone().expect("best has a policy");
                let from = format!("trial {} (seed {}), its best", record.trial, record.seed);
                (
                    Actor::Learned(PolicyController::new(file.policies, false)),
                    from,
                )
            }
            Subject::Controller { name, .. } => {
                let actor = builtin(name).map_or(Actor::Random(Uniform), Actor::Rules);
                (actor, format!("the `{name}` controller"))
            }
            // Arms keep no policy (their curves tell their story).
            Subject::Adapt(_) => continue,
        };
        for test in &e.tests {
            let t = test.for_subject(subject);
            let world = t.world_for(subject);
            let strip = actor.run(&world, t.steps);
            let style = Style {
                scenery: Scenery::of(&world.start, &world.task),
                ..Style::default()
            };
            let stem = format!("{}-{}-{}", e.id, slug(&label(l.condition)), slug(&t.name));
            let Some(name) = figure(dir, &stem, film_strip_svg(&strip.frames, &style), |p| {
                film_strip_png(&strip.frames, &style, p)
            })?
            else {
                continue;
            };
            let success = strip
                .success
                .map_or(String::new(), |s| format!(", success {s:.2}"));
            let _ = writeln!(
                out,
                "*{} in {}: {from}, one run (seed {FILM_SEED}), reward {:.2}{success}.*\n\n![{}]({name})\n",
                label(l.condition),
                t.name,
                strip.reward,
                label(l.condition)
            );
        }
    }
    Ok(out)
}

/// For each 3D condition, its first stuck test run (the lowest trial
/// with one) and its best run that was not stuck (over all trials), of
/// the experiment's first test, drawn as isometric strips from the frames
/// the trials kept. Empty for an experiment without 3D conditions.
pub(crate) fn cube_films_view(
    dir: &Path,
    e: &Experiment,
    loaded: &[Loaded],
) -> Result<String, StoreError> {
    let mut out = String::new();
    for l in loaded {
        let subject = &l.condition.subject;
        if subject.dimensions() != 3 || matches!(subject, Subject::Adapt(_)) {
            continue;
        }
        let key = e.tests[0].for_subject(subject).key();
        // A 3D world's obstacles, from the start robot the trials ran from.
        let obstacles: Vec<[i32; 3]> = match subject {
            Subject::Learn(c) if srmr_learn::check_cubes(c).is_ok() => {
                let start = c.cube_start();
                start.obstacles().iter().map(|c| [c.x, c.y, c.z]).collect()
            }
            _ => Vec::new(),
        };
        let films = || {
            l.records.iter().flat_map(|r| {
                let films = r.films.get(&key).map_or(&[][..], |f| &f[..]);
                films.iter().map(move |f| (r, f))
            })
        };
        let stuck = films()
            .filter(|(_, f)| f.stuck)
            .min_by_key(|(r, f)| (r.trial, f.run));
        let good = films().filter(|(_, f)| !f.stuck).fold(
            None,
            |best: Option<(&crate::TrialRecord, &CubeFilm)>, x| match best {
                Some(b) if b.1.reward >= x.1.reward => Some(b),
                _ => Some(x),
            },
        );
        for (what, pick) in [("stuck", stuck), ("good", good)] {
            let Some((record, film)) = pick else {
                continue;
            };
            let frames: Vec<CubeFrame> = film
                .frames
                .iter()
                .map(|f| CubeFrame {
                    step: f.step,
                    cells: f.cells.clone(),
                })
                .collect();
            let style = Style::default();
            let stem = format!("{}-{}-{what}", e.id, slug(&label(l.condition)));
            let svg = cube_strip_svg(&frames, &obstacles, &style);
            let Some(name) = figure(dir, &stem, svg, |p| {
                cube_strip_png(&frames, &obstacles, &style, p)
            })?
            else {
                continue;
            };
            let why = match what {
                "stuck" => "its first stuck test run",
                _ => "its best test run that was not stuck",
            };
            let _ = writeln!(
                out,
                "*{}: {why}, trial {} (seed {}), run {}, reward {:.2}.*\n\n![{} ({what})]({name})\n",
                label(l.condition),
                record.trial,
                record.seed,
                film.run,
                film.reward,
                label(l.condition)
            );
        }
    }
    if !out.is_empty() {
        out.insert_str(
            0,
            "Test runs drawn (isometric: East to the lower right; six of the steps):\n\n",
        );
    }
    Ok(out)
}

/// What a film runs (one at a time: the size difference costs nothing).
#[allow(clippy::large_enum_variant)]
enum Actor {
    Learned(PolicyController),
    Rules(RuleSet),
    Random(Uniform),
}

impl Actor {
    fn run(&mut self, world: &World, steps: usize) -> Strip {
        match self {
            Actor::Learned(p) => {
                let permute = p.is_distributed();
                film(p, world, steps, permute)
            }
            Actor::Rules(r) => film(r, world, steps, false),
            Actor::Random(u) => film(u, world, steps, false),
        }
    }
}

/// A drawn run.
pub(crate) struct Strip {
    pub frames: Vec<srmr_draw::Frame>,
    pub reward: f64,
    pub success: Option<f64>,
}

/// One run of `steps` steps in `world` from the film seed, six frames;
/// with `permute`, modules are first shuffled over the start cells
/// (distributed policies).
pub(crate) fn film<C: Controller>(
    controller: &mut C,
    world: &World,
    steps: usize,
    permute: bool,
) -> Strip {
    let mut robot = world.start.clone();
    let mut rng = stream(FILM_SEED, 0);
    if permute {
        robot.shuffle_modules(&mut rng);
    }
    let start = robot.cells().to_vec();
    let mut recorder = Recorder::every((steps / 5).max(1));
    Episode {
        steps,
        ..Episode::default()
    }
    .run(&mut robot, controller, &mut rng, &mut recorder);
    Strip {
        frames: recorder.frames,
        reward: world.task.rewards(&start, robot.cells()).robot,
        success: world.task.success(robot.cells()),
    }
}
