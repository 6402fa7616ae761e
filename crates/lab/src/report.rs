//! The report: `report.md` with every figure and table beside the paper's,
//! built from whatever trials are in the results directory.

use crate::catalogue::{
    label, Claim, Comparison, Condition, Experiment, Part, Subject, Test, View,
};
use crate::diagnosis;
use crate::files::Output;
use crate::films::film;
use crate::paper::{PaperResults, Reported};
use crate::store::{trial_path, write_atomic, StoreError, TrialProblem, TrialRecord};
use crate::sweep::{load as load_trial, Job, Skipped, CURVE_BLOCK};
use crate::tuning::Tuning;
use srmr_draw::{
    film_strip_png, film_strip_svg, learning_curves_png, learning_curves_svg, rules_png, rules_svg,
    CurveFigure, DrawError, Frame, Recorder, RulePicture, Series, Style,
};
use srmr_lattice::{stream, Episode};
use srmr_learn::{
    bootstrap_ci, distill, is_stuck, mean, mean_sd, sd, smoothed_mean_curve, standard_error,
    welch_t_test, Distilled, PolicyController, TestProtocol,
};
use std::fmt::Write as _;
use std::path::Path;

/// One condition's trials as found on disk.
pub(crate) struct Loaded<'a> {
    pub condition: &'a Condition,
    pub records: Vec<TrialRecord>,
    pub missing: Vec<u64>,
    /// Trial files that are there but do not count (see [`Job::check`]).
    pub skipped: Vec<Skipped>,
}

/// What the report could not use.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReportSummary {
    /// Trials not there (not yet run, or on another shard).
    pub missing: usize,
    /// Trial files there but unreadable or not their trial, with the
    /// reason; counted as missing.
    pub skipped: Vec<Skipped>,
    /// Tunings whose pilot, as run here, picks another value than the recorded one.
    pub pilots_differ: Vec<String>,
}

impl Loaded<'_> {
    pub fn per_trial(&self, test: &Test, f: impl Fn(&[srmr_learn::TestRun]) -> f64) -> Vec<f64> {
        let key = test.for_subject(&self.condition.subject).key();
        self.records
            .iter()
            .filter_map(|r| r.tests.get(&key))
            .map(|runs| f(runs))
            .collect()
    }

    /// Stuck runs per 10 test runs (the paper's tables count out of 10).
    pub fn stuck(&self, test: &Test) -> Vec<f64> {
        self.per_trial(test, |runs| {
            10.0 * runs.iter().filter(|r| r.stuck).count() as f64 / runs.len() as f64
        })
    }

    /// Test runs per 10 that the shape criterion calls stuck.
    pub fn recurrent(&self, test: &Test) -> Vec<f64> {
        self.per_trial(test, |runs| {
            10.0 * runs.iter().filter(|r| r.recurrent).count() as f64 / runs.len() as f64
        })
    }

    fn frozen(&self, test: &Test) -> Vec<f64> {
        self.per_trial(test, |runs| {
            10.0 * runs.iter().filter(|r| r.frozen).count() as f64 / runs.len() as f64
        })
    }

    /// Mean success measure per trial (the task's; none for locomotion).
    pub fn success(&self, test: &Test) -> Vec<f64> {
        let key = test.for_subject(&self.condition.subject).key();
        self.records
            .iter()
            .filter_map(|r| r.tests.get(&key))
            .filter_map(|runs| {
                let s: Vec<f64> = runs.iter().filter_map(|r| r.success).collect();
                (!s.is_empty()).then(|| mean(&s))
            })
            .collect()
    }

    pub fn reward(&self, test: &Test) -> Vec<f64> {
        self.per_trial(test, |runs| mean_sd(runs).0)
    }

    /// What a comparison of test rewards takes as the sample: per-trial
    /// means, or for a controller (one trial: nothing learned, nothing to
    /// vary between trials) the rewards of its test runs.
    pub fn reward_sample(&self, test: &Test) -> Vec<f64> {
        match self.condition.subject {
            Subject::Learn(_) | Subject::Adapt(_) => self.reward(test),
            Subject::Controller { .. } => {
                let key = test.for_subject(&self.condition.subject).key();
                self.records
                    .iter()
                    .filter_map(|r| r.tests.get(&key))
                    .flatten()
                    .map(|r| r.reward)
                    .collect()
            }
        }
    }

    /// An adaptation measure per trial (`crate::catalogue::ADAPT_METRICS`).
    pub fn measure(&self, name: &str) -> Vec<f64> {
        self.records
            .iter()
            .filter_map(|r| r.measures.get(name).copied())
            .collect()
    }

    /// Mean learning reward over each trial's last 1,000 episodes.
    pub fn learning(&self) -> Vec<f64> {
        let blocks = 1000 / CURVE_BLOCK;
        self.records
            .iter()
            .filter(|r| !r.curve.is_empty())
            .map(|r| mean(&r.curve[r.curve.len().saturating_sub(blocks)..]))
            .collect()
    }
}

