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
