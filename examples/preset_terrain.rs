//! Writes the presets' synthetic DEMs to `scenarios/terrain/<name>.tif` (Int16 GeoTIFF,
//! EPSG:4326), from `uavplan::terrain::synth`. A test checks the shipped files still hold
//! what this writes, so run it after changing a terrain there:
//!
//! ```sh
//! cargo run --release --example preset_terrain
//! ```

use std::path::Path;
use uavplan::terrain::synth::{PRESET_TERRAINS, preset_dem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/terrain");
    std::fs::create_dir_all(&dir)?;
    for name in PRESET_TERRAINS {
        let dem = preset_dem(name).ok_or("unknown preset terrain")?;
        let path = dir.join(format!("{name}.tif"));
        let file = std::io::BufWriter::new(std::fs::File::create(&path)?);
        dem.write_geotiff(file, true)?;
        println!("{}: {} × {} posts", path.display(), dem.width(), dem.height());
    }
    Ok(())
}
