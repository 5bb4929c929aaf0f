//! Sampling-based motion planning in joint space, for the moves that the straight tool paths
//! and their detours cannot make clear of the scene: a bidirectional rapidly-exploring random
//! tree (RRT-Connect, Kuffner and LaValle 2000), optionally with every sample projected onto a
//! constraint (a carried cup kept upright, as in Berenson et al.'s CBiRRT), and shortcutting of
//! the path found.
//!
//! The planner knows nothing of the physics: it is given a validity test of configurations
//! (the collision checker with a clearance) and returns waypoints whose straight joint-space
//! segments pass that test at the given resolution.

use super::motion::{max_joint_delta, SplitMix};
use crate::robot::Chain;

/// The most configurations both trees of a query may hold together before it gives up. The
/// nearest node is found by a linear scan, so a query costs the square of its trees' size; an
/// infeasible query on an arm with little room (a 6-joint arm reaching into an opening) grew
/// past a million nodes and ran for minutes. Below this cap a query costs well under a second.
pub const MAX_TREE_NODES: usize = 20_000;

/// Moves a configuration onto a constraint in place; false where it cannot.
pub type Projection<'a> = &'a dyn Fn(&mut [f64]) -> bool;

/// The settings of one planning query.
pub struct Query<'a> {
    /// The arm's chain (joint limits for sampling).
    pub chain: &'a Chain,
    /// Whether a configuration is allowed (clear of the scene, within the constraint).
    pub valid: &'a dyn Fn(&[f64]) -> bool,
    /// Moves a configuration onto the constraint in place; false where it cannot.
    pub project: Option<Projection<'a>>,
    /// Largest joint change (rad) between configurations checked along a segment.
    pub resolution: f64,
    /// Length (rad, Euclidean in joint space) of one extension of a tree.
    pub step: f64,
    /// The most samples drawn before giving up.
    pub max_samples: usize,
    /// Seed of the sampler (the same query plans the same path).
    pub seed: u64,
}

/// A node of a tree: its configuration and its parent's index (None at a root).
struct Node {
    q: Vec<f64>,
    parent: Option<usize>,
}

/// What one extension of a tree towards a configuration did.
#[derive(PartialEq)]
enum Extend {
    Reached,
    Advanced,
    Trapped,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

impl Query<'_> {
    /// Whether the straight joint-space segment from `a` to `b` is valid throughout (its end
    /// included, its start assumed).
    pub fn segment_valid(&self, a: &[f64], b: &[f64]) -> bool {
        let n = (max_joint_delta(a, b) / self.resolution).ceil().max(1.0) as usize;
        let mut q = vec![0.0; a.len()];
        (1..=n).all(|k| {
            let s = k as f64 / n as f64;
            for ((qi, x), y) in q.iter_mut().zip(a).zip(b) {
                *qi = x + (y - x) * s;
            }
            (self.valid)(&q)
        })
    }

    fn sample(&self, rng: &mut SplitMix) -> Vec<f64> {
        self.chain
            .joints
            .iter()
            .map(|j| {
                let (lo, hi) = (
                    j.lower.max(-std::f64::consts::PI),
                    j.upper.min(std::f64::consts::PI),
                );
                lo + rng.uniform() * (hi - lo)
            })
            .collect()
    }

