//! The checker on planned presets, and on results broken on purpose.

use super::*;
use crate::mission;
use crate::planner::Method;
use crate::report::result::{PlanResult, ResultOptions, SampleOut};
use crate::scenario;
use crate::sim::PlanOptions;

fn planned(name: &str) -> (ScenarioFile, PlanResult) {
    let s = scenario::resolve(name).expect("preset");
    let plan = mission::plan(&s, Method::ThroughOut, &PlanOptions::default());
    let r = PlanResult::new(&s, &plan, None, crate::threat::MotionKind::ConstantVelocity, &ResultOptions::default());
    (s.file().clone(), r)
}

#[test]
fn planned_static_preset_passes() {
    let (f, r) = planned("static-2");
    let rep = verify(&f, &r);
    assert!(rep.ok(), "{:?}", rep.violations);
    assert!(rep.measured.arrived);
    assert!((rep.measured.exposure_km - r.metrics.exposure_km).abs() < 0.1);
}

#[test]
fn sample_moved_into_a_threat_is_caught() {
    let (f, mut r) = planned("static-2");
    // move a mid-flight sample into the centre of sector 0 (at 60, 80)
    let k = r.samples.len() / 3;
    r.samples[k].x_km = 50.0;
    r.samples[k].y_km = 70.0;
    let rep = verify(&f, &r);
    let rules: Vec<&str> = rep.violations.iter().map(|v| v.rule).collect();
    assert!(rules.contains(&"jump"), "{rules:?}");
    assert!(rules.contains(&"exposure"), "{rules:?}");
}

#[test]
fn speed_over_the_limit_is_caught() {
    let (f, mut r) = planned("static-1");
    let k = r.samples.len() / 2;
    r.samples[k].speed_kmh = 160.0;
    let rep = verify(&f, &r);
    assert!(
        rep.violations.iter().any(|v| v.rule == "speed_max" && v.t_s == Some(r.samples[k].t_s)),
        "{:?}",
        rep.violations
    );
}

#[test]
fn false_arrival_claim_is_caught() {
    let (f, mut r) = planned("static-1");
    r.samples.truncate(r.samples.len() / 2);
    let rep = verify(&f, &r);
    assert!(rep.violations.iter().any(|v| v.rule == "arrival"));
}

#[test]
fn independent_shapes_agree_with_known_answers() {
    let sector = Area::sector(0.0, 0.0, 10.0, std::f64::consts::PI, 60f64.to_radians());
    assert!(sector.contains(-5.0, 0.0));
    assert!(!sector.contains(5.0, 0.0));
    assert!(!sector.contains(-1.0, 5.0));
    assert!((sector.depth(-9.0, 0.0) - 1.0).abs() < 1e-12);
    let square = Area::Polygon(vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]);
    assert!(square.contains(1.0, 1.0) && square.contains(2.0, 1.0) && !square.contains(2.1, 1.0));
    assert!((square.depth(1.0, 0.5) - 0.5).abs() < 1e-12);
}

/// The rules a report breaks.
fn rules(rep: &Report) -> Vec<&'static str> {
    rep.violations.iter().map(|v| v.rule).collect()
}

/// Issue 18, item 19: static-1 cut to its first and last samples, claiming no exposure, was
/// accepted: with a gap of 4431 s the band of "maybe inside" was thousands of km wide,
/// although the last chord runs 9 km deep through threat 3.
#[test]
fn a_result_cut_to_its_ends_is_refused() {
    let (f, mut r) = planned("static-1");
    let (first, last) = (r.samples[0].clone(), r.samples[r.samples.len() - 1].clone());
    r.samples = vec![first, last];
    r.metrics.exposure_km = 0.0;
    r.metrics.max_depth = 0.0;
    r.crossings.clear();
    let rep = verify(&f, &r);
    let rules = rules(&rep);
    for rule in ["sample_gap", "exposure", "crossings", "max_depth"] {
        assert!(rules.contains(&rule), "{rule} missing from {rules:?}");
    }
}

/// Issue 18, item 19: a UAV holding still for an hour, at a claimed 125 km/h, was accepted.
#[test]
fn a_uav_holding_still_is_refused() {
    let (f, mut r) = planned("static-1");
    let k = r.samples.len() / 2;
    let here = r.samples[k].clone();
    let mut forged: Vec<SampleOut> = r.samples[..=k].to_vec();
    forged.extend((1..=3600).map(|i| SampleOut { t_s: here.t_s + f64::from(i), ..here.clone() }));
    forged.extend(r.samples[k + 1..].iter().map(|s| SampleOut { t_s: s.t_s + 3600.0, ..s.clone() }));
    r.samples = forged;
    // with the flight time claimed as the samples say, the path itself gives it away...
    r.metrics.flight_time_s += 3600.0;
    let rep = verify(&f, &r);
    assert_eq!(rules(&rep).iter().filter(|r| **r == "progress").count(), 3600, "{:?}", &rules(&rep)[..5]);
    // ...and with the old flight time, the claim does too
    r.metrics.flight_time_s -= 3600.0;
    assert!(rules(&verify(&f, &r)).contains(&"flight_time"));
}

