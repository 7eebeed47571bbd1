//! Fig. 4: domains of attraction. For each frequency of a log grid, the initial angles
//! theta_int (alpha_int = 0.325 at t = 0) are assigned to the attractor they reach; a point
//! is drawn at (theta_int/pi, f) in the colour of the attractor's class (a second attractor of
//! the same class in the same row in a colour of its own).

use super::{model, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{
    find_attractors, initial_angles, AttractorOptions, CycleClass,
};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::response::log_frequencies;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_plot::{Figure, Panel, Series};

const CLASSES: [(CycleClass, &str); 4] = [
    (CycleClass::TtBased, "TT-based"),
    (CycleClass::TbBased, "TB-based"),
    (CycleClass::SwBased, "SW-based"),
    (CycleClass::AroundMinusHalfPi, "around θ = −π/2"),
];

pub(super) fn fig4(name: &str, sets: &[(f64, f64)], tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let freqs = log_frequencies(0.01, 0.5, 15);
    let thetas = initial_angles(32);
    let method = default_method();
    let mut fig = Figure::new(
        format!("fig{name}"),
        format!("Fig. {name}: domains of the limit cycles over (theta_int, f), alpha_int = 0.325"),
        sets.len().min(3),
    );
    let mut claims = Vec::new();
    for &(g0, eta) in sets {
        // slots: the first attractor of each class, unconverged/failed, then a second (or
        // later) attractor of each class in the same row, so coexisting cycles of one class
        // show as separate domains
        let mut pts: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 2 * CLASSES.len() + 1];
        let mut second_at: Vec<(f64, bool)> = Vec::new();
        for &f in &freqs {
            let m = model(eta, 0.0, g0, f);
            let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
            let init: Vec<(f64, [f64; 2])> = thetas.iter().map(|&x| (x, [0.325, x * PI])).collect();
            let mut opts = AttractorOptions::default();
            opts.convergence.max_periods = 1500;
            let t = find_attractors(&map, &m.shear, &init, &opts, tick);
            second_at.push((f, t.attractors.len() >= 2));
            for (x, id) in &t.assignment {
                let slot = if *id >= 0 {
                    let id = *id as usize;
                    let c = t.attractors[id].class;
                    let later = t.attractors[..id].iter().any(|a| a.class == c);
                    CLASSES
                        .iter()
                        .position(|(k, _)| *k == c)
                        .map_or(
                            CLASSES.len(),
                            |i| if later { CLASSES.len() + 1 + i } else { i },
                        )
                } else {
                    CLASSES.len()
                };
                pts[slot].push((*x, f));
            }
        }
        let mut panel = Panel::new(format!("(γ̇_0*, η_in*) = ({g0}, {eta})"), "θ_int/π", "f_γ*")
            .x_range(-0.5, 0.5);
        panel.log_y = true;
        // colours: blue, red, green, orange for the classes, purple for unconverged, and
        // cyan, pink, brown, cyan for a second TT-, TB-, SW-based or around -pi/2 cycle
        const COLOURS: [usize; 9] = [0, 1, 2, 3, 4, 7, 6, 5, 7];
        for (k, p) in pts.iter().enumerate() {
            if p.is_empty() {
                continue;
            }
            let label = match k {
                k if k < CLASSES.len() => CLASSES[k].1.to_string(),
                k if k == CLASSES.len() => "unconverged / failed".to_string(),
                k => format!("{} (2nd cycle)", CLASSES[k - CLASSES.len() - 1].1),
            };
            panel = panel.with(
                Series::points(
                    label,
                    p.iter().map(|q| q.0).collect(),
                    p.iter().map(|q| q.1).collect(),
                )
                .color(COLOURS[k]),
            );
        }
        fig = fig.with(panel);
        if (g0, eta) == (1.0, 1.0) {
            let lowest_two = second_at.iter().find(|s| s.1).map(|s| s.0);
            let highest_one = second_at
                .iter()
                .filter(|s| !s.1)
                .map(|s| s.0)
                .fold(f64::NAN, f64::max);
            claims.push(Claim::new(
                "Sec. IV: two domains merge at f = 0.11",
                "0.11",
                format!(
                    "one domain at f <= {highest_one:.4}, two from f = {:.4} (grid)",
                    lowest_two.unwrap_or(f64::NAN)
                ),
                "gamma_0 = 1, eta = 1, alpha_int = 0.325, 32 angles",
                highest_one < 0.11 && lowest_two.is_some_and(|f| f > 0.11),
                "basins on a 15-point log grid in f; the fold itself is located in Fig. 3b",
            ));
        }
    }
    (fig, claims)
}
