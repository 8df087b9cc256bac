//! Exact 2-D geometry shared by the arenas: ray casting and clearance against the walls of a
//! box, axis-aligned rectangles and circles.

use crate::ArenaError;

/// Distance along the ray from `(x, y)` in direction `(dx, dy)` (a unit vector) to the walls of
/// the box `[0, w] x [0, h]`, seen from inside.
pub(crate) fn ray_walls(x: f64, y: f64, dx: f64, dy: f64, w: f64, h: f64) -> f64 {
    let mut t = f64::INFINITY;
    if dx > 0.0 {
        t = t.min((w - x) / dx);
    } else if dx < 0.0 {
        t = t.min(-x / dx);
    }
    if dy > 0.0 {
        t = t.min((h - y) / dy);
    } else if dy < 0.0 {
        t = t.min(-y / dy);
    }
    t
}

/// Distance along the ray to the rectangle `[x0, y0, x1, y1]` (slab method; 0 from inside,
/// infinity when missed).
pub(crate) fn ray_rect(x: f64, y: f64, dx: f64, dy: f64, r: &[f64; 4]) -> f64 {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for (o, d, lo, hi) in [(x, dx, r[0], r[2]), (y, dy, r[1], r[3])] {
        if d.abs() < 1e-300 {
            if o < lo || o > hi {
                return f64::INFINITY;
            }
        } else {
            let (a, b) = ((lo - o) / d, (hi - o) / d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    if t0 <= t1 && t1 >= 0.0 {
        t0.max(0.0)
    } else {
        f64::INFINITY
    }
}

/// Distance along the ray to the circle `[cx, cy, r]` (0 from inside, infinity when missed).
pub(crate) fn ray_circle(x: f64, y: f64, dx: f64, dy: f64, c: &[f64; 3]) -> f64 {
    let (ox, oy) = (x - c[0], y - c[1]);
    let b = ox * dx + oy * dy;
    let q = ox * ox + oy * oy - c[2] * c[2];
    let disc = b * b - q;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let s = disc.sqrt();
    let (t0, t1) = (-b - s, -b + s);
    if t1 >= 0.0 {
        t0.max(0.0)
    } else {
        f64::INFINITY
    }
}

/// Distance from `(x, y)` to the walls of the box `[0, w] x [0, h]` (negative outside).
pub(crate) fn clearance_walls(x: f64, y: f64, w: f64, h: f64) -> f64 {
    x.min(w - x).min(y).min(h - y)
}

/// Distance from `(x, y)` to the rectangle (negative inside: minus the depth).
pub(crate) fn clearance_rect(x: f64, y: f64, r: &[f64; 4]) -> f64 {
    let dx = (r[0] - x).max(0.0).max(x - r[2]);
    let dy = (r[1] - y).max(0.0).max(y - r[3]);
    if dx == 0.0 && dy == 0.0 {
        -((x - r[0]).min(r[2] - x).min(y - r[1]).min(r[3] - y))
    } else {
        dx.hypot(dy)
    }
}

/// Distance from `(x, y)` to the circle (negative inside).
pub(crate) fn clearance_circle(x: f64, y: f64, c: &[f64; 3]) -> f64 {
    (x - c[0]).hypot(y - c[1]) - c[2]
}

/// The steering action of a one-number action vector, clamped to `[-1, 1]`; a missing or
/// non-finite action is refused.
pub(crate) fn steering(action: &[f64]) -> Result<f64, ArenaError> {
    match action.first() {
        Some(a) if a.is_finite() => Ok(a.clamp(-1.0, 1.0)),
        other => Err(ArenaError::Candidate(format!(
            "action {other:?} is not a finite number"
        ))),
    }
}
