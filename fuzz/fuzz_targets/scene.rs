//! Fuzz target: any bytes as a scene file. Parsing and validation never panic; an accepted
//! scene has a finite work estimate or an infinite one (refused), never NaN; when the
//! estimate is small (at most 2e4 steps, so one input stays fast) the scene runs to a finite
//! trajectory or fails with a message.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vesicle_ks::scene::{work, Scene, SceneFile};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = SceneFile::parse(text, "fuzz") else {
        return;
    };
    let Ok(scene) = Scene::new(spec) else {
        return;
    };
    let estimate = work::scene_run(&scene);
    assert!(!estimate.is_nan(), "NaN work estimate for {text}");
    if estimate > 2e4 {
        return;
    }
    match scene.run() {
        Ok(traj) => {
            for (t, alpha, theta) in traj.samples.iter() {
                assert!(
                    [t, alpha, theta].iter().all(|x| x.is_finite()),
                    "non-finite output for {text}"
                );
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
