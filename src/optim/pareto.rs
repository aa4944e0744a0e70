//! Pareto utilities (all objectives minimised): dominance, fast non-dominated sorting
//! (Deb et al. 2002 for general M; an O(N log N) sweep for M = 2 after Jensen 2003), exact 2-D
//! hypervolume and hypervolume contributions, crowding distance (Deb et al. 2002), greedy
//! least-contributor reduction of a front (Igel, Hansen & Roth 2007, §3), and the
//! non-dominated union of several populations.
//!
//! **Ties and duplicates.** `a` dominates `b` iff `a ≤ b` componentwise and `a ≠ b`; equal
//! vectors (duplicates) never dominate each other, so they share a front. Fronts list their
//! indices in ascending order. A duplicated point has hypervolume contribution 0 (removing one
//! copy leaves the dominated region unchanged). NaN must not appear (the optimisers map
//! non-finite objectives to finite penalties first, see [`super::constraints`]).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// `a` Pareto-dominates `b` (minimisation): no worse in every objective, better in one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            better = true;
        }
    }
    better
}

/// Fast non-dominated sorting: the fronts `F_1, F_2, …` as index lists (each ascending).
/// Dispatches on the number of objectives: M = 1 by sorting, M = 2 by the O(N log N) sweep
/// [`non_dominated_sort_2d`], otherwise Deb et al. 2002's O(M N²) algorithm.
pub fn non_dominated_sort<P: AsRef<[f64]>>(points: &[P]) -> Vec<Vec<usize>> {
    if points.is_empty() {
        return Vec::new();
    }
    match points[0].as_ref().len() {
        1 => {
            let mut idx: Vec<usize> = (0..points.len()).collect();
            idx.sort_by(|&a, &b| points[a].as_ref()[0].total_cmp(&points[b].as_ref()[0]));
            let mut fronts: Vec<Vec<usize>> = Vec::new();
            let mut last = f64::NAN;
            for i in idx {
                let v = points[i].as_ref()[0];
                if fronts.is_empty() || v != last {
                    fronts.push(Vec::new());
                    last = v;
                }
                fronts.last_mut().unwrap().push(i);
            }
            for f in &mut fronts {
                f.sort_unstable();
            }
            fronts
        }
        2 => non_dominated_sort_2d(points),
        _ => non_dominated_sort_general(points),
    }
}

/// Deb et al. 2002's fast non-dominated sorting, O(M N²) time, any M.
pub fn non_dominated_sort_general<P: AsRef<[f64]>>(points: &[P]) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut dominated_by_count = vec![0usize; n];
    let mut dominates_list: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (points[i].as_ref(), points[j].as_ref());
            if dominates(a, b) {
                dominates_list[i].push(j);
                dominated_by_count[j] += 1;
            } else if dominates(b, a) {
                dominates_list[j].push(i);
                dominated_by_count[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by_count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates_list[i] {
                dominated_by_count[j] -= 1;
                if dominated_by_count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Non-dominated sorting for two objectives in O(N log N): points are swept in lexicographic
/// order of (f1, f2); each front is represented by its last point, and the key (f2, f1) of the
/// last points is non-decreasing over the fronts, so the front of a new point is found by binary
/// search (the first front whose last point does not dominate it).
pub fn non_dominated_sort_2d<P: AsRef<[f64]>>(points: &[P]) -> Vec<Vec<usize>> {
    let f = |i: usize| {
        let p = points[i].as_ref();
        (p[0], p[1])
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (f(a), f(b));
        a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1))
    });
    // key of the last point of each front: (f2, f1); a front dominates p iff key < key(p).
    let mut last: Vec<(f64, f64)> = Vec::new();
    let mut fronts: Vec<Vec<usize>> = Vec::new();
    for i in order {
        let (f1, f2) = f(i);
        let key = (f2, f1);
        let k = last.partition_point(|&(a2, a1)| {
            a2.total_cmp(&key.0).then(a1.total_cmp(&key.1)) == Ordering::Less
        });
        if k == fronts.len() {
            fronts.push(vec![i]);
            last.push(key);
        } else {
            fronts[k].push(i);
            last[k] = key;
        }
    }
    for fr in &mut fronts {
        fr.sort_unstable();
    }
    fronts
}

/// The front number (0 = non-dominated) of every point, from `fronts`.
pub fn ranks_from_fronts(fronts: &[Vec<usize>], n: usize) -> Vec<usize> {
    let mut r = vec![usize::MAX; n];
    for (k, fr) in fronts.iter().enumerate() {
        for &i in fr {
            r[i] = k;
        }
    }
    r
}

