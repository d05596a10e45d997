//! A bound, before `usvg` reads a file, on the curves its elliptical arcs
//! become. `usvg` turns each arc of a path into cubic pieces with kurbo,
//! as many as the arc's radius asks for at a 0.1 px tolerance: about
//! `(11.163 r)^(1/6)` per turn. The radius is the one written, or, when
//! that is too small to reach the arc's end, the one SVG scales it up to;
//! so an arc written with a radius of 1e100, or with radii 1e-5 and 1 and
//! a long chord, becomes more pieces than memory holds. This counts, for
//! every arc of every path in the file, the pieces it can become at most,
//! so that such a file is refused with an error instead.
//!
//! The bound takes a whole turn for every arc and, for the radius scaled
//! up, the largest radius times the chord (at most twice the sum of every
//! coordinate so far) over the smallest. `<use>` and markers, which repeat
//! paths, are not counted.

/// Kurbo's tolerance in `usvg` (px) and the radius below which it draws
/// an arc as a line.
const TOLERANCE: f64 = 0.1;
const STRAIGHT: f64 = 1e-5;

/// The cubic pieces the arcs of path data `d` become at most (up to the
/// first error in it, where `usvg` stops reading too).
pub fn pieces(d: &str) -> f64 {
    let mut total = 0.0;
    // A bound on every coordinate's magnitude so far.
    let mut reach = 0.0f64;
    for seg in svgtypes::PathParser::from(d) {
        let Ok(seg) = seg else { break };
        use svgtypes::PathSegment as S;
        let (xs, arc) = match seg {
            S::MoveTo { x, y, .. } | S::LineTo { x, y, .. } | S::SmoothQuadratic { x, y, .. } => {
                ([x, y, 0.0, 0.0, 0.0, 0.0], None)
            }
            S::HorizontalLineTo { x, .. } => ([x, 0.0, 0.0, 0.0, 0.0, 0.0], None),
            S::VerticalLineTo { y, .. } => ([y, 0.0, 0.0, 0.0, 0.0, 0.0], None),
            S::CurveTo {
                x1,
                y1,
                x2,
                y2,
                x,
                y,
                ..
            } => ([x1, y1, x2, y2, x, y], None),
            S::SmoothCurveTo { x2, y2, x, y, .. }
            | S::Quadratic {
                x1: x2,
                y1: y2,
                x,
                y,
                ..
            } => ([x2, y2, x, y, 0.0, 0.0], None),
            S::EllipticalArc { rx, ry, x, y, .. } => {
                ([x, y, 0.0, 0.0, 0.0, 0.0], Some((rx.abs(), ry.abs())))
            }
            S::ClosePath { .. } => ([0.0; 6], None),
        };
        reach += xs.iter().map(|v| v.abs()).sum::<f64>();
        if let Some((rx, ry)) = arc {
            total += turn_pieces(rx, ry, 2.0 * reach);
        }
    }
    total
}

/// The pieces of one turn of an ellipse with radii `rx`, `ry`, scaled up
/// as SVG does to span a chord of at most `chord`.
fn turn_pieces(rx: f64, ry: f64, chord: f64) -> f64 {
    let (lo, hi) = (rx.min(ry), rx.max(ry));
    if lo.is_nan() || lo <= STRAIGHT {
        return 1.0;
    }
    let r = hi * (chord / (2.0 * lo)).max(1.0);
    (1.1163 * r / TOLERANCE).powf(1.0 / 6.0).max(4.0).ceil()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_of_ordinary_size_is_a_few_pieces() {
        // Two half turns of radius 10.
        let n = pieces("M0 0 A10 10 0 0 1 20 0 A10 10 0 0 1 0 0Z");
        assert!((2.0..=16.0).contains(&n), "{n}");
    }

    #[test]
    fn a_huge_radius_or_a_thin_one_on_a_long_chord_is_counted_as_huge() {
        // The file the fuzzer found: kurbo would make about 1e17 pieces.
        let d = "m 0 0 l 08 0 v777777777A777777777-777777777777777777777770000000000000000000000000000000000000000000000000000000000000000000000001245823562,7 000000000000000000000000001245823562,7 6 h =-12$z";
        assert!(pieces(d) > 1e15, "{}", pieces(d));
        assert!(pieces("M0 0 A1e-4 1 0 0 1 1e40 0") > 1e6);
        // A radius too small for its chord scales up, no further.
        assert!(pieces("M0 0 A1 1 0 0 1 1000 0") < 20.0);
    }

    #[test]
    fn the_bound_holds_what_kurbo_makes() {
        for (rx, ry, x) in [
            (1.0, 1.0, 2.0),
            (50.0, 3.0, 10.0),
            (1e6, 1e6, 1.0),
            (0.5, 2.0, 400.0),
        ] {
            let d = format!("M0 0 A{rx} {ry} 0 1 1 {x} 0");
            let arc = kurbo::SvgArc {
                from: kurbo::Point::new(0.0, 0.0),
                to: kurbo::Point::new(x, 0.0),
                radii: kurbo::Vec2::new(rx, ry),
                x_rotation: 0.0,
                large_arc: true,
                sweep: true,
            };
            let mut made = 0.0;
            if let Some(a) = kurbo::Arc::from_svg_arc(&arc) {
                a.to_cubic_beziers(TOLERANCE, |_, _, _| made += 1.0);
            }
            assert!(
                made <= pieces(&d),
                "{d}: kurbo {made}, bound {}",
                pieces(&d)
            );
        }
    }
}
