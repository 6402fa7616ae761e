//! `srmr view` in a real browser: headless Chromium driven through
//! chromedriver (the W3C WebDriver protocol, over HTTP). The page loads,
//! a module is added by a click, 20 steps are played by clicks, and the
//! positions the page shows equal `srmr play`'s with the same seed; then a
//! short trial learns on that robot in the learning view, and its greedy
//! policy runs and is inspected; a 3D policy's robot is inspected and
//! played in isometric view as `srmr play` runs it. Screenshots go to
//! `target/browser/view.png` and `view-3d.png`; how long page actions take
//! on 15 and 100 modules is printed. Needs `chromium` and `chromium-driver`
//! (installed with apt-get if missing); `SRMR_SKIP_BROWSER=1` skips it.

use base64::Engine;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A child process, killed when dropped.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// `srmr view` with `args`; its address.
fn viewer(args: &[&str]) -> (Killed, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_srmr"))
        .args(["view", "--port", "0"])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let line = BufReader::new(child.stdout.take().unwrap())
        .lines()
        .next()
        .unwrap()
        .unwrap();
    let url = line
        .strip_prefix("srmr view: ")
        .and_then(|l| l.split(' ').next())
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    (Killed(child), url)
}

/// Whether `program` is on the PATH.
fn found(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Installs Debian's `chromium` and `chromium-driver` if either is missing
/// (as `tests/slurm/cluster.sh` installs Slurm): apt-get, as root.
fn ensure_chromium() {
    if found("chromium") && found("chromedriver") {
        return;
    }
    let install = || {
        Command::new("apt-get")
            .args([
                "install",
                "-y",
                "-qq",
                "--no-install-recommends",
                "chromium",
                "chromium-driver",
            ])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdout(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if !install() {
        let _ = Command::new("apt-get").args(["update", "-qq"]).status();
        install();
    }
    assert!(
        found("chromium") && found("chromedriver"),
        "chromium and chromedriver are missing, and `apt-get install chromium chromium-driver` \
         failed (it needs root); SRMR_SKIP_BROWSER=1 skips this test"
    );
}

/// One WebDriver session.
struct Browser {
    agent: ureq::Agent,
    base: String,
    _driver: Killed,
}

impl Browser {
    fn start() -> Browser {
        ensure_chromium();
        let port = free_port();
        let driver = Command::new("chromedriver")
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("cannot start chromedriver (install chromium-driver, or SRMR_SKIP_BROWSER=1)");
        let driver = Killed(driver);
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .build()
            .into();
        let root = format!("http://127.0.0.1:{port}");
        let deadline = Instant::now() + Duration::from_secs(20);
        while agent.get(format!("{root}/status")).call().is_err() {
            assert!(
                Instant::now() < deadline,
                "chromedriver did not answer in 20 s"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let caps = json!({ "capabilities": { "alwaysMatch": { "goog:chromeOptions": {
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1300,1000"]
        }}}});
        let mut reply = agent
            .post(format!("{root}/session"))
            .send_json(caps)
            .unwrap();
        let v: Value = reply.body_mut().read_json().unwrap();
        let session = v["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {v}"))
            .to_string();
        Browser {
            agent,
            base: format!("{root}/session/{session}"),
            _driver: driver,
        }
    }

    fn send(&self, method: &str, path: &str, body: Value) -> Value {
        let url = format!("{}{path}", self.base);
        let mut reply = match method {
            "GET" => self.agent.get(&url).call(),
            _ => self.agent.post(&url).send_json(body),
        }
        .unwrap();
        let status = reply.status();
        let v: Value = reply.body_mut().read_json().unwrap();
        assert!(status.is_success(), "{method} {path}: {v}");
        v["value"].clone()
    }

    fn goto(&self, url: &str) {
        self.send("POST", "/url", json!({ "url": url }));
    }

    fn script(&self, js: &str) -> Value {
        self.send("POST", "/execute/sync", json!({ "script": js, "args": [] }))
    }

    /// Waits until `js` is true.
    fn wait_for(&self, js: &str) {
        let deadline = Instant::now() + Duration::from_secs(10);
        while self.script(&format!("return Boolean({js});")) != json!(true) {
            assert!(Instant::now() < deadline, "waited 10 s for {js}");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn element(&self, css: &str) -> String {
        let v = self.send(
            "POST",
            "/element",
            json!({ "using": "css selector", "value": css }),
        );
        v.as_object()
            .unwrap()
            .values()
            .next()
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    }

    fn click(&self, css: &str) {
        let id = self.element(css);
        self.send("POST", &format!("/element/{id}/click"), json!({}));
    }

    /// A real mouse click at `(x, y)` in the window (CSS pixels).
    fn click_at(&self, (x, y): (i64, i64)) {
        self.send(
            "POST",
            "/actions",
            json!({ "actions": [{ "type": "pointer", "id": "mouse", "parameters": { "pointerType": "mouse" },
                "actions": [
                    { "type": "pointerMove", "origin": "viewport", "x": x, "y": y },
                    { "type": "pointerDown", "button": 0 },
                    { "type": "pointerUp", "button": 0 }
                ]}]}),
        );
    }

    fn screenshot(&self, path: &Path) {
        let data = self.send("GET", "/screenshot", json!(null));
        let png = base64::engine::general_purpose::STANDARD
            .decode(data.as_str().unwrap())
            .unwrap();
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, png).unwrap();
    }

    /// The module positions the page lists: (index, x, y) per line.
    fn positions(&self) -> Vec<(i32, i32)> {
        let text = self.script("return document.getElementById('positions').textContent;");
        text.as_str()
            .unwrap()
            .lines()
            .map(|l| {
                let v: Vec<i32> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
                (v[1], v[2])
            })
            .collect()
    }

    /// The duration of the last page action, as the page measured it.
    fn last_ms(&self) -> f64 {
        self.script("return Number(document.getElementById('timing').dataset.ms);")
            .as_f64()
            .unwrap()
    }
}

impl Drop for Browser {
    /// Ends the session, which quits Chromium (killing chromedriver alone
    /// would leave it running), then chromedriver goes with `_driver`.
    fn drop(&mut self) {
        let _ = self.agent.delete(&self.base).call();
    }
}

/// A 3D policy's robot in isometric view: inspected by number (three
/// layers of its 3×3×3 neighbourhood, 19 probabilities), 10 steps played
/// by clicks, its positions `srmr play --trace`'s. Returns the screenshot.
fn three_d(browser: &Browser) -> PathBuf {
    let dir = tempfile::tempdir().unwrap();
    let policy = dir.path().join("cubes.json");
    let trace = dir.path().join("cubes.jsonl");
    let srmr = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_srmr"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    srmr(&[
        "train",
        "--dimensions",
        "3",
        "--modules",
        "12",
        "--episodes",
        "300",
        "--quiet",
        "--out",
        "cubes.json",
    ]);
    srmr(&[
        "play",
        "--policy",
        "cubes.json",
        "--seed",
        "2",
        "--steps",
        "10",
        "--trace",
        "cubes.jsonl",
    ]);
    let (_view, url) = viewer(&[
        "--policy",
        policy.to_str().unwrap(),
        "--seed",
        "2",
        "--steps",
        "10",
    ]);
    browser.goto(&url);
    browser.wait_for("typeof state !== 'undefined' && state && state.dimensions === 3 && document.querySelector('#world svg')");
    assert_eq!(
        browser.script("return document.getElementById('editing').hidden;"),
        true
    );
    browser.script("document.getElementById('m-pick').value = 11;");
    browser.click("#m-go");
    browser.wait_for("document.querySelectorAll('#m-obs .layers figure').length === 3 && document.querySelectorAll('#m-choice .bar').length === 19");
    for k in 1..=10 {
        browser.click("#step");
        browser.wait_for(&format!("state.t === {k}"));
    }
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let mut cells: Vec<Value> = lines.next().unwrap()["cells"].as_array().unwrap().clone();
    for turn in lines {
        cells[turn["module"].as_u64().unwrap() as usize] = turn["to"].clone();
    }
    let want: Vec<String> = cells
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{i} {} {} {}", c[0], c[1], c[2]))
        .collect();
    let shown = browser.script("return document.getElementById('positions').textContent;");
    assert_eq!(shown.as_str().unwrap(), want.join("\n"));
    let picture = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("../browser/view-3d.png");
    browser.screenshot(&picture);
    picture
}

/// Where cell `(x, y)`'s centre is in the window, from the picture's grid.
fn cell_point(browser: &Browser, x: i32, y: i32) -> (i64, i64) {
    let v = browser.script(
        "const r = document.querySelector('#world svg').getBoundingClientRect(); \
         return [r.left, r.top, state.grid];",
    );
    let (left, top, g) = (v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), &v[2]);
    let n = |k: &str| g[k].as_f64().unwrap();
    let px = n("left") + (f64::from(x) - n("x_min") + 0.5) * n("cell");
    let py = n("top") + (n("y_max") - f64::from(y) + 0.5) * n("cell");
    ((left + px).round() as i64, (top + py).round() as i64)
}

/// `srmr play`'s cells after `steps` steps of `shape` with `seed`, from its trace.
fn played(shape: &Path, seed: u64, steps: usize) -> Vec<(i32, i32)> {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.jsonl");
    let out = Command::new(env!("CARGO_BIN_EXE_srmr"))
        .args([
            "play",
            "--seed",
            &seed.to_string(),
            "--steps",
            &steps.to_string(),
            "--shape",
        ])
        .arg(shape)
        .arg("--trace")
        .arg(&trace)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap());
    let mut cells: Vec<(i32, i32)> = lines.next().unwrap()["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_i64().unwrap() as i32, c[1].as_i64().unwrap() as i32))
        .collect();
    for turn in lines {
        let to = &turn["to"];
        cells[turn["module"].as_u64().unwrap() as usize] = (
            to[0].as_i64().unwrap() as i32,
            to[1].as_i64().unwrap() as i32,
        );
    }
    cells
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn the_page_edits_plays_and_shows_what_srmr_play_does() {
    if std::env::var("SRMR_SKIP_BROWSER").as_deref() == Ok("1") {
        println!("SRMR_SKIP_BROWSER=1: skipping the browser test");
        return;
    }
    let _heavy = crate::heavy();
    let started = Instant::now();
    let browser = Browser::start();
    let (_view, url) = viewer(&["--seed", "3"]);
    browser.goto(&url);
    browser
        .wait_for("typeof state !== 'undefined' && state && document.querySelector('#world svg')");
    // Add a module East of the block, on the ground: a click in edit mode.
    browser.click("input[name=mode][value=module]");
    browser.click_at(cell_point(&browser, 5, 0));
    browser.wait_for("state.modules === 16");
    let shape_text = ureq::get(format!("{url}api/shape"))
        .call()
        .unwrap()
        .body_mut()
        .read_to_string()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let shape = dir.path().join("edited.shape");
    std::fs::write(&shape, &shape_text).unwrap();
    // Inspect a module: a click in inspect mode shows its observation.
    browser.click("input[name=mode][value=inspect]");
    browser.click_at(cell_point(&browser, 0, 0));
    browser.wait_for("document.getElementById('m-index').textContent === '0'");
    // 20 steps, one click each, timed by the page.
    let mut times = Vec::new();
    for k in 1..=20 {
        browser.click("#step");
        browser.wait_for(&format!("state.t === {k}"));
        times.push(browser.last_ms());
    }
    assert_eq!(browser.positions(), played(&shape, 3, 20));
    // The learning view: a short trial on this robot, its curve drawn, and
    // its greedy policy run as it learns.
    browser.script("document.getElementById('episodes').value = 600;");
    browser.click("#learn");
    browser.wait_for("document.getElementById('train-status').textContent.endsWith('(done)')");
    browser.wait_for("state.controller === 'learned (greedy, 600 episodes)' && state.t >= 12");
    browser.click("#play");
    browser.wait_for("!document.querySelector('#curve').hidden && document.querySelectorAll('#curve polyline').length === 1");
    let (x, y) = {
        let c = browser.script("return state.cells[0];");
        (c[0].as_i64().unwrap() as i32, c[1].as_i64().unwrap() as i32)
    };
    browser.click_at(cell_point(&browser, x, y));
    browser.wait_for("document.querySelectorAll('#m-choice .bar').length === 9");
    let picture = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("../browser/view.png");
    browser.screenshot(&picture);
    // 100 modules: the same action, timed.
    let (_big, big_url) = viewer(&["--modules", "100"]);
    browser.goto(&big_url);
    browser.wait_for("typeof state !== 'undefined' && state && state.modules === 100");
    let mut big = Vec::new();
    for k in 1..=10 {
        browser.click("#step");
        browser.wait_for(&format!("state.t === {k}"));
        big.push(browser.last_ms());
    }
    let cubes = three_d(&browser);
    let (m15, m100) = (median(times.clone()), median(big.clone()));
    println!(
        "browser: a step action takes {m15:.1} ms median (max {:.1}) on 16 modules, {m100:.1} ms (max {:.1}) on 100; \
         screenshots {} and {}; {:.1} s in all",
        times.iter().cloned().fold(0.0, f64::max),
        big.iter().cloned().fold(0.0, f64::max),
        picture.display(),
        cubes.display(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        m100 < 50.0,
        "a page action on 100 modules took {m100:.1} ms (median)"
    );
}
