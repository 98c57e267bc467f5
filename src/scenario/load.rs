//! Reading scenarios: text (JSON or TOML), files, presets and geographic documents, each
//! parsed, validated ([`super::check`]) and given its terrain ([`super::vertical`]).

use super::Scenario;
use super::check::validate;
use super::embedded::{self as builtin, Preset};
use super::error::ScenarioError;
use super::file::ScenarioFile;
use super::geo;
use super::limits::MAX_FILE_BYTES;
use super::vertical::{self, TerrainSource};
use crate::geo::GeoPoint;
use std::path::{Path, PathBuf};

/// Format of a scenario text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// JSON.
    Json,
    /// TOML.
    Toml,
}

/// Parses and validates scenario text; a DEM it names is looked for relative to the
/// working directory.
///
/// # Errors
/// [`ScenarioError::Empty`], [`ScenarioError::Parse`] or [`ScenarioError::Invalid`].
pub fn from_str(text: &str, format: Format) -> Result<Scenario, ScenarioError> {
    from_str_in(text, format, &TerrainSource::Dir(PathBuf::from(".")))
}

/// As [`from_str`], with a DEM the text names looked for relative to `dir` (where the text's
/// file would live), the way [`from_path`] reads it.
///
/// # Errors
/// As [`from_str`].
pub fn from_str_in_dir(text: &str, format: Format, dir: &Path) -> Result<Scenario, ScenarioError> {
    from_str_in(text, format, &TerrainSource::Dir(dir.to_path_buf()))
}

/// As [`from_str`], with the DEM looked for in `source`.
pub(crate) fn from_str_in(text: &str, format: Format, source: &TerrainSource) -> Result<Scenario, ScenarioError> {
    // editors on Windows start UTF-8 files with a byte-order mark; neither parser accepts it
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(ScenarioError::Empty);
    }
    if geo::may_be_geographic(text) {
        // a document that does not parse as a value fails again below, with line and column
        let value = match format {
            Format::Json => serde_json::from_str::<serde_json::Value>(text).ok(),
            Format::Toml => toml::from_str::<serde_json::Value>(text).ok(),
        };
        if let Some(value) = value.filter(geo::is_geographic) {
            return from_geographic(value, format, None, source);
        }
    }
    let file = match format {
        Format::Json => parse_json(text)?,
        Format::Toml => parse_toml(text)?,
    };
    let mut s = validate(file)?;
    s.terrain_source = source.clone();
    vertical::attach(&mut s)?;
    Ok(s)
}

/// Validates a document that names an origin or gives positions in lat/lon: projects it into
/// its plane (at `origin_override` when given), then reads it as a km-frame file.
///
/// Type errors in such a document name the field but not the line: the document has been
/// read as a value first.
pub(crate) fn from_geographic(
    doc: serde_json::Value,
    format: Format,
    origin_override: Option<GeoPoint>,
    source: &TerrainSource,
) -> Result<Scenario, ScenarioError> {
    let (local, frame) = geo::to_local(&doc, origin_override).map_err(ScenarioError::Invalid)?;
    let file: ScenarioFile = serde_path_to_error::deserialize(local).map_err(|e| ScenarioError::Parse {
        format: match format {
            Format::Json => "JSON",
            Format::Toml => "TOML",
        },
        path: e.path().to_string(),
        message: e.into_inner().to_string(),
        line: None,
        column: None,
    })?;
    let mut s = validate(file)?;
    s.frame = frame;
    s.source = Some(doc);
    s.terrain_source = source.clone();
    vertical::attach(&mut s)?;
    Ok(s)
}

fn parse_json(text: &str) -> Result<ScenarioFile, ScenarioError> {
    // serde reads a struct from an array of its fields in order too; a scenario is an object
    if text.trim_start().starts_with('[') {
        return Err(ScenarioError::Parse {
            format: "JSON",
            path: ".".into(),
            message: "the document is an array; a scenario is a JSON object `{...}` (see docs/formats.md)".into(),
            line: Some(1),
            column: text.find('[').map(|i| i + 1),
        });
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let raw = inner.to_string();
        let message = match raw.rfind(" at line ") {
            Some(i) => raw[..i].to_string(),
            None => raw,
        };
        let (line, column) = (inner.line(), inner.column());
        ScenarioError::Parse {
            format: "JSON",
            path,
            message: with_hint(text, message),
            line: (line > 0).then_some(line),
            column: (column > 0).then_some(column),
        }
    })
}

fn parse_toml(text: &str) -> Result<ScenarioFile, ScenarioError> {
    let span_error = |message: String, span: Option<std::ops::Range<usize>>| {
        let (line, column) = match span {
            Some(s) => line_col(text, s.start),
            None => (None, None),
        };
        (message, line, column)
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let (message, line, column) = span_error(e.message().to_string(), e.span());
        ScenarioError::Parse { format: "TOML", path: ".".into(), message, line, column }
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let (message, line, column) = span_error(inner.message().to_string(), inner.span());
        ScenarioError::Parse { format: "TOML", path, message, line, column }
    })
}

