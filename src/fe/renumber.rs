//! Node numberings for the solver: [`Renumber::Hilbert`] (the stages' own
//! order, the default), [`Renumber::Rcm`] (reverse Cuthill-McKee, for banded
//! and skyline solvers, whose cost grows with the bandwidth squared) and
//! [`Renumber::None`].
//!
//! Renumbering changes node numbers only: the same nodes, triangles and
//! links come out, the triangles sorted by their lowest node.

use super::adjacency::Adjacency;
use crate::mesh::Mesh;
use crate::NO_NEIGHBOR;

/// How the mesh's nodes are numbered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Renumber {
    /// The numbering the stages give (the default): the nodes of the
    /// boundary stage first, then each domain's own nodes along the Hilbert
    /// curve of its table, domain by domain; good for cache locality, not
    /// for bandwidth. Mid-edge nodes of an order-2 mesh come after the
    /// corners.
    #[default]
    Hilbert,
    /// Reverse Cuthill-McKee on the mesh's matrix pattern (quadratic at
    /// order 2, so corner and mid-edge nodes are interleaved): each connected
    /// component from a pseudo-peripheral node (George and Liu's search),
    /// breadth first with the neighbours of a node by increasing degree
    /// (ties by their old number), the order reversed; components in the
    /// order of their lowest old node. Triangles then sorted by their lowest
    /// node.
    Rcm,
    /// No renumbering pass: the stages' numbering (today the same as
    /// [`Renumber::Hilbert`], which the stages produce themselves).
    None,
}

impl Renumber {
    /// The numbering's name on the command line and in JSON: `hilbert`,
    /// `rcm` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Renumber::Hilbert => "hilbert",
            Renumber::Rcm => "rcm",
            Renumber::None => "none",
        }
    }
}

/// Renumbers `mesh` in place as `method` asks (nothing to do for
/// [`Renumber::Hilbert`] and [`Renumber::None`], whose numbering the stages
/// already gave).
pub fn renumber_mesh(mesh: &mut Mesh, method: Renumber) {
    match method {
        Renumber::Hilbert | Renumber::None => {}
        Renumber::Rcm => {
            let new_of_old = reverse_cuthill_mckee(&mesh.node_adjacency());
            apply_node_permutation(mesh, &new_of_old);
        }
    }
}

/// The reverse Cuthill-McKee numbering of `pattern`: `new_of_old[i]` is the
/// new number of node `i` (a permutation of `0..rows`).
pub fn reverse_cuthill_mckee(pattern: &Adjacency) -> Vec<u32> {
    let n = pattern.rows();
    let degree: Vec<u32> = (0..n).map(|i| pattern.row(i).len() as u32 - 1).collect();
    let mut order: Vec<u32> = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    let mut levels = LevelScratch::new(n);
    let mut neighbours: Vec<u32> = Vec::new();
    for seed in 0..n as u32 {
        if placed[seed as usize] {
            continue;
        }
        let start = pseudo_peripheral(pattern, &degree, seed, &mut levels);
        // Cuthill-McKee from `start`, and again from the node it reached
        // last (the other end of the pseudo-diameter); the narrower wins.
        let from_start = cuthill_mckee(pattern, &degree, start, &placed, &mut neighbours);
        let far = *from_start.last().unwrap_or(&start);
        let from_far = cuthill_mckee(pattern, &degree, far, &placed, &mut neighbours);
        let best = if component_bandwidth(pattern, &from_far)
            < component_bandwidth(pattern, &from_start)
        {
            from_far
        } else {
            from_start
        };
        let first = order.len();
        for &v in &best {
            placed[v as usize] = true;
        }
        order.extend_from_slice(&best);
        order[first..].reverse();
    }
    let mut new_of_old = vec![0u32; n];
    for (new, &old) in order.iter().enumerate() {
        new_of_old[old as usize] = new as u32;
    }
    new_of_old
}

/// The Cuthill-McKee order of the component of `start` among the nodes not
/// `placed`: breadth first, neighbours by degree (then id).
fn cuthill_mckee(
    pattern: &Adjacency,
    degree: &[u32],
    start: u32,
    placed: &[bool],
    neighbours: &mut Vec<u32>,
) -> Vec<u32> {
    let mut seen: std::collections::HashSet<u32> = std::collections::HashSet::new();
    let mut order = vec![start];
    seen.insert(start);
    let mut head = 0;
    while head < order.len() {
        let v = order[head] as usize;
        head += 1;
        neighbours.clear();
        neighbours.extend(
            pattern
                .row(v)
                .iter()
                .copied()
                .filter(|&w| !placed[w as usize] && !seen.contains(&w)),
        );
        neighbours.sort_unstable_by_key(|&w| (degree[w as usize], w));
        for &w in neighbours.iter() {
            seen.insert(w);
            order.push(w);
        }
    }
    order
}

