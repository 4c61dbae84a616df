//! Packed exponent rows and the hash accumulator that merges equal monomials.
//!
//! A polynomial zonotope's indeterminates are a sorted list `vars`; the
//! exponent of `vars[l]` in a monomial is lane `l % 8` (8 bits) of word `l / 8`
//! of its row. Exponents are at most [`MAX_DEGREE`] = 127, so the top bit of
//! every lane is a guard: adding two rows never carries into a neighbour, and
//! a lane that reaches 128 sets its guard bit, which [`overflowed`] detects.
//! Such a monomial is enclosed by the caller (folded into the remainder),
//! never wrapped or dropped. Proof: `proofs/pz_exponent_overflow.md`.

use super::IndetId;

/// Largest exponent of one indeterminate in one monomial.
pub const MAX_DEGREE: u8 = 127;
pub(crate) const LANES: usize = 8;
const GUARD: u64 = 0x8080_8080_8080_8080;
const LOW_BIT: u64 = 0x0101_0101_0101_0101;

#[inline]
pub(crate) fn words_for(vars: usize) -> usize {
    vars.div_ceil(LANES)
}

#[inline]
pub(crate) fn lane(row: &[u64], l: usize) -> u8 {
    ((row[l / LANES] >> (8 * (l % LANES))) & 0xff) as u8
}

#[inline]
pub(crate) fn set_lane(row: &mut [u64], l: usize, e: u8) {
    let (w, s) = (l / LANES, 8 * (l % LANES));
    row[w] = (row[w] & !(0xff << s)) | ((e as u64) << s);
}

/// Did a lane of this row reach 128 (i.e. exceed [`MAX_DEGREE`])?
#[inline]
pub(crate) fn overflowed(row: &[u64]) -> bool {
    row.iter().any(|w| w & GUARD != 0)
}

/// Are all exponents even (so that `x^α ∈ [0, 1]`)?
#[inline]
pub(crate) fn all_even(row: &[u64]) -> bool {
    row.iter().all(|w| w & LOW_BIT == 0)
}

/// Sorted union of two sorted variable lists.
pub(crate) fn union_vars(a: &[IndetId], b: &[IndetId]) -> Vec<IndetId> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// The non-zero lanes of one row word, lowest first, as `(lane, exponent)`:
/// only those lanes are visited (a sparse row skips its zeros in one step).
#[inline]
pub(crate) fn nonzero_lanes(word: u64) -> impl Iterator<Item = (usize, u8)> {
    let mut x = word;
    std::iter::from_fn(move || {
        (x != 0).then(|| {
            let byte = (x.trailing_zeros() / 8) as usize;
            let e = ((x >> (8 * byte)) & 0xff) as u8;
            x &= !(0xffu64 << (8 * byte));
            (byte, e)
        })
    })
}

/// Rewrite rows laid out over `from` into the layout over `to ⊇ from`
/// (borrowed unchanged when the layouts agree).
pub(crate) fn remap_rows<'a>(rows: &'a [u64], from: &[IndetId], to: &[IndetId]) -> std::borrow::Cow<'a, [u64]> {
    let (wf, wt) = (words_for(from.len()), words_for(to.len()));
    if from == to {
        return std::borrow::Cow::Borrowed(rows);
    }
    let pos: Vec<usize> = from.iter().map(|v| to.binary_search(v).expect("`to` must contain `from`")).collect();
    let n = if wf == 0 { 0 } else { rows.len() / wf };
    let mut out = vec![0u64; n * wt];
    if pos.iter().enumerate().all(|(l, &p)| p == l) {
        // `to` only appends indeterminates after those of `from`: each row
        // keeps its words, padded with zero words.
        for m in 0..n {
            out[m * wt..m * wt + wf].copy_from_slice(&rows[m * wf..(m + 1) * wf]);
        }
        return std::borrow::Cow::Owned(out);
    }
    for m in 0..n {
        let src = &rows[m * wf..(m + 1) * wf];
        let dst = &mut out[m * wt..(m + 1) * wt];
        for (w, &word) in src.iter().enumerate() {
            for (byte, e) in nonzero_lanes(word) {
                set_lane(dst, pos[w * LANES + byte], e);
            }
        }
    }
    std::borrow::Cow::Owned(out)
}

