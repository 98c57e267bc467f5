//! The Monte Carlo file (`uavplan montecarlo … --json`): its records, the statistics computed
//! from them, and the writer that streams a batch into it.
//!
//! Every statistic of the [`Summary`] is computed from the per-variant records of the file
//! ([`Variant`]) and its reference flight time alone, so a file's summary can be recomputed
//! from the file, and the parts of a sharded batch merged into the file of one batch
//! ([`super::merge`]). Everything that depends on the machine's speed is in [`Timing`].

use super::{McConfig, McRun, quantile};
use crate::planner::Method;
use crate::threat::MotionKind;
use serde::{Deserialize, Serialize};
use std::io::Write;

/// Version of the Monte Carlo file format.
pub const FORMAT_VERSION: u32 = 1;

/// A variant as written: its record without its wall time (which is in [`Timing`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Threat-manoeuvre seed of the variant (the batch's seed plus its index).
    pub seed: u64,
    /// Whether the arrival circle was entered.
    pub reached_goal: bool,
    /// Moving threats entered.
    pub collisions: usize,
    /// Smallest distance to a moving threat's edge, m; `None` without moving threats.
    pub min_separation_m: Option<f64>,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Whether the reference flight would enter one of this variant's moving threats.
    pub encounter: bool,
    /// Flight time minus the reference flight's, s.
    pub extra_time_s: f64,
    /// Flown length minus the reference flight's, m.
    pub extra_length_m: f64,
    /// Loops flown (full turns within five minutes).
    pub loops: usize,
}

impl From<&McRun> for Variant {
    fn from(r: &McRun) -> Self {
        Self {
            seed: r.seed,
            reached_goal: r.reached_goal,
            collisions: r.collisions,
            min_separation_m: r.min_separation_m.is_finite().then_some(r.min_separation_m),
            flight_time_s: r.flight_time_s,
            encounter: r.encounter,
            extra_time_s: r.extra_time_s,
            extra_length_m: r.extra_length_m,
            loops: r.loops,
        }
    }
}

/// The statistics of a batch that do not depend on the machine, computed from its variants
/// ([`Tally::summary`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Share of the variants that entered a moving threat.
    pub collision_rate: f64,
    /// Share of the variants that entered the arrival circle.
    pub arrival_rate: f64,
    /// `[min, p5, p50, p95]` of the smallest separations, km; `None` without moving threats.
    pub min_separation_km: Option<[f64; 4]>,
    /// `[p5, p50, p95, max]` of the flight times, s.
    pub flight_time_s: Option<[f64; 4]>,
    /// Variants whose threat-free reference flight would collide.
    pub encounters: usize,
    /// Median extra flight time of the encounters, s; `None` without encounters.
    pub extra_time_on_encounters_s_median: Option<f64>,
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
    /// Extra length flown on the encounters, `[median, p90, max]`, km; `None` without
    /// encounters.
    pub extra_length_on_encounters_km: Option<[f64; 3]>,
    /// Loops flown over every variant (full turns within five minutes).
    pub loops: usize,
    /// Variants with at least one loop.
    pub runs_with_loops: usize,
}

/// Everything that depends on the machine's speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Wall time of the batch, s (of a merged file: its parts' wall times added up).
    pub wall_time_s: f64,
    /// Variants per second of wall time.
    pub runs_per_second: f64,
    /// `[p5, p50, p95, max]` of the variants' planning times, ms.
    pub planning_time_ms: Option<[f64; 4]>,
    /// Each variant's wall time, s, in seed order.
    pub planning_time_s: Vec<f64>,
}

/// Which slice of a batch's variants a file holds, when it holds one slice of a sharded
/// batch (`uavplan montecarlo … --shard I/N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardOut {
    /// Which slice, 1-based: `I` of `I/N`.
    pub index: usize,
    /// Into how many slices the batch is cut: `N` of `I/N`.
    pub count: usize,
    /// Index in the batch of the slice's first variant (its seed is the batch's seed plus
    /// this).
    pub first_variant: usize,
    /// Number of variants in the slice.
    pub variants: usize,
}

