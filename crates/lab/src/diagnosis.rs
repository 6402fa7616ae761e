//! The report's diagnosis: sensitivity sweeps with the paper's checks at
//! every swept value, the stuck criteria side by side, and the pilots that
//! chose the tuned step sizes.

use crate::catalogue::{find, label, Experiment, Test};
use crate::paper::PaperResults;
use crate::paper::Reported;
use crate::report::{
    compare_check, figure, load_with, stuck_check, stuck_reference, Check, Loaded,
};
use crate::store::StoreError;
use crate::sweep::Job;
use crate::tuning::Tuning;
use srmr_draw::{learning_curves_png, learning_curves_svg, CurveFigure, Series, Style};
use srmr_learn::{advance_windows, mean, standard_error, TestRun};
use std::fmt::Write as _;
use std::path::Path;

/// `mean ± se` (`–` for none).
fn ms(v: &[f64]) -> String {
    if v.is_empty() {
        "–".into()
    } else {
        format!("{:.2} ± {:.2}", mean(v), standard_error(v))
    }
}

/// A condition's test with a stuck number from the paper.
struct StuckRow<'l, 'c> {
    loaded: &'l Loaded<'c>,
    test: &'l Test,
    paper: Reported,
    stuck: Vec<f64>,
}

fn stuck_rows<'l, 'c>(
    e: &'l Experiment,
    loaded: &'l [Loaded<'c>],
    paper: &PaperResults,
) -> Vec<StuckRow<'l, 'c>> {
    let mut rows = Vec::new();
    for l in loaded {
        for (ti, test) in e.tests.iter().enumerate() {
            let Some(p) = stuck_reference(l.condition, ti, paper) else {
                continue;
            };
            let stuck = l.stuck(test);
            if !stuck.is_empty() {
                rows.push(StuckRow {
                    loaded: l,
                    test,
                    paper: p,
                    stuck,
                });
            }
        }
    }
    rows
}

impl StuckRow<'_, '_> {
    fn check(&self, ours: &[f64]) -> Check {
        let c = self.loaded.condition;
        stuck_check(c, &self.test.for_subject(&c.subject), ours, self.paper)
    }

    /// Runs in 10 that `stuck` calls stuck, per trial.
    fn count(&self, stuck: &dyn Fn(&TestRun) -> bool) -> Vec<f64> {
        self.loaded.per_trial(self.test, |runs| {
            10.0 * runs.iter().filter(|r| stuck(r)).count() as f64 / runs.len() as f64
        })
    }
}

