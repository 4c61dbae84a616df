//! The bit-pattern generator of the crate's unit tests (xorshift64: fast,
//! reproducible, and every 64-bit pattern but zero eventually).

/// A stream of 64-bit patterns from a non-zero seed.
pub(crate) fn xorshift64(seed: u64) -> impl FnMut() -> u64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    }
}
