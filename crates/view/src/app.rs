//! The viewer's state and its JSON API, without any network: [`App::handle`]
//! answers one request. A request that is refused changes nothing.

use crate::learning::{Trial, MAX_EPISODES};
use crate::request::{self, bad, body, Endpoint, Query, ResetRequest};
use crate::{Api, Reply};
use serde::Deserialize;
use serde_json::{json, Value};
use srmr_control::{builtin, RuleSet, Uniform};
use srmr_draw::{frame_svg, Frame, Scenery, Style};
use srmr_lattice::{
    stream, Action, Cell, Episode, Robot, Shape, SimRng, Stepper, TraceLine, Turn, TurnTaken, World,
};
use srmr_learn::{
    policy_for, AnyController, LearnConfig, Learner, Mode, PolicyController, PolicyFile,
};

/// Most modules of a robot the viewer shows (each is drawn on every answer).
pub const MAX_MODULES: usize = 10_000;

/// The controller running the robot, and its name for the page.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub name: String,
    pub controller: AnyController,
}

impl Loaded {
    /// `hand`, `random`, or another built-in rule set.
    pub fn builtin(name: &str) -> Result<Loaded, String> {
        let controller =
            match name {
                "random" => AnyController::Random(Uniform),
                _ => AnyController::Rules(builtin(name).ok_or_else(|| {
                    format!("unknown controller `{name}` (expected hand or random)")
                })?),
            };
        Ok(Loaded {
            name: name.to_string(),
            controller,
        })
    }

    pub fn policy(file: &PolicyFile, name: &str) -> Loaded {
        Loaded {
            name: name.to_string(),
            controller: AnyController::Policy(PolicyController::new(file.policies.clone(), false)),
        }
    }

    pub fn rules(rules: RuleSet, name: &str) -> Loaded {
        Loaded {
            name: name.to_string(),
            controller: AnyController::Rules(rules),
        }
    }
}

/// One episode being watched, as `srmr play --seed` runs it.
#[derive(Clone, Debug)]
struct Run {
    robot: Robot,
    rng: SimRng,
    stepper: Stepper,
    start: Vec<Cell>,
    trace: Vec<TurnTaken>,
}

