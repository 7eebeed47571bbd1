//! Running a sweep: the output directory's manifest, the shards still to do, one shard's
//! evaluation and the local (rayon) runner. A Dask task is [`run_shard`] on a worker; the
//! local runner calls the same function for each pending shard in turn.

use crate::analysis::Row;
use crate::shard::{encode, is_done, verify_shard, write_shard, ShardError};
use crate::spec::Sweep;
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;
use vesicle_ks::integrate::batch::MIN_LANE_STARTS;

/// Largest worker thread count a sweep takes (`--threads`, `threads=`): more threads than
/// cores only cost memory and start-up, and 100000 made a 0.01 s sweep run for minutes.
pub const MAX_THREADS: usize = 1024;

/// The manifest file of a sweep directory (a leading underscore: dataset readers skip it).
pub const MANIFEST: &str = "_sweep.json";

/// Prepares `dir` for `sweep`: creates it, writes the manifest (the resolved sweep and its
/// hash) or checks that an existing one is of the same sweep, and returns the shards still to
/// do. `dir` must be new, empty (names starting with `.` aside: dataset readers skip them), or
/// a dataset of this very sweep; anything else is refused before a file is written, so two
/// datasets are never mixed. The manifest is created exclusively (complete, under its final
/// name, by a hard link that fails when the name exists), so of two sweeps started at once
/// into one new folder exactly one gets it and the other is refused.
pub fn plan(sweep: &Sweep, dir: &Path) -> Result<Vec<usize>, ShardError> {
    prepare_dir(dir)?;
    let hash = sweep.hash();
    let doc = json!({
        "spec_hash": hash,
        "points": sweep.points(),
        "shards": sweep.shards(),
        "sweep": sweep,
    });
    let text = doc.to_string() + "\n";
    // A few rounds at most: another writer may create the manifest between our look and our
    // link, and then we read it again.
    for _ in 0..8 {
        if let Some(old) = read_manifest(dir)? {
            check_same(dir, &old, &hash)?;
            return Ok((0..sweep.shards())
                .filter(|&k| verify_shard(dir, k, &hash, sweep.shard_points(k)).is_err())
                .collect());
        }
        if let Some(foreign) = foreign_entry(dir)? {
            if foreign != MANIFEST {
                return Err(ShardError(format!(
                    "{} is not empty and holds no sweep (it has `{foreign}` and no {MANIFEST}): --out must be a new or empty folder, or a dataset of this sweep",
                    dir.display()
                )));
            }
            continue; // the manifest appeared: read it
        }
        if create_exclusive(&dir.join(MANIFEST), text.as_bytes())? {
            return Ok((0..sweep.shards()).collect());
        }
    }
    Err(ShardError(format!(
        "{}: cannot read or create {MANIFEST} (is another process changing this folder?)",
        dir.display()
    )))
}

/// Checks that `dir` is a folder or can be one, and creates it: a regular file, a device, or
/// a link to one, and a dangling link, are refused with what they are.
fn prepare_dir(dir: &Path) -> Result<(), ShardError> {
    let refuse = |what: &str| {
        ShardError(format!(
            "invalid --out {}: {what}; --out must be a new or empty folder, or a dataset of this sweep",
            dir.display()
        ))
    };
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(ShardError(format!("cannot read {}: {e}", dir.display()))),
        Ok(meta) => {
            let (meta, link) = if meta.file_type().is_symlink() {
                match std::fs::metadata(dir) {
                    Ok(m) => (m, "a symbolic link to "),
                    Err(_) => {
                        return Err(refuse(
                            "a dangling symbolic link (its target does not exist)",
                        ))
                    }
                }
            } else {
                (meta, "")
            };
            let ft = meta.file_type();
            if !ft.is_dir() {
                let what = if ft.is_file() {
                    "a regular file"
                } else {
                    "a device or other special file"
                };
                return Err(refuse(&format!("{link}{what}, not a folder")));
            }
        }
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| ShardError(format!("cannot create {}: {e}", dir.display())))
}

