//! The (2,3) pebble game of Jacobs and Hendrickson: generic rigidity in the plane, its rank and
//! its rigid components. The `full_rank` check plays it on Γ with the walls as one pinned body;
//! the rigid clusters of a solution play it on the solid contacts with each boundary group as
//! a body of its own. The numeric rank tolerance both readings share lives here too.

use std::collections::VecDeque;

use crate::model::graph::ContactGraph;

/// `R` counts as rank deficient when its smallest singular value is at most
/// `RANK_TOLERANCE · σ_max`: the numeric side of the rank the game decides combinatorially,
/// shared by the `full_rank` check and the rigid clusters.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// The most search steps the rigid-component decomposition spends before it reports only the
/// component of the walls.
pub const COMPONENT_BUDGET: u64 = 100_000_000;

/// A game played to the end: its state and the edges it accepted and rejected.
pub(crate) struct Played {
    /// The pebble state.
    pub(crate) game: Pebbles,
    /// Edges accepted as independent (scaffolds excluded).
    pub(crate) accepted: usize,
    /// Edges found redundant.
    pub(crate) redundant: usize,
}

/// Plays the game on `graph` with each of `bodies` (vertex sets of at least two) made rigid by
/// a minimally rigid scaffold placed directly in its final pebble state (`b_0 b_1`, `b_k b_0`,
/// `b_k b_1`) and marked as a rigid region; edges for which `skip` holds are left out. The edges
/// are played in breadth-first order from the bodies, so that most vertices arrive by two edges
/// into a rigid region and every further edge is decided by a shortcut.
pub(crate) fn play(
    graph: &ContactGraph,
    bodies: &[Vec<usize>],
    skip: impl Fn(usize, usize) -> bool,
) -> Played {
    let n = graph.vertex_count();
    let mut game = Pebbles::new(n);
    let mut ground = Vec::new();
    for body in bodies.iter().filter(|b| b.len() >= 2) {
        let (b0, b1) = (body[0] as u32, body[1] as u32);
        game.cover(b0, b1);
        game.link(b0, b1);
        for &bk in &body[2..] {
            let bk = bk as u32;
            game.cover(bk, b0);
            game.cover(bk, b1);
            game.link(bk, b0);
            game.link(bk, b1);
        }
        let id = game.new_region();
        for &g in body {
            game.region[g] = id;
        }
        ground.extend_from_slice(body);
    }
    let (mut accepted, mut redundant) = (0usize, 0usize);
    for [u, v] in bfs_edges(graph, &ground) {
        if skip(u, v) {
            continue;
        }
        if game.try_add(u as u32, v as u32) {
            accepted += 1;
        } else {
            redundant += 1;
        }
    }
    Played {
        game,
        accepted,
        redundant,
    }
}

/// `graph`'s edges in breadth-first order from `ground` (then from every unreached vertex): each
/// vertex's edges to vertices reached before it, in the order vertices are reached.
fn bfs_edges(graph: &ContactGraph, ground: &[usize]) -> Vec<[usize; 2]> {
    let n = graph.vertex_count();
    let mut rank = vec![usize::MAX; n];
    let mut order = Vec::with_capacity(n);
    let mut queue: VecDeque<usize> = VecDeque::new();
    let mut visit = |v: usize, order: &mut Vec<usize>, queue: &mut VecDeque<usize>| {
        if rank[v] == usize::MAX {
            rank[v] = order.len();
            order.push(v);
            queue.push_back(v);
        }
    };
    for &g in ground {
        visit(g, &mut order, &mut queue);
    }
    for start in 0..n {
        visit(start, &mut order, &mut queue);
        while let Some(v) = queue.pop_front() {
            for &(w, _) in graph.incident(v) {
                visit(w, &mut order, &mut queue);
            }
        }
    }
    let mut pos = vec![0usize; n];
    for (k, &v) in order.iter().enumerate() {
        pos[v] = k;
    }
    let mut edges = Vec::with_capacity(graph.edge_count());
    for &v in &order {
        for &(w, _) in graph.incident(v) {
            if pos[w] < pos[v] {
                edges.push([w, v]);
            }
        }
    }
    edges
}

const NONE: u32 = u32::MAX;

