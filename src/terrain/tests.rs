use super::*;
use crate::geo::OriginSource;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/terrain").join(name)
}

/// The plane the geographic fixtures hold (see `tests/data/terrain/make.sh`).
fn geo_plane(lon: f64, lat: f64) -> f64 {
    200.0 + 3000.0 * (lon + 4.5) + 2000.0 * (lat - 56.5)
}

#[test]
fn reads_geotiffs_written_by_gdal_in_epsg_4326() {
    // Float32 deflate with the floating-point predictor, tiled; Int16 LZW with the
    // horizontal predictor, in strips
    for (file, tol) in [("geo_f32_deflate_pred3_tiled.tif", 2e-3), ("geo_i16_lzw.tif", 0.51)] {
        let dem = Dem::read(&fixture(file)).expect(file);
        assert_eq!((dem.width(), dem.height()), (60, 40), "{file}");
        assert_eq!(dem.crs().epsg(), 4326);
        assert!(dem.crs().is_geographic());
        // the void GDAL wrote at column 5, row 3 (nodata -9999)
        assert_eq!(dem.post(5, 3), None, "{file}");
        assert!(dem.post(6, 3).is_some());
        // pixel (0, 0)'s centre is half a pixel in from the corner -4.5°, 56.9°
        let (lon, lat) = dem.transform().position(0.0, 0.0);
        assert!((lon + 4.495).abs() < 1e-9 && (lat - 56.895).abs() < 1e-9, "{lon} {lat}");
        // bilinear between centres reproduces the plane anywhere between posts
        for (lon, lat) in [(-4.4321, 56.7123), (-4.01, 56.55), (-4.2, 56.85), (-4.4949, 56.8949)] {
            let h = dem.height_at_wgs84(lon, lat).expect("inside");
            assert!((h - geo_plane(lon, lat)).abs() < tol, "{file} at {lon} {lat}: {h} vs {}", geo_plane(lon, lat));
        }
        // in the rim of the outermost pixels the edge holds: the first post's value
        let rim = dem.height_at_wgs84(-4.4999, 56.8999).expect("rim");
        assert!((rim - geo_plane(-4.495, 56.895)).abs() < tol, "{rim}");
        // next to the void the ground is unknown; outside the rim too
        assert_eq!(dem.height_at_wgs84(-4.4475, 56.8675), None);
        assert_eq!(dem.height_at_wgs84(-4.51, 56.7), None);
    }
}

#[test]
fn reads_geotiffs_written_by_gdal_in_utm() {
    // positions from `gdaltransform -s_srs EPSG:32630 -t_srs EPSG:4326` (GDAL 3.6)
    let points = [
        ((431_234.5, 6_301_111.25), (-4.127_440_083_450_02, 56.848_705_946_100_6)),
        ((434_000.0, 6_303_500.0), (-4.082_727_546_546_68, 56.870_562_957_158_1)),
        ((430_050.0, 6_300_050.0), (-4.146_564_626_741_15, 56.838_997_082_052_4)),
    ];
    let plane = |e: f64, n: f64| 150.0 + 0.004 * (e - 430_000.0) + 0.006 * (n - 6_300_000.0);
    for (file, tol) in [("utm30n_f32.tif", 1e-3), ("utm30n_i16.tif", 0.51)] {
        let dem = Dem::read(&fixture(file)).expect(file);
        assert_eq!(dem.crs().epsg(), 32630, "{file}");
        assert!(!dem.crs().is_geographic());
        for ((e, n), (lon, lat)) in points {
            let h = dem.height_at_wgs84(lon, lat).expect("inside");
            assert!((h - plane(e, n)).abs() < tol, "{file} at {e} {n}: {h} vs {}", plane(e, n));
        }
    }
}

