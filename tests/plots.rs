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

/// A filled rectangle of an SVG written by plotters: position, size, fill and opacity.
#[derive(Debug, Clone)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
    fill: String,
    opacity: f64,
}

fn rects(svg: &str) -> Vec<Rect> {
    svg.split('<')
        .filter(|t| t.starts_with("rect "))
        .map(|t| {
            let tag = format!("<{t}");
            let num = |k: &str| attr(&tag, k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
            Rect {
                x: num("x"),
                y: num("y"),
                w: num("width"),
                h: num("height"),
                fill: attr(&tag, "fill").unwrap_or_default(),
                opacity: num("opacity"),
            }
        })
        .collect()
}

/// The y pixel of the profile panel's caption: everything below it is the profile.
fn profile_top(els: &[El]) -> f64 {
    els.iter()
        .find(|e| e.tag == "text" && e.text == "vertical profile along the flown path")
        .expect("a profile panel")
        .points[0]
        .1
}

#[test]
fn a_3d_plot_draws_the_terrain_and_a_profile_with_the_path_over_a_low_ceiling() {
    let s = common::scene(common::scenes3d::LOW_CEILING);
    let r = common::plan(&s, Method::ThroughOut);
    let svg = svg_of(&s, &r);
    let els = elements(&svg);
    let texts: Vec<&str> = els.iter().filter(|e| e.tag == "text").map(|e| e.text.as_str()).collect();
    for want in [
        "distance flown (km)",
        "altitude (m AMSL)",
        "ground (m)",
        "0: 0–900 m",
        "1: 1500–6000 m",
        "threat with a floor or a ceiling (m AMSL)",
        "threat: floor to ceiling",
        "ground (DEM)",
        "clearance (100 m above the ground)",
        "flown altitude",
    ] {
        assert!(texts.contains(&want), "no `{want}` in {texts:?}");
    }
    let top = profile_top(&els);
    let all = rects(&svg);
    // the terrain under the plan view: runs of small cells
    let cells = all.iter().filter(|r| r.y < top && r.h <= 4.0 && r.fill != "#FFFFFF").count();
    assert!(cells > 500, "{cells} terrain cells");
    // one pass over threat 0 in the profile, from the ground up to its ceiling; the flown
    // altitude runs above it all the way across
    let bands: Vec<&Rect> = all
        .iter()
        .filter(|r| r.y > top && r.fill == "#D62728" && (r.opacity - 0.22).abs() < 1e-9 && r.h > 20.0)
        .collect();
    assert_eq!(bands.len(), 1, "{bands:?}");
    let band = bands[0];
    let path: Vec<(f64, f64)> = els
        .iter()
        // the altitude line, not the axes (two points each)
        .filter(|e| {
            e.tag == "polyline" && e.color == "#000000" && e.points.len() > 10 && e.points.iter().all(|p| p.1 > top)
        })
        .flat_map(|e| e.points.iter().copied())
        .filter(|p| p.0 > band.x + 1.0 && p.0 < band.x + band.w - 1.0)
        .collect();
    assert!(path.len() > 10, "the flown altitude across the band");
    // (at the rim the path passes within a pixel of the ceiling: rounding)
    let low: Vec<&(f64, f64)> = path.iter().filter(|p| p.1 > band.y).collect();
    assert!(low.is_empty(), "the altitude dips into the band {band:?}: {low:?}");
}

#[test]
fn a_radar_is_shaded_where_it_sees_the_uav_and_its_exposure_marked_on_the_profile() {
    let s = common::scene(common::scenes3d::RADAR);
    let r = common::plan(&s, Method::ThroughOut);
    let seen_km = r.radar_sight[0].seen_km;
    assert!(seen_km > 1.0 && seen_km < r.metrics.length_km - 0.5, "partly seen: {seen_km} km");
    let svg = svg_of(&s, &r);
    let els = elements(&svg);
    let texts: Vec<&str> = els.iter().filter(|e| e.tag == "text").map(|e| e.text.as_str()).collect();
    for want in [
        "radar 0 would see the UAV here, at the altitude flown nearest",
        "radar site and range",
        "seen by radar 0 (line of sight)",
    ] {
        assert!(texts.contains(&want), "no `{want}`");
    }
    let top = profile_top(&els);
    // on the profile: the stretch drawn in the radar's colour is the seen share of the path
    let span = |color: Option<&str>| {
        let xs: Vec<f64> = els
            .iter()
            .filter(|e| e.tag == "polyline" && e.points.iter().all(|p| p.1 > top) && color.is_none_or(|c| e.color == c))
            .filter(|e| color.is_some() || (e.color == "#000000" && e.points.len() > 10))
            .flat_map(|e| e.points.iter().map(|p| p.0))
            .collect();
        xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| (a.0.min(*x), a.1.max(*x)))
    };
    let (x0, x1) = span(None);
    let radar = els
        .iter()
        .find(|e| {
            e.tag == "polyline" && e.points.iter().all(|p| p.1 > top) && e.color != "#000000" && e.points.len() > 20
        })
        .map(|e| e.color.clone())
        .expect("a coloured stretch");
    let (s0, s1) = span(Some(&radar));
    let drawn = (s1 - s0) / (x1 - x0);
    let want = seen_km / r.metrics.length_km;
    assert!((drawn - want).abs() < 0.05, "{drawn} of the profile drawn seen, {want} of the path seen");
    // on the plan view: the samples the radar sees lie in its shading
    let plan: Vec<El> = els.iter().filter(|e| e.points.iter().all(|p| p.1 < top)).cloned().collect();
    let (x_km, y_km) = axis_maps(&plan);
    let shade: Vec<Rect> = rects(&svg).into_iter().filter(|q| q.y < top && (q.opacity - 0.28).abs() < 1e-9).collect();
    assert!(!shade.is_empty());
    let c = &r.crossings[0];
    let mut tested = 0;
    for p in r.samples.iter().filter(|p| p.t_s > c.enter_t_s + 60.0 && p.t_s < c.exit_t_s - 60.0) {
        let inside = shade.iter().any(|q| {
            let (a, b) = ((x_km(q.x), y_km(q.y + q.h)), (x_km(q.x + q.w), y_km(q.y)));
            p.x_km >= a.0 - 0.3 && p.x_km <= b.0 + 0.3 && p.y_km >= a.1 - 0.3 && p.y_km <= b.1 + 0.3
        });
        assert!(inside, "the radar sees the sample at {} s, unshaded", p.t_s);
        tested += 1;
    }
    assert!(tested > 100);
}

