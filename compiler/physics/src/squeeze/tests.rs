//! The harness on parts whose squeeze outcome is known.

use super::*;

fn rectangle(friction: f64) -> SqueezeSetup {
    SqueezeSetup {
        hull: vec![[-20.0, -10.0], [20.0, -10.0], [20.0, 10.0], [-20.0, 10.0]],
        center_of_mass: [0.0, 0.0],
        friction,
    }
}

#[test]
fn frictionless_rectangle_aligns_with_jaws() {
    let result = squeeze(&rectangle(0.0), 0.3, 0.0);
    assert!(result.settled, "{result:?}");
    assert!(
        result.orientation.abs() < 1.0_f64.to_radians(),
        "{result:?}"
    );
    assert!((result.width_mm - 40.0).abs() < 0.05, "{result:?}");
    assert!(
        (result.separation_mm - result.width_mm).abs() < 0.2,
        "{result:?}"
    );
}

#[test]
fn rectangle_with_friction_stays_cocked_on_its_diagonal() {
    let diagonal = 0.5_f64.atan();
    let result = squeeze(&rectangle(0.5), -diagonal, 0.0);
    assert!(result.settled, "{result:?}");
    assert!(
        (result.orientation + diagonal).abs() < 1.0_f64.to_radians(),
        "{result:?}"
    );
    assert!(
        (result.separation_mm - 40.0_f64.hypot(20.0)).abs() < 0.2,
        "{result:?}"
    );
}

#[test]
fn invalid_input_is_reported_not_panicked() {
    let mut setup = rectangle(0.0);
    setup.hull.truncate(2);
    let result = squeeze(&setup, 0.0, 0.0);
    assert!(!result.settled && result.steps == 0 && result.separation_mm.is_nan());
    let params = SqueezeParams::default();
    assert_eq!(
        try_squeeze(&setup, 0.0, 0.0, &params),
        Err(SqueezeError::TooFewVertices)
    );
    let collinear = SqueezeSetup {
        hull: vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
        center_of_mass: [1.0, 0.0],
        friction: 0.0,
    };
    assert_eq!(
        try_squeeze(&collinear, 0.0, 0.0, &params),
        Err(SqueezeError::Degenerate)
    );
    let coincident = SqueezeSetup {
        hull: vec![[5.0, 5.0]; 4],
        center_of_mass: [0.0, 0.0],
        friction: 0.0,
    };
    assert_eq!(
        try_squeeze(&coincident, 0.0, 0.0, &params),
        Err(SqueezeError::Degenerate)
    );
    let nan = SqueezeSetup {
        friction: f64::NAN,
        ..rectangle(0.0)
    };
    assert_eq!(
        try_squeeze(&nan, 0.0, 0.0, &params),
        Err(SqueezeError::NonFinite)
    );
    assert_eq!(
        try_squeeze(&rectangle(-0.1), 0.0, 0.0, &params),
        Err(SqueezeError::NegativeFriction)
    );
    let bad = SqueezeParams { dt: 0.0, ..params };
    assert_eq!(
        try_squeeze(&rectangle(0.0), 0.0, 0.0, &bad),
        Err(SqueezeError::InvalidParams)
    );
}
