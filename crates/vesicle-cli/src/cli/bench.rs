//! `vesicle bench work-precision`: ours and the peers side by side in one run (needs the
//! `reference` feature and `bash ci/setup-bench.sh`). Writes JSON, a markdown table and a
//! log-log plot into `--out` (default `bench/results`).

use super::Failure;
use std::path::PathBuf;
use vesicle_harness::bench::{self, overhead, Row};
use vesicle_ks::integrate::{Explicit, Ladder, Method, Pair};
use vesicle_ks::scene::{Scene, SceneFile};

/// Options of the work-precision run.
pub struct Options {
    /// One scene, three tolerances, for CI (checks the ratios are computed; asserts no time).
    pub quick: bool,
    /// Output directory.
    pub out: PathBuf,
}

/// Runs the benchmark.
pub fn work_precision(opts: Options) -> Result<(), Failure> {
    use vesicle_harness::reference::peers;
    let ref_err = |e: vesicle_harness::reference::ReferenceError| Failure::io(e.to_string());
    let ladder = if opts.quick {
        Ladder::BENCH_QUICK
    } else {
        Ladder::BENCH
    };
    let rtols = ladder.rtols;
    // Per-configuration limits, the same code path in both modes. The full run has 4
    // scenes x 11 peers x 11 tolerances: 5 repeats of SciPy's and SUNDIALS' slowest
    // configurations (up to ~15 s each) would not fit the ~40 min it may take, so each
    // configuration's repeats stop after `repeats_s`.
    let budget = if opts.quick {
        bench::Budget {
            limit_s: 10.0,
            repeats_s: 1.0,
        }
    } else {
        bench::Budget {
            limit_s: 30.0,
            repeats_s: 2.0,
        }
    };
    let repeats = bench::MIN_REPEATS;
    let limit = budget.limit_s;
    let load_before = bench::load_average();
    let mut rows: Vec<Row> = Vec::new();
    let mut names = Vec::new();
    let mut overheads = Vec::new();
    let mut floors: Vec<(String, f64)> = Vec::new();
    let files = bench::scene_files(opts.quick).map_err(Failure::io)?;
    let ours = bench::our_methods(&ladder);
    let peer_names = peers::peer_names().map_err(ref_err)?;
    let pb = vesicle_harness::progress::bar(
        (files.len() * (ours.len() + peer_names.len() * rtols.len())) as u64,
        "work-precision",
    );
    for file in &files {
        let spec = SceneFile::read(file)?;
        let name = file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene")
            .to_string();
        let scene = Scene::new(spec.clone())?;
        // The error is measured at the samples and the stroboscopic points t = n/f.
        let scene = scene.with_times(bench::error_times(&scene))?;
        // the truth of the scene (cached in bench/truth), so that no peer is its own reference
        let reference = bench::truth_reference(
            &scene,
            &name,
            &vesicle_harness::repo_root().join("bench").join("truth"),
        )
        .map_err(Failure::io)?;
        floors.push((name.clone(), reference.agreement));
        for m in &ours {
            let row = bench::our_row(&scene, &name, &reference, m, budget);
            if overhead::reported(m) {
                overheads.extend(overhead::OverheadRow::of(&scene, &row, m));
            }
            rows.push(row);
            pb.inc(1);
        }
        for peer in &peer_names {
            // Tolerances go loosest first, so once one exceeded the limit every tighter one
            // would too: those are rows saying so, not runs (the limit is checked after the
            // warm-up, which cannot be interrupted).
            let mut over: Option<f64> = None;
            for &r in rtols {
                let row = match over {
                    Some(looser) => bench::skipped_row(&name, peer, r, looser, budget),
                    None => peers::peer_row(&spec, &name, peer, r, &reference, repeats, budget),
                };
                if over.is_none() && row.timed_out {
                    over = Some(r);
                }
                rows.push(row);
                pb.inc(1);
            }
        }
        names.push(name);
    }
    pb.finish_and_clear();

    // Batch: 1000 initial angles of the TT scene at rtol 1e-8.
    let n = if opts.quick { 200 } else { 1000 };
    let batch = batch_report(
        n,
        &["diffrax-Tsit5", "diffrax-Dopri8", "numbalsoda-DOP853"],
        false,
    )?;

    let load_after = bench::load_average();
    let versions = peers::versions().map_err(ref_err)?;
    let machine = machine();
    let doc = serde_json::json!({
        "schema_version": super::SCHEMA_VERSION,
        "quick": opts.quick,
        "machine": machine,
        "load_average_before": load_before,
        "load_average_after": load_after,
        "versions": versions,
        "error_measure": "max over the 200 evenly spaced samples and the stroboscopic points t = n/f of |alpha - ref| and |theta - ref|; reference: the extended-precision truth of each scene (vesicle-truth, Gragg-Bulirsch-Stoer at 128 and 192 bits, self-checked; bench/truth), rounded to f64: the floor line of the plot is its self-check plus that rounding",
        "timing": "at least 5 timed runs after one warm-up: minimum, median, maximum; ratios of medians, a tie when the min-max bands overlap; JIT compile time separate",
        "rows": rows,
        "overhead": overheads,
        "batch": batch,
    });
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| Failure::io(format!("{}: {e}", opts.out.display())))?;
    let stem = if opts.quick {
        "work-precision-quick"
    } else {
        "work-precision"
    };
    super::output::write_file(
        &opts.out.join(format!("{stem}.json")),
        (serde_json::to_string_pretty(&doc).expect("json") + "\n").as_bytes(),
    )?;
    let mut md = format!("# Work-precision benchmark{}\n\nMachine: {}\n\nLoad average (1, 5, 15 min) before the run: {load_before}; after: {load_after}.\n\nError: max of |alpha - ref|, |theta - ref| over the 200 evenly spaced samples and the stroboscopic points t = n/f (reference: the extended-precision truth of each scene, `bench/truth`: Gragg-Bulirsch-Stoer at 128 and 192 bits, self-checked, rounded to f64; no library is measured against itself; the plots' dashed grey line is the truth's error plus that rounding). Time: median of {min} timed runs after a warm-up, with the min-max band (ours: {min} to 25 runs within {rep} s); a peer's repeats stop once they have taken {rep} s, so its slowest configurations have fewer than {min} (the repeats column says how many; this cap keeps the full run within ~40 min). `time / ours` > 1 means ours is faster, and a ratio is a tie when the two bands overlap. A configuration whose warm-up run exceeds {limit} s is a row saying so (not repeated), and the run goes on.\n", if opts.quick { " (quick)" } else { "" }, machine["description"].as_str().unwrap_or("?"), min = bench::MIN_REPEATS, rep = budget.repeats_s);
    md += &bench::summary(&rows, &names);
    // The time-budget table's limit: one RHS on the stage states of the TT scene's dop853
    // rtol 1e-9 run (a rung of both ladders), measured once for its overhead row above.
    match overheads
        .iter()
        .find(|o| o.scene == "tt" && o.solver == "dop853" && o.rtol == Some(1e-9))
    {
        Some(o) => md += &bench::time_budget(&rows, "tt", 1e-9, o.cost.chained),
        None => md += "\n## Where the time goes: tt at error 1e-9\n\nNot computed: the TT scene's dop853 rtol 1e-9 run, whose stage states give the RHS cost, failed or was not timed.\n",
    }
    md += "\n## Overhead of our explicit methods and diffsol's tsit45 (minimum wall time / (RHS evaluations x one RHS on the run's own stage states))\n\n";
    md += &overhead::table(&overheads);
    md += "\n";
    md += &batch.markdown().replacen("# ", "## ", 1);
    super::output::write_file(&opts.out.join(format!("{stem}.md")), md.as_bytes())?;
    let mut fig = bench::plot_with_floor(&rows, &names, &floors);
    // The figure writes NAME.json with its plot data: keep it apart from the results JSON.
    fig.name = format!("{stem}-plot");
    super::figures::write_figure(&fig, &opts.out)?;
    let mut fig = bench::plot_solvers(&rows, &names);
    fig.name = format!("{stem}-solvers");
    super::figures::write_figure(&fig, &opts.out)?;
    // Quick mode checks that the ratios were computed for every library that ran.
    if opts.quick && !md.contains("| vesicle-ks |") {
        return Err(Failure::io(
            "quick benchmark computed no row for vesicle-ks".to_string(),
        ));
    }
    super::output::write_stdout(&md)
}

