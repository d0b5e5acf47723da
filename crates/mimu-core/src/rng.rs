//! Counter-based random numbers: every value is a pure function of (seed, stream, index). The one
//! generator of the workspace: the simulator's noise (`mimu_sim::rng` is this module) and the
//! firmware self-test's frames (`mimu_selftest::generate`) come from it.
//!
//! The generator is SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014) used as a counter-based generator: the `k`-th 64-bit word of a stream
//! is `mix64(key + (k + 1) * GAMMA)`, where `key` is derived from the seed and the stream number by
//! two more rounds of the same finaliser. Normal deviates come in pairs from the Box-Muller
//! transform of words `2j` and `2j + 1`, computed with the pure-Rust `libm` so that the bytes do not
//! depend on the platform's maths library.
//!
//! Because nothing depends on the order in which streams are consumed, a simulation gives the same
//! bytes whether its sensors are generated on one thread or on many.
//!
//! # Examples
//! ```
//! use mimu_core::rng::NormalStream;
//! let mut a = NormalStream::new(7, 3);
//! let mut b = NormalStream::new(7, 3);
//! let first: Vec<f64> = (0..4).map(|_| a.next_normal()).collect();
//! assert_eq!(first, (0..4).map(|_| b.next_normal()).collect::<Vec<_>>());
//! // Random access gives the same values as streaming.
//! assert_eq!(NormalStream::new(7, 3).normal_at(2), first[2]);
//! // Another stream is another sequence.
//! assert_ne!(NormalStream::new(7, 4).next_normal(), first[0]);
//! ```

/// The SplitMix64 increment (the odd integer closest to 2^64 / golden ratio).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 output finaliser (a bijection on `u64` with good avalanche).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of stream `stream` under seed `seed`.
#[inline]
pub fn stream_key(seed: u64, stream: u64) -> u64 {
    mix64(
        mix64(seed ^ 0x6A09_E667_F3BC_C908)
            ^ mix64(stream.wrapping_mul(GAMMA) ^ 0xBB67_AE85_84CA_A73B),
    )
}

/// The `index`-th 64-bit word of the stream with key `key`.
#[inline]
pub fn word_at(key: u64, index: u64) -> u64 {
    mix64(key.wrapping_add(index.wrapping_add(1).wrapping_mul(GAMMA)))
}

/// A uniform deviate in (0, 1] with 53 random bits, from one word.
#[inline]
fn unit_open_closed(word: u64) -> f64 {
    ((word >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform deviate in [0, 1) with 53 random bits, from one word.
#[inline]
fn unit_closed_open(word: u64) -> f64 {
    (word >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The pair of independent standard normal deviates number `pair` of the stream with key `key`.
#[inline]
pub fn normal_pair_at(key: u64, pair: u64) -> (f64, f64) {
    let u1 = unit_open_closed(word_at(key, 2 * pair));
    let u2 = unit_closed_open(word_at(key, 2 * pair + 1));
    let r = libm::sqrt(-2.0 * libm::log(u1));
    let (s, c) = libm::sincos(core::f64::consts::TAU * u2);
    (r * c, r * s)
}

/// A stream of standard normal deviates N(0, 1), readable in order or at random.
#[derive(Debug, Clone)]
pub struct NormalStream {
    key: u64,
    next_index: u64,
    cached: Option<f64>,
}

impl NormalStream {
    /// The stream number `stream` under seed `seed`, positioned at its first value.
    pub fn new(seed: u64, stream: u64) -> Self {
        NormalStream {
            key: stream_key(seed, stream),
            next_index: 0,
            cached: None,
        }
    }

    /// The next deviate.
    #[inline]
    pub fn next_normal(&mut self) -> f64 {
        let i = self.next_index;
        self.next_index += 1;
        if let Some(z) = self.cached.take() {
            return z;
        }
        let (z0, z1) = normal_pair_at(self.key, i / 2);
        if i.is_multiple_of(2) {
            self.cached = Some(z1);
            z0
        } else {
            z1
        }
    }

    /// The deviate number `index` (0-based), whatever the stream's position.
    pub fn normal_at(&self, index: u64) -> f64 {
        let (z0, z1) = normal_pair_at(self.key, index / 2);
        if index.is_multiple_of(2) { z0 } else { z1 }
    }

    /// Moves the stream so that the next deviate is number `index`.
    pub fn seek(&mut self, index: u64) {
        self.next_index = index;
        self.cached = if !index.is_multiple_of(2) {
            Some(self.normal_at(index))
        } else {
            None
        };
    }

    /// The index of the next deviate.
    pub fn position(&self) -> u64 {
        self.next_index
    }
}
