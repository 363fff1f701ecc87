//! Several sub-domains, meshed independently and joined (paper III.G).
//!
//! Once the boundary stage has discretised the whole model's boundary and
//! recovered it (the boundary points and any pseudo-points that shared edges
//! need are decided on the whole boundary, which is cheap), each domain's
//! triangles are taken into a table of their own ([`split`]). Interior
//! points, smoothing and the last flips then run on every domain's table
//! independently, in parallel on scoped threads ([`for_each`]), and
//! [`join`] puts the tables back together on their shared nodes.
//!
//! Every domain's table depends only on the boundary stage and the domain
//! (and, for the quality guarantee's interface passes,
//! `mesher::interfaces`, on the meshes of the domains up to three interfaces
//! away, which a subset run meshes too without output), so the result is
//! bitwise the same for any number of threads, and a run over a subset of
//! the domains meshes those domains exactly as the whole-model run does,
//! with the same nodes along every shared edge: an MPI rank can mesh its
//! own domains without talking to the others.

use std::collections::{BTreeMap, HashMap};

use std::sync::Mutex;

pub use crate::boundary::SegmentNode;
use crate::boundary::{Boundary, Chain, CurvePiece, OwnSegments};
use crate::error::MeshError;
use crate::geometry::{EdgeKind, GeometryError, ValidGeometry};
use crate::mesh::{BoundaryEdge, Mesh};
use crate::triangulation::{TableParts, Triangulation, NO_NEIGHBOR, NO_VERTEX};

/// One domain's own table.
#[derive(Debug)]
pub struct DomainTable {
    /// Domain id.
    pub id: i32,
    /// The domain's triangles and vertices.
    pub tri: Triangulation,
    /// For each vertex of `tri`: its vertex id in the boundary stage's
    /// table, or [`NO_VERTEX`] for a vertex the domain added itself.
    pub global: Vec<u32>,
    /// The most vertices the table may reach (its own share of the node
    /// budget, see `split`).
    pub budget: usize,
    /// The constrained segments only this domain has (see
    /// [`own_segments`]), by their ends' boundary-stage ids, lower first:
    /// the domain may split them; a piece of a curve names it.
    pub own_segments: OwnSegments,
    /// The vertices the domain put on its own segments, and those the
    /// interface passes put on its interface segments (see [`Interface`]).
    pub segment_nodes: Vec<SegmentNode>,
    /// The interface segments (ends' boundary-stage ids, lower first,
    /// sorted) that the last guarantee run could not split for a triangle
    /// it left below the bar (`SplitSegments::blocked`).
    pub blocked: Vec<[u32; 2]>,
    /// The threads the domain's own smoothing may use to sweep its blocks'
    /// inner nodes at once (`smooth::smooth_worst`,
    /// `smooth::optimize_angles`): those the domains in parallel leave
    /// over, at least 1. The mesh does not depend on it.
    pub threads: usize,
}

/// A constrained segment two domains share: a piece of a ring edge both
/// use. The quality guarantee of either may not split it; the interface
/// passes (`mesher::interfaces`) split it in both, from both domains'
/// meshes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface {
    /// The two domains, lower id first.
    pub domains: [i32; 2],
    /// Its curve, when it is a piece of a curved edge.
    pub piece: Option<CurvePiece>,
}

/// Interface segments by their ends' boundary-stage ids, lower first.
pub type Interfaces = BTreeMap<(u32, u32), Interface>;

/// Per curved segment piece (its ends' boundary-stage ids, lower first):
/// the nodes a domain put on it, as (position along it, parameter on the
/// curve, node), in order from the lower-id end.
pub type CurveSplits = HashMap<[u32; 2], Vec<(f64, f64, u32)>>;

/// Per (domain, segment by its ends' boundary-stage ids, lower first): the
/// nodes the domain put on it, with their positions along it, in order.
type SegmentPieces = HashMap<(i32, [u32; 2]), Vec<(f64, u32)>>;

