//! Elimination orders of the section's nodes for the warping matrix E: the sweep along the
//! section's longer side, whose narrow envelope suits small sections ([`super::skyline`]),
//! and the geometric nested dissection of the node graph, a fill-reducing order for large
//! meshes (George 1973, "Nested dissection of a
//! regular finite element mesh", SIAM J. Numer. Anal. 10, 345–363).
//!
//! A set of nodes is split at the median of their coordinate along the longer side of its
//! bounding box; the nodes of one half with a neighbour in the other (the smaller of the two
//! such boundaries) form a separator that no edge crosses. Both remaining parts are ordered
//! the same way, then the separator last, so that eliminating a part never fills the other.
//! On a 2D mesh of N nodes the factor then has O(N log N) entries and costs O(N^1.5) flops,
//! less than minimum degree orders reach on large meshes.

/// The nodes sorted by their coordinate along the longer side of the section's bounding
/// box (ties by the other coordinate): the rows of E then reach back only across the width
/// of the section.
pub fn sweep_order(coords: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..coords.len()).collect();
    let axis = longer_axis(coords, &order);
    order.sort_unstable_by(|&a, &b| {
        let (pa, pb) = (coords[a], coords[b]);
        pa[axis]
            .total_cmp(&pb[axis])
            .then(pa[1 - axis].total_cmp(&pb[1 - axis]))
    });
    order
}

/// Sets of at most this many nodes are not split further (kept in their current order).
const LEAF: usize = 16;

/// The node graph: the neighbours of node a (other than a) are
/// `adj[adj_ptr[a]..adj_ptr[a + 1]]`.
pub struct NodeGraph<'a> {
    /// Node coordinates (x2, x3).
    pub coords: &'a [[f64; 2]],
    /// Offsets into `adj`.
    pub adj_ptr: &'a [usize],
    /// Neighbour lists.
    pub adj: &'a [usize],
}

/// The nested-dissection order of the nodes (old node index at each new position).
pub fn nested_dissection(graph: &NodeGraph) -> Vec<usize> {
    let n = graph.coords.len();
    let mut order: Vec<usize> = (0..n).collect();
    // how far each node's neighbours lie along x2 and x3
    let reach = (0..n)
        .map(|a| {
            let x = graph.coords[a];
            graph.adj[graph.adj_ptr[a]..graph.adj_ptr[a + 1]]
                .iter()
                .fold([0.0f64; 2], |r, &m| {
                    let y = graph.coords[m];
                    [r[0].max((y[0] - x[0]).abs()), r[1].max((y[1] - x[1]).abs())]
                })
        })
        .collect();
    let mut dissection = Dissection {
        graph,
        reach,
        label: vec![0; n],
        next_label: 1,
    };
    dissection.order(&mut order);
    order
}

/// The recursion's state: `label[a]` marks which half of the set being split node a is in;
/// every split draws two fresh labels, so nodes outside the set never match.
struct Dissection<'g, 'a> {
    graph: &'g NodeGraph<'a>,
    /// The largest distance along x2 and x3 from each node to a neighbour: a node farther
    /// than that from the splitting line has no neighbour across it.
    reach: Vec<[f64; 2]>,
    label: Vec<u32>,
    next_label: u32,
}

impl Dissection<'_, '_> {
    /// Rearranges `set` into its elimination order.
    fn order(&mut self, set: &mut [usize]) {
        if set.len() <= LEAF {
            return;
        }
        let coords = self.graph.coords;
        let axis = longer_axis(coords, set);
        // the nodes below the median coordinate, then the others: nodes on one line of
        // the mesh (equal coordinates) stay on one side
        let half = set.len() / 2;
        set.select_nth_unstable_by(half, |&a, &b| coords[a][axis].total_cmp(&coords[b][axis]));
        let median = coords[set[half]][axis];
        let mut mid = partition(set, |a| coords[a][axis] < median);
        if mid == 0 {
            mid = partition(set, |a| coords[a][axis] <= median);
        }
        if mid == 0 || mid == set.len() {
            return;
        }
        let (left, right) = (self.next_label, self.next_label + 1);
        self.next_label += 2;
        for &a in &set[..mid] {
            self.label[a] = left;
        }
        for &a in &set[mid..] {
            self.label[a] = right;
        }
        // each half's boundary: its nodes with a neighbour in the other half
        let split = (axis, median);
        let boundary_left = self.partition_boundary(&mut set[..mid], right, split);
        let boundary_right = self.partition_boundary(&mut set[mid..], left, split);
        let len = set.len();
        let (first, second, separator) = if boundary_left <= boundary_right {
            // undo the right half's partition: it is not the separator
            // (its order within the half does not matter), and move the left boundary last
            let kept = mid - boundary_left;
            set[kept..].rotate_left(boundary_left);
            (kept, len - boundary_left - kept, boundary_left)
        } else {
            (mid, len - mid - boundary_right, boundary_right)
        };
        if first == 0 || second == 0 {
            // no split: one side is all boundary (a set too small or too connected)
            return;
        }
        debug_assert_eq!(first + second + separator, len);
        let (a, rest) = set.split_at_mut(first);
        self.order(a);
        self.order(&mut rest[..second]);
    }

