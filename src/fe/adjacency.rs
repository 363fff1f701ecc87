//! The node-to-node adjacency (the sparsity pattern of a matrix assembled
//! on the mesh) in compressed sparse row form, and the bandwidth and
//! profile of a numbering.
//!
//! Two nodes are adjacent when an element holds both: for linear triangles
//! the mesh edges, for quadratic ones every pair of the six nodes of a
//! triangle. Every node is adjacent to itself (the diagonal), so an unused
//! node still has a row of one entry.

use crate::mesh::Mesh;

/// A symmetric sparsity pattern in compressed sparse row form (0-based).
///
/// Row `i` holds the columns `columns[row_start[i]..row_start[i + 1]]`,
/// ascending, without repeats, `i` itself among them.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Adjacency {
    /// `nodes + 1` offsets into `columns`: `row_start[0] == 0`, non-decreasing,
    /// `row_start[nodes] == columns.len()`.
    pub row_start: Vec<usize>,
    /// Column indices, row by row, each row ascending.
    pub columns: Vec<u32>,
}

impl Adjacency {
    /// The pattern of `node_count` nodes joined by `elements` (each a list
    /// of node indices below `node_count`; indices out of range are
    /// skipped).
    pub fn of_elements<E: AsRef<[u32]>>(node_count: usize, elements: &[E]) -> Adjacency {
        // Count with repeats first (each element adds its other nodes to
        // every row it touches), fill, then sort and drop repeats in place.
        let mut row_start = vec![0usize; node_count + 1];
        for element in elements {
            let nodes = element.as_ref();
            for &n in nodes {
                if (n as usize) < node_count {
                    row_start[n as usize + 1] += nodes.len() - 1;
                }
            }
        }
        for i in 0..node_count {
            row_start[i + 1] += row_start[i] + 1;
        }
        // Diagonal first in every row.
        let mut fill: Vec<usize> = row_start[..node_count].to_vec();
        let mut columns = vec![0u32; row_start[node_count]];
        for (i, slot) in fill.iter_mut().enumerate() {
            columns[*slot] = i as u32;
            *slot += 1;
        }
        for element in elements {
            let nodes = element.as_ref();
            if nodes.iter().any(|&n| n as usize >= node_count) {
                continue;
            }
            for &a in nodes {
                for &b in nodes {
                    if a != b {
                        let slot = &mut fill[a as usize];
                        columns[*slot] = b;
                        *slot += 1;
                    }
                }
            }
        }
        // Compact: rows sorted, repeats dropped, shifted down.
        let mut write = 0usize;
        let mut start = 0usize;
        for i in 0..node_count {
            let end = fill[i];
            let row = &mut columns[row_start[i]..end];
            row.sort_unstable();
            let mut last = u32::MAX;
            let from = row_start[i];
            row_start[i] = start;
            for k in from..end {
                let c = columns[k];
                if c != last {
                    columns[write] = c;
                    write += 1;
                    last = c;
                }
            }
            start = write;
        }
        row_start[node_count] = write;
        columns.truncate(write);
        columns.shrink_to_fit();
        Adjacency { row_start, columns }
    }

    /// Number of rows (nodes).
    pub fn rows(&self) -> usize {
        self.row_start.len().saturating_sub(1)
    }

    /// The columns of row `i`, ascending.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.columns[self.row_start[i]..self.row_start[i + 1]]
    }
}

/// Bandwidth and profile of a pattern under the current numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PatternMeasures {
    /// max |i - j| over the entries (i, j) of the pattern: the half
    /// bandwidth a banded solver stores.
    pub bandwidth: u64,
    /// Sum over the rows i of i - (smallest j of row i): the entries a
    /// skyline (profile) solver stores below the diagonal.
    pub profile: u64,
}

impl PatternMeasures {
    /// The measures of the pattern `elements` make on `node_count` nodes,
    /// straight from the elements (no pattern is built).
    pub fn of_elements<E: AsRef<[u32]>>(node_count: usize, elements: &[E]) -> PatternMeasures {
        let mut smallest: Vec<u32> = (0..node_count as u32).collect();
        let mut bandwidth = 0u64;
        for element in elements {
            let nodes = element.as_ref();
            if nodes.iter().any(|&n| n as usize >= node_count) {
                continue;
            }
            let (lo, hi) = nodes
                .iter()
                .fold((u32::MAX, 0u32), |(lo, hi), &n| (lo.min(n), hi.max(n)));
            bandwidth = bandwidth.max(u64::from(hi - lo));
            for &n in nodes {
                let slot = &mut smallest[n as usize];
                *slot = (*slot).min(lo);
            }
        }
        let profile = smallest
            .iter()
            .enumerate()
            .map(|(i, &j)| i as u64 - u64::from(j))
            .sum();
        PatternMeasures { bandwidth, profile }
    }

