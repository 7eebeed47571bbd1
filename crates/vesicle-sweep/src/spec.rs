//! The sweep spec (JSON): a base scene, the axes, the analysis at each point and the shard
//! size. Schema (README "Parameter sweeps"):
//!
//! ```json
//! {
//!   "name": "fig4a-fine",
//!   "base": "../scenes/tt-oscillation-f0.1.json",
//!   "axes": [
//!     {"field": "flow.frequency", "range": {"start": 0.01, "stop": 1.0, "num": 200, "scale": "log"}},
//!     {"field": "initial.theta", "values": [0.0, 0.5, 1.0]}
//!   ],
//!   "analysis": {"kind": "attractor", "periods": 4000},
//!   "shard_size": 128
//! }
//! ```
//!
//! `base` is a scene object (inline) or a path to a scene file, relative to the spec file.
//! Each axis sets one numeric scene field by its dotted path (any field of the scene schema;
//! an integer field takes integral values) to a list of `values` or to a `range` of `num`
//! points from `start` to `stop` inclusive, evenly spaced (`"scale": "linear"`, default) or
//! evenly spaced in the logarithm (`"log"`, both ends > 0). Points are the Cartesian product
//! of the axes, the last axis varying fastest; point `i` belongs to shard `i / shard_size`.
//! The analyses and their options are in [`crate::analysis::Analysis`].

use crate::analysis::Analysis;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;
use vesicle_harness::provenance::sha256_hex;
use vesicle_ks::error::SceneError;
use vesicle_ks::scene::{Scene, SceneFile};

/// Largest number of points a sweep may have.
pub const MAX_POINTS: usize = 10_000_000;

/// The spec as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Optional short name.
    #[serde(default)]
    pub name: Option<String>,
    /// Optional description.
    #[serde(default)]
    pub description: Option<String>,
    /// The base scene: an object, or a path relative to the spec file.
    pub base: Value,
    /// The axes (at least one).
    pub axes: Vec<AxisSpec>,
    /// What to compute at each point.
    pub analysis: Analysis,
    /// Points per shard (the unit of work, of resumption and of a Dask task).
    pub shard_size: usize,
}

/// One axis as written: a field and either `values` or `range`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Dotted path of the scene field, e.g. `flow.frequency`.
    pub field: String,
    /// Explicit values.
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    /// A range.
    #[serde(default)]
    pub range: Option<RangeSpec>,
}

/// `num` points from `start` to `stop` (inclusive).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of points (>= 1; 1 gives `start`).
    pub num: usize,
    /// `linear` (default) or `log`.
    #[serde(default)]
    pub scale: Scale,
}

/// Spacing of a range.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Evenly spaced values.
    #[default]
    Linear,
    /// Evenly spaced logarithms.
    Log,
}

/// One resolved axis: its field and values.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Axis {
    /// Dotted path of the scene field.
    pub field: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

/// A sweep ready to run: the base scene inline, the axes as value lists, and the spec hash
/// that identifies its shards (a shard written under another hash is recomputed).
#[derive(Debug, Clone, Serialize)]
pub struct Sweep {
    /// Optional short name.
    pub name: Option<String>,
    /// The base scene's canonical form.
    pub base: SceneFile,
    /// The axes.
    pub axes: Vec<Axis>,
    /// The analysis.
    pub analysis: Analysis,
    /// Points per shard.
    pub shard_size: usize,
    /// The version of this crate (part of the hash: another version recomputes).
    pub crate_version: String,
}

/// An invalid sweep spec; the message names the field.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError(pub String);

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "invalid sweep spec: {}", self.0)
    }
}

impl std::error::Error for SpecError {}

fn err(message: impl Into<String>) -> SpecError {
    SpecError(message.into())
}

/// Longest allowed `name`, in bytes.
pub const MAX_NAME_BYTES: usize = 200;

