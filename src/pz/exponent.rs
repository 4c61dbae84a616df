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
/// Open addressing over a power-of-two table sized once, so inserting does
/// not allocate per monomial.
pub(crate) struct MonoAcc<const N: usize> {
    w: usize,
    shift: u32,
    slots: Vec<u32>,
    pub(crate) rows: Vec<u64>,
    pub(crate) coeffs: Vec<[f64; N]>,
    /// Whether any two entries were added together (i.e. rounding happened).
    pub(crate) merged: bool,
}

impl<const N: usize> MonoAcc<N> {
    /// Room for up to `max_entries` distinct rows of `w` words.
    pub(crate) fn new(w: usize, max_entries: usize) -> Self {
        let cap = (2 * max_entries.max(4)).next_power_of_two();
        MonoAcc {
            w,
            shift: 64 - cap.trailing_zeros(),
            slots: vec![u32::MAX; cap],
            rows: Vec::with_capacity(max_entries * w),
            coeffs: Vec::with_capacity(max_entries),
            merged: false,
        }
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

    /// Linear probing from the hash of `key` (rows of `w` words): add `c` to
    /// the entry of `key`, or append a new entry. Inlined into each caller so
    /// that a constant `w` unrolls the word loops.
    #[inline(always)]
    fn insert(&mut self, w: usize, key: &[u64], c: [f64; N]) {
        let mask = self.slots.len() - 1;
        let mut s = self.hash(key);
        loop {
            let idx = self.slots[s];
            if idx == u32::MAX {
                self.slots[s] = self.coeffs.len() as u32;
                self.rows.extend_from_slice(key);
                self.coeffs.push(c);
                return;
            }
            let i = idx as usize;
            // Word by word: with `w` a constant of the caller this unrolls,
            // where a slice comparison would call `bcmp`.
            let row = &self.rows[i * w..(i + 1) * w];
            if (0..w).all(|t| row[t] == key[t]) {
                self.merged = true;
                let acc = &mut self.coeffs[i];
                for k in 0..N {
                    acc[k] += c[k];
                }
                return;
            }
            s = (s + 1) & mask;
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