/// A Monte Carlo file: the batch, every variant in seed order, the statistics and the timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McFile {
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Scenario name.
    pub scenario: String,
    /// Planning method.
    pub method: Method,
    /// Motion model of the moving threats.
    pub threat_motion: MotionKind,
    /// Variants of the whole batch.
    pub runs: usize,
    /// Base seed of the whole batch (variant `i` uses `seed + i`).
    pub seed: u64,
    /// The slice of the batch this file holds; `None` for a whole batch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardOut>,
    /// Flight time of the same planner in the scene without its moving threats, s.
    pub reference_flight_time_s: f64,
    /// The variants, in seed order.
    pub variants: Vec<Variant>,
    /// Statistics of the variants.
    pub summary: Summary,
    /// Timings.
    pub timing: Timing,
}

/// What the statistics keep of each variant: a few numbers, not the records, so that a
/// batch streamed to a file costs tens of megabytes for a million variants.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    runs: usize,
    collisions: usize,
    arrivals: usize,
    separation_km: Vec<f64>,
    flight_s: Vec<f64>,
    planning_s: Vec<f64>,
    extra_s: Vec<f64>,
    extra_km: Vec<f64>,
    loops: usize,
    runs_with_loops: usize,
}

impl Tally {
    /// Counts a variant, with its planning wall time, s.
    pub fn add(&mut self, v: &Variant, planning_time_s: f64) {
        self.runs += 1;
        self.collisions += usize::from(v.collisions > 0);
        self.arrivals += usize::from(v.reached_goal);
        if let Some(m) = v.min_separation_m {
            self.separation_km.push(m / 1000.0);
        }
        self.flight_s.push(v.flight_time_s);
        self.planning_s.push(planning_time_s);
        if v.encounter {
            self.extra_s.push(v.extra_time_s);
            self.extra_km.push(v.extra_length_m / 1000.0);
        }
        self.loops += v.loops;
        self.runs_with_loops += usize::from(v.loops > 0);
    }

    /// Variants counted.
    #[must_use]
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The statistics of the variants counted (none counted: rates of 0 and no spreads).
    #[must_use]
    pub fn summary(&self, reference_flight_time_s: f64) -> Summary {
        let n = self.runs.max(1) as f64;
        Summary {
            collision_rate: self.collisions as f64 / n,
            arrival_rate: self.arrivals as f64 / n,
            min_separation_km: spread_low(&self.separation_km),
            flight_time_s: spread_high(&self.flight_s),
            encounters: self.extra_s.len(),
            extra_time_on_encounters_s_median: (!self.extra_s.is_empty()).then(|| quantile(&self.extra_s, 0.5)),
            reference_flight_time_s,
            extra_length_on_encounters_km: (!self.extra_km.is_empty())
                .then(|| [quantile(&self.extra_km, 0.5), quantile(&self.extra_km, 0.9), quantile(&self.extra_km, 1.0)]),
            loops: self.loops,
            runs_with_loops: self.runs_with_loops,
        }
    }

    /// The timing of the variants counted, over `wall_time_s` of wall time.
    #[must_use]
    pub fn timing(&self, wall_time_s: f64) -> Timing {
        let ms: Vec<f64> = self.planning_s.iter().map(|s| s * 1000.0).collect();
        Timing {
            wall_time_s,
            runs_per_second: self.runs as f64 / wall_time_s.max(1e-9),
            planning_time_ms: spread_high(&ms),
            planning_time_s: self.planning_s.clone(),
        }
    }
}

/// `[min, p5, p50, p95]`, `None` for no values.
fn spread_low(v: &[f64]) -> Option<[f64; 4]> {
    (!v.is_empty()).then(|| [quantile(v, 0.0), quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95)])
}

/// `[p5, p50, p95, max]`, `None` for no values.
fn spread_high(v: &[f64]) -> Option<[f64; 4]> {
    (!v.is_empty()).then(|| [quantile(v, 0.05), quantile(v, 0.5), quantile(v, 0.95), quantile(v, 1.0)])
}

/// What a file says of its batch before its variants.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Scenario name.
    pub scenario: String,
    /// Planning method.
    pub method: Method,
    /// Motion model of the moving threats.
    pub threat_motion: MotionKind,
    /// Variants of the whole batch.
    pub runs: usize,
    /// Base seed of the whole batch.
    pub seed: u64,
    /// The slice held, for a shard.
    pub shard: Option<ShardOut>,
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
}

