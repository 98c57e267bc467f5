//! Synthetic terrain: DEMs made from a height function of the plane, for the presets and
//! the tests. Every DEM the presets ship (`scenarios/terrain/*.tif`) is [`preset_dem`]'s
//! output written by `cargo run --example preset_terrain`; a test checks the files still
//! hold it. The terrain is invented: it is placed at a real latitude and longitude only so
//! that it is georeferenced as real DEMs are.

use super::{Crs, Dem, PixelTransform};
use crate::geo::{GeoPoint, LocalFrame, OriginSource};
use crate::geometry::{Aabb, Vec2};

/// A north-up WGS84 DEM covering `region` of `frame`'s plane (with two pixels to spare),
/// posts about `spacing_m` apart, each post's height `height(p)` at its plane point `p`, m.
#[must_use]
pub fn dem_from_fn(frame: &LocalFrame, region: &Aabb, spacing_m: f64, height: impl Fn(Vec2) -> f64) -> Dem {
    // the region's latitude-longitude box, from its rim
    let (mut lat_lo, mut lat_hi, mut lon_lo, mut lon_hi) = (90.0f64, -90.0f64, 180.0f64, -180.0f64);
    let size = region.size();
    for k in 0..=64 {
        let t = f64::from(k) / 64.0;
        for p in [
            region.min + Vec2::new(t * size.x, 0.0),
            region.min + Vec2::new(t * size.x, size.y),
            region.min + Vec2::new(0.0, t * size.y),
            region.min + Vec2::new(size.x, t * size.y),
        ] {
            let g = frame.to_geo(p);
            lat_lo = lat_lo.min(g.lat_deg);
            lat_hi = lat_hi.max(g.lat_deg);
            lon_lo = lon_lo.min(g.lon_deg);
            lon_hi = lon_hi.max(g.lon_deg);
        }
    }
    let dlat = spacing_m / 111_320.0;
    let dlon = spacing_m / (111_320.0 * frame.origin().lat_deg.to_radians().cos().max(0.05));
    let (lat_lo, lat_hi) = (lat_lo - 2.0 * dlat, lat_hi + 2.0 * dlat);
    let (lon_lo, lon_hi) = (lon_lo - 2.0 * dlon, lon_hi + 2.0 * dlon);
    let w = ((lon_hi - lon_lo) / dlon).ceil() as usize + 1;
    let h = ((lat_hi - lat_lo) / dlat).ceil() as usize + 1;
    let mut heights = Vec::with_capacity(w * h);
    for row in 0..h {
        for col in 0..w {
            let g = GeoPoint::new(lat_hi - row as f64 * dlat, lon_lo + col as f64 * dlon);
            #[expect(clippy::cast_possible_truncation, reason = "heights in metres fit an f32")]
            heights.push(height(frame.to_local_m(g)) as f32);
        }
    }
    let transform = PixelTransform::new([lon_lo, dlon, 0.0, lat_hi, 0.0, -dlat]).expect("a regular grid");
    Dem::new(w, h, heights, transform, Crs::wgs84()).expect("the grid matches its heights")
}

/// A smooth bump: 1 at `c`, falling off with the Gaussian widths `(wx, wy)`, km.
fn bump(p: Vec2, c: (f64, f64), w: (f64, f64)) -> f64 {
    let (x, y) = (p.x / 1e3 - c.0, p.y / 1e3 - c.1);
    (-(x * x / (w.0 * w.0) + y * y / (w.1 * w.1))).exp()
}

/// Gentle rolling ground, ±`amp` m, in plane km.
fn rolling(p: Vec2, amp: f64) -> f64 {
    let (x, y) = (p.x / 1e3, p.y / 1e3);
    amp * (0.5 * (0.21 * x + 0.4).sin() * (0.17 * y + 1.1).cos()
        + 0.3 * (0.53 * x - 0.37 * y).sin()
        + 0.2 * (0.9 * y + 0.3 * x).cos())
}

/// A preset's terrain and where it lies: `(origin, region, spacing, height)`.
type Spec = (GeoPoint, Aabb, f64, fn(Vec2) -> f64);

