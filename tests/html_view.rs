//! The animated view, loaded in headless Chromium: the page's self-check must pass, with
//! hostile scenario names too, and the canvas must fill the window.
//!
//! Chromium is found at `$UAVPLAN_CHROMIUM` (set but empty: none), `/usr/bin/chromium` or on
//! the `PATH`. Without it
//! the tests fail when `UAVPLAN_REQUIRE_CHROMIUM` is set (CI sets it after installing
//! Debian's `chromium`), and otherwise pass with a `SKIPPED` line written straight to the
//! terminal (not to the test harness's captured output, so that it shows in a plain
//! `cargo test`).

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use uavplan::planner::Method;
use uavplan::report::html::html;
use uavplan::scenario;

fn chromium(test: &str) -> Option<PathBuf> {
    let found = if let Ok(p) = std::env::var("UAVPLAN_CHROMIUM") {
        // set but empty: run without it
        (!p.is_empty()).then(|| PathBuf::from(p))
    } else if Path::new("/usr/bin/chromium").exists() {
        Some(PathBuf::from("/usr/bin/chromium"))
    } else {
        std::env::var_os("PATH")
            .and_then(|path| std::env::split_paths(&path).map(|d| d.join("chromium")).find(|p| p.exists()))
    };
    if found.is_none() {
        assert!(
            std::env::var_os("UAVPLAN_REQUIRE_CHROMIUM").is_none(),
            "{test}: chromium is required (UAVPLAN_REQUIRE_CHROMIUM is set) but not installed"
        );
        // straight to the process's stderr: the harness captures only `eprintln!`
        let _ = writeln!(
            std::io::stderr().lock(),
            "SKIPPED {test}: chromium not found (install it, or set UAVPLAN_CHROMIUM); CI runs this test"
        );
    }
    found
}

/// The page's DOM after loading it at `size` (width, height) in headless Chromium.
fn load(browser: &Path, page: &Path, query: &str, size: (u32, u32)) -> String {
    let profile = page.with_extension("profile");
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
            &format!("--window-size={},{}", size.0, size.1),
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &format!("file://{}{query}", page.display()),
        ])
        .output()
        .expect("run chromium");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The value of `attr` on `<body>`.
fn body_attr(dom: &str, attr: &str) -> Option<String> {
    let body = &dom[dom.find("<body")?..];
    let body = &body[..body.find('>')?];
    let key = format!("{attr}=\"");
    let at = body.find(&key)? + key.len();
    Some(body[at..at + body[at..].find('"')?].to_string())
}