/// Exact hypervolume (area) dominated by `points` and bounded by `reference` (2 objectives).
/// Points that do not strictly dominate the reference in both objectives add nothing.
pub fn hypervolume_2d<P: AsRef<[f64]>>(points: &[P], reference: [f64; 2]) -> f64 {
    let mut pts: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.as_ref()[0], p.as_ref()[1]))
        .filter(|&(a, b)| a < reference[0] && b < reference[1])
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut hv = 0.0;
    let mut cur = reference[1];
    for (a, b) in pts {
        if b < cur {
            hv += (reference[0] - a) * (cur - b);
            cur = b;
        }
    }
    hv
}

/// Exact hypervolume contribution `HV(S) − HV(S \ {p})` of every point (2 objectives) with
/// respect to `reference`, in O(N log N). Dominated points, duplicated points and points outside
/// the reference box contribute 0; points that a point dominates reduce its contribution.
pub fn contributions_2d<P: AsRef<[f64]>>(points: &[P], reference: [f64; 2]) -> Vec<f64> {
    let n = points.len();
    let f = |i: usize| (points[i].as_ref()[0], points[i].as_ref()[1]);
    let mut idx: Vec<usize> = (0..n)
        .filter(|&i| {
            let (a, b) = f(i);
            a < reference[0] && b < reference[1]
        })
        .collect();
    idx.sort_by(|&a, &b| {
        let (a, b) = (f(a), f(b));
        a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1))
    });
    // Strictly non-dominated values (f1 ascending, f2 descending), with whether the value is
    // unique: a duplicated value contributes 0 in every copy but still bounds its neighbours.
    let mut front: Vec<(usize, bool)> = Vec::new();
    let mut cur = f64::INFINITY;
    let mut k = 0;
    while k < idx.len() {
        let mut e = k + 1;
        while e < idx.len() && f(idx[e]) == f(idx[k]) {
            e += 1;
        }
        let (_, b) = f(idx[k]);
        if b < cur {
            cur = b;
            front.push((idx[k], e - k == 1));
        }
        k = e;
    }
    // Exclusive box of each unique front point: [a, right) × [b, up). Points that the front
    // point dominates can cut into it; boxes are disjoint, so each dominated point falls into
    // at most one (the front point with the largest f1 ≤ its f1).
    let bounds: Vec<(f64, f64)> = (0..front.len())
        .map(|pos| {
            let right = if pos + 1 < front.len() {
                f(front[pos + 1].0).0
            } else {
                reference[0]
            };
            let up = if pos > 0 {
                f(front[pos - 1].0).1
            } else {
                reference[1]
            };
            (right, up)
        })
        .collect();
    let mut inside: Vec<Vec<[f64; 2]>> = vec![Vec::new(); front.len()];
    for &i in &idx {
        let (a, b) = f(i);
        let pos = front.partition_point(|&(j, _)| f(j).0 <= a);
        if pos == 0 {
            continue;
        }
        let pos = pos - 1;
        let (pa, pb) = f(front[pos].0);
        if (pa, pb) == (a, b) {
            continue;
        }
        if b < bounds[pos].1 && pb <= b {
            inside[pos].push([a, b]);
        }
    }
    let mut out = vec![0.0; n];
    for (pos, &(j, unique)) in front.iter().enumerate() {
        if !unique {
            continue;
        }
        let (a, b) = f(j);
        let (right, up) = bounds[pos];
        out[j] = (right - a) * (up - b) - hypervolume_2d(&inside[pos], [right, up]);
    }
    out
}

/// Crowding distance (Deb et al. 2002, §III-B) of the members `front` of `points`, aligned with
/// `front`. Per objective, members are ordered by (value, index); the two ends get `+∞`,
/// interior members add the normalised gap between their neighbours. An objective with zero
/// range adds nothing. Duplicates get the distances of their positions in that order.
pub fn crowding_distance<P: AsRef<[f64]>>(points: &[P], front: &[usize]) -> Vec<f64> {
    let k = front.len();
    let mut d = vec![0.0; k];
    if k == 0 {
        return d;
    }
    let m = points[front[0]].as_ref().len();
    let mut order: Vec<usize> = (0..k).collect();
    for obj in 0..m {
        let v = |p: usize| points[front[p]].as_ref()[obj];
        order.sort_by(|&a, &b| v(a).total_cmp(&v(b)).then(front[a].cmp(&front[b])));
        let (lo, hi) = (v(order[0]), v(order[k - 1]));
        d[order[0]] = f64::INFINITY;
        d[order[k - 1]] = f64::INFINITY;
        let range = hi - lo;
        if range.is_nan() || range <= 0.0 {
            continue;
        }
        for w in 1..k.saturating_sub(1) {
            d[order[w]] += (v(order[w + 1]) - v(order[w - 1])) / range;
        }
    }
    d
}