impl Loaded<'_> {
    /// Mean learning reward over each trial's first quarter of episodes: how
    /// fast it learns (the area under the start of its curve).
    fn early(&self) -> Vec<f64> {
        self.records
            .iter()
            .filter(|r| !r.curve.is_empty())
            .map(|r| mean(&r.curve[..r.curve.len().div_ceil(4)]))
            .collect()
    }
}

/// A check of ours against the paper.
pub(crate) struct Check {
    /// Which check (the same at every sweep point), e.g. the claim.
    pub id: String,
    pub what: String,
    pub pass: bool,
}

/// Writes `dir/report.md` and its figures; returns what it could not use.
pub fn write(
    dir: &Path,
    experiments: &[Experiment],
    paper: &PaperResults,
    tunings: &[Tuning],
) -> Result<ReportSummary, StoreError> {
    let mut body = String::new();
    let mut headline = String::from(
        "| experiment | paper | verdict, the paper's settings | verdict, tuned | checks |\n|---|---|---|---|---|\n",
    );
    let mut missing_total = 0;
    let mut skipped: Vec<Skipped> = Vec::new();
    let mut note_skipped = |loaded: &[Loaded]| {
        for s in loaded.iter().flat_map(|l| &l.skipped) {
            if !skipped.contains(s) {
                skipped.push(s.clone());
            }
        }
    };
    let (mut beyond, mut beyond_headline) = (
        String::new(),
        String::from("| experiment | hypotheses | verdict | checks |\n|---|---|---|---|\n"),
    );
    for e in experiments {
        let loaded: Vec<Loaded> = e.conditions.iter().map(|c| load(dir, e, c)).collect();
        if e.part == Part::Beyond {
            missing_total += loaded.iter().map(|l| l.missing.len()).sum::<usize>();
            note_skipped(&loaded);
            beyond += &beyond_section(dir, e, &loaded, paper, &mut beyond_headline)?;
            continue;
        }
        let missing: usize = loaded.iter().map(|l| l.missing.len()).sum();
        missing_total += missing;
        note_skipped(&loaded);
        let (section, checks) = experiment_section(dir, e, &e.conditions, &loaded, paper, "")?;
        let (stated, why) = verdict(&checks, missing, Part::Paper);
        let passed = checks.iter().filter(|c| c.pass).count();
        let mut short = if checks.is_empty() {
            "no number to check".to_string()
        } else {
            format!("{passed} of {} checks agree", checks.len())
        };
        let _ = writeln!(
            body,
            "<a id=\"{}\"></a>\n## {} — {}\n\n*{}.* {}\n",
            e.id, e.id, e.title, e.paper, e.notes
        );
        body += &section;
        let _ = writeln!(body, "**Verdict, the paper's settings: {stated}.** {why}\n");
        list_checks(&mut body, &checks);
        let tuned_verdict = if e.tunings.is_empty() {
            "(nothing tuned)".to_string()
        } else {
            let loaded_tuned: Vec<Loaded> = e.tuned.iter().map(|c| load(dir, e, c)).collect();
            let missing_tuned: usize = loaded_tuned
                .iter()
                .zip(&e.conditions)
                .filter(|(l, c)| l.condition != *c)
                .map(|(l, _)| l.missing.len())
                .sum();
            missing_total += missing_tuned;
            note_skipped(&loaded_tuned);
            let (section, checks) =
                experiment_section(dir, e, &e.tuned, &loaded_tuned, paper, "-tuned")?;
            let (v, why) = verdict(&checks, missing + missing_tuned, Part::Paper);
            let passed = checks.iter().filter(|c| c.pass).count();
            if !checks.is_empty() {
                short += &format!("; tuned: {passed} of {}", checks.len());
            }
            let _ = writeln!(
                body,
                "### Under the tuned settings ({})\n",
                e.tunings.join(", ")
            );
            body += &section;
            let _ = writeln!(body, "**Verdict, tuned: {v}.** {why}\n");
            list_checks(&mut body, &checks);
            format!("**{v}**")
        };
        let (sweeps, mut findings) = diagnosis::sweeps(dir, e, &loaded, paper)?;
        findings.extend(diagnosis::stuck_findings(e, &loaded, paper));
        body += &sweeps;
        body += &diagnosis::diagnose(e, &checks, &findings);
        let _ = writeln!(
            headline,
            "| [{}](#{}) {} | {} | **{stated}** | {tuned_verdict} | {short} |",
            e.id, e.id, e.title, e.paper
        );
        body += &provenance(e, &loaded);
    }
    let mut out =
        String::from("# srmr: reproduction of Varshavskaya, Kaelbling & Rus (IJRR 2008)\n\n");
    let scale = std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<crate::Manifest>(&t).ok());
    if let Some(m) = scale {
        let _ = writeln!(out, "srmr {}, scale `{}`. Ours: mean ± standard error over trials, with a 95% bootstrap confidence interval; the paper's numbers beside them.\n", m.srmr_version, m.scale);
    }
    if missing_total > 0 {
        let _ = writeln!(out, "**{missing_total} trials are missing** (not yet run, run on another shard, or skipped as invalid); the numbers below use the trials present.\n");
    }
    skipped.sort_by(|a, b| a.path.cmp(&b.path));
    if !skipped.is_empty() {
        let _ = writeln!(
            out,
            "**{} trial files were skipped** (there, but not the trial they should be; `srmr reproduce` runs them again):\n",
            skipped.len()
        );
        for s in &skipped {
            let name = s.path.strip_prefix(dir).unwrap_or(&s.path);
            let _ = writeln!(out, "- `{}`: {}", name.display(), s.reason);
        }
        out.push('\n');
    }
    out += &headline;
    out.push('\n');
    let mut pilots_differ = Vec::new();
    out += &diagnosis::tuning(dir, tunings, &mut pilots_differ);
    out += &body;
    if !beyond.is_empty() {
        out += "<a id=\"beyond\"></a>\n# Beyond the paper\n\n**Not from the paper.** srmr's own experiments in worlds and tasks the paper does not have (`docs/worlds.md`): terrain, goals, shapes. Each states its hypotheses as claims and is judged against them; there are no published numbers to compare with.\n\n";
        out += &beyond_headline;
        out.push('\n');
        out += &beyond;
    }
    write_atomic(&dir.join("report.md"), out.as_bytes())?;
    Ok(ReportSummary {
        missing: missing_total,
        skipped,
        pilots_differ,
    })
}

