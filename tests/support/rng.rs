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
}