/// The batch case ([`bench::batch::run`]) on the TT bench scene at dop853 rtol 1e-8 with
/// `peers` (names of `reference/python/peers.py`) through the Python bridge.
/// With `search`, also the attractor search of Fig. 4's kind: the SW bench scene
/// (gamma_0 = 10, eta_in = 6) at f = 0.1, from 24 initial angles.
pub fn batch_report(
    n: usize,
    peers: &[&str],
    search: bool,
) -> Result<bench::batch::BatchReport, Failure> {
    use vesicle_harness::reference::peers as bridge;
    let tt = bench::scene_files(true)
        .map_err(Failure::io)?
        .pop()
        .ok_or_else(|| Failure::io("bench/scenes/tt.json missing"))?;
    let tt_spec = SceneFile::read(&tt)?;
    let tt_scene = Scene::new(tt_spec.clone())?;
    let method = Method::Explicit(Explicit::new(Pair::Dop853, 1e-8, 1e-10));
    let calls: Vec<(&str, Box<bench::batch::Peer<'_>>)> = peers
        .iter()
        .map(|&peer| {
            let spec = &tt_spec;
            let call: Box<bench::batch::Peer<'_>> = Box::new(move |thetas: &[f64]| {
                bridge::peer_batch(spec, peer, 1e-8, thetas, spec.time.end)
                    .map(|(wall, _, th)| (wall, th))
                    .map_err(|e| e.to_string())
            });
            (peer, call)
        })
        .collect();
    let refs: Vec<(&str, &bench::batch::Peer<'_>)> =
        calls.iter().map(|(n, c)| (*n, c.as_ref())).collect();
    let mut searches = Vec::new();
    if search {
        let sw = bench::scene_files(false)
            .map_err(Failure::io)?
            .into_iter()
            .find(|p| p.ends_with("sw.json"))
            .ok_or_else(|| Failure::io("bench/scenes/sw.json missing"))?;
        let mut spec = SceneFile::read(&sw)?;
        spec.flow.frequency = 0.1;
        searches.push(("sw at f = 0.1", Scene::new(spec)?, 24));
    }
    let searches: Vec<(&str, &Scene, usize)> =
        searches.iter().map(|(n, s, k)| (*n, s, *k)).collect();
    bench::batch::run(&tt_scene, n, &method, &refs, &searches).map_err(Failure::io)
}

fn machine() -> serde_json::Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    serde_json::json!({"cpu": cpu, "cores": cores, "description": format!("{cpu}, {cores} cores (shared, noisy: ratios under ~1.5x are ties)")})
}