/// Accumulates `(row, coefficient)` pairs, adding coefficients of equal rows.
/// Open addressing over a power-of-two table, so inserting does not allocate
/// per monomial. The entries come out in the order their rows first arrived,
/// whatever the table's size or hash: the table only finds them.
///
/// The table is borrowed from a per-thread pool and handed back on drop. Its
/// slots carry the number of the accumulator that filled them (`epoch`), so
/// a new accumulator starts empty without clearing any slot.
pub(crate) struct MonoAcc<const N: usize> {
    w: usize,
    shift: u32,
    /// `slots[..mask + 1]` is this accumulator's table: `epoch << 32 | entry`
    /// where filled, anything with another epoch where free.
    slots: Vec<u64>,
    mask: usize,
    epoch: u32,
    rows: Vec<u64>,
    coeffs: Vec<[f64; N]>,
    /// Whether any two entries were added together (i.e. rounding happened).
    merged: bool,
}

/// A thread's spare slot table and the last epoch it handed out.
#[derive(Default)]
struct SlotPool {
    slots: Vec<u64>,
    epoch: u32,
}

thread_local! {
    static SLOT_POOL: std::cell::Cell<SlotPool> = std::cell::Cell::new(SlotPool::default());
}

impl<const N: usize> MonoAcc<N> {
    /// Room for up to `max_entries` distinct rows of `w` words.
    pub(crate) fn new(w: usize, max_entries: usize) -> Self {
        let cap = (2 * max_entries.max(4)).next_power_of_two();
        let SlotPool { mut slots, epoch } = SLOT_POOL.take();
        let mut epoch = epoch.wrapping_add(1);
        if epoch == 0 {
            // After 2³² accumulators on this thread a stale slot could carry
            // the new epoch: clear them all once (epoch 0 is never handed out).
            slots.fill(0);
            epoch = 1;
        }
        if slots.len() < cap {
            slots.resize(cap, 0);
        }
        MonoAcc {
            w,
            shift: 64 - cap.trailing_zeros(),
            slots,
            mask: cap - 1,
            epoch,
            rows: Vec::with_capacity(max_entries * w),
            coeffs: Vec::with_capacity(max_entries),
            merged: false,
        }
    }

    /// The accumulated rows and coefficients, and whether any merged.
    pub(crate) fn into_parts(mut self) -> (Vec<u64>, Vec<[f64; N]>, bool) {
        (std::mem::take(&mut self.rows), std::mem::take(&mut self.coeffs), self.merged)
    }

