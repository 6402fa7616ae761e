//! `srmr view` as a real server: it binds loopback, serves the page and
//! the API over HTTP, refuses oversized bodies and paths outside the API,
//! and its run is `srmr play`'s with the same seed.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};

/// A running `srmr view`, killed when dropped.
struct Viewer {
    child: Child,
    addr: String,
}

impl Viewer {
    fn start(args: &[&str]) -> (Viewer, String) {
        let mut child = Command::new(env!("CARGO_BIN_EXE_srmr"))
            .arg("view")
            .args(["--port", "0"])
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let mut printed = String::new();
        let addr = loop {
            let line = lines.next().expect("srmr view printed no URL").unwrap();
            printed += &line;
            printed.push('\n');
            if let Some(url) = line.strip_prefix("srmr view: http://") {
                break url.split('/').next().unwrap().to_string();
            }
        };
        (Viewer { child, addr }, printed)
    }

    /// One HTTP request: (status, body).
    fn request(&self, method: &str, path: &str, body: &[u8]) -> (u16, Vec<u8>) {
        let mut stream = TcpStream::connect(&self.addr).unwrap();
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            self.addr,
            body.len()
        );
        stream.write_all(head.as_bytes()).unwrap();
        let _ = stream.write_all(body);
        let mut reply = Vec::new();
        let _ = stream.read_to_end(&mut reply);
        let split = reply
            .windows(4)
            .position(|w| w == b"\r\n\r\n")
            .expect("an HTTP reply");
        let head = String::from_utf8_lossy(&reply[..split]).to_lowercase();
        let status = head.split_whitespace().nth(1).unwrap().parse().unwrap();
        let body = reply[split + 4..].to_vec();
        match head.contains("transfer-encoding: chunked") {
            true => (status, dechunk(&body)),
            false => (status, body),
        }
    }
}

/// A chunked body's data (RFC 9112 §7.1): `SIZE\r\nDATA\r\n` until size 0.
fn dechunk(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let end = body
            .windows(2)
            .position(|w| w == b"\r\n")
            .expect("a chunk size");
        let size =
            usize::from_str_radix(std::str::from_utf8(&body[..end]).unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&body[end + 2..end + 2 + size]);
        body = &body[end + 4 + size..];
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn serves_the_page_and_runs_as_play_does() {
    let (viewer, printed) = Viewer::start(&["--seed", "5"]);
    assert!(viewer.addr.starts_with("127.0.0.1:"), "{printed}");
    assert!(!printed.contains("warning"), "{printed}");
    let (status, page) = viewer.request("GET", "/", b"");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("<script src=\"/view.js\">"));
    assert_eq!(viewer.request("GET", "/view.js", b"").0, 200);
    assert_eq!(viewer.request("GET", "/view.css", b"").0, 200);
    // No file on the server's disk is reachable.
    for path in [
        "/../Cargo.toml",
        "/Cargo.toml",
        "/api/../../etc/passwd",
        "/%2e%2e/Cargo.toml",
    ] {
        assert_eq!(viewer.request("GET", path, b"").0, 404, "{path}");
    }
    // Too large a body is refused before it is read.
    let big = vec![b' '; srmr_view::MAX_BODY + 1];
    assert_eq!(viewer.request("POST", "/api/controller", &big).0, 413);
    // 50 steps, then the trace equals `srmr play --trace` with the same seed.
    let (status, _) = viewer.request("POST", "/api/step", br#"{"steps": 50}"#);
    assert_eq!(status, 200);
    let (_, trace) = viewer.request("GET", "/api/trace", b"");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("trace.jsonl");
    let played = Command::new(env!("CARGO_BIN_EXE_srmr"))
        .args(["play", "--seed", "5", "--trace"])
        .arg(&file)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(played.status.success());
    let expected = std::fs::read_to_string(&file).unwrap();
    assert_eq!(String::from_utf8(trace).unwrap(), expected);
}

#[test]
fn another_host_is_warned_about_and_bad_options_refused() {
    let (viewer, printed) = Viewer::start(&["--host", "0.0.0.0"]);
    assert!(
        printed.contains("warning: listening on 0.0.0.0"),
        "{printed}"
    );
    drop(viewer);
    let out = Command::new(env!("CARGO_BIN_EXE_srmr"))
        .args(["view", "--port", "0", "--modules", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--modules 0"));
    let out = Command::new(env!("CARGO_BIN_EXE_srmr"))
        .args(["view", "--port", "0", "--modules", "20000"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("at most 10000"));
}

#[test]
fn a_3d_policy_is_viewed_as_play_runs_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let srmr = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_srmr"))
            .args(args)
            .current_dir(d)
            .output()
            .unwrap()
    };
    let trained = srmr(&[
        "train",
        "--dimensions",
        "3",
        "--modules",
        "8",
        "--mode",
        "distributed",
        "--episodes",
        "100",
        "--quiet",
        "--out",
        "cubes.json",
    ]);
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );
    let played = srmr(&[
        "play",
        "--policy",
        "cubes.json",
        "--seed",
        "3",
        "--steps",
        "20",
        "--trace",
        "t.jsonl",
    ]);
    assert!(
        played.status.success(),
        "{}",
        String::from_utf8_lossy(&played.stderr)
    );
    let path = d.join("cubes.json");
    let (viewer, _) = Viewer::start(&[
        "--policy",
        path.to_str().unwrap(),
        "--seed",
        "3",
        "--steps",
        "20",
    ]);
    let (status, state) = viewer.request("GET", "/api/state", b"");
    assert_eq!(status, 200);
    let state: serde_json::Value = serde_json::from_slice(&state).unwrap();
    assert_eq!(state["dimensions"], 3);
    assert_eq!(
        viewer.request("POST", "/api/step", br#"{"steps": 20}"#).0,
        200
    );
    let (_, trace) = viewer.request("GET", "/api/trace", b"");
    let expected = std::fs::read_to_string(d.join("t.jsonl")).unwrap();
    assert_eq!(expected.lines().count(), 1 + 20 * 8);
    assert_eq!(String::from_utf8(trace).unwrap(), expected);
    let (status, _) = viewer.request(
        "POST",
        "/api/edit",
        br#"{"x": 0, "y": 0, "what": "module"}"#,
    );
    assert_eq!(status, 400);
    drop(viewer);
    let out = srmr(&[
        "view",
        "--port",
        "0",
        "--policy",
        "cubes.json",
        "--order",
        "fixed",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("shuffled"));
}