/// Issue 18, item 19: one sample at 1e7 km (a chord densified into 10⁹ pieces) or at 1e9 s
/// (moving threats stepped 10¹⁰ times) made `verify` run for minutes.
#[test]
fn non_physical_samples_are_refused_before_any_work() {
    for name in ["static-1", "dynamic-1"] {
        let (f, r) = planned(name);
        let k = r.samples.len() / 2;
        let mut far = r.clone();
        far.samples[k].x_km = 1e7;
        let mut late = r.clone();
        late.samples[k].t_s = 1e9;
        for forged in [far, late] {
            let started = std::time::Instant::now();
            let rep = verify(&f, &forged);
            assert_eq!(rules(&rep), ["range"], "{name}");
            // no work that grows with the value: a loose bound, far below the minutes it took
            assert!(started.elapsed().as_secs_f64() < 5.0, "{name}: {:?}", started.elapsed());
        }
    }
}

/// Issue 18, item 19: `format_version: 999` was accepted silently.
#[test]
fn an_unknown_format_version_cannot_be_checked() {
    let (f, mut r) = planned("static-2");
    r.format_version = 999;
    assert_eq!(check(&f, &r), Err(Unchecked::FormatVersion { found: 999 }));
    assert_eq!(rules(&verify(&f, &r)), ["unchecked"]);
    // and a file of that version is refused when read, by name
    let text = serde_json::to_string(&r).expect("encode");
    let err = serde_json::from_str::<PlanResult>(&text).expect_err("refused");
    assert!(err.to_string().contains("format_version 999"), "{err}");
}

/// Samples farther apart than the checker can see through are refused; samples as far
/// apart as that bound still pass on a planned result (the checks between samples are
/// bounds, never guesses).
#[test]
fn a_result_sampled_at_the_largest_step_passes() {
    for name in ["static-1", "static-2", "dynamic-1", "mixed-1"] {
        let s = scenario::resolve(name).expect("preset");
        let plan = mission::plan(&s, Method::ThroughOut, &PlanOptions::default());
        let options = ResultOptions { sample_s: MAX_SAMPLE_GAP_S, seed: 0 };
        let r = PlanResult::new(&s, &plan, None, crate::threat::MotionKind::ConstantVelocity, &options);
        let rep = verify(s.file(), &r);
        assert!(rep.ok(), "{name}: {:?}", rep.violations);
        let coarse = PlanResult::new(
            &s,
            &plan,
            None,
            crate::threat::MotionKind::ConstantVelocity,
            &ResultOptions { sample_s: 6.0, seed: 0 },
        );
        assert!(rules(&verify(s.file(), &coarse)).contains(&"sample_gap"), "{name}");
    }
}

/// The gridded polygon answers as the plain one, edge by edge, on stars of many spikes
/// (long edges through many cells), on points inside, outside, near the rim and on vertices.
#[test]
fn a_gridded_polygon_agrees_with_every_edge() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for (n, r_out, r_in) in [(80usize, 20.0, 8.0), (500, 20.0, 19.0), (2_000, 30.0, 5.0)] {
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                let r = if i % 2 == 0 { r_out } else { r_in };
                (50.0 + r * a.cos(), 50.0 + r * a.sin())
            })
            .collect();
        let plain = Area::Polygon(pts.clone());
        let gridded = Area::polygon(pts.clone());
        assert!(matches!(gridded, Area::Gridded(_)));
        let mut probes: Vec<(f64, f64)> =
            (0..3_000).map(|_| (rng.random_range(15.0..85.0), rng.random_range(15.0..85.0))).collect();
        probes.extend(pts.iter().copied());
        probes.extend(pts.iter().map(|&(x, y)| (x + 1e-7, y - 1e-7)));
        for (x, y) in probes {
            assert_eq!(plain.contains(x, y), gridded.contains(x, y), "n {n} at ({x}, {y})");
            let (a, b) = (plain.boundary_distance(x, y), gridded.boundary_distance(x, y));
            assert!((a - b).abs() <= 1e-12, "n {n} at ({x}, {y}): {a} vs {b}");
        }
    }
}