impl Run {
    fn new(world: &World, episode: Episode, seed: u64, controller: &AnyController) -> Run {
        let mut rng = stream(seed, 0);
        let mut robot = world.start.clone();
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

/// Everything the page shows and changes.
pub struct App {
    world: World,
    episode: Episode,
    seed: u64,
    loaded: Loaded,
    run: Run,
    /// The learning view's trial, once one was started.
    trial: Option<Trial>,
}

fn pair(c: Cell) -> [i32; 2] {
    [c.x, c.y]
}

fn pairs(cells: &[Cell]) -> Vec<[i32; 2]> {
    cells.iter().copied().map(pair).collect()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum What {
    Module,
    Obstacle,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EditRequest {
    x: i32,
    y: i32,
    what: What,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum Kind {
    Hand,
    Random,
    Rules,
    Policy,
    /// The learning view's latest policy, greedy.
    Learned,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrainRequest {
    episodes: Option<u64>,
    learner: Option<Learner>,
    mode: Option<Mode>,
    seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerRequest {
    kind: Kind,
    /// A rule or policy file's text (an upload).
    text: Option<String>,
    /// The uploaded file's name, for messages.
    name: Option<String>,
}

impl App {
    /// A viewer of `world` run by `loaded`, episodes of `episode` seeded with `seed`.
    pub fn new(world: World, episode: Episode, seed: u64, loaded: Loaded) -> Result<App, String> {
        if world.start.len() > MAX_MODULES {
            return Err(format!(
                "the robot has {} modules; srmr view shows robots of at most {MAX_MODULES}",
                world.start.len()
            ));
        }
        check_fits(&loaded.controller, world.start.len())?;
        let run = Run::new(&world, episode, seed, &loaded.controller);
        Ok(App {
            world,
            episode,
            seed,
            loaded,
            run,
            trial: None,
        })
    }

    /// Answers one API request: `method` and `path` (with its `?query`), and the body.
    pub fn handle(&mut self, method: &str, path: &str, body_bytes: &[u8]) -> Reply {
        let (endpoint, query) = match request::route(method, path) {
            Ok(routed) => routed,
            Err(reply) => return reply,
        };
        request::answer(match endpoint {
            Endpoint::State => Ok(self.state()),
            Endpoint::Step => self.step(body_bytes),
            Endpoint::Reset => self.reset(body_bytes),
            Endpoint::Edit => self.edit(body_bytes),
            Endpoint::Module => self.module(query),
            Endpoint::Controller => self.controller(body_bytes),
            Endpoint::Trace => return self.trace(),
            Endpoint::TrainStart => self.train(body_bytes),
            Endpoint::TrainState => Ok(self
                .trial
                .as_ref()
                .map_or_else(crate::learning::no_trial, Trial::state)),
            Endpoint::Shape => {
                let text =
                    Shape::render_world(self.world.start.cells(), self.world.start.obstacles());
                return Reply::text(200, "text/plain; charset=utf-8", text);
            }
        })
    }

    /// What the page draws: the robot now, its world and the run's progress.
    pub fn state(&self) -> Value {
        let run = &self.run;
        let robot = &run.robot;
        let style = Style {
            scenery: Scenery::of(robot, &self.world.task),
            number_modules: true,
            start_mark: None,
            // Bigger than a film strip's: these cells are clicked on.
            cell_px: 32,
            ..Style::default()
        };
        let picture = frame_svg(&Frame::of_robot(run.stepper.t(), robot), &style);
        let (svg, grid) = match picture {
            Ok((svg, g)) => (
                Value::String(svg),
                json!({ "x_min": g.x_min, "y_max": g.y_max, "cell": g.cell, "left": g.left, "top": g.top }),
            ),
            Err(e) => (Value::Null, json!({ "error": e.to_string() })),
        };
        let reward = self.world.task.rewards(&run.start, robot.cells()).robot;
        json!({
            "dimensions": 2,
            "t": run.stepper.t(),
            "steps": self.episode.steps,
            "turn": run.stepper.turns_taken(),
            "current": run.stepper.current(),
            "over": run.stepper.is_over(),
            "order": self.episode.order.name(),
            "seed": self.seed,
            "controller": self.loaded.name,
            "modules": robot.len(),
            "reward": reward,
            "cells": pairs(robot.cells()),
            "obstacles": pairs(robot.obstacles()),
            "outline": pairs(&self.world.task.outline()),
            "turns_taken": run.trace.len(),
            "last": run.trace.last().map(|&t| TraceLine::from(t)),
            "svg": svg,
            "grid": grid,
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
        self.episode.order = req.order.unwrap_or(self.episode.order);
        self.episode.steps = req.steps.unwrap_or(self.episode.steps);
        self.seed = req.seed.unwrap_or(self.seed);
        self.restart();
        Ok(self.state())
    }

    fn restart(&mut self) {
        self.run = Run::new(
            &self.world,
            self.episode,
            self.seed,
            &self.loaded.controller,
        );
    }

    fn edit(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let req: EditRequest = body(bytes)?;
        let cell = Cell::new(req.x, req.y);
        if req.y < 0 {
            return Err(bad(format!("({}, {}) is in the ground", req.x, req.y)));
        }
        let start = &self.world.start;
        let mut cells = start.cells().to_vec();
        let mut obstacles = start.obstacles().to_vec();
        match req.what {
            What::Module => {
                if let Some(k) = cells.iter().position(|&c| c == cell) {
                    if cells.len() == 1 {
                        return Err(bad("a robot keeps at least one module"));
                    }
                    cells.remove(k);
                } else if obstacles.contains(&cell) {
                    return Err(bad(format!("({}, {}) is an obstacle", req.x, req.y)));
                } else if cells.len() >= MAX_MODULES {
                    return Err(bad(format!(
                        "the viewer edits robots of at most {MAX_MODULES} modules"
                    )));
                } else {
                    cells.push(cell);
                }
            }
            What::Obstacle => {
                if cells.contains(&cell) {
                    return Err(bad(format!("({}, {}) holds a module", req.x, req.y)));
                }
                match obstacles.iter().position(|&c| c == cell) {
                    Some(k) => {
                        obstacles.remove(k);
                    }
                    None => obstacles.push(cell),
                }
            }
        }
        check_fits(&self.loaded.controller, cells.len()).map_err(bad)?;
        Robot::with_obstacles(cells.clone(), obstacles.clone())
            .map_err(|e| bad(format!("not a valid robot: {e}")))?;
        // Numbered as its shape file numbers it, so that `srmr play --shape`
        // of the downloaded shape runs the same modules in the same turns.
        let text = Shape::render_world(&cells, &obstacles);
        let robot = Shape::parse(&text, "the edited robot")
            .map_err(|e| bad(e.to_string()))?
            .into_robot();
        self.world = World {
            start: robot,
            task: self.world.task.clone(),
        };
        self.restart();
        Ok(self.state())
    }

    /// What module `index=K` (or the one at `x=X&y=Y`) observes, may do and would choose.
    fn module(&self, query: &str) -> Result<Value, Reply> {
        let robot = &self.run.robot;
        let q = Query::parse(query);
        let module = match (q.number("index")?, q.coordinate("x")?, q.coordinate("y")?) {
            (Some(k), None, None) => usize::try_from(k)
                .ok()
                .filter(|&k| k < robot.len())
                .ok_or_else(|| bad(format!("no module {k} (the robot has {})", robot.len())))?,
            (None, Some(x), Some(y)) => robot
                .cells()
                .iter()
                .position(|&c| c == Cell::new(x, y))
                .ok_or_else(|| bad(format!("no module at ({x}, {y})")))?,
            _ => return Err(bad("give index=K, or x=X&y=Y")),
        };
        let obs = robot.observe(module);
        let t = self.run.stepper.t();
        let mut chooses = json!(null);
        match &self.loaded.controller {
            AnyController::Random(_) => {
                chooses = json!({ "probabilities": vec![1.0 / 9.0; 9] });
            }
            AnyController::Rules(rules) => {
                let rule = rules.rules().iter().find(|r| r.matches(obs));
                chooses = json!({
                    "action": rules.action(obs).name(),
                    "rule": rule.map(|r| json!({ "line": r.line, "comment": r.comment, "action": r.action.name() })),
                });
            }
            AnyController::Policy(p) => {
                let policy = &p.policies()[policy_for(p.policies().len(), module)];
                let o = policy.space.observe(&Turn::new(robot, module, t));
                chooses = json!({ "probabilities": policy.probabilities(o) });
            }
        }
        Ok(json!({
            "module": module,
            "cell": pair(robot.cell(module)),
            "observation": obs.bits(),
            "solid": robot.blocked_around(module).0,
            "executable": robot.executable(module).names(),
            "prescreened": obs.prescreened().names(),
            "actions": Action::ALL.iter().map(|a| a.name()).collect::<Vec<_>>(),
            "chooses": chooses,
            "next": self.run.stepper.current() == Some(module),
        }))
    }

    fn controller(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let req: ControllerRequest = body(bytes)?;
        let name = req.name.as_deref().unwrap_or("upload");
        let need_text = || {
            req.text
                .as_deref()
                .ok_or_else(|| bad("give the file's text as `text`"))
        };
        let loaded = match req.kind {
            Kind::Hand => Loaded::builtin("hand").map_err(bad)?,
            Kind::Random => Loaded::builtin("random").map_err(bad)?,
            Kind::Rules => {
                let rules = RuleSet::parse(need_text()?, name).map_err(|e| bad(e.to_string()))?;
                Loaded::rules(rules, name)
            }
            Kind::Policy => {
                let text = need_text()?;
                let file = PolicyFile::parse(text, name).map_err(|e| bad(e.to_string()))?;
                Loaded::policy(&file, name)
            }
            Kind::Learned => {
                let (done, policies) = self
                    .trial
                    .as_ref()
                    .and_then(Trial::snapshot)
                    .ok_or_else(|| bad("nothing learned yet: start a trial (POST /api/train)"))?;
                Loaded {
                    name: format!("learned (greedy, {done} episodes)"),
                    controller: AnyController::Policy(PolicyController::new(policies, true)),
                }
            }
        };
        check_fits(&loaded.controller, self.world.start.len()).map_err(bad)?;
        self.loaded = loaded;
        self.restart();
        Ok(self.state())
    }

    /// Starts a learning trial on the world as it is now (its start robot,
    /// obstacles and task) with the episode's steps and turn order.
    fn train(&mut self, bytes: &[u8]) -> Result<Value, Reply> {
        let req: TrainRequest = body(bytes)?;
        if self.trial.as_ref().is_some_and(Trial::running) {
            return Err(bad("a trial is running; wait for it to end"));
        }
        let episodes = req.episodes.unwrap_or(2_000);
        if !(1..=MAX_EPISODES).contains(&episodes) {
            return Err(bad(format!(
                "episodes must be from 1 to {MAX_EPISODES}, not {episodes}"
            )));
        }
        let config = LearnConfig {
            learner: req.learner.unwrap_or_default(),
            mode: req.mode.unwrap_or_default(),
            episodes,
            modules: self.world.start.len(),
            steps: self.episode.steps,
            order: self.episode.order,
            ..LearnConfig::default()
        };
        let config = config.resolve().map_err(|e| bad(e.to_string()))?;
        let trial = Trial::start(config, self.world.clone(), req.seed.unwrap_or(self.seed));
        let state = trial.state();
        self.trial = Some(trial);
        Ok(state)
    }

    /// The run so far as JSON Lines, as `srmr play --trace` writes it.
    fn trace(&self) -> Reply {
        let mut out =
            serde_json::to_string(&json!({ "cells": pairs(&self.run.start) })).expect("serializes");
        out.push('\n');
        for t in &self.run.trace {
            out += &serde_json::to_string(&TraceLine::from(*t)).expect("serializes");
            out.push('\n');
        }
        Reply::text(200, "application/x-ndjson", out)
    }
}

/// Distributed policies need one module per policy.
fn check_fits(controller: &AnyController, modules: usize) -> Result<(), String> {
    match controller.policies_per_module() {
        Some(n) if n != modules => Err(format!(
            "the policy holds {n} distributed policies, one per module, but the robot would have {modules} modules"
        )),
        _ => Ok(()),
    }
}

impl Api for App {
    fn handle(&mut self, method: &str, path: &str, body: &[u8]) -> Reply {
        App::handle(self, method, path, body)
    }
}