fn spec(name: &str) -> Option<Spec> {
    let region = |x0: f64, y0: f64, x1: f64, y1: f64| {
        Aabb::from_corners(Vec2::new(x0 * 1e3, y0 * 1e3), Vec2::new(x1 * 1e3, y1 * 1e3))
    };
    Some(match name {
        // a north-south ridge at x = 30 km, 2600 m, with a pass of 1100 m at y = 12 km
        "ridge-pass" => (GeoPoint::new(47.0, 10.0), region(-8.0, -22.0, 68.0, 22.0), 150.0, |p| {
            let ridge = 2_200.0 * bump(p, (30.0, 0.0), (2.5, 1e9));
            let pass = 1.0 - 0.68 * bump(p, (30.0, 12.0), (1e9, 1.8));
            400.0 + rolling(p, 80.0) + ridge * pass
        }),
        // gentle lowland under a threat whose ceiling is low
        "low-ceiling" => (GeoPoint::new(46.2, 11.5), region(-8.0, -25.0, 68.0, 25.0), 200.0, |p| {
            250.0 + rolling(p, 60.0) + 150.0 * bump(p, (45.0, -10.0), (6.0, 4.0))
        }),
        // a valley rising towards a plateau, under a restricted area with a high floor
        "high-floor" => (GeoPoint::new(46.6, 9.2), region(-8.0, -25.0, 68.0, 25.0), 200.0, |p| {
            let plateau = 700.0 * bump(p, (32.0, 0.0), (12.0, 30.0));
            300.0 + rolling(p, 70.0) + plateau
        }),
        // hills with a winding valley, for moving threats over terrain
        "terrain-movers" => (GeoPoint::new(46.9, 8.4), region(-10.0, -10.0, 110.0, 110.0), 250.0, |p| {
            let (x, y) = (p.x / 1e3, p.y / 1e3);
            let hills = 450.0 * (0.5 + 0.5 * (0.09 * x).sin() * (0.07 * y + 0.5).cos());
            let valley = 1.0 - 0.8 * (-((y - x - 8.0 * (0.08 * x).sin()) / 9.0).powi(2)).exp();
            500.0 + rolling(p, 90.0) + hills * valley
        }),
        // a radar on a hill north of an east-west valley walled by a ridge
        "radar-valley" => (GeoPoint::new(46.4, 7.6), region(-8.0, -20.0, 68.0, 30.0), 150.0, |p| {
            let (_, y) = (p.x / 1e3, p.y / 1e3);
            let walls = 900.0 * ((-((y - 6.0) / 1.6).powi(2)).exp() + 0.7 * (-((y + 6.0) / 2.0).powi(2)).exp());
            let hill = 700.0 * bump(p, (30.0, 15.0), (4.0, 4.0));
            350.0 + rolling(p, 40.0) + walls + hill
        }),
        // an open plain with a radar over it: no masking route to the goal
        "radar-exposed" => (GeoPoint::new(45.8, 8.9), region(-8.0, -25.0, 68.0, 25.0), 200.0, |p| {
            200.0 + rolling(p, 25.0) + 120.0 * bump(p, (12.0, -9.0), (5.0, 3.0))
        }),
        _ => return None,
    })
}

/// Names of the presets' synthetic terrains, as in `scenarios/terrain/<name>.tif`.
pub const PRESET_TERRAINS: [&str; 6] =
    ["ridge-pass", "low-ceiling", "high-floor", "terrain-movers", "radar-valley", "radar-exposed"];

/// The synthetic DEM of the preset terrain `name` (see [`PRESET_TERRAINS`]).
#[must_use]
pub fn preset_dem(name: &str) -> Option<Dem> {
    let (origin, region, spacing, height) = spec(name)?;
    let frame = LocalFrame::new(origin, OriginSource::Scenario);
    Some(dem_from_fn(&frame, &region, spacing, height))
}

/// The geographic origin a preset terrain was made around (its scenario's `origin`).
#[must_use]
pub fn preset_origin(name: &str) -> Option<GeoPoint> {
    spec(name).map(|s| s.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::Terrain;

    #[test]
    fn the_shipped_preset_dems_are_what_the_generator_writes() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/terrain");
        for name in PRESET_TERRAINS {
            let want = preset_dem(name).expect("known");
            let got = Dem::read(&dir.join(format!("{name}.tif"))).expect("shipped");
            assert_eq!(got.transform(), want.transform(), "{name}: run `cargo run --release --example preset_terrain`");
            assert_eq!(got.crs().epsg(), 4326);
            for (a, b) in got.heights_m().iter().zip(want.heights_m()) {
                assert!((a - b.round()).abs() < 1e-3, "{name}: {a} vs {b}: regenerate the DEMs");
            }
        }
    }

    #[test]
    fn a_synthetic_dem_holds_its_function_at_the_plane_points() {
        let origin = GeoPoint::new(47.0, 10.0);
        let frame = LocalFrame::new(origin, OriginSource::Scenario);
        let region = Aabb::from_corners(Vec2::new(-5_000.0, -4_000.0), Vec2::new(6_000.0, 3_000.0));
        let f = |p: Vec2| 500.0 + 0.01 * p.x - 0.02 * p.y;
        let dem = dem_from_fn(&frame, &region, 200.0, f);
        let t = Terrain::new(dem, frame, "plane");
        t.check_covers(&region).expect("covers its region");
        for p in [Vec2::new(0.0, 0.0), Vec2::new(-4_321.0, 2_100.0), Vec2::new(5_500.0, -3_900.0)] {
            // linear in the plane, nearly linear in lat/lon: bilinear to within centimetres
            let h = t.height_m(p).expect("covered");
            assert!((h - f(p)).abs() < 0.05, "{p}: {h} vs {}", f(p));
        }
    }
}
