//! Reading Monte Carlo files, and merging the files of a sharded batch into the file of the
//! whole batch.

use super::file::{FORMAT_VERSION, McFile, Tally};
use super::{MAX_RUNS, Shard};
use std::collections::BTreeMap;
use std::path::Path;

/// Largest Monte Carlo file read, bytes (1 GiB): a batch of [`MAX_RUNS`] variants takes
/// about 260 MB.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Why a Monte Carlo file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// Underlying error.
        error: std::io::Error,
    },
    /// The file holds more than [`MAX_FILE_BYTES`].
    #[error("{path} holds more than the limit of {} MiB for a Monte Carlo file", MAX_FILE_BYTES >> 20)]
    TooLarge {
        /// The file.
        path: String,
    },
    /// The text is not a Monte Carlo file in the documented format.
    #[error("{path} is not a Monte Carlo file in the documented format (`uavplan montecarlo … --json`): {error}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong, with line and column.
        error: serde_json::Error,
    },
}

/// Reads a Monte Carlo file (`uavplan montecarlo … --json`, whole or one shard).
///
/// # Errors
/// [`ReadError`]: the file cannot be read, is too large, or is not in the format.
pub fn read(path: &Path) -> Result<McFile, ReadError> {
    use std::io::Read;
    let name = || path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| ReadError::Io { path: name(), error })?;
    if file.metadata().is_ok_and(|m| m.len() > MAX_FILE_BYTES) {
        return Err(ReadError::TooLarge { path: name() });
    }
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1).read_to_string(&mut text).map_err(|error| ReadError::Io { path: name(), error })?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(ReadError::TooLarge { path: name() });
    }
    serde_json::from_str(&text).map_err(|error| ReadError::Format { path: name(), error })
}

/// Why the parts of a batch cannot be merged. Each names the files at fault and what is
/// wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// Nothing to merge.
    #[error("no files to merge")]
    NoParts,
    /// One file is not a part of the batch the others are parts of, or is not whole.
    #[error("{file}: {problem}")]
    Part {
        /// The file.
        file: String,
        /// What is wrong with it.
        problem: String,
    },
    /// Two files hold the same slice.
    #[error("{first} and {second} are both shard {shard}: they hold the same variants {variants}")]
    Overlap {
        /// One file.
        first: String,
        /// The other.
        second: String,
        /// The slice, `I/N`.
        shard: String,
        /// Its variants and seeds, as said.
        variants: String,
    },
    /// Some slices are in none of the files.
    #[error("{} {} missing: no file holds variants {}", if .shards.len() == 1 { "shard" } else { "shards" }, .shards.join(", "), .variants.join(", "))]
    Missing {
        /// The slices missing, `I/N`.
        shards: Vec<String>,
        /// Into how many slices the batch is cut.
        count: usize,
        /// The variants and seeds of each missing slice, as said.
        variants: Vec<String>,
    },
}

/// Variants `range` of a batch seeded `seed`, as said in an error.
fn said(range: &std::ops::Range<usize>, seed: u64) -> String {
    let seeds = |i: usize| seed.wrapping_add(i as u64);
    if range.is_empty() {
        return "no variant".into();
    }
    format!("{}..{} (seeds {}..{})", range.start, range.end - 1, seeds(range.start), seeds(range.end - 1))
}

