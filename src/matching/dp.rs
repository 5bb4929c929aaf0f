//! The paper's dynamic programme: instructions matched, in order, to groups of consecutive
//! descriptions, with descriptions skipped at a cost.
//!
//! # The recurrence
//!
//! Descriptions `s_1..s_M` (one per segment, in time order), instructions `i_1..i_N`. Each
//! instruction `j` gets a non-empty group of consecutive descriptions `s_a..s_b`; groups are
//! in instruction order and do not overlap; every description in no group is *skipped*. The
//! cost of a matching is
//!
//! ```text
//! sum over instructions j with group a_j..b_j of  C_dist D(a_j, j) + C_group GD(a_j, b_j)
//!   + C_skip * (number of skipped descriptions)
//! ```
//!
//! where `D(a, j)` is the distance between description `s_a` and instruction `i_j` (WMD, or
//! `C_nothing` when `s_a` is "nothing"), and `GD(a, b) = sum_{t=a}^{b-1} d(s_t, s_{t+1})` is
//! the distance accumulated along the group from one description to the next (0 for a group
//! of one). The paper's formula, with its garbled indices put right (the group starts after
//! the `k` skipped descriptions, so both `D` and `GD` start at `i + k`), is, for the next
//! unmatched description `i` and the next instruction `j`:
//!
//! ```text
//! DP[i, j] = min over k >= 0, l >= 0 with i + k + l <= M of
//!              C_skip k + C_dist D(i + k, j) + C_group GD(i + k, i + k + l) + DP[i + k + l + 1, j + 1]
//! ```
//!
//! Boundary conditions:
//! - `DP[i, N + 1] = C_skip (M - i + 1)`: descriptions after the last instruction's group are
//!   skipped, and cost `C_skip` each like every other skipped description (unintended motion
//!   after the task is no different from unintended motion during it);
//! - `DP[i, j] = +inf` when fewer descriptions remain than instructions
//!   (`M - i + 1 < N - j + 1`): every instruction needs at least one description;
//! - the answer is `DP[1, 1]`. With `M < N` no matching exists: [`align`] returns
//!   [`MatchError::TooFewDescriptions`]; with `N = 0` it returns
//!   [`MatchError::NoInstructions`].
//!
//! It is computed in `O(N M^2)` in the equivalent form that skips one description at a time,
//! `DP[i, j] = min(C_skip + DP[i + 1, j], G[i, j])` with
//! `G[i, j] = C_dist D(i, j) + min_{b >= i} (C_group GD(i, b) + DP[b + 1, j + 1])`.
//! Ties go to matching over skipping and then to the shorter group, so results are
//! deterministic.

use serde::{Deserialize, Serialize};

/// Coefficients of the matching cost.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default)]
pub struct MatchParams {
    /// Weight of the distance between an instruction and the first description of its group.
    pub c_dist: f64,
    /// Weight of the distance accumulated along a group.
    pub c_group: f64,
    /// Cost of each skipped description.
    pub c_skip: f64,
    /// Distance between any instruction (or description) and a "nothing" description.
    pub c_nothing: f64,
    /// Whether `c_nothing` is also the distance between a "nothing" description and a
    /// neighbouring description inside a group (the project's reading; default). The paper
    /// sets `C_nothing` only between an instruction and "nothing"; without this, a "nothing"
    /// inside a group adds no distance to it.
    pub nothing_in_groups: bool,
    /// Whether a run of consecutive "nothing" descriptions is matched or skipped as one
    /// description (the project's reading; default): one idle period costs one `C_skip`
    /// however many pieces the splitter cut it into. The paper counts every description.
    pub nothing_runs_once: bool,
}