/// The state of a (2,3) pebble game: free pebbles, the edges each vertex covers, the accepted
/// edges and the rigid regions found so far.
pub(crate) struct Pebbles {
    free: Vec<u8>,
    out: Vec<[u32; 2]>,
    /// Undirected adjacency of accepted (and scaffold) edges.
    adj: Vec<Vec<u32>>,
    region: Vec<u32>,
    /// Union-find over region ids: two rigid regions that share two vertices are one.
    region_parent: Vec<u32>,
    stamp: Vec<u32>,
    generation: u32,
    parent: Vec<u32>,
    stack: Vec<u32>,
    visited: Vec<u32>,
    /// Search steps spent.
    pub(crate) work: u64,
}

impl Pebbles {
    pub(crate) fn new(n: usize) -> Self {
        Pebbles {
            free: vec![2; n],
            out: vec![[NONE; 2]; n],
            adj: vec![Vec::new(); n],
            region: vec![NONE; n],
            region_parent: Vec::new(),
            stamp: vec![0; n],
            generation: 0,
            parent: vec![NONE; n],
            stack: Vec::new(),
            visited: Vec::new(),
            work: 0,
        }
    }

    fn new_region(&mut self) -> u32 {
        let id = self.region_parent.len() as u32;
        self.region_parent.push(id);
        id
    }

    /// The region of `x` (`NONE`: none), its id resolved through the merges.
    fn region_of(&mut self, x: u32) -> u32 {
        let mut r = self.region[x as usize];
        if r == NONE {
            return NONE;
        }
        while self.region_parent[r as usize] != r {
            let up = self.region_parent[r as usize];
            self.region_parent[r as usize] = self.region_parent[up as usize];
            r = up;
        }
        self.region[x as usize] = r;
        r
    }

    /// `v` covers the edge to `w` with one of its pebbles.
    pub(crate) fn cover(&mut self, v: u32, w: u32) {
        self.free[v as usize] -= 1;
        self.add_out(v, w);
    }

    pub(crate) fn link(&mut self, v: u32, w: u32) {
        self.adj[v as usize].push(w);
        self.adj[w as usize].push(v);
    }

    fn add_out(&mut self, v: u32, w: u32) {
        let o = &mut self.out[v as usize];
        if o[0] == NONE {
            o[0] = w;
        } else {
            debug_assert_eq!(o[1], NONE, "a vertex covers at most two edges");
            o[1] = w;
        }
    }

    fn remove_out(&mut self, v: u32, w: u32) {
        let o = &mut self.out[v as usize];
        if o[0] == w {
            o[0] = o[1];
        }
        o[1] = NONE;
    }

    fn next_generation(&mut self) -> u32 {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        self.generation
    }

    /// Brings one more free pebble to `start` along a reversed path, never taking the pebbles
    /// of `lock` (which it may pass through). Leaves the explored set in `visited`.
    fn find_pebble(&mut self, start: u32, lock: u32) -> bool {
        let g = self.next_generation();
        self.visited.clear();
        self.stack.clear();
        self.stamp[start as usize] = g;
        self.visited.push(start);
        self.stack.push(start);
        while let Some(v) = self.stack.pop() {
            for w in self.out[v as usize] {
                if w == NONE || self.stamp[w as usize] == g {
                    continue;
                }
                self.work += 1;
                self.stamp[w as usize] = g;
                self.parent[w as usize] = v;
                self.visited.push(w);
                if w != lock && self.free[w as usize] > 0 {
                    self.free[w as usize] -= 1;
                    let mut c = w;
                    while c != start {
                        let p = self.parent[c as usize];
                        self.remove_out(p, c);
                        self.add_out(c, p);
                        c = p;
                    }
                    self.free[start as usize] += 1;
                    return true;
                }
                self.stack.push(w);
            }
        }
        false
    }

    pub(crate) fn gather(&mut self, v: u32, want: u8, lock: u32) -> bool {
        while self.free[v as usize] < want {
            if !self.find_pebble(v, lock) {
                return false;
            }
        }
        true
    }

