//! What the walk knows: the vertices found, stored flat, and the three indices that recognise
//! a vertex found again: by the rows of an edge at it ([`Ridges`]), by its active rows
//! ([`RowSet`]) and by its coordinates ([`VertexIndex`]).
//!
//! A rounded 6-D hull of 15 points has 11 334 exact vertices. Kept as a vector of coordinates,
//! a vector of rows and an index entry each (three allocations a vertex, held to the end), they
//! were freed at the end of the walk in about a tenth of the conversion's time; here they are
//! a few arrays.

use super::*;
use crate::polytope::venum::incidence::Incidence;

/// The simple vertices found, by the q − 1 rows of each edge at them. A line meets the set in
/// one segment, whose ends are its only vertices, so a known vertex w ≠ v on all of an edge's
/// rows is that edge's far end: the edge is not walked. Keys are hashes of the sorted rows;
/// a collision is caught by checking w's rows, and only costs a walk.
///
/// The keys are split among shards by a bit of their hash, so that a batch's commit inserts
/// its vertices' ridges (q hash-table insertions a vertex, most of them cache misses: about
/// a third of the commit, which the walking threads wait for) one shard per thread. Each
/// shard takes its keys in the order of the vertices, so the slots are those of one table.
pub(super) struct Ridges {
    shards: Vec<FxHashMap<u64, [u32; 2]>>,
}

impl Default for Ridges {
    fn default() -> Self {
        Self::sharded(1)
    }
}

impl Ridges {
    pub(super) fn sharded(n: usize) -> Self {
        Self {
            shards: (0..n.max(1)).map(|_| FxHashMap::default()).collect(),
        }
    }
    fn hash(rows: impl Iterator<Item = usize>) -> u64 {
        let mut h = FxHasher::default();
        for r in rows {
            h.write_usize(r);
        }
        h.finish()
    }
    /// The shard of a key among n: a bit of the hash the tables do not index by (they hash
    /// the key again).
    fn shard(key: u64, n: usize) -> usize {
        if n == 1 {
            0
        } else {
            ((key >> 32) as usize) % n
        }
    }
    /// The keys of the ridges of a simple vertex with sorted active rows `act`.
    fn keys(act: &[usize]) -> impl Iterator<Item = u64> + '_ {
        (0..act.len()).map(move |p| {
            Self::hash(
                act.iter()
                    .enumerate()
                    .filter(|&(k, _)| k != p)
                    .map(|(_, &r)| r),
            )
        })
    }
    fn put(map: &mut FxHashMap<u64, [u32; 2]>, key: u64, id: u32) {
        let slot = map.entry(key).or_insert([u32::MAX; 2]);
        if let Some(free) = slot.iter_mut().find(|s| **s == u32::MAX) {
            *free = id;
        }
    }
    /// The ridges of a simple vertex `id` with sorted active rows `act`.
    pub(super) fn insert(&mut self, act: &[usize], id: usize) {
        let Ok(id) = u32::try_from(id) else { return };
        let n = self.shards.len();
        for key in Self::keys(act) {
            Self::put(&mut self.shards[Self::shard(key, n)], key, id);
        }
    }
    /// The ridges of the simple vertices (q rows active) among `ids`, in order, each shard on a
    /// thread of its own. Each thread hashes every key and keeps its shard's: q hashes of
    /// q − 1 rows cost little next to the insertions' cache misses, and handing the keys out
    /// would be serial work for the thread the others wait for.
    pub(super) fn insert_all(&mut self, active: &Incidence, ids: std::ops::Range<usize>, q: usize) {
        let n = self.shards.len();
        if n == 1 {
            for id in ids.filter(|&id| active.of(id).len() == q) {
                self.insert(active.of(id), id);
            }
            return;
        }
        use rayon::prelude::*;
        self.shards.par_iter_mut().enumerate().for_each(|(s, map)| {
            for id in ids.clone().filter(|&id| active.of(id).len() == q) {
                let Ok(id32) = u32::try_from(id) else { return };
                for key in Self::keys(active.of(id)) {
                    if Self::shard(key, n) == s {
                        Self::put(map, key, id32);
                    }
                }
            }
        });
    }
    /// Empties every shard, keeping its capacity.
    fn clear(&mut self) {
        self.shards.iter_mut().for_each(|m| m.clear());
    }
    /// A known vertex other than v on all the rows `basis` (sorted); `active` gives a
    /// vertex's rows.
    pub(super) fn far_end(&self, v: usize, basis: &[usize], active: &Incidence) -> Option<usize> {
        let key = Self::hash(basis.iter().copied());
        let ids = self.shards[Self::shard(key, self.shards.len())].get(&key)?;
        ids.iter()
            .filter(|&&w| w != u32::MAX) // an empty slot
            .map(|&w| w as usize)
            .filter(|&w| w != v)
            .find(|&w| is_subset(basis, active.of(w)))
    }
}