impl DomainTable {
    /// Extends `global` to vertices added since, and applies a renumbering
    /// of the table's vertices (`new_of_old`, from `reorder_spatially`).
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        self.global.resize(self.tri.vertex_count(), NO_VERTEX);
        let old = std::mem::take(&mut self.global);
        self.global = vec![NO_VERTEX; old.len()];
        for (v, &g) in old.iter().enumerate() {
            self.global[new_of_old[v] as usize] = g;
        }
        for node in &mut self.segment_nodes {
            node.vertex = new_of_old[node.vertex as usize];
        }
    }

    /// Extends `global` to vertices added since (their own, not the
    /// boundary stage's).
    pub fn renumber_appended(&mut self) {
        self.global.resize(self.tri.vertex_count(), NO_VERTEX);
    }

    /// The table's vertex for each vertex of the boundary stage's table
    /// (`NO_VERTEX` where the domain does not use it); `vertices` is the
    /// boundary stage's vertex count.
    pub fn local_of_global(&self, vertices: usize) -> Vec<u32> {
        let mut local = vec![NO_VERTEX; vertices];
        for (v, &g) in self.global.iter().enumerate() {
            if g != NO_VERTEX && (g as usize) < vertices {
                local[g as usize] = v as u32;
            }
        }
        local
    }
}

/// The tables of the domains `ids`, in that order; each may add
/// `interior_budgets[id]` vertices to the ones it starts with, and has
/// `own_segments[id]` as its own segments.
pub fn split(
    tri: &Triangulation,
    ids: &[i32],
    interior_budgets: &BTreeMap<i32, usize>,
    mut own_segments: BTreeMap<i32, OwnSegments>,
) -> Vec<DomainTable> {
    ids.iter()
        .map(|&id| {
            let (table, global) = tri.extract_domain(id);
            let budget = table.vertex_count() + interior_budgets.get(&id).copied().unwrap_or(0);
            DomainTable {
                id,
                tri: table,
                global,
                budget,
                own_segments: own_segments.remove(&id).unwrap_or_default(),
                segment_nodes: Vec::new(),
                blocked: Vec::new(),
                threads: 1,
            }
        })
        .collect()
}

/// Per domain, the constrained segments that belong to it alone, by their
/// ends' boundary-stage ids, lower first: the segments of ring edges only
/// that domain uses (straight or curved: a curved one names its curve and
/// its ends' parameters), and of the embedded lines inside it
/// (`chain_domains`, from [`embedded_chain_domains`]). A domain may split
/// these without asking its neighbours; interface segments are not among
/// them.
pub fn own_segments(
    boundary: &Boundary,
    valid: &ValidGeometry,
    chain_domains: &[Option<i32>],
) -> BTreeMap<i32, OwnSegments> {
    let mut own: BTreeMap<i32, OwnSegments> = BTreeMap::new();
    for (c, chain) in boundary.chains.iter().enumerate() {
        let edge = &valid.edges[chain.edge as usize];
        let domain = match (edge.kind, edge.uses.as_slice()) {
            (EdgeKind::Ring, [only]) => Some(only.domain),
            (EdgeKind::Embedded { .. }, _) => chain_domains.get(c).copied().flatten(),
            _ => None,
        };
        if let Some(domain) = domain {
            own.entry(domain).or_default().extend(chain_pieces(chain));
        }
    }
    own
}

/// The pieces of a boundary chain, keyed by their ends' boundary-stage ids
/// (lower first), each with its curve and its ends' parameters in that
/// order when the chain is curved.
fn chain_pieces(chain: &Chain) -> impl Iterator<Item = ((u32, u32), Option<CurvePiece>)> + '_ {
    chain.vertices.windows(2).enumerate().map(|(k, w)| {
        let piece = chain.curve.as_ref().map(|(curve, parameters)| {
            let (ua, ub) = (parameters[k], parameters[k + 1]);
            CurvePiece {
                curve: *curve,
                parameters: if w[0] < w[1] { [ua, ub] } else { [ub, ua] },
            }
        });
        ((w[0].min(w[1]), w[0].max(w[1])), piece)
    })
}