fn write_hgt(dir: &std::path::Path, name: &str, height: impl Fn(usize, usize) -> i16) -> PathBuf {
    let n = 1201;
    let mut bytes = Vec::with_capacity(n * n * 2);
    for row in 0..n {
        for col in 0..n {
            bytes.extend_from_slice(&height(col, row).to_be_bytes());
        }
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("write");
    path
}

#[test]
fn reads_an_srtm_tile_with_posts_on_whole_arc_seconds() {
    let dir = tempfile::tempdir().expect("tempdir");
    // 3-arc-second tile N57W005: post (col, row) at -5 + col/1200 °E, 58 - row/1200 °N,
    // height col + 2·row, one void at (600, 600)
    let path =
        write_hgt(dir.path(), "N57W005.hgt", |c, r| if (c, r) == (600, 600) { i16::MIN } else { (c + 2 * r) as i16 });
    let dem = Dem::read(&path).expect("hgt");
    assert_eq!((dem.width(), dem.height()), (1201, 1201));
    // the corners of the tile are posts
    let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-6);
    assert!(near(dem.height_at_wgs84(-5.0, 58.0), 0.0));
    assert!(near(dem.height_at_wgs84(-4.0, 57.0), 1200.0 + 2400.0));
    let (lon, lat) = (-4.876_543, 57.234_567);
    let want = (lon + 5.0) * 1200.0 + 2.0 * (58.0 - lat) * 1200.0;
    let h = dem.height_at_wgs84(lon, lat).expect("inside");
    assert!((h - want).abs() < 1e-6, "{h} vs {want}");
    assert_eq!(dem.post(600, 600), None);
    assert_eq!(dem.height_at_wgs84(-4.5, 57.5), None);
    // a wrong size or name is refused with why
    std::fs::write(dir.path().join("N57W006.hgt"), [0u8; 100]).expect("write");
    let e = Dem::read(&dir.path().join("N57W006.hgt")).expect_err("bad size");
    assert!(e.to_string().contains("1201 × 1201"), "{e}");
    let bad = write_hgt(dir.path(), "dem.hgt", |_, _| 0);
    assert!(matches!(Dem::read(&bad), Err(TerrainError::NotGeoreferenced(_))));
}

#[test]
fn a_written_geotiff_reads_back_the_same_posts() {
    let dem = Dem::read(&fixture("utm30n_f32.tif")).expect("fixture");
    for integer in [false, true] {
        let mut bytes = std::io::Cursor::new(Vec::new());
        dem.write_geotiff(&mut bytes, integer).expect("write");
        let back = Dem::from_bytes("x.tif", bytes.get_ref()).expect("read back");
        assert_eq!(back.crs().epsg(), 32630);
        assert_eq!(back.transform(), dem.transform());
        for (a, b) in back.heights_m().iter().zip(dem.heights_m()) {
            let tol = if integer { 0.5 } else { 0.0 };
            assert!((a - b).abs() <= tol, "{a} vs {b}");
        }
    }
}

#[test]
fn unsupported_files_say_why() {
    let e = Dem::from_bytes("x.png", b"nope").expect_err("format");
    assert!(e.to_string().contains("unknown DEM format"), "{e}");
    let e = Dem::from_bytes("x.tif", b"II*\0garbage").expect_err("garbage");
    assert!(e.to_string().contains("GeoTIFF"), "{e}");
}

/// Rolling synthetic hills on a 0.002° grid around 57° N 4° W, with steep features.
fn hills() -> Dem {
    let (w, h) = (160, 120);
    let mut heights = Vec::with_capacity(w * h);
    for r in 0..h {
        for c in 0..w {
            let (x, y) = (c as f64 * 0.37, r as f64 * 0.53);
            let v = 400.0
                + 250.0 * (x.sin() * y.cos())
                + 120.0 * ((3.1 * x + 1.7 * y).sin())
                + ((c * 31 + r * 17) % 23) as f64 * 9.0;
            heights.push(v as f32);
        }
    }
    let t = PixelTransform::new([-4.16, 0.002, 0.0, 57.12, 0.0, -0.002]).expect("regular");
    Dem::new(w, h, heights, t, Crs::wgs84()).expect("valid")
}

#[test]
fn the_envelope_is_above_the_highest_ground_within_its_radius() {
    let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
    let terrain = Terrain::new(hills(), frame, "hills");
    let region = Aabb::from_corners(Vec2::new(-6_000.0, -5_000.0), Vec2::new(6_000.0, 5_000.0));
    let radius = 150.0;
    let env = terrain.envelope(&region, 100.0, radius);
    let mut next = crate::test_support::uniform(12_345);
    let mut tight = f64::INFINITY;
    for _ in 0..300 {
        let p = region.min + region.size() * Vec2::new(0.1 + 0.8 * next(), 0.1 + 0.8 * next());
        let e = env.value_m(p);
        // the exact ground, densely, within the radius
        let mut highest = f64::NEG_INFINITY;
        for k in 0..24 {
            for ring in 1..=6 {
                let a = k as f64 / 24.0 * std::f64::consts::TAU;
                let q = p + radius * f64::from(ring) / 6.0 * Vec2::new(a.cos(), a.sin());
                highest = highest.max(terrain.height_m(q).expect("covered"));
            }
        }
        highest = highest.max(terrain.height_m(p).expect("covered"));
        assert!(e >= highest, "envelope {e} below ground {highest} near {p}");
        tight = tight.min(e - highest);
    }
    // conservative, not absurdly so: within a few hundred metres somewhere
    assert!(tight < 300.0, "{tight}");
    // beyond the DEM the envelope is infinite
    assert_eq!(env.value_m(Vec2::new(-1e6, 0.0)), f64::INFINITY);
}