/// The bandwidth of `order` (one component, in order) over `pattern`.
fn component_bandwidth(pattern: &Adjacency, order: &[u32]) -> usize {
    let position: std::collections::HashMap<u32, usize> =
        order.iter().enumerate().map(|(k, &v)| (v, k)).collect();
    order
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            pattern
                .row(v as usize)
                .iter()
                .filter_map(|w| position.get(w))
                .map(|&j| j.abs_diff(k))
                .max()
                .unwrap_or(0)
        })
        .max()
        .unwrap_or(0)
}

/// Breadth-first level structures without clearing an array per search:
/// a node's level counts only when its stamp is the current search's.
struct LevelScratch {
    stamp: Vec<u32>,
    current: u32,
    queue: Vec<u32>,
}

impl LevelScratch {
    fn new(n: usize) -> Self {
        Self {
            stamp: vec![0; n],
            current: 0,
            queue: Vec::with_capacity(n.min(1 << 16)),
        }
    }

    /// Breadth first from `root`: the number of levels (eccentricity + 1)
    /// and, in the last level, the node of lowest degree (ties by number).
    /// The nodes reached stay in `queue`, level by level.
    fn search(&mut self, pattern: &Adjacency, degree: &[u32], root: u32) -> (usize, u32) {
        self.current += 1;
        if self.current == u32::MAX {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.current = 1;
        }
        self.queue.clear();
        self.queue.push(root);
        self.stamp[root as usize] = self.current;
        let mut levels = 0usize;
        let mut level_start = 0usize;
        let mut best = root;
        while level_start < self.queue.len() {
            levels += 1;
            let level_end = self.queue.len();
            best = self.queue[level_start..level_end]
                .iter()
                .copied()
                .min_by_key(|&v| (degree[v as usize], v))
                .unwrap_or(root);
            for k in level_start..level_end {
                let v = self.queue[k] as usize;
                for &w in pattern.row(v) {
                    if self.stamp[w as usize] != self.current {
                        self.stamp[w as usize] = self.current;
                        self.queue.push(w);
                    }
                }
            }
            level_start = level_end;
        }
        (levels, best)
    }
}

/// A pseudo-peripheral node of `seed`'s component (George and Liu, 1979):
/// from the component's node of lowest degree, move to the lowest-degree
/// node of the last breadth-first level while that lengthens the level
/// structure. Each move lengthens it, so at most as many moves as the
/// component has nodes.
fn pseudo_peripheral(
    pattern: &Adjacency,
    degree: &[u32],
    seed: u32,
    levels: &mut LevelScratch,
) -> u32 {
    levels.search(pattern, degree, seed);
    let mut root = levels
        .queue
        .iter()
        .copied()
        .min_by_key(|&v| (degree[v as usize], v))
        .unwrap_or(seed);
    let component = levels.queue.len();
    let (mut depth, mut candidate) = levels.search(pattern, degree, root);
    for _ in 0..component {
        let (candidate_depth, next) = levels.search(pattern, degree, candidate);
        if candidate_depth <= depth {
            break;
        }
        root = candidate;
        depth = candidate_depth;
        candidate = next;
    }
    root
}

