//! What a user sees in the plots (issue 18, item 24), read back from the files: the SVG's
//! elements in drawing order, and the PNG's pixels.

mod common;

use uavplan::geometry::Vec2;
use uavplan::planner::Method;
use uavplan::report::{PlanResult, plot};
use uavplan::scenario::{self, Scenario, ThreatSpec};

/// One drawn SVG element: its tag, stroke or fill colour, points (polylines) or position and
/// text (texts), in document order.
#[derive(Debug, Clone)]
struct El {
    tag: String,
    color: String,
    points: Vec<(f64, f64)>,
    text: String,
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

/// The polylines and texts of an SVG written by plotters (one element per tag).
fn elements(svg: &str) -> Vec<El> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(at) = rest.find('<') {
        rest = &rest[at..];
        let end = rest.find('>').expect("a whole tag");
        let tag = &rest[..=end];
        if tag.starts_with("<polyline") {
            let points = attr(tag, "points")
                .unwrap_or_default()
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().expect("x"), y.parse().expect("y")))
                .collect();
            out.push(El {
                tag: "polyline".into(),
                color: attr(tag, "stroke").unwrap_or_default(),
                points,
                text: String::new(),
            });
        } else if tag.starts_with("<text") {
            let body = &rest[end + 1..];
            let text = body[..body.find("</text>").expect("closed text")].trim().to_string();
            let x: f64 = attr(tag, "x").and_then(|v| v.parse().ok()).unwrap_or(0.0);
            let y: f64 = attr(tag, "y").and_then(|v| v.parse().ok()).unwrap_or(0.0);
            out.push(El {
                tag: "text".into(),
                color: attr(tag, "fill").unwrap_or_default(),
                points: vec![(x, y)],
                text,
            });
        }
        rest = &rest[end + 1..];
    }
    out
}

fn svg_of(s: &Scenario, r: &PlanResult) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("p.svg");
    plot(s, r, &path).expect("plot");
    std::fs::read_to_string(path).expect("read")
}

/// The legend's line elements for the entry `label`: the polylines left of its text and at
/// its height.
fn legend_lines<'a>(els: &'a [El], label: &str) -> Vec<&'a El> {
    let t = els.iter().find(|e| e.tag == "text" && e.text == label).unwrap_or_else(|| panic!("legend entry {label}"));
    let (tx, ty) = t.points[0];
    els.iter()
        .filter(|e| {
            e.tag == "polyline"
                && e.points.iter().all(|p| p.0 < tx && p.0 > tx - 45.0 && p.1 >= ty - 2.0 && p.1 <= ty + 12.0)
        })
        .collect()
}

fn static_1() -> (Scenario, PlanResult) {
    let s = scenario::preset("static-1").expect("preset").load().expect("valid");
    let r = common::plan(&s, Method::ThroughOut);
    (s, r)
}

#[test]
fn legend_entries_of_dashed_lines_are_drawn_dashed() {
    let (s, r) = static_1();
    let els = elements(&svg_of(&s, &r));
    for label in ["mission area", "arrival circle", "global route"] {
        let lines = legend_lines(&els, label);
        assert!(lines.len() >= 2, "the legend draws `{label}` as one solid stub: {lines:?}");
    }
    assert_eq!(legend_lines(&els, "flown path").len(), 1, "the flown path is solid");
}

#[test]
fn the_global_route_is_drawn_over_the_flown_path_in_its_own_colour() {
    let (s, r) = static_1();
    assert!(!r.route_km.is_empty());
    let els = elements(&svg_of(&s, &r));
    let route = legend_lines(&els, "global route")[0].color.clone();
    let flown = legend_lines(&els, "flown path")[0].color.clone();
    assert_ne!(route, flown);
    // the flown path: the longest polyline of its colour
    let path_at = (0..els.len())
        .filter(|&i| els[i].tag == "polyline" && els[i].color == flown)
        .max_by_key(|&i| els[i].points.len())
        .expect("the flown path");
    let route_first = (0..els.len()).find(|&i| els[i].tag == "polyline" && els[i].color == route).expect("the route");
    assert!(route_first > path_at, "the route (element {route_first}) is drawn under the flown path ({path_at})");
}

