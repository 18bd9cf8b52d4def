//! The ridge matching of quickhull's cone: every new facet joins the apex to one horizon
//! ridge, and its d − 1 other ridges pass through the apex. Each of those is shared by
//! exactly two new facets, which must be made neighbours; a ridge through the apex is named
//! by its d − 2 other vertices, sorted.
//!
//! The names are matched in a small open-addressing table that lives for one apex. It is
//! sized to twice the number of names the cone can give (horizon × (d − 1)), so probes are
//! short, and its slots carry the apex's generation instead of being cleared. A name seen
//! the second time is matched and its slot is left as matched (a tombstone): the table never
//! moves entries, so a third sighting of the same name (a broken horizon) is stored as a new,
//! unmatched entry and counted, exactly as a map that removes matched names would do.
//! (`std`'s `HashMap` did the same work, with a derived hash that fed the enum's tag byte by
//! byte and 64-byte keys moved on removal: its hashing, probing and inserting were 11 % of a
//! 4-D conversion of 100 tangent rows, this table is 6–7 %.)

/// Most ids of a long name: the kernel's largest dimension, 12, has names of 10 ids.
pub(super) const LONG_IDS: usize = 12;

/// The d − 2 non-apex vertices of a ridge through the apex, sorted, packed: up to four ids
/// (d ≤ 6) in one u128 — the common case — else the full array.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum RidgeKey {
    Packed(u128),
    Long([u32; LONG_IDS]),
}

impl RidgeKey {
    /// The key of the sorted vertex ids `ids`.
    pub(super) fn new(ids: &[u32]) -> Self {
        if ids.len() <= 4 {
            let mut k: u128 = 0;
            for &x in ids {
                k = (k << 32) | x as u128;
            }
            RidgeKey::Packed(k)
        } else {
            let mut a = [u32::MAX; LONG_IDS];
            a[..ids.len()].copy_from_slice(ids);
            RidgeKey::Long(a)
        }
    }

    /// Multiplicative (Fibonacci) mixing of the ids: deterministic, no per-process seed.
    fn hash(&self) -> u64 {
        const K: u64 = 0x9e37_79b9_7f4a_7c15;
        let mix = |h: u64, x: u64| (h.rotate_left(23) ^ x).wrapping_mul(K);
        match self {
            RidgeKey::Packed(k) => mix(mix(0, *k as u64), (*k >> 64) as u64),
            RidgeKey::Long(a) => a.iter().fold(0, |h, &x| mix(h, x as u64)),
        }
    }
}

/// The ridge table of one apex at a time ([`RidgeTable::start`] begins the next). A slot's
/// tag is the generation that filled it, shifted, with the low bit set once it is matched;
/// the probe reads the tags (4 bytes a slot) and looks at a name only where the tag is
/// current.
pub(super) struct RidgeTable {
    tags: Vec<u32>,
    keys: Vec<RidgeKey>,
    /// The facet that first gave the slot's name, and the slot of its neighbour across it.
    given_by: Vec<(u32, u32)>,
    generation: u32,
    unmatched: usize,
}

impl RidgeTable {
    pub(super) fn new() -> Self {
        Self {
            tags: Vec::new(),
            keys: Vec::new(),
            given_by: Vec::new(),
            generation: 0,
            unmatched: 0,
        }
    }

    /// Empties the table for a cone that gives at most `names` ridge names.
    pub(super) fn start(&mut self, names: usize) {
        let want = (2 * names).next_power_of_two().max(16);
        self.generation += 1;
        // generations live in the tags' upper 31 bits: restart them before they wrap
        if want > self.tags.len() || self.generation >= 1 << 30 {
            let len = want.max(self.tags.len());
            self.tags = vec![0; len];
            self.keys = vec![RidgeKey::Packed(0); len];
            self.given_by = vec![(0, 0); len];
            self.generation = 1;
        }
        self.unmatched = 0;
    }

    /// The facet and slot that gave `key` before, now matched with (facet, opposite); or
    /// `None`, when this is its first sighting, which is stored.
    // inlined into quickhull's cone loop: as a call it was 6 % of a 4-D polar hull's
    // instructions (callgrind)
    #[inline(always)]
    pub(super) fn meet(&mut self, key: RidgeKey, facet: u32, opposite: u32) -> Option<(u32, u32)> {
        let mask = self.tags.len() - 1;
        let open = self.generation << 1;
        let mut i = key.hash() as usize & mask;
        loop {
            let tag = self.tags[i];
            if tag >> 1 != self.generation {
                self.tags[i] = open;
                self.keys[i] = key;
                self.given_by[i] = (facet, opposite);
                self.unmatched += 1;
                return None;
            }
            if tag == open && self.keys[i] == key {
                self.tags[i] = open | 1;
                self.unmatched -= 1;
                return Some(self.given_by[i]);
            }
            i = (i + 1) & mask;
        }
    }

    /// Names seen once only since [`RidgeTable::start`]: zero for a closed horizon.
    pub(super) fn unmatched(&self) -> usize {
        self.unmatched
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_match_once_and_a_third_sighting_is_unmatched() {
        for ids_len in [2usize, 4, 6] {
            let mut t = RidgeTable::new();
            t.start(100);
            let key =
                |k: u32| RidgeKey::new(&(0..ids_len as u32).map(|j| k * 7 + j).collect::<Vec<_>>());
            for k in 0..100 {
                assert_eq!(t.meet(key(k), k, 1), None);
            }
            for k in (0..100).rev() {
                assert_eq!(t.meet(key(k), 1000 + k, 2), Some((k, 1)));
            }
            assert_eq!(t.unmatched(), 0);
            // the same name a third time is a new entry, left unmatched
            assert_eq!(t.meet(key(5), 9, 0), None);
            assert_eq!(t.unmatched(), 1);
            // the next apex starts empty, without clearing
            t.start(10);
            assert_eq!(t.unmatched(), 0);
            assert_eq!(t.meet(key(5), 3, 0), None);
            assert_eq!(t.meet(key(5), 4, 1), Some((3, 0)));
        }
    }
}
