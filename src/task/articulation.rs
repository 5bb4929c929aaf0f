//! Articulation models fitted to a hand path: revolute (a door about a hinge), prismatic (a
//! drawer along a rail) and static (the hand did not move), chosen by BIC, after Sturm,
//! Stachniss and Burgard, "A Probabilistic Framework for Learning Kinematic Models of
//! Articulated Objects" (JAIR 41, 2011).
//!
//! # Fitting
//!
//! * **Revolute**: a total-least-squares plane through the points (the eigenvector of the
//!   smallest eigenvalue of their covariance, from a hand-rolled Jacobi eigen-solver), then a
//!   circle in that plane: the algebraic Kasa fit as a start, refined by Levenberg–Marquardt
//!   on the geometric distance `|p - c| - r`. The axis is the plane normal, signed so that the
//!   right-hand rule about it gives the motion (the swept angle from the first to the last
//!   point is non-negative); the hinge point is the circle centre.
//! * **Prismatic**: the principal direction of the points (largest eigenvalue), signed along
//!   the motion; the travel is the projected distance from the first to the last point.
//! * **Static**: the mean position.
//!
//! The end values (angle or projection at the first and last point) are estimated from the
//! first and last tenth of the path (3 to 10 points; a path under 30 points uses its end
//! points): by a linear regression over time, or their mean where the hand is at rest there
//! (no trend of three standard errors). This reduces the tracker noise on the travel and the
//! swept angle; data linear in time is fitted exactly, and a curved start (a minimum-jerk
//! door opening) biases the swept angle by up to about 0.2 degrees.
//!
//! Each fit is made robust by a few rounds of outlier rejection: a point is an outlier when
//! its distance to the model exceeds [`FitParams::outlier_threshold`] times the noise
//! estimate; the model is refitted on the inliers (the first estimate of the noise comes
//! from the median residual, so gross outliers do not inflate it).
//!
//! # Likelihood and BIC
//!
//! Every model is a density over 3-D points: a configuration (angle, position along the
//! line, or none) drawn uniformly over the observed range, plus isotropic Gaussian noise of
//! standard deviation `sigma`. The distance `d` of a point from the model's locus (circle,
//! line, or point) therefore has `dof` Gaussian components: 2 for the curve models, 3 for the
//! static model, and
//!
//! ```text
//! ln p(x) = -ln(L) - dof/2 ln(2 pi sigma^2) - min(d, k sigma)^2 / (2 sigma^2)
//! ```
//!
//! where `L` is the locus' extent (arc length `r * angle_span`, or the line's span; 1 for
//! static, and never below `sqrt(2 pi) sigma` so the uniform part is never sharper than the
//! noise), `k` the outlier threshold (the cap makes outliers cost a fixed amount instead of
//! dominating the likelihood), and `sigma^2 = sum(d^2) / (dof * inliers)` the maximum
//! likelihood noise estimate over the inliers, floored at [`FitParams::sigma_floor`] (1 mm)
//! so exact data does not give an infinite likelihood. Then `BIC = k ln n - 2 ln L` with the
//! free parameters counted as: static 4 (position 3, sigma 1); prismatic 7 (a line in space
//! 4, its two ends 2, sigma 1); revolute 9 (a circle in space 6, its two end angles 2,
//! sigma 1). The model with the smallest BIC is chosen. A swept angle too small to tell a
//! circle from a line gains the revolute model too little likelihood to pay for its two extra
//! parameters, so BIC then prefers prismatic.

use serde::{Deserialize, Serialize};

pub use crate::demo::PathPoint;

/// Settings of the articulation fits.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct FitParams {
    /// Fewest points a fit accepts (5 at least, whatever is set here).
    pub min_points: usize,
    /// Lower bound of the noise standard deviation in the likelihood, in metres.
    pub sigma_floor: f64,
    /// A point farther than this many noise standard deviations from the model is an outlier.
    pub outlier_threshold: f64,
    /// Rounds of outlier rejection and refitting (0 = use every point).
    pub robust_iterations: usize,
    /// Largest hinge radius a revolute fit accepts, in metres.
    pub max_radius: f64,
}

impl Default for FitParams {
    fn default() -> Self {
        FitParams {
            min_points: 5,
            sigma_floor: 0.001,
            outlier_threshold: 4.0,
            robust_iterations: 3,
            max_radius: 5.0,
        }
    }
}

/// Points spread less than this (RMS distance from their mean, metres) did not move.
pub const MIN_MOTION: f64 = 1e-6;

