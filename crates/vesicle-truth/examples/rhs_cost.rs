//! Cost of one right-hand-side evaluation and of its functions at 128 bits, on varying inputs.
use vesicle_truth::{with_precision, Big, Kind, Model, Real, Shear};
fn main() {
    with_precision(128, || {
        let m = Model {
            kind: Kind::Deformable,
            eta_in: 1.0,
            eta_mb: 0.0,
            reduced_volume: 0.9,
            shear: Shear {
                mean: 0.0,
                amplitude: 1.0,
                frequency: 1.0,
            },
            alpha_rest: None,
        };
        let p = m.prepare::<Big>();
        let n = 3000;
        let ys: Vec<Vec<Big>> = (0..n)
            .map(|i| {
                vec![
                    Big::of(0.3 + 1e-5 * (i as f64).sin()) + Big::of(1e-3) / Big::of(7.0),
                    Big::of(0.2 + 0.1 * (i as f64).cos()) / Big::of(3.0),
                ]
            })
            .collect();
        let ts: Vec<Big> = (0..n)
            .map(|i| Big::of(i as f64 * 0.3) / Big::of(7.0))
            .collect();
        let mut dy = vec![Big::of(0.0), Big::of(0.0)];
        let t0 = std::time::Instant::now();
        for i in 0..n {
            p.rhs(&ts[i], &ys[i], &mut dy).unwrap();
        }
        println!(
            "rhs (varying): {:.2} us",
            t0.elapsed().as_secs_f64() * 1e6 / n as f64
        );
        for (name, f) in [
            ("sin", (|x: &Big| x.sin()) as fn(&Big) -> Big),
            ("cos", |x| x.cos()),
            ("exp", |x| x.exp()),
            ("sqrt", |x| x.sqrt()),
        ] {
            let t0 = std::time::Instant::now();
            for i in 0..n {
                let _ = f(&ys[i][1]);
            }
            println!(
                "{name} (varying, full mantissa): {:.2} us",
                t0.elapsed().as_secs_f64() * 1e6 / n as f64
            );
        }
    });
}