impl Default for MatchParams {
    /// Defaults for WMD on unit-length vectors (distances in [0, 2]), chosen as follows.
    ///
    /// - `c_dist = 1`, `c_group = 1`: the instruction distance and the group distance are the
    ///   same kind of quantity (WMD between sentences); only their ratio to `c_skip` matters.
    /// - `c_skip = 0.7`: a description joins the group before it when its WMD to its
    ///   predecessor is below `c_skip / c_group`, and is skipped otherwise. On the embedded
    ///   GloVe vectors, descriptions of the same action in other words lie at 0-0.6 (e.g.
    ///   "open the microwave door" / "pull the microwave door open" 0.24, "pick up the cup" /
    ///   "lift the cup" 0.60) and descriptions of different actions at 0.92-1.03 (see the
    ///   `default_skip_separates_paraphrases` test), so 0.7 splits the two with a margin on
    ///   both sides.
    /// - `c_nothing = 2`: the largest WMD two sentences can have on unit vectors (the same as
    ///   a sentence with no known words), so a "nothing" section is matched or grouped only
    ///   when there is no other way (the paper: "to make it difficult to match a section
    ///   captioned nothing").
    fn default() -> Self {
        MatchParams {
            c_dist: 1.0,
            c_group: 1.0,
            c_skip: 0.7,
            c_nothing: 2.0,
            nothing_in_groups: true,
            nothing_runs_once: true,
        }
    }
}

impl MatchParams {
    /// Checks that every coefficient is a finite number >= 0.
    pub fn check(&self) -> Result<(), MatchError> {
        for (name, v) in [
            ("c_dist", self.c_dist),
            ("c_group", self.c_group),
            ("c_skip", self.c_skip),
            ("c_nothing", self.c_nothing),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(MatchError::Parameter(format!(
                    "{name} must be a finite number >= 0 (got {v})"
                )));
            }
        }
        Ok(())
    }
}

/// Why a matching could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MatchError {
    /// There are no instructions to match.
    #[error("no instructions to match")]
    NoInstructions,
    /// Fewer descriptions than instructions: each instruction needs at least one.
    #[error("{instructions} instructions but only {descriptions} descriptions: each instruction needs at least one description (segment)")]
    TooFewDescriptions {
        /// Number of instructions.
        instructions: usize,
        /// Number of descriptions.
        descriptions: usize,
    },
    /// An instruction or description is empty or blank.
    #[error("{what} {index} is empty")]
    EmptySentence {
        /// "instruction" or "description".
        what: &'static str,
        /// Its position, from 1.
        index: usize,
    },
    /// An instruction none of whose words the word vectors know: nothing to match it by.
    #[error("instruction {index} \"{text}\" has no word in the vocabulary of the word vectors")]
    NoKnownWord {
        /// Its position, from 1.
        index: usize,
        /// The instruction.
        text: String,
    },
    /// The number of descriptions differs from the number of segments.
    #[error(
        "{descriptions} descriptions for {segments} segments: give one description per segment"
    )]
    CountMismatch {
        /// Number of descriptions.
        descriptions: usize,
        /// Number of segments.
        segments: usize,
    },
    /// A distance is negative, NaN or infinite, or the matrix has the wrong shape.
    #[error("invalid distances: {0}")]
    Distances(String),
    /// A coefficient is out of range.
    #[error("invalid parameter: {0}")]
    Parameter(String),
}

/// One instruction's group of consecutive descriptions.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Group {
    /// Index of the instruction, from 0.
    pub instruction: usize,
    /// Index of the group's first description, from 0.
    pub first: usize,
    /// Index of the group's last description (inclusive).
    pub last: usize,
    /// `D(first, instruction)`.
    pub distance: f64,
    /// `GD(first, last)`: distances between consecutive descriptions of the group, summed.
    pub group_distance: f64,
    /// `C_dist * distance + C_group * group_distance`.
    pub cost: f64,
}

/// The optimal matching.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Alignment {
    /// One group per instruction, in order.
    pub groups: Vec<Group>,
    /// Descriptions in no group, ascending.
    pub skipped: Vec<usize>,
    /// `DP[1, 1]`: group costs plus `C_skip` per skipped description.
    pub total_cost: f64,
}