/// The interface segments: the pieces of the ring edges two different
/// domains use, with their curves.
pub fn interfaces(boundary: &Boundary, valid: &ValidGeometry) -> Interfaces {
    let mut out = Interfaces::new();
    for chain in &boundary.chains {
        let edge = &valid.edges[chain.edge as usize];
        let (EdgeKind::Ring, [first, second]) = (edge.kind, edge.uses.as_slice()) else {
            continue;
        };
        if first.domain == second.domain {
            continue;
        }
        let domains = [
            first.domain.min(second.domain),
            first.domain.max(second.domain),
        ];
        for (key, piece) in chain_pieces(chain) {
            out.insert(key, Interface { domains, piece });
        }
    }
    out
}

/// The domains not among `ids` that a chain of at most `radius` interface
/// segments' domains joins to one of them, with the length of the
/// shortest such chain (1 for a direct neighbour), in increasing order of
/// id: the interface passes need their meshes to decide the splits of the
/// interfaces of `ids` (`mesher::interfaces`).
pub fn neighbourhood(interfaces: &Interfaces, ids: &[i32], radius: usize) -> Vec<(i32, usize)> {
    let mut pairs: Vec<[i32; 2]> = interfaces.values().map(|i| i.domains).collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut distance: BTreeMap<i32, usize> = ids.iter().map(|&id| (id, 0)).collect();
    for step in 1..=radius {
        let mut next = Vec::new();
        for [a, b] in &pairs {
            for (from, to) in [(a, b), (b, a)] {
                if distance.get(from) == Some(&(step - 1)) && !distance.contains_key(to) {
                    next.push(*to);
                }
            }
        }
        if next.is_empty() {
            break;
        }
        for id in next {
            distance.entry(id).or_insert(step);
        }
    }
    distance.into_iter().filter(|&(_, d)| d > 0).collect()
}