/// Reference used for hypervolume contributions inside MO-CMA-ES selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HvReference {
    /// The two extreme members of the front (least f1, least f2) get an infinite contribution,
    /// so they are removed last; interior contributions need no reference point. Beware: with
    /// the box penalty, a point clipped onto a bound can stay an "extreme" of the penalised
    /// front for ever however poor its other objective (seen on ZDT1), so this is an option only.
    KeepExtremes,
    /// The front's componentwise worst point plus `margin` (> 0) in every objective.
    /// In 2-D the optimal interior of a μ-distribution does not depend on the reference point
    /// once both extremes are included (the area between the extremes telescopes), and with a
    /// margin of 1 the extremes of the ZDT/DTLZ2 optimal distributions are included (Auger,
    /// Bader, Brockhoff & Zitzler 2009's slope conditions), so this targets the same
    /// distribution as a far reference such as (11, 11).
    NadirPlusMargin(f64),
}

impl Default for HvReference {
    /// `NadirPlusMargin(1.0)` (our choice; see the variants).
    fn default() -> Self {
        Self::NadirPlusMargin(1.0)
    }
}

#[derive(Debug, PartialEq)]
struct HeapEntry {
    c: f64,
    id: usize,
    version: u32,
}
impl Eq for HeapEntry {}
impl Ord for HeapEntry {
    /// Max-heap order: the smallest contribution first, among equal ones the largest id.
    fn cmp(&self, o: &Self) -> Ordering {
        o.c.total_cmp(&self.c).then(self.id.cmp(&o.id))
    }
}
impl PartialOrd for HeapEntry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The members of `front` sorted by (f1, f2, index), and the reference point to use.
fn sorted_front<P: AsRef<[f64]>>(
    points: &[P],
    front: &[usize],
    reference: HvReference,
) -> (Vec<usize>, Option<[f64; 2]>) {
    let f = |i: usize| (points[i].as_ref()[0], points[i].as_ref()[1]);
    let mut order = front.to_vec();
    order.sort_by(|&a, &b| {
        let (x, y) = (f(a), f(b));
        x.0.total_cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then(a.cmp(&b))
    });
    let r = match reference {
        HvReference::KeepExtremes => None,
        HvReference::NadirPlusMargin(m) => {
            let mut r = [f64::NEG_INFINITY; 2];
            for &i in front {
                r[0] = r[0].max(f(i).0);
                r[1] = r[1].max(f(i).1);
            }
            Some([r[0] + m, r[1] + m])
        }
    };
    (order, r)
}

/// Contribution of the member at sorted position `pos` given its live neighbours.
fn contribution_at<P: AsRef<[f64]>>(
    points: &[P],
    order: &[usize],
    pos: usize,
    prev: Option<usize>,
    next: Option<usize>,
    r: Option<[f64; 2]>,
) -> f64 {
    let p = points[order[pos]].as_ref();
    let right = match (next, r) {
        (Some(q), _) => points[order[q]].as_ref()[0],
        (None, Some(r)) => r[0],
        (None, None) => return f64::INFINITY,
    };
    let up = match (prev, r) {
        (Some(q), _) => points[order[q]].as_ref()[1],
        (None, Some(r)) => r[1],
        (None, None) => return f64::INFINITY,
    };
    (right - p[0]) * (up - p[1])
}

/// Hypervolume contributions of the members of a mutually non-dominated 2-D `front` (aligned
/// with `front`), with the selection reference rule `reference`.
pub fn front_contributions_2d<P: AsRef<[f64]>>(
    points: &[P],
    front: &[usize],
    reference: HvReference,
) -> Vec<f64> {
    let (order, r) = sorted_front(points, front, reference);
    let k = order.len();
    let mut by_id = std::collections::HashMap::with_capacity(k);
    for pos in 0..k {
        let prev = pos.checked_sub(1);
        let next = if pos + 1 < k { Some(pos + 1) } else { None };
        by_id.insert(
            order[pos],
            contribution_at(points, &order, pos, prev, next, r),
        );
    }
    front.iter().map(|i| by_id[i]).collect()
}