/// The plot's km ↔ pixel maps from its axis tick labels (`0.0`, `20.0`, …): x along the
/// bottom row of labels, y along the left column.
fn axis_maps(els: &[El]) -> (impl Fn(f64) -> f64, impl Fn(f64) -> f64) {
    let ticks: Vec<(f64, f64, f64)> = els
        .iter()
        .filter(|e| e.tag == "text" && e.text.contains('.'))
        .filter_map(|e| e.text.parse::<f64>().ok().map(|v| (v, e.points[0].0, e.points[0].1)))
        .collect();
    let bottom = ticks.iter().map(|t| t.2).fold(f64::MIN, f64::max);
    let left = ticks.iter().map(|t| t.1).fold(f64::MAX, f64::min);
    let fit = |pairs: Vec<(f64, f64)>| {
        // least squares px = a + b·km
        let n = pairs.len() as f64;
        let (sx, sy) = pairs.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let (sxx, sxy) = pairs.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 * p.0, a.1 + p.0 * p.1));
        let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        let a = (sy - b * sx) / n;
        move |px: f64| (px - a) / b
    };
    let xs: Vec<(f64, f64)> = ticks.iter().filter(|t| (t.2 - bottom).abs() < 1.0).map(|t| (t.0, t.1)).collect();
    let ys: Vec<(f64, f64)> = ticks.iter().filter(|t| (t.1 - left).abs() < 1.0).map(|t| (t.0, t.2)).collect();
    assert!(xs.len() >= 3 && ys.len() >= 3, "tick labels: {xs:?} {ys:?}");
    (fit(xs), fit(ys))
}

#[test]
fn threat_ids_sit_inside_their_threats_clear_of_every_outline() {
    // the id of threat 3 sat on the arrival circle's outline
    let (s, r) = static_1();
    let els = elements(&svg_of(&s, &r));
    let (x_km, y_km) = axis_maps(&els);
    let shapes: Vec<(usize, &uavplan::threat::Shape)> = s
        .threats
        .iter()
        .enumerate()
        .filter_map(|(k, t)| match t {
            ThreatSpec::Static { shape, .. } => Some((k, shape)),
            ThreatSpec::Moving { .. } | ThreatSpec::Radar { .. } => None,
        })
        .collect();
    // about a label's half height on this plot: 9 px at some 6.6 px per km
    let clear_m = 1300.0;
    for (id, shape) in &shapes {
        let label = els
            .iter()
            .rfind(|e| e.tag == "text" && e.text == id.to_string() && e.color != "#000000")
            .unwrap_or_else(|| panic!("a label for threat {id}"));
        let (px, py) = label.points[0];
        let p = Vec2::new(x_km(px) * 1000.0, y_km(py) * 1000.0);
        assert!(shape.contains(p), "the label of threat {id} at {p:?} lies outside it");
        let goal = (p.distance(s.goal.center_m) - s.goal.radius_m).abs();
        assert!(goal >= clear_m, "the label of threat {id} is {goal} m from the arrival circle's outline");
        assert!(-shape.signed_distance_m(p) >= clear_m, "the label of threat {id} is on its outline");
        for (other, o) in &shapes {
            if other != id {
                let d = o.signed_distance_m(p).abs();
                assert!(d >= clear_m, "the label of threat {id} is {d} m from threat {other}'s outline");
            }
        }
    }
}

#[test]
fn png_text_keeps_each_glyph_where_its_font_puts_it() {
    // `151.9` was drawn `151. 9`: every glyph lost its left side bearing. DejaVu Sans centres
    // its full stop in its advance and gives a 9 nearly equal bearings, so in a title that
    // starts `9.9.9.9.9` the gaps left and right of each stop are nearly equal; without the
    // bearings the gap after a stop is twice the one before it
    let (s, mut r) = static_1();
    r.scenario = "9.9.9.9.9".into();
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("p.png");
    plot(&s, &r, &path).expect("plot");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).expect("open")));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let (w, ch) = (info.width as usize, info.color_type.samples());
    // inked columns of the title band (above the chart)
    let ink = |x: usize| (0..32).any(|y| buf[(y * w + x) * ch..(y * w + x) * ch + 3].iter().all(|c| *c < 110));
    let cols: Vec<usize> = (0..w).filter(|&x| ink(x)).collect();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for x in cols {
        match runs.last_mut() {
            Some(r) if x == r.1 + 1 => r.1 = x,
            _ => runs.push((x, x)),
        }
    }
    assert!(runs.len() > 9, "{runs:?}");
    // runs 0, 2, 4, … are nines, 1, 3, … stops
    let (mut before, mut after) = (0, 0);
    for k in [1, 3, 5, 7] {
        before += runs[k].0 - runs[k - 1].1;
        after += runs[k + 1].0 - runs[k].1;
    }
    assert!(
        before.abs_diff(after) <= 2,
        "gaps round the stops: {before} px before, {after} px after ({:?})",
        &runs[..9]
    );
}
