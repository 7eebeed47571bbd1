//! [`Samples`]: the one trajectory type of the project, the observed angles
//! `(alpha(t_k), theta(t_k))` of a run at its sample times `t_k`.
//!
//! Every layer that holds a sampled trajectory holds it as a `Samples`: a scene's run
//! ([`crate::scene::Trajectory`] and its stroboscopic part [`crate::scene::Strobe`]), and,
//! in the harness, the golden files, the Python references and the benchmark's reference.
//! Embedded with `#[serde(flatten)]` it reads and writes the three arrays `t`, `alpha`,
//! `theta` as fields of the embedding object, so the JSON of those files is what it was
//! when each struct held the arrays itself.
//!
//! The three arrays always have the same length: [`Samples::new`] and deserialisation check
//! it, and [`Samples::push`] adds to all three at once.

use serde::{Deserialize, Serialize};

/// Sample times and the observed `alpha` and `theta` (unwrapped, radians) at each.
///
/// `alpha` is the model's asphericity observable (the fixed value for the rigid and Jeffery
/// models); see [`crate::model::VectorField::observe`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSamples")]
pub struct Samples {
    t: Vec<f64>,
    alpha: Vec<f64>,
    theta: Vec<f64>,
}

/// The three arrays as read, before their lengths are checked.
#[derive(Deserialize)]
#[serde(rename = "Samples", deny_unknown_fields)]
struct RawSamples {
    t: Vec<f64>,
    alpha: Vec<f64>,
    theta: Vec<f64>,
}

impl TryFrom<RawSamples> for Samples {
    type Error = SamplesError;

    fn try_from(raw: RawSamples) -> Result<Self, SamplesError> {
        Samples::new(raw.t, raw.alpha, raw.theta)
    }
}

/// The arrays given to [`Samples::new`] differ in length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("samples need equal lengths: t has {t}, alpha {alpha}, theta {theta}")]
pub struct SamplesError {
    /// Length of `t`.
    pub t: usize,
    /// Length of `alpha`.
    pub alpha: usize,
    /// Length of `theta`.
    pub theta: usize,
}

impl Samples {
    /// The samples `(t[k], alpha[k], theta[k])`; fails unless the three have one length.
    pub fn new(t: Vec<f64>, alpha: Vec<f64>, theta: Vec<f64>) -> Result<Self, SamplesError> {
        if t.len() != alpha.len() || t.len() != theta.len() {
            return Err(SamplesError {
                t: t.len(),
                alpha: alpha.len(),
                theta: theta.len(),
            });
        }
        Ok(Self { t, alpha, theta })
    }

    /// [`Samples::new`] for arrays equal in length by construction (checked in debug builds).
    pub(crate) fn from_equal(t: Vec<f64>, alpha: Vec<f64>, theta: Vec<f64>) -> Self {
        debug_assert!(t.len() == alpha.len() && t.len() == theta.len());
        Self { t, alpha, theta }
    }

    /// No samples, with room for `n`.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            alpha: Vec::with_capacity(n),
            theta: Vec::with_capacity(n),
        }
    }

    /// Appends the sample `(t, alpha, theta)`.
    pub fn push(&mut self, t: f64, alpha: f64, theta: f64) {
        self.t.push(t);
        self.alpha.push(alpha);
        self.theta.push(theta);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The sample times.
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// alpha at each sample time.
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }

    /// theta at each sample time (unwrapped, radians).
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// alpha at each sample time, to change in place (the length stays that of `t`).
    pub fn alpha_mut(&mut self) -> &mut [f64] {
        &mut self.alpha
    }

    /// theta at each sample time, to change in place (the length stays that of `t`).
    pub fn theta_mut(&mut self) -> &mut [f64] {
        &mut self.theta
    }

    /// The sample `k` as `(t, alpha, theta)`.
    pub fn get(&self, k: usize) -> Option<(f64, f64, f64)> {
        Some((*self.t.get(k)?, self.alpha[k], self.theta[k]))
    }

    /// The last sample as `(t, alpha, theta)`.
    pub fn last(&self) -> Option<(f64, f64, f64)> {
        self.get(self.len().checked_sub(1)?)
    }

    /// The samples in time order as `(t, alpha, theta)`.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (f64, f64, f64)> + '_ {
        self.t
            .iter()
            .zip(&self.alpha)
            .zip(&self.theta)
            .map(|((&t, &a), &th)| (t, a, th))
    }

    /// The three arrays `(t, alpha, theta)`.
    pub fn into_parts(self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        (self.t, self.alpha, self.theta)
    }
}

impl FromIterator<(f64, f64, f64)> for Samples {
    fn from_iter<I: IntoIterator<Item = (f64, f64, f64)>>(iter: I) -> Self {
        let mut s = Samples::default();
        for (t, a, th) in iter {
            s.push(t, a, th);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_rejects_unequal_lengths() {
        let err = Samples::new(vec![0.0, 1.0], vec![0.1], vec![0.2, 0.3]).unwrap_err();
        assert_eq!(
            err,
            SamplesError {
                t: 2,
                alpha: 1,
                theta: 2
            }
        );
        assert!(Samples::new(vec![0.0], vec![0.1], vec![0.2]).is_ok());
    }

    #[test]
    fn flattened_json_is_three_fields_and_checked_on_read() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        #[serde(deny_unknown_fields)]
        struct Outer {
            name: String,
            #[serde(flatten)]
            samples: Samples,
            tail: u32,
        }
        let outer = Outer {
            name: "x".into(),
            samples: [(0.0, 0.25, -1.5), (0.5, 0.3, 0.1 + 0.2)]
                .into_iter()
                .collect(),
            tail: 7,
        };
        let text = serde_json::to_string(&outer).unwrap();
        assert_eq!(
            text,
            r#"{"name":"x","t":[0.0,0.5],"alpha":[0.25,0.3],"theta":[-1.5,0.30000000000000004],"tail":7}"#
        );
        assert_eq!(serde_json::from_str::<Outer>(&text).unwrap(), outer);
        let short = r#"{"name":"x","t":[0.0],"alpha":[],"theta":[1.0],"tail":7}"#;
        let e = serde_json::from_str::<Outer>(short)
            .unwrap_err()
            .to_string();
        assert!(e.contains("equal lengths"), "{e}");
        let extra = r#"{"name":"x","t":[],"alpha":[],"theta":[],"tail":7,"more":1}"#;
        let e = serde_json::from_str::<Outer>(extra)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `more`"), "{e}");
        // Not flattened (a golden file's `strobe`), an unknown key is an error too.
        let nested = r#"{"t":[1.0],"alpha":[0.2],"theta":[0.3],"n":[1]}"#;
        let e = serde_json::from_str::<Samples>(nested)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `n`"), "{e}");
        assert!(
            serde_json::from_str::<Samples>(r#"{"t":[1.0],"alpha":[0.2],"theta":[0.3]}"#).is_ok()
        );
    }

    #[test]
    fn accessors_agree() {
        let mut s = Samples::with_capacity(2);
        assert!(s.is_empty() && s.last().is_none());
        s.push(1.0, 0.2, 3.0);
        s.push(2.0, 0.4, 6.0);
        assert_eq!(s.len(), 2);
        assert_eq!(s.last(), Some((2.0, 0.4, 6.0)));
        assert_eq!(s.iter().next(), Some((1.0, 0.2, 3.0)));
        assert_eq!(
            (s.t(), s.alpha(), s.theta()),
            (&[1.0, 2.0][..], &[0.2, 0.4][..], &[3.0, 6.0][..])
        );
    }
}
