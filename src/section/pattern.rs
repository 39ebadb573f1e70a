//! The structure of the warping matrix E in its elimination order, built node by node: the
//! lower triangle's column offsets, the elimination tree with the column counts of its
//! Cholesky factor, and a pattern with the elimination reach of its upper triangle.
//!
//! E couples the free warping dofs of two nodes wherever they share an element, all the
//! components of one group with each other (w1, w2, w3; or, decoupled, w1 and (w2, w3)
//! apart), and a node's free dofs of a group are numbered in a row. So they are
//! *indistinguishable*: each couples to the same dofs (George & Liu 1981, "Computer solution
//! of large sparse positive definite systems", §5.6; Ashcraft 1995, "Compressed graphs and
//! the minimum degree algorithm", SIAM J. Sci. Comput. 16, 1404–1411), and the factor's
//! structure follows from the node graph's, whose entries are some nine times fewer (w: the
//! node's free dofs in the group, numbered r₀ … r₀ + w − 1):
//! - the elimination tree chains a node's dofs, r₀ → r₀ + 1 → … → r₀ + w − 1, and the last
//!   one's parent is the first dof of the node's parent in the node graph's tree;
//! - the column count (the diagonal included) of its t-th dof is (w − t) + Σ w(q), the sum
//!   over the nodes q below it in the node factor's column of its node.
//!
//! The node tree and weighted counts come from the node graph's upper triangle by the walk
//! of Liu's row-subtree characterisation (Liu 1990, "The role of elimination trees in sparse
//! factorization", SIAM J. Matrix Anal. Appl. 11, 134–172, §3): for each node p, from each
//! neighbour q < p up the tree until a node already met for p, each met node gaining p's
//! weight in its count; a root met is given p as its parent. The walk visits every entry of
//! the node factor once, against the dofs' walk over every entry of L (151 MB for the
//! 181 799 unknowns of a 20 000-Q8 section).
//!
//! The supernodes' row patterns are the rows of L, and row c of L is the elimination reach
//! of column c of the upper triangle: the columns on the tree's paths from its entries up to
//! c (Liu 1990, §3). A path from a node's first dof runs through all its dofs, so the first
//! dof of each neighbour node stands for all of that node's dofs: [`Layout::reach`] holds
//! those alone, some w times fewer entries than the upper triangle (checked against it in
//! the tests of `warping`), and is all the supernodal analysis reads of the pattern.

use super::supernodal::{EliminationTree, Pattern};

/// Why a mesh has no layout.
#[derive(Clone, Debug, PartialEq)]
pub struct TooLarge(pub String);

/// A node's free dofs of one group: their components (ascending) and number.
#[derive(Clone, Copy, Default)]
struct Dofs {
    comps: [usize; 3],
    count: usize,
}

impl Dofs {
    fn iter(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.comps[..self.count].iter().copied().enumerate()
    }
}

/// E's structure in an elimination order of the nodes: the free dofs of each group in the
/// order of the nodes, each node's in a row, and the node graph in that order.
pub struct Layout {
    n: usize,
    n_nodes: usize,
    /// `first[g * n_nodes + p]`: the row of the first free dof of group g of the node at
    /// position p.
    first: Vec<usize>,
    /// `dofs[g * n_nodes + p]`: those dofs.
    dofs: Vec<Dofs>,
    /// The positions of the neighbours of the node at position p (itself included),
    /// ascending: `adj[adj_ptr[p]..adj_ptr[p + 1]]` (u32: a million of them for a
    /// 20 000-Q8 section).
    adj_ptr: Vec<usize>,
    adj: Vec<u32>,
    /// The row of each free dof.
    row: Vec<usize>,
}