/// Other stuck criteria: the progress criterion at other thresholds and
/// windows (`TestRun::advances`), and the shape criterion.
type Criterion = (&'static str, fn(&TestRun) -> bool);
const CRITERIA: [Criterion; 7] = [
    ("0.25 cells", |r| r.advances[1] < 0.25),
    ("1 cell", |r| r.advances[1] < 1.0),
    ("2 cells", |r| r.advances[1] < 2.0),
    ("window T/10", |r| r.advances[0] < 0.5),
    ("window T/2", |r| r.advances[2] < 0.5),
    ("window T", |r| r.advances[3] < 0.5),
    ("shape", |r| r.recurrent),
];

/// The paper's stuck numbers against both of our criteria, and where they
/// differ, the progress criterion swept over its window and threshold.
pub(crate) fn stuck_resemblance(e: &Experiment, loaded: &[Loaded], paper: &PaperResults) -> String {
    let rows = stuck_rows(e, loaded, paper);
    if rows.is_empty() {
        return String::new();
    }
    let gap = |shape: bool| {
        rows.iter()
            .map(|r| {
                (mean(&if shape {
                    r.count(&|t| t.recurrent)
                } else {
                    r.stuck.clone()
                }) - r.paper.mean)
                    .abs()
            })
            .sum::<f64>()
            / rows.len() as f64
    };
    let (progress, shape) = (gap(false), gap(true));
    let mut out = format!(
        "Stuck, two ways: the progress criterion (SPEC §9) is {progress:.1} runs in 10 from the paper's numbers on average, the shape criterion (`docs/stuck.md`) {shape:.1}; the paper's numbers resemble the {} one here.\n\n",
        if shape < progress { "shape" } else { "progress" }
    );
    let agree =
        |f: &dyn Fn(&StuckRow) -> Vec<f64>| rows.iter().filter(|r| r.check(&f(r)).pass).count();
    let mut tally = vec![format!("SPEC {}", agree(&|r| r.stuck.clone()))];
    tally.extend(
        CRITERIA
            .iter()
            .map(|(name, c)| format!("{name} {}", agree(&|r| r.count(c)))),
    );
    let _ = writeln!(
        out,
        "Of the paper's {} stuck numbers here, each criterion agrees with: {}.\n",
        rows.len(),
        tally.join(", ")
    );
    let failing: Vec<&StuckRow> = rows.iter().filter(|r| !r.check(&r.stuck).pass).collect();
    if failing.is_empty() {
        return out;
    }
    let _ = writeln!(
        out,
        "The stuck criterion swept where ours differs from the paper: runs in 10 whose centre of mass advanced less than a threshold over a window (SPEC: 0.5 cells over max(10, T/5) steps; the thresholds are over that window, the windows at 0.5 cells), and the shape criterion. Windows of each row in brackets.\n\n| condition | paper | SPEC | {} |\n|---|---|---|{}",
        CRITERIA.map(|c| c.0).join(" | "),
        "---|".repeat(CRITERIA.len())
    );
    for r in failing {
        let cells: Vec<String> = CRITERIA.iter().map(|(_, f)| ms(&r.count(f))).collect();
        let t = r.test.for_subject(&r.loaded.condition.subject);
        let _ = writeln!(
            out,
            "| {} ({}, windows {:?}) | {:.1} ± {:.1} | {} | {} |",
            label(r.loaded.condition),
            t.name,
            advance_windows(t.steps),
            r.paper.mean,
            r.paper.spread,
            ms(&r.stuck),
            cells.join(" | ")
        );
    }
    out.push('\n');
    out
}

/// For every stuck check: which other criteria agree with the paper.
pub(crate) fn stuck_findings(
    e: &Experiment,
    loaded: &[Loaded],
    paper: &PaperResults,
) -> Vec<Finding> {
    stuck_rows(e, loaded, paper)
        .iter()
        .map(|r| {
            let (mut agrees, mut differs) = (Vec::new(), Vec::new());
            for (name, f) in CRITERIA {
                let into = if r.check(&r.count(&f)).pass {
                    &mut agrees
                } else {
                    &mut differs
                };
                into.push(name.to_string());
            }
            Finding {
                check: r.check(&r.stuck).id,
                axis: "the stuck criterion".into(),
                agrees,
                differs,
            }
        })
        .collect()
}

/// What a sweep says about one of the paper's checks.
pub(crate) struct Finding {
    /// The check's id.
    pub check: String,
    /// The swept keys.
    pub axis: String,
    /// Values where the check agrees with the paper, and where it does not.
    pub agrees: Vec<String>,
    pub differs: Vec<String>,
}

/// Every sweep of `e`: a table and a plot each, the paper's checks at each
/// swept value, and what they say about each check.
pub(crate) fn sweeps(
    dir: &Path,
    e: &Experiment,
    main: &[Loaded],
    paper: &PaperResults,
) -> Result<(String, Vec<Finding>), StoreError> {
    let mut out = String::new();
    let mut findings: Vec<Finding> = Vec::new();
    for (k, sweep) in e.sweeps.iter().enumerate() {
        let axis = &sweep.axes[0];
        let _ = writeln!(out, "### Sensitivity to `{}`\n", axis.name());
        // A point that is its condition, unchanged, counts all of that
        // condition's trials: there the checks are the experiment's own.
        let lines: Vec<Vec<Loaded>> = sweep
            .lines
            .iter()
            .map(|line| {
                let base = main.iter().find(|m| label(m.condition) == line.base);
                line.points
                    .iter()
                    .map(
                        |c| match base.filter(|b| b.condition.subject == c.subject) {
                            Some(b) => load_with(dir, b.condition, |t| Job::of(e, b.condition, t)),
                            None => load_with(dir, c, |t| Job::of(e, c, t)),
                        },
                    )
                    .collect()
            })
            .collect();
        let present: usize = lines.iter().flatten().map(|l| l.records.len()).sum();
        if present == 0 {
            let _ = writeln!(
                out,
                "Not run yet: `srmr reproduce {} --sweeps` runs it.\n",
                e.id
            );
            continue;
        }
        let _ = writeln!(
            out,
            "| condition | {} | trials | learning reward (last 1,000 episodes) | test reward | stuck (of 10) | stuck, shape (of 10) |\n|---|---|---|---|---|---|---|",
            axis.name()
        );
        let test = &e.tests[0];
        let (xs, x_label) = axis.positions();
        let mut series = Vec::new();
        for (line, loaded) in sweep.lines.iter().zip(&lines) {
            let name = if line.fixed.is_empty() {
                line.base.clone()
            } else {
                format!("{} ({})", line.base, line.fixed)
            };
            let mut bars = Vec::new();
            for (i, l) in loaded.iter().enumerate() {
                let learning = l.learning();
                let _ = writeln!(
                    out,
                    "| {name} | {} | {} | {} | {} | {} | {} |",
                    axis.label(i),
                    l.records.len(),
                    ms(&learning),
                    ms(&l.reward(test)),
                    ms(&l.stuck(test)),
                    ms(&l.recurrent(test))
                );
                if !learning.is_empty() {
                    bars.push((xs[i], mean(&learning), standard_error(&learning)));
                }
            }
            series.push(Series {
                name,
                points: bars.iter().map(|b| (b.0, b.1)).collect(),
                error_bars: bars,
            });
        }
        out.push('\n');
        let fig = CurveFigure {
            title: format!("{}: learning reward against {}", e.id, axis.name()),
            x_label,
            y_label: "learning reward, last 1,000 episodes (mean ± SE)".into(),
            series,
            marks: Vec::new(),
        };
        let style = Style::default();
        let stem = format!("{}-sweep-{}", e.id, k + 1);
        if let Some(name) = figure(dir, &stem, learning_curves_svg(&fig, &style), |p| {
            learning_curves_png(&fig, &style, p)
        })? {
            let _ = writeln!(out, "![{} sweep {}]({name})\n", e.id, k + 1);
        }
        let rows = checks_at_points(e, sweep, &lines, main, paper);
        if !rows.is_empty() {
            let _ = writeln!(
                out,
                "The paper's checks at each value (✓ agrees, ✗ differs, – not run). A point with fewer trials than the experiment's own condition tests with less power, which favours a claim of no difference (≈).\n\n| check | {} |\n|---|{}",
                axis.labels().join(" | "),
                "---|".repeat(axis.values.len())
            );
            for (id, marks) in &rows {
                let cells: Vec<&str> = marks
                    .iter()
                    .map(|m| match m {
                        Some(true) => "✓",
                        Some(false) => "✗",
                        None => "–",
                    })
                    .collect();
                let _ = writeln!(out, "| {id} | {} |", cells.join(" | "));
                let pick = |want: bool| -> Vec<String> {
                    marks
                        .iter()
                        .zip(axis.labels())
                        .filter(|(m, _)| **m == Some(want))
                        .map(|(_, v)| v)
                        .collect()
                };
                findings.push(Finding {
                    check: id.clone(),
                    axis: axis.name(),
                    agrees: pick(true),
                    differs: pick(false),
                });
            }
            out.push('\n');
        }
    }
    Ok((out, findings))
}

/// The paper's checks (its claims and stuck numbers) at each value of the
/// sweep's first axis: per check, agrees, differs, or not run.
fn checks_at_points(
    e: &Experiment,
    sweep: &crate::sensitivity::Sweep,
    lines: &[Vec<Loaded>],
    main: &[Loaded],
    paper: &PaperResults,
) -> Vec<(String, Vec<Option<bool>>)> {
    let values = sweep.axes[0].values.len();
    let test = &e.tests[0];
    let mut rows: Vec<(String, Vec<Option<bool>>)> = Vec::new();
    let note = |id: &str, i: usize, pass: bool, rows: &mut Vec<(String, Vec<Option<bool>>)>| {
        let row = match rows.iter().position(|r| r.0 == id) {
            Some(r) => r,
            None => {
                rows.push((id.to_string(), vec![None; values]));
                rows.len() - 1
            }
        };
        rows[row].1[i] = Some(pass);
    };
    for (li, line) in sweep.lines.iter().enumerate() {
        let Some(base) = find(&e.conditions, &line.base) else {
            continue;
        };
        for (i, l) in lines[li].iter().enumerate() {
            if l.records.is_empty() {
                continue;
            }
            for c in &e.compare {
                let (Some(a), Some(b)) = (find(&e.conditions, &c.a), find(&e.conditions, &c.b))
                else {
                    continue;
                };
                let line_of = |cond: &crate::Condition| {
                    sweep
                        .lines
                        .iter()
                        .position(|o| o.base == label(cond) && o.fixed == line.fixed)
                };
                // The other side at the same value when it is swept too,
                // else its own trials.
                let main_of = |cond: &crate::Condition| main.iter().find(|m| m.condition == cond);
                let pair = if label(a) == line.base {
                    line_of(b)
                        .map(|k| &lines[k][i])
                        .or_else(|| main_of(b))
                        .map(|lb| (l, lb))
                } else if label(b) == line.base && line_of(a).is_none() {
                    main_of(a).map(|la| (la, l))
                } else {
                    None
                };
                let Some((la, lb)) = pair else { continue };
                if la.records.is_empty() || lb.records.is_empty() {
                    continue;
                }
                let (_, check) = compare_check(c, la, lb, test);
                note(&key(&check, &line.fixed), i, check.pass, &mut rows);
            }
            for (ti, t) in e.tests.iter().enumerate() {
                let Some(p) = stuck_reference(base, ti, paper) else {
                    continue;
                };
                let stuck = l.stuck(t);
                if stuck.is_empty() {
                    continue;
                }
                let check = stuck_check(base, &t.for_subject(&base.subject), &stuck, p);
                note(&key(&check, &line.fixed), i, check.pass, &mut rows);
            }
        }
    }
    rows
}

/// A check's id at a sweep point with further axes fixed.
fn key(check: &Check, fixed: &str) -> String {
    if fixed.is_empty() {
        check.id.clone()
    } else {
        format!("{} ({fixed})", check.id)
    }
}

/// For each check that differs from the paper under the paper's settings:
/// which swept choices turn it, or that none does.
pub(crate) fn diagnose(e: &Experiment, checks: &[Check], findings: &[Finding]) -> String {
    let failed: Vec<&Check> = checks.iter().filter(|c| !c.pass).collect();
    if failed.is_empty() {
        return String::new();
    }
    let mut out = String::from("**Diagnosis.**");
    if findings.is_empty() {
        if e.sweeps.is_empty() {
            out += " No sweep is defined for this experiment.\n\n";
        } else {
            let _ = writeln!(
                out,
                " The sweeps have not been run (`srmr reproduce {} --sweeps`).\n",
                e.id
            );
        }
        return out;
    }
    out.push('\n');
    for c in failed {
        let about: Vec<&Finding> = findings
            .iter()
            .filter(|f| f.check == c.id || f.check.starts_with(&format!("{} (", c.id)))
            .collect();
        if about.is_empty() {
            let _ = writeln!(
                out,
                "- {}: no sweep varies it{}.",
                c.id,
                if e.sweeps.is_empty() {
                    ""
                } else {
                    " (or the sweeps have not been run)"
                }
            );
            continue;
        }
        let turning: Vec<String> = about
            .iter()
            .filter(|f| !f.agrees.is_empty())
            .map(|f| {
                format!(
                    "{} (agrees at {}; differs at {})",
                    quoted(&f.axis),
                    f.agrees.join(", "),
                    if f.differs.is_empty() {
                        "none".into()
                    } else {
                        f.differs.join(", ")
                    }
                )
            })
            .collect();
        let axes: Vec<String> = about
            .iter()
            .map(|f| quoted(&f.axis))
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        if turning.is_empty() {
            let _ = writeln!(
                out,
                "- {}: differs from the paper at every value of {} we tried: a robust disagreement over these choices.",
                c.id,
                axes.join(", ")
            );
        } else {
            let _ = writeln!(out, "- {}: turns on {}.", c.id, turning.join("; "));
        }
    }
    out.push('\n');
    out
}

/// A config key in backticks; "the stuck criterion" as it is.
fn quoted(axis: &str) -> String {
    if axis.starts_with("the ") {
        axis.to_string()
    } else {
        format!("`{axis}`")
    }
}

/// The pilots: each grid point's learning reward, the point the rule picks,
/// and whether it is the value the catalogue records.
pub(crate) fn tuning(dir: &Path, tunings: &[Tuning], differs: &mut Vec<String>) -> String {
    if tunings.is_empty() {
        return String::new();
    }
    let mut out = String::from("## Tuning: step sizes the paper does not give\n\nChosen by a pilot (`experiments/tuning.toml`, `srmr reproduce --pilot`): pilot trials have seeds of their own, and the rule is the highest mean learning reward over the last 1,000 episodes, never a verdict. Every experiment's verdict is given under the paper's settings and under the tuned ones.\n\n");
    for t in tunings {
        let _ = writeln!(
            out,
            "### {}\n\n{}\n\nRecorded: **{}**.\n",
            t.name,
            t.what,
            t.chosen_text()
        );
        let loaded: Vec<Loaded> = t
            .pilot
            .iter()
            .map(|c| load_with(dir, c, |k| Job::pilot(c, k)))
            .collect();
        if loaded.iter().all(|l| l.records.is_empty()) {
            out += "The pilot has not been run here (`srmr reproduce --pilot`).\n\n";
            continue;
        }
        let _ = writeln!(
            out,
            "| pilot point | trials | learning reward (last 1,000 episodes) |\n|---|---|---|"
        );
        let mut best: Option<(usize, f64)> = None;
        for (i, l) in loaded.iter().enumerate() {
            let v = l.learning();
            let _ = writeln!(
                out,
                "| {} | {} | {} |",
                l.condition.name,
                l.records.len(),
                ms(&v)
            );
            if !v.is_empty() && best.is_none_or(|(_, b)| mean(&v) > b) {
                best = Some((i, mean(&v)));
            }
        }
        let missing: usize = loaded.iter().map(|l| l.missing.len()).sum();
        if let Some((i, _)) = best {
            let picked = &t.points[i];
            let verdict = if *picked == t.chosen {
                "the recorded value".to_string()
            } else {
                differs.push(format!(
                    "the pilot `{}` picks {}, tuning.toml records {}",
                    t.name,
                    t.pilot[i].name,
                    t.chosen_text()
                ));
                "**not the recorded value**: at this scale the pilot picks another point (the recorded one is the paper-scale pilot's)".to_string()
            };
            let _ = writeln!(
                out,
                "\nThe pilot picks {}: {verdict}{}.\n",
                t.pilot[i].name,
                if missing > 0 {
                    format!(" ({missing} pilot trials missing)")
                } else {
                    String::new()
                }
            );
        }
    }
    out
}