/// An experiment of the catalogue's second part: its figures, tables and
/// films, judged against its own hypotheses.
fn beyond_section(
    dir: &Path,
    e: &Experiment,
    loaded: &[Loaded],
    paper: &PaperResults,
    headline: &mut String,
) -> Result<String, StoreError> {
    let missing: usize = loaded.iter().map(|l| l.missing.len()).sum();
    let (section, checks) = experiment_section(dir, e, &e.conditions, loaded, paper, "")?;
    let (v, why) = verdict(&checks, missing, Part::Beyond);
    let passed = checks.iter().filter(|c| c.pass).count();
    let _ = writeln!(
        headline,
        "| [{}](#{}) {} | {} | **{v}** | {passed} of {} |",
        e.id,
        e.id,
        e.title,
        e.paper,
        checks.len()
    );
    let mut out = format!(
        "<a id=\"{}\"></a>\n## {} — {} (not from the paper)\n\n*{}.* {}\n\n",
        e.id, e.id, e.title, e.paper, e.notes
    );
    out += &section;
    let _ = writeln!(out, "**Verdict: {v}.** {why}\n");
    list_checks(&mut out, &checks);
    out += &provenance(e, loaded);
    Ok(out)
}

fn list_checks(body: &mut String, checks: &[Check]) {
    if !checks.is_empty() {
        for c in checks {
            let _ = writeln!(body, "- {} {}", if c.pass { "✓" } else { "✗" }, c.what);
        }
        body.push('\n');
    }
}

fn load<'a>(dir: &Path, e: &Experiment, condition: &'a Condition) -> Loaded<'a> {
    load_with(dir, condition, |trial| Job::of(e, condition, trial))
}

/// A condition's trials, each checked against the job `job(trial)`.
pub(crate) fn load_with<'a>(
    dir: &Path,
    condition: &'a Condition,
    job: impl Fn(u64) -> Job,
) -> Loaded<'a> {
    let mut loaded = Loaded {
        condition,
        records: Vec::new(),
        missing: Vec::new(),
        skipped: Vec::new(),
    };
    for trial in 0..condition.trials {
        let job = job(trial);
        match load_trial(dir, &job) {
            Ok(r) => loaded.records.push(r),
            Err(TrialProblem::Missing) => loaded.missing.push(trial),
            Err(TrialProblem::Invalid(reason)) => {
                loaded.missing.push(trial);
                loaded.skipped.push(Skipped {
                    path: trial_path(dir, &job.key, trial),
                    reason,
                });
            }
        }
    }
    loaded
}