impl Layout {
    /// The layout of the nodes in the order `perm` (old index at each new position), with
    /// the groups of components `groups`, the free-dof number of each dof `free`
    /// (`usize::MAX` pinned) and the upper node adjacency (`nbr` of node a: its neighbours
    /// m ≥ a, itself included).
    pub fn new(
        perm: &[usize],
        groups: &[&[usize]],
        free: &[usize],
        n_free: usize,
        (nbr_ptr, nbr): (&[usize], &[usize]),
    ) -> Result<Self, TooLarge> {
        let n_nodes = perm.len();
        if u32::try_from(n_nodes).is_err() {
            return Err(TooLarge(format!("{n_nodes} nodes, at most {}", u32::MAX)));
        }
        let mut position = vec![0; n_nodes];
        for (p, &a) in perm.iter().enumerate() {
            position[a] = p;
        }
        let mut first = Vec::with_capacity(groups.len() * n_nodes);
        let mut dofs = Vec::with_capacity(groups.len() * n_nodes);
        let mut row = vec![usize::MAX; n_free];
        let mut next = 0;
        for comps in groups {
            for &a in perm {
                first.push(next);
                let mut d = Dofs::default();
                for &i in *comps {
                    let f = free[3 * a + i];
                    if f != usize::MAX {
                        row[f] = next;
                        next += 1;
                        d.comps[d.count] = i;
                        d.count += 1;
                    }
                }
                dofs.push(d);
            }
        }
        // the full adjacency by position, each list sorted
        let mut adj_ptr = vec![0; n_nodes + 1];
        for a in 0..n_nodes {
            for &m in &nbr[nbr_ptr[a]..nbr_ptr[a + 1]] {
                adj_ptr[position[a] + 1] += 1;
                if m != a {
                    adj_ptr[position[m] + 1] += 1;
                }
            }
        }
        for p in 0..n_nodes {
            adj_ptr[p + 1] += adj_ptr[p];
        }
        let mut fill = adj_ptr.clone();
        let mut adj = vec![0u32; adj_ptr[n_nodes]];
        // positions fit in u32 (checked above)
        for a in 0..n_nodes {
            for &m in &nbr[nbr_ptr[a]..nbr_ptr[a + 1]] {
                let (pa, pm) = (position[a], position[m]);
                adj[fill[pa]] = pm as u32;
                fill[pa] += 1;
                if m != a {
                    adj[fill[pm]] = pa as u32;
                    fill[pm] += 1;
                }
            }
        }
        for p in 0..n_nodes {
            adj[adj_ptr[p]..adj_ptr[p + 1]].sort_unstable();
        }
        Ok(Layout {
            n: next,
            n_nodes,
            first,
            dofs,
            adj_ptr,
            adj,
            row,
        })
    }

    /// The row of each free dof.
    pub fn row(&self) -> &[usize] {
        &self.row
    }

    /// The first row of each group but the first: the groups' rows follow one another.
    pub fn group_starts(&self) -> Vec<usize> {
        (1..self.groups())
            .map(|g| self.first[g * self.n_nodes])
            .collect()
    }

