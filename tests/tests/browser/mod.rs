//! Headless Chromium for the browser tests (`report_browser.rs`, `serve_browser.rs`), driven
//! without extra crates: a page's own test writes what it saw into `<pre id="test-result">`,
//! which `--dump-dom` prints.

// each test binary uses some of these
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The Chromium binary, if installed: `WHIPLASH_CHROMIUM` names it (empty, none), else the
/// usual places.
pub fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("WHIPLASH_CHROMIUM") {
        return (!path.is_empty()).then(|| PathBuf::from(path));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// The Chromium binary for the browser test `test`. Without one the test fails when `CI` is
/// set; otherwise it passes untested, and says so in the test run's own output: the line
/// `SKIPPED <test>: …` goes to the process's stderr itself, which the test harness does not
/// capture (it holds back only what `print!` and `eprint!` write), so `cargo test` shows it
/// beside the passing test.
pub fn chromium_for(test: &str) -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        let message =
            "chromium is not installed (apt-get install -y chromium, or WHIPLASH_CHROMIUM=PATH)";
        if std::env::var_os("CI").is_some() {
            panic!("{test} cannot run: {message}");
        }
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {message}");
    }
    found
}

/// Run headless Chromium on `url` with `extra` arguments, in a fresh profile: its stdout,
/// and the page's console messages that Chromium logged.
pub fn headless(
    chromium: &Path,
    profile: &Path,
    extra: &[String],
    url: &str,
) -> (String, Vec<String>) {
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
            // Log the page's console to stderr, a second witness beside the page's own.
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("starting {}: {e}", chromium.display()));
    // Read stdout on a thread so a full pipe cannot stall the browser.
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut out = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut out).unwrap();
        out
    });
    let mut stderr = child.stderr.take().unwrap();
    let err_reader = std::thread::spawn(move || {
        let mut out = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut out);
        out
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 120 s on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = reader.join().unwrap();
    let err = err_reader.join().unwrap();
    assert!(
        status.success(),
        "chromium failed ({status}) on {url}:\n{err}"
    );
    let console = err
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (out, console)
}

pub fn between<'a>(text: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let from = text.find(start)? + start.len();
    let to = text[from..].find(end)? + from;
    Some(&text[from..to])
}

pub fn unescape(text: &str) -> String {
    text.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// A screenshot of `url` at `width` × `height` pixels taken by headless Chromium in the
/// profile `profile`, into `shot`, checked free of script errors in the console: its pixels'
/// (r, g, b), row by row.
pub fn screenshot(
    chromium: &Path,
    profile: &Path,
    shot: &Path,
    url: &str,
    (width, height): (u32, u32),
) -> Vec<(u8, u8, u8)> {
    let (_, console) = headless(
        chromium,
        profile,
        &[
            format!("--screenshot={}", shot.display()),
            format!("--window-size={width},{height}"),
        ],
        url,
    );
    assert!(
        !console
            .iter()
            .any(|l| l.contains("Uncaught") || l.contains("Error")),
        "console: {console:#?}"
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (width, height));
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    pixels[..info.buffer_size()]
        .chunks(channels)
        .map(|px| (px[0], px[1], px[2]))
        .collect()
}
