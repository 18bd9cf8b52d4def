//! The walk's driver: the queue of vertices whose edges are still to be walked, in batches
//! walked in parallel on large inputs, and the commit that names every vertex once.
//!
//! Each queued vertex's edges are walked against what is known (`Known`): its far ends that
//! are new are returned, not inserted, and a serial commit in queue order inserts them,
//! dropping any found twice. A single vertex per round is the serial walk. On large inputs
//! (rows × q² at least [`PARALLEL_WORK`], or [`PARALLEL_WORK_6D`] from 6-D on, and more than
//! one rayon thread; `RAYON_NUM_THREADS` sets their number) a round takes [`BATCH`] vertices,
//! cuts them into one contiguous chunk per thread, and each chunk is walked in order, aware
//! of its own finds (`Overlay`), so that only the chunks' finds of each other are walked
//! twice (about 4 % more walks on the 6-D rounded hulls). The commit order is the queue order
//! and a vertex is kept from its first finder, as in the serial walk, so the answer is the
//! same, bit for bit, whatever the number of threads.

use super::known::{Known, Overlay};
use super::*;

/// Rows × q² from which the walk takes its queued vertices in batches and walks each batch's
/// edges in parallel; below it the walk stays serial. A vertex's work grows with the rows (its
/// passes over them) and with q² (its pivot and its products), and two threads pay only where
/// a vertex costs several microseconds. Measured on two threads against the serial walk
/// (`RAYON_NUM_THREADS=1`), rounded hulls of random points: in 6-D, 30 points (636 rows,
/// rows × q² 22 896) 0.66 of the time, 20 points (259 rows) 0.80, 15 points (157 rows, 5652)
/// 0.86 (0.96 as a process); 30 points in 5-D (198 rows, 4950) 0.85; but 80 and 150 points in
/// 4-D (169 and 219 rows: 2704, 3504) 0.98–1.16, where a vertex costs a few microseconds.
/// Every rounded fixture of `tools/compare_polytope.py` stays serial. (It was rows × q ≥ 1024,
/// which left the 15-point 6-D hull serial, and before that 4096.)
const PARALLEL_WORK: usize = 4096;

/// [`PARALLEL_WORK`] in 6-D and above, where a vertex's double-double pivot makes even a walk
/// of few rows cost 3–5 µs a vertex. Paired against 4096, in-process, once the pivots no longer
/// refactorised every 8 vertices: the rounded 6-D hulls of 10 to 13 points (46 to 100 rows,
/// rows × q² 1656 to 3600) 0.83–0.93 of the time; 9 points (1008) stay serial, where batches
/// were 1.11 of it, and so do the 4-D and 5-D walks below 4096 (a random 4-D hull of 60
/// points, 163 rows, and one of 15 points in 5-D, 98 rows, were 1.38 and 1.24 in batches).
const PARALLEL_WORK_6D: usize = 1536;

/// Vertices taken from the queue at once when the walk runs in parallel. Their edges are
/// walked against what was known when the batch began, so an edge between two of them may be
/// walked from both ends; the commit, in queue order, keeps the first copy. The batch is a
/// constant, not the thread count, so the answer does not depend on the machine.
const BATCH: usize = 256;

/// A queued vertex and its own state, which it carries in the queue to its walk.
struct Leaving {
    v: usize,
    /// Whether the slacks of the vertices found are to be kept (dropped by the walker
    /// otherwise, not by the serial commit); set when the vertex leaves the queue.
    keep_slacks: bool,
    /// The pivot from the neighbour's edges that gives its own, when there is one, with the
    /// number of pivots since a fresh factorisation.
    inherited: Option<(Pivot, usize)>,
    /// The sorted rows of the edge it was reached by: that edge leads back to a known vertex
    /// and is not walked again.
    back: Option<Vec<usize>>,
    slacks: Option<Vec<(f64, f64)>>,
}

/// A vertex that walking an edge found, not known when the walk of its batch began.
struct Found {
    y: Vec<Dd>,
    act: Vec<usize>,
    slacks: Option<Vec<(f64, f64)>>,
    pivoted: Option<(Pivot, usize)>,
    came_by: Vec<usize>,
}

