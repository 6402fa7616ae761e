//! The HTTP server: the page and its script from inside the binary, the
//! API from an [`Api`] (2D or 3D). One request at a time, so the page's actions take
//! effect in the order they were sent. Nothing on the server's disk is read
//! because of a request.

use crate::{Api, Reply};
use std::io::Read;
use std::net::SocketAddr;
use thiserror::Error;

/// Largest request body accepted (an uploaded policy or rule file): 16 MiB.
pub const MAX_BODY: usize = 16 << 20;

/// The page's files, in the binary.
pub struct Page;

impl Page {
    pub const HTML: &'static str = include_str!("../page/index.html");
    pub const SCRIPT: &'static str = include_str!("../page/view.js");
    pub const STYLE: &'static str = include_str!("../page/view.css");

    /// The file at `path`, if the page has one.
    pub fn file(path: &str) -> Option<Reply> {
        let (body, content_type) = match path {
            "/" | "/index.html" => (Self::HTML, "text/html; charset=utf-8"),
            "/view.js" => (Self::SCRIPT, "text/javascript; charset=utf-8"),
            "/view.css" => (Self::STYLE, "text/css; charset=utf-8"),
            _ => return None,
        };
        Some(Reply::text(200, content_type, body.to_string()))
    }
}

#[derive(Debug, Error)]
pub enum ServeError {
    #[error("cannot listen on {0}: {1}")]
    Bind(SocketAddr, String),
}

/// Serves `app` on `addr` until the process ends; `ready` is told the
/// address bound (with port 0, the one the system chose) before the first
/// request is read.
pub fn serve(
    app: &mut dyn Api,
    addr: SocketAddr,
    ready: impl FnOnce(SocketAddr),
) -> Result<(), ServeError> {
    let server =
        tiny_http::Server::http(addr).map_err(|e| ServeError::Bind(addr, e.to_string()))?;
    let bound = server.server_addr().to_ip().unwrap_or(addr);
    ready(bound);
    for mut request in server.incoming_requests() {
        let reply = answer(app, &mut request);
        let header =
            tiny_http::Header::from_bytes(&b"Content-Type"[..], reply.content_type.as_bytes())
                .expect("a valid header");
        let nocache = tiny_http::Header::from_bytes(&b"Cache-Control"[..], &b"no-store"[..])
            .expect("a valid header");
        let response = tiny_http::Response::from_data(reply.body)
            .with_status_code(reply.status)
            .with_header(header)
            .with_header(nocache);
        // A client that went away is no concern of the others.
        let _ = request.respond(response);
    }
    Ok(())
}

fn answer(app: &mut dyn Api, request: &mut tiny_http::Request) -> Reply {
    let method = request.method().as_str().to_string();
    let url = request.url().to_string();
    if method == "GET" {
        if let Some(page) = Page::file(&url) {
            return page;
        }
    }
    if !url.starts_with("/api/") {
        return Reply::json(
            404,
            &serde_json::json!({ "error": format!("no such page: {url}") }),
        );
    }
    if request.body_length().is_some_and(|n| n > MAX_BODY) {
        return too_large();
    }
    let mut body = Vec::new();
    let read = request
        .as_reader()
        .take(MAX_BODY as u64 + 1)
        .read_to_end(&mut body);
    if read.is_err() {
        return Reply::json(
            400,
            &serde_json::json!({ "error": "cannot read the request body" }),
        );
    }
    if body.len() > MAX_BODY {
        return too_large();
    }
    app.handle(&method, &url, &body)
}

fn too_large() -> Reply {
    Reply::json(
        413,
        &serde_json::json!({ "error": format!("request body over {} MiB", MAX_BODY >> 20) }),
    )
}