impl Header {
    /// The header of a batch of `cfg` over `scenario`.
    #[must_use]
    pub fn new(scenario: &str, cfg: &McConfig, shard: Option<ShardOut>, reference_flight_time_s: f64) -> Self {
        Self {
            scenario: scenario.to_string(),
            method: cfg.method,
            threat_motion: cfg.threat_motion.kind(),
            runs: cfg.runs,
            seed: cfg.seed,
            shard,
            reference_flight_time_s,
        }
    }
}

/// Writes a Monte Carlo file as a batch goes: the header, each variant as it arrives, then
/// the statistics. The text is that of `serde_json::to_string_pretty` of the whole
/// [`McFile`] and a newline, so a file written in one go ([`McFile::to_text`]) and one
/// streamed are the same bytes.
///
/// The first write error is kept and returned by [`Writer::finish`]: a batch cannot be
/// stopped midway.
pub struct Writer<W: Write> {
    w: W,
    failed: Option<std::io::Error>,
    variants: usize,
}

impl<W: Write> Writer<W> {
    /// Starts the file with its header.
    pub fn new(w: W, header: &Header) -> Self {
        let mut out = Self { w, failed: None, variants: 0 };
        // each value as `serde_json::to_string_pretty` writes it inside the whole file
        let mut head = vec![
            ("format_version", pretty(&FORMAT_VERSION, 2)),
            ("scenario", pretty(&header.scenario, 2)),
            ("method", pretty(&header.method, 2)),
            ("threat_motion", pretty(&header.threat_motion, 2)),
            ("runs", pretty(&header.runs, 2)),
            ("seed", pretty(&header.seed, 2)),
        ];
        if let Some(s) = &header.shard {
            head.push(("shard", pretty(s, 2)));
        }
        head.push(("reference_flight_time_s", pretty(&header.reference_flight_time_s, 2)));
        out.put(format_args!("{{\n"));
        for (k, v) in head {
            out.put(format_args!("  \"{k}\": {v},\n"));
        }
        out.put(format_args!("  \"variants\": ["));
        out
    }

    fn put(&mut self, text: std::fmt::Arguments<'_>) {
        if self.failed.is_none() {
            if let Err(e) = self.w.write_fmt(text) {
                self.failed = Some(e);
            }
        }
    }

    /// Writes the next variant.
    pub fn variant(&mut self, v: &Variant) {
        let item = pretty(v, 4);
        let sep = if self.variants == 0 { "" } else { "," };
        self.put(format_args!("{sep}\n    {item}"));
        self.variants += 1;
    }

    /// Ends the file with the statistics and flushes it.
    ///
    /// # Errors
    /// The first write error of the file.
    pub fn finish(mut self, summary: &Summary, timing: &Timing) -> std::io::Result<W> {
        let (summary, timing) = (pretty(summary, 2), pretty(timing, 2));
        let close = if self.variants == 0 { "]" } else { "\n  ]" };
        self.put(format_args!("{close},\n  \"summary\": {summary},\n  \"timing\": {timing}\n}}\n"));
        if self.failed.is_none() {
            if let Err(e) = self.w.flush() {
                self.failed = Some(e);
            }
        }
        match self.failed {
            Some(e) => Err(e),
            None => Ok(self.w),
        }
    }
}

/// `value` as pretty JSON with every line but the first indented by `indent` spaces (the
/// types written here always encode).
fn pretty(value: &impl Serialize, indent: usize) -> String {
    let text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.replace('\n', &format!("\n{}", " ".repeat(indent)))
}

impl McFile {
    /// The file of a batch: its header, its variants in seed order, their statistics and
    /// timing.
    #[must_use]
    pub fn new(header: Header, variants: Vec<Variant>, summary: Summary, timing: Timing) -> Self {
        Self {
            format_version: FORMAT_VERSION,
            scenario: header.scenario,
            method: header.method,
            threat_motion: header.threat_motion,
            runs: header.runs,
            seed: header.seed,
            shard: header.shard,
            reference_flight_time_s: header.reference_flight_time_s,
            variants,
            summary,
            timing,
        }
    }

    /// What the file says of its batch before its variants.
    #[must_use]
    pub fn header(&self) -> Header {
        Header {
            scenario: self.scenario.clone(),
            method: self.method,
            threat_motion: self.threat_motion,
            runs: self.runs,
            seed: self.seed,
            shard: self.shard,
            reference_flight_time_s: self.reference_flight_time_s,
        }
    }

