//! `vesicle sweep SPEC --out DIR`: a parameter sweep on this machine (rayon), into a directory
//! of Parquet shards ([`vesicle_sweep`]); run again after an interruption, it computes only
//! the missing shards. `vesicle sweep plot DIR`: the dataset over its first two axes, one
//! colour per value of a result column (PNG + SVG).

use super::Failure;
use clap::{Args, Subcommand};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use vesicle_plot::{Figure, Panel, Series};
use vesicle_sweep::analysis::Analysis;
use vesicle_sweep::run::{MANIFEST, MAX_THREADS};
use vesicle_sweep::shard::{read_rows, shard_path, verify_shard, ShardError};
use vesicle_sweep::spec::check_name;

/// Rows as JSON objects (column name -> value).
type JsonRows = Vec<serde_json::Map<String, serde_json::Value>>;
use vesicle_sweep::{run_local, SweepSpec};

/// Arguments of `vesicle sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// Sweep spec (JSON; schema in the README, "Parameter sweeps").
    spec: Option<PathBuf>,
    /// Output directory (one Parquet file per shard, plus `_sweep.json`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads, 1 to 1024 (default: one per core; never more than the sweep has
    /// points).
    #[arg(long, value_parser = parse_threads, allow_hyphen_values = true)]
    threads: Option<usize>,
}