/// Is the sorted `a` inside the sorted `b`?
fn is_subset(a: &[usize], b: &[usize]) -> bool {
    let mut it = b.iter();
    a.iter().all(|x| it.any(|y| y == x))
}

/// The simple vertices' active rows (sorted), as a set: a hash of the rows names a vertex
/// whose rows are compared, so no vector of rows is stored twice. Rows whose hash another
/// vertex's rows already hold (a collision of 64-bit hashes) are kept in `spill`.
#[derive(Default)]
pub(super) struct RowSet {
    first: FxHashMap<u64, u32>,
    spill: rustc_hash::FxHashSet<Vec<usize>>,
}

impl RowSet {
    /// Whether some vertex has exactly the rows `key`.
    pub(super) fn contains(&self, key: &[usize], active: &Incidence) -> bool {
        match self.first.get(&Ridges::hash(key.iter().copied())) {
            None => false,
            Some(&id) => active.of(id as usize) == key || self.spill.contains(key),
        }
    }
    /// Adds vertex `id`'s rows `key` (already in `active`).
    pub(super) fn insert(&mut self, key: &[usize], id: usize, active: &Incidence) {
        let id = u32::try_from(id).expect("fewer vertices than MAX_PIVOT_VERTICES");
        match self.first.entry(Ridges::hash(key.iter().copied())) {
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(id);
            }
            std::collections::hash_map::Entry::Occupied(e) => {
                if active.of(*e.get() as usize) != key {
                    self.spill.insert(key.to_vec());
                }
            }
        }
    }
}

/// Found vertices, by their projection on a generic direction cut into buckets: a lookup
/// within the merge tolerance reads the one or two buckets its window of projections meets.
/// (An ordered map of the projections was a tree walk, a cache miss per level, at every
/// insertion.) Each bucket is a chain through `next`, newest first.
pub(super) struct VertexIndex {
    u: Vec<f64>,
    /// Σ uⱼ, which scales the merge radius to a window of projections.
    sum_u: f64,
    radius: f64,
    /// The buckets' width: four times the window of a vertex of the set's size.
    width: f64,
    heads: FxHashMap<i64, u32>,
    next: Vec<u32>,
}

/// The end of a bucket's chain.
const NONE: u32 = u32::MAX;

/// A lookup whose window meets more buckets than this (a vertex far beyond the set's scale)
/// reads every vertex instead.
const MAX_BUCKETS_READ: i64 = 64;

impl VertexIndex {
    pub(super) fn new(q: usize, scale: f64) -> Self {
        let u: Vec<f64> = (0..q)
            .map(|j| (((j + 1) as f64) * std::f64::consts::SQRT_2).fract() + 0.5)
            .collect();
        let radius = PIVOT_MERGE_TOL * scale;
        let sum_u: f64 = u.iter().sum();
        let width = 4.0 * sum_u * scale * (PIVOT_MERGE_TOL + 8.0 * f64::EPSILON);
        Self {
            u,
            sum_u,
            radius,
            width: if width.is_finite() && width > 0.0 {
                width
            } else {
                1.0
            },
            heads: FxHashMap::default(),
            next: Vec::new(),
        }
    }
    fn bucket(&self, p: f64) -> i64 {
        // (a saturating conversion: the outermost buckets hold whatever lies beyond them)
        (p / self.width).floor() as i64
    }
    fn proj(&self, y: &[Dd]) -> f64 {
        self.u.iter().zip(y).map(|(a, b)| a * b.hi).sum()
    }
    /// Adds vertex `id`, the next one (ids are 0, 1, 2, … in order of insertion).
    pub(super) fn insert(&mut self, y: &[Dd], id: usize) {
        debug_assert_eq!(id, self.next.len());
        let id = u32::try_from(id).expect("fewer vertices than MAX_PIVOT_VERTICES");
        let head = self.heads.insert(self.bucket(self.proj(y)), id);
        self.next.push(head.unwrap_or(NONE));
    }
    /// Whether a vertex lies within the merge radius of y (∞-norm); `vertex` gives a vertex's
    /// coordinates.
    pub(super) fn contains<'a>(&self, y: &[Dd], vertex: impl Fn(usize) -> &'a [Dd]) -> bool {
        let near = |id: usize| {
            vertex(id).iter().zip(y).all(|(a, b)| {
                let diff = *a - *b;
                diff.hi.abs() <= self.radius
            })
        };
        let p = self.proj(y);
        // the f64 projection is rounded: widen the window by its rounding
        let mag: f64 = self.u.iter().zip(y).map(|(a, b)| (a * b.hi).abs()).sum();
        let r = self.radius * self.sum_u + 8.0 * f64::EPSILON * mag;
        let (lo, hi) = (self.bucket(p - r), self.bucket(p + r));
        if hi.saturating_sub(lo) > MAX_BUCKETS_READ {
            return (0..self.next.len()).any(near);
        }
        (lo..=hi).any(|b| {
            let mut id = self.heads.get(&b).copied().unwrap_or(NONE);
            while id != NONE {
                if near(id as usize) {
                    return true;
                }
                id = self.next[id as usize];
            }
            false
        })
    }
}