pub(crate) fn slug(s: &str) -> String {
    let s: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    s.split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// `mean ± se [lo, hi]` with a fixed-seed bootstrap.
fn summary(values: &[f64], seed: u64) -> String {
    if values.is_empty() {
        return "–".into();
    }
    let (lo, hi) = bootstrap_ci(values, 0.95, 2000, &mut stream(seed, 0));
    format!(
        "{:.2} ± {:.2} [{:.2}, {:.2}]",
        mean(values),
        standard_error(values),
        lo,
        hi
    )
}

/// The figures, tables and checks of `conditions` (the experiment's, or
/// its tuned ones: `variant` is then `-tuned`, for the figures' names).
fn experiment_section(
    dir: &Path,
    e: &Experiment,
    conditions: &[Condition],
    loaded: &[Loaded],
    paper: &PaperResults,
    variant: &str,
) -> Result<(String, Vec<Check>), StoreError> {
    let mut out = String::new();
    let mut checks = Vec::new();
    if e.curves {
        for panel in e.panels() {
            let stem = if panel.is_empty() {
                format!("{}{variant}", e.id)
            } else {
                format!("{}{variant}-{}", e.id, slug(&panel))
            };
            if let Some(fig) = curves(e, loaded, &panel) {
                let style = Style::default();
                if let Some(name) = figure(dir, &stem, learning_curves_svg(&fig, &style), |p| {
                    learning_curves_png(&fig, &style, p)
                })? {
                    let _ = writeln!(out, "![{} {}]({name})\n", e.id, panel);
                }
            }
        }
    }
    if loaded
        .iter()
        .any(|l| matches!(l.condition.subject, Subject::Adapt(_)))
    {
        out += &adaptation_table(loaded);
    }
    // The table of test results, beside the paper's numbers (the second
    // part's: beside the task's success measure).
    let tested: Vec<&Loaded> = loaded
        .iter()
        .filter(|l| !matches!(l.condition.subject, Subject::Adapt(_)))
        .collect();
    let tasks = e.part == Part::Beyond;
    let (first, last) = if tasks {
        (" success |", "")
    } else {
        ("", " paper |")
    };
    if !tested.is_empty() {
        let _ = writeln!(out, "| condition | trials | test | test reward |{first} stuck (of 10 runs) | stuck, shape (of 10) | frozen (of 10 runs) |{last}\n|---|---|---|---|---|---|---|---|");
    }
    for (k, l) in tested.iter().enumerate() {
        for (ti, test) in e.tests.iter().enumerate() {
            let t = test.for_subject(&l.condition.subject);
            let seed = 1000 + k as u64 * 10 + ti as u64;
            let reward = l.reward(test);
            let stuck = l.stuck(test);
            let reference = l.condition.paper.get(ti);
            let reported = reference.and_then(|r| paper.get(r));
            let paper_cell = match (reference, reported) {
                (Some(r), Some(p)) if r.starts_with("hand_vs_learned") => {
                    format!("reward {:.1} (sd {:.1})", p.mean, p.spread)
                }
                (Some(_), Some(p)) => format!("stuck {:.1} ± {:.1}", p.mean, p.spread),
                (Some(_), None) => "(no number)".into(),
                _ => String::new(),
            };
            // The second part's tables have the task's success measure
            // where the paper's have the paper's numbers.
            let (first, last) = if tasks {
                let success = l.success(test);
                let cell = if success.is_empty() {
                    "–".to_string()
                } else {
                    summary(&success, seed + 4)
                };
                (format!(" {cell} |"), String::new())
            } else {
                (String::new(), format!(" {paper_cell} |"))
            };
            let _ = writeln!(
                out,
                "| {} | {} | {} (T = {}, {} runs, {}) | {} |{first} {} | {} | {} |{last}",
                label(l.condition),
                l.records.len(),
                t.name,
                t.steps,
                t.runs,
                t.order,
                summary(&reward, seed),
                summary(&stuck, seed + 5),
                summary(&l.recurrent(test), seed + 6),
                summary(&l.frozen(test), seed + 7),
            );
            if let Some(p) = stuck_reference(l.condition, ti, paper).filter(|_| !stuck.is_empty()) {
                checks.push(stuck_check(l.condition, &t, &stuck, p));
            }
        }
    }
    out.push('\n');
    if !tasks {
        out += &diagnosis::stuck_resemblance(e, loaded, paper);
    }
    if !e.compare.is_empty() {
        let claim = if tasks {
            "the hypothesis | ours (per-trial means; a controller's, per test run)"
        } else {
            "the paper says | ours (per-trial means)"
        };
        let _ = writeln!(out, "| {claim} | Welch's t-test |\n|---|---|---|");
        for c in &e.compare {
            let find = |label: &str| {
                loaded
                    .iter()
                    .find(|l| Some(l.condition) == crate::catalogue::find(conditions, label))
            };
            let (Some(a), Some(b)) = (find(&c.a), find(&c.b)) else {
                continue;
            };
            let test = c
                .test
                .as_ref()
                .and_then(|n| e.tests.iter().find(|t| t.name == *n))
                .unwrap_or(&e.tests[0]);
            let (row, check) = compare_check(c, a, b, test);
            out += &row;
            checks.push(check);
        }
        out.push('\n');
    }
    match e.view {
        _ if !variant.is_empty() => {}
        View::Table => out += &crate::films::cube_films_view(dir, e, loaded)?,
        View::Rules => out += &rules_view(dir, e, loaded)?,
        View::HandVsLearned => out += &hand_vs_learned(dir, e, loaded, paper, &mut checks)?,
        View::StuckPictures => out += &stuck_pictures(dir, e, loaded)?,
        View::Films => out += &crate::films::films(dir, e, loaded)?,
    }
    Ok((out, checks))
}

/// The table row and the check of one of the paper's claims.
pub(crate) fn compare_check(
    c: &Comparison,
    a: &Loaded,
    b: &Loaded,
    first: &Test,
) -> (String, Check) {
    let metric = |l: &Loaded| match c.metric.as_str() {
        "learning" => l.learning(),
        "early" => l.early(),
        m if crate::catalogue::ADAPT_METRICS.contains(&m) => l.measure(m),
        _ => l.reward_sample(first),
    };
    let (va, vb) = (metric(a), metric(b));
    let t = welch_t_test(&va, &vb);
    let relation = match c.claim {
        Claim::Greater => format!("{} > {}", c.a, c.b),
        Claim::Different => format!("{} ≠ {}", c.a, c.b),
        Claim::Same => format!("{} ≈ {} (no significant difference)", c.a, c.b),
    };
    let pass = match c.claim {
        Claim::Greater => t.p < 0.05 && mean(&va) > mean(&vb),
        Claim::Different => t.p < 0.05,
        // A NaN p (identical samples) shows no difference.
        Claim::Same => t.p >= 0.05 || t.p.is_nan(),
    };
    let what = match c.metric.as_str() {
        "learning" => "learning reward, last 1,000 episodes".to_string(),
        "early" => "learning reward, first quarter of the episodes".to_string(),
        m if crate::catalogue::ADAPT_METRICS.contains(&m) => format!("`{m}` at the first change"),
        _ if c.test.is_some() => format!("test reward, {}", first.name),
        _ => "test reward".to_string(),
    };
    let row = format!(
        "| {relation} ({}) | {:.2} vs {:.2} ({what}) | t = {:.2}, df = {:.1}, p = {:.3} |\n",
        c.source,
        mean(&va),
        mean(&vb),
        t.t,
        t.df,
        t.p
    );
    let check = Check {
        id: relation.clone(),
        what: format!("{relation}: p = {:.3}", t.p),
        pass,
    };
    (row, check)
}

/// The paper's stuck number for test `ti` of condition `c`, if it gives one.
pub(crate) fn stuck_reference(c: &Condition, ti: usize, paper: &PaperResults) -> Option<Reported> {
    c.paper
        .get(ti)
        .filter(|r| !r.starts_with("hand_vs_learned"))
        .and_then(|r| paper.get(r))
}

pub(crate) fn stuck_check(c: &Condition, t: &Test, ours: &[f64], p: Reported) -> Check {
    let (m, se) = (mean(ours), standard_error(ours));
    let tolerance = (2.0 * (se * se + p.spread * p.spread).sqrt()).max(1.5);
    Check {
        id: format!("stuck {} ({})", label(c), t.name),
        what: format!(
            "{} ({}): stuck {:.1} ± {:.1}, paper {:.1} ± {:.1} (agree within {:.1})",
            label(c),
            t.name,
            m,
            se,
            p.mean,
            p.spread,
            tolerance
        ),
        pass: (m - p.mean).abs() <= tolerance,
    }
}

/// The verdict on an experiment's checks and why: against the paper's
/// numbers and claims, or (the second part) against its own hypotheses.
fn verdict(checks: &[Check], missing: usize, part: Part) -> (&'static str, String) {
    let passed = checks.iter().filter(|c| c.pass).count();
    let paper = part == Part::Paper;
    let mut why = if checks.is_empty() {
        if paper {
            "the paper gives no number or claim to check here; see the figure".to_string()
        } else {
            "no hypothesis to check here; see the figures".to_string()
        }
    } else {
        let failed: Vec<&str> = checks
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.what.as_str())
            .collect();
        let agree = if paper { "agree" } else { "hold" };
        match (failed.is_empty(), paper) {
            (true, true) => format!("all {} checks agree with the paper", checks.len()),
            (true, false) => format!("all {} hypotheses hold", checks.len()),
            _ => format!(
                "{passed} of {} checks {agree}; differs: {}",
                checks.len(),
                failed.join("; ")
            ),
        }
    };
    if missing > 0 {
        why += &format!(" ({missing} trials missing)");
    }
    let v = match (checks.len(), passed, paper) {
        (0, _, _) => "shown",
        (n, p, true) if p == n => "reproduced",
        (_, 0, true) => "not reproduced",
        (_, _, true) => "partly",
        (n, p, false) if p == n => "hypotheses hold",
        (_, 0, false) => "hypotheses fail",
        (_, _, false) => "some hold",
    };
    (v, why)
}