/// Greedy reduction of a mutually non-dominated 2-D `front` to `keep` members by repeatedly
/// removing the least hypervolume contributor (Igel, Hansen & Roth 2007, eq. 5), recomputing
/// contributions after every removal. Removing a point changes only its two neighbours'
/// contributions, so a doubly linked list over the sorted front plus a lazy binary heap gives
/// O(N log N). Ties in contribution remove the largest index first. Returns the kept indices
/// in ascending order.
pub fn greedy_reduce_2d<P: AsRef<[f64]>>(
    points: &[P],
    front: &[usize],
    keep: usize,
    reference: HvReference,
) -> Vec<usize> {
    let k = front.len();
    if keep >= k {
        let mut v = front.to_vec();
        v.sort_unstable();
        return v;
    }
    let (order, r) = sorted_front(points, front, reference);
    let mut prev: Vec<Option<usize>> = (0..k).map(|p| p.checked_sub(1)).collect();
    let mut next: Vec<Option<usize>> = (0..k)
        .map(|p| if p + 1 < k { Some(p + 1) } else { None })
        .collect();
    let mut version = vec![0u32; k];
    let mut alive = vec![true; k];
    let mut heap = BinaryHeap::with_capacity(2 * k);
    for pos in 0..k {
        let c = contribution_at(points, &order, pos, prev[pos], next[pos], r);
        heap.push(HeapEntry {
            c,
            id: order[pos],
            version: 0,
        });
    }
    let mut pos_of = vec![usize::MAX; points.len()];
    for (pos, &id) in order.iter().enumerate() {
        pos_of[id] = pos;
    }
    let mut remaining = k;
    while remaining > keep {
        let e = heap.pop().expect("heap holds every live member");
        let pos = pos_of[e.id];
        if !alive[pos] || e.version != version[pos] {
            continue;
        }
        alive[pos] = false;
        remaining -= 1;
        let (p, q) = (prev[pos], next[pos]);
        if let Some(p) = p {
            next[p] = q;
        }
        if let Some(q) = q {
            prev[q] = p;
        }
        for nb in [p, q].into_iter().flatten() {
            version[nb] += 1;
            let c = contribution_at(points, &order, nb, prev[nb], next[nb], r);
            heap.push(HeapEntry {
                c,
                id: order[nb],
                version: version[nb],
            });
        }
    }
    let mut kept: Vec<usize> = (0..k).filter(|&p| alive[p]).map(|p| order[p]).collect();
    kept.sort_unstable();
    kept
}

/// The non-dominated union of several populations: `(set, index)` of every member of the
/// union's first front, in input order; of identical objective vectors only the first
/// occurrence is kept.
pub fn non_dominated_union<P: AsRef<[f64]>>(sets: &[&[P]]) -> Vec<(usize, usize)> {
    let mut flat: Vec<&[f64]> = Vec::new();
    let mut origin = Vec::new();
    for (s, set) in sets.iter().enumerate() {
        for (i, p) in set.iter().enumerate() {
            flat.push(p.as_ref());
            origin.push((s, i));
        }
    }
    let fronts = non_dominated_sort(&flat);
    let Some(first) = fronts.first() else {
        return Vec::new();
    };
    let mut out: Vec<usize> = Vec::new();
    for &i in first {
        if !out.iter().any(|&j| flat[j] == flat[i]) {
            out.push(i);
        }
    }
    out.into_iter().map(|i| origin[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_sort_with_duplicates() {
        let p = vec![
            vec![1.0, 2.0],
            vec![2.0, 1.0],
            vec![1.0, 2.0],
            vec![2.0, 2.0],
            vec![3.0, 3.0],
            vec![1.0, 3.0],
        ];
        let f = non_dominated_sort(&p);
        assert_eq!(f, vec![vec![0, 1, 2], vec![3, 5], vec![4]]);
        assert_eq!(non_dominated_sort_general(&p), f);
    }

    #[test]
    fn hypervolume_and_contributions() {
        let p = vec![
            vec![1.0, 3.0],
            vec![2.0, 2.0],
            vec![3.0, 1.0],
            vec![2.0, 2.0],
        ];
        assert_eq!(hypervolume_2d(&p, [4.0, 4.0]), 3.0 + 2.0 + 1.0);
        assert_eq!(contributions_2d(&p, [4.0, 4.0]), vec![1.0, 0.0, 1.0, 0.0]);
        let kept = greedy_reduce_2d(&p, &[0, 1, 2, 3], 3, HvReference::KeepExtremes);
        assert_eq!(kept, vec![0, 1, 2]);
    }

    #[test]
    fn crowding_ends_are_infinite() {
        let p = vec![vec![0.0, 1.0], vec![0.5, 0.5], vec![1.0, 0.0]];
        let d = crowding_distance(&p, &[0, 1, 2]);
        assert!(d[0].is_infinite() && d[2].is_infinite());
        assert!((d[1] - 2.0).abs() < 1e-12);
    }
}
