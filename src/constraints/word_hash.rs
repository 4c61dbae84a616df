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

/// A set of three-word keys for deduplicating up to a few hundred at a time
/// (a constraint's facet normals): open addressing in a power-of-two table
/// whose slots carry the generation that filled them, so that emptying it
/// for the next constraint is one increment, not a pass over the table.
#[derive(Default)]
pub struct KeySet3 {
    /// Per slot: the generation that filled it and the key's index.
    slots: Vec<(u32, u32)>,
    keys: Vec<[u64; 3]>,
    generation: u32,
    /// `64 − log2(slots.len())`: the hash's top bits pick the slot.
    shift: u32,
}

impl KeySet3 {
    /// Empties the set, with room for `n` keys (the table is kept at most
    /// half full, so a probe always ends).
    pub fn clear(&mut self, n: usize) {
        self.keys.clear();
        let size = (2 * n.max(1)).next_power_of_two().max(16);
        if size > self.slots.len() || self.generation == u32::MAX {
            self.slots = vec![(0, 0); size.max(self.slots.len())];
            self.generation = 0;
        }
        self.generation += 1;
        self.shift = 64 - self.slots.len().trailing_zeros();
        self.keys.reserve(n);
    }

    /// Adds `key`: `true` if it was not in the set.
    ///
    /// # Panics
    /// If more keys are added than [`KeySet3::clear`] made room for.
    pub fn insert(&mut self, key: [u64; 3]) -> bool {
        use std::hash::Hasher as _;
        assert!(2 * self.keys.len() < self.slots.len(), "KeySet3: more keys than the room made for them");
        let mut h = WordHasher::default();
        key.iter().for_each(|&w| h.write_u64(w));
        let mask = self.slots.len() - 1;
        let mut s = (h.finish() >> self.shift) as usize;
        loop {
            let (generation, i) = self.slots[s];
            if generation != self.generation {
                self.slots[s] = (self.generation, self.keys.len() as u32);
                self.keys.push(key);
                return true;
            }
            if self.keys[i as usize] == key {
                return false;
            }
            s = (s + 1) & mask;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::KeySet3;

    /// The set agrees with a standard one over many rounds of clearing and
    /// inserting, with repeated keys and keys that differ in one word only.
    #[test]
    fn key_set_agrees_with_a_hash_set() {
        let mut next = crate::test_rng::xorshift64(77);
        let mut set = KeySet3::default();
        let (mut inserted, mut repeats) = (0usize, 0usize);
        for round in 0..2_000 {
            let n = (next() % 200) as usize;
            set.clear(n);
            let mut want = std::collections::HashSet::new();
            let pool: Vec<[u64; 3]> = (0..(n / 2).max(1)).map(|_| [next() % 4, next() % 3, if round % 2 == 0 { next() } else { next() % 5 }]).collect();
            for _ in 0..n {
                let key = pool[(next() % pool.len() as u64) as usize];
                let fresh = want.insert(key);
                assert_eq!(set.insert(key), fresh, "round {round}: {key:?}");
                inserted += 1;
                repeats += usize::from(!fresh);
            }
        }
        assert!(inserted > 150_000 && repeats > 50_000, "{inserted}, {repeats}");
    }
}