/// Buffers a walker reuses from vertex to vertex.
#[derive(Default)]
struct Scratch {
    cands: Vec<(usize, bool)>,
    key: Vec<usize>,
    /// A·d for the edges walked from a vertex.
    along: Vec<f64>,
    /// Slack vectors no longer needed, for the next vertex's: each is m pairs (3 KB for 200
    /// rows), beyond the allocator's small-block caches, and one was made and dropped per
    /// vertex found.
    spare: Vec<Vec<(f64, f64)>>,
    /// The edges walked from a vertex, those of them with exact directions, those directions
    /// (q × k, column-major, f64) and the products' error factors: four allocations a vertex,
    /// were they made afresh.
    walked: Vec<usize>,
    exact: Vec<usize>,
    dirs: Vec<f64>,
    along_err: Vec<f64>,
}

/// Spare slack vectors a walker keeps at most.
const SPARE_SLACKS: usize = 8;

impl Scratch {
    fn spare(spare: &mut Vec<Vec<(f64, f64)>>) -> Vec<(f64, f64)> {
        spare.pop().unwrap_or_default()
    }
    fn recycle(spare: &mut Vec<Vec<(f64, f64)>>, v: Vec<(f64, f64)>) {
        if spare.len() < SPARE_SLACKS {
            spare.push(v);
        }
    }
}

pub(in crate::polytope::venum) fn pivot_vertices(
    rows: &Rows,
    c: &[f64],
) -> Result<VerticesAndRows> {
    // (one thread gains nothing from batches, and would walk some edges twice)
    let work = rows.len() * rows.q * rows.q;
    let threshold = if rows.q >= 6 {
        PARALLEL_WORK_6D
    } else {
        PARALLEL_WORK
    };
    let batch = if work >= threshold && rayon::current_num_threads() > 1 {
        BATCH
    } else {
        1
    };
    walk_in_batches(rows, c, batch)
}

/// The walk from the interior point c, taking `batch` queued vertices per round.
fn walk_in_batches(rows: &Rows, c: &[f64], batch: usize) -> Result<VerticesAndRows> {
    let start = first_vertex(rows, c)?;
    // (asking rayon for its thread count starts its pool; a serial walk does not ask, which
    // spares a process that converts a small set two thread starts)
    let threads = if batch > 1 {
        rayon::current_num_threads().max(1)
    } else {
        1
    };
    let mut known = Known::new(rows.q, rows.scale, threads);
    let mut queue = VecDeque::new();
    let (act, start_slacks) = rows
        .active_if_feasible(&start)
        .ok_or_else(|| PolytopeError::Numerical("the first vertex violates a row".into()))?;
    // a queued vertex carries its own state (the edge it was reached by, its pivoted edges,
    // its kept slacks): the queue's ring buffer is reused, where vectors indexed by vertex
    // grew with every vertex found and were mostly empty
    let first = known.insert(&start, &act);
    known.add_ridges(first);
    queue.push_back(Leaving {
        v: first,
        keep_slacks: false,
        inherited: None,
        back: None,
        slacks: Some(start_slacks),
    });
    // the f64 slacks computed when a vertex was found, kept for its own edges while the
    // queued ones fit in SLACK_BUDGET numbers
    let slack_limit = (SLACK_BUDGET / rows.len().max(1)).max(1);
    let mut kept = 1usize;
    let mut leaving: Vec<Leaving> = Vec::with_capacity(batch);
    let mut found: Vec<Found> = Vec::new();
    let mut scratch = Scratch::default();
    let empty = Overlay::default();
    // one overlay and one scratch per thread, kept from batch to batch
    let mut walkers: Vec<(Overlay, Scratch)> = (0..threads).map(|_| Default::default()).collect();
    while !queue.is_empty() {
        leaving.clear();
        while leaving.len() < batch {
            let Some(mut l) = queue.pop_front() else {
                break;
            };
            if l.slacks.is_some() {
                kept -= 1;
            }
            l.keep_slacks = kept < slack_limit;
            leaving.push(l);
        }
        found.clear();
        let serial = leaving.len() == 1;
        if serial {
            let l = leaving.pop().expect("one vertex");
            walk_from(rows, &known, &empty, l, &mut scratch, &mut found)?;
        } else {
            // contiguous chunks, one per thread, each walked in order and aware of its own
            // finds: only the chunks' finds of each other are walked twice
            use rayon::prelude::*;
            let size = leaving.len().div_ceil(threads);
            let mut chunks: Vec<Vec<Leaving>> = Vec::with_capacity(threads);
            while !leaving.is_empty() {
                let rest = leaving.split_off(size.min(leaving.len()));
                chunks.push(std::mem::replace(&mut leaving, rest));
            }
            let known = &known;
            let walked: Vec<Result<Vec<Found>>> = chunks
                .into_par_iter()
                .zip(walkers.par_iter_mut())
                .map(|(chunk, (local, scratch))| {
                    local.clear();
                    let mut out = Vec::with_capacity(chunk.len());
                    for l in chunk {
                        let first = out.len();
                        walk_from(rows, known, local, l, scratch, &mut out)?;
                        local.add(out[first..].iter().map(|f| f.act.as_slice()), rows.q);
                    }
                    Ok(out)
                })
                .collect();
            for w in walked {
                found.extend(w?);
            }
        }
        // the commit, in queue order: a vertex already known (found earlier in this batch, or
        // by its rows) is dropped. A walk checked its finds against what was known when it
        // began, so the first find of a serial round is new. (The ridges are added after:
        // nothing here looks at them.)
        let committed = known.len();
        for (n, f) in found.drain(..).enumerate() {
            let checked = serial && n == 0;
            if !checked && f.act.len() == rows.q && known.has_rows(&f.act) {
                continue;
            }
            if !checked && known.knows(&f.y) {
                continue;
            }
            let id = known.len();
            if id >= MAX_PIVOT_VERTICES {
                return Err(PolytopeError::TooLarge {
                    what: "vertex enumeration".into(),
                    needed: id + 1,
                    limit: MAX_PIVOT_VERTICES,
                });
            }
            known.insert(&f.y, &f.act);
            let slacks = f.slacks.filter(|_| kept < slack_limit);
            if slacks.is_some() {
                kept += 1;
            }
            queue.push_back(Leaving {
                v: id,
                keep_slacks: false,
                inherited: f.pivoted,
                back: Some(f.came_by),
                slacks,
            });
        }
        known.add_ridges(committed);
    }
    Ok(known.into_vertices())
}

