//! SRTM `.hgt` tiles: a square of big-endian 16-bit heights, 1201 posts a side (3 arc
//! seconds) or 3601 (1 arc second), named after the south-west corner (`N57W005.hgt`). The
//! first post is the north-west corner; posts lie on whole multiples of the spacing, so the
//! tile's edges share posts with its neighbours. -32768 is a void (no data). GDAL reads the
//! posts as the centres of pixels, as here.

use super::TerrainError;
use super::dem::{Crs, Dem, PixelTransform};

/// The void marker of SRTM tiles.
const VOID: i16 = i16::MIN;

/// The south-west corner `(lat, lon)` in whole degrees from a tile name like `N57W005.hgt`
/// (case-insensitive, any directory and extension).
fn corner(name: &str) -> Option<(i32, i32)> {
    let stem = std::path::Path::new(name).file_stem()?.to_str()?.to_ascii_uppercase();
    let b = stem.as_bytes();
    if b.len() < 7 {
        return None;
    }
    let lat_sign = match b[0] {
        b'N' => 1,
        b'S' => -1,
        _ => return None,
    };
    let lon_sign = match b[3] {
        b'E' => 1,
        b'W' => -1,
        _ => return None,
    };
    let lat: i32 = stem.get(1..3)?.parse().ok()?;
    let lon: i32 = stem.get(4..7)?.parse().ok()?;
    (lat <= 90 && lon <= 180).then_some((lat_sign * lat, lon_sign * lon))
}

/// Reads an SRTM tile called `name`.
pub(super) fn read(name: &str, bytes: &[u8]) -> Result<Dem, TerrainError> {
    let Some((lat0, lon0)) = corner(name) else {
        return Err(TerrainError::NotGeoreferenced(format!(
            "`{name}`: an .hgt file is located by its name, like N57W005.hgt (south-west corner)"
        )));
    };
    let side = match bytes.len() {
        n if n == 1201 * 1201 * 2 => 1201,
        n if n == 3601 * 3601 * 2 => 3601,
        n => {
            return Err(TerrainError::Format(format!(
                "`{name}`: {n} bytes; an .hgt tile has 1201 × 1201 or 3601 × 3601 16-bit posts"
            )));
        }
    };
    let heights: Vec<f32> = bytes
        .chunks_exact(2)
        .map(|b| i16::from_be_bytes([b[0], b[1]]))
        .map(|v| if v == VOID { f32::NAN } else { f32::from(v) })
        .collect();
    let step = 1.0 / (side - 1) as f64;
    let transform = PixelTransform::new([f64::from(lon0), step, 0.0, f64::from(lat0) + 1.0, 0.0, -step])?;
    Dem::new(side, side, heights, transform, Crs::wgs84())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_names_give_the_south_west_corner() {
        assert_eq!(corner("N57W005.hgt"), Some((57, -5)));
        assert_eq!(corner("dir/s33e151.HGT"), Some((-33, 151)));
        assert_eq!(corner("dem.hgt"), None);
        assert_eq!(corner("X57W005.hgt"), None);
    }
}
