//! The viewer of a robot of sliding cubes (`docs/cubes.md`): the 2D
//! viewer's API over a 3D episode, run as `srmr play --policy CUBES.json`
//! runs it (`srmr_cubes::Stepper`), drawn in isometric view. Turns are
//! shuffled, as in every 3D run; the robot is edited in its shape file, not
//! here, and the learning view learns 2D robots only.

use crate::request::{self, bad, body, Endpoint, Query, ResetRequest};
use crate::{Api, Reply, MAX_MODULES};
use serde::Deserialize;
use serde_json::{json, Value};
use srmr_cubes::{
    prescreened, Action, Cell, Controller, CubeShape, Episode, Robot, Stepper, TraceLine, Turn,
    TurnTaken, Uniform, OFFSETS,
};
use srmr_draw::{cube_frame_svg, CubeFrame, Style};
use srmr_lattice::{stream, SimRng, Task, TurnOrder};
use srmr_learn::{cube_rewards, CubePolicyController, CubePolicyFile};

/// Why a 3D robot is not edited by clicks.
pub const NOT_EDITABLE: &str = "a robot of cubes is edited in its 3D shape file (docs/cubes.md K9), then opened with --shape: clicks on an isometric picture do not name one cell";
/// Why the learning view does not learn in 3D.
pub const NOT_LEARNING: &str = "the learning view learns 2D robots; learn a 3D policy with `srmr train` (dimensions = 3) and load it here";

/// What runs a robot of cubes.
#[derive(Clone, Debug)]
pub enum CubeControl {
    Random(Uniform),
    Policy(CubePolicyController),
}

impl CubeControl {
    /// The policies' count if one runs each module.
    fn policies_per_module(&self) -> Option<usize> {
        match self {
            CubeControl::Policy(p) if p.is_distributed() => Some(p.policies().len()),
            _ => None,
        }
    }
}

impl Controller for CubeControl {
    #[inline]
    fn choose<R: rand::Rng + ?Sized>(&mut self, turn: &Turn<'_>, rng: &mut R) -> Action {
        match self {
            CubeControl::Random(c) => c.choose(turn, rng),
            CubeControl::Policy(c) => c.choose(turn, rng),
        }
    }
}

/// The controller and its name for the page.
#[derive(Clone, Debug)]
pub struct CubeLoaded {
    pub name: String,
    pub controller: CubeControl,
}

impl CubeLoaded {
    pub fn random() -> CubeLoaded {
        CubeLoaded {
            name: "random".into(),
            controller: CubeControl::Random(Uniform),
        }
    }

    /// The policies of a 3D policy file, sampled at their beta.
    pub fn policy(file: &CubePolicyFile, name: &str) -> CubeLoaded {
        CubeLoaded {
            name: name.to_string(),
            controller: CubeControl::Policy(CubePolicyController::new(file.policies())),
        }
    }
}

/// One episode being watched.
#[derive(Clone, Debug)]
struct Run {
    robot: Robot,
    rng: SimRng,
    stepper: Stepper,
    start: Vec<Cell>,
    trace: Vec<TurnTaken>,
}