/// The vertices found: coordinates (q double-double numbers each, vertex after vertex),
/// active rows, and the indices.
pub(super) struct Known {
    q: usize,
    coords: Vec<Dd>,
    active: Incidence,
    index: VertexIndex,
    /// Simple vertices by their active rows. The ridges keep the walk from known far ends;
    /// these catch the rest, when a ridge shared by more than two vertices (a cluster
    /// degenerate within the active tolerance) has kept only two of them.
    by_rows: RowSet,
    ridges: Ridges,
}

impl Known {
    /// Nothing known yet, in q dimensions; the ridges in `shards` shards.
    pub(super) fn new(q: usize, scale: f64, shards: usize) -> Self {
        Self {
            q,
            coords: Vec::new(),
            active: Incidence::default(),
            index: VertexIndex::new(q, scale),
            by_rows: RowSet::default(),
            ridges: Ridges::sharded(shards),
        }
    }
    pub(super) fn len(&self) -> usize {
        self.active.len()
    }
    /// Vertex v's coordinates.
    pub(super) fn vertex(&self, v: usize) -> &[Dd] {
        &self.coords[v * self.q..(v + 1) * self.q]
    }
    /// Vertex v's active rows, sorted.
    pub(super) fn active(&self, v: usize) -> &[usize] {
        self.active.of(v)
    }
    /// Whether a known vertex lies within the merge tolerance of y.
    pub(super) fn knows(&self, y: &[Dd]) -> bool {
        self.index.contains(y, |w| self.vertex(w))
    }
    /// Whether a known simple vertex has exactly the rows `act` (sorted).
    pub(super) fn has_rows(&self, act: &[usize]) -> bool {
        self.by_rows.contains(act, &self.active)
    }
    /// A known simple vertex other than v on all the rows `basis` (sorted).
    pub(super) fn far_end(&self, v: usize, basis: &[usize]) -> Option<usize> {
        self.ridges.far_end(v, basis, &self.active)
    }
    /// Adds the vertex y with active rows `act` (sorted) and returns its id. Its ridges wait
    /// for [`Known::add_ridges`]: until then, [`Known::far_end`] does not see it.
    pub(super) fn insert(&mut self, y: &[Dd], act: &[usize]) -> usize {
        let id = self.len();
        self.coords.extend_from_slice(y);
        self.active.push(act);
        self.index.insert(y, id);
        if act.len() == self.q {
            self.by_rows.insert(act, id, &self.active);
        }
        id
    }
    /// Adds the ridges of the vertices from id `from` on.
    pub(super) fn add_ridges(&mut self, from: usize) {
        self.ridges
            .insert_all(&self.active, from..self.len(), self.q);
    }
    /// The coordinates rounded to f64, and the active rows.
    pub(super) fn into_vertices(self) -> (Vec<f64>, Incidence) {
        let coords = self.coords.iter().map(|x| x.to_f64()).collect();
        (coords, self.active)
    }
}

/// The simple vertices a chunk of a batch found itself, so that its later vertices do not walk
/// to them again (ids index `acts`).
#[derive(Default)]
pub(super) struct Overlay {
    acts: Incidence,
    by_rows: RowSet,
    ridges: Ridges,
}