/// Checks a sweep's `name`: it names the plot's files (`NAME.png`, ...) inside the output
/// folder, so it must be one plain file name that cannot leave that folder: 1 to
/// [`MAX_NAME_BYTES`] bytes, no `/`, `\` or `:`, no control characters, not starting with `.`
/// (so neither `.` nor `..`, nor a hidden file). The message names the field and what is
/// allowed.
pub fn check_name(name: &str) -> Result<(), String> {
    let allowed = format!(
        "allowed: a plain file name of 1 to {MAX_NAME_BYTES} bytes, without `/`, `\\`, `:` or control characters, not starting with `.`"
    );
    let bad = name.is_empty()
        || name.len() > MAX_NAME_BYTES
        || name.starts_with('.')
        || name
            .chars()
            .any(|c| matches!(c, '/' | '\\' | ':') || c.is_control())
        || Path::new(name).is_absolute()
        || Path::new(name).components().count() != 1;
    if bad {
        return Err(format!("invalid name = {name:?}: {allowed}"));
    }
    Ok(())
}

impl RangeSpec {
    fn values(&self, field: &str) -> Result<Vec<f64>, SpecError> {
        let (a, b, n) = (self.start, self.stop, self.num);
        if !(a.is_finite() && b.is_finite()) {
            return Err(err(format!(
                "axis `{field}`: range start and stop must be finite"
            )));
        }
        if n == 0 || n > MAX_POINTS {
            return Err(err(format!(
                "axis `{field}`: invalid range.num = {n}: allowed 1 <= num <= {MAX_POINTS}"
            )));
        }
        let lerp = |lo: f64, hi: f64, k: usize| {
            if n == 1 {
                lo
            } else if k + 1 == n {
                hi // the end exactly, not lo + (n-1) * step rounded
            } else {
                lo + (hi - lo) * (k as f64 / (n - 1) as f64)
            }
        };
        match self.scale {
            Scale::Linear => Ok((0..n).map(|k| lerp(a, b, k)).collect()),
            Scale::Log => {
                if !(a > 0.0 && b > 0.0) {
                    return Err(err(format!(
                        "axis `{field}`: a log range needs start > 0 and stop > 0 (got {a}, {b})"
                    )));
                }
                let (la, lb) = (a.ln(), b.ln());
                Ok((0..n)
                    .map(|k| match k {
                        0 => a,
                        k if k + 1 == n => b,
                        k => lerp(la, lb, k).exp(),
                    })
                    .collect())
            }
        }
    }
}