impl Run {
    fn new(start: &Robot, episode: Episode, seed: u64, controller: &CubeControl) -> Run {
        let mut rng = stream(seed, 0);
        let mut robot = start.clone();
        // Distributed policies: modules permuted over the start cells, as play does.
        if controller.policies_per_module().is_some() {
            robot.shuffle_modules(&mut rng);
        }
        let stepper = Stepper::new(episode, &robot, &mut rng);
        Run {
            start: robot.cells().to_vec(),
            robot,
            rng,
            stepper,
            trace: Vec::new(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum Kind {
    Hand,
    Random,
    Rules,
    Policy,
    Learned,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerRequest {
    kind: Kind,
    text: Option<String>,
    name: Option<String>,
}

/// Everything the page shows and changes, for a robot of cubes.
pub struct CubeApp {
    start: Robot,
    task: Task,
    episode: Episode,
    seed: u64,
    loaded: CubeLoaded,
    run: Run,
}

fn triple(c: Cell) -> [i32; 3] {
    [c.x, c.y, c.z]
}

fn triples(cells: &[Cell]) -> Vec<[i32; 3]> {
    cells.iter().copied().map(triple).collect()
}

impl CubeApp {
    /// A viewer of `start` under `task` run by `loaded`, `steps` steps a
    /// run, seeded with `seed`.
    pub fn new(
        start: Robot,
        task: Task,
        steps: usize,
        seed: u64,
        loaded: CubeLoaded,
    ) -> Result<CubeApp, String> {
        if start.len() > MAX_MODULES {
            return Err(format!(
                "the robot has {} cubes; srmr view shows robots of at most {MAX_MODULES}",
                start.len()
            ));
        }
        check_fits(&loaded.controller, start.len())?;
        let episode = Episode {
            steps,
            order: TurnOrder::Shuffled,
        };
        let run = Run::new(&start, episode, seed, &loaded.controller);
        Ok(CubeApp {
            start,
            task,
            episode,
            seed,
            loaded,
            run,
        })
    }

    /// Answers one API request, as [`crate::App::handle`] does.
    pub fn handle(&mut self, method: &str, path: &str, body_bytes: &[u8]) -> Reply {
        let (endpoint, query) = match request::route(method, path) {
            Ok(routed) => routed,
            Err(reply) => return reply,
        };
        request::answer(match endpoint {
            Endpoint::State => Ok(self.state()),
            Endpoint::Step => self.step(body_bytes),
            Endpoint::Reset => self.reset(body_bytes),
            Endpoint::Edit => Err(bad(NOT_EDITABLE)),
            Endpoint::Module => self.module(query),
            Endpoint::Controller => self.controller(body_bytes),
            Endpoint::Trace => return self.trace(),
            Endpoint::TrainStart => Err(bad(NOT_LEARNING)),
            Endpoint::TrainState => Ok(crate::learning::no_trial()),
            Endpoint::Shape => {
                let text = CubeShape::render(self.start.cells(), self.start.obstacles());
                return Reply::text(200, "text/plain; charset=utf-8", text);
            }
        })
    }

    /// The robot's reward so far, as `srmr play` reports it at the end.
    fn reward(&self) -> f64 {
        let (start, now) = (&self.run.start, self.run.robot.cells());
        if self.task.is_east() {
            let moved: i64 = now.iter().zip(start).map(|(c, s)| (c.x - s.x) as i64).sum();
            moved as f64 / now.len() as f64
        } else {
            cube_rewards(&self.task, start, now).robot
        }
    }

    /// What the page draws: the robot now in isometric view (on the floor
    /// of its start and its cells now), its world and the run's progress.
    pub fn state(&self) -> Value {
        let run = &self.run;
        let robot = &run.robot;
        let t = run.stepper.t();
        let now = CubeFrame {
            step: t,
            cells: triples(robot.cells()),
        };
        let start = CubeFrame {
            step: 0,
            cells: triples(&run.start),
        };
        let style = Style {
            cell_px: 28,
            ..Style::default()
        };
        let svg = cube_frame_svg(&now, &[start], &triples(robot.obstacles()), &style)
            .map_or(Value::Null, Value::String);
        json!({
            "dimensions": 3,
            "t": t,
            "steps": self.episode.steps,
            "turn": run.stepper.turns_taken(),
            "current": run.stepper.current(),
            "over": run.stepper.is_over(),
            "order": self.episode.order.name(),
            "seed": self.seed,
            "controller": self.loaded.name,
            "modules": robot.len(),
            "reward": self.reward(),
            "failed": run.stepper.failed(),
            "cells": now.cells,
            "obstacles": triples(robot.obstacles()),
            "outline": [],
            "turns_taken": run.trace.len(),
            "last": run.trace.last().map(|&t| TraceLine::from(t)),
            "svg": svg,
            "grid": null,
            "not_editable": NOT_EDITABLE,
            "not_learning": NOT_LEARNING,
        })
    }

    fn step(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let turns = request::turns(bytes, self.run.robot.len(), self.run.stepper.turns_taken())?;
        let run = &mut self.run;
        for _ in 0..turns {
            match run
                .stepper
                .turn(&mut run.robot, &mut self.loaded.controller, &mut run.rng)
            {
                Some(taken) => run.trace.push(taken),
                None => break,
            }
        }
        Ok(self.state())
    }

    fn reset(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let req = ResetRequest::read(bytes)?;
        if req.order.is_some_and(|o| o != TurnOrder::Shuffled) {
            return Err(bad(
                "a robot of cubes runs with shuffled turns, as srmr play runs it",
            ));
        }
        self.episode.steps = req.steps.unwrap_or(self.episode.steps);
        self.seed = req.seed.unwrap_or(self.seed);
        self.restart();
        Ok(self.state())
    }

    fn restart(&mut self) {
        self.run = Run::new(
            &self.start,
            self.episode,
            self.seed,
            &self.loaded.controller,
        );
    }

    /// What module `index=K` (or the one at `x=X&y=Y&z=Z`) observes, may
    /// do and would choose. `around` lists the 27 cells of its 3×3×3
    /// neighbourhood in bit order (`x` fastest, from `(-1, -1, -1)`), each
    /// `self`, `seen` (a module it observes), `module` (one it does not:
    /// a corner, or an edge seen through no face), `solid` or `empty`.
    fn module(&self, query: &str) -> Result<Value, Reply> {
        let robot = &self.run.robot;
        let q = Query::parse(query);
        let at = (q.coordinate("x")?, q.coordinate("y")?, q.coordinate("z")?);
        let module =
            match (q.number("index")?, at) {
                (Some(k), (None, None, None)) => usize::try_from(k)
                    .ok()
                    .filter(|&k| k < robot.len())
                    .ok_or_else(|| bad(format!("no module {k} (the robot has {})", robot.len())))?,
                (None, (Some(x), Some(y), Some(z))) => robot
                    .cells()
                    .iter()
                    .position(|&c| c == Cell { x, y, z })
                    .ok_or_else(|| bad(format!("no module at ({x}, {y}, {z})")))?,
                _ => return Err(bad("give index=K, or x=X&y=Y&z=Z")),
            };
        let around = robot.around(module);
        let obs = around.observation();
        let mut seen = 0u32;
        for k in 0..18 {
            if obs >> k & 1 != 0 {
                seen |= 1 << srmr_cubes::bit(OFFSETS[k + 1]);
            }
        }
        let cells: Vec<&str> = (0..27)
            .map(
                |b| match (b, seen >> b & 1, around.occ >> b & 1, around.solid >> b & 1) {
                    (13, ..) => "self",
                    (_, 1, ..) => "seen",
                    (_, _, 1, _) => "module",
                    (_, _, _, 1) => "solid",
                    _ => "empty",
                },
            )
            .collect();
        let chooses = match &self.loaded.controller {
            CubeControl::Random(_) => json!({ "probabilities": vec![1.0 / 19.0; Action::COUNT] }),
            CubeControl::Policy(p) => {
                let policy = p.policy_of(module);
                let turn = Turn::new(self.run.stepper.t(), module, around, robot);
                json!({ "probabilities": policy.probabilities(policy.space.observe(&turn)) })
            }
        };
        Ok(json!({
            "module": module,
            "cell": triple(robot.cell(module)),
            "observation": obs,
            "around": cells,
            "executable": robot.executable(module).names(),
            "prescreened": prescreened(obs).names(),
            "actions": Action::all().map(Action::name).collect::<Vec<_>>(),
            "chooses": chooses,
            "next": self.run.stepper.current() == Some(module),
        }))
    }

    fn controller(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let req: ControllerRequest = body(bytes)?;
        let name = req.name.as_deref().unwrap_or("upload");
        let loaded = match req.kind {
            Kind::Random => CubeLoaded::random(),
            Kind::Policy => {
                let text = req
                    .text
                    .as_deref()
                    .ok_or_else(|| bad("give the file's text as `text`"))?;
                let file = CubePolicyFile::parse(text, name).map_err(|e| bad(e.to_string()))?;
                CubeLoaded::policy(&file, name)
            }
            Kind::Hand | Kind::Rules => {
                return Err(bad(
                    "rule sets are 3×3 patterns of the 2D model: a robot of cubes runs a 3D policy or the random controller",
                ))
            }
            Kind::Learned => return Err(bad(NOT_LEARNING)),
        };
        check_fits(&loaded.controller, self.start.len()).map_err(bad)?;
        self.loaded = loaded;
        self.restart();
        Ok(self.state())
    }

    /// The run so far as JSON Lines, as `srmr play --trace` writes a 3D run.
    fn trace(&self) -> Reply {
        let mut out = serde_json::to_string(&json!({ "cells": triples(&self.run.start) }))
            .expect("serializes");
        out.push('\n');
        for t in &self.run.trace {
            out += &serde_json::to_string(&TraceLine::from(*t)).expect("serializes");
            out.push('\n');
        }
        Reply::text(200, "application/x-ndjson", out)
    }
}

impl Api for CubeApp {
    fn handle(&mut self, method: &str, path: &str, body: &[u8]) -> Reply {
        CubeApp::handle(self, method, path, body)
    }
}

/// Distributed policies need one module per policy.
fn check_fits(controller: &CubeControl, modules: usize) -> Result<(), String> {
    match controller.policies_per_module() {
        Some(n) if n != modules => Err(format!(
            "the policy holds {n} distributed policies, one per module, but the robot has {modules} cubes"
        )),
        _ => Ok(()),
    }
}
