//! Computes (or confirms) the cached truth of every benchmark scene in `bench/truth/`, the
//! reference of `vesicle bench work-precision`:
//! `cargo run --release -p vesicle-harness --example bench_truth`.
use vesicle_harness::bench;
use vesicle_ks::scene::{Scene, SceneFile};

fn main() -> Result<(), String> {
    let cache = vesicle_harness::repo_root().join("bench").join("truth");
    for file in bench::scene_files(false)? {
        let name = file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene")
            .to_string();
        let spec = SceneFile::read(&file).map_err(|e| e.to_string())?;
        let scene = Scene::new(spec).map_err(|e| e.to_string())?;
        let scene = scene
            .with_times(bench::error_times(&scene))
            .map_err(|e| e.to_string())?;
        let start = std::time::Instant::now();
        let r = bench::truth_reference(&scene, &name, &cache)?;
        println!(
            "{name}: floor {:.2e}, {:.1} s",
            r.agreement,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
