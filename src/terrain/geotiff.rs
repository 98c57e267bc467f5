//! GeoTIFF DEMs as GDAL writes them: one band of integers or floats, georeferenced by a
//! tie point and pixel scale (or a transformation matrix), the CRS as an EPSG code in the
//! GeoKey directory, missing data in the `GDAL_NODATA` tag.
//!
//! Read with the `tiff` crate (every compression and predictor GDAL writes by default, tiled
//! or in strips). The GeoTIFF tags are read here by hand: the `geotiff` crate (0.1) pins an
//! older `tiff`, reads no nodata and gives no access to the posts, and the five tags a DEM
//! needs are a few lines.

use super::TerrainError;
use super::dem::{Crs, Dem, MAX_POSTS, PixelTransform};
use std::io::Cursor;
use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

const MODEL_TYPE_KEY: u16 = 1024;
const RASTER_TYPE_KEY: u16 = 1025;
const GEOGRAPHIC_TYPE_KEY: u16 = 2048;
const GEOG_GEODETIC_DATUM_KEY: u16 = 2050;
const PROJECTED_CS_TYPE_KEY: u16 = 3072;
const VERTICAL_UNITS_KEY: u16 = 4099;
const USER_DEFINED: u16 = 32767;
const MODEL_TYPE_PROJECTED: u16 = 1;
const MODEL_TYPE_GEOGRAPHIC: u16 = 2;
const RASTER_PIXEL_IS_POINT: u16 = 2;
const DATUM_WGS84: u16 = 6326;
const UNIT_METRE: u16 = 9001;

fn format(e: impl std::fmt::Display) -> TerrainError {
    TerrainError::Format(format!("not a readable GeoTIFF: {e}"))
}

/// The GeoKeys a DEM needs, by key id (short values only; the CRS keys are shorts).
fn geo_keys(directory: &[u16]) -> Result<Vec<(u16, u16)>, TerrainError> {
    let Some(&count) = directory.get(3) else {
        return Err(TerrainError::Format("the GeoKey directory is truncated".into()));
    };
    let count = usize::from(count);
    if directory.len() < 4 + 4 * count {
        return Err(TerrainError::Format("the GeoKey directory is truncated".into()));
    }
    Ok(directory[4..4 + 4 * count]
        .chunks_exact(4)
        // location 0: the value is the short itself
        .filter(|k| k[1] == 0)
        .map(|k| (k[0], k[3]))
        .collect())
}

