//! The tests' one seeded random generator, so that failures reproduce. Each constructor keeps
//! the sequence its tests were written (and their statistics measured) with.
#![allow(dead_code)]

/// xorshift64* (or, from [`Rng::xorshift`], plain xorshift64) with Box-Muller normals.
pub struct Rng {
    state: u64,
    star: bool,
}

impl Rng {
    /// xorshift64* from `seed` taken as the state itself (the estimator's tests).
    pub fn raw(seed: u64) -> Rng {
        Rng {
            state: seed,
            star: true,
        }
    }

    /// xorshift64* from `seed` scrambled (odd, never zero): the calibration's synthetic rows.
    pub fn new(seed: u64) -> Rng {
        Rng::raw(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Plain xorshift64 (shifts 13, 7, 17; no multiplier) from `seed` as the state: the model's
    /// physics tests.
    pub fn xorshift(seed: u64) -> Rng {
        Rng {
            state: seed,
            star: false,
        }
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        let bits = if self.star {
            self.state ^= self.state >> 12;
            self.state ^= self.state << 25;
            self.state ^= self.state >> 27;
            self.state.wrapping_mul(0x2545_F491_4F6C_DD1D)
        } else {
            self.state ^= self.state << 13;
            self.state ^= self.state >> 7;
            self.state ^= self.state << 17;
            self.state
        };
        (bits >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A standard normal (Box-Muller, two uniforms per draw).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }

    /// Uniform in lo..hi (hi > lo).
    pub fn within(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo)
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// One of `items`, each as likely.
    pub fn pick<T: Clone>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())].clone()
    }

    /// An index into `weights`, each as likely as its weight says.
    pub fn weighted(&mut self, weights: &[u32]) -> usize {
        let total: u32 = weights.iter().sum();
        let mut left = self.below(total as usize) as u32;
        for (k, w) in weights.iter().enumerate() {
            if left < *w {
                return k;
            }
            left -= w;
        }
        unreachable!("a draw below the total falls in a weight")
    }

    /// A string of 0 to `longest` characters, each one of `alphabet`.
    pub fn text(&mut self, alphabet: &str, longest: usize) -> String {
        let chars: Vec<char> = alphabet.chars().collect();
        let n = self.below(longest + 1);
        (0..n).map(|_| self.pick(&chars)).collect()
    }

    /// `n` bytes, each uniform.
    pub fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.below(256) as u8).collect()
    }
}