/// Why a fit could not be made.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ArticulationError {
    /// Fewer points than the fit needs.
    #[error("{count} point(s) given; an articulation fit needs at least {min}")]
    TooFewPoints {
        /// Points given.
        count: usize,
        /// Points needed.
        min: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate {position:?}")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Its coordinates.
        position: [f64; 3],
    },
    /// The timestamps go backwards.
    #[error("point {index} is earlier than the point before it; the path must be in time order")]
    NotTimeOrdered {
        /// Index of the first point out of order.
        index: usize,
    },
    /// All points are (nearly) the same: there is no motion to fit a joint to.
    #[error("the points do not move (RMS spread {spread:.2e} m); fit a static model instead")]
    NoMotion {
        /// RMS distance of the points from their mean, metres.
        spread: f64,
    },
    /// A revolute fit was asked for on (nearly) collinear points.
    #[error(
        "the points are collinear (second spread / first spread = {ratio:.2e}); \
         no circle can be fitted, fit a prismatic model instead"
    )]
    Collinear {
        /// Ratio of the second to the first principal spread.
        ratio: f64,
    },
    /// The fitted hinge radius is beyond the accepted range (the path is almost straight).
    #[error(
        "the fitted hinge radius {radius:.3} m exceeds {max} m: the path is too straight \
         to locate a hinge"
    )]
    RadiusOutOfRange {
        /// Fitted radius, metres (may be infinite).
        radius: f64,
        /// Largest accepted radius.
        max: f64,
    },
    /// A fit parameter is out of range.
    #[error("invalid parameter: {0}")]
    Parameter(String),
}

/// Which articulation model.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The hand did not move.
    Static,
    /// Motion along a straight line (a drawer).
    Prismatic,
    /// Rotation about a hinge (a door).
    Revolute,
}

impl ModelKind {
    /// The model's name as serialised.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Static => "static",
            ModelKind::Prismatic => "prismatic",
            ModelKind::Revolute => "revolute",
        }
    }

    /// Free parameters of the model in the BIC (see the module documentation).
    pub fn params(self) -> usize {
        match self {
            ModelKind::Static => 4,
            ModelKind::Prismatic => 7,
            ModelKind::Revolute => 9,
        }
    }

    /// Gaussian noise dimensions of a point's distance from the model's locus.
    fn dof(self) -> usize {
        match self {
            ModelKind::Static => 3,
            _ => 2,
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How far the points lie from a fitted model.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Residuals {
    /// RMS distance of the inliers from the model, metres.
    pub rms: f64,
    /// Largest distance of an inlier from the model, metres.
    pub max: f64,
    /// Noise standard deviation used in the likelihood (floored), metres.
    pub sigma: f64,
    /// Number of inliers.
    pub inliers: usize,
    /// Indices of the points rejected as outliers.
    pub outliers: Vec<usize>,
}

/// A model's score for model selection.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// Free parameters counted in the BIC.
    pub params: usize,
    /// Log-likelihood of all points under the fitted model.
    pub log_likelihood: f64,
    /// Bayesian information criterion, `params ln n - 2 log_likelihood` (smaller is better).
    pub bic: f64,
}

/// How well-determined a fitted hinge is (one standard error each).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct HingeUncertainty {
    /// Standard error of the radius, metres.
    pub radius: f64,
    /// Standard error of the hinge point within the plane of motion, metres.
    pub point: f64,
    /// Standard error of the axis direction, degrees (capped at 90).
    pub axis_deg: f64,
}

/// A revolute (hinge) model.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct RevoluteFit {
    /// Unit axis direction; rotating about it by the right-hand rule gives the motion.
    pub axis: [f64; 3],
    /// A point on the axis: the centre of the fitted circle, metres.
    pub point: [f64; 3],
    /// Distance of the path from the axis, metres.
    pub radius: f64,
    /// Angle swept from the first to the last point about `axis`, radians (never negative).
    pub swept_angle: f64,
    /// Range of angles the path covers (max - min), radians.
    pub angle_span: f64,
    /// Standard errors of the hinge.
    pub uncertainty: HingeUncertainty,
    /// Distances of the points from the circle.
    pub residuals: Residuals,
    /// Score for model selection.
    pub score: Score,
}

impl RevoluteFit {
    /// Distance of a point from the fitted axis line, metres.
    pub fn distance_from_axis(&self, p: [f64; 3]) -> f64 {
        let q = sub(p, self.point);
        norm(sub(q, scale(self.axis, dot(q, self.axis))))
    }
}

/// A prismatic (straight-line) model.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct PrismaticFit {
    /// Unit direction of the motion (from the first towards the last point).
    pub direction: [f64; 3],
    /// Where the motion starts: the first point's estimate projected on the line, metres.
    pub origin: [f64; 3],
    /// Distance travelled along `direction` from the first to the last point, metres.
    pub travel: f64,
    /// Extent of all inliers along the line (max - min projection), metres.
    pub span: f64,
    /// Distances of the points from the line.
    pub residuals: Residuals,
    /// Score for model selection.
    pub score: Score,
}

/// A static (no motion) model.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct StaticFit {
    /// Mean position of the inliers, metres.
    pub position: [f64; 3],
    /// Distances of the points from that position.
    pub residuals: Residuals,
    /// Score for model selection.
    pub score: Score,
}

/// One model considered in model selection.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The model.
    pub model: ModelKind,
    /// Its free parameters in the BIC.
    pub params: usize,
    /// Its log-likelihood, when it could be fitted.
    pub log_likelihood: Option<f64>,
    /// Its BIC, when it could be fitted.
    pub bic: Option<f64>,
    /// Why it could not be fitted, if it could not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unavailable: Option<String>,
}

