//! The random numbers of the SDE ensembles: one independent ChaCha8 stream per trajectory.
//!
//! Trajectory `i` of an ensemble with seed `s` draws from the ChaCha8 keystream (D. J.
//! Bernstein, "ChaCha, a variant of Salsa20", 2008, with 8 rounds) whose 256-bit key is
//! expanded from `s` by `rand_core`'s documented `SeedableRng::seed_from_u64` (PCG32 output)
//! and whose 64-bit stream id (nonce) is `i`, read from word position 0
//! ([`chacha20::ChaCha8Rng`] of RustCrypto, `set_stream(i)`): 2^64 streams per seed, each
//! 2^68 words long, so different trajectories never share or overlap output, and what
//! trajectory `i` draws does not depend on which thread or SIMD lane runs it, nor on the
//! other trajectories (ensembles are bit-identical for any thread count).
//!
//! A path draws, in order: its initial angle (when uniform) and then one increment per
//! step. Standard normal variates come from `rand_distr::StandardNormal`, the ZIGNOR
//! variant of the ziggurat method (J. A. Doornik, "An improved ziggurat method to generate
//! normal random samples", 2005), one 64-bit word per variate in ~99% of the cases; uniforms
//! from `rand_distr::StandardUniform` (53 random bits, `[0, 1)`).

use chacha20::rand_core::SeedableRng;
use chacha20::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal, StandardUniform};

/// The random stream of one trajectory (module docs).
#[derive(Debug)]
pub struct StreamRng {
    rng: ChaCha8Rng,
}

impl StreamRng {
    /// Stream `stream` (the trajectory index) of `seed`, at word position 0.
    pub fn new(seed: u64, stream: u64) -> Self {
        Self::from_key(ChaCha8Rng::seed_from_u64(seed).get_seed(), stream)
    }

    /// Stream `stream` of the 256-bit ChaCha key `key`, at word position 0.
    fn from_key(key: [u8; 32], stream: u64) -> Self {
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(stream);
        rng.set_word_pos(0);
        Self { rng }
    }

    /// The next 64-bit word of the stream.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        use chacha20::rand_core::Rng;
        self.rng.next_u64()
    }

    /// Position in the stream, in 32-bit words (two per [`Self::next_u64`]).
    pub fn word_pos(&self) -> u128 {
        self.rng.get_word_pos()
    }

    /// Uniform in `[0, 1)` (53 random bits).
    #[inline(always)]
    pub fn uniform(&mut self) -> f64 {
        StandardUniform.sample(&mut self.rng)
    }

    /// Standard normal variate (ziggurat).
    #[inline(always)]
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moments of 4e6 normal variates. Error budget: the sample mean of n standard normals
    /// has standard error 1/sqrt(n) = 5e-4; the sample variance sqrt(2/n) = 7.1e-4; the third
    /// moment sqrt(15/n) = 1.9e-3; the fourth (mean 3) sqrt(96/n) = 4.9e-3. Tolerances are 5
    /// standard errors (a false alarm has probability < 1e-6 per moment).
    #[test]
    fn normal_moments() {
        let n = 4_000_000usize;
        let mut m = [0.0f64; 4];
        for stream in 0..40u64 {
            let mut rng = StreamRng::new(7, stream);
            for _ in 0..n / 40 {
                let z = rng.normal();
                let z2 = z * z;
                m[0] += z;
                m[1] += z2;
                m[2] += z2 * z;
                m[3] += z2 * z2;
            }
        }
        let nf = n as f64;
        let m: Vec<f64> = m.iter().map(|v| v / nf).collect();
        assert!(m[0].abs() < 5.0 / nf.sqrt(), "mean {}", m[0]);
        assert!((m[1] - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "var {}", m[1]);
        assert!(m[2].abs() < 5.0 * (15.0 / nf).sqrt(), "skew {}", m[2]);
        assert!(
            (m[3] - 3.0).abs() < 5.0 * (96.0 / nf).sqrt(),
            "kurt {}",
            m[3]
        );
    }

    /// Uniforms: mean 1/2 (s.e. sqrt(1/12 n)), and neighbouring streams and neighbouring
    /// draws uncorrelated (s.e. of a correlation of n pairs of unit-variance uniforms is
    /// 1/(12 sqrt n) in raw covariance). n = 1e6, tolerance 5 s.e.
    #[test]
    fn uniform_mean_and_independence() {
        let n = 1_000_000usize;
        let (mut a, mut b) = (StreamRng::new(3, 10), StreamRng::new(3, 11));
        let (mut mean, mut cov_streams, mut cov_lag) = (0.0, 0.0, 0.0);
        let mut prev = a.uniform() - 0.5;
        for _ in 0..n {
            let x = a.uniform() - 0.5;
            let y = b.uniform() - 0.5;
            mean += x;
            cov_streams += x * y;
            cov_lag += x * prev;
            prev = x;
        }
        let nf = n as f64;
        let se_mean = (1.0 / (12.0 * nf)).sqrt();
        let se_cov = 1.0 / (12.0 * nf.sqrt());
        assert!((mean / nf).abs() < 5.0 * se_mean, "mean {}", mean / nf);
        assert!(
            (cov_streams / nf).abs() < 5.0 * se_cov,
            "stream covariance {}",
            cov_streams / nf
        );
        assert!(
            (cov_lag / nf).abs() < 5.0 * se_cov,
            "lag covariance {}",
            cov_lag / nf
        );
    }

    /// Streams are reproducible, differ by stream and by seed, and are ChaCha8 itself: the
    /// first 16 bytes of stream 0 of the all-zero key are the published ChaCha8 keystream
    /// (Strombergson, "Test vectors for the stream cipher ChaCha", IETF draft, 2013, TC1 with
    /// 8 rounds and a 256-bit key: `3e00ef2f895f40d6 7f5bb8e81f09a5a1`), read as
    /// little-endian words; a change of generator or of its word order fails here.
    #[test]
    fn streams_are_reproducible_distinct_and_chacha8() {
        let take = |seed, stream| {
            let mut r = StreamRng::new(seed, stream);
            (0..5).map(|_| r.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(take(1, 2), take(1, 2));
        assert_ne!(take(1, 2), take(1, 3));
        assert_ne!(take(1, 2), take(2, 2));
        let mut r = StreamRng::from_key([0; 32], 0);
        let expected = [
            [0x3e, 0x00, 0xef, 0x2f, 0x89, 0x5f, 0x40, 0xd6],
            [0x7f, 0x5b, 0xb8, 0xe8, 0x1f, 0x09, 0xa5, 0xa1],
        ];
        for bytes in expected {
            assert_eq!(r.next_u64(), u64::from_le_bytes(bytes));
        }
        assert_eq!(r.word_pos(), 4);
    }
}