    fn nearest(tree: &[Node], q: &[f64]) -> usize {
        let mut best = (f64::MAX, 0);
        for (i, n) in tree.iter().enumerate() {
            let d = distance(&n.q, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// Moves `q` onto the constraint (within the joint limits), where there is one; false
    /// where the projection fails.
    fn constrain(&self, q: &mut [f64]) -> bool {
        if let Some(project) = self.project {
            if !project(q) {
                return false;
            }
            self.chain.clamp(q);
        }
        true
    }

    /// The configuration one step from `from` towards `to`, on the constraint, or `to` itself
    /// when it is within a step (then true); None where the projection fails.
    fn towards(&self, from: &[f64], to: &[f64]) -> Option<(Vec<f64>, bool)> {
        let d = distance(from, to);
        if d <= self.step {
            return Some((to.to_vec(), true));
        }
        let s = self.step / d;
        let mut q: Vec<f64> = from.iter().zip(to).map(|(a, b)| a + (b - a) * s).collect();
        self.constrain(&mut q).then_some((q, false))
    }

    /// One step of `tree` from its node nearest `target` towards it.
    fn extend(&self, tree: &mut Vec<Node>, target: &[f64]) -> Extend {
        let near = Self::nearest(tree, target);
        let from = tree[near].q.clone();
        let Some((q, reached)) = self.towards(&from, target) else {
            return Extend::Trapped;
        };
        // A projection that ran far off stays out of the tree.
        if !reached && self.project.is_some() && distance(&from, &q) > 2.0 * self.step {
            return Extend::Trapped;
        }
        if !self.chain.within_limits(&q) || !self.segment_valid(&from, &q) {
            return Extend::Trapped;
        }
        tree.push(Node {
            q,
            parent: Some(near),
        });
        if reached {
            Extend::Reached
        } else {
            Extend::Advanced
        }
    }

    /// Extends `tree` towards `target` until it gets there or is blocked.
    fn connect(&self, tree: &mut Vec<Node>, target: &[f64]) -> Extend {
        for _ in 0..200 {
            match self.extend(tree, target) {
                Extend::Advanced => {}
                other => return other,
            }
        }
        Extend::Trapped
    }

    /// The configurations from the root of `tree` to node `i`.
    fn branch(tree: &[Node], mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![tree[i].q.clone()];
        while let Some(p) = tree[i].parent {
            out.push(tree[p].q.clone());
            i = p;
        }
        out.reverse();
        out
    }

    /// Waypoints from `start` to one of `goals` whose segments are valid, or None when none
    /// is found within the sample budget (or before the trees hold [`MAX_TREE_NODES`]). Invalid goals are left out; the start must be valid.
    pub fn connect_goals(&self, start: &[f64], goals: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
        let goals: Vec<&Vec<f64>> = goals.iter().filter(|g| (self.valid)(g)).collect();
        if goals.is_empty() {
            return None;
        }
        for g in &goals {
            if self.segment_valid(start, g) {
                return Some(vec![start.to_vec(), (*g).clone()]);
            }
        }
        let mut a = vec![Node {
            q: start.to_vec(),
            parent: None,
        }];
        let mut b: Vec<Node> = goals
            .iter()
            .map(|g| Node {
                q: (*g).clone(),
                parent: None,
            })
            .collect();
        let mut rng = SplitMix(self.seed);
        // Whether tree `a` is the start's.
        let mut a_is_start = true;
        for _ in 0..self.max_samples {
            if a.len() + b.len() > MAX_TREE_NODES {
                return None;
            }
            let mut s = self.sample(&mut rng);
            if !self.constrain(&mut s) {
                continue;
            }
            if self.extend(&mut a, &s) != Extend::Trapped {
                let Some(new) = a.last().map(|n| n.q.clone()) else {
                    continue;
                };
                if self.connect(&mut b, &new) == Extend::Reached {
                    let (ia, ib) = (a.len() - 1, b.len() - 1);
                    let (mut head, mut tail) = (Self::branch(&a, ia), Self::branch(&b, ib));
                    if !a_is_start {
                        std::mem::swap(&mut head, &mut tail);
                    }
                    // The two branches meet in the same configuration.
                    tail.pop();
                    tail.reverse();
                    head.extend(tail);
                    return Some(head);
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        None
    }

    /// The way from `a` to `b` as configurations after `a` (`b` last) whose straight segments
    /// are valid: the straight segment itself, or under a constraint, steps towards `b` each
    /// projected onto it. None where that is blocked.
    pub fn join(&self, a: &[f64], b: &[f64]) -> Option<Vec<Vec<f64>>> {
        if self.project.is_none() {
            return self.segment_valid(a, b).then(|| vec![b.to_vec()]);
        }
        let mut out: Vec<Vec<f64>> = Vec::new();
        let mut q = a.to_vec();
        let limit = (3.0 * distance(a, b) / self.step).ceil() as usize + 2;
        for _ in 0..limit {
            let (next, reached) = self.towards(&q, b)?;
            // Each step must bring the way nearer to `b`.
            let nearer = reached || distance(&next, b) < distance(&q, b);
            if !nearer || !self.segment_valid(&q, &next) {
                return None;
            }
            out.push(next.clone());
            if reached {
                return Some(out);
            }
            q = next;
        }
        None
    }

    /// A shorter path through the same free space: random pairs of points along the path
    /// joined (see [`Query::join`]) where that is clear, then, from each waypoint, a join to
    /// the farthest later one that can be joined.
    pub fn shortcut(&self, path: Vec<Vec<f64>>, rounds: usize) -> Vec<Vec<f64>> {
        let mut path = path;
        let mut rng = SplitMix(self.seed ^ 0x5c0f);
        for _ in 0..rounds {
            if path.len() < 3 {
                break;
            }
            let lengths: Vec<f64> = path.windows(2).map(|w| distance(&w[0], &w[1])).collect();
            let total: f64 = lengths.iter().sum();
            // The segment and the point on it at arc length `s`.
            let at = |s: f64| -> (usize, Vec<f64>) {
                let mut s = s;
                for (i, l) in lengths.iter().enumerate() {
                    if s <= *l || i + 1 == lengths.len() {
                        let f = if *l > 0.0 {
                            (s / l).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let q = path[i]
                            .iter()
                            .zip(&path[i + 1])
                            .map(|(a, b)| a + (b - a) * f)
                            .collect();
                        return (i, q);
                    }
                    s -= l;
                }
                (0, path[0].clone())
            };
            let (mut a, mut b) = (rng.uniform() * total, rng.uniform() * total);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            let ((i, qa), (j, qb)) = (at(a), at(b));
            if i == j {
                continue;
            }
            // Points between waypoints lie on the constraint only approximately.
            let (qa, qb) = if self.project.is_some() {
                (path[i].clone(), path[j + 1].clone())
            } else {
                (qa, qb)
            };
            let Some(way) = self.join(&qa, &qb) else {
                continue;
            };
            let old: f64 = lengths[i..=j].iter().sum();
            let mut new = distance(&path[i], &qa);
            let mut prev = qa.clone();
            for q in &way {
                new += distance(&prev, q);
                prev = q.clone();
            }
            if new >= old - 1e-9 {
                continue;
            }
            // path[..=i], qa, the way to qb, path[j + 1..]; under a constraint qa and qb are
            // path[i] and path[j + 1] themselves, which dedup leaves once.
            let mut next: Vec<Vec<f64>> = path[..=i].to_vec();
            next.push(qa);
            next.extend(way);
            next.extend_from_slice(&path[j + 1..]);
            next.dedup();
            path = next;
        }
        // Greedy pass: from each waypoint, straight to the farthest one that can be joined.
        let mut out = vec![path[0].clone()];
        let mut i = 0;
        while i + 1 < path.len() {
            let mut j = path.len() - 1;
            let way = loop {
                if j == i + 1 {
                    break vec![path[j].clone()];
                }
                if let Some(w) = self.join(&path[i], &path[j]) {
                    break w;
                }
                j -= 1;
            };
            out.extend(way);
            i = j;
        }
        out
    }
}

/// Joint positions every `dt` along the polyline `path`, in one minimum-jerk motion whose
/// peak joint speed is `rate` (rad/s): the arc length is measured in the largest joint change,
/// so that no joint goes faster than the path parameter.
pub fn timed(path: &[Vec<f64>], rate: f64, dt: f64) -> Vec<Vec<f64>> {
    if path.is_empty() {
        return Vec::new();
    }
    let lengths: Vec<f64> = path
        .windows(2)
        .map(|w| max_joint_delta(&w[0], &w[1]))
        .collect();
    let total: f64 = lengths.iter().sum();
    let duration = (1.875 * total / rate).max(0.25);
    let n = ((duration / dt).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    let mut before = 0.0;
    for k in 1..=n {
        let s = super::motion::min_jerk(k as f64 / n as f64) * total;
        while seg + 1 < lengths.len() && s > before + lengths[seg] {
            before += lengths[seg];
            seg += 1;
        }
        let Some(l) = lengths.get(seg) else {
            out.push(path[0].clone());
            continue;
        };
        let f = if *l > 0.0 {
            ((s - before) / l).clamp(0.0, 1.0)
        } else {
            1.0
        };
        out.push(
            path[seg]
                .iter()
                .zip(&path[seg + 1])
                .map(|(a, b)| a + (b - a) * f)
                .collect(),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Iso3;
    use crate::robot::ChainJoint;
    use rapier3d::glamx::DVec3;

    /// A planar two-link arm (unit links about z) for planning tests in the plane of its
    /// joint angles.
    fn planar() -> Chain {
        let joint = |name: &str, x: f64| ChainJoint {
            name: name.into(),
            urdf_index: 0,
            origin: Iso3::from_parts(DVec3::new(x, 0.0, 0.0), Default::default()),
            axis: DVec3::Z,
            prismatic: false,
            lower: -3.0,
            upper: 3.0,
        };
        Chain {
            base: Iso3::IDENTITY,
            joints: vec![joint("a", 0.0), joint("b", 1.0)],
            tool: Iso3::from_parts(DVec3::new(1.0, 0.0, 0.0), Default::default()),
            rest: None,
        }
    }

    /// A wall across joint space at q0 in [-0.2, 0.2] with a gap only at q1 > 2.5: the
    /// straight segment is blocked, a path exists round the end of the wall.
    fn walled(q: &[f64]) -> bool {
        !(q[0].abs() < 0.2 && q[1] < 2.5)
    }

    fn query<'a>(chain: &'a Chain, valid: &'a dyn Fn(&[f64]) -> bool) -> Query<'a> {
        Query {
            chain,
            valid,
            project: None,
            resolution: 0.02,
            step: 0.2,
            max_samples: 4000,
            seed: 7,
        }
    }

    #[test]
    fn finds_a_way_round_a_wall_and_every_segment_is_clear() {
        let chain = planar();
        let q = query(&chain, &walled);
        let (start, goal) = (vec![-1.0, 0.0], vec![1.0, 0.0]);
        assert!(!q.segment_valid(&start, &goal));
        let path = q
            .connect_goals(&start, std::slice::from_ref(&goal))
            .expect("a path");
        assert_eq!(path.first(), Some(&start));
        assert_eq!(path.last(), Some(&goal));
        let short = q.shortcut(path, 100);
        assert_eq!(short.first(), Some(&start));
        assert_eq!(short.last(), Some(&goal));
        for w in short.windows(2) {
            assert!(q.segment_valid(&w[0], &w[1]));
        }
        // It must pass through the gap: some waypoint beyond q1 = 2.5 (by hand: the only
        // way from q0 < 0 to q0 > 0).
        assert!(short.iter().any(|p| p[1] >= 2.5 - 1e-9));
    }

    #[test]
    fn a_timed_route_passes_its_waypoints_and_keeps_to_the_joint_rate() {
        // Two legs of 0.6 and 0.4 rad (largest joint change) at 1 rad/s: one minimum-jerk
        // motion of 1.875 * 1.0 / 1.0 s whose peak speed is the rate (by hand: 1.875 L / T).
        let path = vec![vec![0.0, 0.0], vec![0.6, 0.3], vec![0.6, -0.1]];
        let dt = 1.0 / 120.0;
        let plan = timed(&path, 1.0, dt);
        assert_eq!(plan.len(), (1.875f64 / dt).ceil() as usize);
        assert!(max_joint_delta(plan.last().unwrap(), &path[2]) < 1e-12);
        let mut prev = path[0].clone();
        let mut peak: f64 = 0.0;
        for q in &plan {
            peak = peak.max(max_joint_delta(q, &prev) / dt);
            prev = q.clone();
        }
        assert!(peak <= 1.0 + 1e-6 && peak > 0.95, "peak {peak}");
        // It goes through the corner: some configuration lies on it.
        assert!(plan.iter().any(|q| max_joint_delta(q, &path[1]) < 0.02));
        // A single configuration is held; no configuration, no plan.
        assert!(timed(&path[..1], 1.0, dt).iter().all(|q| q == &path[0]));
        assert!(timed(&[], 1.0, dt).is_empty());
    }

    #[test]
    fn no_path_where_the_goal_is_walled_in() {
        let chain = planar();
        let boxed = |q: &[f64]| {
            !((q[0] - 1.0).abs() < 0.5 && (q[1]).abs() < 0.5) || distance(q, &[1.0, 0.0]) < 0.2
        };
        let q = query(&chain, &boxed);
        let path = q.connect_goals(&[-1.0, 0.0], &[vec![1.0, 0.0]]);
        assert!(path.is_none());
    }

    #[test]
    fn projected_samples_stay_on_the_constraint() {
        // Constraint: q0 + q1 = 0.5 (the planar tool's heading fixed).
        let chain = planar();
        let valid = |q: &[f64]| (q[0] + q[1] - 0.5).abs() < 1e-3 && walled(q);
        let project = |q: &mut [f64]| {
            let e = (q[0] + q[1] - 0.5) / 2.0;
            q[0] -= e;
            q[1] -= e;
            true
        };
        let mut q = query(&chain, &valid);
        q.project = Some(&project);
        let (start, goal) = (vec![-1.0, 1.5], vec![1.0, -0.5]);
        let path = q.connect_goals(&start, std::slice::from_ref(&goal));
        // The constraint line crosses the wall at q1 = 0.5 - q0 < 2.5: no way through.
        assert!(path.is_none());
        // Without the wall, the path lies on the line.
        let open = |q: &[f64]| (q[0] + q[1] - 0.5).abs() < 1e-3;
        let mut q = query(&chain, &open);
        q.project = Some(&project);
        let path = q.connect_goals(&start, &[goal]).expect("a path");
        assert!(path.iter().all(|p| (p[0] + p[1] - 0.5).abs() < 1e-3));
    }
}
