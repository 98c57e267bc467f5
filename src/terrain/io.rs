//! Reading and writing DEM files: the format is picked by the file's extension, and the
//! file is read whole but never past [`MAX_FILE_BYTES`].

use super::TerrainError;
use super::dem::{Dem, MAX_FILE_BYTES};
use super::{geotiff, hgt};
use std::path::Path;

impl Dem {
    /// Reads a GeoTIFF (`.tif`, `.tiff`) or SRTM (`.hgt`) file, by its extension.
    ///
    /// # Errors
    /// An unreadable file, a format this reader does not support, and why.
    pub fn read(path: &Path) -> Result<Self, TerrainError> {
        let io = |e: std::io::Error| TerrainError::Io { path: path.display().to_string(), message: e.to_string() };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(TerrainError::Format(format!("{} is not a regular file", path.display())));
        }
        // read at most the limit: a device reports no size
        let mut bytes = Vec::new();
        {
            use std::io::Read as _;
            std::fs::File::open(path).map_err(io)?.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
        }
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(TerrainError::Format(format!(
                "{} is larger than {} MiB",
                path.display(),
                MAX_FILE_BYTES >> 20
            )));
        }
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        Self::from_bytes(&name, &bytes)
    }

    /// Reads a DEM from the bytes of a file called `name` (its extension picks the format).
    ///
    /// # Errors
    /// As [`Dem::read`].
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self, TerrainError> {
        let ext = Path::new(name).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("tif" | "tiff") => geotiff::read(bytes),
            Some("hgt") => hgt::read(name, bytes),
            _ => Err(TerrainError::Format(format!(
                "`{name}`: unknown DEM format; use a GeoTIFF (.tif) or an SRTM .hgt file"
            ))),
        }
    }

    /// Writes the DEM as a GeoTIFF (deflate-compressed, GDAL's conventions: pixel is area,
    /// nodata in `GDAL_NODATA`), heights rounded to the metre when `integer` is set.
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn write_geotiff(&self, out: impl std::io::Write + std::io::Seek, integer: bool) -> Result<(), TerrainError> {
        geotiff::write(self, out, integer)
    }
}
