//! A hasher for small keys made of machine words (normals' bit patterns,
//! packed monomials): the collision set deduplicates about seventy normals
//! per constraint and interns every centre's monomials, and SipHash cost more
//! than the rest of that work. Not resistant to chosen keys, which these
//! tables never see (their keys are floats and exponents the library made).

/// Builds [`WordHasher`]s (for `HashMap::with_hasher`).
#[derive(Clone, Copy, Default, Debug)]
pub struct BuildWordHasher;

/// Multiply-rotate mixing of each word, as in FxHash.
#[derive(Default)]
pub struct WordHasher(u64);

impl std::hash::BuildHasher for BuildWordHasher {
    type Hasher = WordHasher;
    fn build_hasher(&self) -> WordHasher {
        WordHasher(0)
    }
}

impl std::hash::Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // A `[u64; 3]` arrives as one write of its 24 bytes.
        let chunks = bytes.chunks_exact(8);
        let rest = chunks.remainder();
        for c in chunks {
            self.write_u64(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        for &b in rest {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(x as u64);
    }
    fn write_u16(&mut self, x: u16) {
        self.write_u64(x as u64);
    }
    fn write_u8(&mut self, x: u8) {
        self.write_u64(x as u64);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}