    /// Moves the nodes of `half` with a neighbour labelled `other` to its end; their count.
    /// Only nodes within their reach of the splitting line `split` (axis, coordinate) can
    /// have one.
    fn partition_boundary(&self, half: &mut [usize], other: u32, split: (usize, f64)) -> usize {
        let (g, (axis, line)) = (self.graph, split);
        let mut end = half.len();
        let mut i = 0;
        while i < end {
            let a = half[i];
            let on_boundary = (g.coords[a][axis] - line).abs() <= self.reach[a][axis]
                && g.adj[g.adj_ptr[a]..g.adj_ptr[a + 1]]
                    .iter()
                    .any(|&m| self.label[m] == other);
            if on_boundary {
                end -= 1;
                half.swap(i, end);
            } else {
                i += 1;
            }
        }
        half.len() - end
    }
}

/// The coordinate (0: x2, 1: x3) along which the nodes of `set` spread farther.
fn longer_axis(coords: &[[f64; 2]], set: &[usize]) -> usize {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for &a in set {
        for d in 0..2 {
            lo[d] = lo[d].min(coords[a][d]);
            hi[d] = hi[d].max(coords[a][d]);
        }
    }
    usize::from(hi[1] - lo[1] > hi[0] - lo[0])
}

/// Moves the entries of `set` that satisfy `pred` to its front; their count.
fn partition(set: &mut [usize], pred: impl Fn(usize) -> bool) -> usize {
    let mut k = 0;
    for i in 0..set.len() {
        if pred(set[i]) {
            set.swap(i, k);
            k += 1;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 4-neighbour graph of an `nx` × `ny` grid of unit spacing, node a = i + nx j.
    fn grid(nx: usize, ny: usize) -> (Vec<[f64; 2]>, Vec<usize>, Vec<usize>) {
        let coords = (0..nx * ny)
            .map(|a| [(a % nx) as f64, (a / nx) as f64])
            .collect();
        let mut adj_ptr = vec![0];
        let mut adj = Vec::new();
        for a in 0..nx * ny {
            let (i, j) = (a % nx, a / nx);
            if i > 0 {
                adj.push(a - 1);
            }
            if i + 1 < nx {
                adj.push(a + 1);
            }
            if j > 0 {
                adj.push(a - nx);
            }
            if j + 1 < ny {
                adj.push(a + nx);
            }
            adj_ptr.push(adj.len());
        }
        (coords, adj_ptr, adj)
    }

    /// The nested-dissection order of a graph, checked to be a permutation of its nodes.
    fn permutation(coords: &[[f64; 2]], adj_ptr: &[usize], adj: &[usize]) -> Vec<usize> {
        let order = nested_dissection(&NodeGraph {
            coords,
            adj_ptr,
            adj,
        });
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(
            sorted,
            (0..coords.len()).collect::<Vec<_>>(),
            "a permutation"
        );
        order
    }

    #[test]
    fn the_last_nodes_are_a_grid_line_that_separates_the_parts() {
        // 9 × 5 grid: split across x (the longer side) below the median x = 4, so that the
        // column x = 3 (5 nodes, the smaller boundary: ties go to the left side) comes last
        let (coords, adj_ptr, adj) = grid(9, 5);
        let order = permutation(&coords, &adj_ptr, &adj);
        let separator = &order[40..];
        assert!(
            separator.iter().all(|&a| coords[a][0] == 3.0),
            "{separator:?}"
        );
        // the parts before it: x < 3 (15 nodes), then x > 3 (25), with no edge between
        let (first, second) = order[..40].split_at(15);
        assert!(first.iter().all(|&a| coords[a][0] < 3.0));
        assert!(second.iter().all(|&a| coords[a][0] > 3.0));
        for &a in first {
            assert!(adj[adj_ptr[a]..adj_ptr[a + 1]]
                .iter()
                .all(|m| !second.contains(m)));
        }
    }

    #[test]
    fn a_chain_of_nodes_on_one_line_is_ordered_completely() {
        // all nodes share x3: every split is along x2 and each separator is one node
        let n: usize = 40;
        let coords: Vec<[f64; 2]> = (0..n).map(|a| [a as f64, 0.0]).collect();
        let mut adj_ptr = vec![0];
        let mut adj = Vec::new();
        for a in 0..n {
            adj.extend((a.saturating_sub(1)..(a + 2).min(n)).filter(|&m| m != a));
            adj_ptr.push(adj.len());
        }
        let order = permutation(&coords, &adj_ptr, &adj);
        // the median x2 = 20: the left boundary is node 19, ordered last
        assert_eq!(order[n - 1], 19);
    }
}