/// Merges the files of a sharded batch (`uavplan montecarlo … --shard I/N`), each named by
/// its first element, into the file of the whole batch: the variants in seed order and the
/// statistics computed from them, as one unsharded run of the batch writes them. The
/// timing's planning times are the parts' in seed order, and its wall time is the parts'
/// wall times added up.
///
/// Every part must be a slice of one batch (the same scenario, method, threat motion, runs,
/// seed and reference flight), of one split (`N`), holding what its slice holds; together
/// they must hold every slice exactly once. A whole batch's file is its only slice (`1/1`).
///
/// # Errors
/// [`MergeError`] naming the file and the problem.
pub fn merge(parts: &[(String, McFile)]) -> Result<McFile, MergeError> {
    let (first_name, first) = parts.first().ok_or(MergeError::NoParts)?;
    let part = |file: &str, problem: String| MergeError::Part { file: file.to_string(), problem };
    let split = |f: &McFile| f.shard.map_or((1, 1), |s| (s.index, s.count));
    let mut by_index: BTreeMap<usize, (&String, &McFile)> = BTreeMap::new();
    for (name, f) in parts {
        if f.format_version != FORMAT_VERSION {
            return Err(part(name, format!("format_version {} is not {FORMAT_VERSION}", f.format_version)));
        }
        if !(1..=MAX_RUNS).contains(&f.runs) {
            return Err(part(name, format!("runs must be in [1, {MAX_RUNS}], got {}", f.runs)));
        }
        // the same batch as the first file
        let differs = |what: &str, this: String, that: String| {
            part(name, format!("its {what} is {this}, {first_name}'s {that}: they are parts of different batches"))
        };
        if f.scenario != first.scenario {
            return Err(differs("scenario", format!("`{}`", f.scenario), format!("`{}`", first.scenario)));
        }
        if f.method != first.method {
            return Err(differs("method", f.method.to_string(), first.method.to_string()));
        }
        if f.threat_motion != first.threat_motion {
            return Err(differs("threat_motion", f.threat_motion.to_string(), first.threat_motion.to_string()));
        }
        if f.runs != first.runs {
            return Err(differs("runs", f.runs.to_string(), first.runs.to_string()));
        }
        if f.seed != first.seed {
            return Err(differs("seed", f.seed.to_string(), first.seed.to_string()));
        }
        if f.reference_flight_time_s.to_bits() != first.reference_flight_time_s.to_bits() {
            return Err(part(
                name,
                format!(
                    "its reference flight takes {} s, {first_name}'s {} s: the scenario's file or the tool differs \
                     between the parts",
                    f.reference_flight_time_s, first.reference_flight_time_s
                ),
            ));
        }
        let (index, count) = split(f);
        let (_, first_count) = split(first);
        if count != first_count {
            return Err(part(
                name,
                format!("it is shard {index}/{count}, {first_name} one of {first_count}: parts of different splits"),
            ));
        }
        // what its slice holds
        let shard = Shard::new(index, count).map_err(|e| part(name, e.to_string()))?;
        if count > f.runs {
            return Err(part(name, format!("{count} shards of {} variants would leave a shard empty", f.runs)));
        }
        let expected = shard.describe(f.runs);
        if let Some(s) = f.shard {
            if s != expected {
                return Err(part(
                    name,
                    format!(
                        "shard {shard} of {} variants holds variants {}, but the file says it starts at variant {} \
                         and holds {}",
                        f.runs,
                        said(&shard.variants(f.runs), f.seed),
                        s.first_variant,
                        s.variants
                    ),
                ));
            }
        }
        let range = shard.variants(f.runs);
        if f.variants.len() != range.len() {
            return Err(part(
                name,
                format!("it holds {} variants, but shard {shard} of {} has {}", f.variants.len(), f.runs, range.len()),
            ));
        }
        if f.timing.planning_time_s.len() != f.variants.len() {
            return Err(part(
                name,
                format!(
                    "timing.planning_time_s has {} entries for its {} variants",
                    f.timing.planning_time_s.len(),
                    f.variants.len()
                ),
            ));
        }
        for (j, v) in f.variants.iter().enumerate() {
            let i = range.start + j;
            let seed = f.seed.wrapping_add(i as u64);
            if v.seed != seed {
                return Err(part(
                    name,
                    format!("variants[{j}] has seed {}, but variant {i} of the batch has seed {seed}", v.seed),
                ));
            }
        }
        if let Some((other, _)) = by_index.insert(index, (name, f)) {
            return Err(MergeError::Overlap {
                first: other.clone(),
                second: name.clone(),
                shard: shard.to_string(),
                variants: said(&range, f.seed),
            });
        }
    }
    let (_, count) = split(first);
    let missing: Vec<Shard> =
        (1..=count).filter(|i| !by_index.contains_key(i)).filter_map(|i| Shard::new(i, count).ok()).collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            shards: missing.iter().map(Shard::to_string).collect(),
            count,
            variants: missing.iter().map(|s| said(&s.variants(first.runs), first.seed)).collect(),
        });
    }
    let mut tally = Tally::default();
    let mut variants = Vec::with_capacity(first.runs);
    let mut wall_time_s = 0.0;
    for (_, f) in by_index.values() {
        for (v, t) in f.variants.iter().zip(&f.timing.planning_time_s) {
            tally.add(v, *t);
            variants.push(*v);
        }
        wall_time_s += f.timing.wall_time_s;
    }
    let mut header = first.header();
    header.shard = None;
    let summary = tally.summary(first.reference_flight_time_s);
    let timing = tally.timing(wall_time_s);
    Ok(McFile::new(header, variants, summary, timing))
}

#[cfg(test)]
mod tests {
    use super::super::file::{Header, ShardOut, Variant};
    use super::*;
    use crate::planner::Method;
    use crate::threat::MotionKind;

    const RUNS: usize = 10;
    const SEED: u64 = 100;

    /// Shard `index` of `count` of a batch of [`RUNS`] seeded [`SEED`], with made-up records
    /// (flight time 1000 + i s, planning time i s for variant i).
    fn part(index: usize, count: usize) -> (String, McFile) {
        let shard = Shard::new(index, count).expect("a shard");
        let range = shard.variants(RUNS);
        let variants: Vec<Variant> = range
            .clone()
            .map(|i| Variant {
                seed: SEED + i as u64,
                reached_goal: i % 3 != 0,
                collisions: usize::from(i % 4 == 0),
                min_separation_m: Some(100.0 * i as f64),
                flight_time_s: 1000.0 + i as f64,
                encounter: i % 2 == 0,
                extra_time_s: i as f64,
                extra_length_m: 10.0 * i as f64,
                loops: i % 5,
            })
            .collect();
        let mut tally = Tally::default();
        for (v, i) in variants.iter().zip(range) {
            tally.add(v, i as f64);
        }
        let header = Header {
            scenario: "dynamic-1".into(),
            method: Method::ThroughOut,
            threat_motion: MotionKind::RandomManoeuvre,
            runs: RUNS,
            seed: SEED,
            shard: (count > 1).then(|| shard.describe(RUNS)),
            reference_flight_time_s: 1000.0,
        };
        let (summary, timing) = (tally.summary(1000.0), tally.timing(2.0));
        (format!("part-{index}.json"), McFile::new(header, variants, summary, timing))
    }