/// Writes `stem.svg` and `stem.png`; the SVG's name, or `None` when the
/// picture cannot be drawn (then the report says nothing of it).
pub(crate) fn figure(
    dir: &Path,
    stem: &str,
    svg: Result<String, DrawError>,
    png: impl FnOnce(&Path) -> Result<(), DrawError>,
) -> Result<Option<String>, StoreError> {
    let Ok(svg) = svg else { return Ok(None) };
    let name = format!("{stem}.svg");
    write_atomic(&dir.join(&name), svg.as_bytes())?;
    let out = Output::create(&dir.join(format!("{stem}.png")))?;
    if png(out.temp_path()).is_ok() {
        out.commit()?;
    }
    Ok(Some(name))
}

/// The adaptation arms' measures at their first change (`docs/adapt.md`
/// A6), mean ± SE [95% CI] over trials.
fn adaptation_table(loaded: &[Loaded]) -> String {
    let mut out = String::from("| arm | trials | regain (episodes; never: the span) | regained (of 1) | final level | before | after | drop | fresh |\n|---|---|---|---|---|---|---|---|---|\n");
    for (k, l) in loaded.iter().enumerate() {
        if !matches!(l.condition.subject, Subject::Adapt(_)) {
            continue;
        }
        let seed = 5000 + 10 * k as u64;
        let cells: Vec<String> = [
            "regain", "regained", "last", "before", "after", "drop", "fresh",
        ]
        .iter()
        .zip(seed..)
        .map(|(m, s)| {
            let v = l.measure(m);
            if v.is_empty() {
                "–".into()
            } else {
                summary(&v, s)
            }
        })
        .collect();
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            label(l.condition),
            l.records.len(),
            cells.join(" | ")
        );
    }
    out.push('\n');
    out
}

