//! Rotation number rho (pi-rotations of theta per shear period) over f/gamma_m at the Sec. VI
//! parameters eta_in = 8, gamma_m = 10, gamma_0 = 5, after 1000 transient periods over 2000:
//! the evidence for the locking plateaus of Fig. 10's claims (rho = -1/2 exactly for
//! 0.15310 <= f/gamma_m <= 0.15320, rho = -1 for 0.07615 <= f/gamma_m <= 0.07705 on 1e-4 and
//! 5e-5 grids; off a plateau a run of M periods resolves rho to ~1/M).
//!
//!     cargo run --release --example rotation_sweep -- LO HI N     # N points in [LO, HI]
use rayon::prelude::*;
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::mean_shear::rotation_number;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::model::{Deformable, PaperFitV09, ShearProtocol, Viscosities};
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let [lo, hi, n] = args[..] else {
        eprintln!("usage: rotation_sweep LO HI N (f/gamma_m from LO to HI at N points)");
        std::process::exit(2);
    };
    let n = (n as usize).max(2);
    let method = default_method();
    let rows: Vec<(f64, f64)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let r = lo + (hi - lo) * i as f64 / (n - 1) as f64;
            let f = 10.0 * r;
            let m = Deformable::new(
                PaperFitV09,
                Viscosities {
                    eta_in: 8.0,
                    eta_mb: 0.0,
                },
                ShearProtocol {
                    mean: 10.0,
                    amplitude: 5.0,
                    frequency: f,
                },
            );
            let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
            (
                r,
                rotation_number(&map, [0.3, 0.0], 1000, 2000).unwrap_or(f64::NAN),
            )
        })
        .collect();
    for (r, rho) in rows {
        println!("{r:.5} {rho:.6}");
    }
}
