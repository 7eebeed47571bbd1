//! Times the truth of a deformable scene: `cargo run --release -p vesicle-truth --example scene_timing -- END SAMPLES AMP FREQ ETA MEAN ALPHA THETA`
use vesicle_truth::{reference::truth, Kind, Model, Problem, Shear};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (end, samples) = (a[0], a[1] as usize);
    let model = Model {
        kind: Kind::Deformable,
        eta_in: a[4],
        eta_mb: 0.0,
        reduced_volume: 0.9,
        shear: Shear {
            mean: a[5],
            amplitude: a[2],
            frequency: a[3],
        },
        alpha_rest: None,
    };
    let stops = (0..samples)
        .map(|i| end * i as f64 / (samples - 1) as f64)
        .collect();
    let p = Problem {
        model,
        t0: 0.0,
        initial: vec![a[6], a[7]],
        stops,
    };
    let t = std::time::Instant::now();
    match truth(&p) {
        Ok(tr) => println!(
            "self_check {:e} runs {:?} last {:?} wall {:.2}s",
            tr.self_check,
            tr.runs,
            tr.values.last(),
            t.elapsed().as_secs_f64()
        ),
        Err(e) => println!("error {e} after {:.2}s", t.elapsed().as_secs_f64()),
    }
}
