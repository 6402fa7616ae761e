//! What the 2D and the 3D viewer read from a request alike: the endpoint,
//! JSON bodies (unknown keys refused), stepping and reset requests, and
//! query parameters.

use crate::Reply;
use serde::Deserialize;
use serde_json::json;
use srmr_lattice::limits::MAX_STEPS;
use srmr_lattice::TurnOrder;
use std::collections::BTreeMap;

/// Most turns one request may take (a few milliseconds of work).
pub const MAX_TURNS_A_REQUEST: usize = 1_000_000;

/// The API's endpoints (`docs/view.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Endpoint {
    State,
    Step,
    Reset,
    Edit,
    Module,
    Controller,
    Trace,
    Shape,
    TrainStart,
    TrainState,
}

/// The endpoint of `method` on `path`, and the path's query: 404 for no
/// such path, 405 for a path answered under another method.
pub(crate) fn route<'a>(method: &str, path: &'a str) -> Result<(Endpoint, &'a str), Reply> {
    let (route, query) = path.split_once('?').unwrap_or((path, ""));
    Ok((endpoint(method, route)?, query))
}

/// The answer to a request handled as `result`.
pub(crate) fn answer(result: Result<serde_json::Value, Reply>) -> Reply {
    match result {
        Ok(value) => Reply::json(200, &value),
        Err(reply) => reply,
    }
}

fn endpoint(method: &str, route: &str) -> Result<Endpoint, Reply> {
    use Endpoint::*;
    Ok(match (method, route) {
        ("GET", "/api/state") => State,
        ("POST", "/api/step") => Step,
        ("POST", "/api/reset") => Reset,
        ("POST", "/api/edit") => Edit,
        ("GET", "/api/module") => Module,
        ("POST", "/api/controller") => Controller,
        ("GET", "/api/trace") => Trace,
        ("GET", "/api/shape") => Shape,
        ("POST", "/api/train") => TrainStart,
        ("GET", "/api/train") => TrainState,
        (_, "/api/state" | "/api/step" | "/api/reset" | "/api/edit" | "/api/module")
        | (_, "/api/controller" | "/api/trace" | "/api/shape" | "/api/train") => {
            return Err(Reply::json(
                405,
                &json!({ "error": format!("{method} is not allowed on {route}") }),
            ))
        }
        _ => {
            return Err(Reply::json(
                404,
                &json!({ "error": format!("no such endpoint: {route}") }),
            ))
        }
    })
}

pub(crate) fn bad(problem: impl Into<String>) -> Reply {
    Reply::json(400, &json!({ "error": problem.into() }))
}

/// Reads a request body as `T`, refusing unknown keys.
pub(crate) fn body<'a, T: Deserialize<'a>>(bytes: &'a [u8]) -> Result<T, Reply> {
    let bytes = if bytes.iter().all(u8::is_ascii_whitespace) {
        b"{}".as_slice()
    } else {
        bytes
    };
    serde_json::from_slice(bytes).map_err(|e| bad(format!("request body, line {}: {e}", e.line())))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StepRequest {
    turns: Option<usize>,
    steps: Option<usize>,
}

/// The turns a step request asks for (one by default; `steps: n` to the
/// end of this step, then `n - 1` more) of a robot of `modules` modules
/// with `taken` turns of the current step taken.
pub(crate) fn turns(bytes: &[u8], modules: usize, taken: usize) -> Result<usize, Reply> {
    let req: StepRequest = body(bytes)?;
    let turns = match (req.turns, req.steps) {
        (Some(n), None) => n,
        (None, Some(0)) => 0,
        (None, Some(n)) => (modules - taken).saturating_add((n - 1).saturating_mul(modules)),
        (None, None) => 1,
        (Some(_), Some(_)) => return Err(bad("give turns or steps, not both")),
    };
    if turns > MAX_TURNS_A_REQUEST {
        return Err(bad(format!(
            "{turns} turns in one request; at most {MAX_TURNS_A_REQUEST}"
        )));
    }
    Ok(turns)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ResetRequest {
    pub seed: Option<u64>,
    pub order: Option<TurnOrder>,
    pub steps: Option<usize>,
}

impl ResetRequest {
    /// The request, its steps checked.
    pub(crate) fn read(bytes: &[u8]) -> Result<ResetRequest, Reply> {
        let req: ResetRequest = body(bytes)?;
        if let Some(steps) = req.steps {
            if !(1..=MAX_STEPS).contains(&steps) {
                return Err(bad(format!(
                    "steps must be from 1 to {MAX_STEPS}, not {steps}"
                )));
            }
        }
        Ok(req)
    }
}

/// A query string's integer parameters (`index=3&x=-1`), read when asked for.
pub(crate) struct Query<'a>(BTreeMap<&'a str, &'a str>);

impl<'a> Query<'a> {
    pub(crate) fn parse(query: &'a str) -> Query<'a> {
        Query(
            query
                .split('&')
                .filter(|p| !p.is_empty())
                .map(|part| part.split_once('=').unwrap_or((part, "")))
                .collect(),
        )
    }

    pub(crate) fn number(&self, key: &str) -> Result<Option<i64>, Reply> {
        self.0
            .get(key)
            .map(|v| {
                v.parse::<i64>()
                    .map_err(|_| bad(format!("{key}={v}: not a number")))
            })
            .transpose()
    }

    /// A coordinate parameter, as a cell coordinate.
    pub(crate) fn coordinate(&self, key: &str) -> Result<Option<i32>, Reply> {
        self.number(key)?
            .map(|v| i32::try_from(v).map_err(|_| bad(format!("{key} out of range"))))
            .transpose()
    }
}