/// Every model fitted to one hand path, and the one BIC chose.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ArticulationFit {
    /// The model with the smallest BIC.
    pub choice: ModelKind,
    /// Number of points fitted.
    pub points: usize,
    /// Every candidate's score, in the order static, prismatic, revolute.
    pub candidates: Vec<Candidate>,
    /// The static fit (always possible).
    pub static_fit: StaticFit,
    /// The prismatic fit, unless the points did not move.
    pub prismatic: Option<PrismaticFit>,
    /// The revolute fit, unless the points are collinear or did not move.
    pub revolute: Option<RevoluteFit>,
}

impl ArticulationFit {
    /// The candidate entry of a model.
    pub fn candidate(&self, model: ModelKind) -> &Candidate {
        // Invariant: `fit` makes one entry per model, available or not.
        #[allow(clippy::expect_used)]
        self.candidates
            .iter()
            .find(|c| c.model == model)
            .expect("every model has a candidate entry")
    }

    /// BIC of the chosen model minus the best other available one (negative: how decisive).
    pub fn margin(&self) -> Option<f64> {
        let best = self.candidate(self.choice).bic?;
        self.candidates
            .iter()
            .filter(|c| c.model != self.choice)
            .filter_map(|c| c.bic)
            .min_by(f64::total_cmp)
            .map(|other| best - other)
    }
}

/// Fits a revolute (hinge) model to a hand path.
pub fn fit_revolute(
    points: &[PathPoint],
    params: &FitParams,
) -> Result<RevoluteFit, ArticulationError> {
    let input = Input::new(points, params)?;
    input.require_motion()?;
    revolute(&input, params)
}

/// Fits a prismatic (straight-line) model to a hand path.
pub fn fit_prismatic(
    points: &[PathPoint],
    params: &FitParams,
) -> Result<PrismaticFit, ArticulationError> {
    let input = Input::new(points, params)?;
    input.require_motion()?;
    prismatic(&input, params)
}

/// Fits a static model (the mean position) to a hand path.
pub fn fit_static(
    points: &[PathPoint],
    params: &FitParams,
) -> Result<StaticFit, ArticulationError> {
    let input = Input::new(points, params)?;
    Ok(stationary(&input, params))
}

/// Fits the static, prismatic and revolute models and chooses one by BIC.
///
/// Errors only for input no model can use (too few points, non-finite coordinates, time
/// going backwards, bad parameters); a model that cannot be fitted (no motion, collinear
/// points, a radius out of range) is reported as unavailable in its candidate entry.
pub fn fit_articulation(
    points: &[PathPoint],
    params: &FitParams,
) -> Result<ArticulationFit, ArticulationError> {
    let input = Input::new(points, params)?;
    let static_fit = stationary(&input, params);
    let moving = input.require_motion();
    let prismatic = moving
        .clone()
        .and_then(|()| prismatic(&input, params))
        .map_err(|e| e.to_string());
    let revolute = moving
        .and_then(|()| revolute(&input, params))
        .map_err(|e| e.to_string());
    let entry = |model: ModelKind, score: Result<Score, String>| match score {
        Ok(s) => Candidate {
            model,
            params: s.params,
            log_likelihood: Some(s.log_likelihood),
            bic: Some(s.bic),
            unavailable: None,
        },
        Err(why) => Candidate {
            model,
            params: model.params(),
            log_likelihood: None,
            bic: None,
            unavailable: Some(why),
        },
    };
    let candidates = vec![
        entry(ModelKind::Static, Ok(static_fit.score)),
        entry(
            ModelKind::Prismatic,
            prismatic.as_ref().map(|f| f.score).map_err(Clone::clone),
        ),
        entry(
            ModelKind::Revolute,
            revolute.as_ref().map(|f| f.score).map_err(Clone::clone),
        ),
    ];
    // Ties go to the simpler model (earlier in the list).
    let mut choice = ModelKind::Static;
    let mut best = static_fit.score.bic;
    for c in &candidates[1..] {
        if let Some(b) = c.bic {
            if b < best {
                best = b;
                choice = c.model;
            }
        }
    }
    Ok(ArticulationFit {
        choice,
        points: points.len(),
        candidates,
        static_fit,
        prismatic: prismatic.ok(),
        revolute: revolute.ok(),
    })
}

// ---------------------------------------------------------------------------------------------
// Input checks

struct Input {
    p: Vec<[f64; 3]>,
    /// Seconds since the first point.
    t: Vec<f64>,
}

impl Input {
    fn new(points: &[PathPoint], params: &FitParams) -> Result<Input, ArticulationError> {
        check_params(params)?;
        let min = params.min_points.max(5);
        if points.len() < min {
            return Err(ArticulationError::TooFewPoints {
                count: points.len(),
                min,
            });
        }
        for (index, pt) in points.iter().enumerate() {
            if pt.position.iter().any(|v| !v.is_finite()) {
                return Err(ArticulationError::NonFinite {
                    index,
                    position: pt.position,
                });
            }
            if index > 0 && pt.t_ns < points[index - 1].t_ns {
                return Err(ArticulationError::NotTimeOrdered { index });
            }
        }
        let t0 = points[0].t_ns;
        Ok(Input {
            p: points.iter().map(|p| p.position).collect(),
            t: points.iter().map(|p| (p.t_ns - t0) as f64 * 1e-9).collect(),
        })
    }