/// Appends to `found` the vertices that the edges of one queued vertex lead to and that were
/// not known.
fn walk_from(
    rows: &Rows,
    known: &Known,
    local: &Overlay,
    leaving: Leaving,
    scratch: &mut Scratch,
    found: &mut Vec<Found>,
) -> Result<()> {
    let Leaving {
        v,
        keep_slacks,
        inherited,
        back,
        slacks: mut slack_at_v,
    } = leaving;
    let vert = known.vertex(v);
    // a pivot gives the edges' rows first: their directions are formed below only when an
    // edge is left to walk
    let (mut edges, age, pending) = match inherited.and_then(|(p, age)| Some((p.bases()?, age, p)))
    {
        Some((e, age, p)) => (e, age, Some(p)),
        None => (edges_at(rows, known.active(v))?, 0, None),
    };
    let simple = known.active(v).len() == rows.q && edges.len() == rows.q && edges.all_exact();
    // the edges to walk: all but the one back to the vertex this one was reached from and
    // those whose far end is known by its rows
    let Scratch {
        cands,
        key,
        along,
        spare,
        walked,
        exact,
        dirs,
        along_err,
    } = scratch;
    walked.clear();
    walked.extend(
        (0..edges.len())
            .filter(|&j| back.as_deref() != Some(edges.basis(j)))
            .filter(|&j| known.far_end(v, edges.basis(j)).is_none())
            .filter(|&j| {
                // (the serial walk's overlay is always empty: no hash to compute)
                local.is_empty() || local.far_end(edges.basis(j)).is_none()
            }),
    );
    if walked.is_empty() {
        if let Some(sl) = slack_at_v {
            Scratch::recycle(spare, sl);
        }
        return Ok(());
    }
    if let Some(p) = &pending {
        p.directions(rows, &mut edges);
    }
    #[cfg(test)]
    if age > 0 {
        tests::record_residual(rows, known.active(v), &edges, age);
    }
    // the vertices found along its edges pivot from them
    let edges = std::sync::Arc::new(edges);
    // A·d for every exact direction walked, at once, before any ratio test: the rows are
    // read once per vertex instead of once per edge
    exact.clear();
    exact.extend(walked.iter().copied().filter(|&j| edges.exact(j).is_some()));
    dirs.clear();
    for &j in exact.iter() {
        dirs.extend(edges.exact(j).expect("exact").iter().map(|x| x.hi));
    }
    rows.products(dirs, along, along_err);
    let along = along.as_slice();
    let m = rows.len();
    if !exact.is_empty() && slack_at_v.is_none() {
        slack_at_v = Some(rows.slacks_f64(vert, Scratch::spare(spare)));
    }
    for &j in walked.iter() {
        let basis = edges.basis(j);
        let col = exact.iter().position(|&c| c == j);
        let (hit, line) = match (col, edges.exact(j)) {
            (Some(c), Some(d)) => {
                let sl = slack_at_v.as_deref().expect("the slacks at the vertex");
                let along_d = &along[c * m..(c + 1) * m];
                let Some(hit) = first_hit(rows, along_d, along_err[c], sl, basis, cands, |i| {
                    (rows.slack(i, vert), rows.dot(i, d))
                }) else {
                    return Err(PolytopeError::Unbounded);
                };
                (hit, None)
            }
            _ => {
                let Some((x0, d)) = edge_line(rows, vert, &edges, j) else {
                    continue;
                };
                let Some((k, t)) = ratio_test(rows, &x0, &d, basis) else {
                    return Err(PolytopeError::Unbounded);
                };
                let hit = Hit {
                    row: k,
                    exact: None,
                };
                (hit, Some((x0, d, t)))
            }
        };
        // an edge that did not discover its far end is walked from both ends, so many walks
        // reach a known vertex. A simple vertex is the basic solution of its q active
        // rows, so the walk's rows name it when it is known (before any double-double
        // work); otherwise the point x0 + t·d (double-double, within its rounding of the
        // exact vertex) finds it
        key.clear();
        key.extend_from_slice(basis);
        let at = key.partition_point(|&r| r < hit.row);
        key.insert(at, hit.row);
        if known.has_rows(key) || (!local.is_empty() && local.has_rows(key)) {
            continue;
        }
        let (ahead, alpha, step) = match line {
            Some((x0, d, t)) => (along_line(&x0, &d, t), None, None),
            None => {
                let d = edges.exact(j).expect("an exact edge");
                let (t, rd) = hit.step(|i| (rows.slack(i, vert), rows.dot(i, d)));
                (along_line(vert, d, t), Some(rd), col.map(|c| (c, t)))
            }
        };
        if known.knows(&ahead) {
            continue;
        }
        let entering = hit.row;
        // a far end reached from a simple vertex whose edges are pivoted keeps x0 + t·d as
        // its coordinates when exactly the walk's rows are active there, and pivots its
        // edges in turn; the fresh factorisation every PIVOTS_PER_FACTORISATION vertices
        // recomputes the coordinates as a basic solution too, so neither accumulates
        // rounding along a walk. Otherwise the vertex pays for its basic solution.
        let young = simple && age + 1 < PIVOTS_PER_FACTORISATION;
        let chained = match (young, step) {
            (true, Some((c, t))) => {
                // the slacks at the far end follow from those at v and A·d, O(m)
                let sl = slack_at_v.as_deref().expect("the slacks at the vertex");
                let along_d = &along[c * m..(c + 1) * m];
                let moved =
                    rows.slacks_moved(sl, along_d, along_err[c], t, vert, Scratch::spare(spare));
                match rows.active_given(&ahead, moved, key) {
                    Some((act, sl)) if act == *key => Some((ahead, act, sl)),
                    Some((_, sl)) => {
                        Scratch::recycle(spare, sl);
                        None
                    }
                    None => None,
                }
            }
            _ => None,
        };
        let (y, act, y_slacks, pivot) = match chained {
            Some((y, act, sl)) => (y, act, sl, true),
            None => {
                let Some(y) = rows.basic_solution(key) else {
                    continue;
                };
                if known.knows(&y) {
                    continue;
                }
                let Some((act, sl)) = rows.active_if_feasible_on(&y, key, Scratch::spare(spare))
                else {
                    continue; // the edge's line leaves the set before it reaches y
                };
                if act.len() == rows.q && act != *key && known.has_rows(&act) {
                    // (the commit trusts a serial round's first find to be new)
                    Scratch::recycle(spare, sl);
                    continue;
                }
                // no pivot: when the chained point x0 + t·d failed its test, the rows were
                // right but the pivoted direction may have drifted, and a fresh
                // factorisation of this vertex's edges starts a new chain
                (y, act, sl, false)
            }
        };
        // (a pivot leaves a simple vertex along an exact edge, whose aₖ·d the walk has)
        let pivoted = alpha.filter(|_| pivot).map(|alpha| {
            let p = Pivot {
                from: std::sync::Arc::clone(&edges),
                j,
                k: entering,
                alpha,
            };
            (p, age + 1)
        });
        let slacks = if keep_slacks {
            Some(y_slacks)
        } else {
            Scratch::recycle(spare, y_slacks);
            None
        };
        found.push(Found {
            y,
            act,
            slacks,
            pivoted,
            came_by: basis.to_vec(),
        });
    }
    if let Some(sl) = slack_at_v {
        Scratch::recycle(spare, sl);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::venum::centre::interior_point;
    use std::sync::Mutex;

    /// The worst residual |aᵣ·dᵢ + δᵣᵢ| / (‖aᵣ‖‖dᵢ‖_∞) of pivoted directions met by any walk
    /// of this test binary, how many vertices were checked, and the oldest chain seen.
    static PIVOTED: Mutex<(f64, usize, usize)> = Mutex::new((0.0, 0, 0));

    /// Called by `walk_from` on every vertex whose edges a pivot gave.
    pub(super) fn record_residual(
        rows: &Rows,
        act: &[usize],
        edges: &super::super::edges::Edges,
        age: usize,
    ) {
        let mut worst = 0.0_f64;
        for j in 0..edges.len() {
            let Some(d) = edges.exact(j) else { continue };
            let dn = d.iter().fold(0.0_f64, |m, x| m.max(x.hi.abs()));
            for &r in act {
                let mut t = rows.dot(r, d);
                if !edges.basis(j).contains(&r) {
                    t += Dd::from(1.0);
                }
                worst = worst.max(t.to_f64().abs() / (rows.norm[r] * dn));
            }
        }
        let mut p = PIVOTED.lock().expect("the residual record");
        *p = (p.0.max(worst), p.1 + 1, p.2.max(age));
    }

    #[test]
    fn pivoted_directions_keep_a_small_residual() {
        // PIVOTS_PER_FACTORISATION rests on this: chains of pivots as long as the walks' own
        // leave the directions' residual far below PIVOT_ACTIVE_TOL
        for name in [
            "rounded_6d_9pts_6001",
            "rounded_6d_9pts_6013",
            "rounded_5d_11pts_5015",
            "rounded_4d_60pts_4000",
        ] {
            let (rows, c) = fixture(name);
            walk_in_batches(&rows, &c, 1).expect("the walk");
        }
        let (worst, checked, oldest) = *PIVOTED.lock().expect("the residual record");
        assert!(checked > 1000, "{checked} pivoted vertices");
        assert!(oldest >= 8, "the oldest chain is {oldest} pivots");
        assert!(
            worst <= 1e-20,
            "residual {worst:e} after up to {oldest} pivots"
        );
    }

    /// A rounded fixture's rows (row-major) and an interior point.
    fn fixture(name: &str) -> (Rows, Vec<f64>) {
        let path = format!(
            "{}/tests/fixtures/rounded/{name}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("JSON");
        let q = v["dim"].as_u64().expect("dim") as usize;
        let numbers = |x: &serde_json::Value| -> Vec<f64> {
            x.as_array()
                .expect("an array")
                .iter()
                .map(|n| n.as_f64().expect("a number"))
                .collect()
        };
        let a: Vec<f64> = v["h"]["a"]
            .as_array()
            .expect("rows")
            .iter()
            .flat_map(numbers)
            .collect();
        let b = numbers(&v["h"]["b"]);
        let unit: Vec<(usize, DVector<f64>, f64)> = a
            .chunks_exact(q)
            .zip(&b)
            .enumerate()
            .map(|(i, (r, &bi))| {
                let r = DVector::from_column_slice(r);
                let n = r.norm();
                (i, r / n, bi / n)
            })
            .collect();
        let (c, radius) = interior_point(&unit, q).expect("an interior point");
        assert!(radius > 0.0, "{name}: radius {radius}");
        let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        (Rows::new(a, b, q, scale), c.iter().copied().collect())
    }

    #[test]
    fn batches_give_the_serial_walk_bit_for_bit() {
        // batches of 7 leave uneven chunks; BATCH is what large inputs use. Every vertex, its
        // coordinates to the bit and its active rows, must be the serial walk's, in order
        for name in [
            "rounded_4d_60pts_4000",
            "rounded_3d_60pts_3002",
            "rounded_6d_9pts_6001",
        ] {
            let (rows, c) = fixture(name);
            let (verts, active) = walk_in_batches(&rows, &c, 1).expect("the serial walk");
            assert!(active.len() > 100, "{name}: {} vertices", active.len());
            assert_eq!(verts.len(), active.len() * rows.q, "{name}");
            for batch in [7, BATCH] {
                let (v2, a2) = walk_in_batches(&rows, &c, batch).expect("the batched walk");
                assert_eq!(verts.len(), v2.len(), "{name}, batch {batch}");
                assert_eq!(active, a2, "{name}, batch {batch}");
                for (x, y) in verts.chunks_exact(rows.q).zip(v2.chunks_exact(rows.q)) {
                    let same = x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
                    assert!(same, "{name}, batch {batch}: {x:?} against {y:?}");
                }
            }
        }
    }
}