    pub(crate) fn try_add(&mut self, u: u32, v: u32) -> bool {
        let (ru, rv) = (self.region_of(u), self.region_of(v));
        if ru != NONE && ru == rv {
            return false;
        }
        // An end with at most one edge so far lies in no rigid set with the other end: the edge
        // is independent (Henneberg), and that end covers it with its own pebble, no search.
        let fresh = |x: u32| self.adj[x as usize].len() <= 1 && self.free[x as usize] >= 1;
        let cover = if fresh(v) {
            Some((v, u))
        } else if fresh(u) {
            Some((u, v))
        } else if self.gather(u, 2, v) && self.gather(v, 2, u) {
            Some((v, u))
        } else {
            None
        };
        if let Some((x, y)) = cover {
            self.cover(x, y);
            self.link(u, v);
            for (x, y) in [(u, v), (v, u)] {
                let r = self.region_of(y);
                if r == NONE || self.region_of(x) == r {
                    continue;
                }
                let mut twice = false;
                for k in 0..self.adj[x as usize].len() {
                    let z = self.adj[x as usize][k];
                    if z != y && self.region_of(z) == r {
                        twice = true;
                        break;
                    }
                }
                if twice {
                    self.region[x as usize] = r;
                }
            }
            return true;
        }
        // The last failed search explored a rigid region holding u and v; a region it shares
        // two vertices with is rigid with it, and merges into it.
        let id = self.new_region();
        let mut shared: Vec<(u32, u32)> = Vec::new();
        for k in 0..=self.visited.len() + 1 {
            let x = match k {
                k if k < self.visited.len() => self.visited[k],
                k if k == self.visited.len() => u,
                _ => v,
            };
            let r = self.region_of(x);
            if r != NONE && r != id {
                match shared.iter_mut().find(|(q, _)| *q == r) {
                    Some((_, count)) => *count += 1,
                    None => shared.push((r, 1)),
                }
            }
            self.region[x as usize] = id;
        }
        for (r, count) in shared {
            if count >= 2 {
                self.region_parent[r as usize] = id;
            }
        }
        false
    }

    /// The rigid component of the edge `u v`: with three pebbles held on `u, v`, the vertices
    /// from which no free pebble is reachable.
    pub(crate) fn component(&mut self, u: u32, v: u32) -> Vec<bool> {
        let n = self.free.len();
        let (mut inside, mut outside) = (vec![0u32; n], vec![0u32; n]);
        self.grow(u as usize, v as usize, 1, &mut inside, &mut outside);
        inside.into_iter().map(|m| m == 1).collect()
    }

    /// Grows the rigid component of the edge `a b` (Jacobs and Hendrickson): three pebbles are
    /// held on its ends, and every neighbour of a member from which no free pebble can be
    /// reached joins, with all it reaches. `inside[x] == mark` marks the members,
    /// `outside[x] == mark` the vertices known to reach a free pebble. Returns the members.
    fn grow(
        &mut self,
        a: usize,
        b: usize,
        mark: u32,
        inside: &mut [u32],
        outside: &mut [u32],
    ) -> Vec<usize> {
        self.gather(a as u32, 2, b as u32);
        self.gather(b as u32, 1, a as u32);
        inside[a] = mark;
        inside[b] = mark;
        let mut members = vec![a, b];
        let mut k = 0;
        while k < members.len() {
            let x = members[k];
            k += 1;
            for idx in 0..self.adj[x].len() {
                let w = self.adj[x][idx] as usize;
                if inside[w] == mark || outside[w] == mark {
                    continue;
                }
                let g = self.next_generation();
                self.stack.clear();
                self.visited.clear();
                self.stack.push(w as u32);
                self.visited.push(w as u32);
                self.stamp[w] = g;
                // The vertex whose out-edge led to a free pebble (or to a vertex known to reach
                // one): it and the path back to w reach it too.
                let mut reached = (self.free[w] > 0).then_some(w as u32);
                while reached.is_none() {
                    let Some(y) = self.stack.pop() else { break };
                    for z in self.out[y as usize] {
                        if z == NONE {
                            continue;
                        }
                        let zu = z as usize;
                        if inside[zu] == mark || self.stamp[zu] == g {
                            continue;
                        }
                        self.work += 1;
                        if outside[zu] == mark || self.free[zu] > 0 {
                            outside[zu] = mark;
                            reached = Some(y);
                            break;
                        }
                        self.stamp[zu] = g;
                        self.parent[zu] = y;
                        self.visited.push(z);
                        self.stack.push(z);
                    }
                }
                match reached {
                    // Only the path is known to reach a free pebble; the other vertices visited
                    // stay undecided for a later search.
                    Some(mut y) => loop {
                        outside[y as usize] = mark;
                        if y as usize == w {
                            break;
                        }
                        y = self.parent[y as usize];
                    },
                    // Whatever w reaches reaches no free pebble: all of it is rigid with the edge.
                    None => {
                        for idx2 in 0..self.visited.len() {
                            let y = self.visited[idx2] as usize;
                            inside[y] = mark;
                            members.push(y);
                        }
                    }
                }
            }
        }
        members
    }

