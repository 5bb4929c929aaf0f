//! Word Mover's Distance (Kusner et al., 2015) between sentences.
//!
//! A sentence becomes a normalised bag of words ([`Document`]): its known words (after
//! tokenisation and stop-word removal; unknown words are dropped and reported), each weighted
//! by its count over the number of known tokens. The WMD between two documents is the exact
//! earth mover's distance between the bags, moving weight from the words of one to the words of
//! the other at a cost equal to the Euclidean distance between their vectors:
//!
//! ```text
//! WMD(a, b) = min_{T >= 0} sum_{p,q} T_pq |x_p - y_q|   s.t.  sum_q T_pq = a_p,  sum_p T_pq = b_q
//! ```
//!
//! The transportation problem is solved exactly by [`emd`] (the transportation simplex, with
//! successive shortest paths as a fallback), checked against brute-force vertex enumeration
//! and against gensim / POT. [`relaxed_wmd`] is the relaxed lower bound of Kusner et al.
//! (each side's mass moved to its nearest word on the other side, the larger of the two).
//!
//! **Vectors are normalised to unit length by default** ([`WmdOptions::normalize`]), as
//! gensim 4's `KeyedVectors.wmdistance(norm=True)` does: distances then lie in [0, 2]
//! whatever the embedding, so the matching coefficients do not depend on the vectors' scale.
//! With `normalize: false` the raw vectors are used (gensim `norm=False`, and the original
//! WMD paper).
//!
//! **Sentences with no known words.** When either document has no known word, the distance
//! is [`Wmd::no_words_distance`]: an upper bound of any WMD between real documents (2 for
//! unit vectors, twice the largest vector norm otherwise), unless both token lists are
//! identical, which is distance 0. Such a sentence is as far from everything as two sentences
//! can be; it is never NaN or infinite (gensim returns infinity here).

use super::embeddings::Embeddings;
use super::tokenize::Tokenizer;

/// How sentences are compared.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WmdOptions {
    /// Normalise word vectors to unit length before measuring distances (gensim's `norm`).
    pub normalize: bool,
    /// Distance used when a sentence has no known words; `None` for the default upper bound.
    pub no_words_distance: Option<f64>,
}

impl Default for WmdOptions {
    /// Unit vectors (gensim 4's default) and the default no-words distance.
    fn default() -> Self {
        WmdOptions {
            normalize: true,
            no_words_distance: None,
        }
    }
}

/// A sentence as a normalised bag of known words, ready for WMD.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    /// The tokens after stop-word removal, including unknown ones, in order.
    pub tokens: Vec<String>,
    /// The distinct known words, in order of first appearance.
    pub words: Vec<String>,
    /// Weight of each distinct known word (count / number of known tokens); sums to 1.
    pub weights: Vec<f64>,
    /// Tokens without a vector, in order (dropped from the bag).
    pub unknown: Vec<String>,
    ids: Vec<usize>,
    vectors: Vec<f32>,
}

impl Document {
    /// True when no token has a vector.
    pub fn has_no_known_words(&self) -> bool {
        self.words.is_empty()
    }
}

/// Word Mover's Distance over a vocabulary, with a tokenizer and options.
#[derive(Clone, Debug)]
pub struct Wmd<'e> {
    embeddings: &'e Embeddings,
    tokenizer: Tokenizer,
    options: WmdOptions,
}

impl<'e> Wmd<'e> {
    /// A WMD over `embeddings`.
    pub fn new(embeddings: &'e Embeddings, tokenizer: Tokenizer, options: WmdOptions) -> Wmd<'e> {
        Wmd {
            embeddings,
            tokenizer,
            options,
        }
    }

    /// The vocabulary.
    pub fn embeddings(&self) -> &'e Embeddings {
        self.embeddings
    }

    /// The options.
    pub fn options(&self) -> &WmdOptions {
        &self.options
    }

    /// The distance given when a sentence has no known words (see the module docs).
    pub fn no_words_distance(&self) -> f64 {
        self.options
            .no_words_distance
            .unwrap_or(if self.options.normalize {
                2.0
            } else {
                2.0 * self.embeddings.max_norm()
            })
    }

    /// Tokenises a sentence and builds its bag of known words.
    pub fn document(&self, text: &str) -> Document {
        let tokens = self.tokenizer.tokenize(text);
        self.document_from_tokens(tokens)
    }