impl SweepSpec {
    /// Parses a spec from JSON text (`source_name` in messages).
    pub fn parse(text: &str, source_name: &str) -> Result<Self, SpecError> {
        if let Ok(value) = serde_json::from_str::<Value>(text) {
            check_shape(&value).map_err(|m| err(format!("{source_name}: {m}")))?;
        } // else: the deserializer below names the syntax error
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            err(format!("{source_name}: field `{path}`: {}", e.inner()))
        })
    }

    /// Reads and parses a spec file.
    pub fn read(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Resolves the base scene (a path is relative to `spec_dir`) and the axes, and checks
    /// every point's scene, so a sweep that starts has no invalid point.
    pub fn resolve(&self, spec_dir: &Path) -> Result<Sweep, SpecError> {
        self.resolve_with(spec_dir, true)
    }

    fn resolve_with(&self, spec_dir: &Path, check_points: bool) -> Result<Sweep, SpecError> {
        if let Some(name) = &self.name {
            check_name(name).map_err(|m| err(format!("field `name`: {m}")))?;
        }
        let base = match &self.base {
            Value::String(p) => {
                let path = spec_dir.join(p);
                SceneFile::read(&path).map_err(|e| err(format!("base: {e}")))?
            }
            Value::Object(_) => SceneFile::parse(&self.base.to_string(), "<base>")
                .map_err(|e| err(format!("base: {e}")))?,
            _ => {
                return Err(err(
                    "field `base`: a scene object or the path of a scene file",
                ))
            }
        };
        if self.axes.is_empty() {
            return Err(err("field `axes`: at least one axis"));
        }
        let mut axes = Vec::new();
        for (i, a) in self.axes.iter().enumerate() {
            let values = match (&a.values, &a.range) {
                (Some(v), None) => v.clone(),
                (None, Some(r)) => r.values(&a.field)?,
                _ => {
                    return Err(err(format!(
                        "axes[{i}] (`{}`): exactly one of `values` and `range`",
                        a.field
                    )))
                }
            };
            if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
                return Err(err(format!(
                    "axes[{i}] (`{}`): values must be finite and at least one",
                    a.field
                )));
            }
            if axes.iter().any(|b: &Axis| b.field == a.field) {
                return Err(err(format!("axes[{i}]: field `{}` twice", a.field)));
            }
            axes.push(Axis {
                field: a.field.clone(),
                values,
            });
        }
        let points = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|&n| n <= MAX_POINTS)
            .ok_or_else(|| err(format!("too many points: allowed at most {MAX_POINTS}")))?;
        if !(1..=100_000).contains(&self.shard_size) {
            return Err(err(format!(
                "invalid shard_size = {}: allowed 1 <= shard_size <= 100000",
                self.shard_size
            )));
        }
        self.analysis
            .check()
            .map_err(|m| err(format!("analysis: {m}")))?;
        let sweep = Sweep {
            name: self.name.clone(),
            base,
            axes,
            analysis: self.analysis.clone(),
            shard_size: self.shard_size,
            crate_version: env!("CARGO_PKG_VERSION").into(),
        };
        for i in (0..points).filter(|_| check_points) {
            let scene = sweep
                .scene(i)
                .map_err(|e| err(format!("point {i} ({}): {e}", sweep.describe(i))))?;
            sweep.analysis.check_point(&scene).map_err(|e| {
                err(format!(
                    "point {i} ({}): analysis `{}`: {e}",
                    sweep.describe(i),
                    sweep.analysis.kind()
                ))
            })?;
        }
        Ok(sweep)
    }
}

