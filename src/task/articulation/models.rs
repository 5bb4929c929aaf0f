//! The geometric models fitted to a hand path: a line (prismatic) and a circle in space (revolute), with their robust fits.

use super::*;

pub(super) struct Line {
    pub(super) centre: [f64; 3],
    pub(super) dir: [f64; 3],
}

pub(super) fn prismatic(
    input: &Input,
    params: &FitParams,
) -> Result<PrismaticFit, ArticulationError> {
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

pub(super) struct Circle {
    /// Plane basis: u, v in the plane, n = u x v the normal.
    pub(super) u: [f64; 3],
    pub(super) v: [f64; 3],
    pub(super) n: [f64; 3],
    pub(super) centre: [f64; 3],
    pub(super) radius: f64,
    /// Covariance of (cx, cy, r) per unit noise variance, (J^T J)^-1.
    pub(super) cov: [[f64; 3]; 3],
    /// Eigenvalues of the point covariance, descending.
    pub(super) lambda: [f64; 3],
    pub(super) inliers: usize,
}

pub(super) fn revolute(
    input: &Input,
    params: &FitParams,
) -> Result<RevoluteFit, ArticulationError> {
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

pub(super) fn circle_distance(c: &Circle, p: [f64; 3]) -> f64 {
    let q = sub(p, c.centre);
    let h = dot(q, c.n);
    let rho = norm(sub(q, scale(c.n, h))) - c.radius;
    (h * h + rho * rho).sqrt()
}

/// Plane by total least squares, then a circle in it: Kasa, then Levenberg-Marquardt.
pub(super) fn fit_circle(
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
