//! Adaptation runs (`docs/adapt.md` A6): the keep arm, then every change's
//! freeze and scratch arms in parallel, their measures, and the outputs
//! (`adapt.json`, `adapt.md`, `curves.svg`, and the keep arm's film
//! strips around each change, `film-E.svg`).

use rayon::prelude::*;
use serde::Serialize;
use srmr_draw::{
    film_strip_svg, learning_curves_svg, CurveFigure, DrawError, Frame, Scenery, Series, Style,
};
use srmr_lattice::{ChangeSpec, KeyError, World};
use srmr_learn::{
    level, measure, run_keep, AdaptPlan, AdaptSettings, ArmCurve, ArmKind, ChangeMeasure,
    LearnConfig, Regime,
};
use std::fmt::Write as _;

/// Everything an adaptation run produced, as `adapt.json` holds it.
#[derive(Clone, Debug, Serialize)]
pub struct AdaptRun {
    pub seed: u64,
    pub config: LearnConfig,
    pub adapt: AdaptSettings,
    /// The `[[change]]` tables as given.
    pub change: Vec<ChangeSpec>,
    /// Per change in time order; a change the keep arm never made (a long
    /// run's removal that kept waiting) has none.
    pub measures: Vec<Option<ChangeMeasure>>,
    pub keep: ArmCurve,
    /// Per change in time order (empty curves for a change never made).
    pub freeze: Vec<ArmCurve>,
    pub scratch: Vec<ArmCurve>,
}

/// Runs the plan: the keep arm (`on_episode` sees its episodes), then the
/// other arms on `threads` threads. Same seed, same results, at any
/// thread count: every arm has its own generators.
pub fn run(
    plan: &AdaptPlan,
    specs: &[ChangeSpec],
    world: &World,
    seed: u64,
    threads: usize,
    on_episode: &mut dyn FnMut(u64, f64),
) -> Result<AdaptRun, KeyError> {
    let (keep, forks) = run_keep(plan, world, seed, on_episode)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| KeyError {
            key: "threads".into(),
            problem: e.to_string(),
        })?;
    let jobs: Vec<(usize, ArmKind)> = (0..forks.len())
        .flat_map(|f| [(f, ArmKind::Freeze), (f, ArmKind::Scratch)])
        .collect();
    let curves: Vec<ArmCurve> = pool.install(|| {
        jobs.par_iter()
            .map(|&(f, kind)| forks[f].run(plan, kind, seed))
            .collect::<Result<_, _>>()
    })?;
    let n = plan.changes.len();
    let (mut freeze, mut scratch) = (vec![ArmCurve::default(); n], vec![ArmCurve::default(); n]);
    for (&(f, kind), curve) in jobs.iter().zip(curves) {
        let j = forks[f].change;
        match kind {
            ArmKind::Freeze => freeze[j] = curve,
            _ => scratch[j] = curve,
        }
    }
    let measures = (0..n)
        .map(|j| keep.made[j].map(|_| measure(plan, j, &keep, &freeze[j], &scratch[j])))
        .collect();
    Ok(AdaptRun {
        seed,
        config: plan.config.clone(),
        adapt: plan.settings.clone(),
        change: specs.to_vec(),
        measures,
        keep,
        freeze,
        scratch,
    })
}

fn film_name(episode: u64) -> String {
    format!("film-{episode}.svg")
}

fn episodes(n: Option<u64>) -> String {
    n.map_or("never".into(), |e| e.to_string())
}