#[test]
fn a_plot_of_a_scene_planned_in_the_plane_has_no_profile_and_no_terrain() {
    let (s, r) = static_1();
    let svg = svg_of(&s, &r);
    assert!(!svg.contains("vertical profile") && !svg.contains("ground (m)"));
    assert!(rects(&svg).iter().filter(|q| q.h <= 4.0 && q.w > 0.0 && q.fill != "#FFFFFF").count() < 50);
}

#[test]
fn a_comparison_of_a_3d_scene_has_a_profile_strip_with_every_method() {
    let s = common::scene(common::scenes3d::LOW_CEILING);
    let results: Vec<PlanResult> =
        [Method::ThroughOut, Method::CrossGaps, Method::Detour].iter().map(|m| common::plan(&s, *m)).collect();
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("c.svg");
    uavplan::report::plot_compare(&[(&s, &results[..])], &path).expect("plot");
    let svg = std::fs::read_to_string(path).expect("read");
    let els = elements(&svg);
    assert!(els.iter().any(|e| e.tag == "text" && e.text == "distance flown (km)"));
    for r in &results {
        assert!(
            els.iter()
                .any(|e| e.tag == "text" && e.text.starts_with(&format!("{}: ", r.method)) && e.text.contains("–")),
            "a profile legend entry for {}",
            r.method
        );
    }
    assert!(els.iter().any(|e| e.tag == "text" && e.text == "ground (m)"));
}