#[test]
fn the_lower_envelope_is_below_the_lowest_ground_within_its_radius() {
    let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
    let terrain = Terrain::new(hills(), frame, "hills");
    let region = Aabb::from_corners(Vec2::new(-6_000.0, -5_000.0), Vec2::new(6_000.0, 5_000.0));
    let radius = 200.0;
    let low = terrain.lower_envelope(&region, 150.0, radius);
    for k in 0..200 {
        let p = region.min
            + region.size()
                * Vec2::new(0.1 + 0.8 * ((k * 37) % 200) as f64 / 200.0, 0.1 + 0.8 * ((k * 91) % 200) as f64 / 200.0);
        let mut lowest = terrain.height_m(p).expect("covered");
        for a in 0..24 {
            for ring in 1..=5 {
                let t = f64::from(a) / 24.0 * std::f64::consts::TAU;
                let q = p + radius * f64::from(ring) / 5.0 * Vec2::new(t.cos(), t.sin());
                lowest = lowest.min(terrain.height_m(q).expect("covered"));
            }
        }
        assert!(low.value_m(p) <= lowest, "lower envelope {} above ground {lowest} near {p}", low.value_m(p));
    }
    assert_eq!(low.value_m(Vec2::new(-1e6, 0.0)), f64::NEG_INFINITY);
}

#[test]
fn a_profile_samples_the_ground_along_a_segment() {
    let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
    let terrain = Terrain::new(hills(), frame, "hills");
    let (a, b) = (Vec2::new(-4_000.0, -3_000.0), Vec2::new(5_000.0, 2_500.0));
    let mut out = Vec::new();
    terrain.profile_m(a, b, 400, &mut out);
    assert_eq!(out.len(), 401);
    for (k, h) in out.iter().enumerate() {
        let exact = terrain.height_m(a.lerp(b, k as f64 / 400.0)).expect("covered");
        assert!((h - exact).abs() < 0.05, "{k}: {h} vs {exact}");
    }
}

#[test]
fn the_ground_grid_matches_exact_queries() {
    let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
    let terrain = Terrain::new(hills(), frame, "hills");
    let region = Aabb::from_corners(Vec2::new(-3_000.0, -2_000.0), Vec2::new(3_000.0, 2_000.0));
    let g = terrain.ground_grid(&region, 250.0);
    let (nx, ny) = g.dimensions();
    for j in 0..ny {
        for i in 0..nx {
            let exact = terrain.height_m(g.node_m(i, j)).expect("covered");
            // the warp's pixel error times the steepest slope of a pixel (~300 m)
            assert!((g.at(i, j) - exact).abs() < 15.0, "({i}, {j}): {} vs {exact}", g.at(i, j));
        }
    }
}

#[test]
fn coverage_checks_name_where_the_ground_is_unknown() {
    let frame = LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario);
    let dem = hills();
    let terrain = Terrain::new(dem.clone(), frame, "hills");
    let inside = Aabb::from_corners(Vec2::new(-2_000.0, -2_000.0), Vec2::new(2_000.0, 2_000.0));
    terrain.check_covers(&inside).expect("covered");
    let beyond = Aabb::from_corners(Vec2::new(-2_000.0, -2_000.0), Vec2::new(20_000.0, 2_000.0));
    let e = terrain.check_covers(&beyond).expect_err("outside");
    assert!(e.to_string().contains("outside the DEM"), "{e}");
    // a void near the origin
    let (c, r) = terrain.pixel_of(Vec2::new(500.0, -300.0)).expect("maps");
    let (c, r) = (c.round() as usize, r.round() as usize);
    let mut heights = dem.heights_m().to_vec();
    heights[r * dem.width() + c] = f32::NAN;
    let holed = Dem::new(dem.width(), dem.height(), heights, *dem.transform(), dem.crs().clone()).expect("valid");
    let holed = Terrain::new(holed, frame, "holed");
    let e = holed.check_covers(&inside).expect_err("void");
    match &e {
        TerrainError::NoData { x_km, y_km, why, .. } => {
            assert!((x_km - 0.5).abs() < 0.2 && (y_km + 0.3).abs() < 0.2, "{e}");
            assert!(why.contains("void"), "{e}");
        }
        other => panic!("{other}"),
    }
}