    fn require_motion(&self) -> Result<(), ArticulationError> {
        let all = vec![true; self.p.len()];
        let (_, cov) = mean_cov(&self.p, &all);
        let spread = (cov[0][0] + cov[1][1] + cov[2][2]).max(0.0).sqrt();
        if spread < MIN_MOTION {
            Err(ArticulationError::NoMotion { spread })
        } else {
            Ok(())
        }
    }
}

fn check_params(p: &FitParams) -> Result<(), ArticulationError> {
    let bad = |what: &str| Err(ArticulationError::Parameter(what.to_owned()));
    if !(p.sigma_floor.is_finite() && p.sigma_floor > 0.0) {
        return bad("sigma_floor must be a positive number of metres");
    }
    if !(p.outlier_threshold.is_finite() && p.outlier_threshold >= 1.0) {
        return bad("outlier_threshold must be at least 1 (noise standard deviations)");
    }
    if !(p.max_radius.is_finite() && p.max_radius > 0.0) {
        return bad("max_radius must be a positive number of metres");
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Robust fitting driver and scoring

/// The geometry a model fits, with every point's distance from it.
struct Fitted<G> {
    geom: G,
    dist: Vec<f64>,
}

/// Median of the distance of `dof` standard normal components, for a robust first sigma.
fn median_dist_factor(dof: usize) -> f64 {
    match dof {
        2 => (2.0 * std::f64::consts::LN_2).sqrt(),
        _ => 1.538_172, // median of the chi distribution with 3 degrees of freedom
    }
}

/// Fits a model, rejecting outliers and refitting; returns the fit, the inlier mask and sigma.
fn robust_fit<G>(
    n: usize,
    kind: ModelKind,
    params: &FitParams,
    mut fit: impl FnMut(&[bool]) -> Result<Fitted<G>, ArticulationError>,
) -> Result<(Fitted<G>, Vec<bool>, f64), ArticulationError> {
    let dof = kind.dof() as f64;
    let min = params.min_points.max(5);
    let mut mask = vec![true; n];
    let mut f = fit(&mask)?;
    let mut sigma = ml_sigma(&f.dist, &mask, dof, params.sigma_floor);
    for round in 0..params.robust_iterations {
        let scale = if round == 0 {
            let mut d = f.dist.clone();
            d.sort_by(f64::total_cmp);
            (d[d.len() / 2] / median_dist_factor(kind.dof())).max(params.sigma_floor)
        } else {
            sigma
        };
        let limit = params.outlier_threshold * scale;
        let next: Vec<bool> = f.dist.iter().map(|&d| d <= limit).collect();
        if next == mask || next.iter().filter(|&&b| b).count() < min {
            break;
        }
        match fit(&next) {
            Ok(g) => {
                f = g;
                mask = next;
                sigma = ml_sigma(&f.dist, &mask, dof, params.sigma_floor);
            }
            // Keep the previous fit when the inliers alone are degenerate.
            Err(_) => break,
        }
    }
    // The final inliers are those within the threshold of the final fit.
    let limit = params.outlier_threshold * sigma;
    let final_mask: Vec<bool> = f.dist.iter().map(|&d| d <= limit).collect();
    if final_mask.iter().filter(|&&b| b).count() >= min {
        mask = final_mask;
    }
    Ok((f, mask, sigma))
}

fn ml_sigma(dist: &[f64], mask: &[bool], dof: f64, floor: f64) -> f64 {
    let (mut s, mut m) = (0.0, 0usize);
    for (d, &inl) in dist.iter().zip(mask) {
        if inl {
            s += d * d;
            m += 1;
        }
    }
    if m == 0 {
        return floor;
    }
    (s / (dof * m as f64)).sqrt().max(floor)
}

fn residuals(dist: &[f64], mask: &[bool], sigma: f64) -> Residuals {
    let (mut ss, mut max, mut m) = (0.0, 0.0f64, 0usize);
    let mut outliers = Vec::new();
    for (i, (&d, &inl)) in dist.iter().zip(mask).enumerate() {
        if inl {
            ss += d * d;
            max = max.max(d);
            m += 1;
        } else {
            outliers.push(i);
        }
    }
    Residuals {
        rms: if m > 0 { (ss / m as f64).sqrt() } else { 0.0 },
        max,
        sigma,
        inliers: m,
        outliers,
    }
}

/// The log-likelihood and BIC of the module documentation.
fn score(kind: ModelKind, dist: &[f64], sigma: f64, extent: f64, params: &FitParams) -> Score {
    let n = dist.len() as f64;
    let dof = kind.dof() as f64;
    let two_pi = 2.0 * std::f64::consts::PI;
    let ln_extent = match kind {
        ModelKind::Static => 0.0,
        _ => extent.max(two_pi.sqrt() * sigma).ln(),
    };
    let cap = params.outlier_threshold * sigma;
    let per_point = -ln_extent - 0.5 * dof * (two_pi * sigma * sigma).ln();
    let ll = dist
        .iter()
        .map(|&d| {
            let d = d.min(cap);
            per_point - d * d / (2.0 * sigma * sigma)
        })
        .sum::<f64>();
    let k = kind.params();
    Score {
        params: k,
        log_likelihood: ll,
        bic: k as f64 * n.ln() - 2.0 * ll,
    }
}

/// Value of `v` at the first (or last) time, from the first (or last) few inliers: the value
/// of a linear regression over time there, or the plain mean of those values when their
/// trend is not significant (under three standard errors: the hand is at rest, as it is where
/// a section is split at a speed minimum), which halves the noise; the mean also when their
/// times coincide.
fn end_value(t: &[f64], v: &[f64], at_start: bool) -> f64 {
    let n = t.len();
    let m = (n / 10).min(10);
    if m < 3 {
        // Too short a path to smooth its ends: the end point itself.
        return if at_start { v[0] } else { v[n - 1] };
    }
    let idx: Vec<usize> = if at_start {
        (0..m).collect()
    } else {
        (n - m..n).collect()
    };
    let at = if at_start { t[0] } else { t[n - 1] };
    let mt = idx.iter().map(|&i| t[i]).sum::<f64>() / m as f64;
    let mv = idx.iter().map(|&i| v[i]).sum::<f64>() / m as f64;
    let (mut stt, mut stv) = (0.0, 0.0);
    for &i in &idx {
        stt += (t[i] - mt) * (t[i] - mt);
        stv += (t[i] - mt) * (v[i] - mv);
    }
    if stt <= 1e-18 {
        return mv;
    }
    let slope = stv / stt;
    {
        let rss: f64 = idx
            .iter()
            .map(|&i| (v[i] - mv - slope * (t[i] - mt)).powi(2))
            .sum();
        let se = (rss / (m - 2) as f64 / stt).sqrt();
        if slope.abs() < 3.0 * se {
            return mv;
        }
    }
    mv + slope * (at - mt)
}

fn select(mask: &[bool], v: &[f64]) -> Vec<f64> {
    v.iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .map(|(&x, _)| x)
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The three models

fn stationary(input: &Input, params: &FitParams) -> StaticFit {
    let fit = |mask: &[bool]| {
        let (c, _) = mean_cov(&input.p, mask);
        let dist = input.p.iter().map(|&p| norm(sub(p, c))).collect();
        Ok(Fitted { geom: c, dist })
    };
    // Invariant: the static model's fit (a mean) returns Ok for any mask.
    #[allow(clippy::expect_used)]
    let (f, mask, sigma) = robust_fit(input.p.len(), ModelKind::Static, params, fit)
        .expect("the static fit cannot fail");
    StaticFit {
        position: f.geom,
        residuals: residuals(&f.dist, &mask, sigma),
        score: score(ModelKind::Static, &f.dist, sigma, 1.0, params),
    }
}

struct Line {
    centre: [f64; 3],
    dir: [f64; 3],
}

fn prismatic(input: &Input, params: &FitParams) -> Result<PrismaticFit, ArticulationError> {
    let fit = |mask: &[bool]| {
        let (c, cov) = mean_cov(&input.p, mask);
        let (_, vecs) = sym_eigen(cov);
        let dir = vecs[0];
        let dist = input
            .p
            .iter()
            .map(|&p| {
                let q = sub(p, c);
                norm(sub(q, scale(dir, dot(q, dir))))
            })
            .collect();
        Ok(Fitted {
            geom: Line { centre: c, dir },
            dist,
        })
    };
    let (f, mask, sigma) = robust_fit(input.p.len(), ModelKind::Prismatic, params, fit)?;
    let Line { centre, mut dir } = f.geom;
    let s: Vec<f64> = input.p.iter().map(|&p| dot(sub(p, centre), dir)).collect();
    let (ti, si) = (select(&mask, &input.t), select(&mask, &s));
    let (mut s0, mut s1) = (end_value(&ti, &si, true), end_value(&ti, &si, false));
    if s1 < s0 {
        dir = scale(dir, -1.0);
        (s0, s1) = (-s0, -s1);
    }
    let lo = si.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = si.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    Ok(PrismaticFit {
        direction: dir,
        origin: add(centre, scale(dir, s0)),
        travel: s1 - s0,
        span,
        residuals: residuals(&f.dist, &mask, sigma),
        score: score(ModelKind::Prismatic, &f.dist, sigma, span, params),
    })
}

struct Circle {
    /// Plane basis: u, v in the plane, n = u x v the normal.
    u: [f64; 3],
    v: [f64; 3],
    n: [f64; 3],
    centre: [f64; 3],
    radius: f64,
    /// Covariance of (cx, cy, r) per unit noise variance, (J^T J)^-1.
    cov: [[f64; 3]; 3],
    /// Eigenvalues of the point covariance, descending.
    lambda: [f64; 3],
    inliers: usize,
}

fn revolute(input: &Input, params: &FitParams) -> Result<RevoluteFit, ArticulationError> {
    let fit = |mask: &[bool]| {
        let c = fit_circle(&input.p, mask, params)?;
        let dist = input.p.iter().map(|&p| circle_distance(&c, p)).collect();
        Ok(Fitted { geom: c, dist })
    };
    let (f, mask, sigma) = robust_fit(input.p.len(), ModelKind::Revolute, params, fit)?;
    let c = f.geom;
    // Unwrapped angles of the inliers about n, from u towards v.
    let mut angles = Vec::with_capacity(input.p.len());
    let mut times = Vec::with_capacity(input.p.len());
    let mut prev: Option<f64> = None;
    for (i, &p) in input.p.iter().enumerate() {
        if !mask[i] {
            continue;
        }
        let q = sub(p, c.centre);
        let mut a = dot(q, c.v).atan2(dot(q, c.u));
        if let Some(pa) = prev {
            let tau = 2.0 * std::f64::consts::PI;
            a -= tau * ((a - pa) / tau).round();
        }
        prev = Some(a);
        angles.push(a);
        times.push(input.t[i]);
    }
    let mut swept = end_value(&times, &angles, false) - end_value(&times, &angles, true);
    let mut axis = c.n;
    if swept < 0.0 {
        axis = scale(axis, -1.0);
        swept = -swept;
    }
    let lo = angles.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    // Standard errors: Gauss-Newton covariance for the circle in the plane; for the plane
    // normal, the first-order total-least-squares result var = lambda_i sigma^2 /
    // (m (lambda_i - lambda_3)^2) for the two tilts.
    let var = sigma * sigma;
    let m = c.inliers as f64;
    let tilt = |li: f64| {
        let gap = li - c.lambda[2];
        if gap <= 0.0 {
            f64::INFINITY
        } else {
            li * var / (m * gap * gap)
        }
    };
    let axis_deg = (tilt(c.lambda[0]) + tilt(c.lambda[1]))
        .sqrt()
        .atan()
        .to_degrees()
        .min(90.0);
    let uncertainty = HingeUncertainty {
        radius: (c.cov[2][2] * var).max(0.0).sqrt(),
        point: ((c.cov[0][0] + c.cov[1][1]) * var).max(0.0).sqrt(),
        axis_deg,
    };
    Ok(RevoluteFit {
        axis,
        point: c.centre,
        radius: c.radius,
        swept_angle: swept,
        angle_span: span,
        uncertainty,
        residuals: residuals(&f.dist, &mask, sigma),
        score: score(ModelKind::Revolute, &f.dist, sigma, c.radius * span, params),
    })
}

fn circle_distance(c: &Circle, p: [f64; 3]) -> f64 {
    let q = sub(p, c.centre);
    let h = dot(q, c.n);
    let rho = norm(sub(q, scale(c.n, h))) - c.radius;
    (h * h + rho * rho).sqrt()
}

/// Plane by total least squares, then a circle in it: Kasa, then Levenberg-Marquardt.
fn fit_circle(
    pts: &[[f64; 3]],
    mask: &[bool],
    params: &FitParams,
) -> Result<Circle, ArticulationError> {
    let (mean, cov) = mean_cov(pts, mask);
    let (lambda, vecs) = sym_eigen(cov);
    let l0 = lambda[0].max(0.0);
    let l1 = lambda[1].max(0.0);
    let ratio = if l0 > 0.0 { (l1 / l0).sqrt() } else { 0.0 };
    if ratio < 1e-6 {
        return Err(ArticulationError::Collinear { ratio });
    }
    let u = vecs[0];
    let n = normalize(vecs[2]);
    let v = cross(n, u);
    let xy: Vec<[f64; 2]> = pts
        .iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .map(|(&p, _)| {
            let q = sub(p, mean);
            [dot(q, u), dot(q, v)]
        })
        .collect();
    let m = xy.len() as f64;
    // Kasa: x^2 + y^2 + D x + E y + F = 0 in the least-squares sense.
    let mut a = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for &[x, y] in &xy {
        let row = [x, y, 1.0];
        let rhs = -(x * x + y * y);
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += row[i] * row[j];
            }
            b[i] += row[i] * rhs;
        }
    }
    let sol = solve3(a, b).ok_or(ArticulationError::Collinear { ratio })?;
    let (mut cx, mut cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    let r2 = cx * cx + cy * cy - sol[2];
    let mut r = if r2 > 0.0 {
        r2.sqrt()
    } else {
        // Cannot happen for real data (the Kasa fit of points gives a real circle), but keep a
        // finite start: the mean distance from the centre.
        xy.iter()
            .map(|&[x, y]| ((x - cx).powi(2) + (y - cy).powi(2)).sqrt())
            .sum::<f64>()
            / m
    };
    let radius_bad = |r: f64| !(r.is_finite() && r <= params.max_radius);
    if !r.is_finite() {
        return Err(ArticulationError::RadiusOutOfRange {
            radius: r,
            max: params.max_radius,
        });
    }
    // Levenberg-Marquardt on the geometric residuals |p - c| - r.
    let cost_of = |cx: f64, cy: f64, r: f64| {
        xy.iter()
            .map(|&[x, y]| {
                let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() - r;
                d * d
            })
            .sum::<f64>()
    };
    let normal_eq = |cx: f64, cy: f64, r: f64| {
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for &[x, y] in &xy {
            let (dx, dy) = (x - cx, y - cy);
            let d = (dx * dx + dy * dy).sqrt();
            let (gx, gy) = if d > 1e-300 {
                (-dx / d, -dy / d)
            } else {
                (0.0, 0.0)
            };
            let j = [gx, gy, -1.0];
            let res = d - r;
            for i in 0..3 {
                for k in 0..3 {
                    jtj[i][k] += j[i] * j[k];
                }
                jtr[i] += j[i] * res;
            }
        }
        (jtj, jtr)
    };
    let mut cost = cost_of(cx, cy, r);
    let mut mu = 1e-3;
    for _ in 0..100 {
        let (jtj, jtr) = normal_eq(cx, cy, r);
        let mut damped = jtj;
        for (i, row) in damped.iter_mut().enumerate() {
            row[i] += mu * jtj[i][i].max(1e-12);
        }
        let Some(step) = solve3(damped, [-jtr[0], -jtr[1], -jtr[2]]) else {
            mu *= 10.0;
            continue;
        };
        let (ncx, ncy, nr) = (cx + step[0], cy + step[1], r + step[2]);
        let ncost = cost_of(ncx, ncy, nr);
        if ncost.is_finite() && ncost <= cost {
            let small =
                step.iter().map(|s| s.abs()).fold(0.0, f64::max) <= 1e-12 * (1.0 + nr.abs());
            (cx, cy, r) = (ncx, ncy, nr);
            cost = ncost;
            mu = (mu * 0.3).max(1e-12);
            if small {
                break;
            }
        } else {
            mu *= 10.0;
            if mu > 1e12 {
                break;
            }
        }
    }
    if radius_bad(r) {
        return Err(ArticulationError::RadiusOutOfRange {
            radius: r,
            max: params.max_radius,
        });
    }
    let (jtj, _) = normal_eq(cx, cy, r);
    // A singular normal matrix leaves the circle undetermined (the points do not spread
    // around it).
    let cov = inverse3(jtj).ok_or(ArticulationError::Collinear { ratio })?;
    Ok(Circle {
        u,
        v,
        n,
        centre: add(mean, add(scale(u, cx), scale(v, cy))),
        radius: r,
        cov,
        lambda: [l0, l1, lambda[2].max(0.0)],
        inliers: xy.len(),
    })
}

// ---------------------------------------------------------------------------------------------
// Small linear algebra

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / norm(a))
}