    /// Builds the bag of known words of already tokenised text (no stop-word removal).
    pub fn document_from_tokens<S: AsRef<str>>(
        &self,
        tokens: impl IntoIterator<Item = S>,
    ) -> Document {
        let tokens: Vec<String> = tokens.into_iter().map(|t| t.as_ref().to_owned()).collect();
        let dim = self.embeddings.dim();
        let mut words: Vec<String> = Vec::new();
        let mut counts: Vec<f64> = Vec::new();
        let mut vectors: Vec<f32> = Vec::new();
        let mut ids = Vec::new();
        let mut unknown = Vec::new();
        let mut known = 0usize;
        for t in &tokens {
            let Some(id) = self.embeddings.id(t) else {
                unknown.push(t.clone());
                continue;
            };
            let v = self.embeddings.vector(id);
            known += 1;
            if let Some(i) = words.iter().position(|w| w == t) {
                counts[i] += 1.0;
                continue;
            }
            words.push(t.clone());
            ids.push(id);
            counts.push(1.0);
            if self.options.normalize {
                let norm = norm(v) as f32;
                if norm > 0.0 {
                    vectors.extend(v.iter().map(|&x| x / norm));
                } else {
                    vectors.extend_from_slice(v);
                }
            } else {
                vectors.extend_from_slice(v);
            }
        }
        debug_assert_eq!(vectors.len(), words.len() * dim);
        let weights = counts.iter().map(|c| c / known as f64).collect();
        Document {
            tokens,
            words,
            weights,
            unknown,
            ids,
            vectors,
        }
    }

    fn vector<'d>(&self, d: &'d Document, i: usize) -> &'d [f32] {
        let dim = self.embeddings.dim();
        &d.vectors[i * dim..(i + 1) * dim]
    }

    /// The cost matrix between the words of `a` (rows) and `b` (columns), row-major.
    pub fn cost_matrix(&self, a: &Document, b: &Document) -> Vec<f64> {
        let mut c = Vec::with_capacity(a.words.len() * b.words.len());
        for i in 0..a.words.len() {
            let x = self.vector(a, i);
            for j in 0..b.words.len() {
                c.push(euclidean(x, self.vector(b, j)));
            }
        }
        c
    }

    /// The exact Word Mover's Distance between two documents.
    pub fn distance(&self, a: &Document, b: &Document) -> f64 {
        if let Some(d) = self.degenerate(a, b) {
            return d;
        }
        emd(&a.weights, &b.weights, &self.cost_matrix(a, b))
    }

    /// The relaxed WMD lower bound between two documents (never above [`Wmd::distance`]).
    pub fn relaxed(&self, a: &Document, b: &Document) -> f64 {
        if let Some(d) = self.degenerate(a, b) {
            return d;
        }
        relaxed_wmd(&a.weights, &b.weights, &self.cost_matrix(a, b))
    }

    /// The exact WMD between two sentences.
    pub fn sentence_distance(&self, a: &str, b: &str) -> f64 {
        self.distance(&self.document(a), &self.document(b))
    }

    /// The word-distance table of all the words of `docs`.
    pub fn word_table<'d>(&self, docs: impl IntoIterator<Item = &'d Document>) -> WordTable {
        let mut slot = std::collections::HashMap::new();
        let mut vecs: Vec<&[f32]> = Vec::new();
        for d in docs {
            for (i, &id) in d.ids.iter().enumerate() {
                slot.entry(id).or_insert_with(|| {
                    vecs.push(self.vector(d, i));
                    vecs.len() - 1
                });
            }
        }
        let n = vecs.len();
        let mut dist = vec![0.0; n * n];
        for i in 0..n {
            for j in i + 1..n {
                let d = euclidean(vecs[i], vecs[j]);
                dist[i * n + j] = d;
                dist[j * n + i] = d;
            }
        }
        WordTable { slot, n, dist }
    }

    /// The exact WMD between two documents whose words are all in `table` (else computed
    /// directly, the same value).
    pub fn distance_with(&self, table: &WordTable, a: &Document, b: &Document) -> f64 {
        match (table.slots(a), table.slots(b)) {
            (Some(sa), Some(sb)) => self.distance_slots(table, a, &sa, b, &sb, &mut Vec::new()),
            _ => self.distance(a, b),
        }
    }

    /// [`Wmd::distance_with`] with the documents' slots in `table` ([`WordTable::slots`])
    /// looked up beforehand and a reusable cost buffer: the inner loop of a matching.
    pub fn distance_slots(
        &self,
        table: &WordTable,
        a: &Document,
        slots_a: &[usize],
        b: &Document,
        slots_b: &[usize],
        cost: &mut Vec<f64>,
    ) -> f64 {
        if let Some(d) = self.degenerate(a, b) {
            return d;
        }
        cost.clear();
        for &r in slots_a {
            let row = &table.dist[r * table.n..(r + 1) * table.n];
            cost.extend(slots_b.iter().map(|&c| row[c]));
        }
        emd(&a.weights, &b.weights, cost)
    }

    fn degenerate(&self, a: &Document, b: &Document) -> Option<f64> {
        if a.words.is_empty() || b.words.is_empty() {
            return Some(if a.tokens == b.tokens {
                0.0
            } else {
                self.no_words_distance()
            });
        }
        None
    }
}