/// The number of worker threads `threads` asks for (0: one per core).
pub fn worker_count(threads: usize) -> usize {
    if threads > 0 {
        threads
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// Runs `work` on every domain's table, on up to `threads` threads (the
/// calling one included), and returns the results in domain order; the
/// first error in domain order wins. Each thread takes the next domain not
/// yet taken, largest first (by vertex count, then domain order), so that a
/// large domain does not start last. The threads are scoped: every one has
/// ended when this returns, so a host program is never left with threads
/// of psmesh's, and a panic in a worker reaches the caller (and the C
/// boundary) as a panic of the call.
pub fn for_each<T: Send>(
    threads: usize,
    domains: &mut [DomainTable],
    work: impl Fn(&mut DomainTable) -> Result<T, MeshError> + Sync,
) -> Result<Vec<T>, MeshError> {
    let workers = worker_count(threads).min(domains.len());
    if workers <= 1 {
        return domains.iter_mut().map(work).collect();
    }
    let count = domains.len();
    let mut order: Vec<(usize, &mut DomainTable)> = domains.iter_mut().enumerate().collect();
    order.sort_by_key(|(k, d)| (std::cmp::Reverse(d.tri.vertex_count()), *k));
    let queue = Mutex::new(order.into_iter());
    let results: Mutex<Vec<Option<Result<T, MeshError>>>> =
        Mutex::new((0..count).map(|_| None).collect());
    // A poisoned lock means another worker panicked; the scope passes that
    // panic on, so this one just stops.
    let run = || {
        while let Some((k, domain)) = queue.lock().ok().and_then(|mut q| q.next()) {
            let result = work(domain);
            if let Ok(mut slots) = results.lock() {
                slots[k] = Some(result);
            }
        }
    };
    std::thread::scope(|scope| {
        for k in 1..workers {
            // A thread that cannot be started leaves its share to the others.
            let _ = std::thread::Builder::new()
                .name(format!("psmesh-{k}"))
                .spawn_scoped(scope, run);
        }
        run();
    });
    let slots = results.into_inner().unwrap_or_default();
    slots
        .into_iter()
        .map(|slot| {
            slot.unwrap_or_else(|| {
                Err(MeshError::Internal {
                    stage: "domains",
                    detail: "a domain was left unmeshed by its worker thread".into(),
                })
            })
        })
        .collect()
}

/// The domain of every embedded chain (the domain of a triangle along its
/// first piece), so that a subset run keeps the embedded lines of its own
/// domains. `None` for a chain that is not an embedded line. A segment of
/// an embedded line that lies outside every domain once the curved edges
/// are discretised (validation sees the curves' chords) is refused as
/// [`GeometryError::EmbeddedLineOutside`], never dropped.
pub fn embedded_chain_domains(
    tri: &Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
) -> Result<Vec<Option<i32>>, MeshError> {
    boundary
        .chains
        .iter()
        .map(|chain| {
            let edge = &valid.edges[chain.edge as usize];
            let EdgeKind::Embedded { line, segment } = edge.kind else {
                return Ok(None);
            };
            let (a, b) = (chain.vertices[0], chain.vertices[1]);
            match tri.find_edge(a, b).map(|(t, _)| tri.domain(t)) {
                Some(domain) if domain != 0 => Ok(Some(domain)),
                _ => Err(MeshError::Geometry(GeometryError::EmbeddedLineOutside {
                    line: line as usize,
                    position: segment as usize,
                    point: edge.a,
                })),
            }
        })
        .collect()
}

/// Joins the domains' finished tables (in the user's frame) into the mesh.
///
/// Nodes: first the boundary stage's vertices that some domain uses, in
/// the order of their ids there (so the nodes along every shared edge come
/// in the same order in any run), then each domain's own vertices, domain
/// by domain, in its table's order. Triangles domain by domain; neighbour
/// links across the domains' shared edges are restored. Also returns the
/// node of each boundary-stage vertex (`NO_VERTEX` for those no domain
/// meshed uses), so that the boundary's curves can be followed on the mesh.
///
/// The tables hold the user's coordinates times `user_scale` (a power of
/// two, see `predicates::LocalFrame`); the nodes get them divided back, and
/// input points their exact input coordinates.
pub fn join(
    domains: Vec<DomainTable>,
    boundary_vertices: usize,
    user_scale: f64,
    boundary: &Boundary,
    valid: &ValidGeometry,
    chain_domains: &[Option<i32>],
) -> Result<(Mesh, Vec<u32>, CurveSplits), MeshError> {
    // Node ids of the boundary stage's vertices, and of the interface
    // pass's vertices (ids from `boundary_vertices` on, numbered in the
    // order of their segments, so in the same order in any run).
    let shared_len = domains
        .iter()
        .flat_map(|d| d.global.iter())
        .filter(|&&g| g != NO_VERTEX)
        .map(|&g| g as usize + 1)
        .max()
        .unwrap_or(0)
        .max(boundary_vertices);
    let mut node_of_global = vec![NO_VERTEX; shared_len];
    for domain in &domains {
        for &g in &domain.global {
            if g != NO_VERTEX {
                node_of_global[g as usize] = 0;
            }
        }
    }
    // Rectangle corners are in every table but in no triangle.
    for slot in node_of_global
        .iter_mut()
        .take(crate::triangulation::RECTANGLE_VERTICES as usize)
    {
        *slot = NO_VERTEX;
    }
    let mut shared_nodes = 0u32;
    for slot in node_of_global.iter_mut() {
        if *slot == 0 {
            *slot = shared_nodes;
            shared_nodes += 1;
        }
    }
    let own_nodes: usize = domains
        .iter()
        .map(|d| d.global.iter().filter(|&&g| g == NO_VERTEX).count())
        .sum();
    let total_nodes = shared_nodes as usize + own_nodes;
    let total_triangles: usize = domains.iter().map(|d| d.tri.triangle_slots()).sum();
    // Every table is taken apart at once (its links, flags and scratch go),
    // then the nodes are copied and each table's points freed, then the
    // triangles, so the tables and the output are never both whole.
    let mut selected = Vec::with_capacity(domains.len());
    let mut parts = Vec::with_capacity(domains.len());
    let mut segment_nodes = Vec::with_capacity(domains.len());
    for domain in domains {
        selected.push(domain.id);
        segment_nodes.push(domain.segment_nodes);
        parts.push((domain.global, domain.tri.into_parts()));
    }
    let mut mesh = Mesh {
        nodes: vec![[0.0; 2]; total_nodes],
        node_spacing: vec![0.0; total_nodes],
        ..Mesh::default()
    };
    let mut next_node = shared_nodes;
    let mut node_maps = Vec::with_capacity(parts.len());
    for (global, part) in &mut parts {
        let mut node_of_local = vec![NO_VERTEX; part.points.len()];
        for (v, &g) in global.iter().enumerate() {
            if g == NO_VERTEX {
                node_of_local[v] = next_node;
                next_node += 1;
            } else {
                node_of_local[v] = node_of_global[g as usize];
            }
        }
        for (v, &n) in node_of_local.iter().enumerate() {
            if n != NO_VERTEX {
                mesh.nodes[n as usize] = (part.points[v] / user_scale).to_array();
                mesh.node_spacing[n as usize] = part.spacing[v];
            }
        }
        part.points = Vec::new();
        part.spacing = Vec::new();
        *global = Vec::new();
        node_maps.push(node_of_local);
    }
    mesh.triangles.reserve_exact(total_triangles);
    mesh.triangle_domain.reserve_exact(total_triangles);
    mesh.neighbors.reserve_exact(total_triangles);
    for ((_, part), node_of_local) in parts.into_iter().zip(&node_maps) {
        let offset = mesh.triangles.len() as u32;
        let TableParts {
            triangles,
            domain: tags,
            ..
        } = part;
        for (t, tr) in triangles.iter().enumerate() {
            let corners =
                tr.v.map(|v| node_of_local.get(v as usize).copied().unwrap_or(NO_VERTEX));
            if !tr.is_alive() || tags[t] == 0 || corners.contains(&NO_VERTEX) {
                return Err(MeshError::Internal {
                    stage: "output",
                    detail: format!(
                        "domain {}: triangle slot {t} is dead, untagged or has an unknown node",
                        tags.get(t).copied().unwrap_or(0)
                    ),
                });
            }
            mesh.triangles.push(corners);
            mesh.neighbors.push(tr.n.map(|n| {
                if n == NO_NEIGHBOR {
                    NO_NEIGHBOR
                } else {
                    n + offset
                }
            }));
        }
        drop(triangles);
        mesh.triangle_domain.extend_from_slice(&tags);
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        let node = node_of_global.get(v as usize).copied().unwrap_or(NO_VERTEX);
        if v != NO_VERTEX && node != NO_VERTEX {
            let p = valid.points[i];
            mesh.nodes[node as usize] = [p.x, p.y];
        }
    }
    link_across_domains(&mut mesh);
    // The nodes the domains put on their own segments, per (domain,
    // segment), in order along the segment.
    let mut on_segment: SegmentPieces = HashMap::new();
    for ((id, nodes), node_of_local) in selected.iter().zip(&segment_nodes).zip(&node_maps) {
        for n in nodes {
            on_segment
                .entry((*id, n.ends))
                .or_default()
                .push((n.at, node_of_local[n.vertex as usize]));
        }
    }
    for list in on_segment.values_mut() {
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    // The nodes on curved segments, with their parameters, in order.
    let mut curve_splits: CurveSplits = HashMap::new();
    for (nodes, node_of_local) in segment_nodes.iter().zip(&node_maps) {
        for n in nodes.iter().filter(|n| n.parameter.is_finite()) {
            curve_splits.entry(n.ends).or_default().push((
                n.at,
                n.parameter,
                node_of_local[n.vertex as usize],
            ));
        }
    }
    // A node on an interface is in both domains' lists: once here.
    for list in curve_splits.values_mut() {
        list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        list.dedup_by_key(|n| n.2);
    }
    boundary_edges(
        &mut mesh,
        &node_of_global,
        boundary,
        valid,
        &selected,
        chain_domains,
        &on_segment,
    );
    Ok((mesh, node_of_global, curve_splits))
}

/// Restores the neighbour links across the edges two domains share: a side
/// without a neighbour whose reverse is another triangle's side without a
/// neighbour.
fn link_across_domains(mesh: &mut Mesh) {
    let mut open: HashMap<(u32, u32), (u32, usize)> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for i in 0..3 {
            if mesh.neighbors[t][i] == NO_NEIGHBOR {
                open.insert((tri[(i + 1) % 3], tri[(i + 2) % 3]), (t as u32, i));
            }
        }
    }
    for t in 0..mesh.triangles.len() {
        for i in 0..3 {
            if mesh.neighbors[t][i] != NO_NEIGHBOR {
                continue;
            }
            let tri = mesh.triangles[t];
            if let Some(&(other, _)) = open.get(&(tri[(i + 2) % 3], tri[(i + 1) % 3])) {
                mesh.neighbors[t][i] = other;
            }
        }
    }
}

/// The boundary edges of the domains meshed: one per ring use of a selected
/// domain, then the embedded line segments inside the selected domains;
/// a segment a domain split (`on_segment`) gives one edge per piece.
fn boundary_edges(
    mesh: &mut Mesh,
    node_of_global: &[u32],
    boundary: &Boundary,
    valid: &ValidGeometry,
    selected: &[i32],
    chain_domains: &[Option<i32>],
    on_segment: &SegmentPieces,
) {
    let node = |v: u32| node_of_global[v as usize];
    // The nodes from vertex a to vertex b of a chain in domain d, ends
    // included.
    let pieces = |d: i32, a: u32, b: u32| -> Vec<u32> {
        let mut nodes = vec![node(a)];
        if let Some(list) = on_segment.get(&(d, [a.min(b), a.max(b)])) {
            if a < b {
                nodes.extend(list.iter().map(|&(_, n)| n));
            } else {
                nodes.extend(list.iter().rev().map(|&(_, n)| n));
            }
        }
        nodes.push(node(b));
        nodes
    };
    let mut embedded = Vec::new();
    for (c, chain) in boundary.chains.iter().enumerate() {
        let edge = &valid.edges[chain.edge as usize];
        for u in edge.uses.iter().filter(|u| selected.contains(&u.domain)) {
            let mut push = |a: u32, b: u32| {
                for w in pieces(u.domain, a, b).windows(2) {
                    mesh.boundary_edges.push(BoundaryEdge {
                        nodes: [w[0], w[1]],
                        domain: u.domain,
                        ring: u.ring,
                        edge: u.edge,
                    });
                }
            };
            if u.forward {
                chain.vertices.windows(2).for_each(|w| push(w[0], w[1]));
            } else {
                chain
                    .vertices
                    .windows(2)
                    .rev()
                    .for_each(|w| push(w[1], w[0]));
            }
        }
        if let EdgeKind::Embedded { line, segment } = edge.kind {
            if let Some(d) = chain_domains[c].filter(|d| selected.contains(d)) {
                for w in chain.vertices.windows(2) {
                    for piece in pieces(d, w[0], w[1]).windows(2) {
                        embedded.push(BoundaryEdge {
                            nodes: [piece[0], piece[1]],
                            domain: 0,
                            ring: line,
                            edge: segment,
                        });
                    }
                }
            }
        }
    }
    mesh.boundary_edges.extend(embedded);
}