/// What serde's derives do not refuse: a JSON array where an object is expected (a derived
/// struct also reads a sequence, by position: `{"start": 0, "stop": 1, "num": 3}` written as
/// `[0, 1, 3]`), and unknown keys in `analysis` (an internally tagged enum lets them through).
fn check_shape(spec: &Value) -> Result<(), String> {
    let not_array = |what: &str, v: &Value, expected: &str| match v {
        Value::Array(_) => Err(format!(
            "field `{what}`: a JSON object {expected}, not an array"
        )),
        _ => Ok(()),
    };
    let Some(spec) = spec.as_object() else {
        return match spec {
            Value::Array(_) => Err("a sweep spec is a JSON object, not an array".into()),
            _ => Ok(()), // the derive names the type
        };
    };
    if let Some(Value::Array(axes)) = spec.get("axes") {
        for (i, axis) in axes.iter().enumerate() {
            not_array(
                &format!("axes[{i}]"),
                axis,
                r#"{"field": ..., "values": [...]} or {"field": ..., "range": {...}}"#,
            )?;
            if let Some(range) = axis.get("range") {
                not_array(
                    &format!("axes[{i}].range"),
                    range,
                    r#"{"start": ..., "stop": ..., "num": ..., "scale": ...}"#,
                )?;
            }
        }
    }
    if let Some(analysis) = spec.get("analysis") {
        not_array("analysis", analysis, r#"{"kind": ..., options}"#)?;
        let kind = analysis.get("kind").and_then(Value::as_str);
        if let (Some(map), Some(names)) =
            (analysis.as_object(), kind.and_then(Analysis::option_names))
        {
            if let Some(key) = map
                .keys()
                .find(|k| k.as_str() != "kind" && !names.contains(&k.as_str()))
            {
                let allowed = if names.is_empty() {
                    "none".to_string()
                } else {
                    names
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                return Err(format!(
                    "field `analysis.{key}`: unknown option of the analysis `{}`: allowed {allowed}",
                    kind.unwrap_or_default()
                ));
            }
        }
    }
    Ok(())
}

/// Sets the field at dotted `path` of a scene's JSON to `x`. An integral value is written as
/// a JSON integer, which an integer field (`time.samples`, `integrator.max_steps`) needs and a
/// float field reads as the same float.
fn set_field(doc: &mut Value, path: &str, x: f64) -> Result<(), SceneError> {
    let schema = |message: String| SceneError::Schema {
        source_name: "<sweep point>".into(),
        message,
    };
    let value = if x.fract() == 0.0 && x.abs() < 9.0e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    };
    let parts: Vec<&str> = path.split('.').collect();
    let (last, parents) = parts
        .split_last()
        .ok_or_else(|| schema("empty field path".into()))?;
    let mut at = doc;
    for (k, part) in parents.iter().enumerate() {
        at = at
            .as_object_mut()
            .ok_or_else(|| {
                schema(format!(
                    "field `{path}`: `{}` is not an object",
                    parts[..k].join(".")
                ))
            })?
            .entry((*part).to_string())
            .or_insert_with(|| Value::Object(Default::default()));
    }
    at.as_object_mut()
        .ok_or_else(|| {
            schema(format!(
                "field `{path}`: `{}` is not an object",
                parents.join(".")
            ))
        })?
        .insert((*last).to_string(), value);
    Ok(())
}

impl Sweep {
    /// Number of points.
    pub fn points(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Number of shards.
    pub fn shards(&self) -> usize {
        self.points().div_ceil(self.shard_size)
    }

    /// The point indices of shard `k`.
    pub fn shard_points(&self, k: usize) -> std::ops::Range<usize> {
        let lo = k * self.shard_size;
        lo..(lo + self.shard_size).min(self.points())
    }

    /// The axis values of point `i` (last axis fastest).
    pub fn coordinates(&self, i: usize) -> Vec<f64> {
        let mut rest = i;
        let mut out = vec![0.0; self.axes.len()];
        for (j, a) in self.axes.iter().enumerate().rev() {
            out[j] = a.values[rest % a.values.len()];
            rest /= a.values.len();
        }
        out
    }

    /// `field = value, ...` of point `i`, for messages.
    pub fn describe(&self, i: usize) -> String {
        self.axes
            .iter()
            .zip(self.coordinates(i))
            .map(|(a, x)| format!("{} = {x}", a.field))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The validated scene of point `i`: the base with every axis field set.
    pub fn scene(&self, i: usize) -> Result<Scene, SceneError> {
        let mut doc = serde_json::to_value(&self.base).expect("a scene serialises");
        for (a, x) in self.axes.iter().zip(self.coordinates(i)) {
            set_field(&mut doc, &a.field, x)?;
        }
        Scene::new(SceneFile::parse(&doc.to_string(), "<sweep point>")?)
    }

    /// The resolved sweep as canonical JSON (what the hash is of, and what a Dask task gets).
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("a sweep serialises")
    }

    /// SHA-256 of [`Sweep::canonical_json`]: a shard whose metadata carries another hash
    /// belongs to another sweep and is recomputed.
    pub fn hash(&self) -> String {
        sha256_hex(&self.canonical_json())
    }

    /// A resolved sweep from its canonical JSON (as shipped to a Dask worker). Re-resolved, so
    /// its fields are checked again; the points were checked when it was first resolved (a
    /// point whose scene is invalid is a failed row, never a panic).
    pub fn from_canonical(text: &str) -> Result<Sweep, SpecError> {
        let v: Value = serde_json::from_str(text).map_err(|e| err(e.to_string()))?;
        let spec = SweepSpec {
            name: v.get("name").and_then(|n| n.as_str()).map(String::from),
            description: None,
            base: v.get("base").cloned().unwrap_or(Value::Null),
            axes: serde_json::from_value(v.get("axes").cloned().unwrap_or(Value::Null))
                .map_err(|e| err(format!("axes: {e}")))?,
            analysis: serde_json::from_value(v.get("analysis").cloned().unwrap_or(Value::Null))
                .map_err(|e| err(format!("analysis: {e}")))?,
            shard_size: v.get("shard_size").and_then(|s| s.as_u64()).unwrap_or(0) as usize,
        };
        spec.resolve_with(Path::new("."), false)
    }
}