/// Gives node `i` the number `new_of_old[i]` (a permutation): coordinates,
/// spacings, every connectivity array and the boundary edges follow, and
/// the triangles are sorted by their lowest node (ties keep their order),
/// their neighbour links and domains with them.
pub fn apply_node_permutation(mesh: &mut Mesh, new_of_old: &[u32]) {
    let n = mesh.nodes.len();
    debug_assert_eq!(new_of_old.len(), n);
    let mut nodes = vec![[0.0; 2]; n];
    let mut spacing = vec![0.0; mesh.node_spacing.len()];
    for (old, &new) in new_of_old.iter().enumerate() {
        nodes[new as usize] = mesh.nodes[old];
        if let Some(&s) = mesh.node_spacing.get(old) {
            spacing[new as usize] = s;
        }
    }
    mesh.nodes = nodes;
    mesh.node_spacing = spacing;
    let map = |v: u32| new_of_old[v as usize];
    for t in &mut mesh.triangles {
        *t = t.map(map);
    }
    for t in &mut mesh.triangles6 {
        *t = t.map(map);
    }
    for e in &mut mesh.boundary_edges {
        e.nodes = e.nodes.map(map);
    }
    // Triangles by their lowest node.
    let mut order: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    order.sort_by_key(|&t| mesh.triangles[t as usize].iter().min().copied());
    let mut new_of_old_triangle = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        new_of_old_triangle[old as usize] = new as u32;
    }
    let pick = |t: &u32| *t as usize;
    mesh.triangles = order.iter().map(|t| mesh.triangles[pick(t)]).collect();
    if !mesh.triangles6.is_empty() {
        mesh.triangles6 = order.iter().map(|t| mesh.triangles6[pick(t)]).collect();
    }
    if mesh.triangle_domain.len() == order.len() {
        mesh.triangle_domain = order
            .iter()
            .map(|t| mesh.triangle_domain[pick(t)])
            .collect();
    }
    if mesh.neighbors.len() == order.len() {
        mesh.neighbors = order
            .iter()
            .map(|t| {
                mesh.neighbors[pick(t)].map(|across| {
                    if across == NO_NEIGHBOR {
                        NO_NEIGHBOR
                    } else {
                        new_of_old_triangle[across as usize]
                    }
                })
            })
            .collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::PatternMeasures;

    /// An nx x ny grid of squares, each split into two triangles, numbered
    /// row by row along the long side (the worst case for bandwidth).
    fn grid(nx: u32, ny: u32) -> Mesh {
        let mut mesh = Mesh::default();
        for j in 0..=ny {
            for i in 0..=nx {
                mesh.nodes.push([f64::from(i), f64::from(j)]);
                mesh.node_spacing.push(1.0);
            }
        }
        let id = |i: u32, j: u32| j * (nx + 1) + i;
        for j in 0..ny {
            for i in 0..nx {
                mesh.triangles
                    .push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                mesh.triangles
                    .push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                mesh.triangle_domain.extend([1, 1]);
            }
        }
        mesh.neighbors = vec![[NO_NEIGHBOR; 3]; mesh.triangles.len()];
        mesh
    }

    #[test]
    fn rcm_numbers_a_long_strip_across_its_width() {
        // 40 x 3 squares numbered along the 41-node rows: bandwidth 42.
        let mut mesh = grid(40, 3);
        let before = PatternMeasures::of_mesh(&mesh);
        assert_eq!(before.bandwidth, 42);
        let triangles_before: std::collections::BTreeSet<[u64; 6]> = mesh
            .triangles
            .iter()
            .map(|t| corner_key(&mesh, t))
            .collect();
        renumber_mesh(&mut mesh, Renumber::Rcm);
        let after = PatternMeasures::of_mesh(&mesh);
        // Across the 4-node columns, breadth first: at most 2 columns apart.
        assert!(after.bandwidth <= 8, "{after:?}");
        assert!(after.profile < before.profile / 4, "{before:?} {after:?}");
        // The same triangles, by their corner coordinates.
        let triangles_after: std::collections::BTreeSet<[u64; 6]> = mesh
            .triangles
            .iter()
            .map(|t| corner_key(&mesh, t))
            .collect();
        assert_eq!(triangles_before, triangles_after);
        // Sorted by lowest node.
        for w in mesh.triangles.windows(2) {
            assert!(w[0].iter().min() <= w[1].iter().min());
        }
    }

    fn corner_key(mesh: &Mesh, t: &[u32; 3]) -> [u64; 6] {
        let mut corners: Vec<[u64; 2]> = t
            .iter()
            .map(|&v| mesh.nodes[v as usize].map(f64::to_bits))
            .collect();
        corners.sort();
        [
            corners[0][0],
            corners[0][1],
            corners[1][0],
            corners[1][1],
            corners[2][0],
            corners[2][1],
        ]
    }

    #[test]
    fn rcm_is_a_permutation_per_component_and_deterministic() {
        // Two strips not joined: components numbered one after the other.
        let mut mesh = grid(10, 2);
        let offset = mesh.nodes.len() as u32;
        let other = grid(5, 5);
        mesh.nodes
            .extend(other.nodes.iter().map(|p| [p[0] + 100.0, p[1]]));
        mesh.node_spacing.extend(&other.node_spacing);
        mesh.triangles
            .extend(other.triangles.iter().map(|t| t.map(|v| v + offset)));
        mesh.triangle_domain.extend(&other.triangle_domain);
        mesh.neighbors.extend(&other.neighbors);
        let pattern = mesh.node_adjacency();
        let new_of_old = reverse_cuthill_mckee(&pattern);
        let mut seen = vec![false; new_of_old.len()];
        for &v in &new_of_old {
            assert!(!std::mem::replace(&mut seen[v as usize], true));
        }
        // The first component keeps the low numbers.
        assert!(new_of_old[..offset as usize].iter().all(|&v| v < offset));
        assert_eq!(new_of_old, reverse_cuthill_mckee(&pattern));
    }

    #[test]
    fn neighbour_links_follow_the_triangles() {
        let mut mesh = grid(6, 4);
        // Links of the grid: the two triangles of a square share their diagonal.
        for t in (0..mesh.triangles.len()).step_by(2) {
            mesh.neighbors[t][1] = t as u32 + 1;
            mesh.neighbors[t + 1][2] = t as u32;
        }
        renumber_mesh(&mut mesh, Renumber::Rcm);
        for (t, across) in mesh.neighbors.iter().enumerate() {
            for (i, &other) in across.iter().enumerate() {
                if other == NO_NEIGHBOR {
                    continue;
                }
                let tri = mesh.triangles[t];
                let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                let o = mesh.triangles[other as usize];
                assert!(o.contains(&a) && o.contains(&b), "{t} {i}");
                assert!(mesh.neighbors[other as usize].contains(&(t as u32)));
            }
        }
    }
}
