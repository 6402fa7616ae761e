//! srmr in the browser (`srmr view`): a local web server and one page,
//! shipped inside the binary, where srmr's own code runs a robot behind a
//! small JSON API (`docs/view.md`).
//!
//! - [`App`]: the world, the controller and the episode being watched, and
//!   [`App::handle`], which answers one API request with a [`Reply`]
//!   (tested without any network).
//! - the learning view: a trial on the current world in a thread of its
//!   own (`srmr_learn::train_watched`), its curve and latest policies read
//!   through the API while it runs.
//! - [`CubeApp`]: the same for a robot of sliding cubes (`docs/cubes.md`),
//!   drawn in isometric view; its robot is not edited and it does not learn.
//! - [`serve`]: the HTTP server around either ([`Api`]), on loopback by default,
//!   with request bodies capped at [`MAX_BODY`] bytes.
//!
//! ```
//! use srmr_lattice::{Episode, Robot, World};
//! use srmr_view::{App, Loaded};
//!
//! let world = World::flat(Robot::block(6).unwrap());
//! let mut app = App::new(world, Episode::default(), 0, Loaded::builtin("hand").unwrap()).unwrap();
//! let reply = app.handle("POST", "/api/step", br#"{"steps": 3}"#);
//! assert_eq!(reply.status, 200);
//! let state: serde_json::Value = serde_json::from_slice(&reply.body).unwrap();
//! assert_eq!(state["t"], 3);
//! assert_eq!(app.handle("POST", "/api/step", b"{\"turns\": -1}").status, 400);
//! ```

mod app;
mod cubes;
mod learning;
mod request;
mod server;

pub use app::{App, Loaded, MAX_MODULES};
pub use cubes::{CubeApp, CubeControl, CubeLoaded};
pub use request::MAX_TURNS_A_REQUEST;
pub use server::{serve, Page, ServeError, MAX_BODY};

/// A viewer as the server sees it: one answer to each request
/// ([`App`] for 2D robots, [`CubeApp`] for sliding cubes).
pub trait Api {
    /// Answers `method` on `path` (with its `?query`) with `body`.
    fn handle(&mut self, method: &str, path: &str, body: &[u8]) -> Reply;
}

/// An answer to one request.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn json(status: u16, value: &serde_json::Value) -> Reply {
        Reply {
            status,
            content_type: "application/json",
            body: serde_json::to_vec(value).expect("serializes"),
        }
    }

    pub fn text(status: u16, content_type: &'static str, text: String) -> Reply {
        Reply {
            status,
            content_type,
            body: text.into_bytes(),
        }
    }
}
