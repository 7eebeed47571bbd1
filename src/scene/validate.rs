//! Field-by-field validation of a [`SceneFile`]: every rule names the field, the value and
//! the allowed range.

use super::{SceneFile, Shape, ShapeKind, ShapeSource, VesicleSpec, MAX_END_TIME, MAX_SAMPLES};
use crate::error::SceneError;
use crate::integrate::diffsol::{Diffsol, Scheme};
use crate::integrate::rk4::Rk4;
use crate::integrate::{Explicit, Method, Pair, DEFAULT_MAX_STEPS, METHODS};
use crate::model::geometry::{MAX_REDUCED_VOLUME, MIN_REDUCED_VOLUME};
use crate::model::{EllipsoidFamily, PaperFitV09};

fn finite_in(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<(), SceneError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(SceneError::invalid(field, v, allowed))
    }
}

/// Selects the shape functions of the `vesicle` block (`shape_functions`, `reduced_volume`).
pub(super) fn shape_functions(v: &VesicleSpec) -> Result<Shape, SceneError> {
    let range = format!("{MIN_REDUCED_VOLUME} <= reduced_volume <= {MAX_REDUCED_VOLUME}");
    if !v.reduced_volume.is_finite() {
        return Err(SceneError::invalid(
            "vesicle.reduced_volume",
            v.reduced_volume,
            range,
        ));
    }
    let source = v
        .shape_functions
        // the paper's fits have no membrane-viscosity factor f3: with eta_mb > 0 the default
        // is the computed family, which has one
        .unwrap_or(if v.reduced_volume == PaperFitV09::REDUCED_VOLUME && v.eta_mb == 0.0 {
            ShapeSource::PaperFit
        } else {
            ShapeSource::Ellipsoid
        });
    match source {
        ShapeSource::PaperFit if v.reduced_volume != PaperFitV09::REDUCED_VOLUME => Err(SceneError::invalid(
            "vesicle.reduced_volume",
            v.reduced_volume,
            "0.9 with shape_functions = paper-fit (the paper's fits describe V* = 0.9 only; use \"ellipsoid\")",
        )),
        ShapeSource::PaperFit => Ok(Shape::Fit(PaperFitV09)),
        ShapeSource::Ellipsoid => EllipsoidFamily::cached(v.reduced_volume)
            .map(Shape::Ellipsoid)
            .map_err(|e| SceneError::invalid("vesicle.reduced_volume", v.reduced_volume, format!("{range} ({e})"))),
    }
}

/// Checks every physical field of the scene, given the selected shape family's
/// `alpha_max` and rest shape.
pub(super) fn validate(s: &SceneFile, alpha_max: f64, alpha_rest: f64) -> Result<(), SceneError> {
    let v = &s.vesicle;
    if !(v.eta_in.is_finite() && v.eta_in > 0.0 && v.eta_in <= 1e6) {
        return Err(SceneError::invalid(
            "vesicle.eta_in",
            v.eta_in,
            "0 < eta_in <= 1e6",
        ));
    }
    finite_in(
        "vesicle.eta_mb",
        v.eta_mb,
        0.0,
        1e6,
        "0 <= eta_mb <= 1e6",
    )?;
    if v.eta_mb != 0.0 && v.shape_functions == Some(ShapeSource::PaperFit) {
        return Err(SceneError::invalid(
            "vesicle.eta_mb",
            v.eta_mb,
            "0 with shape_functions = paper-fit (the paper's fits have no membrane-viscosity factor f3; use \"ellipsoid\")",
        ));
    }
    let f = &s.flow;
    finite_in("flow.mean", f.mean, -1e6, 1e6, "finite, |mean| <= 1e6")?;
    finite_in(
        "flow.amplitude",
        f.amplitude,
        0.0,
        1e6,
        "0 <= amplitude <= 1e6",
    )?;
    finite_in(
        "flow.frequency",
        f.frequency,
        0.0,
        1e6,
        "0 <= frequency <= 1e6 (0: steady)",
    )?;
    finite_in(
        "initial.theta",
        s.initial.theta,
        -1e6,
        1e6,
        "finite radians, |theta| <= 1e6",
    )?;
    match (v.shape, s.initial.alpha) {
        (ShapeKind::Deformable, None) => {
            return Err(SceneError::invalid(
                "initial.alpha",
                "missing",
                format!("0 < alpha < alpha_max = {alpha_max} (required by shape = deformable)"),
            ))
        }
        (ShapeKind::Deformable, Some(a)) if !(a.is_finite() && a > 0.0 && a < alpha_max) => {
            return Err(SceneError::invalid(
                "initial.alpha",
                a,
                format!("0 < alpha < alpha_max = {alpha_max}"),
            ))
        }
        (ShapeKind::Rigid | ShapeKind::Jeffery, Some(a)) => {
            return Err(SceneError::invalid(
                "initial.alpha",
                a,
                format!(
                    "absent: shape = {:?} fixes alpha at the rest shape alpha_0 = {:.5}",
                    v.shape, alpha_rest
                )
                .to_lowercase(),
            ))
        }
        _ => {}
    }
    let t = &s.time;
    if !(t.end.is_finite() && t.end > 0.0 && t.end <= MAX_END_TIME) {
        return Err(SceneError::invalid(
            "time.end",
            t.end,
            format!("0 < end <= {MAX_END_TIME:e}"),
        ));
    }
    if t.samples == 0 || t.samples > MAX_SAMPLES {
        return Err(SceneError::invalid(
            "time.samples",
            t.samples,
            format!("1 <= samples <= {MAX_SAMPLES}"),
        ));
    }
    if f.frequency > 0.0 && f.amplitude > 0.0 && t.end * f.frequency > MAX_SAMPLES as f64 {
        return Err(SceneError::invalid(
            "time.end",
            t.end,
            format!("at most {MAX_SAMPLES} shear periods (end * frequency <= {MAX_SAMPLES})"),
        ));
    }
    if let Some(noise) = &s.noise {
        super::noise::validate(s, noise)?;
    }
    Ok(())
}