/// The manifest of `dir` as JSON, None when there is none.
fn read_manifest(dir: &Path) -> Result<Option<serde_json::Value>, ShardError> {
    let path = dir.join(MANIFEST);
    match std::fs::read_to_string(&path) {
        Ok(text) => Ok(Some(serde_json::from_str(&text).unwrap_or_default())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(ShardError(format!("cannot read {}: {e}", path.display()))),
    }
}

/// Refuses a manifest of another sweep.
fn check_same(dir: &Path, manifest: &serde_json::Value, hash: &str) -> Result<(), ShardError> {
    let old = manifest.get("spec_hash").and_then(|h| h.as_str());
    if old != Some(hash) {
        return Err(ShardError(format!(
            "{} holds another sweep (spec hash {}; this one is {hash}): choose another --out or remove it",
            dir.display(),
            old.unwrap_or("unreadable")
        )));
    }
    Ok(())
}

/// Checks that `dir` holds the manifest of `sweep` (what [`plan`] writes): a shard is written
/// only into the dataset of its own sweep.
pub fn check_manifest(sweep: &Sweep, dir: &Path) -> Result<(), ShardError> {
    /// Only the hash (the rest is skipped, not built: a task per shard reads this).
    #[derive(serde::Deserialize)]
    struct Hash {
        spec_hash: Option<String>,
    }
    let path = dir.join(MANIFEST);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => Some(t),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(ShardError(format!("cannot read {}: {e}", path.display()))),
    };
    match text {
        Some(t) => {
            let hash = serde_json::from_str::<Hash>(&t)
                .ok()
                .and_then(|h| h.spec_hash);
            check_same(dir, &json!({ "spec_hash": hash }), &sweep.hash())
        }
        None => Err(ShardError(format!(
            "{} holds no {MANIFEST}: plan the sweep first (`vesicle sweep`, `vesicle_ks.sweep`)",
            dir.display()
        ))),
    }
}

/// The first entry of `dir` (sorted) whose name does not start with `.`, if any.
fn foreign_entry(dir: &Path) -> Result<Option<String>, ShardError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| ShardError(format!("cannot list {}: {e}", dir.display())))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    // The manifest first: its presence means "read it again", not "foreign".
    Ok(names
        .iter()
        .find(|n| n.as_str() == MANIFEST)
        .or(names.first())
        .cloned())
}

/// Creates `path` with `bytes` only if it does not exist, complete when it appears: written to
/// a temporary dot file beside it, synced, and hard-linked to `path` (which fails when `path`
/// exists). Where the file system has no hard links, an exclusive create, then the bytes.
/// Returns false when `path` already existed.
fn create_exclusive(path: &Path, bytes: &[u8]) -> Result<bool, ShardError> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let io = |e: std::io::Error| ShardError(format!("cannot write {}: {e}", path.display()));
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{MANIFEST}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io)?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(io)?;
    match std::fs::hard_link(tmp.path(), path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(_) => {
            // No hard links here: an exclusive create (a reader may briefly see it short).
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
            {
                Ok(mut f) => {
                    f.write_all(bytes).and_then(|_| f.sync_all()).map_err(io)?;
                    Ok(true)
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
                Err(e) => Err(io(e)),
            }
        }
    }
}

