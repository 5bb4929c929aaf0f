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

mod linalg;
mod models;

pub use crate::demo::PathPoint;
use linalg::*;
use models::*;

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

// ---------------------------------------------------------------------------------------------
// Small linear algebra

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[cfg(test)]
mod tests;