/// Builds the integrator of an `integrator` block.
pub(super) fn method(spec: &super::IntegratorSpec) -> Result<Method, SceneError> {
    let names: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
    let info = METHODS
        .iter()
        .find(|m| m.name == spec.method)
        .ok_or_else(|| {
            SceneError::invalid(
                "integrator.method",
                format!("{:?}", spec.method),
                format!("one of {}", names.join(", ")),
            )
        })?;
    let forbid = |field: &str, present: bool| -> Result<(), SceneError> {
        if present && !info.fields.contains(&field) {
            Err(SceneError::invalid(
                format!("integrator.{field}"),
                "given",
                format!(
                    "absent for method {} (it reads {})",
                    info.name,
                    info.fields.join(", ")
                ),
            ))
        } else {
            Ok(())
        }
    };
    forbid("dt", spec.dt.is_some())?;
    forbid("rtol", spec.rtol.is_some())?;
    forbid("atol", spec.atol.is_some())?;
    let max_steps = spec.max_steps.unwrap_or(DEFAULT_MAX_STEPS);
    if max_steps == 0 {
        return Err(SceneError::invalid(
            "integrator.max_steps",
            0,
            "max_steps >= 1",
        ));
    }
    if info.adaptive {
        let rtol = spec.rtol.ok_or_else(|| {
            SceneError::invalid("integrator.rtol", "missing", "1e-14 <= rtol <= 0.1")
        })?;
        finite_in("integrator.rtol", rtol, 1e-14, 0.1, "1e-14 <= rtol <= 0.1")?;
        let atol = spec.atol.ok_or_else(|| {
            SceneError::invalid("integrator.atol", "missing", "1e-16 <= atol <= 0.1")
        })?;
        finite_in("integrator.atol", atol, 1e-16, 0.1, "1e-16 <= atol <= 0.1")?;
        if let Some(pair) = Pair::from_name(info.name) {
            return Ok(Method::Explicit(Explicit {
                pair,
                rtol,
                atol,
                max_steps,
                controller: Default::default(),
            }));
        }
        let scheme = Scheme::from_name(info.name)
            .expect("every other adaptive registry entry is a diffsol scheme");
        Ok(Method::Adaptive(Diffsol {
            scheme,
            rtol,
            atol,
            max_steps,
        }))
    } else {
        let dt = spec
            .dt
            .ok_or_else(|| SceneError::invalid("integrator.dt", "missing", "0 < dt <= 1"))?;
        if !(dt.is_finite() && dt > 0.0 && dt <= 1.0) {
            return Err(SceneError::invalid("integrator.dt", dt, "0 < dt <= 1"));
        }
        Ok(Method::Rk4(Rk4 { dt, max_steps }))
    }
}