    /// The slot where probing for `key` starts.
    #[inline(always)]
    fn hash(&self, key: &[u64]) -> usize {
        let mut h: u64 = 0x243F_6A88_85A3_08D3;
        for &k in key {
            h = (h ^ k).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
        (h >> self.shift) as usize
    }

    /// Linear probing from the hash of `key` (rows of `w` words): the entry
    /// holding `key`, or the free slot where it belongs. Inlined into each
    /// caller so that a constant `w` unrolls the word loops.
    #[inline(always)]
    fn probe(&self, w: usize, key: &[u64]) -> Result<usize, usize> {
        let mut s = self.hash(key);
        loop {
            let tag = self.slots[s];
            if (tag >> 32) as u32 != self.epoch {
                return Err(s);
            }
            let i = (tag & 0xffff_ffff) as usize;
            // Word by word: with `w` a constant of the caller this unrolls,
            // where a slice comparison would call `bcmp`.
            let row = &self.rows[i * w..(i + 1) * w];
            if (0..w).all(|t| row[t] == key[t]) {
                return Ok(i);
            }
            s = (s + 1) & self.mask;
        }
    }

    /// A new entry `(key, c)`, found by the table at the free slot `s`.
    #[inline(always)]
    fn append(&mut self, s: usize, key: &[u64], c: [f64; N]) -> usize {
        let i = self.coeffs.len();
        self.slots[s] = (u64::from(self.epoch) << 32) | i as u64;
        self.rows.extend_from_slice(key);
        self.coeffs.push(c);
        i
    }

    /// Add `c` to the entry of `key`, or append a new entry.
    #[inline(always)]
    fn insert(&mut self, w: usize, key: &[u64], c: [f64; N]) {
        match self.probe(w, key) {
            Ok(i) => {
                self.merged = true;
                let acc = &mut self.coeffs[i];
                for k in 0..N {
                    acc[k] += c[k];
                }
            }
            Err(s) => {
                self.append(s, key, c);
            }
        }
    }

    /// The entry of `key` (a non-zero row of `w` words), appended with a zero
    /// coefficient if new, and whether it is new: the bookkeeping of an
    /// accumulation whose sums are formed elsewhere.
    #[inline]
    pub(crate) fn index_of(&mut self, key: &[u64]) -> (u32, bool) {
        match self.probe(self.w, key) {
            Ok(i) => (i as u32, false),
            Err(s) => (self.append(s, key, [0.0; N]) as u32, true),
        }
    }

    /// Add `c` to the coefficient of `key` (a non-zero row of `w` words).
    #[inline]
    pub(crate) fn add(&mut self, key: &[u64], c: [f64; N]) {
        self.insert(self.w, key, c)
    }

    /// [`MonoAcc::add`] for rows of exactly `W` words (`W == self.w`): the
    /// same hash, probe sequence and entries, with the word loops unrolled.
    #[inline]
    pub(crate) fn add_fixed<const W: usize>(&mut self, key: &[u64; W], c: [f64; N]) {
        debug_assert_eq!(W, self.w);
        self.insert(W, key, c)
    }
}

/// Largest table a thread keeps for reuse (8 MiB of slots); a larger one,
/// from an unreduced product of big PZs, is freed when its accumulator ends.
const POOL_MAX_SLOTS: usize = 1 << 20;

impl<const N: usize> Drop for MonoAcc<N> {
    fn drop(&mut self) {
        let mut slots = std::mem::take(&mut self.slots);
        if slots.len() > POOL_MAX_SLOTS {
            slots = Vec::new();
        }
        SLOT_POOL.set(SlotPool { slots, epoch: self.epoch });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of one word, `count` distinct ones, each added `times` times with
    /// coefficient 1 (so each entry sums to `times`).
    fn fill(acc: &mut MonoAcc<1>, count: u64, times: usize) {
        for _ in 0..times {
            for r in 1..=count {
                acc.add(&[r * 0x0101], [1.0]);
            }
        }
    }

    fn expect(parts: (Vec<u64>, Vec<[f64; 1]>, bool), count: u64, times: usize) {
        let (rows, coeffs, merged) = parts;
        assert_eq!(rows, (1..=count).map(|r| r * 0x0101).collect::<Vec<_>>(), "rows in order of arrival");
        assert!(coeffs.iter().all(|c| c[0] == times as f64), "{coeffs:?}");
        assert_eq!(merged, times > 1);
    }

    /// A pooled table starts empty for every accumulator: after others, nested
    /// in another, after a larger or a smaller one, and across the wrap of
    /// the epoch counter (where stale slots must be cleared).
    #[test]
    fn pooled_tables_start_empty() {
        for (count, times) in [(40, 3), (5, 1), (300, 2), (7, 4)] {
            let mut acc = MonoAcc::<1>::new(1, count as usize);
            fill(&mut acc, count, times);
            expect(acc.into_parts(), count, times);
        }
        let mut outer = MonoAcc::<1>::new(1, 20);
        fill(&mut outer, 20, 2);
        let mut inner = MonoAcc::<1>::new(1, 20);
        fill(&mut inner, 10, 1);
        expect(inner.into_parts(), 10, 1);
        fill(&mut outer, 20, 1);
        expect(outer.into_parts(), 20, 3);
        // Every slot tagged with epoch 1 and entry 0, and the counter about to
        // wrap: without the clear, each new row would look like entry 0.
        SLOT_POOL.set(SlotPool { slots: vec![1u64 << 32; 64], epoch: u32::MAX });
        let mut acc = MonoAcc::<1>::new(1, 16);
        assert_eq!(acc.epoch, 1);
        fill(&mut acc, 16, 2);
        expect(acc.into_parts(), 16, 2);
        // A table above the pool's limit is not kept, but the epochs go on.
        let big = MonoAcc::<1>::new(1, POOL_MAX_SLOTS);
        let e = big.epoch;
        drop(big);
        let pool = SLOT_POOL.take();
        assert!(pool.slots.is_empty() && pool.epoch == e);
        SLOT_POOL.set(pool);
        let mut acc = MonoAcc::<1>::new(1, 8);
        assert_eq!(acc.epoch, e + 1);
        fill(&mut acc, 8, 2);
        expect(acc.into_parts(), 8, 2);
    }
}
