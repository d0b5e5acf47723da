//! What a test can read off an SVG that plotters wrote: its texts with their anchors and its
//! polylines, in pixels.
#![allow(dead_code, reason = "each test binary uses a subset of the helpers")]

/// A `<text>` element: its anchor (x, y) in pixels and its content, trimmed.
#[derive(Debug, Clone)]
pub struct Text {
    pub x: f64,
    pub y: f64,
    pub text: String,
}

/// The value of attribute `name` in the tag `tag` (`<... name="v" ...>`).
fn attr(tag: &str, name: &str) -> Option<f64> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    tag[at..].split('"').next()?.parse().ok()
}

/// Every `<text>` of `svg`, in document order.
pub fn texts(svg: &str) -> Vec<Text> {
    let mut out = Vec::new();
    for part in svg.split("<text").skip(1) {
        let Some((tag, rest)) = part.split_once('>') else {
            continue;
        };
        let body = rest.split("</text>").next().unwrap_or("");
        if let (Some(x), Some(y)) = (attr(tag, "x"), attr(tag, "y")) {
            out.push(Text {
                x,
                y,
                text: body.trim().replace("&amp;", "&"),
            });
        }
    }
    out
}

/// Every `<polyline>` of `svg` as its points (pixels), in document order.
pub fn polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for part in svg.split("<polyline").skip(1) {
        let tag = part.split('>').next().unwrap_or("");
        let Some(at) = tag.find(" points=\"") else {
            continue;
        };
        let pts = tag[at + 9..].split('"').next().unwrap_or("");
        out.push(
            pts.split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect(),
        );
    }
    out
}

/// A box in pixels: `(x0, y0, x1, y1)`, y down.
pub type Bbox = (f64, f64, f64, f64);

/// The bounding box of `points`.
pub fn bbox<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> Bbox {
    points.fold(
        (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ),
        |b, p| (b.0.min(p.0), b.1.min(p.1), b.2.max(p.0), b.3.max(p.1)),
    )
}

/// Whether the point lies in the box.
pub fn inside(b: &Bbox, x: f64, y: f64) -> bool {
    x >= b.0 && x <= b.2 && y >= b.1 && y <= b.3
}