impl Overlay {
    /// Adds the simple vertices among `found` (their sorted active rows).
    pub(super) fn add<'a>(&mut self, found: impl Iterator<Item = &'a [usize]>, q: usize) {
        for act in found.filter(|act| act.len() == q) {
            let id = self.acts.len();
            self.acts.push(act);
            self.by_rows.insert(act, id, &self.acts);
            self.ridges.insert(act, id);
        }
    }
    /// Nothing added, keeping the capacity: a walker's overlay serves batch after batch, and
    /// one made afresh for each batch grew its tables from empty, rehashing at each doubling.
    pub(super) fn clear(&mut self) {
        self.acts.clear();
        self.by_rows.first.clear();
        self.by_rows.spill.clear();
        self.ridges.clear();
    }
    /// Whether nothing was added (the serial walk's overlay: no hash to compute).
    pub(super) fn is_empty(&self) -> bool {
        self.acts.is_empty()
    }
    /// [`Known::has_rows`] among the vertices added.
    pub(super) fn has_rows(&self, act: &[usize]) -> bool {
        self.by_rows.contains(act, &self.acts)
    }
    /// [`Known::far_end`] among the vertices added (none is the vertex walked from).
    pub(super) fn far_end(&self, basis: &[usize]) -> Option<usize> {
        self.ridges.far_end(usize::MAX, basis, &self.acts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_row_set_keeps_rows_whose_hash_another_vertex_holds() {
        // vertex 0 has rows a; b's hash is made to name vertex 0 too, as a collision would
        let (a, b, c) = (vec![1, 4, 7], vec![2, 5, 8], vec![3, 6, 9]);
        let mut active = Incidence::default();
        let mut set = RowSet::default();
        active.push(&a);
        set.insert(&a, 0, &active);
        set.first.insert(Ridges::hash(b.iter().copied()), 0);
        assert!(set.contains(&a, &active));
        assert!(!set.contains(&b, &active), "b's slot names a's vertex");
        active.push(&b);
        set.insert(&b, 1, &active);
        assert!(set.spill.contains(&b), "the colliding rows are spilled");
        assert!(set.contains(&b, &active) && set.contains(&a, &active));
        assert!(!set.contains(&c, &active));
        // the same rows again change nothing
        set.insert(&a, 0, &active);
        assert_eq!(set.spill.len(), 1);
    }

    #[test]
    fn sharded_ridges_answer_as_one_table() {
        // every 4-subset of 9 rows is a "vertex": each ridge (3 rows) is shared by 6, of
        // which a slot keeps the first two, so the order of insertion shows in the answers
        let q = 4;
        let mut active = Incidence::default();
        let mut subset = Vec::new();
        for mask in 0u32..(1 << 9) {
            if mask.count_ones() == 4 {
                subset.clear();
                subset.extend((0..9).filter(|r| mask & (1 << r) != 0));
                active.push(&subset);
            }
        }
        // and one degenerate vertex, which has no ridges
        active.push(&[0, 1, 2, 3, 4]);
        let n = active.len();
        let mut one = Ridges::sharded(1);
        for id in 0..n {
            if active.of(id).len() == q {
                one.insert(active.of(id), id);
            }
        }
        for shards in [2, 3] {
            let mut many = Ridges::sharded(shards);
            many.insert_all(&active, 0..n / 2, q);
            many.insert_all(&active, n / 2..n, q);
            let used = many.shards.iter().filter(|m| !m.is_empty()).count();
            assert_eq!(used, shards, "every shard holds keys");
            let mut found = 0;
            for v in 0..n {
                let act = active.of(v);
                for p in 0..act.len() {
                    let basis: Vec<usize> =
                        (0..act.len()).filter(|&k| k != p).map(|k| act[k]).collect();
                    let (a, b) = (
                        one.far_end(v, &basis, &active),
                        many.far_end(v, &basis, &active),
                    );
                    assert_eq!(a, b, "{shards} shards, vertex {v}, ridge {basis:?}");
                    found += usize::from(a.is_some());
                }
            }
            assert!(found > n, "{found} far ends");
        }
    }

    #[test]
    fn the_index_finds_vertices_across_bucket_edges_and_far_beyond_the_scale() {
        let (q, scale) = (3, 2.0);
        let mut index = VertexIndex::new(q, scale);
        let u = index.u.clone();
        let sum_u: f64 = u.iter().sum();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        // a point whose projection is p (along u / ‖u‖²), moved by `far` in every coordinate
        let at = |p: f64, far: f64| -> Vec<Dd> {
            u.iter().map(|&x| Dd::from(x * p / uu + far)).collect()
        };
        // just below a bucket's edge, just above another's, one far beyond the scale, and an
        // ordinary point
        let edge = 7.0 * index.width;
        let points = [
            at(edge - 1e-5 * index.width, 0.0),
            at(edge + 4.0 * index.width + 1e-5 * index.width, 0.0),
            at(0.0, 1e7 * scale),
            at(0.3, 0.0),
        ];
        let mut stored: Vec<Vec<Dd>> = Vec::new();
        for p in &points {
            index.insert(p, stored.len());
            stored.push(p.clone());
        }
        let vertex = |w: usize| stored[w].as_slice();
        for p in &points {
            assert!(index.contains(p, vertex));
            // within the merge radius in every coordinate, either way: still found, though
            // the projection may lie in the next bucket or the one before
            for sign in [1.0, -1.0] {
                let nudged: Vec<Dd> = p
                    .iter()
                    .map(|x| *x + Dd::from(sign * 0.9 * index.radius))
                    .collect();
                assert!(index.contains(&nudged, vertex), "{sign}");
            }
            let moved: Vec<Dd> = p
                .iter()
                .map(|x| *x + Dd::from(3.0 * index.radius))
                .collect();
            assert!(!index.contains(&moved, vertex));
        }
        assert!(sum_u > 0.0 && index.width > 0.0);
        assert!(!index.contains(&at(100.0, 0.0), vertex));
    }
}