/// Euclidean distance between two vectors, accumulated in `f64` (in eight independent lanes,
/// so that the loop vectorises).
pub fn euclidean(x: &[f32], y: &[f32]) -> f64 {
    let mut acc = [0f64; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (p, q) in xc.zip(yc) {
        for k in 0..8 {
            let d = f64::from(p[k]) - f64::from(q[k]);
            acc[k] += d * d;
        }
    }
    let mut tail = 0.0;
    for (&p, &q) in xr.iter().zip(yr) {
        let d = f64::from(p) - f64::from(q);
        tail += d * d;
    }
    (acc.iter().sum::<f64>() + tail).sqrt()
}

/// Euclidean norm of a vector, accumulated in `f64` in eight lanes.
pub fn norm(x: &[f32]) -> f64 {
    let mut acc = [0f64; 8];
    let chunks = x.chunks_exact(8);
    let tail: f64 = chunks
        .remainder()
        .iter()
        .map(|&p| f64::from(p).powi(2))
        .sum();
    for p in chunks {
        for k in 0..8 {
            acc[k] += f64::from(p[k]) * f64::from(p[k]);
        }
    }
    (acc.iter().sum::<f64>() + tail).sqrt()
}

/// Distances between every pair of distinct words of a set of documents, computed once so
/// that many WMDs over the same words (a whole matching) reuse them.
#[derive(Clone, Debug)]
pub struct WordTable {
    slot: std::collections::HashMap<usize, usize>,
    n: usize,
    dist: Vec<f64>,
}

impl WordTable {
    /// The number of distinct words.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no words.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The slot of each of a document's words, or `None` if one is not in the table.
    pub fn slots(&self, d: &Document) -> Option<Vec<usize>> {
        d.ids.iter().map(|id| self.slot.get(id).copied()).collect()
    }
}

/// The relaxed WMD: `max(sum_p a_p min_q c_pq, sum_q b_q min_p c_pq)`, a lower bound of
/// [`emd`] with the same arguments.
pub fn relaxed_wmd(a: &[f64], b: &[f64], cost: &[f64]) -> f64 {
    let (n, m) = (a.len(), b.len());
    let mut rows = 0.0;
    let mut col_min = vec![f64::INFINITY; m];
    for i in 0..n {
        let row = &cost[i * m..(i + 1) * m];
        let mut lo = f64::INFINITY;
        for (j, &c) in row.iter().enumerate() {
            lo = lo.min(c);
            col_min[j] = col_min[j].min(c);
        }
        rows += a[i] * lo;
    }
    let cols: f64 = b.iter().zip(&col_min).map(|(w, c)| w * c).sum();
    rows.max(cols)
}

/// Mass below this is treated as zero by [`emd`].
const EPS: f64 = 1e-13;

/// The exact earth mover's distance: the minimum of `sum T_ij cost[i * m + j]` over transport
/// plans `T >= 0` with row sums `supply` and column sums `demand` (both summing to the same
/// total, normally 1), solved exactly by the transportation simplex: a least-cost starting
/// basis, then pivots on the most negative reduced cost until every reduced cost is >= 0,
/// which proves optimality (LP duality). Should the simplex not converge (degenerate
/// cycling; never seen in the tests), successive shortest augmenting paths with node
/// potentials finish the job: each augmentation saturates a supply, a demand or a reverse arc,
/// and the final plan is optimal because the residual network has no negative cycle.
///
/// Empty sides give 0. `cost` must hold `supply.len() * demand.len()` non-negative entries
/// (a programming error otherwise: it panics, as slice indexing does).
pub fn emd(supply: &[f64], demand: &[f64], cost: &[f64]) -> f64 {
    let (n, m) = (supply.len(), demand.len());
    assert_eq!(
        cost.len(),
        n * m,
        "cost matrix must be supply.len() x demand.len()"
    );
    if n == 0 || m == 0 {
        return 0.0;
    }
    // One side with a single point: everything goes to (or from) it.
    if n == 1 {
        return demand.iter().zip(cost).map(|(b, c)| b * c).sum();
    }
    if m == 1 {
        return supply.iter().zip(cost).map(|(a, c)| a * c).sum();
    }
    thread_local! {
        static SOLVER: std::cell::RefCell<EmdSolver> = std::cell::RefCell::new(EmdSolver::default());
    }
    SOLVER.with(|s| {
        let mut s = s.borrow_mut();
        if !s.simplex(supply, demand, cost) {
            s.solve(supply, demand, cost);
        }
        s.flow.iter().zip(cost).map(|(f, c)| f * c).sum()
    })
}

/// The optimal transport plan of [`emd`], row-major `supply.len() x demand.len()`.
pub fn transport_plan(supply: &[f64], demand: &[f64], cost: &[f64]) -> Vec<f64> {
    assert_eq!(cost.len(), supply.len() * demand.len());
    let mut s = EmdSolver::default();
    if !s.simplex(supply, demand, cost) {
        s.solve(supply, demand, cost);
    }
    s.flow
}

/// The same plan by successive shortest paths only (the fallback of [`emd`]).
pub fn transport_plan_ssp(supply: &[f64], demand: &[f64], cost: &[f64]) -> Vec<f64> {
    assert_eq!(cost.len(), supply.len() * demand.len());
    let mut s = EmdSolver::default();
    s.solve(supply, demand, cost);
    s.flow
}

/// Buffers of the solvers, reused from one problem to the next.
#[derive(Default)]
struct EmdSolver {
    a_rem: Vec<f64>,
    b_rem: Vec<f64>,
    flow: Vec<f64>,
    pot: Vec<f64>,
    dist: Vec<f64>,
    prev: Vec<usize>,
    done: Vec<bool>,
    order: Vec<u64>,
    basic: Vec<(usize, usize)>,
    in_basis: Vec<bool>,
    known: Vec<bool>,
    queue: Vec<usize>,
    via: Vec<usize>,
    cycle: Vec<usize>,
    adj_start: Vec<usize>,
    adj: Vec<(usize, usize)>,
    parent: Vec<(usize, usize)>,
    depth: Vec<usize>,
}

impl EmdSolver {
    /// The transportation simplex (MODI): a least-cost starting basis (a spanning tree of
    /// `n + m - 1` cells), then pivots on the most negative reduced cost `c_ij - u_i - v_j`
    /// around the tree cycle it closes, until none is negative. Leaves the plan in `flow`.
    /// Returns false (plan unusable) if it has not converged after many pivots, which can
    /// only come of degenerate cycling; the caller then falls back to [`EmdSolver::solve`].
    fn simplex(&mut self, supply: &[f64], demand: &[f64], cost: &[f64]) -> bool {
        let (n, m) = (supply.len(), demand.len());
        let nodes = n + m;
        self.a_rem.clear();
        self.a_rem.extend_from_slice(supply);
        self.b_rem.clear();
        self.b_rem.extend_from_slice(demand);
        self.flow.clear();
        self.flow.resize(n * m, 0.0);
        self.in_basis.clear();
        self.in_basis.resize(n * m, false);
        // Cells by increasing cost (rounded to f32, whose bit patterns order like the
        // non-negative numbers they encode: only the starting basis depends on the order).
        self.order.clear();
        self.order.extend(
            cost.iter()
                .enumerate()
                .map(|(k, &c)| (u64::from((c as f32).max(0.0).to_bits()) << 32) | k as u64),
        );
        self.order.sort_unstable();
        self.basic.clear();
        // Row i is node i, column j is node n + j; `done` marks closed lines.
        self.done.clear();
        self.done.resize(nodes, false);
        let (mut open_rows, mut open_cols) = (n, m);
        for k in 0..self.order.len() {
            let cell = (self.order[k] & 0xffff_ffff) as usize;
            let (i, j) = (cell / m, cell % m);
            if self.done[i] || self.done[n + j] {
                continue;
            }
            let x = self.a_rem[i].min(self.b_rem[j]);
            self.a_rem[i] -= x;
            self.b_rem[j] -= x;
            self.flow[cell] = x;
            self.in_basis[cell] = true;
            self.basic.push((i, j));
            if open_rows == 1 && open_cols == 1 {
                break;
            }
            let close_row = if open_rows == 1 {
                false
            } else if open_cols == 1 {
                true
            } else {
                self.a_rem[i] <= self.b_rem[j]
            };
            if close_row {
                self.done[i] = true;
                open_rows -= 1;
            } else {
                self.done[n + j] = true;
                open_cols -= 1;
            }
        }
        if self.basic.len() != nodes - 1 {
            return false;
        }
        // pot[0..n] = u, pot[n..] = v.
        self.pot.clear();
        self.pot.resize(nodes, 0.0);
        let max_pivots = 50 + 4 * n * m;
        for _ in 0..max_pivots {
            // The tree's adjacency (compressed rows), then potentials along it from row 0,
            // u_i + v_j = c_ij on basic cells, with parents and depths for the cycle search.
            self.adj_start.clear();
            self.adj_start.resize(nodes + 1, 0);
            for &(i, j) in &self.basic {
                self.adj_start[i + 1] += 1;
                self.adj_start[n + j + 1] += 1;
            }
            for v in 0..nodes {
                self.adj_start[v + 1] += self.adj_start[v];
            }
            self.adj.clear();
            self.adj.resize(2 * self.basic.len(), (0, 0));
            self.via.clear();
            self.via.extend_from_slice(&self.adj_start[..nodes]);
            for (b, &(i, j)) in self.basic.iter().enumerate() {
                self.adj[self.via[i]] = (n + j, b);
                self.via[i] += 1;
                self.adj[self.via[n + j]] = (i, b);
                self.via[n + j] += 1;
            }
            self.known.clear();
            self.known.resize(nodes, false);
            self.parent.clear();
            self.parent.resize(nodes, (usize::MAX, usize::MAX));
            self.depth.clear();
            self.depth.resize(nodes, 0);
            self.known[0] = true;
            self.pot[0] = 0.0;
            self.queue.clear();
            self.queue.push(0);
            let mut head = 0;
            while head < self.queue.len() {
                let node = self.queue[head];
                head += 1;
                for k in self.adj_start[node]..self.adj_start[node + 1] {
                    let (other, b) = self.adj[k];
                    if !self.known[other] {
                        self.known[other] = true;
                        let (i, j) = self.basic[b];
                        self.pot[other] = cost[i * m + j] - self.pot[node];
                        self.parent[other] = (node, b);
                        self.depth[other] = self.depth[node] + 1;
                        self.queue.push(other);
                    }
                }
            }
            if self.queue.len() != nodes {
                return false;
            }
            // Entering cell: the most negative reduced cost.
            let mut enter = usize::MAX;
            let mut most = -1e-12;
            for i in 0..n {
                for j in 0..m {
                    let cell = i * m + j;
                    if self.in_basis[cell] {
                        continue;
                    }
                    let r = cost[cell] - self.pot[i] - self.pot[n + j];
                    if r < most {
                        most = r;
                        enter = cell;
                    }
                }
            }
            if enter == usize::MAX {
                return true;
            }
            // The tree path from column j0 to row i0, through their lowest common ancestor.
            let (i0, j0) = (enter / m, n + enter % m);
            self.cycle.clear();
            self.via.clear();
            let (mut x, mut y) = (j0, i0);
            while x != y {
                if self.depth[x] >= self.depth[y] {
                    let (px, b) = self.parent[x];
                    self.cycle.push(b);
                    x = px;
                } else {
                    let (py, b) = self.parent[y];
                    self.via.push(b);
                    y = py;
                }
            }
            self.cycle.extend(self.via.iter().rev());
            // With the entering cell (+), the path closes the cycle: its first cell shares
            // column j0 and gives up flow (-), the next takes it (+), and so on; the last
            // shares row i0 and is - again. The - cell with the least flow leaves.
            let mut theta = f64::INFINITY;
            let mut leave = usize::MAX;
            for (k, &b) in self.cycle.iter().enumerate() {
                let (i, j) = self.basic[b];
                if k % 2 == 0 && self.flow[i * m + j] < theta {
                    theta = self.flow[i * m + j];
                    leave = b;
                }
            }
            if leave == usize::MAX {
                return false;
            }
            for (k, &b) in self.cycle.iter().enumerate() {
                let (i, j) = self.basic[b];
                if k % 2 == 0 {
                    self.flow[i * m + j] -= theta;
                } else {
                    self.flow[i * m + j] += theta;
                }
            }
            let (li, lj) = self.basic[leave];
            let out = li * m + lj;
            self.flow[out] = 0.0;
            self.flow[enter] = theta;
            self.in_basis[out] = false;
            self.in_basis[enter] = true;
            self.basic[leave] = (enter / m, enter % m);
        }
        false
    }

    fn solve(&mut self, supply: &[f64], demand: &[f64], cost: &[f64]) {
        let (n, m) = (supply.len(), demand.len());
        // Nodes: 0 = S, 1..=n supplies, n+1..=n+m demands, n+m+1 = T.
        let nodes = n + m + 2;
        let t_node = nodes - 1;
        let reset = |v: &mut Vec<f64>, len: usize, x: f64| {
            v.clear();
            v.resize(len, x);
        };
        self.a_rem.clear();
        self.a_rem.extend_from_slice(supply);
        self.b_rem.clear();
        self.b_rem.extend_from_slice(demand);
        reset(&mut self.flow, n * m, 0.0);
        reset(&mut self.pot, nodes, 0.0);
        reset(&mut self.dist, nodes, 0.0);
        self.prev.clear();
        self.prev.resize(nodes, usize::MAX);
        self.done.clear();
        self.done.resize(nodes, false);
        let EmdSolver {
            a_rem,
            b_rem,
            flow,
            pot,
            dist,
            prev,
            done,
            ..
        } = self;
        let max_rounds = 4 * (n + m) * (n + m) + 16;
        for _ in 0..max_rounds {
            dist.fill(f64::INFINITY);
            done.fill(false);
            dist[0] = 0.0;
            loop {
                // Dense Dijkstra: the graphs here have a few dozen nodes.
                let mut u = usize::MAX;
                let mut best = f64::INFINITY;
                for (v, (&d, &dn)) in dist.iter().zip(done.iter()).enumerate() {
                    if !dn && d < best {
                        best = d;
                        u = v;
                    }
                }
                if u == usize::MAX || u == t_node {
                    break;
                }
                done[u] = true;
                let base = best + pot[u];
                if u == 0 {
                    for i in 0..n {
                        if a_rem[i] > EPS {
                            let nd = base - pot[1 + i];
                            let nd = nd.max(best);
                            if nd < dist[1 + i] {
                                dist[1 + i] = nd;
                                prev[1 + i] = 0;
                            }
                        }
                    }
                } else if u <= n {
                    let i = u - 1;
                    let row = &cost[i * m..(i + 1) * m];
                    for (j, &c) in row.iter().enumerate() {
                        let v = n + 1 + j;
                        if !done[v] {
                            let nd = (base + c - pot[v]).max(best);
                            if nd < dist[v] {
                                dist[v] = nd;
                                prev[v] = u;
                            }
                        }
                    }
                } else {
                    let j = u - n - 1;
                    for i in 0..n {
                        let v = 1 + i;
                        if flow[i * m + j] > EPS && !done[v] {
                            let nd = (base - cost[i * m + j] - pot[v]).max(best);
                            if nd < dist[v] {
                                dist[v] = nd;
                                prev[v] = u;
                            }
                        }
                    }
                    if b_rem[j] > EPS {
                        let nd = (base - pot[t_node]).max(best);
                        if nd < dist[t_node] {
                            dist[t_node] = nd;
                            prev[t_node] = u;
                        }
                    }
                }
            }
            if !dist[t_node].is_finite() {
                break;
            }
            let dt = dist[t_node];
            for (p, &d) in pot.iter_mut().zip(dist.iter()) {
                *p += d.min(dt);
            }
            // Bottleneck along the path T <- ... <- S.
            let mut delta = f64::INFINITY;
            let mut v = t_node;
            while v != 0 {
                let u = prev[v];
                let cap = if u == 0 {
                    a_rem[v - 1]
                } else if v == t_node {
                    b_rem[u - n - 1]
                } else if u <= n {
                    f64::INFINITY
                } else {
                    flow[(v - 1) * m + (u - n - 1)]
                };
                delta = delta.min(cap);
                v = u;
            }
            let mut v = t_node;
            while v != 0 {
                let u = prev[v];
                if u == 0 {
                    a_rem[v - 1] -= delta;
                } else if v == t_node {
                    b_rem[u - n - 1] -= delta;
                } else if u <= n {
                    flow[(u - 1) * m + (v - n - 1)] += delta;
                } else {
                    flow[(v - 1) * m + (u - n - 1)] -= delta;
                }
                v = u;
            }
        }
    }
}

#[cfg(test)]
mod tests;