/// Reads a GeoTIFF DEM.
pub(super) fn read(bytes: &[u8]) -> Result<Dem, TerrainError> {
    let mut limits = Limits::default();
    limits.decoding_buffer_size = MAX_POSTS * 8;
    let mut d = Decoder::new(Cursor::new(bytes)).map_err(format)?.with_limits(limits);
    let (width, height) = d.dimensions().map_err(format)?;
    let (width, height) = (width as usize, height as usize);
    if width.saturating_mul(height) > MAX_POSTS {
        return Err(TerrainError::Format(format!("{width} × {height} posts is more than {MAX_POSTS}")));
    }
    let tag_f64 = |d: &mut Decoder<Cursor<&[u8]>>, t: Tag| -> Result<Option<Vec<f64>>, TerrainError> {
        d.find_tag(t).map_err(format)?.map(|v| v.into_f64_vec().map_err(format)).transpose()
    };
    let scale = tag_f64(&mut d, Tag::ModelPixelScaleTag)?;
    let tie = tag_f64(&mut d, Tag::ModelTiepointTag)?;
    let matrix = tag_f64(&mut d, Tag::ModelTransformationTag)?;
    let directory = d.find_tag(Tag::GeoKeyDirectoryTag).map_err(format)?.map(|v| v.into_u16_vec()).transpose();
    let directory = directory.map_err(format)?;
    let nodata = match d.find_tag(Tag::GdalNodata).map_err(format)? {
        Some(v) => {
            let text = v.into_string().map_err(format)?;
            let t = text.trim_matches(char::from(0)).trim();
            Some(t.parse::<f64>().map_err(|_| TerrainError::Format(format!("GDAL_NODATA `{t}` is not a number")))?)
        }
        None => None,
    };
    let samples = d.find_tag(Tag::SamplesPerPixel).map_err(format)?.map(|v| v.into_u16()).transpose();
    let samples = usize::from(samples.map_err(format)?.unwrap_or(1)).max(1);

    let Some(directory) = directory else {
        return Err(TerrainError::NotGeoreferenced("the TIFF has no GeoKey directory (no CRS)".into()));
    };
    let keys = geo_keys(&directory)?;
    let key = |id: u16| keys.iter().find(|k| k.0 == id).map(|k| k.1);
    if let Some(u) = key(VERTICAL_UNITS_KEY).filter(|u| *u != UNIT_METRE && *u != USER_DEFINED) {
        return Err(TerrainError::Format(format!(
            "heights are in unit {u} (EPSG unit code); only metres are supported"
        )));
    }
    let epsg = match key(MODEL_TYPE_KEY) {
        Some(MODEL_TYPE_PROJECTED) => match key(PROJECTED_CS_TYPE_KEY) {
            Some(code) if code != USER_DEFINED => u32::from(code),
            _ => {
                return Err(TerrainError::UnsupportedCrs {
                    epsg: 0,
                    why: "a user-defined projection; reproject the DEM to an EPSG CRS (gdalwarp -t_srs EPSG:…)".into(),
                });
            }
        },
        Some(MODEL_TYPE_GEOGRAPHIC) => match key(GEOGRAPHIC_TYPE_KEY) {
            Some(code) if code != USER_DEFINED => u32::from(code),
            // a user-defined geographic CRS on the WGS84 datum is WGS84
            _ if key(GEOG_GEODETIC_DATUM_KEY) == Some(DATUM_WGS84) => 4326,
            _ => {
                return Err(TerrainError::UnsupportedCrs {
                    epsg: 0,
                    why: "a user-defined geographic CRS; reproject the DEM to EPSG:4326".into(),
                });
            }
        },
        other => {
            return Err(TerrainError::NotGeoreferenced(format!(
                "the GeoKey directory gives no geographic or projected CRS (model type {other:?})"
            )));
        }
    };
    let crs = Crs::from_epsg(epsg)?;
    // pixel is area (the default): raster (0, 0) is the corner of the first pixel, whose
    // centre is half a pixel in; pixel is point: raster (0, 0) is the first post itself
    let half = if key(RASTER_TYPE_KEY) == Some(RASTER_PIXEL_IS_POINT) { 0.0 } else { 0.5 };
    let transform = match (matrix, scale, tie) {
        (Some(m), _, _) if m.len() >= 8 => {
            // x = m0·I + m1·J + m3, y = m4·I + m5·J + m7 with raster coordinates (I, J)
            PixelTransform::new([m[3] + half * (m[0] + m[1]), m[0], m[1], m[7] + half * (m[4] + m[5]), m[4], m[5]])?
        }
        (_, Some(s), Some(t)) if s.len() >= 2 && t.len() >= 6 => {
            let (sx, sy) = (s[0], s[1]);
            let (i, j, x, y) = (t[0], t[1], t[3], t[4]);
            // x = X + (I − i)·sx, y = Y − (J − j)·sy with I = col + half, J = row + half
            PixelTransform::new([x + (half - i) * sx, sx, 0.0, y - (half - j) * sy, 0.0, -sy])?
        }
        _ => {
            return Err(TerrainError::NotGeoreferenced(
                "the TIFF has neither a tie point with a pixel scale nor a transformation matrix".into(),
            ));
        }
    };
    let image = d.read_image().map_err(format)?;
    let band = |v: Vec<f32>| -> Vec<f32> { if samples == 1 { v } else { v.into_iter().step_by(samples).collect() } };
    #[expect(clippy::cast_possible_truncation, reason = "heights in metres fit an f32 to the millimetre")]
    let heights: Vec<f32> = match image {
        DecodingResult::U8(v) => band(v.into_iter().map(f32::from).collect()),
        DecodingResult::I8(v) => band(v.into_iter().map(f32::from).collect()),
        DecodingResult::U16(v) => band(v.into_iter().map(f32::from).collect()),
        DecodingResult::I16(v) => band(v.into_iter().map(f32::from).collect()),
        DecodingResult::U32(v) => band(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::I32(v) => band(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::U64(v) => band(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::I64(v) => band(v.into_iter().map(|x| x as f32).collect()),
        DecodingResult::F32(v) => band(v),
        DecodingResult::F64(v) => band(v.into_iter().map(|x| x as f32).collect()),
        _ => return Err(TerrainError::Format("unsupported sample type".into())),
    };
    #[expect(clippy::cast_possible_truncation, reason = "compared as the raster stores it")]
    let nodata = nodata.map(|n| n as f32);
    let heights = heights
        .into_iter()
        .map(|h| if !h.is_finite() || nodata.is_some_and(|n| h == n) { f32::NAN } else { h })
        .collect();
    Dem::new(width, height, heights, transform, crs)
}

/// Writes a DEM as a GeoTIFF.
pub(super) fn write(dem: &Dem, out: impl std::io::Write + std::io::Seek, integer: bool) -> Result<(), TerrainError> {
    use tiff::encoder::{Compression, DeflateLevel, Predictor, TiffEncoder, colortype};
    let err = |e: tiff::TiffError| TerrainError::Format(format!("cannot write the GeoTIFF: {e}"));
    let [a0, a1, a2, b0, b1, b2] = dem.transform().coefficients();
    if a2 != 0.0 || b1 != 0.0 {
        return Err(TerrainError::Format("only north-up DEMs are written".into()));
    }
    let (w, h) = (
        u32::try_from(dem.width()).map_err(|_| TerrainError::Format("too wide".into()))?,
        u32::try_from(dem.height()).map_err(|_| TerrainError::Format("too high".into()))?,
    );
    let epsg = u16::try_from(dem.crs().epsg()).map_err(|_| TerrainError::Format("EPSG code too large".into()))?;
    let geographic = dem.crs().is_geographic();
    let (type_key, model) = if geographic {
        (GEOGRAPHIC_TYPE_KEY, MODEL_TYPE_GEOGRAPHIC)
    } else {
        (PROJECTED_CS_TYPE_KEY, MODEL_TYPE_PROJECTED)
    };
    let keys: Vec<u16> = vec![1, 1, 0, 3, MODEL_TYPE_KEY, 0, 1, model, RASTER_TYPE_KEY, 0, 1, 1, type_key, 0, 1, epsg];
    // pixel is area: the tie point is the outer corner of the first pixel
    let tie = [0.0, 0.0, 0.0, a0 - 0.5 * a1, b0 - 0.5 * b2, 0.0];
    let scale = [a1, -b2, 0.0];
    // horizontal differencing suits integers; the float predictor is not written by `tiff`
    let predictor = if integer { Predictor::Horizontal } else { Predictor::None };
    let mut enc = TiffEncoder::new(out)
        .map_err(err)?
        .with_compression(Compression::Deflate(DeflateLevel::Best))
        .with_predictor(predictor);
    macro_rules! image {
        ($ty:ty, $data:expr, $nodata:expr) => {{
            let mut img = enc.new_image::<$ty>(w, h).map_err(err)?;
            let e = img.encoder();
            e.write_tag(Tag::ModelPixelScaleTag, &scale[..]).map_err(err)?;
            e.write_tag(Tag::ModelTiepointTag, &tie[..]).map_err(err)?;
            e.write_tag(Tag::GeoKeyDirectoryTag, &keys[..]).map_err(err)?;
            e.write_tag(Tag::GdalNodata, $nodata).map_err(err)?;
            img.write_data(&$data).map_err(err)?;
        }};
    }
    if integer {
        #[expect(clippy::cast_possible_truncation, reason = "rounded heights in metres fit an i16")]
        let data: Vec<i16> = dem
            .heights_m()
            .iter()
            .map(|v| if v.is_nan() { i16::MIN } else { v.round().clamp(-32_767.0, 32_767.0) as i16 })
            .collect();
        image!(colortype::GrayI16, data, "-32768");
    } else {
        let data: Vec<f32> = dem.heights_m().iter().map(|v| if v.is_nan() { -9999.0 } else { *v }).collect();
        image!(colortype::Gray32Float, data, "-9999");
    }
    Ok(())
}