    /// The measures of `mesh`'s own pattern (quadratic when it has 6-node
    /// triangles, linear otherwise).
    pub fn of_mesh(mesh: &Mesh) -> PatternMeasures {
        if mesh.triangles6.is_empty() {
            PatternMeasures::of_elements(mesh.nodes.len(), &mesh.triangles)
        } else {
            PatternMeasures::of_elements(mesh.nodes.len(), &mesh.triangles6)
        }
    }
}

impl Mesh {
    /// The node-to-node adjacency of the mesh in CSR form, diagonal
    /// included, rows sorted: the sparsity pattern of a matrix assembled on
    /// it. Quadratic when the mesh has 6-node triangles ([`Mesh::triangles6`],
    /// every pair of a triangle's six nodes), linear otherwise (the edges).
    pub fn node_adjacency(&self) -> Adjacency {
        if self.triangles6.is_empty() {
            Adjacency::of_elements(self.nodes.len(), &self.triangles)
        } else {
            Adjacency::of_elements(self.nodes.len(), &self.triangles6)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// The pattern by brute force: every pair of an element, and the diagonal.
    fn brute_force<E: AsRef<[u32]>>(n: usize, elements: &[E]) -> Vec<BTreeSet<u32>> {
        let mut rows: Vec<BTreeSet<u32>> = (0..n as u32).map(|i| BTreeSet::from([i])).collect();
        for e in elements {
            for &a in e.as_ref() {
                for &b in e.as_ref() {
                    rows[a as usize].insert(b);
                }
            }
        }
        rows
    }

    fn check_against_brute_force<E: AsRef<[u32]>>(n: usize, elements: &[E]) {
        let pattern = Adjacency::of_elements(n, elements);
        let expected = brute_force(n, elements);
        assert_eq!(pattern.rows(), n);
        assert_eq!(pattern.row_start[0], 0);
        assert_eq!(pattern.row_start[n], pattern.columns.len());
        for (i, row) in expected.iter().enumerate() {
            let got: Vec<u32> = pattern.row(i).to_vec();
            let want: Vec<u32> = row.iter().copied().collect();
            assert_eq!(got, want, "row {i}");
        }
        let measures = PatternMeasures::of_elements(n, elements);
        let bandwidth = (0..n)
            .flat_map(|i| {
                pattern
                    .row(i)
                    .iter()
                    .map(move |&j| (i as i64 - j as i64).unsigned_abs())
            })
            .max()
            .unwrap_or(0);
        let profile: u64 = (0..n)
            .map(|i| i as u64 - u64::from(pattern.row(i)[0]))
            .sum();
        assert_eq!(measures, PatternMeasures { bandwidth, profile });
    }

    #[test]
    fn a_strip_of_triangles_has_its_edges_and_the_diagonal() {
        // 0-1-2-3 over 4-5-6-7, split into 6 triangles.
        let triangles: Vec<[u32; 3]> = (0..3)
            .flat_map(|k| [[k, k + 4, k + 5], [k, k + 5, k + 1]])
            .collect();
        check_against_brute_force(8, &triangles);
        let pattern = Adjacency::of_elements(8, &triangles);
        assert_eq!(pattern.row(0), &[0, 1, 4, 5]);
        assert_eq!(pattern.row(5), &[0, 1, 4, 5, 6]);
        // 8 nodes, 13 edges: 8 + 2 * 13 entries.
        assert_eq!(pattern.columns.len(), 8 + 26);
        let m = PatternMeasures::of_elements(8, &triangles);
        assert_eq!(m.bandwidth, 5);
    }

    #[test]
    fn quadratic_elements_join_all_six_nodes_and_unused_nodes_keep_the_diagonal() {
        let elements = vec![[0u32, 1, 2, 3, 4, 5], [1, 6, 2, 7, 8, 4]];
        check_against_brute_force(10, &elements);
        let pattern = Adjacency::of_elements(10, &elements);
        assert_eq!(pattern.row(9), &[9]);
        assert_eq!(pattern.row(4), &[0, 1, 2, 3, 4, 5, 6, 7, 8]);
    }

    #[test]
    fn a_pseudo_random_mesh_matches_brute_force() {
        let mut state = 12345u64;
        let mut next = |n: u32| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) % u64::from(n)) as u32
        };
        let triangles: Vec<[u32; 3]> = (0..200)
            .map(|_| {
                let a = next(100);
                let b = (a + 1 + next(98)) % 100;
                let mut c = next(100);
                while c == a || c == b {
                    c = (c + 1) % 100;
                }
                [a, b, c]
            })
            .collect();
        check_against_brute_force(100, &triangles);
    }
}