    #[test]
    fn shards_tile_the_batch() {
        for runs in 1..40 {
            for count in 1..=runs {
                let mut next = 0;
                let mut sizes = Vec::new();
                for index in 1..=count {
                    let v = Shard::new(index, count).expect("a shard").variants(runs);
                    assert_eq!(v.start, next, "{index}/{count} of {runs}");
                    next = v.end;
                    sizes.push(v.len());
                }
                assert_eq!(next, runs);
                let (lo, hi) = (sizes.iter().min().copied(), sizes.iter().max().copied());
                assert!(lo.is_some_and(|lo| lo >= 1) && hi.zip(lo).is_some_and(|(h, l)| h - l <= 1), "{sizes:?}");
            }
        }
        assert_eq!(Shard::new(1, 4).expect("a shard").variants(10), 0..2);
        assert_eq!(Shard::new(4, 4).expect("a shard").variants(10), 7..10);
        assert_eq!("2/4".parse::<Shard>(), Shard::new(2, 4));
        for bad in ["0/4", "5/4", "2", "a/b", "2/", "/4", "-1/4"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_in_any_order_merge_into_the_whole_batch() {
        let whole = part(1, 1).1;
        let parts = vec![part(3, 3), part(1, 3), part(2, 3)];
        let merged = merge(&parts).expect("merges");
        assert_eq!(merged.variants, whole.variants);
        assert_eq!(merged.summary, whole.summary);
        assert_eq!(merged.shard, None);
        assert_eq!(merged.timing.planning_time_s, (0..RUNS).map(|i| i as f64).collect::<Vec<_>>());
        assert_eq!(merged.timing.wall_time_s, 6.0);
        // a whole batch is its own only shard
        assert_eq!(merge(&[part(1, 1)]).expect("merges"), whole);
    }

    fn problem(parts: &[(String, McFile)]) -> String {
        merge(parts).expect_err("must not merge").to_string()
    }

    #[test]
    fn parts_of_different_batches_or_splits_are_refused_by_name() {
        let tampered = |index: usize, f: &dyn Fn(&mut McFile)| {
            let mut p = part(index, 3);
            f(&mut p.1);
            p
        };
        let e = problem(&[part(1, 3), part(2, 3)]);
        assert_eq!(e, "shard 3/3 missing: no file holds variants 6..9 (seeds 106..109)");
        let e = problem(&[part(2, 4)]);
        assert!(e.starts_with("shards 1/4, 3/4, 4/4 missing: no file holds variants 0..1 (seeds 100..101), "), "{e}");
        let e = problem(&[part(1, 3), part(2, 3), part(2, 3), part(3, 3)]);
        assert_eq!(
            e,
            "part-2.json and part-2.json are both shard 2/3: they hold the same variants 3..5 (seeds 103..105)"
        );
        let e = problem(&[part(1, 3), part(2, 4)]);
        assert_eq!(e, "part-2.json: it is shard 2/4, part-1.json one of 3: parts of different splits");
        for (edit, what) in [
            (&(|f: &mut McFile| f.seed = 7) as &dyn Fn(&mut McFile), "its seed is 7, part-1.json's 100"),
            (&|f: &mut McFile| f.runs = 11, "its runs is 11, part-1.json's 10"),
            (&|f: &mut McFile| f.scenario = "static-1".into(), "its scenario is `static-1`, part-1.json's `dynamic-1`"),
            (&|f: &mut McFile| f.method = Method::Detour, "its method is detour, part-1.json's through-out"),
            (&|f: &mut McFile| f.reference_flight_time_s = 999.0, "its reference flight takes 999 s"),
            (
                &|f: &mut McFile| f.variants[1].seed = 1,
                "variants[1] has seed 1, but variant 4 of the batch has seed 104",
            ),
            (&|f: &mut McFile| f.variants.truncate(2), "it holds 2 variants, but shard 2/3 of 10 has 3"),
            (&|f: &mut McFile| f.timing.planning_time_s.truncate(2), "timing.planning_time_s has 2 entries for its 3"),
            (
                &|f: &mut McFile| f.shard = Some(ShardOut { index: 2, count: 3, first_variant: 2, variants: 3 }),
                "shard 2/3 of 10 variants holds variants 3..5 (seeds 103..105), but the file says it starts at variant 2",
            ),
        ] {
            let e = problem(&[part(1, 3), tampered(2, edit), part(3, 3)]);
            assert!(e.starts_with("part-2.json: ") && e.contains(what), "{what}: {e}");
        }
        assert_eq!(problem(&[]), "no files to merge");
    }
}
