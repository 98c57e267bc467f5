//! The published scenarios and their DEMs, embedded in the binary (data only: reading them
//! is [`super::load`]'s).
//!
//! Each preset is a scenario file under `scenarios/`, compiled in with `include_str!`, so
//! `uavplan scenario show <name>` prints exactly the file a user would start from.

/// A built-in scenario.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Name used on the command line.
    pub name: &'static str,
    /// The scenario file (TOML).
    pub source: &'static str,
    /// Planning time reported by the paper for this scene, s, where it gives one.
    pub paper_time_s: Option<f64>,
}

/// Every built-in scenario.
pub const PRESETS: &[Preset] = &[
    Preset { name: "static-1", source: include_str!("../../scenarios/static-1.toml"), paper_time_s: Some(5.875) },
    Preset { name: "static-2", source: include_str!("../../scenarios/static-2.toml"), paper_time_s: Some(8.254) },
    Preset { name: "dynamic-1", source: include_str!("../../scenarios/dynamic-1.toml"), paper_time_s: Some(7.33) },
    Preset { name: "dynamic-2", source: include_str!("../../scenarios/dynamic-2.toml"), paper_time_s: Some(9.56) },
    Preset { name: "dynamic-2x", source: include_str!("../../scenarios/dynamic-2x.toml"), paper_time_s: None },
    Preset { name: "mixed-1", source: include_str!("../../scenarios/mixed-1.toml"), paper_time_s: None },
    Preset { name: "crescent-gap", source: include_str!("../../scenarios/crescent-gap.toml"), paper_time_s: None },
    Preset { name: "ring-gap", source: include_str!("../../scenarios/ring-gap.toml"), paper_time_s: None },
    Preset { name: "highlands", source: include_str!("../../scenarios/highlands.toml"), paper_time_s: None },
    Preset { name: "ridge-pass", source: include_str!("../../scenarios/ridge-pass.toml"), paper_time_s: None },
    Preset { name: "low-ceiling", source: include_str!("../../scenarios/low-ceiling.toml"), paper_time_s: None },
    Preset { name: "high-floor", source: include_str!("../../scenarios/high-floor.toml"), paper_time_s: None },
    Preset { name: "radar-valley", source: include_str!("../../scenarios/radar-valley.toml"), paper_time_s: None },
    Preset { name: "radar-horizon", source: include_str!("../../scenarios/radar-horizon.toml"), paper_time_s: None },
    Preset { name: "radar-exposed", source: include_str!("../../scenarios/radar-exposed.toml"), paper_time_s: None },
    Preset { name: "terrain-movers", source: include_str!("../../scenarios/terrain-movers.toml"), paper_time_s: None },
];

/// The presets' DEMs, by the file name their scenarios give (synthetic terrain, see
/// [`crate::terrain::synth`]).
pub const TERRAIN_FILES: &[(&str, &[u8])] = &[
    ("terrain/ridge-pass.tif", include_bytes!("../../scenarios/terrain/ridge-pass.tif")),
    ("terrain/low-ceiling.tif", include_bytes!("../../scenarios/terrain/low-ceiling.tif")),
    ("terrain/high-floor.tif", include_bytes!("../../scenarios/terrain/high-floor.tif")),
    ("terrain/terrain-movers.tif", include_bytes!("../../scenarios/terrain/terrain-movers.tif")),
    ("terrain/radar-valley.tif", include_bytes!("../../scenarios/terrain/radar-valley.tif")),
    ("terrain/radar-exposed.tif", include_bytes!("../../scenarios/terrain/radar-exposed.tif")),
];

/// The preset called `name`.
#[must_use]
pub fn preset(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// Names of all presets.
#[must_use]
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}