impl AdaptRun {
    fn unit(&self) -> &'static str {
        match self.adapt.regime {
            Regime::Episodic => "episode",
            Regime::LongRun => "window",
        }
    }

    /// `adapt.md`: a table of the measures, one row per change.
    pub fn markdown(&self) -> String {
        let u = self.unit();
        let mut out = format!(
            "# Adaptation ({}), seed {}\n\n{} {u}s of {} steps, {:?} {:?}, {} modules at the start; levels are means over {} {u}s.\n\n",
            match self.adapt.regime {
                Regime::Episodic => "episodic",
                Regime::LongRun => "one long run",
            },
            self.seed,
            self.config.episodes,
            self.config.steps,
            self.config.learner,
            self.config.mode,
            self.config.modules,
            self.adapt.smooth,
        );
        out.push_str(&format!("| change | {u} (made) | before | after | drop | fresh | regain: keep | freeze | scratch | final: keep | freeze | scratch |\n"));
        out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (j, m) in self.measures.iter().enumerate() {
            let Some(m) = m else {
                let _ = writeln!(out, "| {j} | never made | | | | | | | | | | |");
                continue;
            };
            let _ = writeln!(
                out,
                "| {} `{}` | {} ({}) | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {:.2} | {:.2} | {:.2} |",
                m.change,
                m.kind,
                m.asked,
                m.made,
                m.before,
                m.after,
                m.drop,
                m.fresh,
                episodes(m.keep.regain),
                episodes(m.freeze.regain),
                episodes(m.scratch.regain),
                m.keep.last,
                m.freeze.last,
                m.scratch.last,
            );
        }
        if !self.keep.films.is_empty() {
            out.push_str(&format!("\n## Around the changes (keep learning)\n\nEach strip is one {u} of the keep arm, every {} steps.\n\n", self.keep.films[0].every));
            for f in &self.keep.films {
                let failed = if f.failed.is_empty() {
                    String::new()
                } else {
                    format!("; failed modules {:?}", f.failed)
                };
                let _ = writeln!(
                    out,
                    "*{u} {} ({}), reward {:.2}{failed}.*\n\n![{u} {}]({})\n",
                    f.episode,
                    self.film_when(f.episode),
                    f.reward,
                    f.episode,
                    film_name(f.episode)
                );
            }
        }
        out.push_str(&format!(
            "\n*Regain*: {u}s from the change to the first {} {u}s whose mean reward reaches 90% of *fresh* (the scratch arm's final level; 0: at once). Keep adapts faster than starting over when its regain is shorter than scratch's.\n",
            self.adapt.smooth
        ));
        out
    }

    /// The curves of the three arms (levels over `smooth` episodes), each
    /// change marked.
    pub fn figure(&self) -> CurveFigure {
        let s = self.adapt.smooth;
        let levels = |c: &ArmCurve| -> Vec<(f64, f64)> {
            let end = c.from + c.rewards.len() as u64;
            let every = (s / 4).max(1);
            (c.from..end)
                .filter(|e| (e + 1 - c.from).is_multiple_of(every))
                .map(|e| (e as f64, level(c, e, s)))
                .collect()
        };
        let mut series = vec![Series {
            name: "keep learning".into(),
            points: levels(&self.keep),
            error_bars: Vec::new(),
        }];
        for (name, arms) in [("freeze", &self.freeze), ("from scratch", &self.scratch)] {
            for (j, c) in arms
                .iter()
                .enumerate()
                .filter(|(_, c)| !c.rewards.is_empty())
            {
                series.push(Series {
                    name: if arms.len() > 1 {
                        format!("{name} at change {j}")
                    } else {
                        name.into()
                    },
                    points: levels(c),
                    error_bars: Vec::new(),
                });
            }
        }
        let marks = self
            .keep
            .made
            .iter()
            .zip(&self.measures)
            .filter_map(|(m, c)| Some(((*m)? as f64, c.as_ref()?.kind.clone())))
            .collect();
        CurveFigure {
            title: format!(
                "Adaptation ({}), {} modules, seed {}",
                match self.adapt.regime {
                    Regime::Episodic => "episodic",
                    Regime::LongRun => "one long run",
                },
                self.config.modules,
                self.seed
            ),
            x_label: self.unit().into(),
            y_label: format!("reward, mean of {s} {}s", self.unit()),
            series,
            marks,
        }
    }

    pub fn svg(&self) -> Result<String, DrawError> {
        learning_curves_svg(&self.figure(), &Style::default())
    }

    /// Where a filmed episode stands: before, at, or at the end of the
    /// span of the changes the keep arm made.
    fn film_when(&self, e: u64) -> String {
        let mut when = Vec::new();
        for (j, m) in self.keep.made.iter().enumerate() {
            let Some(m) = *m else { continue };
            let until = self
                .keep
                .made
                .get(j + 1)
                .copied()
                .flatten()
                .unwrap_or(self.config.episodes);
            if e + 1 == m {
                when.push(format!("the last before change {j}"));
            }
            if e == m {
                when.push(format!("the first after change {j}"));
            }
            if e + 1 == until {
                when.push(format!("the last after change {j}"));
            }
        }
        if when.is_empty() {
            "as planned; the change waited".into()
        } else {
            when.join(", ")
        }
    }

    /// The keep arm's films as `(file name, SVG)`.
    pub fn films(&self) -> Result<Vec<(String, String)>, DrawError> {
        self.keep
            .films
            .iter()
            .map(|f| {
                let frames: Vec<Frame> = f
                    .frames
                    .iter()
                    .map(|(t, cells)| Frame::new(*t, cells.clone()))
                    .collect();
                let style = Style {
                    scenery: Scenery::new(f.obstacles.clone(), f.outline.clone()),
                    ..Style::default()
                };
                Ok((film_name(f.episode), film_strip_svg(&frames, &style)?))
            })
            .collect()
    }
}