/// Where an adaptation panel's first change is, in episodes.
fn first_change(l: &Loaded) -> Option<(f64, String)> {
    let Subject::Adapt(a) = &l.condition.subject else {
        return None;
    };
    let c = a
        .change
        .iter()
        .min_by_key(|c| c.episode.or(c.step.map(|t| t / a.config.steps as u64)))?;
    let at = c.episode.or(c.step.map(|t| t / a.config.steps as u64))?;
    Some((at as f64, "change".into()))
}

fn curves(e: &Experiment, loaded: &[Loaded], panel: &str) -> Option<CurveFigure> {
    let mut series = Vec::new();
    for l in loaded.iter().filter(|l| l.condition.panel == panel) {
        let trials: Vec<Vec<f64>> = l
            .records
            .iter()
            .map(|r| r.curve.clone())
            .filter(|c| !c.is_empty())
            .collect();
        // A controller has no learning curve: the figure shows the others.
        let Some(len) = trials.iter().map(Vec::len).min() else {
            continue;
        };
        let trials: Vec<Vec<f64>> = trials
            .into_iter()
            .map(|mut c| {
                c.truncate(len);
                c
            })
            .collect();
        let episodes = len * CURVE_BLOCK;
        let window = (100 / CURVE_BLOCK).max(1) * CURVE_BLOCK;
        let every = ((episodes / 200).max(CURVE_BLOCK) / CURVE_BLOCK) * CURVE_BLOCK;
        let bars = if episodes >= 5000 {
            1000
        } else {
            ((episodes / 10).max(CURVE_BLOCK) / CURVE_BLOCK) * CURVE_BLOCK
        };
        let line = smoothed_mean_curve(&trials, CURVE_BLOCK, window, every);
        let err = smoothed_mean_curve(&trials, CURVE_BLOCK, window, bars);
        series.push(Series {
            name: format!("{} ({} trials)", l.condition.name, trials.len()),
            points: line.iter().map(|p| (p.episode as f64, p.mean)).collect(),
            error_bars: err
                .iter()
                .map(|p| (p.episode as f64, p.mean, p.se))
                .collect(),
        });
    }
    if series.is_empty() {
        return None;
    }
    let title = if panel.is_empty() {
        format!("{}: {}", e.id, e.title)
    } else {
        format!("{}: {} ({panel})", e.id, e.title)
    };
    Some(CurveFigure {
        title,
        x_label: "episode".into(),
        y_label: "reward (mean displacement, cells)".into(),
        series,
        marks: loaded
            .iter()
            .filter(|l| l.condition.panel == panel)
            .find_map(first_change)
            .into_iter()
            .collect(),
    })
}

