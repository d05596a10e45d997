//! SVG parts as CAD tools draw them: units, viewBox, transforms, rounded
//! corners and curves are read as SVG means them (mm; px at 96 per inch),
//! and what cannot be read is refused with the reason.

use gwn_domains::part::geometry::{signed_area, Vec2};
use gwn_domains::registry::parse;
use gwn_domains::source::TaskError;
use gwn_domains::squeeze::SqueezeTask;

/// The part's vertices (mm, y up, relative to its first vertex) read from
/// `svg`, or the error.
fn read(svg: &str) -> Result<Vec<Vec2>, TaskError> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.svg"), svg).unwrap();
    let text = "domain = \"squeeze\"\nname = \"p\"\n[part]\nsvg = \"p.svg\"\n";
    let t = parse(&dir.path().join("p.toml"), text)?;
    let t = t.as_any().downcast_ref::<SqueezeTask>().unwrap();
    Ok(t.part.vertices.clone())
}

fn svg(attrs: &str, body: &str) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\" {attrs}>{body}</svg>")
}

/// Width and height of the vertices' bounding box.
fn extent(v: &[Vec2]) -> (f64, f64) {
    let (lo, hi) = v
        .iter()
        .fold((v[0], v[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    (hi.x - lo.x, hi.y - lo.y)
}

fn near(a: f64, b: f64, eps: f64) -> bool {
    (a - b).abs() <= eps
}

#[test]
fn a_viewbox_is_scaled_to_width_and_height() {
    let v = read(&svg(
        "width=\"400mm\" height=\"200mm\" viewBox=\"0 0 40 20\"",
        "<rect width=\"40\" height=\"20\"/>",
    ))
    .unwrap();
    assert_eq!(extent(&v), (400.0, 200.0));
    // Other units, and a viewBox that does not start at 0.
    let v = read(&svg(
        "width=\"4in\" height=\"2in\" viewBox=\"10 10 40 20\"",
        "<polygon points=\"10,10 50,10 50,30 10,30\"/>",
    ))
    .unwrap();
    assert_eq!(extent(&v), (101.6, 50.8));
}

#[test]
fn user_units_and_px_are_css_pixels() {
    // 96 px to the inch: 96 user units are 25.4 mm.
    let v = read(&svg("", "<rect width=\"96\" height=\"48\"/>")).unwrap();
    assert_eq!(extent(&v), (25.4, 12.7));
    let v = read(&svg(
        "width=\"192px\" height=\"96px\" viewBox=\"0 0 96 48\"",
        "<rect width=\"96\" height=\"48\"/>",
    ))
    .unwrap();
    assert_eq!(extent(&v), (50.8, 25.4));
}

#[test]
fn transforms_are_applied() {
    let v = read(&svg(
        "width=\"100mm\" height=\"100mm\" viewBox=\"0 0 100 100\"",
        "<g transform=\"translate(10 5)\"><rect transform=\"scale(2 1) rotate(90)\" width=\"10\" height=\"5\"/></g>",
    ))
    .unwrap();
    // rotate(90) turns 10 x 5 into 5 x 10; scale(2 1) doubles x.
    assert_eq!(extent(&v), (10.0, 10.0));
}

#[test]
fn rounded_corners_and_curves_are_flattened() {
    let rect = read(&svg(
        "width=\"40mm\" height=\"20mm\" viewBox=\"0 0 40 20\"",
        "<rect width=\"40\" height=\"20\" rx=\"5\"/>",
    ))
    .unwrap();
    assert!(rect.len() > 8, "{} vertices", rect.len());
    assert_eq!(extent(&rect), (40.0, 20.0));
    // A sharp rectangle has 800 mm²; each rounded corner cuts (1 - π/4) 25,
    // and the chords, within 0.01 mm of the arcs (31.4 mm long), a little more.
    let area = signed_area(&rect);
    let rounded = 800.0 - 4.0 * (1.0 - std::f64::consts::FRAC_PI_4) * 25.0;
    assert!(
        area < rounded && area > rounded - 0.32,
        "{area} vs {rounded}"
    );
    // A circle: usvg draws it with four cubics (within 2.7e-4 of the
    // radius, 0.008 mm here), whose chords lie within 0.01 mm of them.
    let c = read(&svg(
        "width=\"100mm\" height=\"100mm\" viewBox=\"0 0 100 100\"",
        "<circle cx=\"50\" cy=\"50\" r=\"30\"/>",
    ))
    .unwrap();
    let centre = c.iter().fold(Vec2::zeros(), |s, p| s + p) / c.len() as f64;
    for (k, p) in c.iter().enumerate() {
        let q = c[(k + 1) % c.len()];
        assert!(near((p - centre).norm(), 30.0, 0.0082), "{p:?}");
        let mid = ((p + q) / 2.0 - centre).norm();
        assert!(30.0 - mid <= 0.0182, "chord {k} is {} off", 30.0 - mid);
    }
    // A cubic path: flattened, not refused.
    let p = read(&svg("", "<path d=\"M 0 0 C 10 10 20 10 30 0 Z\"/>")).unwrap();
    assert!(p.len() > 5, "{p:?}");
}

#[test]
fn round_numbers_are_read_exactly() {
    // What plans/t-bar.svg draws, vertex for vertex.
    let v = read(&svg(
        "width=\"60mm\" height=\"50mm\" viewBox=\"0 0 60 50\"",
        "<path d=\"M 5 5 H 55 V 17 H 36 V 45 H 24 V 17 H 5 Z\"/>",
    ))
    .unwrap();
    let drawn = [
        (5, 5),
        (55, 5),
        (55, 17),
        (36, 17),
        (36, 45),
        (24, 45),
        (24, 17),
        (5, 17),
    ];
    // Relative to the first vertex, y up, counter-clockwise.
    let mut want: Vec<Vec2> = drawn
        .iter()
        .map(|&(x, y)| Vec2::new(f64::from(x - 5), -f64::from(y - 5)))
        .collect();
    want.reverse();
    assert_eq!(v, want);
}

#[test]
fn what_cannot_be_read_is_refused_with_the_reason() {
    let refused = |body: &str, needle: &str| {
        let e = read(&svg("", body)).unwrap_err();
        assert!(e.message.contains(needle), "{body}: {e}");
        assert!(e.file.ends_with("p.svg"), "{e}");
    };
    refused(
        "<polyline points=\"0,0 40,0 40,20 0,20\"/>",
        "<polyline> is open",
    );
    refused(
        "<path d=\"M 0 0 L 40 0 L 40 20 L 0 20\"/>",
        "<path> is open",
    );
    refused(
        "<line x1=\"0\" y1=\"0\" x2=\"9\" y2=\"9\" stroke=\"black\"/>",
        "is open",
    );
    refused(
        "<rect width=\"9\" height=\"9\"/><rect x=\"20\" width=\"9\" height=\"9\"/>",
        "2 shapes",
    );
    refused(
        "<path d=\"M 0 0 H 9 V 9 Z M 20 0 H 29 V 9 Z\"/>",
        "more than one outline",
    );
    refused("<text x=\"0\" y=\"9\">part</text>", "<text> is not read");
    refused(
        "<image href=\"/dev/zero\" width=\"9\" height=\"9\"/>",
        "<image> is not read",
    );
    refused("<defs><rect width=\"9\" height=\"9\"/></defs>", "no shape");
    // Arcs usvg would turn into more pieces than memory holds (the fuzzer
    // found the first: it took over 8 GB before).
    refused(
        "<path d=\"M 0 0 A 1e100 1e100 0 0 1 9 0 Z\"/>",
        "arcs would become more than",
    );
    refused(
        "<defs><path d=\"M 0 0 A 1e-4 1 0 0 1 1e40 0 Z\"/></defs>",
        "too large to read",
    );
    let e = read("<svg").unwrap_err();
    assert!(e.message.contains("not valid SVG") && e.line == 1, "{e}");
    // The second shape is located on its line.
    let e = read(&svg(
        "",
        "\n<rect width=\"9\" height=\"9\"/>\n<circle r=\"3\"/>",
    ))
    .unwrap_err();
    assert_eq!(e.line, 3, "{e}");
}
