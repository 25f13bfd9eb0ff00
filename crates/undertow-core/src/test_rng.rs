//! A deterministic generator of test numbers (feature `test-support`, for the crates' tests
//! only: a dev-dependency enables it): Knuth's MMIX linear congruential generator, the top 53
//! bits of its state as a uniform number. Not for anything but reproducible test matrices and
//! point clouds.

/// The generator; its state is the seed until the first draw.
#[derive(Debug, Clone)]
pub struct Lcg(pub u64);

impl Lcg {
    /// A uniform number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform number in [-1, 1).
    pub fn signed(&mut self) -> f64 {
        self.unit() * 2.0 - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_fill_their_intervals_and_repeat_with_the_seed() {
        let (mut a, mut b) = (Lcg(7), Lcg(7));
        let xs: Vec<f64> = (0..10_000).map(|_| a.unit()).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        // mean of a uniform number: 1/2, its standard error sqrt(1/12 / 1e4) = 2.9e-3
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.015, "{mean}");
        let ys: Vec<f64> = (0..10_000).map(|_| b.signed()).collect();
        for (x, y) in xs.iter().zip(&ys) {
            assert_eq!(*y, x * 2.0 - 1.0);
        }
    }
}
