use super::*;

#[test]
fn nice_steps() {
    assert_eq!(nice_step(60.0, 12), 5.0);
    assert_eq!(nice_step(24.0, 12), 2.0);
    assert_eq!(nice_step(1.0, 10), 0.1);
    assert_eq!(nice_step(0.0, 10), 1.0);
}

#[test]
fn heat_colors_run_from_dark_to_pale() {
    assert_eq!(heat_color(0.0, 2.0), RGBColor(8, 48, 107));
    assert_eq!(heat_color(2.0, 2.0), RGBColor(247, 251, 255));
    assert_eq!(heat_color(5.0, 2.0), RGBColor(247, 251, 255));
    let mid = heat_color(1.0, 2.0);
    assert!(mid.0 > 8 && mid.0 < 247);
}

#[test]
fn hinge_error_by_hand() {
    let t = TrueHinge {
        point_world: [0.0, 0.0, 0.0],
        axis_world: [0.0, 0.0, 2.0],
    };
    let (a, d) = hinge_error([0.0, 0.0, -1.0], [0.03, 0.04, 5.0], &t).unwrap();
    assert!(a.abs() < 1e-9);
    assert!((d - 0.05).abs() < 1e-12);
    let (a, _) = hinge_error([1.0, 0.0, 1.0], [0.0; 3], &t).unwrap();
    assert!((a - 45.0).abs() < 1e-9);
}

#[test]
fn truncation_keeps_short_labels() {
    assert_eq!(truncate("open the door", 20), "open the door");
    assert_eq!(truncate("open the door", 5), "open…");
}