/// Evaluates the points of shard `k` (in parallel on the current rayon pool; each point is
/// independent, so the rows do not depend on the thread count), calling `tick` per point.
/// Where the analysis runs points together ([`crate::analysis::Analysis::runs_together`]),
/// the points that differ only in their initial condition (the same values on every axis
/// outside `initial.*`) are evaluated as one lane batch, each row the bits of its own
/// evaluation; the rest one by one.
pub fn shard_rows(sweep: &Sweep, k: usize, tick: &(dyn Fn() + Sync)) -> Vec<Row> {
    let points: Vec<usize> = sweep.shard_points(k).collect();
    let groups = if sweep.analysis.runs_together() {
        same_model_groups(sweep, &points)
    } else {
        points.iter().map(|&i| vec![i]).collect()
    };
    let mut rows: Vec<Row> = groups
        .into_par_iter()
        .flat_map_iter(|group| {
            let together = (group.len() > 1)
                .then(|| {
                    let points = group
                        .iter()
                        .map(|&i| sweep.scene(i).map(|s| (i, sweep.coordinates(i), s)))
                        .collect::<Result<Vec<_>, _>>()
                        .ok()?; // an invalid scene: the group goes one by one
                    sweep.analysis.rows_together(&points, tick)
                })
                .flatten();
            together.unwrap_or_else(|| group.iter().map(|&i| point_row(sweep, i, tick)).collect())
        })
        .collect();
    rows.sort_by_key(|r| r.point);
    rows
}

/// The row of point `i` evaluated alone.
fn point_row(sweep: &Sweep, i: usize, tick: &(dyn Fn() + Sync)) -> Row {
    let coords = sweep.coordinates(i);
    let row = match sweep.scene(i) {
        Ok(scene) => sweep.analysis.row(i, coords, &scene),
        // Checked when the sweep was resolved; kept as a failed row, not a panic.
        Err(e) => sweep.analysis.invalid_row(i, coords, e.to_string()),
    };
    tick();
    row
}

/// The points of `points` grouped by their values on the axes outside `initial.*` (first
/// appearance order); a group smaller than [`MIN_LANE_STARTS`] (a lane group with fewer busy
/// lanes costs more than its trajectories alone) becomes one group per point.
fn same_model_groups(sweep: &Sweep, points: &[usize]) -> Vec<Vec<usize>> {
    let model_axes: Vec<usize> = (0..sweep.axes.len())
        .filter(|&j| !sweep.axes[j].field.starts_with("initial."))
        .collect();
    let mut groups: Vec<(Vec<u64>, Vec<usize>)> = Vec::new();
    for &i in points {
        let c = sweep.coordinates(i);
        let key: Vec<u64> = model_axes.iter().map(|&j| c[j].to_bits()).collect();
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    groups
        .into_iter()
        .flat_map(|(_, g)| {
            if g.len() >= MIN_LANE_STARTS {
                vec![g]
            } else {
                g.into_iter().map(|i| vec![i]).collect()
            }
        })
        .collect()
}

/// Computes shard `k` and writes its file atomically, unless it is already done. Returns
/// whether it computed. This is the whole of a Dask task.
pub fn run_shard(
    sweep: &Sweep,
    dir: &Path,
    k: usize,
    tick: &(dyn Fn() + Sync),
) -> Result<bool, ShardError> {
    if k >= sweep.shards() {
        return Err(ShardError(format!(
            "invalid shard = {k}: allowed 0 <= shard < {}",
            sweep.shards()
        )));
    }
    check_manifest(sweep, dir)?;
    if is_done(sweep, dir, k) {
        return Ok(false);
    }
    let rows = shard_rows(sweep, k, tick);
    write_shard(dir, k, &encode(sweep, k, &rows)?)?;
    Ok(true)
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Shards in the sweep.
    pub shards: usize,
    /// Shards computed by this run (the others were already there).
    pub computed: usize,
    /// Points in the sweep.
    pub points: usize,
    /// Points computed by this run.
    pub computed_points: usize,
}

/// Runs every pending shard of `sweep` into `dir` on this machine, one shard after the other
/// (points of a shard in parallel), so an interruption loses at most the shards in flight;
/// run it again to finish.
pub fn run_local(
    sweep: &Sweep,
    dir: &Path,
    tick: &(dyn Fn() + Sync),
) -> Result<RunSummary, ShardError> {
    let pending = plan(sweep, dir)?;
    for &k in &pending {
        run_shard(sweep, dir, k, tick)?;
    }
    Ok(RunSummary {
        shards: sweep.shards(),
        computed: pending.len(),
        points: sweep.points(),
        computed_points: pending.iter().map(|&k| sweep.shard_points(k).len()).sum(),
    })
}