/// Mean and covariance (divided by the count) of the masked points.
fn mean_cov(pts: &[[f64; 3]], mask: &[bool]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut mean = [0.0; 3];
    let mut m = 0usize;
    for (p, _) in pts.iter().zip(mask).filter(|(_, &k)| k) {
        mean = add(mean, *p);
        m += 1;
    }
    let mean = scale(mean, 1.0 / m.max(1) as f64);
    let mut cov = [[0.0; 3]; 3];
    for (p, _) in pts.iter().zip(mask).filter(|(_, &k)| k) {
        let q = sub(*p, mean);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += q[i] * q[j];
            }
        }
    }
    for row in &mut cov {
        for v in row {
            *v /= m.max(1) as f64;
        }
    }
    (mean, cov)
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations: eigenvalues in
/// descending order and the matching unit eigenvectors.
fn sym_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    let vals = [
        a[order[0]][order[0]],
        a[order[1]][order[1]],
        a[order[2]][order[2]],
    ];
    let col = |j: usize| [v[0][j], v[1][j], v[2][j]];
    (vals, [col(order[0]), col(order[1]), col(order[2])])
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None` when singular.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, pk) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * pk;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut s = b[row];
        for k in row + 1..3 {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

fn inverse3(a: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let mut inv = [[0.0; 3]; 3];
    for j in 0..3 {
        let mut e = [0.0; 3];
        e[j] = 1.0;
        let x = solve3(a, e)?;
        for i in 0..3 {
            inv[i][j] = x[i];
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(p: &[[f64; 3]]) -> Vec<PathPoint> {
        p.iter()
            .enumerate()
            .map(|(i, &position)| PathPoint {
                t_ns: i as i64 * 33_333_333,
                position,
            })
            .collect()
    }

    #[test]
    fn jacobi_diagonalises_a_known_matrix() {
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 5, 3, 1 with eigenvectors z, (x+y)/sqrt2
        // and (x-y)/sqrt2.
        let (vals, vecs) = sym_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (got, want) in vals.iter().zip([5.0, 3.0, 1.0]) {
            assert!((got - want).abs() < 1e-12, "{vals:?}");
        }
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((dot(vecs[0], [0.0, 0.0, 1.0]).abs() - 1.0).abs() < 1e-12);
        assert!((dot(vecs[1], [h, h, 0.0]).abs() - 1.0).abs() < 1e-12);
        assert!((dot(vecs[2], [h, -h, 0.0]).abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn jacobi_satisfies_the_eigen_equation_on_a_dense_matrix() {
        let a = [[4.0, -2.0, 1.5], [-2.0, 3.0, 0.7], [1.5, 0.7, 1.0]];
        let (vals, vecs) = sym_eigen(a);
        for (l, v) in vals.iter().zip(vecs) {
            let av = [dot(a[0], v), dot(a[1], v), dot(a[2], v)];
            assert!(norm(sub(av, scale(v, *l))) < 1e-12);
            assert!((norm(v) - 1.0).abs() < 1e-12);
        }
        // The trace is preserved.
        assert!((vals.iter().sum::<f64>() - 8.0).abs() < 1e-12);
        assert!(vals[0] >= vals[1] && vals[1] >= vals[2]);
    }

    #[test]
    fn solve3_solves_and_refuses_singular_systems() {
        let x = solve3(
            [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]],
            [3.0, 5.0, 5.0],
        );
        let x = x.unwrap();
        for (g, w) in x.iter().zip([1.0, 1.0, 1.0]) {
            assert!((g - w).abs() < 1e-14);
        }
        assert!(solve3(
            [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]],
            [1.0; 3]
        )
        .is_none());
    }

    #[test]
    fn end_value_is_exact_on_linear_data_and_averages_a_constant_time() {
        let t: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let v: Vec<f64> = t.iter().map(|t| 2.0 + 3.0 * t).collect();
        assert!((end_value(&t, &v, true) - 2.0).abs() < 1e-12);
        assert!((end_value(&t, &v, false) - (2.0 + 3.0 * 2.9)).abs() < 1e-12);
        let t0 = vec![0.0; 30];
        let v0: Vec<f64> = (0..30).map(|i| i as f64).collect();
        // Thirty points at one time: the mean of the first and last three.
        assert!((end_value(&t0, &v0, true) - 1.0).abs() < 1e-12);
        assert!((end_value(&t0, &v0, false) - 28.0).abs() < 1e-12);
        // Under thirty points: the end points themselves.
        let v5 = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(end_value(&t0[..5], &v5, true), 1.0);
        assert_eq!(end_value(&t0[..5], &v5, false), 16.0);
        // A flat end with noise and no significant trend: the mean, not the extrapolation.
        let tn: Vec<f64> = (0..30).map(|i| i as f64 / 30.0).collect();
        let mut vn = vec![0.0; 30];
        vn[0] = 0.004;
        vn[1] = -0.003;
        vn[2] = 0.002;
        let mean = (0.004 - 0.003 + 0.002) / 3.0;
        assert!((end_value(&tn, &vn, true) - mean).abs() < 1e-15);
    }

    #[test]
    fn semicircle_through_five_points_is_the_unit_circle() {
        // Hand-worked: (1,0), (0.6,0.8), (0,1), (-0.6,0.8), (-1,0) lie on the unit circle about
        // the origin, counter-clockwise seen from +z, so the axis is +z and the swept angle pi.
        let p = pts(&[
            [1.0, 0.0, 0.0],
            [0.6, 0.8, 0.0],
            [0.0, 1.0, 0.0],
            [-0.6, 0.8, 0.0],
            [-1.0, 0.0, 0.0],
        ]);
        let f = fit_revolute(&p, &FitParams::default()).unwrap();
        assert!(norm(f.point) < 1e-12, "{:?}", f.point);
        assert!((f.radius - 1.0).abs() < 1e-12);
        assert!(norm(sub(f.axis, [0.0, 0.0, 1.0])) < 1e-12, "{:?}", f.axis);
        assert!((f.swept_angle - std::f64::consts::PI).abs() < 1e-12);
        assert!(f.residuals.max < 1e-12);
    }

    #[test]
    fn the_likelihood_matches_a_hand_computation() {
        // Static model, sigma at the floor, two distances: ln p = -3/2 ln(2 pi s^2) - d^2/2s^2.
        let params = FitParams::default();
        let s = 0.001;
        let sc = score(ModelKind::Static, &[0.0, 0.001], s, 1.0, &params);
        let per = -1.5 * (2.0 * std::f64::consts::PI * s * s).ln();
        assert!((sc.log_likelihood - (2.0 * per - 0.5)).abs() < 1e-9);
        assert!((sc.bic - (4.0 * 2f64.ln() - 2.0 * sc.log_likelihood)).abs() < 1e-9);
        // A distance beyond the cap costs as much as one at the cap.
        let capped = score(ModelKind::Static, &[1.0], s, 1.0, &params);
        let at_cap = score(ModelKind::Static, &[4.0 * s], s, 1.0, &params);
        assert_eq!(capped.log_likelihood, at_cap.log_likelihood);
    }
}