/// The trial with the highest mean reward in the first test.
pub(crate) fn best<'a>(e: &Experiment, l: &'a Loaded) -> Option<&'a TrialRecord> {
    let key = e.tests[0].for_subject(&l.condition.subject).key();
    let score = |r: &TrialRecord| {
        r.tests
            .get(&key)
            .map_or(f64::NEG_INFINITY, |runs| mean_sd(runs).0)
    };
    l.records
        .iter()
        .filter(|r| r.policy.is_some())
        .max_by(|a, b| score(a).total_cmp(&score(b)))
}

fn learned<'a>(loaded: &'a [Loaded<'a>]) -> Option<&'a Loaded<'a>> {
    loaded
        .iter()
        .find(|l| matches!(l.condition.subject, Subject::Learn(_)))
}

fn rules_view(dir: &Path, e: &Experiment, loaded: &[Loaded]) -> Result<String, StoreError> {
    let Some(record) = learned(loaded).and_then(|l| best(e, l)) else {
        return Ok("(no policy yet)\n\n".into());
    };
    let file = record.policy.as_ref().expect("best has a policy");
    let protocol = TestProtocol {
        runs: 20,
        ..file.config.test
    };
    let distilled = distill(file, &file.config.world(), &protocol, 0, 8);
    let pictures = rule_pictures(&distilled);
    let style = Style::default();
    let stem = format!("{}-rules", e.id);
    let name = figure(dir, &stem, rules_svg(&pictures, &style), |p| {
        rules_png(&pictures, &style, p)
    })?
    .unwrap_or_default();
    Ok(format!(
        "The best policy: trial {} (seed {}).\n\n![rules]({name})\n\n```\n{}```\n\n",
        record.trial,
        record.seed,
        distilled.to_text()
    ))
}

/// The distilled rules as pictures for [`rules_svg`].
pub fn rule_pictures(distilled: &Distilled) -> Vec<RulePicture> {
    distilled
        .rules
        .iter()
        .map(|r| RulePicture {
            occupied: r.neighbours(),
            action: r.action,
            caption: r.caption(),
        })
        .collect()
}

fn hand_vs_learned(
    dir: &Path,
    e: &Experiment,
    loaded: &[Loaded],
    paper: &PaperResults,
    checks: &mut Vec<Check>,
) -> Result<String, StoreError> {
    let mut out = String::new();
    let test = &e.tests[0];
    let hand = loaded
        .iter()
        .find(|l| matches!(l.condition.subject, Subject::Controller { .. }));
    let hand_runs: Vec<f64> = hand
        .and_then(|l| l.records.first())
        .and_then(|r| {
            r.tests.get(
                &test
                    .for_subject(&hand.expect("found").condition.subject)
                    .key(),
            )
        })
        .map(|runs| runs.iter().map(|r| r.reward).collect())
        .unwrap_or_default();
    let Some(l) = learned(loaded) else {
        return Ok(out);
    };
    let Some(record) = best(e, l) else {
        return Ok("(no policy yet)\n\n".into());
    };
    let best_runs: Vec<f64> = record.tests[&test.for_subject(&l.condition.subject).key()]
        .iter()
        .map(|r| r.reward)
        .collect();
    let p_hand = paper.get("hand_vs_learned.hand_designed");
    let p_best = paper.get("hand_vs_learned.best_gaps");
    let _ = writeln!(
        out,
        "| | ours: mean (sd) over {} runs | paper |\n|---|---|---|",
        test.runs
    );
    let fmt = |p: Option<Reported>| {
        p.map_or(String::new(), |p| {
            format!("{:.1} (sd {:.1})", p.mean, p.spread)
        })
    };
    if !hand_runs.is_empty() {
        let _ = writeln!(
            out,
            "| hand-designed | {:.2} ({:.2}) | {} |",
            mean(&hand_runs),
            sd(&hand_runs),
            fmt(p_hand)
        );
    }
    let _ = writeln!(
        out,
        "| best GAPS policy (trial {} of {}) | {:.2} ({:.2}) | {} |\n",
        record.trial,
        l.records.len(),
        mean(&best_runs),
        sd(&best_runs),
        fmt(p_best)
    );
    if !hand_runs.is_empty() {
        checks.push(Check {
            id: "best vs hand".into(),
            what: format!("best learned gait gets at least twice the hand-designed gait's reward ({:.2} vs {:.2}; paper 16.5 vs 5.8)", mean(&best_runs), mean(&hand_runs)),
            pass: mean(&best_runs) >= 2.0 * mean(&hand_runs),
        });
    }
    if let Some(p) = p_best {
        checks.push(Check {
            id: "best vs paper".into(),
            what: format!(
                "best learned gait's reward {:.2} within 25% of the paper's {:.1}",
                mean(&best_runs),
                p.mean
            ),
            pass: (mean(&best_runs) - p.mean).abs() <= 0.25 * p.mean,
        });
    }
    // Figure 8: both robots, the same frames.
    let file = record.policy.as_ref().expect("best has a policy");
    let mut policy = PolicyController::new(file.policies.clone(), false);
    let world = file.config.world();
    let permute = file.policies.len() > 1;
    let learned_frames = film(&mut policy, &world, test.steps, permute).frames;
    let mut hand_rules = srmr_control::builtin("hand").expect("shipped");
    let hand_frames = film(&mut hand_rules, &world, test.steps, false).frames;
    for (name, frames, what) in [
        ("fig8a", &learned_frames, "best GAPS policy"),
        ("fig8b", &hand_frames, "hand-designed gait"),
    ] {
        if let Ok(svg) = film_strip_svg(frames, &Style::default()) {
            let file = format!("{}-{name}.svg", e.id);
            write_atomic(&dir.join(&file), svg.as_bytes())?;
            let _ = writeln!(
                out,
                "*Figure 8{}: {what}.*\n\n![{what}]({file})\n",
                &name[4..]
            );
        }
    }
    Ok(out)
}