fn line_col(text: &str, offset: usize) -> (Option<usize>, Option<usize>) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (Some(line), Some(column))
}

/// Adds a hint when the document is valid JSON but clearly something else than a scenario.
fn with_hint(text: &str, message: String) -> String {
    let Ok(value) = serde_json::from_str::<serde_json::Value>(text) else {
        return message;
    };
    match value {
        serde_json::Value::Object(map) if map.contains_key("samples") || map.contains_key("method") => {
            format!("{message} (this looks like a plan result, not a scenario)")
        }
        serde_json::Value::Object(map) if map.contains_key("features") || map.contains_key("type") => {
            format!("{message} (this looks like GeoJSON, which is not a scenario format; see docs/formats.md)")
        }
        serde_json::Value::Object(_) => message,
        _ => format!("{message} (a scenario is a JSON object)"),
    }
}

/// Reads an input file as text: refused when over [`MAX_FILE_BYTES`] (most likely not what
/// the user meant to give) or not UTF-8. At most one byte past the limit is ever read.
///
/// # Errors
/// [`ScenarioError::Io`], [`ScenarioError::TooLarge`] (by the size the file reports),
/// [`ScenarioError::TooLong`] (by what reading gave), or [`ScenarioError::Parse`] for bytes
/// that are not UTF-8.
pub fn read_text(path: &Path) -> Result<String, ScenarioError> {
    use std::io::Read;
    let io = |source| ScenarioError::Io { path: path.display().to_string(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    // a regular file that says it is too large is refused without reading it
    let size = file.metadata().map_err(io)?.len();
    if size > MAX_FILE_BYTES {
        return Err(ScenarioError::TooLarge { path: path.display().to_string(), bytes: size });
    }
    // the reported size is 0 for devices and pipes (`/dev/zero`): read at most one byte past
    // the limit whatever it said
    let mut bytes = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ScenarioError::TooLong { path: path.display().to_string() });
    }
    String::from_utf8(bytes).map_err(|e| ScenarioError::Parse {
        format: "text",
        path: ".".into(),
        message: format!("the file is not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
        line: None,
        column: None,
    })
}

/// Reads and validates a scenario file; the format follows the extension (`.json`, `.toml`),
/// or the content when the extension says neither.
///
/// # Errors
/// [`ScenarioError::Io`] when the file cannot be read, [`ScenarioError::TooLarge`] when it is
/// over [`MAX_FILE_BYTES`], otherwise as [`from_str`].
pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = read_text(path)?;
    let format = match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
        Some(e) if e == "json" => Format::Json,
        Some(e) if e == "toml" => Format::Toml,
        _ if text.trim_start().starts_with(['{', '[']) => Format::Json,
        _ => Format::Toml,
    };
    // a DEM is named relative to the scenario file
    let dir = path.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
    from_str_in(&text, format, &TerrainSource::Dir(dir))
}

/// A preset by name, or else a file by path.
///
/// # Errors
/// [`ScenarioError::UnknownScenario`] when neither exists, otherwise as [`from_path`].
pub fn resolve(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    if let Some(p) = builtin::preset(name_or_path) {
        return p.load();
    }
    let path = Path::new(name_or_path);
    if path.exists() {
        return from_path(path);
    }
    Err(ScenarioError::UnknownScenario { name: name_or_path.to_string(), known: builtin::preset_names().join(", ") })
}

/// Validates a parsed file into a scenario.
///
/// # Errors
/// [`ScenarioError::Invalid`] listing every problem found.
pub fn from_file(file: ScenarioFile) -> Result<Scenario, ScenarioError> {
    let mut s = validate(file)?;
    vertical::attach(&mut s)?;
    Ok(s)
}

/// Validates a parsed file in its plane alone, without its terrain: what a check of the
/// moving threats' tracks needs (their motion does not depend on the ground, and the plane's
/// file carries no geographic origin to place a DEM by).
///
/// # Errors
/// [`ScenarioError::Invalid`] listing every problem found.
pub(crate) fn from_file_in_plane(file: ScenarioFile) -> Result<Scenario, ScenarioError> {
    validate(file)
}

impl Preset {
    /// Parses and validates the preset.
    ///
    /// # Errors
    /// Never for the shipped presets (a test checks every one).
    pub fn load(&self) -> Result<Scenario, ScenarioError> {
        from_str_in(self.source, Format::Toml, &TerrainSource::Embedded)
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::PRESETS;

    #[test]
    fn every_preset_loads_and_keeps_its_name() {
        for p in PRESETS {
            let s = p.load().unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert_eq!(s.name, p.name);
            assert!(s.description.is_some(), "{} needs a description", p.name);
        }
    }
}