    /// Every rigid component, as vertex counts, largest first (`None` beyond the budget).
    pub(crate) fn all_components(&mut self) -> Option<Vec<usize>> {
        let n = self.free.len();
        let (mut inside, mut outside) = (vec![0u32; n], vec![0u32; n]);
        let mut covered: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut sizes = Vec::new();
        for u in 0..n {
            for idx in 0..self.adj[u].len() {
                let v = self.adj[u][idx] as usize;
                if v < u || covered[u].contains(&(v as u32)) {
                    continue;
                }
                let mark = sizes.len() as u32 + 1;
                let members = self.grow(u, v, mark, &mut inside, &mut outside);
                if self.work > COMPONENT_BUDGET {
                    return None;
                }
                for &x in &members {
                    for k in 0..self.adj[x].len() {
                        let y = self.adj[x][k];
                        if inside[y as usize] == mark && !covered[x].contains(&y) {
                            covered[x].push(y);
                            covered[y as usize].push(x as u32);
                        }
                    }
                }
                sizes.push(members.len());
            }
        }
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        Some(sizes)
    }

    /// The rigid clusters of the edges of `graph`: every edge belongs to exactly one, and two
    /// clusters share at most one vertex (a hinge). Returns the cluster of each edge of `graph`
    /// (`None` for an edge the game was not played on, which `keep` rejects) and each
    /// cluster's vertices, in the order found.
    ///
    /// For each edge not yet in a cluster, three pebbles are held on its ends; the cluster grows
    /// from them by the vertices from which no free pebble can be reached (Jacobs and
    /// Hendrickson). Membership is marked by the cluster's number, so each cluster costs its
    /// own size and the searches from its neighbours, not `O(N)`.
    pub(crate) fn clusters(
        &mut self,
        graph: &ContactGraph,
        keep: impl Fn(usize) -> bool,
    ) -> (Vec<Option<usize>>, Vec<Vec<usize>>) {
        let n = self.free.len();
        let mut of_edge: Vec<Option<usize>> = vec![None; graph.edge_count()];
        let mut clusters: Vec<Vec<usize>> = Vec::new();
        // inside[x] == c + 1: x is in cluster c; outside[x] == c + 1: x reaches a free pebble
        // while cluster c is grown.
        let mut inside = vec![0u32; n];
        let mut outside = vec![0u32; n];
        for (e, &[a, b]) in graph.edges().iter().enumerate() {
            if of_edge[e].is_some() || !keep(e) {
                continue;
            }
            let c = clusters.len();
            let mut members = self.grow(a, b, c as u32 + 1, &mut inside, &mut outside);
            let mark = c as u32 + 1;
            for &x in &members {
                for &(y, f) in graph.incident(x) {
                    if inside[y] == mark && of_edge[f].is_none() && keep(f) {
                        of_edge[f] = Some(c);
                    }
                }
            }
            members.sort_unstable();
            clusters.push(members);
        }
        (of_edge, clusters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clusters of `edges` on `n` vertices with no body, as sorted vertex sets.
    fn clusters_of(n: usize, edges: &[[usize; 2]]) -> (Vec<Option<usize>>, Vec<Vec<usize>>) {
        let graph = ContactGraph::from_edges(n, edges.iter().copied());
        let mut played = play(&graph, &[], |_, _| false);
        played.game.clusters(&graph, |_| true)
    }

    #[test]
    fn a_triangle_is_one_cluster() {
        let (of, clusters) = clusters_of(3, &[[0, 1], [1, 2], [0, 2]]);
        assert_eq!(clusters, [vec![0, 1, 2]]);
        assert!(of.iter().all(|c| *c == Some(0)));
    }

    #[test]
    fn two_triangles_on_a_hinge_are_two_clusters() {
        let (_, clusters) = clusters_of(5, &[[0, 1], [1, 2], [0, 2], [2, 3], [3, 4], [2, 4]]);
        assert_eq!(clusters.len(), 2);
        assert!(clusters.contains(&vec![0, 1, 2]) && clusters.contains(&vec![2, 3, 4]));
    }

    #[test]
    fn a_square_is_rigid_only_with_its_diagonal() {
        let square = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let (_, clusters) = clusters_of(4, &square);
        assert_eq!(
            clusters.len(),
            4,
            "every bar is its own cluster: {clusters:?}"
        );
        let mut braced = square.to_vec();
        braced.push([0, 2]);
        let (_, clusters) = clusters_of(4, &braced);
        assert_eq!(clusters, [vec![0, 1, 2, 3]]);
    }

    #[test]
    fn a_redundant_bar_joins_the_cluster_it_lies_in() {
        let k4 = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]];
        let (of, clusters) = clusters_of(4, &k4);
        assert_eq!(clusters.len(), 1);
        assert!(of.iter().all(|c| *c == Some(0)));
    }