fn stuck_pictures(dir: &Path, e: &Experiment, loaded: &[Loaded]) -> Result<String, StoreError> {
    let Some(l) = learned(loaded) else {
        return Ok(String::new());
    };
    let test = e.tests[0].for_subject(&l.condition.subject);
    let mut frames = Vec::new();
    for record in l.records.iter().filter(|r| r.policy.is_some()) {
        let file = record.policy.as_ref().expect("filtered");
        let mut policy = PolicyController::new(file.policies.clone(), false);
        for k in 0..test.runs {
            let mut robot = file.config.world().start;
            let mut rng = stream(record.seed, 7000 + k);
            let mut recorder = Recorder::every(1);
            Episode {
                steps: test.steps,
                order: test.order,
            }
            .run(&mut robot, &mut policy, &mut rng, &mut recorder);
            let centroids: Vec<f64> = recorder
                .frames
                .iter()
                .map(|f| f.cells.iter().map(|c| c.x as f64).sum::<f64>() / f.cells.len() as f64)
                .collect();
            if centroids.len() == test.steps + 1 && is_stuck(&centroids) {
                let last = recorder.frames.pop().expect("frames");
                frames.push(Frame {
                    step: last.step,
                    cells: last.cells,
                });
                break;
            }
        }
        if frames.len() == 4 {
            break;
        }
    }
    if frames.is_empty() {
        return Ok("No test run of these policies ended stuck.\n\n".into());
    }
    let style = Style::default();
    let stem = format!("{}-stuck", e.id);
    let name = figure(dir, &stem, film_strip_svg(&frames, &style), |p| {
        film_strip_png(&frames, &style, p)
    })?
    .unwrap_or_default();
    Ok(format!(
        "Final configurations of {} stuck test runs, one per policy:\n\n![stuck]({name})\n\n",
        frames.len()
    ))
}

fn provenance(e: &Experiment, loaded: &[Loaded]) -> String {
    let wall: f64 = loaded
        .iter()
        .flat_map(|l| &l.records)
        .map(|r| r.wall_seconds)
        .sum();
    let version = loaded
        .iter()
        .flat_map(|l| &l.records)
        .map(|r| r.srmr_version.clone())
        .next()
        .unwrap_or_default();
    let mut out = format!("<details><summary>config, seeds, time ({wall:.1} s of trials), srmr {version}</summary>\n\n");
    for l in loaded {
        let seeds: Vec<String> = l.records.iter().map(|r| r.seed.to_string()).collect();
        let _ = writeln!(
            out,
            "- {}: seeds {}{}",
            label(l.condition),
            seeds.join(", "),
            if l.missing.is_empty() {
                String::new()
            } else {
                format!("; missing trials {:?}", l.missing)
            }
        );
    }
    let _ = writeln!(out, "\n```toml\n{}```\n</details>\n", e.source);
    out
}
