//! A validated [`Scene`] is immutable: changes go through `with_times` / `with_output`,
//! which check what they change by the schema's own rules and leave the original as it was.

use approx::assert_abs_diff_eq;
use vesicle_ks::error::SceneError;
use vesicle_ks::scene::{OutputMode, Scene, SceneFile};

fn scene(method: &str) -> Scene {
    let integrator = if method == "rk4" {
        r#"{"method": "rk4", "dt": 0.01}"#.to_string()
    } else {
        format!(r#"{{"method": "{method}", "rtol": 1e-8, "atol": 1e-10}}"#)
    };
    let text = format!(
        r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"}},
            "flow": {{"amplitude": 1.0, "frequency": 0.1}},
            "initial": {{"alpha": 0.3, "theta": 0.2}},
            "time": {{"end": 10.0, "samples": 11}},
            "integrator": {integrator}}}"#
    );
    Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap()
}

/// The field an invalid-setting error names.
fn field(e: SceneError) -> String {
    match e {
        SceneError::Invalid { field, .. } => field,
        other => panic!("not an invalid-field error: {other}"),
    }
}

#[test]
fn with_times_samples_exactly_there_and_keeps_the_spec() {
    let s = scene("dop853");
    let times = vec![0.0, 0.5, 3.0, 7.25];
    let t = s.with_times(times.clone()).unwrap();
    assert_eq!(t.times(), times.as_slice());
    assert_eq!(
        t.spec(),
        s.spec(),
        "the spec (and so the scene hash) is kept"
    );
    assert_eq!(s.times().len(), 11, "the original scene is unchanged");
    let traj = t.run().unwrap();
    assert_eq!(traj.samples.t(), times);
    // Both runs land on t = 3 but with different stop lists, so different steps: each has
    // a global error below (number of steps) x rtol |y|, with |y| <= 1 and well under 100
    // steps of DOP853 at rtol 1e-8 over 10 time units, so they agree to 1e-6.
    let full = s.run().unwrap();
    assert_abs_diff_eq!(
        traj.samples.theta()[2],
        full.samples.theta()[3],
        epsilon = 1e-6
    );
}

#[test]
fn with_times_rejects_what_the_time_block_rejects() {
    let s = scene("rk4");
    assert_eq!(field(s.with_times(vec![]).unwrap_err()), "time.samples");
    assert_eq!(
        field(s.with_times(vec![0.0, 2.0, 1.0]).unwrap_err()),
        "times[2]"
    );
    assert_eq!(
        field(s.with_times(vec![0.0, 2.0, 2.0]).unwrap_err()),
        "times[2]"
    );
    assert_eq!(
        field(s.with_times(vec![-1.0, 2.0]).unwrap_err()),
        "times[0]"
    );
    assert_eq!(
        field(s.with_times(vec![0.0, f64::NAN]).unwrap_err()),
        "times[1]"
    );
    // the last time is an end time: 0 < end <= 1e7
    assert_eq!(field(s.with_times(vec![0.0]).unwrap_err()), "time.end");
    assert_eq!(field(s.with_times(vec![0.0, 2e7]).unwrap_err()), "time.end");
}

#[test]
fn with_output_needs_a_dense_solution() {
    let s = scene("bdf");
    assert_eq!(
        field(s.with_output(OutputMode::Dense).unwrap_err()),
        "integrator.method"
    );
    assert_eq!(
        s.with_output(OutputMode::Exact).unwrap().output(),
        OutputMode::Exact
    );
    let d = scene("dop853").with_output(OutputMode::Dense).unwrap();
    assert_eq!(d.output(), OutputMode::Dense);
    assert_eq!(d.run().unwrap().samples.t().len(), 11);
}