    #[test]
    fn a_triangulated_patch_stays_one_cluster_without_one_bond() {
        // Two rows of a triangular lattice, 2 × 4 vertices: every bond but one is still rigid.
        let mut bonds = vec![];
        for k in 0..3 {
            bonds.push([k, k + 1]);
            bonds.push([4 + k, 4 + k + 1]);
        }
        for k in 0..4 {
            bonds.push([k, 4 + k]);
        }
        for k in 0..3 {
            bonds.push([k + 1, 4 + k]);
        }
        let (_, whole) = clusters_of(8, &bonds);
        assert_eq!(whole, [(0..8).collect::<Vec<_>>()]);
        // Without the rung 1–4 the strip hinges: triangles 0-1-4… fall apart into two clusters.
        let missing: Vec<[usize; 2]> = bonds.iter().copied().filter(|b| *b != [1, 4]).collect();
        let (_, parts) = clusters_of(8, &missing);
        assert!(parts.len() > 1, "{parts:?}");
        for (i, a) in parts.iter().enumerate() {
            for b in &parts[i + 1..] {
                assert!(
                    a.iter().filter(|x| b.contains(x)).count() <= 1,
                    "{a:?} {b:?}"
                );
            }
        }
    }

    #[test]
    fn a_triangulated_lattice_without_one_bond_is_still_one_cluster() {
        // Three rows of four, every cell split by a diagonal: 23 bars for 2 · 12 − 3 = 21.
        let at = |r: usize, c: usize| 4 * r + c;
        let mut bonds = vec![];
        for r in 0..3 {
            for c in 0..3 {
                bonds.push([at(r, c), at(r, c + 1)]);
            }
        }
        for r in 0..2 {
            for c in 0..4 {
                bonds.push([at(r, c), at(r + 1, c)]);
            }
            for c in 0..3 {
                bonds.push([at(r, c + 1), at(r + 1, c)]);
            }
        }
        let inner = [at(1, 1), at(1, 2)];
        let missing: Vec<[usize; 2]> = bonds.iter().copied().filter(|b| *b != inner).collect();
        let (of, clusters) = clusters_of(12, &missing);
        assert_eq!(clusters, [(0..12).collect::<Vec<_>>()]);
        assert!(of.iter().all(|c| *c == Some(0)));
    }

    #[test]
    fn a_body_makes_its_vertices_one_cluster() {
        // Two wall vertices 0, 1 made one body, and vertex 2 hung on both: one cluster; without
        // the body the two bars are two.
        let graph = ContactGraph::from_edges(3, [[0, 2], [1, 2]]);
        let mut played = play(&graph, &[vec![0, 1]], |_, _| false);
        let (_, clusters) = played.game.clusters(&graph, |_| true);
        assert_eq!(clusters, [vec![0, 1, 2]]);
        let (_, loose) = clusters_of(3, &[[0, 2], [1, 2]]);
        assert_eq!(loose.len(), 2);
    }
}