#[test]
fn animated_view_renders_in_headless_chromium_and_fills_the_window() {
    let Some(browser) = chromium("animated_view_renders_in_headless_chromium_and_fills_the_window") else { return };
    let s = scenario::resolve("mixed-1").expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    let dir = tempfile::tempdir().expect("temp dir");
    let page = dir.path().join("view.html");
    std::fs::write(&page, html(&s, &r)).expect("write page");
    for (size, query) in [((1400, 1000), ""), ((800, 600), "?end")] {
        let dom = load(&browser, &page, query, size);
        assert_eq!(body_attr(&dom, "data-viewer").as_deref(), Some("ok"), "self-check failed: {dom:.400}");
        assert_eq!(body_attr(&dom, "data-frames"), Some(r.samples.len().to_string()), "the page holds every sample");
        // the canvas takes the window's width less the page's margins
        let canvas = body_attr(&dom, "data-canvas").expect("canvas size");
        let (w, h) = canvas.split_once('x').expect("WxH");
        let (w, h): (u32, u32) = (w.parse().expect("width"), h.parse().expect("height"));
        assert!(w + 40 >= size.0 && w <= size.0 && h >= 320 && h < size.1, "canvas {canvas} in a {size:?} window");
        // a trail for every moving threat, and a round scale bar
        assert_eq!(body_attr(&dom, "data-trails"), Some(r.threat_tracks.len().to_string()));
        let km: f64 = body_attr(&dom, "data-scale-km").expect("scale bar").parse().expect("km");
        let mantissa = km / 10f64.powf(km.log10().floor());
        assert!([1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "scale bar of {km} km");
    }
}

#[test]
fn hostile_scenario_names_leave_the_page_whole() {
    // issue 18, item 15: a scenario named `<!--<script>` put the HTML parser into a script
    // escape state that swallowed the viewer's code
    let Some(browser) = chromium("hostile_scenario_names_leave_the_page_whole") else { return };
    let s = scenario::resolve("static-1").expect("preset");
    let mut r = common::plan(&s, Method::Detour);
    let dir = tempfile::tempdir().expect("temp dir");
    for (k, name) in [
        "<!--<script>",
        "</script><script>document.body.dataset.viewer='pwned'</script>",
        "<!-- --> ]]> <![CDATA[ &amp; \" ' `${x}`",
        "__DATA__ __TITLE__",
        "line\u{2028}separator\u{2029}and \\u003c",
    ]
    .into_iter()
    .enumerate()
    {
        r.scenario = name.to_string();
        let page = dir.path().join(format!("view{k}.html"));
        std::fs::write(&page, html(&s, &r)).expect("write page");
        let dom = load(&browser, &page, "", (1000, 800));
        assert_eq!(body_attr(&dom, "data-viewer").as_deref(), Some("ok"), "{name:?}: {dom:.600}");
        // the name reached the viewer unchanged, character for character
        let codes: Vec<String> = name.chars().map(|c| format!("{:x}", u32::from(c))).collect();
        assert_eq!(body_attr(&dom, "data-scenario-codes"), Some(codes.join(" ")), "{name:?}");
        assert_eq!(dom.matches("<script").count(), 2, "{name:?}: the page's own two script elements only");
    }
    // and through the command line, from a scenario file
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/static-1.toml")).expect("read");
    let text = text.replace("name = \"static-1\"", "name = \"<!--<script>\"");
    std::fs::write(dir.path().join("hostile.toml"), text).expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(["plan", "hostile.toml", "--method", "detour", "--html", "cli.html"])
        .current_dir(dir.path())
        .output()
        .expect("run uavplan");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dom = load(&browser, &dir.path().join("cli.html"), "", (1000, 800));
    assert_eq!(body_attr(&dom, "data-viewer").as_deref(), Some("ok"), "{dom:.600}");
    assert!(dom.contains("<h3 id=\"title\">&lt;!--&lt;script&gt; — detour</h3>"), "{dom:.600}");
}

#[test]
fn without_chromium_the_view_tests_skip_loudly_and_fail_where_it_is_required() {
    // issue 18, item 22: the test passed silently without Chromium. Run this binary's view
    // test again with Chromium hidden, and read what a plain `cargo test` shows.
    let me = std::env::current_exe().expect("this test binary");
    let test = "animated_view_renders_in_headless_chromium_and_fills_the_window";
    let run = |require: bool| {
        let mut c = Command::new(&me);
        c.args([test, "--exact"]).env("UAVPLAN_CHROMIUM", "").env_remove("UAVPLAN_REQUIRE_CHROMIUM");
        if require {
            c.env("UAVPLAN_REQUIRE_CHROMIUM", "1");
        }
        c.output().expect("run the test binary")
    };
    let out = run(false);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(&format!("SKIPPED {test}: chromium not found")), "the skip is not shown: {err}");
    let out = run(true);
    assert!(!out.status.success(), "a required Chromium that is missing must fail the test");
}

#[test]
fn a_3d_view_draws_the_terrain_and_the_profile_and_marks_the_uav_on_it() {
    let Some(browser) = chromium("a_3d_view_draws_the_terrain_and_the_profile_and_marks_the_uav_on_it") else { return };
    let s = common::scene(common::scenes3d::LOW_CEILING);
    let r = common::plan(&s, Method::ThroughOut);
    let dir = tempfile::tempdir().expect("temp dir");
    let page = dir.path().join("view.html");
    let text = html(&s, &r);
    std::fs::write(&page, &text).expect("write page");
    // the distance flown in the plane, from the samples
    let length_km: f64 = r.samples.windows(2).map(|w| (w[1].x_km - w[0].x_km).hypot(w[1].y_km - w[0].y_km)).sum();
    for (query, at_km) in [("", 0.0), ("?end", length_km)] {
        let dom = load(&browser, &page, query, (1200, 900));
        assert_eq!(body_attr(&dom, "data-viewer").as_deref(), Some("ok"), "self-check failed: {dom:.400}");
        let points: usize = body_attr(&dom, "data-profile").expect("a profile").parse().expect("a count");
        assert!(points > 100, "{points} profile points");
        assert_ne!(body_attr(&dom, "data-terrain").as_deref(), Some("none"));
        let marker: f64 = body_attr(&dom, "data-profile-marker-km").expect("a marker").parse().expect("km");
        assert!((marker - at_km).abs() < 0.01, "the UAV marked at {marker} km, not {at_km} km ({query:?})");
    }
    // the page carries the threats' floors and ceilings
    assert!(text.contains("\"band\":\"0–900 m\"") && text.contains("\"band\":\"1500–6000 m\""));
    // a view of a scene planned in the plane has no profile
    let s = scenario::resolve("static-1").expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    std::fs::write(&page, html(&s, &r)).expect("write page");
    let dom = load(&browser, &page, "", (1000, 800));
    assert_eq!(body_attr(&dom, "data-viewer").as_deref(), Some("ok"));
    assert_eq!(body_attr(&dom, "data-profile").as_deref(), Some("none"));
    assert_eq!(body_attr(&dom, "data-terrain").as_deref(), Some("none"));
}
