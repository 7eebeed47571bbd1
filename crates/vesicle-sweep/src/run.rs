//! Running a sweep: the output directory's manifest, the shards still to do, one shard's
//! evaluation and the local (rayon) runner. A Dask task is [`run_shard`] on a worker; the
//! local runner calls the same function for each pending shard in turn.

use crate::analysis::Row;
use crate::shard::{encode, is_done, shard_path, write_atomic, ShardError};
use crate::spec::Sweep;
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;
use vesicle_ks::integrate::batch::MIN_LANE_STARTS;

/// The manifest file of a sweep directory (a leading underscore: dataset readers skip it).
pub const MANIFEST: &str = "_sweep.json";

/// Prepares `dir` for `sweep`: creates it, writes the manifest (the resolved sweep and its
/// hash) or checks that an existing one is of the same sweep, and returns the shards still to
/// do. A directory holding another sweep is refused, so two datasets are never mixed.
pub fn plan(sweep: &Sweep, dir: &Path) -> Result<Vec<usize>, ShardError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| ShardError(format!("cannot create {}: {e}", dir.display())))?;
    let manifest = dir.join(MANIFEST);
    let hash = sweep.hash();
    match std::fs::read_to_string(&manifest) {
        Ok(text) => {
            let old: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
            if old.get("spec_hash").and_then(|h| h.as_str()) != Some(hash.as_str()) {
                return Err(ShardError(format!(
                    "{} holds another sweep (spec hash {}; this one is {hash}): choose another --out or remove it",
                    dir.display(),
                    old.get("spec_hash").and_then(|h| h.as_str()).unwrap_or("unreadable")
                )));
            }
        }
        Err(_) => {
            let doc = json!({
                "spec_hash": hash,
                "points": sweep.points(),
                "shards": sweep.shards(),
                "sweep": sweep,
            });
            write_atomic(&manifest, (doc.to_string() + "\n").as_bytes())?;
        }
    }
    Ok((0..sweep.shards())
        .filter(|&k| !is_done(sweep, dir, k))
        .collect())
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
    if is_done(sweep, dir, k) {
        return Ok(false);
    }
    let rows = shard_rows(sweep, k, tick);
    write_atomic(&shard_path(dir, k), &encode(sweep, k, &rows)?)?;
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
