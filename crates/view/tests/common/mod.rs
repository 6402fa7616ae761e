//! Requests to a viewer (2D or 3D) and what their answers must be.

use serde_json::Value;
use srmr_view::{Api, Reply};

pub fn json(reply: &Reply) -> Value {
    assert_eq!(reply.content_type, "application/json");
    serde_json::from_slice(&reply.body).unwrap()
}

/// The request is answered 200; its JSON.
pub fn ok(app: &mut impl Api, method: &str, path: &str, body: &str) -> Value {
    let reply = app.handle(method, path, body.as_bytes());
    assert_eq!(
        reply.status,
        200,
        "{method} {path} {body}: {}",
        String::from_utf8_lossy(&reply.body)
    );
    json(&reply)
}

/// The request is refused with `status` and an error naming `says`, and
/// nothing the page sees changed.
pub fn refused(app: &mut impl Api, method: &str, path: &str, body: &str, status: u16, says: &str) {
    let before = ok(app, "GET", "/api/state", "");
    let trace = app.handle("GET", "/api/trace", b"").body;
    let reply = app.handle(method, path, body.as_bytes());
    assert_eq!(reply.status, status, "{method} {path} {body}");
    let error = json(&reply)["error"].as_str().unwrap().to_string();
    assert!(error.contains(says), "{method} {path} {body}: {error}");
    assert_eq!(
        ok(app, "GET", "/api/state", ""),
        before,
        "{method} {path} {body} changed the state"
    );
    assert_eq!(app.handle("GET", "/api/trace", b"").body, trace);
}