#[derive(Debug, Subcommand)]
enum SweepAction {
    /// Plot a finished sweep over its first two axes (PNG + SVG).
    Plot {
        /// The sweep's output directory.
        dir: PathBuf,
        /// Result column that colours the points (default: the class, phase or event type).
        #[arg(long)]
        color: Option<String>,
        /// Where to write the figure (default: DIR/_plot; the leading underscore keeps it out
        /// of the dataset, so `pyarrow.parquet.read_table(DIR)` still reads only the shards).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

impl From<ShardError> for Failure {
    fn from(e: ShardError) -> Self {
        Failure {
            code: 1,
            message: e.0,
        }
    }
}

/// Parses `--threads`: an integer from 1 to [`MAX_THREADS`] (a negative or non-integral value
/// gets the same message, not the integer parser's "invalid digit").
fn parse_threads(text: &str) -> Result<usize, String> {
    let range = format!("allowed an integer from 1 to {MAX_THREADS}");
    match text.trim().parse::<i128>() {
        Ok(n) if (1..=MAX_THREADS as i128).contains(&n) => Ok(n as usize),
        Ok(n) => Err(format!("invalid --threads = {n}: {range}")),
        Err(_) => Err(format!("invalid --threads = {text:?}: {range}")),
    }
}

/// Runs `vesicle sweep`.
pub fn run(args: SweepArgs) -> Result<(), Failure> {
    if let Some(SweepAction::Plot { dir, color, out }) = args.action {
        return plot(&dir, color.as_deref(), out.as_deref());
    }
    let spec_path = args
        .spec
        .ok_or_else(|| Failure::invalid("missing SPEC: `vesicle sweep SPEC --out DIR`"))?;
    let out = args
        .out
        .ok_or_else(|| Failure::invalid("missing --out DIR: where the shards go"))?;
    let spec = SweepSpec::read(&spec_path).map_err(|e| Failure::invalid(e.to_string()))?;
    let dir = spec_path.parent().unwrap_or(Path::new("."));
    let sweep = spec
        .resolve(dir)
        .map_err(|e| Failure::invalid(e.to_string()))?;
    let requested = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    // No more threads than points: the others would have nothing to do.
    let threads = requested.min(sweep.points()).max(1);
    if threads < requested && args.threads.is_some() {
        eprintln!(
            "sweep: --threads {requested} capped at {threads}, the number of points of this sweep"
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure::invalid(format!("cannot start {threads} threads: {e}")))?;
    let bar = super::analysis::progress(sweep.points() as u64, "points");
    let start = std::time::Instant::now();
    let summary = pool.install(|| run_local(&sweep, &out, &|| bar.inc(1)))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let computed_points = summary.computed_points;
    eprintln!(
        "sweep: {} points in {} shards; computed {} shards in {seconds:.2} s ({:.4} s per point on {threads} threads); dataset in {}",
        summary.points,
        summary.shards,
        summary.computed,
        if computed_points > 0 { seconds / computed_points as f64 } else { 0.0 },
        out.display()
    );
    Ok(())
}

/// The rows of every shard of a finished sweep, with the manifest.
fn dataset(dir: &Path) -> Result<(serde_json::Value, JsonRows), Failure> {
    let manifest_path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&manifest_path).map_err(|e| {
        Failure::invalid(format!(
            "{} is not a sweep directory ({}: {e})",
            dir.display(),
            manifest_path.display()
        ))
    })?;
    let manifest: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Failure::invalid(format!("{}: {e}", MANIFEST)))?;
    // The name makes the plot's file names: one that could leave the plot folder (a manifest
    // edited by hand, or written before names were checked) is refused before any work.
    if let Some(name) = manifest["sweep"].get("name").filter(|n| !n.is_null()) {
        let name = name.as_str().ok_or_else(|| {
            Failure::invalid(format!(
                "{}: field `sweep.name`: not a string",
                manifest_path.display()
            ))
        })?;
        check_name(name).map_err(|m| {
            Failure::invalid(format!(
                "{}: field `sweep.name`: {m}",
                manifest_path.display()
            ))
        })?;
    }
    let shards = manifest["shards"].as_u64().unwrap_or(0) as usize;
    let points = manifest["points"].as_u64().unwrap_or(0) as usize;
    let shard_size = manifest["sweep"]["shard_size"].as_u64().unwrap_or(0) as usize;
    let spec_hash = manifest["spec_hash"].as_str().unwrap_or_default();
    if shard_size == 0 || spec_hash.is_empty() || points.div_ceil(shard_size) != shards {
        return Err(Failure::invalid(format!(
            "{}: not a sweep manifest (its spec_hash, points, shards and sweep.shard_size do not agree)",
            manifest_path.display()
        )));
    }
    // Every shard verified before one is drawn: its content digest, spec hash, index and
    // points; a missing or failing shard is listed and nothing is drawn.
    let bad: Vec<String> = (0..shards)
        .filter_map(|k| {
            let range = k * shard_size..((k + 1) * shard_size).min(points);
            verify_shard(dir, k, spec_hash, range).err().map(|why| {
                format!(
                    "{}: {why}",
                    shard_path(dir, k)
                        .file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                )
            })
        })
        .collect();
    if !bad.is_empty() {
        let shown: Vec<&str> = bad.iter().take(10).map(String::as_str).collect();
        return Err(Failure::invalid(format!(
            "the sweep in {} is not complete and verified: {} of {shards} shards {} ({}{}); run `vesicle sweep SPEC --out {}` again to compute them",
            dir.display(),
            bad.len(),
            if bad.len() == 1 { "fails" } else { "fail" },
            shown.join("; "),
            if bad.len() > shown.len() { "; ..." } else { "" },
            dir.display()
        )));
    }
    let mut rows = Vec::new();
    for k in 0..shards {
        rows.extend(read_rows(&shard_path(dir, k))?);
    }
    Ok((manifest, rows))
}

/// `vesicle sweep plot`.
fn plot(dir: &Path, color: Option<&str>, out: Option<&Path>) -> Result<(), Failure> {
    let (manifest, rows) = dataset(dir)?;
    let axes: Vec<String> = manifest["sweep"]["axes"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x["field"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    if axes.len() < 2 {
        return Err(Failure::invalid(
            "`vesicle sweep plot` needs a sweep with two axes",
        ));
    }
    let primary = serde_json::from_value::<Analysis>(manifest["sweep"]["analysis"].clone())
        .map(|a| a.primary_column())
        .unwrap_or("status");
    let column = color.unwrap_or(primary).to_string();
    let mut groups: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for r in &rows {
        let label = if r["status"] == "failed" {
            "failed".to_string()
        } else {
            match r.get(&column) {
                Some(serde_json::Value::String(s)) if !s.is_empty() => s.clone(),
                Some(serde_json::Value::Null) | None => r
                    .get("outcome")
                    .and_then(|o| o.as_str())
                    .unwrap_or("none")
                    .to_string(),
                Some(v) => v.to_string(),
            }
        };
        let g = groups.entry(label).or_default();
        g.0.push(r[&axes[0]].as_f64().unwrap_or(f64::NAN));
        g.1.push(r[&axes[1]].as_f64().unwrap_or(f64::NAN));
    }
    if !rows.iter().any(|r| r.contains_key(&column)) {
        return Err(Failure::invalid(format!(
            "no column `{column}` in the dataset"
        )));
    }
    let range = |field: &str| {
        let v: Vec<f64> = rows.iter().filter_map(|r| r[field].as_f64()).collect();
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let (x0, x1) = range(&axes[0]);
    let (y0, y1) = range(&axes[1]);
    // A log axis where the values are positive and span more than a decade.
    let log_x = x0 > 0.0 && x1 / x0 > 10.0;
    let log_y = y0 > 0.0 && y1 / y0 > 10.0;
    // Room above the data for the legend (drawn in the upper right), so it covers none.
    let room = 0.12 * groups.len() as f64 + 0.1;
    let y_top = if log_y {
        y1 * (y1 / y0).powf(room)
    } else {
        y1 + (y1 - y0) * room
    };
    let name = manifest["sweep"]["name"]
        .as_str()
        .unwrap_or("sweep")
        .to_string();
    let mut panel = Panel::new(
        format!("{name}: {column} ({} points)", rows.len()),
        axes[0].clone(),
        axes[1].clone(),
    );
    let x_pad = if log_x { 1.0 } else { 0.02 * (x1 - x0) };
    panel = if log_x {
        panel.x_range(x0 / 1.05, x1 * 1.05)
    } else {
        panel.x_range(x0 - x_pad, x1 + x_pad)
    };
    panel = panel.y_range(
        if log_y {
            y0 / 1.05
        } else {
            y0 - 0.02 * (y1 - y0)
        },
        y_top,
    );
    panel.log_x = log_x;
    panel.log_y = log_y;
    for (i, (label, (x, y))) in groups.into_iter().enumerate() {
        panel = panel.with(Series::points(label, x, y).color(i));
    }
    let out = out.map(PathBuf::from).unwrap_or_else(|| dir.join("_plot"));
    // Every file the figure writes is `out/NAME.ext`, directly in `out` (the name was checked
    // with the manifest; this guards the paths themselves).
    for ext in ["png", "svg", "json"] {
        let file = out.join(format!("{name}.{ext}"));
        if file.parent() != Some(out.as_path()) || check_name(&format!("{name}.{ext}")).is_err() {
            return Err(Failure::invalid(format!(
                "refusing to write {}: outside {}",
                file.display(),
                out.display()
            )));
        }
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| Failure::invalid(format!("cannot create {}: {e}", out.display())))?;
    let caption = format!(
        "sweep {} ({}), coloured by {column}",
        name,
        manifest["spec_hash"].as_str().unwrap_or("")
    );
    let files = Figure::new(name, caption, 1)
        .with(panel)
        .write(&out)
        .map_err(|e| Failure {
            code: 1,
            message: e.to_string(),
        })?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}