    /// The positions of the neighbours of the node at position p, ascending.
    fn neighbours(&self, p: usize) -> impl Iterator<Item = usize> + '_ {
        self.adj[self.adj_ptr[p]..self.adj_ptr[p + 1]]
            .iter()
            .map(|&q| q as usize)
    }

    /// Visits the columns in order: (group, node position, index of the dof in its node's
    /// group, its component).
    fn for_each_column(&self, mut visit: impl FnMut(usize, usize, usize, usize)) {
        for g in 0..self.groups() {
            for p in 0..self.n_nodes {
                for (t, j) in self.dofs[g * self.n_nodes + p].iter() {
                    visit(g, p, t, j);
                }
            }
        }
    }

    /// A pattern with the elimination reach of E's upper triangle (module documentation):
    /// column c holds, ascending, the first dof of each neighbour node before its own and, if
    /// c is not its node's first dof, that node's first dof.
    pub fn reach(&self) -> Pattern {
        let mut col_ptr = Vec::with_capacity(self.n + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::with_capacity(self.reach_len());
        self.for_each_column(|g, p, t, _| {
            for q in self.neighbours(p).take_while(|&q| q <= p) {
                let at = g * self.n_nodes + q;
                if self.dofs[at].count > 0 && (q < p || t > 0) {
                    row_idx.push(self.first[at]);
                }
            }
            col_ptr.push(row_idx.len());
        });
        Pattern {
            n: self.n,
            col_ptr,
            row_idx,
        }
    }

    /// The number of entries of [`Layout::reach`].
    fn reach_len(&self) -> usize {
        self.sum_over_nodes(|_, own, before, _| own * before + own.saturating_sub(1))
    }

    /// Σ f(r₀, w, nodes before, dofs after) over the nodes and groups: the node's free dofs
    /// in the group (r₀ … r₀ + w − 1), the neighbours before it that have some, and the dofs
    /// of its neighbours after it.
    fn sum_over_nodes(&self, mut f: impl FnMut(usize, usize, usize, usize) -> usize) -> usize {
        let mut total = 0;
        for g in 0..self.groups() {
            let dofs = &self.dofs[g * self.n_nodes..(g + 1) * self.n_nodes];
            for (p, d) in dofs.iter().enumerate() {
                let (mut before, mut after) = (0, 0);
                for q in self.neighbours(p) {
                    let w = dofs[q].count;
                    if q < p && w > 0 {
                        before += 1;
                    } else if q > p {
                        after += w;
                    }
                }
                total += f(self.first[g * self.n_nodes + p], d.count, before, after);
            }
        }
        total
    }

    /// The number of groups of components.
    fn groups(&self) -> usize {
        self.dofs.len() / self.n_nodes.max(1)
    }

    /// The column offsets of E's lower triangle: column t of a node's w holds the w − t of
    /// its own dofs from t on and its later neighbours' dofs.
    pub fn lower_col_ptr(&self) -> Vec<usize> {
        let n = self.n;
        let mut col_ptr = vec![0; n + 1];
        self.sum_over_nodes(|r0, w, _, after| {
            for t in 0..w {
                col_ptr[r0 + t + 1] = (w - t) + after;
            }
            0
        });
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        col_ptr
    }

    /// The elimination tree of E and the column counts of its factor, from the node graph
    /// (module documentation). Groups whose nodes with free dofs are the same share the node
    /// graph's tree, so one walk serves them all, each gaining its own weights: decoupled,
    /// w1 and (w2, w3) are both free at every node but the wholly pinned one.
    pub fn tree(&self) -> EliminationTree {
        let n_nodes = self.n_nodes;
        let groups = self.groups();
        let mut parent = vec![-1isize; self.n];
        let mut col_counts = vec![0; self.n];
        let mut node_parent = vec![usize::MAX; n_nodes];
        let mut visited = vec![usize::MAX; n_nodes];
        let mut below = vec![0; groups * n_nodes];
        let count = |g: usize, p: usize| self.dofs[g * n_nodes + p].count;
        let shared =
            (1..groups).all(|g| (0..n_nodes).all(|p| (count(g, p) > 0) == (count(0, p) > 0)));
        let walks: Vec<std::ops::Range<usize>> = if shared {
            std::iter::once(0..groups).collect()
        } else {
            (0..groups).map(|g| g..g + 1).collect()
        };
        for walk in walks {
            let lead = walk.start;
            node_parent.fill(usize::MAX);
            visited.fill(usize::MAX);
            for p in 0..n_nodes {
                if count(lead, p) == 0 {
                    continue;
                }
                let mut w = [0; 3];
                for g in walk.clone() {
                    w[g - lead] = count(g, p);
                }
                visited[p] = p;
                for mut x in self.neighbours(p).take_while(|&q| q < p) {
                    if count(lead, x) == 0 {
                        continue;
                    }
                    while visited[x] != p {
                        visited[x] = p;
                        for g in walk.clone() {
                            below[g * n_nodes + x] += w[g - lead];
                        }
                        if node_parent[x] == usize::MAX {
                            node_parent[x] = p;
                            break;
                        }
                        x = node_parent[x];
                    }
                }
            }
            for g in walk {
                let first = &self.first[g * n_nodes..(g + 1) * n_nodes];
                for p in 0..n_nodes {
                    let w = count(g, p);
                    for t in 0..w {
                        let r = first[p] + t;
                        parent[r] = if t + 1 < w {
                            (r + 1) as isize
                        } else if node_parent[p] != usize::MAX {
                            first[node_parent[p]] as isize
                        } else {
                            -1
                        };
                        col_counts[r] = (w - t) + below[g * n_nodes + p];
                    }
                }
            }
        }
        EliminationTree { parent, col_counts }
    }
}
