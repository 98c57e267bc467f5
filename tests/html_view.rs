//! The animated view, loaded in headless Chromium: the page's self-check must pass.
//!
//! Chromium is found at `$UAVPLAN_CHROMIUM`, `/usr/bin/chromium` or on the `PATH`. Without it
//! the test is skipped with a message, unless `UAVPLAN_REQUIRE_CHROMIUM` is set (CI sets it
//! after installing Debian's `chromium`).

mod common;

use std::path::PathBuf;
use std::process::Command;
use uavplan::planner::Method;
use uavplan::report::html::html;
use uavplan::scenario;

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("UAVPLAN_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let fixed = PathBuf::from("/usr/bin/chromium");
    if fixed.exists() {
        return Some(fixed);
    }
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| PathBuf::from(d).join("chromium")).find(|p| p.exists())
}

#[test]
fn animated_view_renders_in_headless_chromium() {
    let Some(browser) = chromium() else {
        assert!(std::env::var_os("UAVPLAN_REQUIRE_CHROMIUM").is_none(), "chromium is required but not installed");
        eprintln!("skipped: chromium not found");
        return;
    };
    let s = scenario::resolve("mixed-1").expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    let dir = tempfile::tempdir().expect("temp dir");
    let page = dir.path().join("view.html");
    std::fs::write(&page, html(&s, &r)).expect("write page");
    let profile = dir.path().join("profile");
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &format!("file://{}", page.display()),
        ])
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(
        dom.contains(r#"data-viewer="ok""#),
        "self-check failed: {}",
        dom.lines().find(|l| l.contains("<body")).unwrap_or("no body")
    );
    assert!(dom.contains(&format!(r#"data-frames="{}""#, r.samples.len())), "the page holds every sample");
}