    /// The statistics of the file's variants, computed from their records alone.
    #[must_use]
    pub fn recomputed_summary(&self) -> Summary {
        let mut tally = Tally::default();
        for v in &self.variants {
            tally.add(v, 0.0);
        }
        tally.summary(self.reference_flight_time_s)
    }

    /// The file's text, as [`Writer`] streams it.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut w = Writer::new(Vec::new(), &self.header());
        for v in &self.variants {
            w.variant(v);
        }
        // writing to memory cannot fail
        let bytes = w.finish(&self.summary, &self.timing).unwrap_or_default();
        String::from_utf8(bytes).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn variant(seed: u64, flight: f64, separation: Option<f64>, encounter: bool, collisions: usize) -> Variant {
        Variant {
            seed,
            reached_goal: collisions == 0,
            collisions,
            min_separation_m: separation,
            flight_time_s: flight,
            encounter,
            extra_time_s: flight - 100.0,
            extra_length_m: 2.0 * (flight - 100.0),
            loops: usize::from(collisions > 0),
        }
    }

    #[test]
    fn the_summary_is_that_of_the_records() {
        let vs = [
            variant(0, 130.0, Some(2000.0), true, 0),
            variant(1, 110.0, Some(500.0), false, 1),
            variant(2, 120.0, Some(1500.0), true, 0),
            variant(3, 100.0, Some(1000.0), false, 0),
            variant(4, 140.0, None, true, 2),
        ];
        let mut t = Tally::default();
        for (k, v) in vs.iter().enumerate() {
            t.add(v, k as f64);
        }
        let s = t.summary(100.0);
        assert_eq!(s.collision_rate, 2.0 / 5.0);
        assert_eq!(s.arrival_rate, 3.0 / 5.0);
        // nearest rank over [0.5, 1, 1.5, 2] km: min, p5 (rank 0), p50 (rank 1.5 → 2), p95 (rank 2.85 → 3)
        assert_eq!(s.min_separation_km, Some([0.5, 0.5, 1.5, 2.0]));
        // over [100, 110, 120, 130, 140] s: p5 (rank 0.2 → 0), p50 (rank 2), p95 (rank 3.8 → 4), max
        assert_eq!(s.flight_time_s, Some([100.0, 120.0, 140.0, 140.0]));
        assert_eq!(s.encounters, 3);
        // extra times of the encounters: 30, 20, 40
        assert_eq!(s.extra_time_on_encounters_s_median, Some(30.0));
        let timing = t.timing(2.0);
        assert_eq!(timing.runs_per_second, 2.5);
        assert_eq!(timing.planning_time_s, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(timing.planning_time_ms, Some([0.0, 2000.0, 4000.0, 4000.0]));
        // nothing to say without values
        let none = Tally::default().summary(5.0);
        assert_eq!((none.collision_rate, none.min_separation_km, none.flight_time_s), (0.0, None, None));
        assert_eq!(none.extra_time_on_encounters_s_median, None);
    }

    fn file(variants: Vec<Variant>, shard: Option<ShardOut>) -> McFile {
        let mut t = Tally::default();
        for v in &variants {
            t.add(v, 0.25);
        }
        let header = Header {
            scenario: "a \"quoted\" name".into(),
            method: Method::ThroughOut,
            threat_motion: MotionKind::RandomManoeuvre,
            runs: 9,
            seed: 40,
            shard,
            reference_flight_time_s: 100.125,
        };
        let (summary, timing) = (t.summary(header.reference_flight_time_s), t.timing(1.5));
        McFile::new(header, variants, summary, timing)
    }

    /// The streamed text is serde's pretty JSON of the whole file, so a merged file and a
    /// streamed one are alike byte for byte, and the text reads back as the same file.
    #[test]
    fn the_streamed_text_is_the_files_pretty_json() {
        let shard = ShardOut { index: 2, count: 3, first_variant: 3, variants: 3 };
        for f in [
            file(vec![variant(40, 120.0, Some(1.0), true, 0), variant(41, 110.5, None, false, 1)], None),
            file(vec![variant(43, 1e-7, Some(12.5), false, 0)], Some(shard)),
            file(Vec::new(), None),
        ] {
            let text = f.to_text();
            let expected = serde_json::to_string_pretty(&f).expect("encodes") + "\n";
            assert_eq!(text, expected);
            let back: McFile = serde_json::from_str(&text).expect("reads back");
            assert_eq!(back, f);
        }
    }
}