#[derive(Clone, Copy)]
enum Choice {
    Skip,
    Group(usize),
    None,
}

/// Solves the DP. `distance[j][a]` is `D(a, j)` (instruction `j`, description `a`, "nothing"
/// already replaced by `C_nothing`); `consecutive[t]` is the distance between descriptions
/// `t` and `t + 1` (length `M - 1`).
pub fn align(
    distance: &[Vec<f64>],
    consecutive: &[f64],
    params: &MatchParams,
) -> Result<Alignment, MatchError> {
    params.check()?;
    let n = distance.len();
    if n == 0 {
        return Err(MatchError::NoInstructions);
    }
    let m = distance[0].len();
    if m < n {
        return Err(MatchError::TooFewDescriptions {
            instructions: n,
            descriptions: m,
        });
    }
    if let Some(j) = distance.iter().position(|row| row.len() != m) {
        return Err(MatchError::Distances(format!(
            "row {j} has {} entries, row 0 has {m}",
            distance[j].len()
        )));
    }
    if consecutive.len() != m - 1 {
        return Err(MatchError::Distances(format!(
            "{} consecutive distances for {m} descriptions (expected {})",
            consecutive.len(),
            m - 1
        )));
    }
    let bad = |v: f64| !v.is_finite() || v < 0.0;
    if distance
        .iter()
        .flatten()
        .chain(consecutive)
        .any(|&v| bad(v))
    {
        return Err(MatchError::Distances(
            "distances must be finite numbers >= 0".into(),
        ));
    }
    // prefix[k] = sum of consecutive[..k], so GD(a, b) = prefix[b] - prefix[a].
    let mut prefix = vec![0.0; m];
    for t in 1..m {
        prefix[t] = prefix[t - 1] + consecutive[t - 1];
    }
    let gd = |a: usize, b: usize| prefix[b] - prefix[a];
    let w = m + 1;
    let mut dp = vec![f64::INFINITY; (n + 1) * w];
    let mut choice = vec![Choice::None; (n + 1) * w];
    for i in 0..=m {
        dp[n * w + i] = params.c_skip * (m - i) as f64;
    }
    for j in (0..n).rev() {
        let need = n - j;
        for i in (0..=m).rev() {
            if m - i < need {
                continue;
            }
            let mut best = f64::INFINITY;
            let mut pick = Choice::None;
            // The group i..=b leaves m - b - 1 descriptions for the n - j - 1 instructions after.
            for b in i..=(m - need) {
                let c = params.c_dist * distance[j][i]
                    + params.c_group * gd(i, b)
                    + dp[(j + 1) * w + b + 1];
                if c < best {
                    best = c;
                    pick = Choice::Group(b);
                }
            }
            if i < m {
                let c = params.c_skip + dp[j * w + i + 1];
                if c < best {
                    best = c;
                    pick = Choice::Skip;
                }
            }
            dp[j * w + i] = best;
            choice[j * w + i] = pick;
        }
    }
    let mut groups = Vec::with_capacity(n);
    let mut skipped = Vec::new();
    let (mut i, mut j) = (0usize, 0usize);
    while j < n {
        match choice[j * w + i] {
            Choice::Skip => {
                skipped.push(i);
                i += 1;
            }
            Choice::Group(b) => {
                let (d, g) = (distance[j][i], gd(i, b));
                groups.push(Group {
                    instruction: j,
                    first: i,
                    last: b,
                    distance: d,
                    group_distance: g,
                    cost: params.c_dist * d + params.c_group * g,
                });
                i = b + 1;
                j += 1;
            }
            Choice::None => {
                return Err(MatchError::Distances(
                    "no feasible matching (internal)".into(),
                ))
            }
        }
    }
    skipped.extend(i..m);
    Ok(Alignment {
        groups,
        skipped,
        total_cost: dp[0],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: MatchParams = MatchParams {
        c_dist: 1.0,
        c_group: 1.0,
        c_skip: 0.6,
        c_nothing: 2.0,
        nothing_in_groups: true,
        nothing_runs_once: false,
    };

    fn spans(a: &Alignment) -> Vec<(usize, usize)> {
        a.groups.iter().map(|g| (g.first, g.last)).collect()
    }

    /// Exhaustive search over all matchings, straight from the cost definition.
    fn brute_force(distance: &[Vec<f64>], consecutive: &[f64], p: &MatchParams) -> f64 {
        fn go(
            j: usize,
            start: usize,
            d: &[Vec<f64>],
            c: &[f64],
            p: &MatchParams,
            used: usize,
        ) -> f64 {
            let (n, m) = (d.len(), d[0].len());
            if j == n {
                return p.c_skip * (m - used) as f64;
            }
            let mut best = f64::INFINITY;
            for a in start..m {
                for b in a..m {
                    let gd: f64 = c[a..b].iter().sum();
                    let cost = p.c_dist * d[j][a] + p.c_group * gd;
                    best = best.min(cost + go(j + 1, b + 1, d, c, p, used + b - a + 1));
                }
            }
            best
        }
        go(0, 0, distance, consecutive, p, 0)
    }

    #[test]
    fn one_to_one() {
        // Three instructions, three descriptions, each closest to its own.
        let d = vec![
            vec![0.1, 0.9, 0.8],
            vec![0.9, 0.2, 0.9],
            vec![0.8, 0.9, 0.3],
        ];
        let a = align(&d, &[0.9, 0.9], &P).unwrap();
        assert_eq!(spans(&a), [(0, 0), (1, 1), (2, 2)]);
        assert!(a.skipped.is_empty());
        assert!((a.total_cost - 0.6).abs() < 1e-12);
        assert_eq!(a.groups[1].cost, 0.2);
    }

    #[test]
    fn skipped_nothing() {
        // d0 "open door", d1 "nothing", d2 "take cup". Matching d1 anywhere costs C_nothing = 2
        // (as a group start) or C_group * 2 (grouped): skipping it costs 0.6.
        let d = vec![vec![0.1, 2.0, 0.9], vec![0.9, 2.0, 0.15]];
        let a = align(&d, &[2.0, 2.0], &P).unwrap();
        assert_eq!(spans(&a), [(0, 0), (2, 2)]);
        assert_eq!(a.skipped, [1]);
        assert!((a.total_cost - (0.1 + 0.15 + 0.6)).abs() < 1e-12);
    }

    #[test]
    fn group_of_two() {
        // d0 "open the door", d1 "pull the door open" (0.3 from d0), d2 "take the cup".
        // Grouping d0..d1 for instruction 0 costs 0.1 + 0.3 = 0.4 < 0.1 + skip 0.6.
        let d = vec![vec![0.1, 0.35, 0.9], vec![0.9, 0.85, 0.2]];
        let a = align(&d, &[0.3, 0.8], &P).unwrap();
        assert_eq!(spans(&a), [(0, 1), (2, 2)]);
        assert!(a.skipped.is_empty());
        assert!((a.groups[0].group_distance - 0.3).abs() < 1e-12);
        assert!((a.total_cost - 0.6).abs() < 1e-12);
    }

    #[test]
    fn unintended_action_between_two_instructions() {
        // d0 "open the door", d1 "scratch head" (0.9 from both neighbours), d2 "take the cup".
        // Grouping d1 with d0 costs 0.9, starting instruction 1 at d1 costs 0.95 + 0.9; skipping
        // costs 0.6.
        let d = vec![vec![0.1, 0.95, 0.9], vec![0.9, 0.95, 0.2]];
        let a = align(&d, &[0.9, 0.9], &P).unwrap();
        assert_eq!(spans(&a), [(0, 0), (2, 2)]);
        assert_eq!(a.skipped, [1]);
        assert!((a.total_cost - 0.9).abs() < 1e-12);
        // When the unintended action is close to its neighbour (0.5 < C_skip), it is grouped.
        let a = align(&d, &[0.5, 0.9], &P).unwrap();
        assert_eq!(spans(&a), [(0, 1), (2, 2)]);
    }

    #[test]
    fn leading_and_trailing_descriptions_cost_c_skip() {
        // d0 "wave", d1 "open door", d2 "wave". One instruction matches d1 alone.
        let d = vec![vec![0.9, 0.1, 0.9]];
        let a = align(&d, &[0.9, 0.9], &P).unwrap();
        assert_eq!(spans(&a), [(1, 1)]);
        assert_eq!(a.skipped, [0, 2]);
        assert!((a.total_cost - (0.1 + 1.2)).abs() < 1e-12);
    }

    #[test]
    fn more_instructions_than_descriptions() {
        let d = vec![vec![0.1, 0.2], vec![0.3, 0.4], vec![0.5, 0.6]];
        assert_eq!(
            align(&d, &[0.5], &P).unwrap_err(),
            MatchError::TooFewDescriptions {
                instructions: 3,
                descriptions: 2
            }
        );
        assert_eq!(align(&[], &[], &P).unwrap_err(), MatchError::NoInstructions);
    }

    #[test]
    fn as_many_descriptions_as_instructions_forces_one_to_one() {
        // Even a "nothing" (C_nothing) must be matched when nothing else is left.
        let d = vec![vec![0.1, 2.0], vec![2.0, 2.0]];
        let a = align(&d, &[2.0], &P).unwrap();
        assert_eq!(spans(&a), [(0, 0), (1, 1)]);
        assert!((a.total_cost - 2.1).abs() < 1e-12);
    }

    #[test]
    fn bad_distances_and_parameters() {
        let d = vec![vec![0.1, f64::NAN]];
        assert!(matches!(
            align(&d, &[0.0], &P),
            Err(MatchError::Distances(_))
        ));
        let d = vec![vec![0.1, 0.2], vec![0.1]];
        assert!(matches!(
            align(&d, &[0.0], &P),
            Err(MatchError::Distances(_))
        ));
        let d = vec![vec![0.1, 0.2]];
        assert!(matches!(align(&d, &[], &P), Err(MatchError::Distances(_))));
        let p = MatchParams { c_skip: -1.0, ..P };
        assert!(matches!(
            align(&d, &[0.1], &p),
            Err(MatchError::Parameter(_))
        ));
    }

    #[test]
    fn dp_equals_exhaustive_search() {
        // Deterministic pseudo-random cases, checked against enumeration of all matchings.
        let mut seed = 0x2545F4914F6CDD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            let n = 1 + (next() * 3.0) as usize;
            let m = n + (next() * 4.0) as usize;
            let d: Vec<Vec<f64>> = (0..n)
                .map(|_| (0..m).map(|_| next() * 2.0).collect())
                .collect();
            let c: Vec<f64> = (0..m - 1).map(|_| next() * 2.0).collect();
            let p = MatchParams {
                c_dist: 0.5 + next(),
                c_group: 0.5 + next(),
                c_skip: next(),
                c_nothing: 2.0,
                nothing_in_groups: true,
                nothing_runs_once: false,
            };
            let a = align(&d, &c, &p).unwrap();
            let want = brute_force(&d, &c, &p);
            assert!(
                (a.total_cost - want).abs() < 1e-9,
                "{} vs {want}",
                a.total_cost
            );
            // The reported groups and skips add up to the total.
            let sum: f64 =
                a.groups.iter().map(|g| g.cost).sum::<f64>() + p.c_skip * a.skipped.len() as f64;
            assert!((sum - a.total_cost).abs() < 1e-9);
            let covered: usize = a.groups.iter().map(|g| g.last - g.first + 1).sum();
            assert_eq!(covered + a.skipped.len(), m);
        }
    }
}
